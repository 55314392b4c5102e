//! Mirror symmetry across each axis and radial symmetry about the centre,
//! and the storage advice they allow (the chapter's octant trick: store one
//! octant and sample with mirror-once for 8× less memory).

use super::{field::quantum, Expect, Field, Finding, Severity};
use crate::volume::{ChannelSemantics, Volume};
use rayon::prelude::*;

/// Measured symmetry of the channels that can be mirrored.
#[derive(Debug, Clone, Default)]
pub struct Symmetry {
    /// Largest |v(p) − v(mirror(p))| per axis, over the checked channels.
    pub mirror_max: [f64; 3],
    /// RMS of the same.
    pub mirror_rms: [f64; 3],
    /// RMS deviation from the mean of each radial shell, over the value range.
    pub radial_rms: f64,
    /// The error allowed for "symmetric": one quantum, or 1e-4 of the range
    /// for floats.
    pub tolerance: f64,
    /// Which axes are symmetric within the tolerance.
    pub symmetric: [bool; 3],
}

impl Symmetry {
    /// How many times smaller the stored volume gets with mirror-once.
    pub fn saving(&self) -> u32 {
        1 << self.symmetric.iter().filter(|&&s| s).count()
    }
}

/// Channels whose values survive mirroring: all, except the vector
/// components of a vector volume (their sign would flip).
fn mirrorable(v: &Volume) -> Vec<u8> {
    match v.semantics {
        ChannelSemantics::Bx2Vector | ChannelSemantics::SnormVector => {
            if v.channels == 4 {
                vec![3]
            } else {
                vec![]
            }
        }
        _ => (0..v.channels).collect(),
    }
}

/// One slice's share of the mirror and radial sums.
struct Slice {
    max: [f64; 3],
    sums: [f64; 3],
    sum: Vec<f64>,
    sq: Vec<f64>,
    n: Vec<u64>,
}

impl Slice {
    fn new(bins: usize) -> Self {
        Self {
            max: [0.0; 3],
            sums: [0.0; 3],
            sum: vec![0.0; bins],
            sq: vec![0.0; bins],
            n: vec![0; bins],
        }
    }
}

/// Measure mirror and radial symmetry.
pub fn measure(v: &Volume) -> Symmetry {
    let chans = mirrorable(v);
    let mut s = Symmetry::default();
    if chans.is_empty() {
        return s;
    }
    let d = v.dims();
    let mut range: f64 = 0.0;
    let mut sums = [0.0f64; 3];
    let mut count = 0u64;
    let mut radial_num = 0.0;
    let mut radial_cnt = 0u64;
    // Slices in parallel, read a row at a time, and summed in slice order
    // so that the result does not depend on the threads.
    let (cx, cy, cz) = (
        (d.w as f64 - 1.0) / 2.0,
        (d.h as f64 - 1.0) / 2.0,
        (d.d as f64 - 1.0) / 2.0,
    );
    let rmax = (cx * cx + cy * cy + cz * cz).sqrt();
    let bins = (rmax * 2.0) as usize + 2;
    for &c in &chans {
        let f = Field::channel(v, c);
        range = range.max(f.range());
        let slices: Vec<Slice> = (0..d.d)
            .into_par_iter()
            .map(|k| mirror_slice(&f, k, bins, [cx, cy, cz]))
            .collect();
        let mut sum = vec![0.0; bins];
        let mut sq = vec![0.0; bins];
        let mut n = vec![0u64; bins];
        for sl in &slices {
            for (a, sum) in sums.iter_mut().enumerate() {
                s.mirror_max[a] = s.mirror_max[a].max(sl.max[a]);
                *sum += sl.sums[a];
            }
            for b in 0..bins {
                sum[b] += sl.sum[b];
                sq[b] += sl.sq[b];
                n[b] += sl.n[b];
            }
        }
        count += d.voxel_count().unwrap_or(0) as u64;
        for b in 0..bins {
            if n[b] > 1 {
                let m = sum[b] / n[b] as f64;
                radial_num += (sq[b] - n[b] as f64 * m * m).max(0.0);
                radial_cnt += n[b];
            }
        }
    }
    s.mirror_rms = sums.map(|x| (x / count.max(1) as f64).sqrt());
    s.radial_rms = (radial_num / radial_cnt.max(1) as f64).sqrt() / range.max(1e-12);
    s.tolerance = quantum(v).unwrap_or(1e-4 * range) * 1.0001;
    for a in 0..3 {
        s.symmetric[a] = s.mirror_max[a] <= s.tolerance;
    }
    s
}

