//! The emission-absorption integral along one ray segment, adaptively.
//!
//! For a piece [a, b] of the ray the colour and optical depth are
//!
//! ```text
//! D = ∫ₐᵇ τ(s(t)) dt,   C = ∫ₐᵇ E(s(t)) τ(s(t)) exp(−∫ₐᵗ τ) dt,   α = 1 − e^{−D}
//! ```
//!
//! The ray is first cut at every voxel cell boundary (where the trilinear
//! reconstruction changes polynomial) and at every parameter where the value
//! crosses a transfer-function control point or the ends of its domain
//! (found by bisection between 16 samples of the cubic per cell), so every
//! piece has a smooth integrand. A piece is estimated once whole and once
//! as two halves composited with "over"; when the two differ by less than
//! the tolerance in every channel the halves are taken, else each half is
//! refined the same way. One estimate ("leaf") evaluates τ and E at the
//! three Gauss-Legendre nodes only (a piece's ends sit on cuts, where τ and
//! E may jump), integrates the quadratic through the three τ values exactly
//! for the optical depth D(t) at each node, and applies the same 3-point
//! rule to E·τ·e^{−D(t)}. Depth is
//! carried instead of opacity, so α = −expm1(−D) keeps full precision for
//! thin slabs and nothing cancels for opaque ones.

use super::RefVolume;
use crate::tf::TransferFunction;
use glam::DVec3;

/// How hard the reference works.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefOptions {
    /// Accept a piece when halving it changes no channel by more than this.
    pub tol: f64,
    /// Deepest halving of one piece.
    pub max_depth: u32,
}

impl Default for RefOptions {
    fn default() -> Self {
        Self {
            tol: 1e-6,
            max_depth: 24,
        }
    }
}

/// Premultiplied colour and optical depth of a piece.
#[derive(Debug, Clone, Copy, Default)]
struct Piece {
    c: [f64; 3],
    depth: f64,
}

impl Piece {
    fn over(self, back: Piece) -> Piece {
        let t = (-self.depth).exp();
        Piece {
            c: [0, 1, 2].map(|i| self.c[i] + t * back.c[i]),
            depth: self.depth + back.depth,
        }
    }

    fn alpha(&self) -> f64 {
        -(-self.depth).exp_m1()
    }

    fn differs(&self, o: &Piece, tol: f64) -> bool {
        (0..3).any(|i| (self.c[i] - o.c[i]).abs() > tol) || (self.alpha() - o.alpha()).abs() > tol
    }
}

struct Ray<'a> {
    vol: &'a RefVolume,
    tf: &'a TransferFunction,
    origin: DVec3,
    dir: DVec3,
    opts: &'a RefOptions,
}

const GL_X: [f64; 3] = [-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4];
const GL_W: [f64; 3] = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];

