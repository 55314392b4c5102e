#![no_main]
//! Fuzz the hdf5 loader through the registry.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    volscope_fuzz::load_as("h5", data);
});
