//! Min/max bricks for empty-space skipping in the compute path.
//!
//! The volume is cut into bricks of [`BRICK`]³ texels; each brick keeps the
//! range of every value the transfer function might see there (each channel,
//! luminance, and vector length). A brick is empty for a frame when the
//! transfer function's extinction is zero over the whole range of it and its
//! neighbours: a trilinear sample inside a brick reads texels at most one
//! texel outside it, and a pre-integrated slab also reaches its back sample
//! one slab further on, so the ring of neighbours consulted grows with the
//! slab length. Skipping an empty brick therefore changes no pixel.

use super::{ChannelMix, ChannelMode};
use crate::tf::TransferFunction;
use crate::volume::Dims;
use rayon::prelude::*;
use std::sync::{Arc, Mutex};

/// Brick edge in texels.
pub const BRICK: u32 = 8;

/// Scalars tracked per brick: R, G, B, A, luminance, |2c − 1|, |c|.
const SCALARS: usize = 7;

/// Per-brick value ranges of level 0.
#[derive(Debug, Clone)]
pub struct BrickGrid {
    /// Bricks along x, y, z.
    pub dims: [u32; 3],
    /// (min, max) of each scalar, brick-major; NaN texels make the brick
    /// never empty.
    ranges: Vec<[(f32, f32); SCALARS]>,
    nan: Vec<bool>,
    channels: u8,
    /// The last occupancy computed and what it was computed for: the flags
    /// only change with the transfer function, the channel and the ring,
    /// and computing them for a 512³ volume (262 144 bricks) took ~30 ms of
    /// CPU per frame when it was redone every frame.
    memo: Arc<Mutex<Option<Memo>>>,
}

#[derive(Debug)]
struct Memo {
    tf: TransferFunction,
    mode: ChannelMode,
    mix: ChannelMix,
    ring: u32,
    flags: Arc<Vec<u32>>,
}

