//! The Marschner-Lobb test signal (Marschner and Lobb, "An Evaluation of
//! Reconstruction Filters for Volume Rendering", 1994), the standard probe
//! of how a renderer reconstructs a sampled volume:
//!
//! ρ(x,y,z) = (1 − sin(πz/2) + α(1 + ρ_r(√(x² + y²)))) / (2(1 + α)),
//! ρ_r(r) = cos(2π f_M cos(πr/2)), with f_M = 6 and α = 0.25, on [−1,1]³.
//!
//! It is sampled at grid points x = −1 + 2i/(N − 1), faces included, as the
//! benchmark's 41³ volume is (N = 1 samples the centre), not at texel
//! centres like the other kinds. Values lie in [0,1].

use super::Field;
use std::f64::consts::PI;

/// The signal's frequency f_M.
pub const F_M: f64 = 6.0;
/// The signal's α.
pub const ALPHA: f64 = 0.25;

/// The Marschner-Lobb function at (x, y, z).
pub fn marschner_lobb(x: f64, y: f64, z: f64) -> f64 {
    let r = (x * x + y * y).sqrt();
    let rho_r = (2.0 * PI * F_M * (PI * r / 2.0).cos()).cos();
    (1.0 - (PI * z / 2.0).sin() + ALPHA * (1.0 + rho_r)) / (2.0 * (1.0 + ALPHA))
}

/// Grid-point coordinate of sample `i` of `n`.
fn grid(i: u32, n: u32) -> f64 {
    if n < 2 {
        0.0
    } else {
        -1.0 + 2.0 * i as f64 / (n - 1) as f64
    }
}

/// The `marschner-lobb` kind. The z term and the radial term are made once
/// (per k, and per (i, j)); the sum is the same expression, in the same
/// order, as [`marschner_lobb`], so the values are bit for bit the same.
pub(super) struct MlField {
    n: u32,
    z_term: Vec<f64>,
    radial: Vec<f64>,
}

impl MlField {
    pub(super) fn new(n: u32) -> Self {
        let z_term = (0..n)
            .map(|k| 1.0 - (PI * grid(k, n) / 2.0).sin())
            .collect();
        let mut radial = Vec::with_capacity(n as usize * n as usize);
        for j in 0..n {
            for i in 0..n {
                let (x, y) = (grid(i, n), grid(j, n));
                let r = (x * x + y * y).sqrt();
                let rho_r = (2.0 * PI * F_M * (PI * r / 2.0).cos()).cos();
                radial.push(ALPHA * (1.0 + rho_r));
            }
        }
        Self { n, z_term, radial }
    }
}

impl Field for MlField {
    const CHANNELS: usize = 1;
    #[inline]
    fn eval(&self, i: u32, j: u32, k: u32, out: &mut [f64; 4]) {
        let r = self.radial[j as usize * self.n as usize + i as usize];
        out[0] = (self.z_term[k as usize] + r) / (2.0 * (1.0 + ALPHA));
    }
}

#[cfg(test)]
mod tests {
    use super::super::{bake, BakeOptions, Kind, TexelFormat};
    use super::*;

    #[test]
    fn hand_values() {
        // Origin: sin 0 = 0, ρ_r(0) = cos(12π) = 1: (1 + 0.5)/2.5 = 0.6.
        assert!((marschner_lobb(0.0, 0.0, 0.0) - 0.6).abs() < 1e-15);
        // (0,0,1): sin(π/2) = 1: (0 + 0.5)/2.5 = 0.2.
        assert!((marschner_lobb(0.0, 0.0, 1.0) - 0.2).abs() < 1e-15);
        // (0,0,−1): (2 + 0.5)/2.5 = 1.
        assert!((marschner_lobb(0.0, 0.0, -1.0) - 1.0).abs() < 1e-15);
        // (1,0,0): cos(π/2) = 0, ρ_r = cos 0 = 1: 0.6 again.
        assert!((marschner_lobb(1.0, 0.0, 0.0) - 0.6).abs() < 1e-12);
        // r = 1/3: cos(π/6) = √3/2, ρ_r = cos(6√3 π); z = 0.
        let rr = (6.0 * 3f64.sqrt() * PI).cos();
        let want = (1.0 + 0.25 * (1.0 + rr)) / 2.5;
        assert!((marschner_lobb(1.0 / 3.0, 0.0, 0.0) - want).abs() < 1e-12);
        // Radially symmetric in x, y.
        let a = marschner_lobb(0.3, 0.4, 0.2);
        assert!((a - marschner_lobb(0.5, 0.0, 0.2)).abs() < 1e-12);
        assert!((a - marschner_lobb(0.0, -0.5, 0.2)).abs() < 1e-12);
    }

    #[test]
    fn baked_grid_includes_the_origin_and_faces() {
        let opts = BakeOptions {
            format: Some(TexelFormat::R32f),
            ..Default::default()
        };
        let v = bake(Kind::MarschnerLobb, &opts, None).unwrap();
        assert_eq!(v.dims().w, 41);
        assert_eq!(v.value(20, 20, 20, 0), 0.6);
        assert!((v.value(20, 20, 40, 0) - 0.2).abs() < 1e-7);
        assert!((v.value(20, 20, 0, 0) - 1.0).abs() < 1e-7);
        let st = &v.stats()[0];
        assert!(st.min >= 0.0 && st.max <= 1.0);
        // At r8, the origin is round(0.6·255) = 153.
        let b = bake(Kind::MarschnerLobb, &BakeOptions::default(), None).unwrap();
        assert_eq!(b.data().as_bytes()[b.index(20, 20, 20, 0)], 153);
        // Bit for bit the analytic function at the grid points.
        for k in 0..41 {
            for j in 0..41 {
                for i in 0..41 {
                    let [x, y, z] = [i, j, k].map(|c| grid(c, 41));
                    assert_eq!(v.value(i, j, k, 0), marschner_lobb(x, y, z) as f32);
                }
            }
        }
        // Any size works.
        for n in [1, 2, 7] {
            let o = BakeOptions {
                size: Some(n),
                ..Default::default()
            };
            assert_eq!(bake(Kind::MarschnerLobb, &o, None).unwrap().dims().d, n);
        }
    }
}
