//! Layout checks that need no knowledge of the content: a periodic shear
//! from a wrong row pitch, and an sRGB flag on data that is not colour.
//! Flips and axis swaps need a reference direction and are found by the
//! vector checks.

use super::{Expect, Field, Finding, Severity};
use crate::volume::{ChannelSemantics, Volume};
use rayon::prelude::*;

/// Share of row pairs that must agree on one non-zero lag to call it a shear.
pub const SHEAR_SHARE: f64 = 0.6;

/// Layout findings.
pub fn check(v: &Volume, expect: Expect) -> Vec<Finding> {
    let mut out = Vec::new();
    if v.srgb
        && (v.semantics != ChannelSemantics::ColourOpacity
            || !matches!(expect, Expect::Scalar | Expect::Lut))
    {
        out.push(
            Finding::new(
                "srgb-on-data",
                Severity::Warn,
                format!("the file flags sRGB, but the channels hold {:?} data", v.semantics),
                1.0,
                0.0,
            )
            .advise("sampling will decode sRGB and bend the values: write the texture with a UNORM (not _SRGB) format"),
        );
    }
    if let Some(f) = shear(&Field::mean_of_channels(v)) {
        out.push(f);
    }
    out
}

/// Largest lag (texels along x) tried between neighbouring rows.
const MAX_LAG: i64 = 4;
/// Lags tried, −[`MAX_LAG`] to [`MAX_LAG`].
const LAGS: usize = (2 * MAX_LAG + 1) as usize;

/// The lag (in texels along x) that best aligns each row with the next one.
fn shear(f: &Field) -> Option<Finding> {
    let d = f.dims;
    if d.w < 16 || d.h < 4 {
        return None;
    }
    // Slices in parallel, rows read a whole row at a time: sample by
    // sample this was most of a 512³ check's time.
    let (counts, pairs) = (0..d.d)
        .into_par_iter()
        .map(|k| {
            let mut counts = [0u64; LAGS];
            let mut pairs = 0u64;
            let (mut this, mut next) = (Vec::new(), Vec::new());
            f.row_into(0, k, &mut next);
            for j in 0..d.h - 1 {
                std::mem::swap(&mut this, &mut next);
                f.row_into(j + 1, k, &mut next);
                if let Some(lag) = best_lag(&this, &next, d.w as usize) {
                    counts[(lag + MAX_LAG) as usize] += 1;
                    pairs += 1;
                }
            }
            (counts, pairs)
        })
        .reduce(
            || ([0u64; LAGS], 0),
            |(mut a, pa), (b, pb)| {
                for (x, y) in a.iter_mut().zip(b) {
                    *x += y;
                }
                (a, pa + pb)
            },
        );
    if pairs == 0 {
        return None;
    }
    let (idx, &top) = counts
        .iter()
        .enumerate()
        .filter(|(i, _)| *i as i64 != MAX_LAG)
        .max_by_key(|(_, c)| **c)?;
    let lag = idx as i64 - MAX_LAG;
    let share = top as f64 / pairs as f64;
    if share < SHEAR_SHARE {
        return None;
    }
    if !row_ends_alike(f) {
        return None;
    }
    Some(
        Finding::new(
            "row-pitch",
            Severity::Warn,
            format!("{:.0}% of rows line up with the next row shifted by {lag:+} texels: a periodic shear", share * 100.0),
            share,
            SHEAR_SHARE,
        )
        .advise(format!(
            "the row pitch is likely wrong: the data was written {} texels per row (width {} read as {})",
            d.w as i64 + lag,
            d.w as i64 + lag,
            d.w
        )),
    )
}

/// The lag within ±[`MAX_LAG`] that best aligns row `this` with row
/// `next` (`w` texels each): the least mean absolute difference, the
/// smaller lag of a tie. None where the rows are alike at every lag.
fn best_lag(this: &[f32], next: &[f32], w: usize) -> Option<i64> {
    let mut best = (f64::MAX, 0i64);
    let mut flat = true;
    for lag in -MAX_LAG..=MAX_LAG {
        let (mut s, mut n) = (0.0, 0u64);
        let lo = MAX_LAG as usize;
        let hi = w - MAX_LAG as usize;
        let b = &next[(lo as i64 + lag) as usize..(hi as i64 + lag) as usize];
        for (&a, &b) in this[lo..hi].iter().zip(b) {
            let e = (a as f64 - b as f64).abs();
            if e.is_finite() {
                s += e;
                n += 1;
            }
        }
        let m = s / n.max(1) as f64;
        if m > 0.0 {
            flat = false;
        }
        if m < best.0 - 1e-12 || (m <= best.0 + 1e-12 && lag.abs() < best.1.abs()) {
            best = (m, lag);
        }
    }
    (!flat).then_some(best.1)
}

/// With a wrong pitch the end of one row and the start of the next were
/// neighbours in the file, so they are as alike as interior neighbours.
/// Content with slanted structure (a lookup table of s/t) shears too, but
/// its opposite row ends differ.
fn row_ends_alike(f: &Field) -> bool {
    let d = f.dims;
    let (mut across, mut inside, mut n) = (0.0, 0.0, 0u64);
    for k in 0..d.d {
        for j in 0..d.h - 1 {
            let a = (f.at(d.w - 1, j, k) - f.at(0, j + 1, k)).abs();
            let b = (f.at(d.w / 2, j, k) - f.at(d.w / 2 + 1, j, k)).abs();
            if a.is_finite() && b.is_finite() {
                across += a;
                inside += b;
                n += 1;
            }
        }
    }
    !(n == 0 || across > 2.0 * f64::max(inside, 1e-300))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Dims, Samples};

    fn blobs(w: u32, h: u32, d: u32) -> Vec<f32> {
        let mut out = Vec::new();
        for k in 0..d {
            for j in 0..h {
                for i in 0..w {
                    let (x, y, z) = (i as f32 * 0.4, j as f32 * 0.4, k as f32 * 0.3);
                    out.push((x.sin() * y.cos() + (0.7 * x + z).sin()) * 0.25 + 0.5);
                }
            }
        }
        out
    }

    #[test]
    fn wrong_row_pitch_shows_as_shear() {
        let (w, h, d) = (33u32, 32u32, 4u32);
        let src = blobs(w, h, d);
        // Read a 33-wide image as 32 wide: every row starts one texel later.
        let n = 32 * h * d;
        let mis: Vec<f32> = (0..n as usize).map(|i| src[i]).collect();
        let v = Volume::new(Dims::new(32, h, d), 1, Samples::F32(mis.into())).unwrap();
        let f = check(&v, Expect::Scalar);
        let s = f.iter().find(|f| f.id == "row-pitch").expect("shear found");
        assert!(s.advice.contains("width 33 read as 32"), "{s:?}");
        let ok: Vec<f32> = blobs(32, h, d);
        let v = Volume::new(Dims::new(32, h, d), 1, Samples::F32(ok.into())).unwrap();
        assert!(!check(&v, Expect::Scalar)
            .iter()
            .any(|f| f.id == "row-pitch"));
    }
}