fn scalars(t: &[f32], ch: usize) -> [f32; SCALARS] {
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

/// One brick's (min, max) of every scalar.
type Ranges = [(f32, f32); SCALARS];

impl BrickGrid {
    /// Build from level-0 texels (`channels` per texel, x fastest).
    pub fn build(texels: &[f32], dims: Dims, channels: u8) -> Self {
        let ch = channels as usize;
        Self::build_with(dims, channels, |first, n, out| {
            match texels.get(first * ch..(first + n) * ch) {
                Some(x) => {
                    out.copy_from_slice(x);
                    true
                }
                None => false,
            }
        })
    }

    /// [`Self::build`] from a reader of rows: `row(first, n, out)` fills
    /// `out` with voxels `first..first + n` (`channels` each), or returns
    /// false when there are no such voxels. A large volume's ranges are
    /// taken from its texels as stored, without an f32 copy of them, and a
    /// row at a time, so that the reader converts runs, not single texels.
    pub fn build_with(
        dims: Dims,
        channels: u8,
        row: impl Fn(usize, usize, &mut [f32]) -> bool + Sync,
    ) -> Self {
        let ch = channels as usize;
        let bd = [dims.w, dims.h, dims.d].map(|n| n.div_ceil(BRICK));
        let layer = (bd[0] * bd[1]) as usize;
        // One layer of bricks (BRICK slices) per task: a 1024³ volume is a
        // billion voxels, half a minute on one core.
        let layers: Vec<(Vec<Ranges>, Vec<bool>)> = (0..bd[2])
            .into_par_iter()
            .map(|bz| layer_ranges(dims, ch, bz, &row))
            .collect();
        let mut ranges = Vec::with_capacity(layer * bd[2] as usize);
        let mut nan = Vec::with_capacity(layer * bd[2] as usize);
        for (r, n) in layers {
            ranges.extend(r);
            nan.extend(n);
        }
        Self {
            dims: bd,
            ranges,
            nan,
            channels,
            memo: Arc::new(Mutex::new(None)),
        }
    }

    /// Number of bricks.
    pub fn len(&self) -> usize {
        self.ranges.len()
    }

    /// True when there are no bricks.
    pub fn is_empty(&self) -> bool {
        self.ranges.is_empty()
    }

    /// Which scalar and whether it goes through the transfer function.
    fn scalar_for(&self, mode: ChannelMode) -> usize {
        match mode {
            ChannelMode::R => 0,
            ChannelMode::G => 1,
            ChannelMode::B => 2,
            ChannelMode::A | ChannelMode::Rgba => 3,
            ChannelMode::Luminance => 4,
            ChannelMode::Bx2 if self.channels == 4 => 3,
            ChannelMode::Vector if self.channels == 4 => 3,
            ChannelMode::Bx2 => 5,
            ChannelMode::Vector => 6,
            // Decided per channel in `compute_occupancy`.
            ChannelMode::Mix => 0,
        }
    }

    /// One flag per brick (1 = may contribute, 0 = skip) for this transfer
    /// function and mode (and the channels' windows in
    /// [`ChannelMode::Mix`]), consulting `ring` bricks around each.
    pub fn occupancy(
        &self,
        tf: &TransferFunction,
        mode: ChannelMode,
        mix: &ChannelMix,
        ring: u32,
    ) -> Arc<Vec<u32>> {
        let mut memo = self.memo.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(m) = memo.as_ref() {
            if m.mode == mode && m.ring == ring && m.tf == *tf && m.mix == *mix {
                return Arc::clone(&m.flags);
            }
        }
        let flags = Arc::new(self.compute_occupancy(tf, mode, mix, ring));
        *memo = Some(Memo {
            tf: tf.clone(),
            mode,
            mix: *mix,
            ring,
            flags: Arc::clone(&flags),
        });
        flags
    }

    fn compute_occupancy(
        &self,
        tf: &TransferFunction,
        mode: ChannelMode,
        mix: &ChannelMix,
        ring: u32,
    ) -> Vec<u32> {
        let channels = (self.channels as usize).clamp(1, 4);
        // The mix windows each channel apart, so it needs each one's range.
        let windowed = if mode == ChannelMode::Mix {
            channels
        } else {
            0
        };
        let s = self.scalar_for(mode);
        let vector_len = matches!(s, 5 | 6);
        let [bx, by, bz] = self.dims;
        let idx = |i: u32, j: u32, k: u32| ((k * by + j) * bx + i) as usize;
        let r = ring as i64;
        let brick = |i: u32, j: u32, k: u32| -> u32 {
            let (mut lo, mut hi, mut nan) = (f32::INFINITY, f32::NEG_INFINITY, false);
            let (mut clo, mut chi) = ([f32::INFINITY; 4], [f32::NEG_INFINITY; 4]);
            for dk in -r..=r {
                for dj in -r..=r {
                    for di in -r..=r {
                        let (ii, jj, kk) = (i as i64 + di, j as i64 + dj, k as i64 + dk);
                        if ii < 0
                            || jj < 0
                            || kk < 0
                            || ii >= bx as i64
                            || jj >= by as i64
                            || kk >= bz as i64
                        {
                            continue;
                        }
                        let b = idx(ii as u32, jj as u32, kk as u32);
                        nan |= self.nan[b];
                        lo = lo.min(self.ranges[b][s].0);
                        hi = hi.max(self.ranges[b][s].1);
                        for c in 0..windowed {
                            clo[c] = clo[c].min(self.ranges[b][c].0);
                            chi[c] = chi[c].max(self.ranges[b][c].1);
                        }
                    }
                }
            }
            let busy = if nan {
                true
            } else if lo > hi {
                false
            } else if mode == ChannelMode::Rgba {
                hi > 0.0
            } else if mode == ChannelMode::Mix {
                // A window's weight is monotonic in the value.
                (0..windowed).any(|c| {
                    let w = |x: f32| mix.weight(c, x as f64);
                    tf.max_tau_over(w(clo[c]), w(chi[c])) > 0.0
                })
            } else {
                // Interpolated vectors can be shorter than any texel.
                let lo = if vector_len { 0.0 } else { lo };
                tf.max_tau_over(tf.normalize(lo as f64), tf.normalize(hi as f64)) > 0.0
            };
            busy as u32
        };
        // Brick-major order (x fastest), one z layer of bricks per task.
        (0..bz)
            .into_par_iter()
            .flat_map_iter(|k| (0..by).flat_map(move |j| (0..bx).map(move |i| (i, j, k))))
            .map(|(i, j, k)| brick(i, j, k))
            .collect()
    }
}

/// The ranges and NaN flags of the bricks of layer `bz` (BRICK slices)
/// of a volume of `dims` with `ch` channels, read by `row`.
fn layer_ranges(
    dims: Dims,
    ch: usize,
    bz: u32,
    row: &impl Fn(usize, usize, &mut [f32]) -> bool,
) -> (Vec<Ranges>, Vec<bool>) {
    let bd = [dims.w, dims.h, dims.d].map(|n| n.div_ceil(BRICK));
    let layer = (bd[0] * bd[1]) as usize;
    let w = dims.w as usize;
    let b = BRICK as usize;
    let mut ranges = vec![[(f32::INFINITY, f32::NEG_INFINITY); SCALARS]; layer];
    let mut nan = vec![false; layer];
    let mut line = vec![0.0f32; w * ch];
    if ch == 1 {
        let r = value_ranges(dims, bz, row, &mut line, &mut nan);
        scalar_ranges_over(&r, &mut ranges);
        return (ranges, nan);
    }
    for k in bz * BRICK..((bz + 1) * BRICK).min(dims.d) {
        for j in 0..dims.h {
            if !row(dims.voxel_index(0, j, k), w, &mut line) {
                continue;
            }
            for (i, t) in line.chunks_exact(ch).enumerate() {
                let bi = ((j / BRICK) * bd[0]) as usize + i / b;
                let s = scalars(t, ch);
                for (r, x) in ranges[bi].iter_mut().zip(s) {
                    if x.is_nan() {
                        nan[bi] = true;
                    } else {
                        r.0 = r.0.min(x);
                        r.1 = r.1.max(x);
                    }
                }
            }
        }
    }
    (ranges, nan)
}

/// The interval of R in each brick of layer `bz` of a one-channel volume
/// (rows read by `row` into `line`), NaNs flagged in `nan`.
fn value_ranges(
    dims: Dims,
    bz: u32,
    row: &impl Fn(usize, usize, &mut [f32]) -> bool,
    line: &mut [f32],
    nan: &mut [bool],
) -> Vec<(f32, f32)> {
    let w = dims.w as usize;
    let bricks_x = dims.w.div_ceil(BRICK);
    let mut r = vec![(f32::INFINITY, f32::NEG_INFINITY); nan.len()];
    for k in bz * BRICK..((bz + 1) * BRICK).min(dims.d) {
        for j in 0..dims.h {
            if !row(dims.voxel_index(0, j, k), w, line) {
                continue;
            }
            let first = ((j / BRICK) * bricks_x) as usize;
            for (bi, run) in line.chunks(BRICK as usize).enumerate() {
                let (mut lo, mut hi) = r[first + bi];
                let mut any_nan = false;
                for &x in run.iter() {
                    any_nan |= x.is_nan();
                    lo = lo.min(x);
                    hi = hi.max(x);
                }
                r[first + bi] = (lo, hi);
                nan[first + bi] |= any_nan;
            }
        }
    }
    r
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tf::preset;

    #[test]
    fn one_channel_ranges_are_taken_over_the_interval_of_r() {
        // Bricks that straddle 0 and ½, lie on one side, hold a NaN or are
        // cut by the volume's edge: the ranges taken from R alone must be
        // the per-voxel minimum and maximum of all seven scalars.
        let d = Dims::new(20, 9, 11);
        let n = d.voxel_count().unwrap();
        let t: Vec<f32> = (0..n)
            .map(|v| {
                let [i, j, k] = [v % 20, (v / 20) % 9, v / 180].map(|x| x as f32);
                if v == 700 {
                    f32::NAN
                } else {
                    (0.37 * i - 0.21 * j + 0.13 * k).sin() * (1.0 + 0.1 * k) - 0.1
                }
            })
            .collect();
        let g = BrickGrid::build(&t, d, 1);
        let mut want = vec![[(f32::INFINITY, f32::NEG_INFINITY); SCALARS]; g.len()];
        let mut nan = vec![false; g.len()];
        for (v, &x) in t.iter().enumerate() {
            let (i, j, k) = ((v % 20) as u32, ((v / 20) % 9) as u32, (v / 180) as u32);
            let b = (((k / BRICK) * g.dims[1] + j / BRICK) * g.dims[0] + i / BRICK) as usize;
            for (r, y) in want[b].iter_mut().zip(scalars(&[x], 1)) {
                if y.is_nan() {
                    nan[b] = true;
                } else {
                    r.0 = r.0.min(y);
                    r.1 = r.1.max(y);
                }
            }
        }
        // R, G, B, A and luminance are monotonic in R: the same ranges.
        // |2c − 1| and |c| get their minimum over R's interval, which
        // trilinear samples between the brick's texels reach: at most the
        // per-voxel minimum, and the same maximum.
        for (got, w) in g.ranges.iter().zip(&want) {
            assert_eq!(got[..5], w[..5]);
            for s in 5..SCALARS {
                assert!(
                    got[s].0 <= w[s].0 && got[s].1 == w[s].1,
                    "{s}: {got:?} {w:?}"
                );
            }
        }
        assert!(g
            .ranges
            .iter()
            .zip(&want)
            .any(|(a, b)| a[6].0 == 0.0 && b[6].0 > 0.0));
        assert_eq!(g.nan, nan);
        assert!(nan.iter().any(|&x| x));
        let straddles = |b: &Ranges, c: f32| b[0].0 < c && b[0].1 > c;
        assert!(want.iter().any(|b| straddles(b, 0.0)) && want.iter().any(|b| straddles(b, 0.5)));
    }

    #[test]
    fn empty_bricks_and_their_neighbours() {
        // 16x8x8: left brick all 0, right brick holds 1.0 at its far end.
        let d = Dims::new(16, 8, 8);
        let mut t = vec![0.0f32; 16 * 64];
        for k in 0..8 {
            for j in 0..8 {
                t[d.voxel_index(15, j, k)] = 1.0;
            }
        }
        let g = BrickGrid::build(&t, d, 1);
        assert_eq!(g.dims, [2, 1, 1]);
        let tf = preset("grey").unwrap(); // τ(0) = 0
        assert_eq!(
            *g.occupancy(&tf, ChannelMode::R, &ChannelMix::default(), 0),
            vec![0, 1]
        );
        // With one ring the left brick sees its neighbour's range.
        assert_eq!(
            *g.occupancy(&tf, ChannelMode::R, &ChannelMix::default(), 1),
            vec![1, 1]
        );
        // A spike at 0.5 lies inside [0, 1]: never empty with pre-integration's range.
        let spike = preset("spike").unwrap();
        assert_eq!(
            *g.occupancy(&spike, ChannelMode::R, &ChannelMix::default(), 1),
            vec![1, 1]
        );
        assert_eq!(
            *g.occupancy(&spike, ChannelMode::R, &ChannelMix::default(), 0),
            vec![0, 1]
        );
    }

    #[test]
    fn nan_bricks_are_never_skipped() {
        let d = Dims::new(8, 8, 8);
        let mut t = vec![0.0f32; 512];
        t[3] = f32::NAN;
        let g = BrickGrid::build(&t, d, 1);
        assert_eq!(
            *g.occupancy(
                &preset("grey").unwrap(),
                ChannelMode::R,
                &ChannelMix::default(),
                0
            ),
            vec![1]
        );
    }
}
