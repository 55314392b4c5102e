#![no_main]
//! Fuzz the ktx2 loader through the registry.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    volscope_fuzz::load_as("ktx2", data);
});
