//! Options every loader honours: the memory cap, raw layout flags, the frame
//! of a 4D file, and the slice-atlas layout.

use crate::volume::{Dims, SampleType};

/// Layout of a headerless raw file (from flags or from its name).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RawLayout {
    /// Voxel dimensions.
    pub dims: Dims,
    /// Sample type.
    pub sample_type: SampleType,
    /// Interleaved channels.
    pub channels: u8,
    /// Big-endian samples.
    pub big_endian: bool,
}

/// Layout of a 2D slice atlas (flipbook): `rows × cols` tiles, slices taken
/// row by row from the top left unless `column_major`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AtlasLayout {
    /// Tile rows.
    pub rows: u32,
    /// Tile columns.
    pub cols: u32,
    /// Slices used (≤ rows·cols; the rest of the tiles are padding).
    pub slices: Option<u32>,
    /// Tiles run down columns first.
    pub column_major: bool,
}

/// Options for [`super::load`].
#[derive(Debug, Clone)]
pub struct LoadOptions {
    /// Largest decoded volume accepted, in bytes.
    pub max_bytes: u64,
    /// Layout for raw files; without it the file name must carry one.
    pub raw: Option<RawLayout>,
    /// Which volume of a 4D file (time series) to take.
    pub frame: usize,
    /// Which component of a file with more than 4 per voxel (a DTI tensor,
    /// a DWI list) to take as the one channel.
    pub component: usize,
    /// Treat a PNG/EXR as a slice atlas with this layout.
    pub atlas: Option<AtlasLayout>,
    /// DICOM: the SeriesInstanceUID (or a unique prefix) to load where a
    /// folder holds several series.
    pub series: Option<String>,
    /// DICOM: put patient-identifying fields (name, ID, birth date...) in
    /// the volume's metadata. Off by default.
    pub show_phi: bool,
    /// Uncompressed level-0 data at least this many bytes is mapped from
    /// the file instead of read (raw files, uncompressed NIfTI, raw NRRD
    /// and binary MetaImage whose stored bytes are the samples: 8-bit or
    /// little-endian, unscaled): it is then read on demand and does
    /// not count against `max_bytes`, so a volume past memory opens. From
    /// `$VOLSCOPE_MAP_MIN` (K/M/G), else [`DEFAULT_MAP_MIN`].
    pub map_min: u64,
    /// VDB and NanoVDB: the grid to load, by name (the first of that
    /// name) or by 0-based index. Default: the first fog volume, else the
    /// first float grid.
    pub grid: Option<String>,
    /// VTK: the array to load by name. Default: the first point array,
    /// else the first cell array.
    pub array: Option<String>,
    /// HDF5: the dataset to load by path. Default: the largest dataset of
    /// three or more dimensions.
    pub dataset: Option<String>,
    /// Zarr over HTTP: a folder for fetched chunks, kept between runs
    /// (bounded to 2 GiB, oldest out first; `--cache DIR`, or
    /// `$VOLSCOPE_CACHE` for the viewer). None: memory only.
    pub cache: Option<std::path::PathBuf>,
    /// Zarr multiscale images: the level to open as the volume (0, the
    /// default, is full resolution; past the last is the coarsest). A viewer
    /// opens the coarsest first and refines.
    pub level: usize,
}

/// Level-0 data from this size on is mapped (see [`LoadOptions::map_min`]):
/// below it a private copy is cheap and isolates the volume from later
/// writes to the file.
pub const DEFAULT_MAP_MIN: u64 = 1 << 30;

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            max_bytes: default_memory_cap(),
            raw: None,
            frame: 0,
            component: 0,
            atlas: None,
            series: None,
            show_phi: false,
            map_min: std::env::var("VOLSCOPE_MAP_MIN")
                .ok()
                .and_then(|s| parse_size(&s))
                .unwrap_or(DEFAULT_MAP_MIN),
            grid: None,
            array: None,
            dataset: None,
            cache: std::env::var_os("VOLSCOPE_CACHE")
                .filter(|s| !s.is_empty())
                .map(std::path::PathBuf::from),
            level: 0,
        }
    }
}

impl LoadOptions {
    /// Fail with [`super::FormatError::TooLarge`] when `bytes` is over the cap.
    pub fn check_size(
        &self,
        what: impl FnOnce() -> String,
        bytes: Option<u64>,
    ) -> super::Result<u64> {
        match bytes {
            Some(b) if b <= self.max_bytes => Ok(b),
            Some(b) => Err(super::FormatError::TooLarge {
                what: what(),
                needed: b,
                cap: self.max_bytes,
            }),
            None => Err(super::FormatError::Invalid(format!(
                "{}: byte count overflows 64 bits",
                what()
            ))),
        }
    }
}

/// A line of /proc/meminfo (`MemTotal`, `MemAvailable`, …) in bytes.
pub fn meminfo_bytes(key: &str) -> Option<u64> {
    kb_field("/proc/meminfo", key)
}

/// A field of this process's /proc/self/status in bytes (`VmHWM`, the peak
/// resident set, or `VmRSS`); None off Linux.
pub fn status_bytes(key: &str) -> Option<u64> {
    kb_field("/proc/self/status", key)
}

/// The `key: N kB` line of a /proc file, in bytes.
fn kb_field(path: &str, key: &str) -> Option<u64> {
    let s = std::fs::read_to_string(path).ok()?;
    s.lines()
        .find(|l| l.strip_prefix(key).is_some_and(|r| r.starts_with(':')))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|kb| kb.parse::<u64>().ok())
        .map(|kb| kb * 1024)
}

/// Half of physical memory (from /proc/meminfo), or 4 GiB where unknown.
pub fn default_memory_cap() -> u64 {
    meminfo_bytes("MemTotal").map_or(4 << 30, |t| t / 2)
}

/// A size's number and the multiplier of its K/M/G/T suffix (powers of
/// 1024; none: bytes).
pub fn split_size_suffix(s: &str) -> Option<(&str, u64)> {
    let s = s.trim();
    Some(match s.chars().last()?.to_ascii_uppercase() {
        'K' => (&s[..s.len() - 1], 1u64 << 10),
        'M' => (&s[..s.len() - 1], 1 << 20),
        'G' => (&s[..s.len() - 1], 1 << 30),
        'T' => (&s[..s.len() - 1], 1 << 40),
        _ => (s, 1),
    })
}

/// Parse a size such as `8G`, `512M`, `1024` (bytes).
pub fn parse_size(s: &str) -> Option<u64> {
    let (num, mul) = split_size_suffix(s)?;
    num.trim().parse::<u64>().ok()?.checked_mul(mul)
}

/// Parse `64x64x32` (also with `X` or `,`).
pub fn parse_dims(s: &str) -> Option<Dims> {
    let v: Vec<u32> = s
        .split(['x', 'X', ','])
        .map(|p| p.trim().parse().ok())
        .collect::<Option<_>>()?;
    match v[..] {
        [w, h, d] => Some(Dims::new(w, h, d)),
        [w, h] => Some(Dims::new(w, h, 1)),
        _ => None,
    }
}
