//! KTX2 (stub).
use super::{FormatError, LoadOptions, Loader, Result};
use crate::volume::Volume;
use std::path::Path;
/// NRRD reader.
pub struct Ktx2Loader;
impl Loader for Ktx2Loader {
    fn name(&self) -> &'static str {
        "ktx2"
    }
    fn sniff(&self, head: &[u8]) -> bool {
        head.starts_with(b"\xabKTX 20")
    }
    fn claims_name(&self, _p: &Path) -> bool {
        false
    }
    fn load(&self, _p: &Path, _o: &LoadOptions) -> Result<Volume> {
        Err(FormatError::Unsupported("ktx2".into()))
    }
}
/// Encode.
pub fn encode(_v: &Volume, _gzip: bool) -> Result<Vec<u8>> {
    Err(FormatError::Unsupported("ktx2".into()))
}
