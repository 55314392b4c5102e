//! The loaded volume and what is derived from it once, off the UI thread:
//! statistics, per-channel histograms, its name and where it came from.

use crate::analysis::{self, CheckOptions, Report};
use crate::formats::RawLayout;
use crate::volume::Volume;
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};
use std::time::SystemTime;

/// Bins per histogram.
pub const BINS: usize = 256;

/// Counts of one channel's finite values over `[lo, hi]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Histogram {
    /// Value at the left edge of bin 0.
    pub lo: f32,
    /// Value at the right edge of the last bin.
    pub hi: f32,
    /// Counts per bin.
    pub counts: Vec<u64>,
}

impl Histogram {
    /// Histogram of channel `c` of `vol` over its finite range.
    pub fn of(vol: &Volume, c: u8) -> Self {
        let st = vol.stats().get(c as usize).copied();
        let (lo, hi) = st
            .filter(|s| s.min.is_finite() && s.max.is_finite())
            .map_or((0.0, 1.0), |s| (s.min as f32, s.max as f32));
        let hi = if hi > lo { hi } else { lo + 1.0 };
        use rayon::prelude::*;
        let data = vol.data();
        let ch = vol.channels as usize;
        let scale = BINS as f32 / (hi - lo);
        // In parallel over runs of voxels, each converted in one go: a
        // 1 GiB volume took seconds sample by sample on one thread.
        const RUN: usize = 1 << 16;
        let voxels = data.len() / ch.max(1);
        let counts = (0..voxels.div_ceil(RUN))
            .into_par_iter()
            .fold(
                || (vec![0u64; BINS], Vec::new()),
                |(mut counts, mut run), r| {
                    let first = r * RUN;
                    let n = RUN.min(voxels - first);
                    run.resize(n * ch, 0.0f32);
                    data.read_run(first * ch, vol.normalized, &mut run);
                    for &x in run.iter().skip(c as usize).step_by(ch) {
                        if x.is_finite() {
                            let b = (((x - lo) * scale) as usize).min(BINS - 1);
                            counts[b] += 1;
                        }
                    }
                    (counts, run)
                },
            )
            .map(|(counts, _)| counts)
            .reduce(
                || vec![0u64; BINS],
                |mut a, b| {
                    for (x, y) in a.iter_mut().zip(b) {
                        *x += y;
                    }
                    a
                },
            );
        Self { lo, hi, counts }
    }
}

/// A volume on screen, with where it came from.
#[derive(Debug, Clone)]
pub struct Document {
    /// The volume.
    pub volume: Arc<Volume>,
    /// The file, or None for the built-in volume.
    pub path: Option<PathBuf>,
    /// Name shown in the title ("bonsai.nrrd", "default volume").
    pub name: String,
    /// Raw layout used to read it, kept for reloads.
    pub raw: Option<RawLayout>,
    /// Histogram per channel.
    pub histograms: Vec<Histogram>,
    /// File modification time when read, to notice changes on disk.
    pub modified: Option<SystemTime>,
    /// Seconds the load took.
    pub load_secs: f64,
    /// The checks report, filled in by a worker thread after the load so
    /// the UI never waits for it.
    pub checks: Arc<OnceLock<Report>>,
}

impl Document {
    /// The component shown of a file with more than 4 per voxel, and how
    /// many it has (from the loader's metadata); None for other files.
    pub fn components(&self) -> Option<(usize, usize)> {
        let get = |k: &str| {
            self.volume
                .metadata
                .iter()
                .find(|(key, _)| key == k)
                .and_then(|(_, v)| v.parse::<usize>().ok())
        };
        Some((get("component")?, get("components")?))
    }

    /// Half extents of the volume's box in the 3D view's units (the
    /// longest side is 1), as the view draws it.
    pub fn box_half(&self) -> [f32; 3] {
        let ext = self.volume.grid.extent();
        let m = ext.iter().cloned().fold(f64::MIN_POSITIVE, f64::max);
        ext.map(|e| (e / (2.0 * m)) as f32)
    }

    /// The component to load again on a reload (0 for most files).
    pub fn component(&self) -> usize {
        self.components().map_or(0, |(c, _)| c)
    }

    /// Wrap a volume, computing its statistics and histograms (slow for big
    /// volumes: call it off the UI thread).
    pub fn new(volume: Volume, path: Option<&Path>, raw: Option<RawLayout>) -> Self {
        let _ = volume.stats();
        let histograms = (0..volume.channels)
            .map(|c| Histogram::of(&volume, c))
            .collect();
        let name = path.and_then(|p| p.file_name()).map_or_else(
            || "default volume".to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        let modified = path.and_then(modified_time);
        let volume = Arc::new(volume);
        let checks = Arc::new(OnceLock::new());
        {
            let (v, slot) = (Arc::clone(&volume), Arc::clone(&checks));
            let spawned = std::thread::Builder::new()
                .name("volscope-checks".into())
                .spawn(move || {
                    let _ = slot.set(analysis::check(&v, &CheckOptions::default()));
                });
            if let Err(e) = spawned {
                log::warn!("checks not run: {e}");
            }
        }
        Self {
            volume,
            path: path.map(Path::to_path_buf),
            name,
            raw,
            histograms,
            modified,
            load_secs: 0.0,
            checks,
        }
    }

    /// Finite value range of channel `c` (0..1 when it has no finite value).
    /// The window (level, width) the file asks for: DICOM's "window"
    /// metadata, `center C width W`.
    pub fn file_window(&self) -> Option<(f32, f32)> {
        let (_, w) = self.volume.metadata.iter().find(|(k, _)| k == "window")?;
        let mut it = w.split_whitespace();
        let mut centre = None;
        let mut width = None;
        while let Some(word) = it.next() {
            match word {
                "center" => centre = it.next().and_then(|x| x.split('\\').next()?.parse().ok()),
                "width" => width = it.next().and_then(|x| x.split('\\').next()?.parse().ok()),
                _ => {}
            }
        }
        Some((centre?, width?))
    }

    pub fn range(&self, c: u8) -> (f32, f32) {
        self.histograms
            .get(c as usize)
            .map_or((0.0, 1.0), |h| (h.lo, h.hi))
    }
}

/// A file's modification time, if it can be read.
pub fn modified_time(p: &Path) -> Option<SystemTime> {
    std::fs::metadata(p).and_then(|m| m.modified()).ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Dims, Samples};

    #[test]
    fn histogram_counts_finite_values_only() {
        let data = vec![0.0, 1.0, 1.0, f32::NAN, 0.5, f32::INFINITY, 0.25, 0.75];
        let v = Volume::new(Dims::new(2, 2, 2), 1, Samples::F32(data.into())).unwrap();
        let h = Histogram::of(&v, 0);
        assert_eq!((h.lo, h.hi), (0.0, 1.0));
        assert_eq!(h.counts.iter().sum::<u64>(), 6);
        assert_eq!(h.counts[0], 1);
        assert_eq!(h.counts[BINS - 1], 2);
        let d = Document::new(v, None, None);
        assert_eq!(d.name, "default volume");
        assert_eq!(d.range(0), (0.0, 1.0));
    }
}
