//! NRRD (stub).
use super::{FormatError, LoadOptions, Loader, Result};
use crate::volume::Volume;
use std::path::Path;
/// NRRD reader.
pub struct NrrdLoader;
impl Loader for NrrdLoader {
    fn name(&self) -> &'static str {
        "nrrd"
    }
    fn sniff(&self, head: &[u8]) -> bool {
        head.starts_with(b"NRRD000")
    }
    fn claims_name(&self, _p: &Path) -> bool {
        false
    }
    fn load(&self, _p: &Path, _o: &LoadOptions) -> Result<Volume> {
        Err(FormatError::Unsupported("nrrd".into()))
    }
}
/// Encode.
pub fn encode(_v: &Volume, _gzip: bool) -> Result<Vec<u8>> {
    Err(FormatError::Unsupported("nrrd".into()))
}
