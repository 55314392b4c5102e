#![no_main]
//! Fuzz the mrc loader through the registry.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    volscope_fuzz::load_as("mrc", data);
});
