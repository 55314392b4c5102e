//! Noise checks: drift of slice statistics, the radial power spectrum
//! (octave content and aliasing) and lattice artefacts.

use super::{Field, Finding, Severity};
use crate::volume::{Dims, Volume};
use rustfft::{num_complex::Complex, FftPlanner};

/// Drift larger than this many global standard deviations across the
/// volume, with a clear linear trend (r² ≥ 0.8), is reported.
pub const DRIFT_LIMIT: f64 = 0.5;
/// Share of non-DC energy at wavelengths under 4 voxels above which mips and
/// trilinear filtering alias or wash out detail.
pub const ALIAS_LIMIT: f64 = 0.10;
/// A lattice residue whose mean third difference is this many times that of
/// its two neighbouring residues is an artefact: a cubic fade (or linear
/// interpolation) puts a jump there, while improved noise's quintic fade
/// stays near 1.
pub const LATTICE_LIMIT: f64 = 1.8;

/// All noise findings.
pub fn check(v: &Volume) -> Vec<Finding> {
    let f = Field::mean_of_channels(v);
    let mut out = vec![drift(&f)];
    out.push(spectrum(&f));
    if let Some(l) = lattice(&f) {
        out.push(l);
    }
    out
}

fn drift(f: &Field) -> Finding {
    let d = f.dims;
    let per = (d.w * d.h) as usize;
    let means: Vec<f64> = (0..d.d as usize)
        .map(|k| (k * per..(k + 1) * per).map(|i| f.get(i)).sum::<f64>() / per as f64)
        .collect();
    let stds: Vec<f64> = (0..d.d as usize)
        .map(|k| {
            let m = means[k];
            ((k * per..(k + 1) * per)
                .map(|i| (f.get(i) - m).powi(2))
                .sum::<f64>()
                / per as f64)
                .sqrt()
        })
        .collect();
    let n = means.len() as f64;
    let gm = f.values().sum::<f64>() / f.len() as f64;
    let gs = (f.values().map(|x| (x - gm).powi(2)).sum::<f64>() / f.len() as f64)
        .sqrt()
        .max(1e-300);
    let zm = (n - 1.0) / 2.0;
    let sxy: f64 = means
        .iter()
        .enumerate()
        .map(|(k, m)| (k as f64 - zm) * (m - gm))
        .sum();
    let sxx: f64 = (0..means.len())
        .map(|k| (k as f64 - zm).powi(2))
        .sum::<f64>()
        .max(1e-300);
    let syy: f64 = means
        .iter()
        .map(|m| (m - gm).powi(2))
        .sum::<f64>()
        .max(1e-300);
    let slope = sxy / sxx;
    let r2 = sxy * sxy / (sxx * syy);
    let change = slope.abs() * (n - 1.0) / gs;
    let (smin, smax) = stds
        .iter()
        .fold((f64::MAX, 0.0f64), |(a, b), &s| (a.min(s), b.max(s)));
    let bad = change > DRIFT_LIMIT && r2 >= 0.8;
    Finding::new(
        "noise-drift",
        if bad { Severity::Warn } else { Severity::Info },
        format!(
            "slice mean drifts {change:.2} σ over z (r² {r2:.2}); slice std {smin:.4} … {smax:.4}"
        ),
        change,
        DRIFT_LIMIT,
    )
    .advise(if bad {
        "the noise has a trend along z: check the z coordinate passed to the noise function"
    } else {
        "no trend along z"
    })
}

/// In-place 3D FFT of a crop of at most 64 voxels per axis.
fn power(f: &Field) -> (Dims, Vec<f64>) {
    let n = f.dims.to_array().map(|x| x.min(64));
    let d = Dims::new(n[0], n[1], n[2]);
    let mean = f.values().sum::<f64>() / f.len() as f64;
    let mut buf: Vec<Complex<f64>> = Vec::with_capacity(d.voxel_count().unwrap_or(0));
    for k in 0..d.d {
        for j in 0..d.h {
            for i in 0..d.w {
                buf.push(Complex::new(f.at(i, j, k) - mean, 0.0));
            }
        }
    }
    let mut planner = FftPlanner::new();
    let strides = [1usize, d.w as usize, (d.w * d.h) as usize];
    for axis in 0..3 {
        let len = n[axis] as usize;
        if len < 2 {
            continue;
        }
        let fft = planner.plan_fft_forward(len);
        let mut line = vec![Complex::new(0.0, 0.0); len];
        let total = buf.len();
        for start in 0..total {
            // Each line starts where the axis index is 0.
            if !(start / strides[axis]).is_multiple_of(len) {
                continue;
            }
            for (t, l) in line.iter_mut().enumerate() {
                *l = buf[start + t * strides[axis]];
            }
            fft.process(&mut line);
            for (t, l) in line.iter().enumerate() {
                buf[start + t * strides[axis]] = *l;
            }
        }
    }
    (d, buf.iter().map(|c| c.norm_sqr()).collect())
}

