//! Tileability: the seam between opposite faces as a repeat sampler sees it,
//! against the differences between interior neighbours.

use super::{Expect, Field, Finding, Severity};
use crate::volume::Volume;

/// A seam up to this many times the differences beside it still tiles: a
/// smooth signal's neighbouring differences vary by much less than this, and
/// a real seam (a jump) is many times larger.
pub const SEAM_RATIO: f64 = 1.5;

/// Seam over interior ratio along each axis: mean |v(last) − v(first)|
/// over the mean of the two interior differences beside the seam
/// (|v(last−1) − v(last)| and |v(first) − v(first+1)|). Comparing with the
/// neighbours of the seam, not the whole interior, keeps a smooth periodic
/// signal whose seam falls on a steep part at a ratio near 1.
pub fn seam_ratios(f: &Field) -> [f64; 3] {
    let d = f.dims;
    let n = d.to_array();
    let mut out = [0.0; 3];
    for (a, o) in out.iter_mut().enumerate() {
        if n[a] < 3 {
            *o = f64::NAN;
            continue;
        }
        let (mut seam, mut inner, mut cnt) = (0.0, 0.0, 0u64);
        for k in 0..d.d {
            for j in 0..d.h {
                for i in 0..d.w {
                    let p = [i, j, k];
                    if p[a] != 0 {
                        continue;
                    }
                    let at = |t: u32| {
                        let mut q = p;
                        q[a] = t;
                        f.at(q[0], q[1], q[2])
                    };
                    let last = n[a] - 1;
                    let s = (at(last) - at(0)).abs();
                    let e = ((at(last - 1) - at(last)).abs() + (at(0) - at(1)).abs()) / 2.0;
                    if s.is_finite() && e.is_finite() {
                        seam += s;
                        inner += e;
                        cnt += 1;
                    }
                }
            }
        }
        let _ = cnt;
        *o = if inner > 0.0 {
            seam / inner
        } else if seam > 0.0 {
            f64::INFINITY
        } else {
            1.0
        };
    }
    out
}

/// The tileability finding.
pub fn check(v: &Volume, expect: Expect) -> Vec<Finding> {
    let f = Field::mean_of_channels(v);
    let r = seam_ratios(&f);
    let names = ["x", "y", "z"];
    let tiles: Vec<&str> = (0..3)
        .filter(|&a| r[a] <= SEAM_RATIO)
        .map(|a| names[a])
        .collect();
    let not: Vec<(usize, f64)> = (0..3)
        .filter(|&a| r[a].is_nan() || r[a] > SEAM_RATIO)
        .map(|a| (a, r[a]))
        .collect();
    let worst = r
        .iter()
        .cloned()
        .filter(|x| !x.is_nan())
        .fold(0.0, f64::max);
    let message = match (tiles.is_empty(), not.is_empty()) {
        (_, true) => format!("tiles in x, y and z (worst seam {worst:.2}× interior)"),
        (true, _) => format!(
            "does not tile in any axis (seams {:.1}×, {:.1}×, {:.1}× interior)",
            r[0], r[1], r[2]
        ),
        _ => format!(
            "tiles in {}, not in {} (seam {:.1}× interior)",
            tiles.join(" and "),
            not.iter()
                .map(|(a, _)| names[*a])
                .collect::<Vec<_>>()
                .join(" and "),
            not.iter().map(|(_, x)| *x).fold(0.0, f64::max)
        ),
    };
    let severity = if expect == Expect::Noise && !not.is_empty() {
        Severity::Warn
    } else {
        Severity::Info
    };
    let advice = if !not.is_empty() {
        "with repeat addressing the seam shows as a line: bake with a periodic lattice (noise wrapping at the volume's period), or use clamp"
    } else {
        "safe to sample with repeat addressing"
    };
    vec![Finding::new("tiling", severity, message, worst, SEAM_RATIO).advise(advice)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Dims, Samples};

    #[test]
    fn periodic_field_tiles_and_a_ramp_does_not() {
        let n = 32;
        let tau = std::f32::consts::TAU;
        let mut per = Vec::new();
        let mut ramp = Vec::new();
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let s = |x: u32| (tau * x as f32 / n as f32).sin();
                    per.push(0.5 + 0.15 * (s(i) + s(j) + s(k)));
                    ramp.push(0.5 + 0.15 * (s(i) + s(j)) + k as f32 / 100.0);
                }
            }
        }
        let d = Dims::new(n, n, n);
        let v = Volume::new(d, 1, Samples::F32(per.into())).unwrap();
        let f = check(&v, Expect::Noise);
        assert_eq!(f[0].severity, Severity::Info, "{f:?}");
        let v = Volume::new(d, 1, Samples::F32(ramp.into())).unwrap();
        let f = check(&v, Expect::Noise);
        assert_eq!(f[0].severity, Severity::Warn);
        assert!(
            f[0].message.starts_with("tiles in x and y, not in z"),
            "{}",
            f[0].message
        );
    }
}
