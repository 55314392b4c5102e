//! A channel of a volume on its grid, the form every check works on.
//! Values are kept as f32, which holds every shader-visible value exactly
//! (they come from [`crate::volume::Samples::get`] as f32): half the
//! memory of f64 (537 MB instead of 1.07 GB for 512³), while the checks
//! compute in f64.

use crate::volume::{Dims, Volume};

/// One channel of level 0, as the shader reads it.
#[derive(Debug, Clone)]
pub struct Field {
    /// Grid size.
    pub dims: Dims,
    /// Values, x fastest.
    pub data: Vec<f32>,
}

impl Field {
    /// Channel `c` of `v`.
    pub fn channel(v: &Volume, c: u8) -> Self {
        let n = v.channels as usize;
        let s = v.data();
        let count = s.len() / n;
        let data = (0..count)
            .map(|i| s.get(i * n + c as usize, v.normalized))
            .collect();
        Self {
            dims: v.dims(),
            data,
        }
    }

    /// Luminance-free mean of all channels (used for multi-channel layout
    /// checks).
    pub fn mean_of_channels(v: &Volume) -> Self {
        let n = v.channels as usize;
        let mut f = Self::channel(v, 0);
        if n < 2 {
            return f;
        }
        // Summed in f64 voxel by voxel, without a second channel's copy.
        let s = v.data();
        for (i, a) in f.data.iter_mut().enumerate() {
            let sum: f64 = (0..n).map(|c| s.get(i * n + c, v.normalized) as f64).sum();
            *a = (sum / n as f64) as f32;
        }
        f
    }

    /// Value `idx` (x fastest) in f64.
    #[inline]
    pub fn get(&self, idx: usize) -> f64 {
        self.data[idx] as f64
    }

    /// The values in f64, x fastest.
    pub fn values(&self) -> impl Iterator<Item = f64> + '_ {
        self.data.iter().map(|&x| x as f64)
    }

    /// Value at (i,j,k).
    #[inline]
    pub fn at(&self, i: u32, j: u32, k: u32) -> f64 {
        self.data[self.dims.voxel_index(i, j, k)] as f64
    }

    /// Voxel (i,j,k) of linear index `idx`.
    pub fn ijk(&self, idx: usize) -> [u32; 3] {
        let w = self.dims.w as usize;
        let h = self.dims.h as usize;
        [
            (idx % w) as u32,
            ((idx / w) % h) as u32,
            (idx / (w * h)) as u32,
        ]
    }

    /// Range of finite values (max − min), at least a tiny epsilon.
    pub fn range(&self) -> f64 {
        let (lo, hi) = self
            .data
            .iter()
            .filter(|x| x.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x as f64), b.max(x as f64))
            });
        if hi > lo {
            hi - lo
        } else {
            1e-12
        }
    }

    /// Index of axis `a` (0=x,1=y,2=z) in `ijk` plus size along it.
    pub fn size(&self, axis: usize) -> u32 {
        self.dims.to_array()[axis]
    }
}

/// Step of one quantum of the volume's sample type in shader units, or
/// None for floats (whose error is relative).
pub fn quantum(v: &Volume) -> Option<f64> {
    use crate::volume::SampleType::*;
    if !v.normalized {
        return match v.sample_type() {
            F16 | F32 => None,
            _ => Some(1.0),
        };
    }
    Some(match v.sample_type() {
        U8 => 1.0 / 255.0,
        I8 => 1.0 / 127.0,
        U16 => 1.0 / 65535.0,
        I16 => 1.0 / 32767.0,
        F16 | F32 => return None,
    })
}
