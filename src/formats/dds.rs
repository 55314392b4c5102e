//! DDS (stub).
use super::{FormatError, LoadOptions, Loader, Result};
use crate::volume::Volume;
use std::path::Path;
/// NRRD reader.
pub struct DdsLoader;
impl Loader for DdsLoader {
    fn name(&self) -> &'static str {
        "dds"
    }
    fn sniff(&self, head: &[u8]) -> bool {
        head.starts_with(b"DDS ")
    }
    fn claims_name(&self, _p: &Path) -> bool {
        false
    }
    fn load(&self, _p: &Path, _o: &LoadOptions) -> Result<Volume> {
        Err(FormatError::Unsupported("dds".into()))
    }
}
/// Encode.
pub fn encode(_v: &Volume, _bc: Option<crate::volume::BcFormat>) -> Result<Vec<u8>> {
    Err(FormatError::Unsupported("dds".into()))
}
