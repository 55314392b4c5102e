#![no_main]
//! Fuzz the vdb loader through the registry.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    volscope_fuzz::load_as("vdb", data);
});
