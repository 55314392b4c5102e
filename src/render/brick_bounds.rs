//! Per-brick bounds of the value a projection takes, for brick skipping in
//! MIP and MinIP.
//!
//! A brick whose greatest value cannot raise a ray's running maximum
//! (MinIP: whose least value cannot lower its running minimum) changes
//! nothing on that ray, so the march steps over it and the image is the
//! same. That holds only if the bounds hold for every sample the march can
//! take inside the brick:
//!
//! - a trilinear sample reads texels up to one texel outside its brick, so
//!   the bounds are those of the brick's texels with a one-texel apron
//!   ([`super::brick_ranges`]);
//! - the texture unit interpolates in finite precision, which can land an
//!   ulp or so past the texels it blends, so each range is widened by
//!   [`WIDEN`] of the values' magnitude;
//! - a brick whose apron holds a NaN or an infinity (or nothing read) is
//!   unbounded and never skipped.
//!
//! Pure arithmetic over the ranges [`super::bricks::BrickGrid`] keeps; no
//! GPU here.

/// How far a brick's range is widened on each side, as a fraction of the
/// largest magnitude it holds (of the scalar, and for luminance of the
/// colour channels it is made from, which can cancel). Interpolation
/// rounding is a few ulps, 2⁻²² or so; 2⁻¹⁶ is far past it and still far
/// below an 8-bit step (2⁻⁸), so it costs skipping almost nothing.
pub const WIDEN: f32 = 1.0 / 65536.0;

/// One brick's values: (least, greatest, largest magnitude to widen by),
/// or None when the brick may hold anything (NaN, infinity, unread).
pub type Range = Option<(f32, f32, f32)>;

/// The bounds of every brick from its range: widened, as pairs of f32 bit
/// patterns (low, high) in brick order, the layout
/// shaders/slice_compute.wgsl reads (`brick_bound_at`).
pub fn bounds(ranges: &[Range]) -> Vec<u32> {
    ranges
        .iter()
        .flat_map(|r| {
            let (lo, hi) = match *r {
                Some((lo, hi, mag)) if lo <= hi && lo.is_finite() && hi.is_finite() => {
                    let pad = mag.abs() * WIDEN;
                    (lo - pad, hi + pad)
                }
                _ => (f32::NEG_INFINITY, f32::INFINITY),
            };
            [lo.to_bits(), hi.to_bits()]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pairs(v: &[u32]) -> Vec<(f32, f32)> {
        v.chunks_exact(2)
            .map(|p| (f32::from_bits(p[0]), f32::from_bits(p[1])))
            .collect()
    }

    #[test]
    fn ranges_are_widened_past_rounding_and_well_inside_an_8_bit_step() {
        let b = pairs(&bounds(&[Some((0.1, 0.9, 0.9)), Some((-2.0, -1.0, 2.0))]));
        assert!(b[0].0 < 0.1 && b[0].0 > 0.1 - 1e-4, "{:?}", b[0]);
        assert!(b[0].1 > 0.9 && b[0].1 < 0.9 + 1e-4, "{:?}", b[0]);
        // Both ends move out, however the signs fall.
        assert!(b[1].0 < -2.0 && b[1].1 > -1.0, "{:?}", b[1]);
        // Sixteen ulps of 1.0 at least: past any interpolation rounding.
        let one = pairs(&bounds(&[Some((1.0, 1.0, 1.0))]))[0];
        assert!(one.1 >= 1.0 + 16.0 * f32::EPSILON, "{one:?}");
    }

    #[test]
    fn unbounded_bricks_are_never_skipped() {
        let all = (f32::NEG_INFINITY, f32::INFINITY);
        // A NaN, an infinity, or an empty range (nothing read).
        for r in [None, Some((0.0, f32::INFINITY, 1.0)), Some((1.0, 0.0, 1.0))] {
            assert_eq!(pairs(&bounds(&[r]))[0], all, "{r:?}");
        }
    }

    #[test]
    fn widening_follows_the_magnitude_given() {
        // Luminance near 0 from large colour channels that cancel: the
        // channels' magnitude, not the value's, sets the margin.
        let b = pairs(&bounds(&[Some((-1e-3, 1e-3, 1000.0))]));
        assert!(b[0].1 >= 1e-3 + 1000.0 * WIDEN * 0.99, "{:?}", b[0]);
        let b = pairs(&bounds(&[Some((0.0, 0.0, 0.0))]));
        assert_eq!(b[0], (0.0, 0.0));
    }
}
