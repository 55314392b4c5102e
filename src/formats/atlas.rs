//! Slice atlas (stub).
use super::{AtlasLayout, FormatError, Result};
use crate::volume::Volume;
/// Square-ish layout for d slices.
pub fn square_layout(d: u32) -> AtlasLayout {
    let c = (d as f64).sqrt().ceil() as u32;
    AtlasLayout {
        rows: d.div_ceil(c.max(1)),
        cols: c.max(1),
        slices: Some(d),
        column_major: false,
    }
}
/// Encode.
pub fn encode(_v: &Volume, _l: &AtlasLayout, _exr: bool) -> Result<Vec<u8>> {
    Err(FormatError::Unsupported("atlas".into()))
}