fn spectrum(f: &Field) -> Finding {
    let (d, p) = power(f);
    let n = d.to_array();
    // Octave bands in cycles per voxel: [0.25, ∞) is the top octave
    // (wavelengths under 4 voxels), then [0.125, 0.25), ...
    let mut bands = [0.0f64; 6];
    let mut total = 0.0;
    for (idx, &e) in p.iter().enumerate() {
        let i = idx % n[0] as usize;
        let j = (idx / n[0] as usize) % n[1] as usize;
        let k = idx / (n[0] * n[1]) as usize;
        let fr = |x: usize, m: u32| {
            let m = m as usize;
            let s = if x <= m / 2 {
                x as f64
            } else {
                x as f64 - m as f64
            };
            s / m as f64
        };
        let fq = (fr(i, n[0]).powi(2) + fr(j, n[1]).powi(2) + fr(k, n[2]).powi(2)).sqrt();
        if fq == 0.0 {
            continue;
        }
        total += e;
        let b = ((0.5 / fq).log2().floor().max(0.0) as usize).min(5);
        bands[b] += e;
    }
    let share = bands.map(|b| b / total.max(1e-300));
    let alias = share[0];
    let bad = alias > ALIAS_LIMIT;
    Finding::new(
        "noise-spectrum",
        if bad { Severity::Warn } else { Severity::Info },
        format!(
            "energy by wavelength: <4 vox {:.1}%, 4–8 {:.1}%, 8–16 {:.1}%, 16–32 {:.1}%, 32–64 {:.1}%, ≥64 {:.1}%",
            share[0] * 100.0,
            share[1] * 100.0,
            share[2] * 100.0,
            share[3] * 100.0,
            share[4] * 100.0,
            share[5] * 100.0
        ),
        alias,
        ALIAS_LIMIT,
    )
    .advise(if bad {
        "octaves finer than 4 voxels alias: drop the top octave or raise the resolution"
    } else {
        "octave content is resolved by the grid"
    })
}

