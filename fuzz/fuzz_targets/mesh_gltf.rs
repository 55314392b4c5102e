#![no_main]
//! Fuzz the glTF mesh reader of the scene preview.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    volscope_fuzz::parse_mesh(data, true);
});
