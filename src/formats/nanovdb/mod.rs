//! NanoVDB files (`.nvdb`, also gzipped): the flat, GPU-ready form of
//! OpenVDB grids that NanoVDB's tools and renderers write. No crate reads
//! them; the layout is NanoVDB's headers' ([`parse`] holds the reader).
//!
//! The same rules as OpenVDB (see [`super::sparse`]): the volume is the
//! grid's index bounding box, voxel 0 at its minimum; every voxel reads
//! what the tree stores there, the background only where no node exists;
//! `--grid` picks a grid. Float, Fp4/Fp8/Fp16/FpN (decoded as NanoVDB's
//! accessor decodes them), Int32 and Vec3f grids are read, NONE, ZIP and
//! BLOSC codecs.

mod codec;
mod container;
mod layout;
mod leaf;
pub mod parse;
#[cfg(test)]
mod tests;
mod tree;

use super::sparse::{self, DenseBox, GridSummary};
use super::{io, FormatError, LoadOptions, Loader, Result};
use crate::volume::Volume;
use parse::{GridInfo, NanoVdbError};
use std::path::Path;

/// Reader for NanoVDB files.
pub struct NanoVdbLoader;

/// "NanoVDB" at byte 0 of a file's first segment (any generation: the
/// reader names one it does not read).
const MAGIC_PREFIX: &[u8] = b"NanoVDB";

impl From<NanoVdbError> for FormatError {
    fn from(e: NanoVdbError) -> Self {
        match e {
            NanoVdbError::Unsupported(s) => FormatError::Unsupported(s),
            NanoVdbError::TooLarge { dims, needed, cap } => sparse::too_large(dims, needed, cap),
            other => FormatError::Invalid(other.to_string()),
        }
    }
}

impl Loader for NanoVdbLoader {
    fn name(&self) -> &'static str {
        "nanovdb"
    }
    fn sniff(&self, head: &[u8]) -> bool {
        head.starts_with(MAGIC_PREFIX)
    }
    fn claims_name(&self, path: &Path) -> bool {
        let n = path
            .file_name()
            .and_then(|n| n.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        n.ends_with(".nvdb") || n.ends_with(".nvdb.gz")
    }
    fn load(&self, path: &Path, opts: &LoadOptions) -> Result<Volume> {
        let bytes = io::map_file(path)?;
        let unzipped;
        let data: &[u8] = if bytes.starts_with(&[0x1f, 0x8b]) {
            unzipped = io::decompress(io::Codec::Gzip, &bytes, opts.max_bytes, None)?;
            &unzipped
        } else {
            &bytes
        };
        if !data.starts_with(MAGIC_PREFIX) {
            return Err(FormatError::Incompatible("NanoVDB"));
        }
        let infos = parse::read_info(data)?;
        let grids: Vec<GridSummary> = infos.iter().map(summary).collect();
        let index = sparse::pick(&grids, opts.grid.as_deref())?;
        let g = &grids[index];
        if g.is_points {
            return Err(FormatError::Unsupported(format!(
                "grid {index} \"{}\" holds points ({}), not voxels",
                g.name, infos[index].class
            )));
        }
        if g.active_voxels == 0 || g.bbox.is_none() {
            return Err(FormatError::invalid(format!(
                "grid {index} \"{}\" is empty: it has no active voxels",
                g.name
            )));
        }
        let d = parse::read_dense(data, index, opts.max_bytes)?;
        let dense = DenseBox {
            min: d.min,
            dims: d.dims,
            channels: d.channels,
            values: d.values,
            active_stats: d.active_stats,
        };
        let mut extra = vec![("NanoVDB version".to_string(), infos[index].version.clone())];
        extra.extend(infos[index].metadata.iter().cloned());
        sparse::to_volume("nanovdb", &grids, index, dense, extra)
    }
}

/// NanoVDB's class names in OpenVDB's words, so that the viewer's
/// defaults (a fog volume's density table, a level set's surface) follow.
fn class_name(c: &str) -> String {
    match c {
        "FOG" => "fog volume".into(),
        "LEVEL_SET" => "level set".into(),
        "STAGGERED" => "staggered".into(),
        other => other.to_ascii_lowercase(),
    }
}

fn summary(i: &GridInfo) -> GridSummary {
    let t = i.grid_type.as_str();
    GridSummary {
        name: i.name.clone(),
        value_type: i.grid_type.clone(),
        class: class_name(&i.class),
        active_voxels: i.active_voxels,
        bbox: i.index_bbox,
        background: i.background.clone(),
        voxel_size: i.voxel_size,
        map: String::new(),
        world_from_index: i.world_from_index,
        is_float: matches!(
            t,
            "Float" | "Double" | "Half" | "Fp4" | "Fp8" | "Fp16" | "FpN"
        ),
        is_points: matches!(i.class.as_str(), "POINT_INDEX" | "POINT_DATA"),
    }
}
