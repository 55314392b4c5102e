//! Pre-integration tables (Engel, Kraus and Ertl 2001).
//!
//! Entry (f, b) holds the premultiplied colour and opacity of a slab of
//! length Δ voxels whose value varies linearly from u_f at the front to u_b
//! at the back, under the emission-absorption model:
//!
//! ```text
//! α = 1 − exp(−∫₀^Δ τ(u(x)) dx)
//! C = ∫₀^Δ E(u(x)) τ(u(x)) exp(−∫₀^x τ(u(x')) dx') dx
//! ```
//!
//! [`preintegrate`] computes this in O(R²) for an R×R table. For a fixed
//! difference d = b − f every slab spans exactly d grid cells, each
//! traversed over Δ/d voxels, so one diagonal of the table is a sliding
//! window of width d over the R − 1 cells composited with "over". "Over" is
//! associative but has no inverse, so the window uses the block trick: split
//! the cells into blocks of d, keep suffix composites inside each block and
//! prefix composites inside the next; every window is one suffix over one
//! prefix. Optical depth is carried instead of opacity (it adds exactly), and
//! nothing is ever subtracted, so the scan is stable for opaque slabs.
//! Each cell is integrated in closed form per linear piece of the transfer
//! function (pieces split at every control point), with the one remaining
//! integral of exp(−quadratic) done by Gauss-Legendre on sub-intervals of
//! optical depth ≤ 0.25: the cells are exact to ~1e-12.
//!
//! [`preintegrate_brute_force`] integrates every entry with many midpoint
//! steps instead; the tests check the two against each other.
//!
//! Precision and size (the error floor): entries are f32 (7 digits, far
//! below 1/255). The grid has R = 513 points over the domain by default
//! (cell = 1/512 of the domain), so the bilinear lookup between entries is
//! exact on the grid and elsewhere errs by at most the change of the
//! integrals over one cell; the test `bilinear_lookup_error_is_small`
//! bounds it by 2e-3 in α on the hard "spike" preset at Δ = 0.5 (observed
//! 8.6e-4, next to the shell) and by 1e-5 for the smooth presets (observed
//! under 1e-6). The diagonal f = b (constant value)
//! is the 1D table entry, α = −expm1(−τΔ) and C = E·α, with no division by
//! b − f anywhere.

use super::{slab_alpha, TransferFunction};
use rayon::prelude::*;

/// Default table side: 2⁹ + 1 grid points, landing on every eighth entry of
/// the default 1D table.
pub const DEFAULT_PREINT_SIZE: usize = 513;

/// An R×R pre-integration table for one slab length.
#[derive(Debug, Clone, PartialEq)]
pub struct PreintTable {
    /// Grid points per axis (R ≥ 2).
    pub size: usize,
    /// Slab length in voxels the table was integrated for.
    pub delta: f64,
    /// Row-major by back value: entry (f, b) at `b * size + f`, holding
    /// premultiplied RGB and α.
    pub data: Vec<[f32; 4]>,
}

impl PreintTable {
    /// Entry for grid front index `f` and back index `b`.
    pub fn get(&self, f: usize, b: usize) -> [f32; 4] {
        let r = self.size;
        self.data
            .get(b.min(r - 1) * r + f.min(r - 1))
            .copied()
            .unwrap_or([0.0; 4])
    }

    /// Bilinear lookup at normalized front and back values, the way the
    /// shaders do it (clamped to [0, 1]).
    pub fn lookup(&self, uf: f64, ub: f64) -> [f64; 4] {
        let r = self.size;
        let g = |u: f64| {
            let x = if u.is_nan() { 0.0 } else { u.clamp(0.0, 1.0) } * (r - 1) as f64;
            let i = (x.floor() as usize).min(r - 1);
            (i, (i + 1).min(r - 1), x - i as f64)
        };
        let (f0, f1, ff) = g(uf);
        let (b0, b1, fb) = g(ub);
        let e = |f, b| self.get(f, b).map(|v| v as f64);
        let (a, b, c, d) = (e(f0, b0), e(f1, b0), e(f0, b1), e(f1, b1));
        [0, 1, 2, 3].map(|k| {
            let lo = a[k] + (b[k] - a[k]) * ff;
            let hi = c[k] + (d[k] - c[k]) * ff;
            lo + (hi - lo) * fb
        })
    }
}

/// A composited segment: premultiplied colour and optical depth.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Seg {
    c: [f64; 3],
    d: f64,
}

impl Seg {
    const EMPTY: Seg = Seg {
        c: [0.0; 3],
        d: 0.0,
    };

    /// `self` in front of `back`.
    #[inline]
    fn over(self, back: Seg) -> Seg {
        let t = (-self.d).exp();
        Seg {
            c: [0, 1, 2].map(|k| self.c[k] + t * back.c[k]),
            d: self.d + back.d,
        }
    }

