//! Attenuation falloff: where the centre is, whether values fall
//! monotonically away from it, and whether the borders reach zero.

use super::{field::quantum, Field, Finding, Severity};
use crate::volume::Volume;

/// A centre this far (in voxels) from the volume's centre counts as offset:
/// a quarter voxel is well above what quantization moves a centroid, and
/// half a voxel (texel corners sampled instead of centres) is the mistake.
pub const CENTRE_TOLERANCE: f64 = 0.25;
/// Share of voxels allowed to rise away from the centre.
pub const MONOTONIC_TOLERANCE: f64 = 0.01;
/// Border values above this share of the maximum are a warning; a sphere
/// touching the faces (the chapter's) leaves about 6%.
pub const EDGE_WARN: f64 = 0.10;

/// The attenuation channel: A when there are four channels, else R.
fn attenuation_channel(v: &Volume) -> u8 {
    if v.channels == 4 {
        3
    } else {
        0
    }
}

/// The centre of the falloff: the mean position of the voxels within
/// `step` of the maximum. An even-sized centred ball has its 8 central
/// voxels tied, so their mean is the true centre; a ball baked half a texel
/// off has one top voxel, half a voxel away from it.
pub fn peak_centre(f: &Field, step: f64) -> [f64; 3] {
    let max = f
        .values()
        .filter(|x| x.is_finite())
        .fold(f64::MIN, f64::max);
    let mut c = [0.0; 3];
    let mut n = 0.0;
    for (idx, x) in f.values().enumerate() {
        if x.is_finite() && x >= max - step {
            let p = f.ijk(idx);
            for a in 0..3 {
                c[a] += p[a] as f64;
            }
            n += 1.0;
        }
    }
    c.map(|x| x / f64::max(n, 1.0))
}

/// Falloff findings.
pub fn check(v: &Volume) -> Vec<Finding> {
    let f = Field::channel(v, attenuation_channel(v));
    let d = f.dims;
    let mut out: Vec<Finding> = Vec::new();
    let centre = [d.w, d.h, d.d].map(|n| (n as f64 - 1.0) / 2.0);
    let q = quantum(v).unwrap_or(1e-6 * f.range());
    let c = peak_centre(&f, q * 1.0001);
    let n3 = d.to_array();
    // A peak on the first voxel of an axis is a mirror plane: the volume is
    // a half (or octant) meant for mirror-once, and its face there is not a
    // border.
    let mirrored: [bool; 3] = [0, 1, 2].map(|a| c[a] < 0.5 && n3[a] > 1);
    centre_findings(c, centre, mirrored, &mut out);
    out.extend(monotonic(&f, c, q));
    out.extend(border(&f, mirrored, q));
    out
}

/// "mirror-part" where the peak `c` sits on the first voxel of an axis,
/// "centre-offset" where it is off the volume's `centre` on the others.
fn centre_findings(c: [f64; 3], centre: [f64; 3], mirrored: [bool; 3], out: &mut Vec<Finding>) {
    let off = [0, 1, 2].map(|a| if mirrored[a] { 0.0 } else { c[a] - centre[a] });
    let worst = off.iter().map(|x| x.abs()).fold(0.0, f64::max);
    if mirrored.iter().any(|&m| m) {
        let axes: Vec<&str> = (0..3)
            .filter(|&a| mirrored[a])
            .map(|a| ["x", "y", "z"][a])
            .collect();
        out.push(
            Finding::new(
                "mirror-part",
                Severity::Info,
                format!(
                    "the falloff peaks on the first voxel along {}: a part meant for mirror-once",
                    axes.join(", ")
                ),
                axes.len() as f64,
                0.0,
            )
            .advise("sample with mirror-once on those axes; texel i then sits at |x| = (i + 0.5)/N of the full volume"),
        );
    }
    if worst > CENTRE_TOLERANCE {
        out.push(
            Finding::new(
                "centre-offset",
                Severity::Warn,
                format!(
                    "the falloff is centred at ({:.2}, {:.2}, {:.2}), off the volume centre by ({:+.2}, {:+.2}, {:+.2}) voxels",
                    c[0], c[1], c[2], off[0], off[1], off[2]
                ),
                worst,
                CENTRE_TOLERANCE,
            )
            .at(c.map(|x| x.round().max(0.0) as u32))
            .advise(if (worst - 0.5).abs() < 0.15 {
                "half a texel off: sample at texel centres, x = −1 + 1/N + i·2/N, not at −1 + i·2/N"
            } else {
                "the falloff is not centred: if it should be, check the offsets in the baking loop"
            }),
        );
    }
}

