//! The in-memory volume: dimensions, channels, sample type, spacing, mips,
//! channel semantics and cached statistics.
//!
//! Owns the data model every other module reads. It must never import the GPU
//! (`render`), the UI (`gui`) or any file format: loaders build a [`Volume`],
//! they are not part of it.

mod buf;
mod coords;
pub mod kind;
mod numbers;
pub mod recipe;
pub mod regions;
mod samples;
mod semantics;
mod source;
mod stats;

pub use buf::{Backing, Buf};
pub use coords::{nearest_rotation, Dims, Frame, Grid};
pub use numbers::{sig6, sig6_triple};
pub use recipe::Recipe;
pub use samples::{SampleType, Samples};
pub use semantics::{BcFormat, ChannelDisplay, ChannelSemantics, Compressed};
pub use source::{ActiveStats, SourceFacts};
pub use stats::ChannelStats;

use std::sync::OnceLock;

/// A 3D texture or scientific volume, x fastest in memory, then y, then z.
///
/// Level 0 is the full-resolution volume; further entries of `levels` are the
/// file's own mip chain (each halving every axis, rounding down, never below 1).
#[derive(Debug)]
pub struct Volume {
    /// Size of level 0 and its placement in world space.
    pub grid: Grid,
    /// Interleaved channels per voxel, 1 to 4.
    pub channels: u8,
    /// Integer samples are normalized (unorm/snorm) when true, and taken at
    /// their integer value (CT Hounsfield units, labels) when false.
    pub normalized: bool,
    /// The file declares the colour channels as sRGB-encoded.
    pub srgb: bool,
    /// How the channels are to be read; the loader's default, changeable.
    pub semantics: ChannelSemantics,
    /// Level 0 first, then the file's mips.
    pub levels: Vec<Samples>,
    /// The original block-compressed data, kept for direct GPU upload.
    pub compressed: Option<Compressed>,
    /// Short name of the format the volume came from ("nrrd", "dds", ...).
    pub format: String,
    /// Things the loader noticed that are not errors (4D file, one frame taken).
    pub warnings: Vec<String>,
    /// Metadata worth showing (modality, units, description), key then value.
    pub metadata: Vec<(String, String)>,
    /// Where voxel 0 sits in the file's own indices, and what else the
    /// file holds.
    pub source: SourceFacts,
    /// Set when this volume is the coarsest level of a larger one read
    /// region by region from a store: the 3D view streams the finer levels'
    /// bricks from it, and `grid` is level 0's box at these dims.
    pub streamed: Option<regions::Streamed>,
    /// How the file asks for each channel to be shown (OME-Zarr `omero`),
    /// channel order; empty when it says nothing.
    pub channel_display: Vec<ChannelDisplay>,
    /// The bake recipe the file records, if any ([`Recipe`]).
    pub recipe: Option<Recipe>,
    stats: OnceLock<Vec<ChannelStats>>,
}

/// Why a volume could not be built from parts.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum VolumeError {
    /// Channels must be 1 to 4.
    #[error("{0} channels: a volume has 1 to 4")]
    Channels(u8),
    /// An axis of size 0.
    #[error("dimension {0}x{1}x{2} has a zero axis")]
    ZeroDim(u32, u32, u32),
    /// The voxel count times channels does not fit in memory arithmetic.
    #[error("{0}x{1}x{2} with {3} channels overflows")]
    Overflow(u32, u32, u32, u8),
    /// The sample buffer length disagrees with the dimensions.
    #[error("level {level}: expected {expected} samples, got {actual}")]
    Length {
        /// Mip level index.
        level: usize,
        /// Samples the dimensions call for.
        expected: usize,
        /// Samples supplied.
        actual: usize,
    },
}

impl Volume {
    /// Build a single-level volume, checking that the data fits the dimensions.
    pub fn new(dims: Dims, channels: u8, samples: Samples) -> Result<Self, VolumeError> {
        Self::with_levels(Grid::unit(dims), channels, vec![samples])
    }

    /// Build a volume with an explicit grid and mip chain.
    pub fn with_levels(
        grid: Grid,
        channels: u8,
        levels: Vec<Samples>,
    ) -> Result<Self, VolumeError> {
        if !(1..=4).contains(&channels) {
            return Err(VolumeError::Channels(channels));
        }
        let d = grid.dims;
        if d.w == 0 || d.h == 0 || d.d == 0 {
            return Err(VolumeError::ZeroDim(d.w, d.h, d.d));
        }
        for (level, s) in levels.iter().enumerate() {
            let ld = d.mip(level as u32);
            let expected = ld
                .sample_count(channels)
                .ok_or(VolumeError::Overflow(d.w, d.h, d.d, channels))?;
            if s.len() != expected {
                return Err(VolumeError::Length {
                    level,
                    expected,
                    actual: s.len(),
                });
            }
        }
        let semantics = ChannelSemantics::default_for(channels);
        Ok(Self {
            grid,
            channels,
            normalized: true,
            srgb: false,
            semantics,
            levels,
            compressed: None,
            format: String::new(),
            warnings: Vec::new(),
            metadata: Vec::new(),
            source: SourceFacts::default(),
            streamed: None,
            channel_display: Vec::new(),
            recipe: None,
            stats: OnceLock::new(),
        })
    }

    /// Dimensions of level 0.
    pub fn dims(&self) -> Dims {
        self.grid.dims
    }

    /// Sample type of the stored (or CPU-decoded) data.
    pub fn sample_type(&self) -> SampleType {
        self.levels[0].sample_type()
    }

    /// Level 0 samples.
    pub fn data(&self) -> &Samples {
        &self.levels[0]
    }

    /// Bytes held in memory by all levels (plus compressed blocks, if
    /// kept). Levels mapped from the file are not held: see
    /// [`Volume::bytes_mapped`].
    pub fn bytes_in_memory(&self) -> u64 {
        let dense: u64 = self
            .levels
            .iter()
            .filter(|l| !l.is_mapped())
            .map(|l| l.byte_len() as u64)
            .sum();
        dense + self.compressed.as_ref().map_or(0, |c| c.byte_len() as u64)
    }

    /// Bytes of levels that are views of a mapped file, read on demand
    /// through the page cache.
    pub fn bytes_mapped(&self) -> u64 {
        let mapped = self.levels.iter().filter(|l| l.is_mapped());
        mapped.map(|l| l.byte_len() as u64).sum()
    }

    /// Linear sample index of voxel (i, j, k), channel c, on level 0.
    #[inline]
    pub fn index(&self, i: u32, j: u32, k: u32, c: u8) -> usize {
        self.grid.dims.voxel_index(i, j, k) * self.channels as usize + c as usize
    }

    /// The value a shader would read for voxel (i,j,k) channel c: unorm in
    /// [0,1], snorm in [-1,1], floats and non-normalized integers as stored.
    #[inline]
    pub fn value(&self, i: u32, j: u32, k: u32, c: u8) -> f32 {
        self.levels[0].get(self.index(i, j, k, c), self.normalized)
    }

    /// Per-channel statistics of level 0, computed on first use and cached.
    pub fn stats(&self) -> &[ChannelStats] {
        self.stats
            .get_or_init(|| stats::compute(&self.levels[0], self.channels, self.normalized))
    }

    /// Drop cached statistics after the data was changed in place.
    pub fn invalidate_stats(&mut self) {
        self.stats = OnceLock::new();
    }

    /// Number of mip levels held, 1 when the file has none.
    pub fn mip_levels(&self) -> u32 {
        self.levels.len() as u32
    }
}
