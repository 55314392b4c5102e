//! The chapter's fluorescent-tube light: per texel, the unit light vector
//! toward the nearest point of a segment in RGB and the attenuation in A.
//!
//! - RGB = 0.5·L + 0.5, the bx2 encoding the chapter's shader undoes with
//!   `r0_bx2`, where L is the unit vector from the texel centre to the
//!   nearest point of segment ab (all in the [−1,1]³ volume space). The same
//!   encoding is used at every format, float ones included, so the volume's
//!   semantics are always [`ChannelSemantics::Bx2Vector`].
//! - A = 1 − (d/R)² for distance d < R, 0 beyond (the chapter's quadratic
//!   falloff, about the tube instead of a point).
//! - A texel on the segment (d ≤ 1e-12) has no direction: L = (0,0,0), which
//!   encodes as 0.5 (128 in RGBA8, decoding to +1/255 ≈ 0.004 per component,
//!   a near-zero vector, so N·L ≈ 0 there), with A = 1.
//!
//! Quantisation bounds (RGBA8): each stored component is within 0.5/255 of
//! 0.5·L + 0.5, so the decoded L' = 2c − 1 is within 1/255 of L per
//! component, |L' − L| ≤ √3/255, | |L'| − 1 | ≤ √3/255 and the angle between
//! L' and L is at most asin(√3/255) ≈ 0.39°. RGBA16F: a half float near
//! [0.5, 1] is within 2^−12 of its value, so L' is within 2^−11 per component.
//!
//! [`ChannelSemantics::Bx2Vector`]: crate::volume::ChannelSemantics::Bx2Vector

use super::{centre, Field};

/// Below this distance a texel counts as on the segment.
const ON_SEGMENT: f64 = 1e-12;

/// What the baked values are, for the metadata.
pub(super) const VALUES_DOC: &str = "RGB = 0.5*L + 0.5 (bx2) with L the unit vector to the nearest point of the segment (0 on it, stored 0.5); A = max(1 - (d/R)^2, 0)";

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The point of segment ab nearest to p (a when a = b).
pub fn nearest_on_segment(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    let ab = sub(b, a);
    let len2 = dot(ab, ab);
    if len2 <= 0.0 || !len2.is_finite() {
        return a;
    }
    let t = (dot(sub(p, a), ab) / len2).clamp(0.0, 1.0);
    [a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]]
}

/// Light vector (unit, or zero on the segment) and attenuation at p.
pub fn tube_light(p: [f64; 3], a: [f64; 3], b: [f64; 3], radius: f64) -> ([f64; 3], f64) {
    let q = nearest_on_segment(p, a, b);
    let v = sub(q, p);
    let d = dot(v, v).sqrt();
    let l = if d > ON_SEGMENT {
        v.map(|c| c / d)
    } else {
        [0.0; 3]
    };
    let x = d / radius;
    let att = if x < 1.0 { 1.0 - x * x } else { 0.0 };
    (l, att)
}

/// The `tube-light` kind.
pub(super) struct TubeField {
    pub(super) n: u32,
    pub(super) a: [f64; 3],
    pub(super) b: [f64; 3],
    pub(super) radius: f64,
}

impl Field for TubeField {
    const CHANNELS: usize = 4;
    #[inline]
    fn eval(&self, i: u32, j: u32, k: u32, out: &mut [f64; 4]) {
        let p = [i, j, k].map(|c| centre(c, self.n));
        let (l, att) = tube_light(p, self.a, self.b, self.radius);
        *out = [0.5 * l[0] + 0.5, 0.5 * l[1] + 0.5, 0.5 * l[2] + 0.5, att];
    }
}

#[cfg(test)]
mod tests {
    use super::super::{bake, BakeOptions, Kind, TexelFormat};
    use super::*;
    use crate::volume::ChannelSemantics;

    #[test]
    fn nearest_points() {
        let (a, b) = ([-0.5, 0.0, 0.0], [0.5, 0.0, 0.0]);
        assert_eq!(
            nearest_on_segment([0.25, 0.7, -0.1], a, b),
            [0.25, 0.0, 0.0]
        );
        assert_eq!(nearest_on_segment([0.9, 0.3, 0.0], a, b), b);
        assert_eq!(nearest_on_segment([-3.0, 0.0, 0.0], a, b), a);
        assert_eq!(nearest_on_segment([1.0, 1.0, 1.0], a, a), a);
        let (l, att) = tube_light([0.0, 0.25, 0.0], a, b, 0.5);
        assert_eq!(l, [0.0, -1.0, 0.0]);
        assert_eq!(att, 0.75);
        assert_eq!(tube_light([0.0, 0.6, 0.0], a, b, 0.5).1, 0.0);
    }

