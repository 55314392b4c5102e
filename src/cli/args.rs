//! Arguments shared by every command that reads a volume.

use crate::formats::{options, AtlasLayout, LoadOptions, RawLayout};
use crate::volume::{SampleType, Volume};
use anyhow::{anyhow, Result};
use clap::Args;
use std::path::PathBuf;

/// A volume to read, with the flags raw files and atlases need.
#[derive(Args, Debug, Clone)]
pub struct InputArgs {
    /// The volume: a file, or a folder of slices.
    pub file: PathBuf,
    /// Raw: dimensions, e.g. 64x64x64.
    #[arg(long)]
    pub dims: Option<String>,
    /// Raw: sample type (u8, i8, u16, i16, f16, f32; uint8, float32... too).
    #[arg(long = "type")]
    pub sample_type: Option<String>,
    /// Raw: interleaved channels per voxel (default: from the name, else 1).
    #[arg(long)]
    pub channels: Option<u8>,
    /// Raw: byte order (little or big).
    #[arg(long, default_value = "little")]
    pub endian: String,
    /// Refuse volumes larger than this (bytes, or with K/M/G/T). Default: half of RAM.
    #[arg(long)]
    pub max_memory: Option<String>,
    /// 4D files: which volume of the series to load (0-based).
    #[arg(long, default_value_t = 0)]
    pub frame: usize,
    /// Files with more than 4 components per voxel (DTI tensors, DWI
    /// lists): which component to load (0-based).
    #[arg(long, default_value_t = 0)]
    pub component: usize,
    /// Read a PNG/EXR as a slice atlas of ROWSxCOLS tiles.
    #[arg(long)]
    pub atlas: Option<String>,
    /// Atlas: number of slices (default rows·cols).
    #[arg(long = "atlas-slices")]
    pub slices: Option<u32>,
    /// Atlas: tiles run down columns first.
    #[arg(long)]
    pub column_major: bool,
    /// DICOM: the SeriesInstanceUID to load where a folder holds several
    /// series (a unique prefix will do).
    #[arg(long)]
    pub series: Option<String>,
    /// DICOM: show patient-identifying fields (name, ID, birth date...).
    #[arg(long)]
    pub show_phi: bool,
    /// VDB/NanoVDB: the grid to load, by name (the first of that name) or
    /// 0-based index (`info` lists them). Default: the first fog volume,
    /// else the first float grid.
    #[arg(long)]
    pub grid: Option<String>,
    /// VTK: the point or cell array to load by name. Default: the first
    /// point array, else the first cell array.
    #[arg(long)]
    pub array: Option<String>,
    /// HDF5: the dataset to load by path (`info` lists them). Default: the
    /// largest dataset of three or more dimensions.
    #[arg(long)]
    pub dataset: Option<String>,
    /// Zarr over HTTP: keep fetched chunks in DIR between runs (up to
    /// 2 GiB, oldest first out). Without it they are kept in memory only.
    #[arg(long, value_name = "DIR")]
    pub cache: Option<std::path::PathBuf>,
    /// OME-Zarr: the multiscale level to open (0, full resolution, by
    /// default; `info` lists the levels). A level past the last opens the
    /// coarsest.
    #[arg(long, default_value_t = 0)]
    pub level: usize,
}

impl InputArgs {
    /// Loader options from the flags.
    pub fn load_options(&self) -> Result<LoadOptions> {
        let mut o = LoadOptions::default();
        if let Some(m) = &self.max_memory {
            o.max_bytes =
                options::parse_size(m).ok_or_else(|| anyhow!("--max-memory {m}: not a size"))?;
        }
        o.frame = self.frame;
        o.component = self.component;
        o.series = self.series.clone();
        o.show_phi = self.show_phi;
        o.grid = self.grid.clone();
        o.array = self.array.clone();
        o.dataset = self.dataset.clone();
        o.cache = self.cache.clone();
        o.level = self.level;
        if self.dims.is_some() || self.sample_type.is_some() || self.channels.is_some() {
            // Flags override what the name says, each on its own.
            let named = crate::formats::raw::layout_from_name(&self.file);
            let dims = match self.dims.as_deref() {
                Some(d) => {
                    options::parse_dims(d).ok_or_else(|| anyhow!("--dims {d}: expected WxHxD"))?
                }
                None => named.map(|l| l.dims).ok_or_else(|| {
                    anyhow!("--type and --channels need --dims too (the file name gives none)")
                })?,
            };
            let sample_type = match self.sample_type.as_deref() {
                Some(t) => SampleType::parse(t)
                    .ok_or_else(|| anyhow!("--type {t}: expected u8, i8, u16, i16, f16 or f32"))?,
                None => named.map_or(SampleType::U8, |l| l.sample_type),
            };
            let channels = self
                .channels
                .unwrap_or_else(|| named.map_or(1, |l| l.channels));
            let big_endian = match self.endian.to_ascii_lowercase().as_str() {
                "little" | "le" => false,
                "big" | "be" => true,
                e => return Err(anyhow!("--endian {e}: expected little or big")),
            };
            o.raw = Some(RawLayout {
                dims,
                sample_type,
                channels,
                big_endian,
            });
        }
        if let Some(a) = &self.atlas {
            let d =
                options::parse_dims(a).ok_or_else(|| anyhow!("--atlas {a}: expected ROWSxCOLS"))?;
            o.atlas = Some(AtlasLayout {
                rows: d.w,
                cols: d.h,
                slices: self.slices,
                column_major: self.column_major,
            });
        }
        Ok(o)
    }

    /// Load the volume (errors name the file).
    pub fn load(&self) -> Result<Volume> {
        let o = self.load_options()?;
        Ok(crate::formats::load(&self.file, &o)?)
    }
}
