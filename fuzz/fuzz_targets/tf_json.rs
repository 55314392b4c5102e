#![no_main]
//! Fuzz the transfer-function JSON loaders: the GUI's (`Load TF`) and the
//! CLI's (`render --tf`). A loaded function is also evaluated and tabled,
//! since validation is what keeps those from misbehaving.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    volscope_fuzz::parse_tf_json(data);
});