    /// Room for the f32 arithmetic of `Volume::value`.
    const SLACK: f64 = 1e-6;

    /// Decode every texel of a bake and check it against the exact light
    /// vector within the format's quantisation.
    fn check_decoded(format: TexelFormat, per_component: f64) {
        let n = 33; // odd: the centre row lies on the default segment
        let opts = BakeOptions {
            size: Some(n),
            format: Some(format),
            ..Default::default()
        };
        let v = bake(Kind::TubeLight, &opts, None).unwrap();
        assert_eq!(v.semantics, ChannelSemantics::Bx2Vector);
        let (a, b, r) = (opts.a, opts.b, 0.5);
        let len_bound = 3f64.sqrt() * per_component;
        let angle_bound = len_bound.asin();
        let (mut on, mut off) = (0, 0);
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let p = [i, j, k].map(|c| centre(c, n));
                    let (l, att) = tube_light(p, a, b, r);
                    let rgb = [0, 1, 2].map(|c| v.value(i, j, k, c) as f64);
                    let alpha = v.value(i, j, k, 3) as f64;
                    assert!((alpha - att).abs() <= per_component / 2.0 + SLACK);
                    if l == [0.0; 3] {
                        // On the segment: the zero vector, stored as 0.5.
                        on += 1;
                        assert!(rgb
                            .iter()
                            .all(|&c| (c - 0.5).abs() <= per_component / 2.0 + SLACK));
                        assert_eq!(alpha, 1.0);
                        continue;
                    }
                    off += 1;
                    let dec = rgb.map(|c| 2.0 * c - 1.0);
                    for c in 0..3 {
                        assert!((dec[c] - l[c]).abs() <= per_component + SLACK);
                    }
                    let len = dot(dec, dec).sqrt();
                    assert!((len - 1.0).abs() <= len_bound + SLACK, "length {len}");
                    let cross = [
                        dec[1] * l[2] - dec[2] * l[1],
                        dec[2] * l[0] - dec[0] * l[2],
                        dec[0] * l[1] - dec[1] * l[0],
                    ];
                    let angle = dot(cross, cross).sqrt().atan2(dot(dec, l));
                    assert!(angle <= angle_bound + SLACK, "angle {angle}");
                }
            }
        }
        // Texels i = 8..=24 of the centre row (x in [-0.5, 0.5]) are on it.
        assert_eq!(on, 17);
        assert_eq!(on + off, n * n * n);
    }

    #[test]
    fn rgba8_decodes_within_quantisation() {
        check_decoded(TexelFormat::Rgba8, 1.0 / 255.0);
        let v = bake(
            Kind::TubeLight,
            &BakeOptions {
                size: Some(33),
                ..Default::default()
            },
            None,
        )
        .unwrap();
        // The zero vector is stored as 128 exactly.
        let crate::volume::Samples::U8(d) = v.data() else {
            panic!("u8 expected")
        };
        let at = v.index(16, 16, 16, 0);
        assert_eq!(&d[at..at + 4], &[128, 128, 128, 255]);
    }

    #[test]
    fn rgba16f_decodes_within_quantisation() {
        check_decoded(TexelFormat::Rgba16f, 1.0 / 2048.0);
    }

    #[test]
    fn options_move_the_segment() {
        let opts = BakeOptions {
            size: Some(16),
            format: Some(TexelFormat::Rgba16f),
            a: [0.0, -1.0, 0.0],
            b: [0.0, 1.0, 0.0],
            radius: Some(2.0),
            ..Default::default()
        };
        let v = bake(Kind::TubeLight, &opts, None).unwrap();
        // Voxel (0, 5, 8): the vector points along +x toward the y axis.
        let dec = [0, 1, 2].map(|c| 2.0 * v.value(0, 5, 8, c) - 1.0);
        let want = tube_light(
            [centre(0, 16), centre(5, 16), centre(8, 16)],
            opts.a,
            opts.b,
            2.0,
        )
        .0;
        for c in 0..3 {
            assert!((dec[c] as f64 - want[c]).abs() < 1.0 / 1024.0);
        }
        assert!(want[0] > 0.9 && want[1] == 0.0);
        // Radius 2 keeps every texel lit.
        assert!(v.stats()[3].min > 0.0);
    }
}
