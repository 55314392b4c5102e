//! The Blue Marble colour table of *The RenderMan Companion* (Upstill 1989,
//! the chapter's [Upstill89]), which the chapter's marble shader reads with
//! a dependent 1D fetch indexed by its turbulence.
//!
//! The Companion's shader computes `csp = clamp(4·turbulence − 3, 0, 1)` and
//! `Ci = color spline(csp, ...)` over 13 knots (below). RenderMan's
//! `spline()` is a Catmull-Rom spline: 13 knots make 10 segments and the
//! curve runs from the 2nd knot (csp = 0) to the 12th (csp = 1); the first
//! and last knots only shape the end tangents.
//!
//! The knots are the Companion's: pale (0.25,0.25,0.35), medium
//! (0.20,0.20,0.30), medium dark (0.15,0.15,0.26), dark (0.10,0.10,0.20).
//! A different table — medium (0.10,0.10,0.30), dark (0.05,0.05,0.26),
//! darker (0.03,0.03,0.20) — is Peachey's later `blue_marble` in *Texturing
//! and Modeling*, a different shader (it indexes with 2m + 0.75 of a signed
//! sum); the chapter cites the Companion, so its table is used here.
//!
//! Scale. RenderMan's turbulence weights its octaves 1, 1/2, 1/4, ...; the
//! chapter's chain weights them 1/2, 1/4, ... (see `turbulence`), so a
//! turbulence texel T is RenderMan turbulence 2T. [`marble_colour`] takes
//! RenderMan turbulence; [`marble_table`] and the baked `marble` kind are
//! indexed by the texel T, colour = `marble_colour(2T)`.

use super::turbulence::TurbulenceField;
use super::Field;

/// What the baked marble values are, for the metadata.
pub(super) const VALUES_DOC: &str =
    "RGB = Companion blue_marble spline(clamp(4*2T - 3, 0, 1)) of turbulence T, A = 1";

const PALE: [f64; 3] = [0.25, 0.25, 0.35];
const MEDIUM: [f64; 3] = [0.20, 0.20, 0.30];
const MEDIUM_DARK: [f64; 3] = [0.15, 0.15, 0.26];
const DARK: [f64; 3] = [0.10, 0.10, 0.20];

/// The 13 knots of the Companion's `color spline(csp, ...)`.
pub const MARBLE_KNOTS: [[f64; 3]; 13] = [
    PALE,
    PALE,
    MEDIUM,
    MEDIUM,
    MEDIUM,
    PALE,
    PALE,
    MEDIUM_DARK,
    MEDIUM_DARK,
    DARK,
    DARK,
    PALE,
    DARK,
];

/// RenderMan's `spline(t, k0, ..., kn−1)`: a Catmull-Rom spline through
/// k1 … kn−2 for t in [0,1] (t is clamped; fewer than 4 knots, or a
/// non-finite t, give the first knot or black).
pub fn spline(t: f64, knots: &[[f64; 3]]) -> [f64; 3] {
    let n = knots.len();
    if n < 4 {
        return knots.first().copied().unwrap_or([0.0; 3]);
    }
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let segs = n - 3;
    let x = t * segs as f64;
    let seg = (x.floor() as usize).min(segs - 1);
    let u = x - seg as f64;
    let (u2, u3) = (u * u, u * u * u);
    // The Catmull-Rom basis, rows of 0.5·[[-1,3,-3,1],[2,-5,4,-1],[-1,0,1,0],[0,2,0,0]].
    let w = [
        0.5 * (-u3 + 2.0 * u2 - u),
        0.5 * (3.0 * u3 - 5.0 * u2 + 2.0),
        0.5 * (-3.0 * u3 + 4.0 * u2 + u),
        0.5 * (u3 - u2),
    ];
    let mut c = [0.0; 3];
    for (wi, k) in w.iter().zip(&knots[seg..seg + 4]) {
        for ch in 0..3 {
            c[ch] += wi * k[ch];
        }
    }
    c
}

/// The Blue Marble colour for RenderMan turbulence `turb`:
/// spline(clamp(4·turb − 3, 0, 1)) over [`MARBLE_KNOTS`].
pub fn marble_colour(turb: f64) -> [f64; 3] {
    spline(4.0 * turb - 3.0, &MARBLE_KNOTS)
}

/// The colour for a turbulence texel T (the chapter's chain value):
/// `marble_colour(2T)`.
pub fn marble_colour_for_texel(t: f64) -> [f64; 3] {
    marble_colour(2.0 * t)
}

/// The chapter's 1D colour table with `n` entries (at least 2 are made):
/// entry e holds RGBA at texel value T = e/(n − 1), alpha 1. Look it up with
/// linear interpolation at T·(n − 1); as a GPU 1D texture that is texture
/// coordinate (T·(n − 1) + 0.5)/n.
pub fn marble_table(n: usize) -> Vec<[f32; 4]> {
    let n = n.max(2);
    (0..n)
        .map(|e| {
            let c = marble_colour_for_texel(e as f64 / (n - 1) as f64);
            [c[0] as f32, c[1] as f32, c[2] as f32, 1.0]
        })
        .collect()
}

/// The `marble` kind: turbulence through the colour spline, A = 1.
pub(super) struct MarbleField(pub(super) TurbulenceField);

