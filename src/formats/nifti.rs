//! NIfTI (stub).
use super::{FormatError, LoadOptions, Loader, Result};
use crate::volume::Volume;
use std::path::Path;
/// NRRD reader.
pub struct NiftiLoader;
impl Loader for NiftiLoader {
    fn name(&self) -> &'static str {
        "nifti"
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
        Err(FormatError::Unsupported("nifti".into()))
    }
}
