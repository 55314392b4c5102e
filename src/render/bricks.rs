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
//!
//! The same ranges bound what MIP and MinIP can find in a brick
//! ([`BrickGrid::value_bounds`], [`super::brick_bounds`]).

use super::brick_ranges::{brick_ranges, Ranges};
use super::{ChannelMix, ChannelMode};
use crate::tf::TransferFunction;
use crate::volume::Dims;
use rayon::prelude::*;
use std::sync::{Arc, Mutex};

/// Brick edge in texels.
pub const BRICK: u32 = 8;

/// Per-brick value ranges of level 0.
#[derive(Debug, Clone)]
pub struct BrickGrid {
    /// Bricks along x, y, z.
    pub dims: [u32; 3],
    /// (min, max) of each scalar, brick-major; NaN texels make the brick
    /// never empty.
    ranges: Vec<Ranges>,
    nan: Vec<bool>,
    /// The same over each brick's texels and the one-texel apron around
    /// them: what a sample inside the brick can read, which MIP and MinIP
    /// skip by ([`super::brick_ranges`]).
    apron: Vec<(Ranges, bool)>,
    channels: u8,
    /// The last occupancy computed and what it was computed for: the flags
    /// only change with the transfer function, the channel and the ring,
    /// and computing them for a 512³ volume (262 144 bricks) took ~30 ms of
    /// CPU per frame when it was redone every frame.
    memo: Arc<Mutex<Option<Memo>>>,
    /// The projection bounds last computed and the channel mode they are
    /// for ([`Self::value_bounds`]): they do not depend on the transfer
    /// function, so a session computes them once per channel.
    bounds_memo: Arc<Mutex<Option<BoundsMemo>>>,
}

/// The channel mode projection bounds were taken for, and the bounds.
type BoundsMemo = (ChannelMode, Arc<Vec<u32>>);

