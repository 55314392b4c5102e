#![no_main]
//! Fuzz the raw name-convention parser and the size/dims parsers.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(s) = std::str::from_utf8(data) {
        let _ = volscope::formats::raw::layout_from_name(std::path::Path::new(s));
        let _ = volscope::formats::options::parse_dims(s);
        let _ = volscope::formats::options::parse_size(s);
    }
});
