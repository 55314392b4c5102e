//! The chapter's "ball of light" glow: attenuation about the volume's
//! centre, with a choice of falloff curve. d is the distance from the centre
//! in [−1,1]³ space divided by the radius, so every curve is 1 at the centre
//! and 0 from d = 1 outward.
//!
//! Unlike `sphere`, which keeps the chapter's truncating byte conversion,
//! this kind rounds to nearest like every other bake.

use super::{centre, Field};

/// The falloff curve of [`point_light`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Curve {
    /// 1 − d², the chapter's.
    #[default]
    Quadratic,
    /// 1 − smoothstep(0, 1, d) = 1 − 3d² + 2d³: flat at the centre and at the edge.
    Smoothstep,
    /// 1/(1 + k d²), windowed by (1 − d⁴)² so it reaches 0 at d = 1 with zero
    /// slope (the window of Karis 2013, "Real Shading in Unreal Engine 4").
    InverseSquare,
}

impl Curve {
    /// Every curve.
    pub const ALL: [Curve; 3] = [Curve::Quadratic, Curve::Smoothstep, Curve::InverseSquare];

    /// The command-line name.
    pub const fn name(self) -> &'static str {
        match self {
            Curve::Quadratic => "quadratic",
            Curve::Smoothstep => "smoothstep",
            Curve::InverseSquare => "inverse-square",
        }
    }

    /// Parse a command-line name (case-insensitive).
    pub fn parse(s: &str) -> Option<Curve> {
        let s = s.to_ascii_lowercase();
        Curve::ALL.into_iter().find(|c| c.name() == s)
    }

    /// A formula for the metadata.
    pub fn describe(self, k: f64) -> String {
        match self {
            Curve::Quadratic => "quadratic: 1 - d^2".into(),
            Curve::Smoothstep => "smoothstep: 1 - (3d^2 - 2d^3)".into(),
            Curve::InverseSquare => format!("inverse-square: (1 - d^4)^2 / (1 + {k} d^2)"),
        }
    }
}

/// Attenuation at normalised distance `d` (0 at the centre, 1 at the
/// radius) with `curve`; `k` is the inverse-square constant. 0 for d ≥ 1 and
/// for non-finite d.
pub fn point_light(d: f64, curve: Curve, k: f64) -> f64 {
    if !d.is_finite() || d >= 1.0 {
        return 0.0;
    }
    let d = d.abs();
    let d2 = d * d;
    match curve {
        Curve::Quadratic => 1.0 - d2,
        Curve::Smoothstep => 1.0 - d2 * (3.0 - 2.0 * d),
        Curve::InverseSquare => {
            let w = 1.0 - d2 * d2;
            w * w / (1.0 + k.max(0.0) * d2)
        }
    }
}

/// The `point-light` kind.
pub(super) struct PointField {
    pub(super) n: u32,
    pub(super) radius: f64,
    pub(super) curve: Curve,
    pub(super) k: f64,
}

impl Field for PointField {
    const CHANNELS: usize = 1;
    #[inline]
    fn eval(&self, i: u32, j: u32, k: u32, out: &mut [f64; 4]) {
        let [x, y, z] = [i, j, k].map(|c| centre(c, self.n));
        let d = (x * x + y * y + z * z).sqrt() / self.radius;
        out[0] = point_light(d, self.curve, self.k);
    }
}

#[cfg(test)]
mod tests {
    use super::super::{bake, BakeOptions, Kind, TexelFormat};
    use super::*;

    #[test]
    fn curves_hand_values() {
        for c in Curve::ALL {
            assert_eq!(point_light(0.0, c, 25.0), 1.0, "{c:?}");
            assert_eq!(point_light(1.0, c, 25.0), 0.0, "{c:?}");
            assert_eq!(point_light(1.5, c, 25.0), 0.0, "{c:?}");
            assert_eq!(point_light(f64::NAN, c, 25.0), 0.0, "{c:?}");
            // Strictly falling on (0, 1).
            let mut prev = 1.0;
            for s in 1..100 {
                let v = point_light(s as f64 / 100.0, c, 25.0);
                assert!(v < prev && v > 0.0, "{c:?} at {s}");
                prev = v;
            }
        }
        assert_eq!(point_light(0.5, Curve::Quadratic, 0.0), 0.75);
        assert_eq!(point_light(0.5, Curve::Smoothstep, 0.0), 0.5);
        // (1 − 1/16)² / (1 + 25/4) = 0.87890625 / 7.25.
        let v = point_light(0.5, Curve::InverseSquare, 25.0);
        assert!((v - 0.87890625 / 7.25).abs() < 1e-15);
        // k = 0: the window alone.
        assert_eq!(point_light(0.5, Curve::InverseSquare, 0.0), 0.87890625);
    }

    #[test]
    fn quadratic_at_32_is_the_sphere_up_to_rounding() {
        let opts = BakeOptions {
            size: Some(32),
            ..Default::default()
        };
        let p = bake(Kind::PointLight, &opts, None).unwrap();
        let s = bake(Kind::Sphere, &opts, None).unwrap();
        let (crate::volume::Samples::U8(p), crate::volume::Samples::U8(s)) = (p.data(), s.data())
        else {
            panic!("u8 expected")
        };
        let mut rounded_up = 0;
        for (a, b) in p.iter().zip(s) {
            // The chapter truncates; this kind rounds.
            assert!(*a == *b || *a == *b + 1, "{a} {b}");
            rounded_up += (*a != *b) as usize;
        }
        assert!(rounded_up > 0);
    }

    #[test]
    fn radius_scales_the_ball() {
        let opts = BakeOptions {
            size: Some(20),
            format: Some(TexelFormat::R32f),
            radius: Some(0.5),
            curve: Curve::Smoothstep,
            ..Default::default()
        };
        let v = bake(Kind::PointLight, &opts, None).unwrap();
        // Voxel 14 is at x = 0.45, inside radius 0.5; voxel 15 at 0.55 is out.
        let x = centre(14, 20);
        let want = point_light((x * x + 2.0 * 0.0025).sqrt() / 0.5, Curve::Smoothstep, 0.0);
        assert!((v.value(14, 10, 10, 0) as f64 - want).abs() < 1e-7);
        assert!(want > 0.0);
        assert_eq!(v.value(15, 10, 10, 0), 0.0);
        assert_eq!(Curve::parse("Inverse-Square"), Some(Curve::InverseSquare));
        assert_eq!(Curve::parse("linear"), None);
    }
}