/// "non-monotonic" where too many voxels (above the quantum `q`) are
/// brighter than their neighbour toward the peak `c`.
fn monotonic(f: &Field, c: [f64; 3], q: f64) -> Option<Finding> {
    // Monotonic: stepping one voxel toward the centre along the dominant
    // axis must not decrease the value (beyond one quantum).
    let (mut bad, mut n) = (0u64, 0u64);
    let mut worst_voxel = None;
    let mut worst_rise = 0.0;
    for (idx, x) in f.values().enumerate() {
        if x.is_nan() || x <= q {
            continue;
        }
        let p = f.ijk(idx);
        let dv = [0, 1, 2].map(|a| c[a] - p[a] as f64);
        let a = (0..3)
            .max_by(|&a, &b| dv[a].abs().total_cmp(&dv[b].abs()))
            .unwrap_or(0);
        if dv[a].abs() < 1.0 {
            continue;
        }
        let mut t = p;
        t[a] = (p[a] as i64 + dv[a].signum() as i64) as u32;
        let inner = f.at(t[0], t[1], t[2]);
        n += 1;
        if inner + q * 1.0001 < x {
            bad += 1;
            if x - inner > worst_rise {
                worst_rise = x - inner;
                worst_voxel = Some(p);
            }
        }
    }
    let share = bad as f64 / n.max(1) as f64;
    if share > MONOTONIC_TOLERANCE {
        let mut fi = Finding::new(
            "non-monotonic",
            Severity::Warn,
            format!("{:.1}% of voxels are brighter than their neighbour toward the centre", share * 100.0),
            share,
            MONOTONIC_TOLERANCE,
        )
        .advise("an attenuation should fall off monotonically: look for a sign error or wrapped values in the baking code");
        fi.voxel = worst_voxel;
        return Some(fi);
    }
    None
}

/// "edge-nonzero" where the border (less the mirror planes) holds more
/// than the quantum `q`.
fn border(f: &Field, mirrored: [bool; 3], q: f64) -> Option<Finding> {
    let n3 = f.dims.to_array();
    let max = f.values().filter(|x| x.is_finite()).fold(0.0, f64::max);
    let mut edge = 0.0;
    let mut edge_voxel = [0u32; 3];
    for (idx, x) in f.values().enumerate() {
        let p = f.ijk(idx);
        let on = (0..3).any(|a| (p[a] == 0 && !mirrored[a]) || p[a] == n3[a] - 1);
        if on && x > edge {
            edge = x;
            edge_voxel = p;
        }
    }
    let rel = edge / max.max(1e-300);
    if edge > q * 1.0001 {
        let sev = if rel > EDGE_WARN {
            Severity::Warn
        } else {
            Severity::Info
        };
        return Some(
            Finding::new(
                "edge-nonzero",
                sev,
                format!("the border reaches {:.1}% of the maximum ({edge:.4})", rel * 100.0),
                rel,
                EDGE_WARN,
            )
            .at(edge_voxel)
            .advise("with clamp addressing the border value extends to infinity: make the falloff reach 0 inside the volume, or use a border colour of 0"),
        );
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Dims, Samples};

    /// A 1 − r² falloff of radius `radius` sampled at x = −1 + (2i + 1 + 2·shift)/N.
    fn ball(n: u32, shift: f64, radius: f64) -> Volume {
        let mut d = Vec::new();
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let c = |x: u32| -1.0 + (2.0 * x as f64 + 1.0 + 2.0 * shift) / n as f64;
                    let r2 = (c(i).powi(2) + c(j).powi(2) + c(k).powi(2)) / (radius * radius);
                    d.push((255.0 * (1.0 - r2).max(0.0)) as u8);
                }
            }
        }
        Volume::new(Dims::new(n, n, n), 1, Samples::U8(d.into())).unwrap()
    }

    #[test]
    fn centred_ball_is_clean() {
        let f = check(&ball(32, 0.0, 0.9));
        assert!(f.iter().all(|f| f.severity == Severity::Info), "{f:?}");
    }

    #[test]
    fn half_texel_shift_is_named() {
        let f = check(&ball(32, -0.5, 0.9));
        let c = f
            .iter()
            .find(|f| f.id == "centre-offset")
            .expect("offset found");
        assert!((c.value - 0.5).abs() < 0.1, "{c:?}");
        assert!(c.advice.contains("half a texel"));
    }

    #[test]
    fn falloff_that_stops_short_of_zero_warns() {
        let f = check(&ball(32, 0.0, 2.0));
        let e = f
            .iter()
            .find(|f| f.id == "edge-nonzero")
            .expect("edge found");
        assert_eq!(e.severity, Severity::Warn);
    }
}