    fn entry(self) -> [f32; 4] {
        let a = slab_alpha(self.d);
        [
            self.c[0] as f32,
            self.c[1] as f32,
            self.c[2] as f32,
            a as f32,
        ]
    }
}

/// 4-point Gauss-Legendre nodes and weights on [0, 1].
const GL4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// One linear piece: emission e0→e1 and extinction t0→t1 over `len` voxels.
///
/// With Φ(x) = ∫₀^x τ, integrating E·τ·e^{−Φ} by parts gives
/// C = e0·(1 − J) + e1·(J − e^{−D}), J = ∫₀¹ e^{−φ(y)} dy, φ(y) = Φ(y·len).
/// Both brackets are integrated directly (1 − e^{−φ} and e^{−φ} − e^{−D}
/// are non-negative), so nothing cancels when the piece is thin.
fn piece(e0: [f64; 3], e1: [f64; 3], t0: f64, t1: f64, len: f64) -> Seg {
    let (t0, t1) = (t0.max(0.0), t1.max(0.0));
    let d = len * 0.5 * (t0 + t1);
    if d <= 0.0 || len <= 0.0 {
        return Seg::EMPTY;
    }
    let qa = len * 0.5 * (t1 - t0); // φ(y) = qa·y² + qb·y
    let qb = len * t0;
    let phi = |y: f64| (qa * y + qb) * y;
    // Past φ = 60 the integrands are 1 and 0 to double precision.
    const CUT: f64 = 60.0;
    let y_end = if d > CUT {
        let disc = (qb * qb + 4.0 * qa * CUT).max(0.0);
        (2.0 * CUT / (qb + disc.sqrt())).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let n = ((phi(y_end) * 4.0).ceil() as usize).clamp(1, 512);
    let h = y_end / n as f64;
    let (mut one_minus_j, mut j_minus_t) = (0.0, 0.0);
    for s in 0..n {
        for &(x, w) in &GL4 {
            let y = (s as f64 + x) * h;
            let p = phi(y);
            one_minus_j += w * h * -(-p).exp_m1();
            j_minus_t += w * h * (-p).exp() * -(-(d - p).max(0.0)).exp_m1();
        }
    }
    one_minus_j += 1.0 - y_end;
    Seg {
        c: [0, 1, 2].map(|k| e0[k] * one_minus_j + e1[k] * j_minus_t),
        d,
    }
}

/// Value of a function that is linear on [a, b] at both ends, from two
/// interior samples, so that steps exactly at a or b do not leak in.
fn ends(tf: &TransferFunction, a: f64, b: f64) -> (([f64; 3], f64), ([f64; 3], f64)) {
    let (q1, q3) = (a + 0.25 * (b - a), a + 0.75 * (b - a));
    let (e1, t1) = tf.eval(q1);
    let (e3, t3) = tf.eval(q3);
    let ex = |p: f64, q: f64| 1.5 * p - 0.5 * q;
    (
        ([0, 1, 2].map(|k| ex(e1[k], e3[k])), ex(t1, t3)),
        ([0, 1, 2].map(|k| ex(e3[k], e1[k])), ex(t3, t1)),
    )
}

/// The cell from u0 to u1 crossed over `len` voxels, forwards (u rising
/// from front to back) and backwards.
fn cell(tf: &TransferFunction, u0: f64, u1: f64, len: f64, breaks: &mut Vec<f64>) -> (Seg, Seg) {
    tf.breakpoints_in(u0, u1, breaks);
    let mut fwd = Seg::EMPTY;
    let mut pieces: Vec<Seg> = Vec::with_capacity(breaks.len() + 1);
    let mut a = u0;
    for &b in breaks.iter().chain(std::iter::once(&u1)) {
        let ((ea, ta), (eb, tb)) = ends(tf, a, b);
        let l = len * (b - a) / (u1 - u0);
        fwd = fwd.over(piece(ea, eb, ta, tb, l));
        pieces.push(piece(eb, ea, tb, ta, l));
        a = b;
    }
    let rev = pieces.iter().rev().fold(Seg::EMPTY, |acc, p| acc.over(*p));
    (fwd, rev)
}

/// Composite every window of `w` consecutive cells, `op(front, back)`.
fn windows(cells: &[Seg], w: usize, op: impl Fn(Seg, Seg) -> Seg) -> Vec<Seg> {
    let n = cells.len();
    if w == 0 || w > n {
        return Vec::new();
    }
    // suffix[m] = cells[m] ⊕ … ⊕ last of m's block; prefix[m] = first of m's
    // block ⊕ … ⊕ cells[m].
    let mut suffix = cells.to_vec();
    let mut prefix = cells.to_vec();
    for start in (0..n).step_by(w) {
        let end = (start + w).min(n);
        for m in start + 1..end {
            prefix[m] = op(prefix[m - 1], cells[m]);
        }
        for m in (start..end - 1).rev() {
            suffix[m] = op(cells[m], suffix[m + 1]);
        }
    }
    (0..=n - w)
        .map(|i| {
            let last = i + w - 1;
            if i % w == 0 {
                prefix[last]
            } else {
                op(suffix[i], prefix[last])
            }
        })
        .collect()
}

/// The 1D entry for a constant value u over Δ voxels, through the f32
/// values the 1D table holds, so that the diagonal equals post-classification.
fn constant_entry(tf: &TransferFunction, u: f64, delta: f64) -> [f32; 4] {
    let (e, t) = tf.eval(u);
    let e = e.map(|c| c as f32 as f64);
    let a = slab_alpha(t as f32 as f64 * delta);
    [
        (e[0] * a) as f32,
        (e[1] * a) as f32,
        (e[2] * a) as f32,
        a as f32,
    ]
}

/// Pre-integrate `tf` for slabs of `delta` voxels on a `size`×`size` grid, in
/// O(size²) (see the module notes).
pub fn preintegrate(tf: &TransferFunction, size: usize, delta: f64) -> PreintTable {
    let r = size.max(2);
    let delta = if delta.is_finite() {
        delta.max(0.0)
    } else {
        0.0
    };
    let u = |i: usize| i as f64 / (r - 1) as f64;
    let mut data = vec![[0.0f32; 4]; r * r];
    for i in 0..r {
        data[i * r + i] = constant_entry(tf, u(i), delta);
    }
    let diagonals: Vec<(usize, Vec<Seg>, Vec<Seg>)> = (1..r)
        .into_par_iter()
        .map(|d| {
            let len = delta / d as f64;
            let mut breaks = Vec::new();
            let (fwd, rev): (Vec<Seg>, Vec<Seg>) = (0..r - 1)
                .map(|m| cell(tf, u(m), u(m + 1), len, &mut breaks))
                .unzip();
            let up = windows(&fwd, d, |a, b| a.over(b));
            let down = windows(&rev, d, |a, b| b.over(a));
            (d, up, down)
        })
        .collect();
    for (d, up, down) in diagonals {
        for (i, (s_up, s_down)) in up.iter().zip(&down).enumerate() {
            // Front at i, back at i + d: rising values.
            data[(i + d) * r + i] = s_up.entry();
            // Front at i + d, back at i: falling values.
            data[i * r + i + d] = s_down.entry();
        }
    }
    PreintTable {
        size: r,
        delta,
        data,
    }
}

/// The same table by brute force: every entry integrated front to back with
/// `steps` midpoint steps. O(size² · steps); for tests.
pub fn preintegrate_brute_force(
    tf: &TransferFunction,
    size: usize,
    delta: f64,
    steps: usize,
) -> PreintTable {
    let r = size.max(2);
    let steps = steps.max(1);
    let u = |i: usize| i as f64 / (r - 1) as f64;
    let data = (0..r * r)
        .into_par_iter()
        .map(|idx| {
            let (f, b) = (idx % r, idx / r);
            let (uf, ub) = (u(f), u(b));
            let dx = delta / steps as f64;
            let mut acc = Seg::EMPTY;
            let mut trans = 1.0;
            for s in 0..steps {
                let w = (s as f64 + 0.5) / steps as f64;
                let (e, t) = tf.eval(uf + (ub - uf) * w);
                let a = slab_alpha(t * dx);
                for k in 0..3 {
                    acc.c[k] += trans * e[k] * a;
                }
                acc.d += t * dx;
                trans = (-acc.d).exp();
            }
            acc.entry()
        })
        .collect();
    PreintTable {
        size: r,
        delta,
        data,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tf::{bake_1d, preset, preset_names, DEFAULT_TABLE_SIZE};

    fn max_diff(a: &PreintTable, b: &PreintTable) -> (f64, usize) {
        let mut worst = (0.0, 0);
        for (i, (x, y)) in a.data.iter().zip(&b.data).enumerate() {
            for k in 0..4 {
                let d = (x[k] as f64 - y[k] as f64).abs();
                if d > worst.0 {
                    worst = (d, i);
                }
            }
        }
        worst
    }

    #[test]
    fn piece_matches_closed_forms() {
        // Constant τ and E: C = E(1 − e^{−τL}).
        let s = piece([0.5; 3], [0.5; 3], 0.8, 0.8, 2.0);
        assert!((s.d - 1.6).abs() < 1e-15);
        assert!((s.c[0] - 0.5 * (1.0 - (-1.6f64).exp())).abs() < 1e-12);
        // Very opaque: C is the emission one mean free path (1/τ) in.
        let s = piece([0.25; 3], [1.0; 3], 500.0, 500.0, 1.0);
        assert!((s.c[0] - (0.25 + 0.75 / 500.0)).abs() < 1e-9, "{s:?}");
        // Nothing there.
        assert_eq!(piece([1.0; 3], [1.0; 3], 0.0, 0.0, 3.0), Seg::EMPTY);
    }

    #[test]
    fn windowed_scan_matches_brute_force() {
        for name in ["spike", "hot", "marble", "ct"] {
            let tf = preset(name).unwrap();
            for delta in [0.5, 2.0] {
                let fast = preintegrate(&tf, 65, delta);
                let slow = preintegrate_brute_force(&tf, 65, delta, 4000);
                let (d, i) = max_diff(&fast, &slow);
                // Midpoint steps err by O(1/steps²) on smooth pieces and
                // O(1/steps) at kinks: 4000 steps leave ~1e-5.
                assert!(d < 1e-4, "{name} Δ={delta}: {d} at entry {i}");
            }
        }
    }

    #[test]
    fn diagonal_is_the_1d_entry_and_entries_are_sane() {
        for name in preset_names() {
            let tf = preset(name).unwrap();
            let t = preintegrate(&tf, 257, 0.5);
            let table = bake_1d(&tf, DEFAULT_TABLE_SIZE);
            let step = (DEFAULT_TABLE_SIZE - 1) / 256;
            let max_e = tf.colour.iter().flat_map(|p| p.rgb).fold(0.0f32, f32::max);
            for i in 0..257 {
                let e = table[i * step];
                let a = slab_alpha(e[3] as f64 * 0.5);
                let d = t.get(i, i);
                assert_eq!(d[3], a as f32, "{name} {i}");
                assert_eq!(d[0], (e[0] as f64 * a) as f32);
            }
            for v in &t.data {
                assert!(v.iter().all(|x| x.is_finite() && *x >= 0.0), "{name}");
                assert!(v[3] <= 1.0);
                for k in 0..3 {
                    assert!(v[k] <= v[3] * max_e * (1.0 + 1e-5) + 1e-7, "{name} {v:?}");
                }
            }
        }
    }

    #[test]
    fn spike_is_caught_between_grid_points() {
        // A slab from u = 0.3 to 0.7 crosses the shell at 0.5: the
        // pre-integrated opacity is τ̄Δ over the spike's share of the slab,
        // while post-classification of both ends sees nothing.
        let tf = preset("spike").unwrap();
        let t = preintegrate(&tf, 513, 1.0);
        let v = t.lookup(0.3, 0.7);
        // ∫τ du over the spike = 3 · 0.01 (triangle 0.02 wide); the slab
        // spends Δ/(0.4) voxels per unit u.
        let expect = 1.0 - (-(0.03 / 0.4) as f64).exp();
        assert!((v[3] - expect).abs() < 2e-4, "{v:?} vs {expect}");
        assert_eq!(t.lookup(0.3, 0.3)[3], 0.0);
    }

    #[test]
    fn bilinear_lookup_error_is_small() {
        // Off-grid (front, back) pairs against brute force at that pair.
        let grid = 513;
        for (name, bound) in [("spike", 2e-3), ("hot", 1e-5), ("grey", 1e-5)] {
            let tf = preset(name).unwrap();
            let t = preintegrate(&tf, grid, 0.5);
            let mut worst = 0.0f64;
            for k in 0..400 {
                let uf = (k as f64 * 0.618_034) % 1.0;
                let ub = (k as f64 * 0.414_214 + 0.1) % 1.0;
                let one = preintegrate_brute_force_pair(&tf, uf, ub, 0.5, 20000);
                let got = t.lookup(uf, ub);
                for c in 0..4 {
                    worst = worst.max((got[c] - one[c]).abs());
                }
            }
            eprintln!("{name}: worst bilinear error {worst:e}");
            assert!(worst < bound, "{name}: {worst}");
        }
    }

    fn preintegrate_brute_force_pair(
        tf: &TransferFunction,
        uf: f64,
        ub: f64,
        delta: f64,
        steps: usize,
    ) -> [f64; 4] {
        let dx = delta / steps as f64;
        let (mut c, mut d) = ([0.0; 3], 0.0);
        for s in 0..steps {
            let w = (s as f64 + 0.5) / steps as f64;
            let (e, t) = tf.eval(uf + (ub - uf) * w);
            let a = slab_alpha(t * dx);
            let tr = (-d as f64).exp();
            for k in 0..3 {
                c[k] += tr * e[k] * a;
            }
            d += t * dx;
        }
        [c[0], c[1], c[2], slab_alpha(d)]
    }
}
