#![no_main]
//! Fuzz the Analyze/NIfTI pair loader: the first 348 bytes (540 for a
//! NIfTI-2 header) are the .hdr, the rest the .img.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    volscope_fuzz::load_pair(data);
});