/// Third differences straddling each half-integer position, averaged by
/// position modulo a candidate lattice period: a cubic-fade or linearly
/// interpolated lattice puts a jump there.
fn lattice(f: &Field) -> Option<Finding> {
    let n = f.dims.to_array();
    // (ratio, axis, period) for every axis and candidate period.
    let mut found: Vec<(f64, usize, u32)> = Vec::new();
    for axis in 0..3 {
        let len = n[axis] as usize;
        if len < 16 {
            continue;
        }
        // mean |D3| at half-integer position t + 0.5, t = 1..len-3
        let mut d3 = vec![0.0f64; len];
        let mut cnt = vec![0u64; len];
        let d = f.dims;
        for k in 0..d.d {
            for j in 0..d.h {
                for i in 0..d.w {
                    let p = [i, j, k];
                    let t = p[axis] as usize;
                    if t < 1 || t + 2 >= len {
                        continue;
                    }
                    let at = |o: i64| {
                        let mut q = p;
                        q[axis] = (t as i64 + o) as u32;
                        f.at(q[0], q[1], q[2])
                    };
                    let x = at(2) - 3.0 * at(1) + 3.0 * at(0) - at(-1);
                    if x.is_finite() {
                        d3[t] += x.abs();
                        cnt[t] += 1;
                    }
                }
            }
        }
        for period in [4u32, 8, 16, 32, 64] {
            let p = period as usize;
            if p * 2 > len {
                continue;
            }
            let mut res = vec![(0.0f64, 0u64); p];
            for t in 1..len.saturating_sub(2) {
                res[t % p].0 += d3[t];
                res[t % p].1 += cnt[t];
            }
            let means: Vec<f64> = res
                .iter()
                .map(|r| if r.1 > 0 { r.0 / r.1 as f64 } else { 0.0 })
                .collect();
            // A curvature jump is confined to the one residue straddling the
            // lattice plane; a smooth fade changes |D3| gradually, so its
            // peak residue is close to its two neighbours.
            let (at, &peak) = means.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1))?;
            let beside = (means[(at + p - 1) % p] + means[(at + 1) % p]) / 2.0;
            let ratio = peak / beside.max(1e-300);
            found.push((ratio, axis, period));
        }
    }
    // Multiples of the lattice period peak too (and a little higher, being
    // noisier): take the smallest period that comes close to the best.
    let top = found.iter().map(|f| f.0).fold(0.0, f64::max);
    let (ratio, axis, period) = found
        .iter()
        .filter(|f| f.0 >= 0.75 * top)
        .min_by_key(|f| f.2)
        .copied()?;
    let bad = ratio > LATTICE_LIMIT;
    Some(
        Finding::new(
            "lattice",
            if bad { Severity::Warn } else { Severity::Info },
            format!(
                "third differences peak {ratio:.1}× their neighbours every {period} voxels along {}",
                ["x", "y", "z"][axis]
            ),
            ratio,
            LATTICE_LIMIT,
        )
        .advise(if bad {
            "curvature jumps at the noise lattice: use improved noise's quintic fade 6t⁵ − 15t⁴ + 10t³ instead of 3t² − 2t³"
        } else {
            "no lattice artefacts"
        }),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::Samples;

    fn hash(i: i64, j: i64, k: i64) -> f64 {
        let mut h =
            (i.wrapping_mul(73856093) ^ j.wrapping_mul(19349663) ^ k.wrapping_mul(83492791)) as u64;
        h ^= h >> 13;
        h = h.wrapping_mul(0x5bd1e995);
        h ^= h >> 15;
        (h % 10007) as f64 / 10007.0
    }

    /// Value noise on a lattice of `cell` voxels, with either fade.
    fn value_noise(n: u32, cell: f64, quintic: bool) -> Volume {
        let fade = |t: f64| {
            if quintic {
                t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
            } else {
                t * t * (3.0 - 2.0 * t)
            }
        };
        let mut d = Vec::new();
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let p = [i, j, k].map(|x| (x as f64 + 0.5) / cell);
                    let b = p.map(|x| x.floor());
                    let t = [0, 1, 2].map(|a| fade(p[a] - b[a]));
                    let mut v = 0.0;
                    for c in 0..8 {
                        let o = [c & 1, (c >> 1) & 1, (c >> 2) & 1];
                        let w: f64 = (0..3)
                            .map(|a| if o[a] == 1 { t[a] } else { 1.0 - t[a] })
                            .product();
                        v += w * hash(
                            b[0] as i64 + o[0] as i64,
                            b[1] as i64 + o[1] as i64,
                            b[2] as i64 + o[2] as i64,
                        );
                    }
                    d.push(v as f32);
                }
            }
        }
        Volume::new(Dims::new(n, n, n), 1, Samples::F32(d.into())).unwrap()
    }

    #[test]
    fn cubic_fade_shows_lattice_and_quintic_does_not() {
        let cubic = check(&value_noise(32, 8.0, false));
        let l = cubic.iter().find(|f| f.id == "lattice").unwrap();
        assert_eq!(l.severity, Severity::Warn, "{l:?}");
        assert!(l.message.contains("every 8 voxels"), "{l:?}");
        let quintic = check(&value_noise(32, 8.0, true));
        let l = quintic.iter().find(|f| f.id == "lattice").unwrap();
        assert_eq!(l.severity, Severity::Info, "{l:?}");
    }

    #[test]
    fn white_noise_aliases_and_smooth_noise_does_not() {
        let n = 32u32;
        let d: Vec<f32> = (0..n * n * n)
            .map(|i| hash(i as i64, 1, 2) as f32)
            .collect();
        let white = check(&Volume::new(Dims::new(n, n, n), 1, Samples::F32(d.into())).unwrap());
        assert_eq!(
            white
                .iter()
                .find(|f| f.id == "noise-spectrum")
                .unwrap()
                .severity,
            Severity::Warn
        );
        let smooth = check(&value_noise(32, 8.0, true));
        assert_eq!(
            smooth
                .iter()
                .find(|f| f.id == "noise-spectrum")
                .unwrap()
                .severity,
            Severity::Info
        );
    }

    #[test]
    fn a_trend_along_z_is_drift() {
        let n = 16u32;
        let mut v = value_noise(n, 4.0, true);
        if let Samples::F32(d) = &mut v.levels[0] {
            for (i, x) in d.iter_mut().enumerate() {
                *x += (i / (n * n) as usize) as f32 * 0.05;
            }
        }
        v.invalidate_stats();
        assert_eq!(drift(&Field::channel(&v, 0)).severity, Severity::Warn);
        assert_eq!(
            drift(&Field::channel(&value_noise(n, 4.0, true), 0)).severity,
            Severity::Info
        );
    }
}