#[derive(Debug)]
struct Memo {
    tf: TransferFunction,
    mode: ChannelMode,
    mix: ChannelMix,
    ring: u32,
    flags: Arc<Vec<u32>>,
}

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
        let bd = [dims.w, dims.h, dims.d].map(|n| n.div_ceil(BRICK));
        let r = brick_ranges(dims, channels as usize, &row);
        let (ranges, nan) = r.own.into_iter().unzip();
        let apron = r.apron;
        Self {
            dims: bd,
            ranges,
            nan,
            apron,
            channels,
            memo: Arc::new(Mutex::new(None)),
            bounds_memo: Arc::new(Mutex::new(None)),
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

    /// Bounds of the scalar that MIP and MinIP project in `mode`, per
    /// brick with its apron, as f32 bit pairs (low, high): what the
    /// compute march reads to step over bricks that cannot change a ray's
    /// running maximum or minimum ([`super::brick_bounds`]). Colour+opacity
    /// and mixed channels have no one scalar, so their bricks are all
    /// unbounded.
    pub fn value_bounds(&self, mode: ChannelMode) -> Arc<Vec<u32>> {
        let mut memo = self.bounds_memo.lock().unwrap_or_else(|p| p.into_inner());
        if let Some((m, b)) = memo.as_ref() {
            if *m == mode {
                return Arc::clone(b);
            }
        }
        let s = self.scalar_for(mode);
        let scalar = !matches!(mode, ChannelMode::Rgba | ChannelMode::Mix);
        let ranges: Vec<super::brick_bounds::Range> = self
            .apron
            .iter()
            .map(|(r, nan)| {
                let (lo, hi) = r[s];
                // Interpolated vectors can be shorter than any texel, and
                // luminance can cancel between large channels.
                let lo = if matches!(s, 5 | 6) { 0.0 } else { lo };
                let channels = if s == 4 { &r[..3] } else { &r[s..=s] };
                let mag = channels
                    .iter()
                    .fold(0.0f32, |m, c| m.max(c.0.abs()).max(c.1.abs()));
                (scalar && !nan).then_some((lo, hi, mag))
            })
            .collect();
        let b = Arc::new(super::brick_bounds::bounds(&ranges));
        *memo = Some((mode, Arc::clone(&b)));
        b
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

#[cfg(test)]
mod tests {
    use super::super::brick_ranges::{scalars, SCALARS};
    use super::*;
    use crate::tf::preset;

    /// Texels of `d` with `ch` channels: smooth values either side of 0
    /// and ½, and a NaN at voxel 700.
    fn wavy(d: Dims, ch: usize) -> Vec<f32> {
        let n = d.voxel_count().unwrap();
        (0..n * ch)
            .map(|x| {
                let (v, c) = (x / ch, (x % ch) as f32);
                let [i, j, k] = [v % 20, (v / 20) % 9, v / 180].map(|x| x as f32);
                if v == 700 {
                    f32::NAN
                } else {
                    (0.37 * i - 0.21 * j + 0.13 * k + c).sin() * (1.0 + 0.1 * k) - 0.1
                }
            })
            .collect()
    }

    /// Every brick's per-voxel ranges and NaN flags, by brute force, with
    /// `apron` texels more on every side.
    fn brute(t: &[f32], d: Dims, ch: usize, g: &BrickGrid, apron: i64) -> Vec<(Ranges, bool)> {
        let mut want = vec![([(f32::INFINITY, f32::NEG_INFINITY); SCALARS], false); g.len()];
        let span = |b: u32, n: u32| {
            let lo = (b as i64 * BRICK as i64 - apron).max(0);
            lo..((b as i64 + 1) * BRICK as i64 + apron).min(n as i64)
        };
        for (bi, w) in want.iter_mut().enumerate() {
            let b = bi as u32;
            let (x, y, z) = (
                b % g.dims[0],
                (b / g.dims[0]) % g.dims[1],
                b / (g.dims[0] * g.dims[1]),
            );
            for k in span(z, d.d) {
                for j in span(y, d.h) {
                    for i in span(x, d.w) {
                        let v = d.voxel_index(i as u32, j as u32, k as u32);
                        for (r, y) in w.0.iter_mut().zip(scalars(&t[v * ch..(v + 1) * ch], ch)) {
                            w.1 |= y.is_nan();
                            r.0 = r.0.min(y);
                            r.1 = r.1.max(y);
                        }
                    }
                }
            }
        }
        want
    }

    #[test]
    fn one_channel_ranges_are_taken_over_the_interval_of_r() {
        // Bricks that straddle 0 and ½, lie on one side, hold a NaN or are
        // cut by the volume's edge: the ranges taken from R alone, of the
        // brick and of the brick with its apron, must be the per-voxel
        // minimum and maximum of all seven scalars.
        let d = Dims::new(20, 9, 11);
        let t = wavy(d, 1);
        let g = BrickGrid::build(&t, d, 1);
        let own: Vec<_> = g
            .ranges
            .iter()
            .copied()
            .zip(g.nan.iter().copied())
            .collect();
        for (got, apron) in [(&own, 0), (&g.apron, 1)] {
            let want = brute(&t, d, 1, &g, apron);
            // R, G, B, A and luminance are monotonic in R: the same ranges.
            // |2c − 1| and |c| get their minimum over R's interval, which
            // trilinear samples between the brick's texels reach: at most
            // the per-voxel minimum, and the same maximum.
            for ((got, gn), (w, wn)) in got.iter().zip(&want) {
                assert_eq!(got[..5], w[..5], "apron {apron}");
                assert_eq!(gn, wn, "apron {apron}");
                for s in 5..SCALARS {
                    assert!(
                        got[s].0 <= w[s].0 && got[s].1 == w[s].1,
                        "{s}: {got:?} {w:?}"
                    );
                }
            }
            assert!(got
                .iter()
                .zip(&want)
                .any(|(a, b)| a.0[6].0 == 0.0 && b.0[6].0 > 0.0));
            assert!(want.iter().any(|w| w.1) && want.iter().any(|w| !w.1));
            let straddles = |b: &Ranges, c: f32| b[0].0 < c && b[0].1 > c;
            assert!(
                want.iter().any(|b| straddles(&b.0, 0.0))
                    && want.iter().any(|b| straddles(&b.0, 0.5))
            );
        }
        // The apron reaches into the neighbours: wider than the brick's own.
        assert!(g
            .apron
            .iter()
            .zip(&g.ranges)
            .any(|(a, o)| a.0[0].1 > o[0].1));
    }

    #[test]
    fn several_channels_have_their_aprons_texel_by_texel() {
        let d = Dims::new(20, 9, 11);
        for ch in [2, 4] {
            let t = wavy(d, ch);
            let g = BrickGrid::build(&t, d, ch as u8);
            assert_eq!(g.apron, brute(&t, d, ch, &g, 1), "{ch} channels");
            let own: Vec<_> = brute(&t, d, ch, &g, 0).into_iter().map(|x| x.0).collect();
            assert_eq!(g.ranges, own, "{ch} channels");
        }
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
