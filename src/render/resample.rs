//! CPU box-filter resampling of interleaved f32 volumes: the mip chain
//! (2×2×2 boxes, correct for odd sizes) and shrinking a volume that is larger
//! than the GPU's 3D texture limit.
//!
//! Each output voxel averages the input over the interval it covers, with
//! partial weights at the ends: output i of m along an axis of n covers input
//! [i·n/m, (i+1)·n/m). For n = 2m that is the plain 2-voxel box; for odd n
//! (n = 5 → 2) the middle voxel is shared (weights 0.4, 0.4, 0.2 | 0.2, 0.4,
//! 0.4), so no input voxel is dropped and the mean is preserved.

use crate::volume::Dims;
use rayon::prelude::*;

/// Weights of input voxels for each output voxel along one axis.
fn axis_weights(n: usize, m: usize) -> Vec<Vec<(usize, f32)>> {
    let r = n as f64 / m as f64;
    (0..m)
        .map(|i| {
            let (a, b) = (i as f64 * r, (i + 1) as f64 * r);
            let mut w = Vec::new();
            let mut j = a.floor() as usize;
            while (j as f64) < b && j < n {
                let lo = a.max(j as f64);
                let hi = b.min(j as f64 + 1.0);
                if hi > lo {
                    w.push((j, ((hi - lo) / r) as f32));
                }
                j += 1;
            }
            w
        })
        .collect()
}

/// Resample along one axis (0 = x, 1 = y, 2 = z).
fn resample_axis(src: &[f32], dims: [usize; 3], ch: usize, axis: usize, m: usize) -> Vec<f32> {
    let mut out_dims = dims;
    out_dims[axis] = m;
    let w = axis_weights(dims[axis], m);
    let [ow, oh, od] = out_dims;
    let mut out = vec![0.0f32; ow * oh * od * ch];
    let row = ow * ch;
    out.par_chunks_mut(row).enumerate().for_each(|(r, line)| {
        let (y, z) = (r % oh, r / oh);
        for x in 0..ow {
            let o = [x, y, z];
            for &(j, wt) in &w[o[axis]] {
                let mut s = o;
                s[axis] = j;
                let si = ((s[2] * dims[1] + s[1]) * dims[0] + s[0]) * ch;
                for c in 0..ch {
                    line[x * ch + c] += wt * src[si + c];
                }
            }
        }
    });
    out
}

/// Box-resample an interleaved volume of `ch` channels from `from` to `to`.
pub fn resample(src: &[f32], from: Dims, ch: usize, to: Dims) -> Vec<f32> {
    let mut dims = [from.w as usize, from.h as usize, from.d as usize];
    let target = [to.w as usize, to.h as usize, to.d as usize];
    let mut cur: Option<Vec<f32>> = None;
    for axis in 0..3 {
        if dims[axis] != target[axis] {
            let next = resample_axis(cur.as_deref().unwrap_or(src), dims, ch, axis, target[axis]);
            dims[axis] = target[axis];
            cur = Some(next);
        }
    }
    cur.unwrap_or_else(|| src.to_vec())
}

/// Box-resample a volume read a row at a time through
/// `row(first_voxel, n, out)` (n voxels of `ch` channels into `out`) from
/// `from` to `to`, with the weights of [`resample`]. No f32 copy of the
/// input is made, which for a large level 0 is four times its bytes.
///
/// Rows, not voxels: each output row sums the input rows its box covers
/// (weights along y and z) into one accumulator, then filters that along
/// x. Every input sample is converted once per output row that covers it,
/// in a loop without a per-sample dispatch on its type: level 1 of a 512³
/// u8 volume took 0.91 s on 2 cores reading voxel by voxel.
pub fn resample_with(
    row: impl Fn(usize, usize, &mut [f32]) + Sync,
    from: Dims,
    ch: usize,
    to: Dims,
) -> Vec<f32> {
    let w = Weights::new(from, to);
    let (ow, oh) = (to.w as usize, to.h as usize);
    let mut out = vec![0.0f32; ow * oh * to.d as usize * ch];
    out.par_chunks_mut(ow * oh * ch)
        .enumerate()
        .for_each(|(z, plane)| w.plane(&row, from, ch, z, plane));
    out
}