/// Slice `k` of `f` against its mirror images along x, y and z, and its
/// radial shells (`bins` of half a voxel) about the geometric centre
/// `(cx, cy, cz)`.
fn mirror_slice(f: &Field, k: u32, bins: usize, [cx, cy, cz]: [f64; 3]) -> Slice {
    let d = f.dims;
    let mut sl = Slice::new(bins);
    let (mut row, mut ym, mut zm) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..d.h {
        f.row_into(j, k, &mut row);
        f.row_into(d.h - 1 - j, k, &mut ym);
        f.row_into(j, d.d - 1 - k, &mut zm);
        for (i, &x) in row.iter().enumerate() {
            let x = x as f64;
            let m = [row[row.len() - 1 - i] as f64, ym[i] as f64, zm[i] as f64];
            for (a, &y) in m.iter().enumerate() {
                let e = (x - y).abs();
                if e.is_finite() {
                    sl.max[a] = sl.max[a].max(e);
                    sl.sums[a] += e * e;
                }
            }
            // Radial shells of half a voxel about the
            // geometric centre.
            if x.is_finite() {
                let r =
                    ((i as f64 - cx).powi(2) + (j as f64 - cy).powi(2) + (k as f64 - cz).powi(2))
                        .sqrt();
                let b = (r * 2.0) as usize;
                sl.sum[b] += x;
                sl.sq[b] += x * x;
                sl.n[b] += 1;
            }
        }
    }
    sl
}

/// Findings from the measured symmetry.
pub fn findings(v: &Volume, s: &Symmetry, expect: Expect) -> Vec<Finding> {
    let mut out = Vec::new();
    if mirrorable(v).is_empty() {
        return out;
    }
    let axes: Vec<&str> = ["x", "y", "z"]
        .iter()
        .zip(s.symmetric)
        .filter(|(_, b)| *b)
        .map(|(a, _)| *a)
        .collect();
    let worst = s.mirror_max.iter().cloned().fold(0.0, f64::max);
    if !axes.is_empty() {
        let (what, factor) = match axes.len() {
            3 => ("one octant", 8),
            2 => ("one quadrant", 4),
            _ => ("one half", 2),
        };
        let err = ["x", "y", "z"]
            .iter()
            .zip(s.mirror_max)
            .zip(s.symmetric)
            .filter(|(_, b)| *b)
            .map(|((_, e), _)| e)
            .fold(0.0, f64::max);
        let even = v.dims().to_array().iter().all(|n| n % 2 == 0);
        out.push(
            Finding::new(
                "symmetry",
                Severity::Info,
                format!(
                    "mirror-symmetric in {} (max error {err:.3e})",
                    axes.join(", ")
                ),
                err,
                s.tolerance,
            )
            .advise(format!(
                "store {what} and sample with mirror-once: {factor}× smaller; error {err:.3e}{}",
                if even {
                    ""
                } else {
                    " (odd sizes keep the centre plane in the stored part)"
                }
            )),
        );
    } else if expect == Expect::Attenuation {
        out.push(
            Finding::new(
                "asymmetric",
                Severity::Info,
                format!(
                    "not mirror-symmetric: max mirror error x {:.3e}, y {:.3e}, z {:.3e}",
                    s.mirror_max[0], s.mirror_max[1], s.mirror_max[2]
                ),
                worst,
                s.tolerance,
            )
            .advise("a symmetric falloff baked off-centre loses the mirror-once saving: check the texel-centre offsets"),
        );
    }
    if s.radial_rms < 0.01 && expect == Expect::Attenuation {
        out.push(
            Finding::new(
                "radial",
                Severity::Info,
                format!("radially symmetric about the centre (shell RMS {:.2}% of range)", s.radial_rms * 100.0),
                s.radial_rms,
                0.01,
            )
            .advise("a radial falloff can also be a 1D texture indexed by distance, computed in the shader"),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Dims, Samples};

    fn sphere(n: u32, shift: f64) -> Volume {
        let mut d = Vec::new();
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let c = |x: u32| -1.0 + (2.0 * x as f64 + 1.0) / n as f64;
                    let r2 = (c(i) + shift).powi(2) + c(j).powi(2) + c(k).powi(2);
                    d.push((255.0 * (1.0 - r2).max(0.0)) as u8);
                }
            }
        }
        Volume::new(Dims::new(n, n, n), 1, Samples::U8(d.into())).unwrap()
    }

    #[test]
    fn centred_sphere_is_an_octant() {
        let v = sphere(16, 0.0);
        let s = measure(&v);
        assert_eq!(s.symmetric, [true, true, true]);
        assert_eq!(s.saving(), 8);
        let f = findings(&v, &s, Expect::Attenuation);
        assert!(f[0].advice.contains("8× smaller"), "{f:?}");
    }

    #[test]
    fn shifted_sphere_is_symmetric_only_in_y_and_z() {
        let v = sphere(16, 1.0 / 16.0);
        let s = measure(&v);
        assert_eq!(s.symmetric, [false, true, true]);
        assert!(s.mirror_max[0] > 5.0 / 255.0);
    }
}
