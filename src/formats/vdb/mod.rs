//! OpenVDB files (`.vdb`): smoke, fire, clouds and level sets from
//! Houdini, Blender, Bifrost and OpenVDB's tools ([`parse`] holds the
//! reader).
//!
//! Written here rather than through vdb-rs 0.6, which panics on the
//! repeated grid names real files have (Houdini writes three grids all
//! named `density`), skips root tiles and the background, and asserts on
//! maps it does not know. File versions 222 to 224, zip and Blosc, half
//! storage, and float, double, int32, bool, mask and vec3 grids are read.
//!
//! The volume is the grid's dense active bounding box (see
//! [`super::sparse`]): inactive voxels read what the tree stores there
//! (inactive leaf values, tiles), the background only where no node
//! exists. A level set opens as an iso-surface at 0, a fog volume through
//! the density table. Points grids, empty grids and frustum maps are
//! refused with a message saying which.

mod bytes;
mod codec;
mod dense;
mod header;
mod meta;
pub mod parse;
#[cfg(test)]
mod tests;
mod transform;
mod tree;

use super::sparse::{self, DenseBox, GridSummary};
use super::{io, FormatError, LoadOptions, Loader, Result};
use crate::volume::Volume;
use parse::{GridInfo, VdbError};
use std::path::Path;

/// Reader for OpenVDB files.
pub struct VdbLoader;

/// OpenVDB's magic number, 0x56444220 ("VDB "), little-endian at byte 0.
const MAGIC: [u8; 4] = [0x20, 0x42, 0x44, 0x56];

impl From<VdbError> for FormatError {
    fn from(e: VdbError) -> Self {
        match e {
            VdbError::Unsupported(s) => FormatError::Unsupported(s),
            VdbError::TooLarge { dims, needed, cap } => sparse::too_large(dims, needed, cap),
            other => FormatError::Invalid(other.to_string()),
        }
    }
}

impl Loader for VdbLoader {
    fn name(&self) -> &'static str {
        "vdb"
    }
    fn sniff(&self, head: &[u8]) -> bool {
        head.starts_with(&MAGIC)
    }
    fn claims_name(&self, path: &Path) -> bool {
        path.extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("vdb"))
    }
    fn load(&self, path: &Path, opts: &LoadOptions) -> Result<Volume> {
        let bytes = io::map_file(path)?;
        if !bytes.starts_with(&MAGIC) {
            return Err(FormatError::Incompatible("OpenVDB"));
        }
        let file = parse::read_info(&bytes)?;
        let grids: Vec<GridSummary> = file.grids.iter().map(summary).collect();
        let index = sparse::pick(&grids, opts.grid.as_deref())?;
        let g = &file.grids[index];
        if g.is_points {
            return Err(FormatError::Unsupported(format!(
                "grid {index} \"{}\" is a points grid ({}, {} active voxels): it holds points, not voxels",
                g.name, g.tree_type, g.active_voxels
            )));
        }
        if g.active_voxels == 0 || g.active_bbox.is_none() {
            let all_empty = file.grids.iter().all(|g| g.active_voxels == 0);
            return Err(FormatError::invalid(format!(
                "grid {index} \"{}\" ({}) is empty: it has no active voxels{}",
                g.name,
                g.value_type,
                if all_empty && file.grids.len() > 1 {
                    format!("; all {} grids of this file are empty", file.grids.len())
                } else {
                    String::new()
                }
            )));
        }
        if !g.is_linear {
            return Err(FormatError::Unsupported(format!(
                "grid {index} \"{}\" has a {}, which no affine matrix describes",
                g.name, g.map_type
            )));
        }
        let d = parse::read_dense(&bytes, index, opts.max_bytes)?;
        let dense = DenseBox {
            min: d.min,
            dims: d.dims,
            channels: d.channels,
            values: d.values,
            active_stats: d.active_stats,
        };
        let mut extra = vec![
            ("VDB file version".to_string(), file.version.clone()),
            ("tree".to_string(), g.tree_type.clone()),
        ];
        if g.saved_as_half {
            extra.push(("storage".into(), "half float".into()));
        }
        extra.extend(file.metadata.iter().cloned());
        extra.extend(
            g.metadata
                .iter()
                .filter(|(k, _)| k != "class" && k != "name")
                .cloned(),
        );
        sparse::to_volume("vdb", &grids, index, dense, extra)
    }
}

fn summary(g: &GridInfo) -> GridSummary {
    GridSummary {
        name: g.name.clone(),
        value_type: if g.saved_as_half {
            format!("{} (saved as half)", g.value_type)
        } else {
            g.value_type.clone()
        },
        class: g.class.clone(),
        active_voxels: g.active_voxels,
        bbox: g.active_bbox,
        background: g.background.clone(),
        voxel_size: g.voxel_size,
        map: g.map_type.clone(),
        world_from_index: g.world_from_index,
        is_float: matches!(g.value_type.as_str(), "float" | "double" | "half"),
        is_points: g.is_points,
    }
}