/// [`resample_with`] with each output plane encoded as soon as it is
/// summed: `encode(values, out)` writes a plane's f32 values as its bytes,
/// `bytes_per_value` each. Only the encoded level is kept; an f32 copy of
/// level 1 of a u8 volume would be half the volume's bytes (32 GiB for a
/// 4096³ u8 file), four times level 1's texels.
pub fn resample_encoded(
    row: impl Fn(usize, usize, &mut [f32]) + Sync,
    from: Dims,
    ch: usize,
    to: Dims,
    bytes_per_value: usize,
    encode: impl Fn(&[f32], &mut [u8]) + Sync,
) -> Vec<u8> {
    let w = Weights::new(from, to);
    let per_plane = to.w as usize * to.h as usize * ch;
    let mut out = vec![0u8; per_plane * to.d as usize * bytes_per_value];
    out.par_chunks_mut(per_plane * bytes_per_value)
        .enumerate()
        .for_each_init(
            || vec![0.0f32; per_plane],
            |plane, (z, bytes)| {
                plane.fill(0.0);
                w.plane(&row, from, ch, z, plane);
                encode(plane, bytes);
            },
        );
    out
}

/// `count` levels of the mip chain below a level of `dims` read through
/// `row`, each encoded as it is built ([`resample_encoded`]) and the next
/// built from it, decoded a row at a time by `decode(bytes, out)`. The
/// levels are held only as texels. A level below the first is the box
/// mean of the stored (rounded) texels of the one above, which is what a
/// GPU's own mip generation averages too; for 8-bit texels that adds at
/// most half a step per level to the f32 chain's values.
pub fn encoded_chain(
    row: impl Fn(usize, usize, &mut [f32]) + Sync,
    dims: Dims,
    ch: usize,
    count: usize,
    bytes_per_value: usize,
    encode: impl Fn(&[f32], &mut [u8]) + Sync,
    decode: impl Fn(&[u8], &mut [f32]) + Sync,
) -> Vec<Vec<u8>> {
    let count = count.min(dims.full_mip_count().saturating_sub(1) as usize);
    let mut out: Vec<Vec<u8>> = Vec::with_capacity(count);
    if count == 0 {
        return out;
    }
    out.push(resample_encoded(
        row,
        dims,
        ch,
        dims.mip(1),
        bytes_per_value,
        &encode,
    ));
    for l in 2..=count as u32 {
        let prev = out.last().map(Vec::as_slice).unwrap_or_default();
        let b = ch * bytes_per_value;
        let row = |f: usize, n: usize, o: &mut [f32]| decode(&prev[f * b..(f + n) * b], o);
        let next = resample_encoded(
            row,
            dims.mip(l - 1),
            ch,
            dims.mip(l),
            bytes_per_value,
            &encode,
        );
        out.push(next);
    }
    out
}

/// The per-axis weights of one resampling, and the plane loop that
/// [`resample_with`] and [`resample_encoded`] share.
struct Weights {
    x: Vec<Vec<(usize, f32)>>,
    y: Vec<Vec<(usize, f32)>>,
    z: Vec<Vec<(usize, f32)>>,
}

impl Weights {
    fn new(from: Dims, to: Dims) -> Self {
        Self {
            x: axis_weights(from.w as usize, to.w as usize),
            y: axis_weights(from.h as usize, to.h as usize),
            z: axis_weights(from.d as usize, to.d as usize),
        }
    }

    /// Output plane `z` into `plane` (zeroed, ow·oh·ch values).
    fn plane(
        &self,
        row: &(impl Fn(usize, usize, &mut [f32]) + Sync),
        from: Dims,
        ch: usize,
        z: usize,
        plane: &mut [f32],
    ) {
        let iw = from.w as usize;
        let ow = self.x.len();
        let mut line = vec![0.0f32; iw * ch];
        let mut acc = vec![0.0f32; iw * ch];
        for (y, orow) in plane.chunks_exact_mut(ow * ch).enumerate() {
            acc.fill(0.0);
            for &(k, a) in &self.z[z] {
                for &(j, b) in &self.y[y] {
                    row(from.voxel_index(0, j as u32, k as u32), iw, &mut line);
                    let w = a * b;
                    for (s, &v) in acc.iter_mut().zip(&line) {
                        *s += w * v;
                    }
                }
            }
            for (o, wxs) in orow.chunks_exact_mut(ch).zip(&self.x) {
                for &(i, c) in wxs {
                    for (oc, &ac) in o.iter_mut().zip(&acc[i * ch..(i + 1) * ch]) {
                        *oc += c * ac;
                    }
                }
            }
        }
    }
}

