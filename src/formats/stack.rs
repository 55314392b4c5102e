//! Image slice stacks (stub).
use super::{FormatError, LoadOptions, Loader, Result};
use crate::volume::Volume;
use std::path::Path;
/// PNG/EXR/TIFF reader.
pub struct ImageLoader;
impl Loader for ImageLoader {
    fn name(&self) -> &'static str {
        "image"
    }
    fn sniff(&self, _h: &[u8]) -> bool {
        false
    }
    fn claims_name(&self, _p: &Path) -> bool {
        false
    }
    fn load(&self, _p: &Path, _o: &LoadOptions) -> Result<Volume> {
        Err(FormatError::Unsupported("image".into()))
    }
}
/// Load a folder of slices.
pub fn load_dir(_p: &Path, _o: &LoadOptions) -> Result<Volume> {
    Err(FormatError::Unsupported("folders".into()))
}
/// Write a stack.
pub fn write_stack(_v: &Volume, _p: &Path, _exr: bool) -> Result<()> {
    Err(FormatError::Unsupported("stack".into()))
}
