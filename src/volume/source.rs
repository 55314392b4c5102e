//! What a file says beyond the samples: where voxel 0 sits in the file's
//! own index space, a sparse grid's active voxels, and what else the file
//! holds (the grids of a VDB, the datasets of an HDF5 file, the arrays of a
//! VTK file), so `info` can list them and the viewer can say which one it
//! shows.

/// Min, max and mean over a sparse grid's active voxels (tiles weighted by
/// the voxels they cover), as `vdb_print` counts them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActiveStats {
    /// Smallest active value.
    pub min: f64,
    /// Largest active value.
    pub max: f64,
    /// Mean over active voxels.
    pub mean: f64,
}

/// Facts of the file a volume came from. All empty for formats that have
/// none of them.
#[derive(Debug, Clone, Default)]
pub struct SourceFacts {
    /// The file's own index of voxel 0, x, y, z: a VDB grid's bounding-box
    /// minimum, MRC `nxstart…` after the axis mapping, a VTK extent's start.
    pub index_origin: Option<[i64; 3]>,
    /// A sparse grid's active voxel count.
    pub active_voxels: Option<u64>,
    /// Statistics over a sparse grid's active voxels.
    pub active_stats: Option<ActiveStats>,
    /// Which of the file's grids, datasets or arrays this volume is, by
    /// index into `contents`, with its name.
    pub chosen: Option<(usize, String)>,
    /// What `chosen` indexes: "grids", "datasets" or "arrays".
    pub contents_kind: &'static str,
    /// Everything of that kind the file holds, one JSON object each, as
    /// `info` lists them.
    pub contents: Vec<serde_json::Value>,
}