impl Ray<'_> {
    fn value(&self, t: f64) -> f64 {
        self.vol.sample(self.origin + self.dir * t)
    }

    fn u(&self, t: f64) -> f64 {
        let u = self.tf.normalize(self.value(t));
        if u.is_nan() {
            0.0
        } else {
            u.clamp(0.0, 1.0)
        }
    }

    fn eval(&self, t: f64) -> ([f64; 3], f64) {
        self.tf.eval(self.u(t))
    }

    fn leaf(&self, a: f64, b: f64) -> Piece {
        let h = b - a;
        // Only interior nodes: a piece's ends sit on cuts, where τ and E may
        // jump, so they are never evaluated.
        let s = GL_X.map(|x| 0.5 * (1.0 + x));
        let ev = s.map(|si| self.eval(a + si * h));
        let tau = ev.map(|e| e.1);
        // Newton form of the quadratic through the three nodes, integrated
        // from 0 to σ in closed form.
        let d1 = (tau[1] - tau[0]) / (s[1] - s[0]);
        let d12 = (tau[2] - tau[1]) / (s[2] - s[1]);
        let d2 = (d12 - d1) / (s[2] - s[0]);
        let d_at = |x: f64| {
            h * (tau[0] * x
                + d1 * (x * x / 2.0 - s[0] * x)
                + d2 * (x * x * x / 3.0 - (s[0] + s[1]) * x * x / 2.0 + s[0] * s[1] * x))
        };
        let depth = d_at(1.0).max(0.0);
        let mut c = [0.0; 3];
        if depth <= 1.0 {
            for i in 0..3 {
                let f = GL_W[i] * 0.5 * h * tau[i] * (-d_at(s[i]).max(0.0)).exp();
                for (ch, e) in c.iter_mut().zip(ev[i].0) {
                    *ch += f * e;
                }
            }
        } else {
            // An optically thick leaf: e^{−D} falls off faster than the
            // nodes resolve. Product rule instead, C = Σ Eᵢ (T(σᵢ) − T(σᵢ₊₁))
            // over the node cells: exact for constant E at any τ (so an
            // opaque slab gives C = E), and refined like any other leaf.
            let edges = [0.0, 0.5 * (s[0] + s[1]), 0.5 * (s[1] + s[2]), 1.0];
            let d = edges.map(|x| d_at(x).max(0.0));
            for i in 0..3 {
                let w = (-d[i]).exp() * -(-(d[i + 1] - d[i]).max(0.0)).exp_m1();
                for (ch, e) in c.iter_mut().zip(ev[i].0) {
                    *ch += w * e;
                }
            }
        }
        Piece { c, depth }
    }

    fn adapt(&self, a: f64, b: f64, whole: Piece, level: u32) -> Piece {
        let m = 0.5 * (a + b);
        let (l, r) = (self.leaf(a, m), self.leaf(m, b));
        let both = l.over(r);
        if level >= self.opts.max_depth || !both.differs(&whole, self.opts.tol) {
            return both;
        }
        self.adapt(a, m, l, level + 1)
            .over(self.adapt(m, b, r, level + 1))
    }

    /// Cell boundaries crossed in (t0, t1), sorted, with both ends.
    fn cuts(&self, t0: f64, t1: f64) -> Vec<f64> {
        let mut cuts = vec![t0, t1];
        for a in 0..3 {
            let n = self.vol.dims[a];
            let x0 = self.vol.texel_coord(self.origin + self.dir * t0, a);
            let x1 = self.vol.texel_coord(self.origin + self.dir * t1, a);
            if (x1 - x0).abs() < 1e-300 {
                continue;
            }
            let (lo, hi) = (x0.min(x1), x0.max(x1));
            let first = lo.ceil().max(0.0) as i64;
            let last = hi.floor().min((n - 1) as f64) as i64;
            for k in first..=last {
                let t = t0 + (k as f64 - x0) / (x1 - x0) * (t1 - t0);
                if t > t0 && t < t1 {
                    cuts.push(t);
                }
            }
        }
        cuts.sort_by(f64::total_cmp);
        cuts.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        cuts
    }

    /// Where the value crosses a control point inside one cell (a, b).
    fn tf_cuts(&self, a: f64, b: f64, knots: &[f64], out: &mut Vec<f64>) {
        const N: usize = 16;
        let ts: Vec<f64> = (0..=N).map(|i| a + (b - a) * i as f64 / N as f64).collect();
        let vs: Vec<f64> = ts.iter().map(|&t| self.value(t)).collect();
        for &k in knots {
            for i in 0..N {
                let (f0, f1) = (vs[i] - k, vs[i + 1] - k);
                if f0 == 0.0 || f0.signum() == f1.signum() {
                    continue;
                }
                let (mut lo, mut hi, mut flo) = (ts[i], ts[i + 1], f0);
                for _ in 0..60 {
                    let m = 0.5 * (lo + hi);
                    let fm = self.value(m) - k;
                    if fm.signum() == flo.signum() {
                        lo = m;
                        flo = fm;
                    } else {
                        hi = m;
                    }
                }
                out.push(0.5 * (lo + hi));
            }
        }
    }
}

/// Integrate the ray `origin + t·dir` (unit `dir`, world units) over
/// [t0, t1]: premultiplied linear RGB and α.
pub fn integrate_ray(
    vol: &RefVolume,
    tf: &TransferFunction,
    origin: DVec3,
    dir: DVec3,
    t0: f64,
    t1: f64,
    opts: &RefOptions,
) -> [f64; 4] {
    if t1.is_nan() || t0.is_nan() || t1 <= t0 {
        return [0.0; 4];
    }
    let ray = Ray {
        vol,
        tf,
        origin,
        dir,
        opts,
    };
    // Values where τ or E have a kink: every control point and the domain ends.
    let [lo, hi] = tf.domain.map(|x| x as f64);
    let mut knots: Vec<f64> = tf
        .colour
        .iter()
        .map(|p| p.x as f64)
        .chain(tf.opacity.iter().map(|p| p.x as f64))
        .chain([0.0, 1.0])
        .map(|x| lo + x * (hi - lo))
        .collect();
    knots.sort_by(f64::total_cmp);
    knots.dedup();
    let cells = ray.cuts(t0, t1);
    let mut acc = Piece::default();
    let mut pieces = Vec::new();
    for w in cells.windows(2) {
        let (a, b) = (w[0], w[1]);
        pieces.clear();
        pieces.push(a);
        ray.tf_cuts(a, b, &knots, &mut pieces);
        pieces.push(b);
        pieces.sort_by(f64::total_cmp);
        for p in pieces.windows(2) {
            if p[1] > p[0] {
                let whole = ray.leaf(p[0], p[1]);
                acc = acc.over(ray.adapt(p[0], p[1], whole, 0));
            }
        }
    }
    [acc.c[0], acc.c[1], acc.c[2], acc.alpha()]
}
