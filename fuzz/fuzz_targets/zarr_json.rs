#![no_main]
//! Fuzz a Zarr store's `zarr.json` (the rest of the store valid) through the registry.
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    volscope_fuzz::load_zarr("zarr.json", data);
});