/// The full mip chain below `level0` (levels 1.. down to 1×1×1), each level
/// halving every axis (rounding down, never below 1) as `Dims::mip` does.
pub fn mip_chain(level0: &[f32], dims: Dims, ch: usize) -> Vec<Vec<f32>> {
    let n = dims.full_mip_count();
    let mut out: Vec<Vec<f32>> = Vec::new();
    for l in 1..n {
        let prev_dims = dims.mip(l - 1);
        let prev = out.last().map(Vec::as_slice).unwrap_or(level0);
        let row =
            |f: usize, n: usize, o: &mut [f32]| o.copy_from_slice(&prev[f * ch..(f + n) * ch]);
        out.push(resample_with(row, prev_dims, ch, dims.mip(l)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn even_mip_is_the_2x2x2_mean() {
        let d = Dims::new(2, 2, 2);
        let v: Vec<f32> = (0..8).map(|i| i as f32).collect();
        let m = mip_chain(&v, d, 1);
        assert_eq!(m.len(), 1);
        assert_eq!(m[0], vec![3.5]);
    }

    #[test]
    fn odd_sizes_keep_the_mean_and_use_every_voxel() {
        let d = Dims::new(5, 3, 7);
        let v: Vec<f32> = (0..105).map(|i| ((i * 37) % 11) as f32).collect();
        let mean = v.iter().sum::<f32>() / 105.0;
        let m = mip_chain(&v, d, 1);
        assert_eq!(m.len(), 2); // 2x1x3, 1x1x1
        let l1 = &m[0];
        assert_eq!(l1.len(), 2 * 3);
        assert!((l1.iter().sum::<f32>() / 6.0 - mean).abs() < 1e-4);
        assert!((m[1][0] - mean).abs() < 1e-4);
        // 5 → 2 along x: weights 0.4 0.4 0.2 | 0.2 0.4 0.4.
        let w = axis_weights(5, 2);
        assert_eq!(w[0].len(), 3);
        assert!((w[0][2].1 - 0.2).abs() < 1e-6);
        assert!((w[1][0].1 - 0.2).abs() < 1e-6);
    }

    #[test]
    fn resampling_rows_equals_resampling_the_copy() {
        // 7×5×6 of two channels to 3×2×4 (odd and uneven ratios): the row
        // reader gives what the f32 copy gives, to f32 rounding.
        let from = Dims::new(7, 5, 6);
        let to = Dims::new(3, 2, 4);
        let v: Vec<f32> = (0..7 * 5 * 6 * 2).map(|i| ((i * 29) % 13) as f32).collect();
        let want = resample(&v, from, 2, to);
        let got = resample_with(
            |f, n, out| out.copy_from_slice(&v[f * 2..(f + n) * 2]),
            from,
            2,
            to,
        );
        assert_eq!(got.len(), want.len());
        for (a, b) in got.iter().zip(&want) {
            assert!((a - b).abs() < 1e-4, "{a} vs {b}");
        }
    }

    #[test]
    fn the_encoded_chain_is_the_f32_chain_to_a_step_per_level() {
        // 9×6×5 (odd sizes, three levels below): 8-bit levels built from
        // the level above's stored texels are within half a step per level
        // of the f32 chain, and exactly its rounding at level 1.
        let d = Dims::new(9, 6, 5);
        let v: Vec<f32> = (0..9 * 6 * 5)
            .map(|i| ((i * 37) % 23) as f32 / 22.0)
            .collect();
        let want = mip_chain(&v, d, 1);
        let enc = |x: &[f32], o: &mut [u8]| {
            for (b, &y) in o.iter_mut().zip(x) {
                *b = (y.clamp(0.0, 1.0) * 255.0).round() as u8;
            }
        };
        let dec = |b: &[u8], o: &mut [f32]| {
            for (y, &x) in o.iter_mut().zip(b) {
                *y = x as f32 / 255.0;
            }
        };
        let row = |f: usize, n: usize, o: &mut [f32]| o.copy_from_slice(&v[f..f + n]);
        let got = encoded_chain(row, d, 1, 99, 1, enc, dec);
        assert_eq!(got.len(), want.len());
        assert_eq!(got.len(), 3);
        for (l, (g, w)) in got.iter().zip(&want).enumerate() {
            assert_eq!(g.len(), w.len(), "level {}", l + 1);
            let worst = g
                .iter()
                .zip(w)
                .map(|(&b, &x)| (b as f32 - x * 255.0).abs())
                .fold(0.0f32, f32::max);
            assert!(
                worst <= 0.5 * (l + 1) as f32 + 1e-3,
                "level {}: {worst} steps",
                l + 1
            );
        }
        let l1: Vec<u8> = want[0].iter().map(|&x| (x * 255.0).round() as u8).collect();
        assert_eq!(got[0], l1);
        // Fewer levels when asked.
        assert_eq!(encoded_chain(row, d, 1, 1, 1, enc, dec).len(), 1);
    }

    #[test]
    fn channels_stay_apart() {
        let d = Dims::new(2, 1, 1);
        let v = vec![1.0, 10.0, 3.0, 30.0];
        assert_eq!(resample(&v, d, 2, Dims::new(1, 1, 1)), vec![2.0, 20.0]);
    }
}