impl Field for MarbleField {
    const CHANNELS: usize = 4;
    #[inline]
    fn eval(&self, i: u32, j: u32, k: u32, out: &mut [f64; 4]) {
        let c = marble_colour_for_texel(self.0.at(i, j, k));
        *out = [c[0], c[1], c[2], 1.0];
    }
}

#[cfg(test)]
mod tests {
    use super::super::{bake, turbulence, BakeOptions, Kind, Noise, TurbulenceParams};
    use super::*;
    use crate::volume::ChannelSemantics;

    fn close(a: [f64; 3], b: [f64; 3], eps: f64) -> bool {
        a.iter().zip(&b).all(|(x, y)| (x - y).abs() < eps)
    }

    #[test]
    fn spline_passes_through_the_inner_knots() {
        for m in 0..=10 {
            let c = spline(m as f64 / 10.0, &MARBLE_KNOTS);
            assert!(close(c, MARBLE_KNOTS[m + 1], 1e-12), "knot {m}: {c:?}");
        }
        assert!(close(marble_colour(0.75), PALE, 1e-12));
        assert!(close(marble_colour(1.0), PALE, 1e-12));
        assert!(close(marble_colour(0.0), PALE, 1e-12));
        assert!(close(marble_colour(0.75 + 0.2 / 4.0), MEDIUM, 1e-12));
        assert!(close(marble_colour(0.75 + 0.9 / 4.0), DARK, 1e-12));
    }

    #[test]
    fn spline_is_catmull_rom_not_linear() {
        // csp = 0.45: halfway along segment 4, knots M, P, P, Md. Catmull-Rom
        // at u = 1/2 weighs them −1/16, 9/16, 9/16, −1/16, so red is
        // −0.0125 + 0.28125 − 0.009375 = 0.259375, overshooting the pale knots'
        // 0.25 where linear interpolation would stay at 0.25.
        let c = marble_colour(0.75 + 0.45 / 4.0);
        assert!((c[0] - 0.259375).abs() < 1e-12, "{c:?}");
        assert!((c[2] - (-0.0625 * 0.30 + 1.125 * 0.35 - 0.0625 * 0.26)).abs() < 1e-12);
        // Continuity across a segment boundary.
        let a = spline(0.3 - 1e-9, &MARBLE_KNOTS);
        let b = spline(0.3 + 1e-9, &MARBLE_KNOTS);
        assert!(close(a, b, 1e-7));
    }

    #[test]
    fn spline_edge_cases() {
        assert_eq!(spline(0.5, &[]), [0.0; 3]);
        assert_eq!(spline(0.5, &[[1.0, 2.0, 3.0]]), [1.0, 2.0, 3.0]);
        assert_eq!(spline(f64::NAN, &MARBLE_KNOTS), PALE);
        assert!(close(spline(7.0, &MARBLE_KNOTS), PALE, 1e-12));
    }

    #[test]
    fn table_entries_are_texel_values() {
        let t = marble_table(1024);
        assert_eq!(t.len(), 1024);
        assert!(t.iter().all(|e| e[3] == 1.0));
        // T = 0.375 is csp 0, T = 0.5 is csp 1: both pale.
        let e = (0.4375 * 1023.0) as usize;
        let c = marble_colour_for_texel(e as f64 / 1023.0);
        assert_eq!(t[e], [c[0] as f32, c[1] as f32, c[2] as f32, 1.0]);
        assert_eq!(marble_table(0).len(), 2);
    }

    /// Linear interpolation in the table at texel value `t`.
    fn lookup(table: &[[f32; 4]], t: f64) -> [f64; 4] {
        let x = t.clamp(0.0, 1.0) * (table.len() - 1) as f64;
        let i = (x.floor() as usize).min(table.len() - 2);
        let f = x - i as f64;
        let mut o = [0.0; 4];
        for c in 0..4 {
            o[c] = table[i][c] as f64 * (1.0 - f) + table[i + 1][c] as f64 * f;
        }
        o
    }

    #[test]
    fn baked_marble_equals_live_table_lookup() {
        let n = 40;
        let opts = BakeOptions {
            size: Some(n),
            ..Default::default()
        };
        let v = bake(Kind::Marble, &opts, None).unwrap();
        assert_eq!(v.channels, 4);
        assert_eq!(v.semantics, ChannelSemantics::ColourOpacity);
        let table = marble_table(1024);
        let noise = Noise::reference();
        let p = TurbulenceParams::default();
        let mut worst: f64 = 0.0;
        let mut spread = [0usize; 3];
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let s = [i, j, k].map(|a| (a as f64 + 0.5) / n as f64);
                    let t = turbulence(&noise, s, &p);
                    let live = lookup(&table, t);
                    for c in 0..4u8 {
                        let d = (v.value(i, j, k, c) as f64 - live[c as usize]).abs();
                        worst = worst.max(d);
                    }
                    let csp = 8.0 * t - 3.0;
                    spread[if csp <= 0.0 {
                        0
                    } else if csp >= 1.0 {
                        2
                    } else {
                        1
                    }] += 1;
                }
            }
        }
        assert!(worst <= 1.0 / 255.0, "worst difference {worst}");
        // The volume really goes through the spline, not just its ends.
        assert!(spread[1] > (n * n * n) as usize / 4, "{spread:?}");
        assert_eq!(v.stats()[3].min, 1.0);
    }
}
