//! The chapter's specular lookup table: f(N·H, |H|, k) = (N·H / |H|)^k,
//! with N·H < 0 taken as 0.
//!
//! Axes (texel centres, (i + 0.5)/N):
//! - s = N·H in [0,1];
//! - t = |H| in [0,1] (or H·H with `t_is_hh`, which is what the chapter's
//!   shader actually fetches: `dot3 r0.g, r1, r1`; then |H| = √t);
//! - r in [0,1] maps to the exponent k = 1 + (kmax − 1)·r, so a shader
//!   passes r = (k − 1)/(kmax − 1).
//!
//! Edge cases, defined so no texel is ever NaN:
//! - |H| = 0 (V = −L, the half vector vanishes; 0/0 when N·H = 0 too): 0,
//!   no highlight.
//! - N·H > |H|: impossible for a unit N (N·H ≤ |N||H| = |H|), so such texels
//!   lie outside the domain; the ratio is clamped to 1, giving 1.
//! - non-finite inputs give 0.

use super::{texcoord, Field};

/// What the baked values are, for the metadata.
pub(super) const VALUES_DOC: &str =
    "(clamp(N.H/|H|, 0, 1))^k; |H| = 0 gives 0; N.H > |H| (outside the domain) gives 1";

/// (N·H / |H|)^k with the edge cases of the module doc.
pub fn specular(n_dot_h: f64, h_len: f64, k: f64) -> f64 {
    if !(n_dot_h.is_finite() && h_len.is_finite() && k.is_finite()) {
        return 0.0;
    }
    if h_len <= 0.0 || n_dot_h <= 0.0 {
        return 0.0;
    }
    let ratio = (n_dot_h / h_len).min(1.0);
    ratio.powf(k.max(0.0))
}

/// The `specular-lut` kind.
pub(super) struct SpecularField {
    pub(super) n: u32,
    pub(super) kmax: f64,
    pub(super) t_is_hh: bool,
}

impl Field for SpecularField {
    const CHANNELS: usize = 1;
    #[inline]
    fn eval(&self, i: u32, j: u32, k: u32, out: &mut [f64; 4]) {
        let s = texcoord(i, self.n);
        let t = texcoord(j, self.n);
        let h_len = if self.t_is_hh { t.sqrt() } else { t };
        let exponent = 1.0 + (self.kmax - 1.0) * texcoord(k, self.n);
        out[0] = specular(s, h_len, exponent);
    }
}

#[cfg(test)]
mod tests {
    use super::super::{bake, BakeOptions, Kind, TexelFormat};
    use super::*;

    #[test]
    fn hand_values() {
        assert_eq!(specular(0.5, 1.0, 2.0), 0.25);
        assert!((specular(0.3, 0.6, 3.0) - 0.125).abs() < 1e-15);
        assert_eq!(specular(0.7, 0.7, 64.0), 1.0);
        assert_eq!(specular(-0.2, 0.5, 4.0), 0.0);
    }

    #[test]
    fn hard_cases_are_defined() {
        // |H| = 0: 0, whether N·H is 0 (0/0) or not.
        assert_eq!(specular(0.0, 0.0, 8.0), 0.0);
        assert_eq!(specular(0.5, 0.0, 8.0), 0.0);
        assert_eq!(specular(0.5, -0.0, 8.0), 0.0);
        // Tiny |H| with N·H ≤ |H|: a proper ratio.
        assert_eq!(specular(1e-300, 2e-300, 1.0), 0.5);
        // N·H > |H|, outside the domain: the ratio clamps to 1.
        assert_eq!(specular(0.9, 0.3, 8.0), 1.0);
        assert_eq!(specular(1e-10, 1e-300, 64.0), 1.0);
        // Nothing non-finite gets through.
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(specular(x, 0.5, 2.0), 0.0);
            assert_eq!(specular(0.5, x, 2.0), 0.0);
            assert_eq!(specular(0.5, 0.7, x), 0.0);
        }
    }

    #[test]
    fn every_texel_is_finite_and_in_range() {
        for (kmax, t_is_hh) in [(64.0, false), (1e6, true), (1.0, false)] {
            let opts = BakeOptions {
                size: Some(24),
                format: Some(TexelFormat::R32f),
                kmax,
                t_is_hh,
                ..Default::default()
            };
            let v = bake(Kind::SpecularLut, &opts, None).unwrap();
            let crate::volume::Samples::F32(d) = v.data() else {
                panic!("f32 expected")
            };
            assert!(d.iter().all(|x| x.is_finite() && (0.0..=1.0).contains(x)));
        }
    }

    #[test]
    fn axes_are_as_documented() {
        let n = 16;
        let opts = BakeOptions {
            size: Some(n),
            format: Some(TexelFormat::R32f),
            ..Default::default()
        };
        let v = bake(Kind::SpecularLut, &opts, None).unwrap();
        // Texel (i, j, k): s = (i+.5)/16, t = (j+.5)/16, k = 1 + 63(k+.5)/16.
        let (i, j, k) = (9u32, 11u32, 3u32);
        let s = (i as f64 + 0.5) / 16.0;
        let t = (j as f64 + 0.5) / 16.0;
        let e = 1.0 + 63.0 * (k as f64 + 0.5) / 16.0;
        assert!((v.value(i, j, k, 0) as f64 - (s / t).powf(e)).abs() < 1e-7);
        // s > t: outside the domain, 1.
        assert_eq!(v.value(12, 3, 7, 0), 1.0);
        // Falls with k along r.
        assert!(v.value(i, j, 0, 0) > v.value(i, j, 15, 0));
        // The H·H axis reads √t.
        let hh = bake(
            Kind::SpecularLut,
            &BakeOptions {
                t_is_hh: true,
                ..opts
            },
            None,
        )
        .unwrap();
        let want = (s / t.sqrt()).powf(e);
        assert!((hh.value(i, j, k, 0) as f64 - want).abs() < 1e-7);
    }
}
