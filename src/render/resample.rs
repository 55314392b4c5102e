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
    let wx = axis_weights(from.w as usize, to.w as usize);
    let wy = axis_weights(from.h as usize, to.h as usize);
    let wz = axis_weights(from.d as usize, to.d as usize);
    let (ow, oh) = (to.w as usize, to.h as usize);
    let iw = from.w as usize;
    let mut out = vec![0.0f32; ow * oh * to.d as usize * ch];
    out.par_chunks_mut(ow * oh * ch)
        .enumerate()
        .for_each(|(z, plane)| {
            let mut line = vec![0.0f32; iw * ch];
            let mut acc = vec![0.0f32; iw * ch];
            for (y, orow) in plane.chunks_exact_mut(ow * ch).enumerate() {
                acc.fill(0.0);
                for &(k, a) in &wz[z] {
                    for &(j, b) in &wy[y] {
                        row(from.voxel_index(0, j as u32, k as u32), iw, &mut line);
                        let w = a * b;
                        for (s, &v) in acc.iter_mut().zip(&line) {
                            *s += w * v;
                        }
                    }
                }
                for (o, wxs) in orow.chunks_exact_mut(ch).zip(&wx) {
                    for &(i, c) in wxs {
                        for (oc, &ac) in o.iter_mut().zip(&acc[i * ch..(i + 1) * ch]) {
                            *oc += c * ac;
                        }
                    }
                }
            }
        });
    out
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
    fn channels_stay_apart() {
        let d = Dims::new(2, 1, 1);
        let v = vec![1.0, 10.0, 3.0, 30.0];
        assert_eq!(resample(&v, d, 2, Dims::new(1, 1, 1)), vec![2.0, 20.0]);
    }
}
