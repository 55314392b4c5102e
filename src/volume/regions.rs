//! Volumes read a region at a time from where they are stored (a Zarr
//! store on disk or over HTTP), for a streamed brick pool that asks for
//! the bricks a view needs instead of holding the whole volume in memory.

use super::{Grid, Samples};
use std::sync::Arc;

/// A multiscale volume whose levels are read region by region.
///
/// Levels may have any factors between them (xy-only, or 10 → 5 → 2);
/// level 0 is the finest. A region's samples are laid out as a
/// [`super::Volume`]'s level is: channels interleaved, x fastest, in the
/// sample type the whole volume would be loaded as, so the same texel
/// encoder turns both into texture texels.
pub trait RegionReader: Send + Sync {
    /// Voxels along x, y, z of each level, level 0 first.
    fn levels(&self) -> &[[u32; 3]];

    /// The region of `level` starting at voxel `lo`, `size` voxels along
    /// each axis (inside the level), or why it could not be read, naming
    /// what failed (the chunk or key).
    fn read(&self, level: usize, lo: [u32; 3], size: [u32; 3]) -> Result<Samples, String>;

    /// Bytes fetched from the store so far (for the progress shown).
    fn bytes_fetched(&self) -> u64 {
        0
    }

    /// What the reader reads, for messages ("http://…/image.ome.zarr").
    fn name(&self) -> String;
}

/// The store a coarse [`super::Volume`] stands in for.
#[derive(Clone)]
pub struct Streamed {
    /// Its levels, read a region at a time.
    pub reader: Arc<dyn RegionReader>,
    /// Level 0's placement (its dims are the finest level's).
    pub level0: Grid,
}

impl std::fmt::Debug for Streamed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Streamed")
            .field("reader", &self.reader.name())
            .field("levels", &self.reader.levels())
            .finish()
    }
}
