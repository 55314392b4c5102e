//! Differences between two volumes: per-channel max, RMS and PSNR, a
//! histogram of the differences, and the slices where they are largest.

use super::Field;
use crate::volume::Volume;
use serde::{Deserialize, Serialize};

/// Why two volumes cannot be compared.
#[derive(Debug, thiserror::Error)]
pub enum DiffError {
    /// Different grids.
    #[error("dimensions differ: {0} vs {1}")]
    Dims(String, String),
    /// Different channel counts.
    #[error("channel counts differ: {0} vs {1}")]
    Channels(u8, u8),
}

/// Differences of one channel.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ChannelDiff {
    /// Largest |a − b|.
    pub max: f64,
    /// Root mean square of a − b.
    pub rms: f64,
    /// 20·log10(peak / RMS), peak being the larger of the two value ranges
    /// (∞ when identical).
    pub psnr: f64,
    /// Where the largest difference is.
    pub worst_voxel: [u32; 3],
    /// Counts of |a − b| in decades: 0, (0,1e-6], (1e-6,1e-5] … (1e-1, ∞).
    pub histogram: Vec<u64>,
    /// Samples where exactly one side is NaN or Inf.
    pub nonfinite_mismatch: u64,
}

/// The comparison of two volumes.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DiffReport {
    /// Per channel.
    pub channels: Vec<ChannelDiff>,
    /// z slices ordered by their largest difference, worst first (at most 8).
    pub worst_slices: Vec<u32>,
    /// |a − b| per voxel, the largest over the channels (for heat maps).
    #[serde(skip)]
    pub magnitude: Vec<f64>,
}

/// Compare `a` and `b` voxel by voxel, as the shader reads them.
pub fn diff(a: &Volume, b: &Volume) -> Result<DiffReport, DiffError> {
    if a.dims() != b.dims() {
        return Err(DiffError::Dims(a.dims().to_string(), b.dims().to_string()));
    }
    if a.channels != b.channels {
        return Err(DiffError::Channels(a.channels, b.channels));
    }
    let d = a.dims();
    let n = d.voxel_count().unwrap_or(0);
    let mut magnitude = vec![0.0f64; n];
    let mut channels = Vec::new();
    for c in 0..a.channels {
        let fa = Field::channel(a, c);
        let fb = Field::channel(b, c);
        let peak = fa.range().max(fb.range());
        let (mut max, mut sq, mut worst, mut mism) = (0.0f64, 0.0f64, 0usize, 0u64);
        let mut hist = vec![0u64; 7];
        for (i, (x, y)) in fa.values().zip(fb.values()).enumerate() {
            if x.is_finite() != y.is_finite() {
                mism += 1;
                continue;
            }
            if !x.is_finite() {
                continue;
            }
            let e = (x - y).abs();
            sq += e * e;
            if e > max {
                max = e;
                worst = i;
            }
            magnitude[i] = magnitude[i].max(e);
            let b = if e == 0.0 {
                0
            } else {
                ((e.log10() + 7.0).ceil().clamp(1.0, 6.0)) as usize
            };
            hist[b] += 1;
        }
        let rms = (sq / n.max(1) as f64).sqrt();
        channels.push(ChannelDiff {
            max,
            rms,
            psnr: if rms == 0.0 {
                f64::INFINITY
            } else {
                20.0 * (peak / rms).log10()
            },
            worst_voxel: fa.ijk(worst),
            histogram: hist,
            nonfinite_mismatch: mism,
        });
    }
    let per = (d.w * d.h) as usize;
    let mut slices: Vec<(f64, u32)> = (0..d.d)
        .map(|k| {
            let m = magnitude[k as usize * per..(k as usize + 1) * per]
                .iter()
                .cloned()
                .fold(0.0, f64::max);
            (m, k)
        })
        .filter(|s| s.0 > 0.0)
        .collect();
    slices.sort_by(|x, y| y.0.total_cmp(&x.0));
    Ok(DiffReport {
        channels,
        worst_slices: slices.iter().take(8).map(|s| s.1).collect(),
        magnitude,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Dims, Samples};

    #[test]
    fn one_changed_voxel_is_found() {
        let a: Vec<u8> = (0..64).map(|i| i as u8).collect();
        let mut b = a.clone();
        b[1 + 4 * 2 + 16 * 3] += 51;
        let d = Dims::new(4, 4, 4);
        let va = Volume::new(d, 1, Samples::U8(a.into())).unwrap();
        let vb = Volume::new(d, 1, Samples::U8(b.into())).unwrap();
        let r = diff(&va, &vb).unwrap();
        assert!((r.channels[0].max - 0.2).abs() < 1e-6);
        assert_eq!(r.channels[0].worst_voxel, [1, 2, 3]);
        assert_eq!(r.worst_slices, vec![3]);
        assert_eq!(r.channels[0].histogram[0], 63);
        let rms = (0.2f64 * 0.2 / 64.0).sqrt();
        assert!((r.channels[0].rms - rms).abs() < 1e-6);
        assert!(diff(
            &va,
            &Volume::new(Dims::new(4, 4, 2), 2, Samples::U8(vec![0; 64].into())).unwrap()
        )
        .is_err());
    }
}
