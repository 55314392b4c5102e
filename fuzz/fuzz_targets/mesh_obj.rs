#![no_main]
//! Fuzz the OBJ mesh reader of the scene preview.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    volscope_fuzz::parse_mesh(data, false);
});
