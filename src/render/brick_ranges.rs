//! A brick grid's value ranges, read from level-0 texels a row at a time
//! ([`super::bricks::BrickGrid::build_with`]). Each brick gets two:
//!
//! - its own texels' range, which empty-space skipping widens by whole
//!   neighbouring bricks (a pre-integrated slab reaches further than one
//!   texel, [`super::bricks`]);
//! - the range of its texels and the one-texel apron around them: exactly
//!   the texels a trilinear or nearest sample inside the brick can read.
//!   MIP and MinIP skip by these ([`super::brick_bounds`]). Widening by
//!   whole bricks instead would bound each brick by a 24³ neighbourhood,
//!   which on a noise volume lets a ray's running maximum pass a third as
//!   many bricks as the 10³ apron does.
//!
//! Each layer of bricks (BRICK slices) is one task and every texel is read
//! once: a row's runs, with the texel either side of each, go to the
//! bricks of its own row of bricks and of the row it borders; a layer's
//! first and last slices are kept apart as well, for the aprons of the
//! layers either side, which are joined in when every layer is done.

use super::bricks::BRICK;
use crate::volume::Dims;
use rayon::prelude::*;

/// Scalars tracked per brick: R, G, B, A, luminance, |2c − 1|, |c|.
pub(super) const SCALARS: usize = 7;

/// One brick's (min, max) of every scalar.
pub(super) type Ranges = [(f32, f32); SCALARS];

/// The range of nothing.
const NONE: (f32, f32) = (f32::INFINITY, f32::NEG_INFINITY);

/// The scalars the transfer function can see in texel `t` of `ch` channels
/// (missing channels read as the texture pads them: 0, alpha 1).
pub(super) fn scalars(t: &[f32], ch: usize) -> [f32; SCALARS] {
    let g = |c: usize| {
        if c < ch {
            t[c]
        } else if c == 3 {
            1.0
        } else {
            0.0
        }
    };
    let (r, gg, b, a) = (g(0), g(1), g(2), g(3));
    let bx2 = ((2.0 * r - 1.0).powi(2) + (2.0 * gg - 1.0).powi(2) + (2.0 * b - 1.0).powi(2)).sqrt();
    let len = (r * r + gg * gg + b * b).sqrt();
    [r, gg, b, a, 0.2126 * r + 0.7152 * gg + 0.0722 * b, bx2, len]
}

/// Every brick's ranges (x fastest), each with whether a NaN was among
/// its texels.
pub(super) struct Ranged {
    /// The bricks' own texels.
    pub own: Vec<(Ranges, bool)>,
    /// Their texels and the one-texel apron around them.
    pub apron: Vec<(Ranges, bool)>,
}

/// A span with whether a NaN was among the texels it was taken over.
type Flagged<T> = (T, bool);

/// A range of values that joins another: one scalar's, or every scalar's.
trait Span: Copy {
    const EMPTY: Self;
    fn join(&mut self, o: &Self);
}

impl Span for (f32, f32) {
    const EMPTY: Self = NONE;
    #[inline]
    fn join(&mut self, o: &Self) {
        self.0 = self.0.min(o.0);
        self.1 = self.1.max(o.1);
    }
}

impl Span for Ranges {
    const EMPTY: Self = [NONE; SCALARS];
    #[inline]
    fn join(&mut self, o: &Self) {
        for (a, b) in self.iter_mut().zip(o) {
            a.join(b);
        }
    }
}

#[inline]
fn join<T: Span>(a: &mut Flagged<T>, b: &Flagged<T>) {
    a.0.join(&b.0);
    a.1 |= b.1;
}

/// What one row of texels gives each brick along x: the span of its own
/// run and of the run with the texel either side, with NaN flags.
struct RowSpans<T> {
    own: Vec<(T, bool)>,
    apron: Vec<(T, bool)>,
}

/// One layer's spans: its bricks' own, their aprons within the layer's
/// slices, and the apron spans of its first and last slice alone (the
/// apron slices of the layers before and after it).
struct Folded<T> {
    own: Vec<(T, bool)>,
    apron: Vec<(T, bool)>,
    first: Vec<(T, bool)>,
    last: Vec<(T, bool)>,
}

#[inline]
fn join_row<T: Span>(to: &mut [(T, bool)], from: &[(T, bool)]) {
    for (a, b) in to.iter_mut().zip(from) {
        join(a, b);
    }
}

