#![no_main]
//! Fuzz the nanovdb loader through the registry.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    volscope_fuzz::load_as("nvdb", data);
});
