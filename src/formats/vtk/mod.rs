//! VTK image data: XML `.vti` and legacy `.vtk` STRUCTURED_POINTS, as
//! ParaView and VTK write them ([`parse`] holds the reader).
//!
//! One array becomes the volume: `--array NAME`, else the first point
//! array, else the first cell array. A cell array is a volume of cells
//! (points − 1 along each axis, centres half a spacing in). Up to 4
//! components are channels; more are components (`--component`). The
//! placement is VTK's: origin, spacing and `Direction`, with voxel 0 at the
//! extent's start (`index_origin`). Values are physical (not normalized),
//! except COLOR_SCALARS, which are colours; 32- and 64-bit integers and
//! doubles are held as f32, with a warning.

mod elements;
mod legacy;
mod legacy_values;
pub mod parse;
mod payload;
#[cfg(test)]
mod tests;
mod xml;

use super::scalar::{All, Pick};
use super::{io, FormatError, LoadOptions, Loader, Result};
use crate::volume::{ChannelSemantics, Dims, Frame, Grid, SourceFacts, Volume};
use parse::{Array, Association, ImageData, VtkError};
use serde_json::json;
use std::path::Path;

/// Reader for `.vti` and legacy `.vtk` image data.
pub struct VtkLoader;

impl From<VtkError> for FormatError {
    fn from(e: VtkError) -> Self {
        match e {
            VtkError::Unsupported(s) => FormatError::Unsupported(s),
            VtkError::TooLarge { what, needed, cap } => FormatError::TooLarge { what, needed, cap },
            other => FormatError::Invalid(other.to_string()),
        }
    }
}

impl Loader for VtkLoader {
    fn name(&self) -> &'static str {
        "vtk"
    }
    fn sniff(&self, head: &[u8]) -> bool {
        parse::sniff(head).is_some()
    }
    fn claims_name(&self, path: &Path) -> bool {
        path.extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("vti") || e.eq_ignore_ascii_case("vtk"))
    }
    fn load(&self, path: &Path, opts: &LoadOptions) -> Result<Volume> {
        let bytes = io::map_file(path)?;
        if parse::sniff(&bytes[..bytes.len().min(4096)]).is_none() {
            return Err(FormatError::Incompatible("VTK"));
        }
        let img = parse::read(&bytes, opts.max_bytes)?;
        to_volume(img, opts)
    }
}

/// The array to show: by name, else the first point array, else the
/// first cell array.
fn pick(img: &ImageData, name: Option<&str>) -> Result<usize> {
    if img.arrays.is_empty() {
        return Err(FormatError::invalid(format!(
            "the image holds no data arrays{}",
            if img.skipped.is_empty() {
                String::new()
            } else {
                format!(" volscope can show (skipped: {})", img.skipped.join(", "))
            }
        )));
    }
    if let Some(n) = name {
        return img.arrays.iter().position(|a| a.name == n).ok_or_else(|| {
            FormatError::invalid(format!(
                "--array {n}: no such array (the file has {})",
                img.arrays
                    .iter()
                    .map(|a| format!("\"{}\"", a.name))
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        });
    }
    Ok(img
        .arrays
        .iter()
        .position(|a| a.association == Association::Point)
        .unwrap_or(0))
}

fn association(a: &Array) -> &'static str {
    match a.association {
        Association::Point => "point",
        Association::Cell => "cell",
    }
}

fn to_volume(img: ImageData, opts: &LoadOptions) -> Result<Volume> {
    let index = pick(&img, opts.array.as_deref())?;
    let a = &img.arrays[index];
    let (dims, m) = match a.association {
        Association::Point => (img.point_dims, parse::world_from_point_index(&img)),
        Association::Cell => parse::cell_dims_and_world(&img),
    };
    let dims = Dims::new(dims[0], dims[1], dims[2]);
    let voxels = dims.voxel_count().unwrap_or(0);
    let comps = a.components.max(1) as usize;
    if a.data.len() != voxels.saturating_mul(comps) {
        return Err(FormatError::invalid(format!(
            "array \"{}\" holds {} values, but {} {}s × {comps} components need {}",
            a.name,
            a.data.len(),
            voxels,
            association(a),
            voxels.saturating_mul(comps)
        )));
    }
    let mut warnings = Vec::new();
    let (channels, pick_comp) = if comps <= 4 {
        (comps as u8, None)
    } else {
        if opts.component >= comps {
            return Err(FormatError::invalid(format!(
                "--component {} is out of range: array \"{}\" has {comps} components (0 to {})",
                opts.component,
                a.name,
                comps - 1
            )));
        }
        warnings.push(format!(
            "array \"{}\" has {comps} components; showing component {} (choose with --component)",
            a.name, opts.component
        ));
        (1, Some(opts.component))
    };
    let (samples, widened) = match pick_comp {
        None => a.data.to_samples(&All),
        Some(one) => a.data.to_samples(&Component { comps, one }),
    };
    if let Some(w) = widened {
        warnings.push(w);
    }
    let cols = [0, 1, 2].map(|c| [m[0][c], m[1][c], m[2][c]]);
    let grid = Grid::from_columns(dims, cols, [m[0][3], m[1][3], m[2][3]], Frame::None);
    let mut v = Volume::with_levels(grid, channels, vec![samples])?;
    let colour = a.kind == "color_scalars";
    v.normalized = colour;
    v.semantics = if colour {
        ChannelSemantics::default_for(channels)
    } else if channels == 1 {
        ChannelSemantics::Scalar
    } else {
        ChannelSemantics::default_for(channels)
    };
    v.format = if img.version.starts_with("XML") || img.storage.starts_with("XML") {
        "vti"
    } else {
        "vtk"
    }
    .into();
    if img.arrays.len() > 1 {
        warnings.push(format!(
            "the file holds {} arrays; showing \"{}\" (choose with --array NAME)",
            img.arrays.len(),
            a.name
        ));
    }
    v.warnings = warnings;
    metadata(&img, a, &mut v.metadata);
    v.source = SourceFacts {
        index_origin: Some([img.extent[0], img.extent[2], img.extent[4]]),
        chosen: Some((index, a.name.clone())),
        contents_kind: "arrays",
        contents: img
            .arrays
            .iter()
            .map(|a| {
                json!({
                    "name": a.name,
                    "association": association(a),
                    "type": a.vtk_type,
                    "components": a.components,
                    "kind": a.kind,
                })
            })
            .collect(),
        ..SourceFacts::default()
    };
    Ok(v)
}

fn metadata(img: &ImageData, a: &Array, meta: &mut Vec<(String, String)>) {
    meta.push(("array".into(), a.name.clone()));
    meta.push((
        "association".into(),
        format!("{} data ({})", association(a), a.kind),
    ));
    meta.push(("type".into(), a.vtk_type.clone()));
    if let Some(t) = &a.lookup_table {
        meta.push(("lookup table".into(), t.clone()));
    }
    if !img.storage.is_empty() {
        meta.push(("storage".into(), img.storage.clone()));
    }
    if !img.header.is_empty() {
        meta.push(("title".into(), img.header.clone()));
    }
    if !img.version.is_empty() {
        meta.push(("VTK version".into(), img.version.clone()));
    }
    if !img.skipped.is_empty() {
        meta.push(("skipped".into(), img.skipped.join(", ")));
    }
}

/// One component of tuples of `comps` values.
struct Component {
    comps: usize,
    one: usize,
}

impl Pick for Component {
    fn pick<T: Copy>(&self, v: &[T]) -> Vec<T> {
        v.iter()
            .skip(self.one)
            .step_by(self.comps)
            .copied()
            .collect()
    }
}