/// Fold the rows of layer `bz` into its bricks: `row(j, k, spans)` fills
/// row (j, k)'s spans, or returns false when there is no such row. A row
/// is in its own brick and, on a brick's first or last row, in the apron
/// of the brick beside it.
fn fold_layer<T: Span>(
    dims: Dims,
    bz: u32,
    mut row: impl FnMut(u32, u32, &mut RowSpans<T>) -> bool,
) -> Folded<T> {
    let [bx, by] = [dims.w, dims.h].map(|n| n.div_ceil(BRICK) as usize);
    let empty = vec![(T::EMPTY, false); bx * by];
    let mut f = Folded {
        own: empty.clone(),
        apron: empty.clone(),
        first: empty.clone(),
        last: empty,
    };
    let mut spans = RowSpans {
        own: vec![(T::EMPTY, false); bx],
        apron: vec![(T::EMPTY, false); bx],
    };
    let b = BRICK as usize;
    let (k0, k1) = (bz * BRICK, ((bz + 1) * BRICK).min(dims.d));
    for k in k0..k1 {
        for j in 0..dims.h {
            if !row(j, k, &mut spans) {
                continue;
            }
            let (j, r) = (j as usize, j as usize / b);
            join_row(&mut f.own[r * bx..(r + 1) * bx], &spans.own);
            let lo = if j % b == 0 { r.saturating_sub(1) } else { r };
            let hi = if j % b == b - 1 {
                (r + 1).min(by - 1)
            } else {
                r
            };
            for rr in lo..=hi {
                let at = rr * bx..(rr + 1) * bx;
                join_row(&mut f.apron[at.clone()], &spans.apron);
                if k == k0 {
                    join_row(&mut f.first[at.clone()], &spans.apron);
                }
                if k + 1 == k1 {
                    join_row(&mut f.last[at], &spans.apron);
                }
            }
        }
    }
    f
}

/// Every layer folded in parallel (`row` fills a layer's row spans), and
/// each layer's aprons joined with the slices that border it.
fn fold_all<T: Span + Send + Sync>(
    dims: Dims,
    row: impl Fn(u32, u32, u32, &mut Vec<f32>, &mut RowSpans<T>) -> bool + Sync,
) -> (Vec<Flagged<T>>, Vec<Flagged<T>>) {
    // One layer of bricks (BRICK slices) per task: a 1024³ volume is a
    // billion voxels, half a minute on one core.
    let layers: Vec<Folded<T>> = (0..dims.d.div_ceil(BRICK))
        .into_par_iter()
        .map(|bz| {
            let mut line = Vec::new();
            fold_layer(dims, bz, |j, k, sp| row(bz, j, k, &mut line, sp))
        })
        .collect();
    let mut own = Vec::with_capacity(layers.first().map_or(0, |l| l.own.len()) * layers.len());
    let mut apron = Vec::with_capacity(own.capacity());
    for (z, l) in layers.iter().enumerate() {
        own.extend_from_slice(&l.own);
        let mut a = l.apron.clone();
        if z > 0 {
            join_row(&mut a, &layers[z - 1].last);
        }
        if let Some(next) = layers.get(z + 1) {
            join_row(&mut a, &next.first);
        }
        apron.extend(a);
    }
    (own, apron)
}

/// The apron spans of a row from its own spans: each run joined with the
/// texel either side of it, whose span `texel(i)` gives.
#[inline]
fn apron_row<T: Span>(spans: &mut RowSpans<T>, w: usize, texel: impl Fn(usize) -> (T, bool)) {
    let b = BRICK as usize;
    for (i, a) in spans.apron.iter_mut().enumerate() {
        *a = spans.own[i];
        if i > 0 {
            join(a, &texel(i * b - 1));
        }
        if (i + 1) * b < w {
            join(a, &texel((i + 1) * b));
        }
    }
}

/// The least and greatest of `run` but its NaNs, and whether it holds
/// one. Compare-and-select rather than `f32::min`, which the compiler can
/// turn into vector instructions: this is the loop over every texel.
#[inline]
fn run_span(run: &[f32]) -> ((f32, f32), bool) {
    if let Ok(full) = <&[f32; BRICK as usize]>::try_from(run) {
        return run_span_of(full);
    }
    run_span_of(run)
}

