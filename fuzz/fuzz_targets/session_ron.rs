#![no_main]
//! Fuzz the `.volscope.ron` session parser used by `Open session` and by
//! the restore on start.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    volscope_fuzz::parse_session(data);
});
