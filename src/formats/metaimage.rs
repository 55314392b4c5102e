//! MetaImage (stub).
use super::{FormatError, LoadOptions, Loader, Result};
use crate::volume::Volume;
use std::path::Path;
/// NRRD reader.
pub struct MetaImageLoader;
impl Loader for MetaImageLoader {
    fn name(&self) -> &'static str {
        "metaimage"
    }
    fn sniff(&self, head: &[u8]) -> bool {
        {
            let _ = head;
            false
        }
    }
    fn claims_name(&self, _p: &Path) -> bool {
        false
    }
    fn load(&self, _p: &Path, _o: &LoadOptions) -> Result<Volume> {
        Err(FormatError::Unsupported("metaimage".into()))
    }
}
/// Encode.
pub fn encode(_v: &Volume, _gzip: bool) -> Result<Vec<u8>> {
    Err(FormatError::Unsupported("metaimage".into()))
}