#[inline]
fn run_span_of<'a>(run: impl IntoIterator<Item = &'a f32>) -> ((f32, f32), bool) {
    let (mut lo, mut hi, mut nan) = (f32::INFINITY, f32::NEG_INFINITY, false);
    for &x in run {
        // A NaN compares false, so it never becomes an end.
        lo = if x < lo { x } else { lo };
        hi = if x > hi { x } else { hi };
        nan |= x.is_nan();
    }
    ((lo, hi), nan)
}

/// Row spans of R in a one-channel row: each run's, and the same joined
/// with the texel either side of it, in one pass.
fn value_row(line: &[f32], spans: &mut RowSpans<(f32, f32)>) {
    let b = BRICK as usize;
    let at = |i: usize| line.get(i).map_or(NONE, |&x| (x, x));
    let nan_at = |i: usize| line.get(i).is_some_and(|x| x.is_nan());
    for (i, (o, a)) in spans.own.iter_mut().zip(spans.apron.iter_mut()).enumerate() {
        let ((lo, hi), nan) = run_span(&line[i * b..((i + 1) * b).min(line.len())]);
        *o = ((lo, hi), nan);
        let (l, r) = (i.wrapping_mul(b).wrapping_sub(1), (i + 1) * b);
        let (el, er) = (at(l), at(r));
        *a = (
            (lo.min(el.0).min(er.0), hi.max(el.1).max(er.1)),
            nan | nan_at(l) | nan_at(r),
        );
    }
}

/// Row spans of every scalar in a row of `ch` channels.
fn scalar_row(line: &[f32], ch: usize, spans: &mut RowSpans<Ranges>) {
    let texel = |i: usize| {
        let s = scalars(&line[i * ch..(i + 1) * ch], ch);
        (s.map(|x| (x, x)), s.iter().any(|x| x.is_nan()))
    };
    spans.own.fill((Ranges::EMPTY, false));
    let b = BRICK as usize;
    for i in 0..line.len() / ch {
        join(&mut spans.own[i / b], &texel(i));
    }
    apron_row(spans, line.len() / ch, texel);
}

/// The ranges of every brick of a volume of `dims` with `ch` channels,
/// read by `row` (voxels `first..first + n`).
pub(super) fn brick_ranges(
    dims: Dims,
    ch: usize,
    row: &(impl Fn(usize, usize, &mut [f32]) -> bool + Sync),
) -> Ranged {
    let w = dims.w as usize;
    let read = |j: u32, k: u32, line: &mut Vec<f32>| {
        line.resize(w * ch, 0.0);
        row(dims.voxel_index(0, j, k), w, line)
    };
    if ch != 1 {
        let (own, apron) = fold_all(dims, |_, j, k, line, sp| {
            read(j, k, line) && {
                scalar_row(line, ch, sp);
                true
            }
        });
        return Ranged { own, apron };
    }
    let (own, apron) = fold_all(dims, |_, j, k, line, sp| {
        read(j, k, line) && {
            value_row(line, sp);
            true
        }
    });
    let scalars_of = |v: Vec<((f32, f32), bool)>| -> Vec<(Ranges, bool)> {
        let r: Vec<(f32, f32)> = v.iter().map(|x| x.0).collect();
        let mut out = vec![Ranges::EMPTY; r.len()];
        scalar_ranges_over(&r, &mut out);
        out.into_iter().zip(v.iter().map(|x| x.1)).collect()
    };
    Ranged {
        own: scalars_of(own),
        apron: scalars_of(apron),
    }
}

/// The scalars' ranges of one-channel bricks from R's interval `r` in
/// each: every scalar is a function of R alone, monotonic on each side of
/// R = 0 (|c|) and R = ½ (|2c − 1|), so it is taken over R's interval,
/// without the seven scalars of each voxel (half the preparation time of a
/// streamed volume). Over the interval, |c| and |2c − 1| reach 0 and ½
/// where R crosses them, as trilinear samples between the brick's texels
/// do.
fn scalar_ranges_over(r: &[(f32, f32)], ranges: &mut [Ranges]) {
    for (out, &(lo, hi)) in ranges.iter_mut().zip(r) {
        if lo > hi {
            continue;
        }
        for x in [lo, hi, 0.0, 0.5] {
            if x < lo || x > hi {
                continue;
            }
            for (o, y) in out.iter_mut().zip(scalars(&[x], 1)) {
                o.0 = o.0.min(y);
                o.1 = o.1.max(y);
            }
        }
    }
}
