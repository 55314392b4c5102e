//! A channel of a volume on its grid, the form every check works on.
//! A channel is read from the volume's samples in place, not copied: an
//! f64 copy of a 512³ channel is 1.07 GB, and the checks run beside the
//! viewer. Only the mean of several channels is computed, and kept as f32,
//! which holds every shader-visible value exactly (they come from
//! [`crate::volume::Samples::get`] as f32). The checks compute in f64.

use crate::volume::{Dims, Samples, Volume};

/// One channel of level 0, as the shader reads it.
#[derive(Debug, Clone)]
pub struct Field<'a> {
    /// Grid size.
    pub dims: Dims,
    src: Source<'a>,
}

#[derive(Debug, Clone)]
enum Source<'a> {
    /// Channel `c` of `ch` interleaved ones.
    Channel {
        s: &'a Samples,
        ch: usize,
        c: usize,
        normalized: bool,
    },
    /// Computed values, x fastest.
    Owned(Vec<f32>),
}

impl<'a> Field<'a> {
    /// Channel `c` of `v`.
    pub fn channel(v: &'a Volume, c: u8) -> Self {
        Self {
            dims: v.dims(),
            src: Source::Channel {
                s: v.data(),
                ch: v.channels.max(1) as usize,
                c: c as usize,
                normalized: v.normalized,
            },
        }
    }

    /// Values computed elsewhere (x fastest, `dims` of them).
    pub fn from_values(dims: Dims, values: Vec<f32>) -> Self {
        Self {
            dims,
            src: Source::Owned(values),
        }
    }

    /// Luminance-free mean of all channels (used for multi-channel layout
    /// checks).
    pub fn mean_of_channels(v: &'a Volume) -> Self {
        let n = v.channels as usize;
        if n < 2 {
            return Self::channel(v, 0);
        }
        let s = v.data();
        let count = s.len() / n;
        let values = (0..count)
            .map(|i| {
                let sum: f64 = (0..n).map(|c| s.get(i * n + c, v.normalized) as f64).sum();
                (sum / n as f64) as f32
            })
            .collect();
        Self::from_values(v.dims(), values)
    }

    /// Number of values.
    pub fn len(&self) -> usize {
        match &self.src {
            Source::Channel { s, ch, .. } => s.len() / ch,
            Source::Owned(v) => v.len(),
        }
    }

    /// True when there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Value `idx` (x fastest) in f64.
    #[inline]
    pub fn get(&self, idx: usize) -> f64 {
        match &self.src {
            Source::Channel {
                s,
                ch,
                c,
                normalized,
            } => s.get(idx * ch + c, *normalized) as f64,
            Source::Owned(v) => v[idx] as f64,
        }
    }

    /// The values in f64, x fastest.
    pub fn values(&self) -> impl Iterator<Item = f64> + '_ {
        (0..self.len()).map(|i| self.get(i))
    }

    /// Row (j, k) into `out` (the field's width of values), as
    /// [`Self::at`] reads them, converted in one run where the channel is
    /// the only one.
    pub fn row_into(&self, j: u32, k: u32, out: &mut Vec<f32>) {
        let w = self.dims.w as usize;
        let first = self.dims.voxel_index(0, j, k);
        out.resize(w, 0.0);
        match &self.src {
            Source::Channel {
                s,
                ch: 1,
                normalized,
                ..
            } => s.read_run(first, *normalized, out),
            Source::Channel {
                s,
                ch,
                c,
                normalized,
            } => {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = s.get((first + i) * ch + c, *normalized);
                }
            }
            Source::Owned(v) => out.copy_from_slice(&v[first..first + w]),
        }
    }

    /// Value at (i,j,k).
    #[inline]
    pub fn at(&self, i: u32, j: u32, k: u32) -> f64 {
        self.get(self.dims.voxel_index(i, j, k))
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

    /// Smallest and largest finite value, in one pass ((∞, −∞) when there
    /// is none).
    pub fn finite_bounds(&self) -> (f64, f64) {
        self.values()
            .filter(|x| x.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            })
    }

    /// Range of finite values (max − min), at least a tiny epsilon.
    pub fn range(&self) -> f64 {
        let (lo, hi) = self.finite_bounds();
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
