//! What each axis of a stored n-D array is (x, y, z, a channel or time),
//! and the gather that brings its values to volscope's order: channels
//! interleaved, then x fastest, then y, then z. HDF5 datasets and Zarr
//! arrays share it.
//!
//! Named axes (HDF5 DIMENSION_LABELS, vigra `axistags`, Zarr dimension
//! names and NGFF axes) are used by name, at
//! any position. Unnamed ones follow the tomography and microscopy habit:
//! the last three axes are z, y, x (slowest first), any before them time;
//! a 2-D dataset is y, x and a 1-D one x.

use crate::formats::scalar::Pick;
use crate::formats::{FormatError, Result};

/// The role of one stored axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A spatial axis: 0 = x, 1 = y, 2 = z.
    Space(usize),
    /// Channels or components.
    Channel,
    /// Time points (frames).
    Time,
}

/// Roles of the axes of `shape` (slowest first), from `labels` where given.
pub fn roles(shape: &[u64], labels: Option<&[String]>) -> Result<Vec<Role>> {
    let n = shape.len();
    if let Some(l) = labels {
        let mut out = Vec::with_capacity(n);
        for name in l {
            out.push(match name.as_str() {
                "x" => Role::Space(0),
                "y" => Role::Space(1),
                "z" => Role::Space(2),
                "c" | "channel" | "channels" => Role::Channel,
                "t" | "time" => Role::Time,
                other => {
                    return Err(FormatError::Unsupported(format!(
                        "an axis named {other:?} (volscope reads x, y, z, c and t)"
                    )))
                }
            });
        }
        for r in [
            Role::Channel,
            Role::Time,
            Role::Space(0),
            Role::Space(1),
            Role::Space(2),
        ] {
            if out.iter().filter(|&&o| o == r).count() > 1 {
                return Err(FormatError::invalid(format!("two axes are labelled {r:?}")));
            }
        }
        return Ok(out);
    }
    Ok((0..n)
        .map(|a| match n - a {
            1 => Role::Space(0),
            2 => Role::Space(1),
            3 => Role::Space(2),
            _ => Role::Time,
        })
        .collect())
}

/// How a dataset maps to a volume: its dims, channel count and frames.
pub struct Plan {
    /// Voxels along x, y, z.
    pub dims: [u32; 3],
    /// Channels per voxel (1 to 4), or 1 when one component is taken.
    pub channels: usize,
    /// Entries of the channel axis.
    pub components: usize,
    /// Time points.
    pub frames: usize,
    /// Stride, in elements, of one step along x, y, z, channel, time.
    strides: [usize; 5],
}

impl Plan {
    /// The plan for `shape` with `roles`. Leading time axes beyond one are
    /// refused (no file of the kind has two).
    pub fn new(shape: &[u64], roles: &[Role]) -> Result<Self> {
        let mut stride = 1usize;
        let mut strides = [0usize; 5];
        let mut sizes = [1u64; 5];
        let mut times = 0;
        for (a, r) in roles.iter().enumerate().rev() {
            let slot = match r {
                Role::Space(s) => *s,
                Role::Channel => 3,
                Role::Time => {
                    times += 1;
                    4
                }
            };
            if times > 1 {
                return Err(FormatError::Unsupported("more than one time axis".into()));
            }
            strides[slot] = stride;
            sizes[slot] = shape[a];
            stride = stride.saturating_mul(shape[a].min(usize::MAX as u64) as usize);
        }
        let dims = [0, 1, 2].map(|a| u32::try_from(sizes[a]).unwrap_or(u32::MAX));
        let components = sizes[3] as usize;
        Ok(Self {
            dims,
            channels: if components <= 4 { components } else { 1 },
            components,
            frames: sizes[4] as usize,
            strides,
        })
    }

    /// The values of frame `t` (and of component `one` when the channel
    /// axis has more than 4 entries), channels interleaved, x fastest.
    pub fn gather<T: Copy>(&self, src: &[T], t: usize, one: usize) -> Vec<T> {
        let [w, h, d] = self.dims.map(|x| x as usize);
        let [sx, sy, sz, sc, st] = self.strides;
        let comps: Vec<usize> = if self.components <= 4 {
            (0..self.components).collect()
        } else {
            vec![one]
        };
        let mut out = Vec::with_capacity(w * h * d * comps.len());
        for k in 0..d {
            for j in 0..h {
                let row = t * st + k * sz + j * sy;
                for i in 0..w {
                    let at = row + i * sx;
                    out.extend(comps.iter().map(|&c| src[at + c * sc]));
                }
            }
        }
        out
    }
}

/// Frame `t` (component `one`) of an array laid out by `plan`, channels
/// interleaved, x fastest: the pick HDF5 and Zarr readers hand to
/// [`crate::formats::scalar::Scalar::to_samples`].
pub struct FramePick<'a> {
    /// The layout.
    pub plan: &'a Plan,
    /// Time point.
    pub t: usize,
    /// Component, when the channel axis has more than 4 entries.
    pub one: usize,
}

impl Pick for FramePick<'_> {
    fn pick<T: Copy>(&self, v: &[T]) -> Vec<T> {
        self.plan.gather(v, self.t, self.one)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_labelled_channel_axis_anywhere_is_interleaved() {
        // c, z, y, x with 2 channels: element (c, z, y, x) = 1000c + 100z + 10y + x.
        let shape = [2u64, 2, 3, 4];
        let labels: Vec<String> = ["c", "z", "y", "x"].iter().map(|s| s.to_string()).collect();
        let r = roles(&shape, Some(&labels)).unwrap();
        let p = Plan::new(&shape, &r).unwrap();
        assert_eq!((p.dims, p.channels, p.frames), ([4, 3, 2], 2, 1));
        let mut src = Vec::new();
        for c in 0..2 {
            for z in 0..2 {
                for y in 0..3 {
                    for x in 0..4 {
                        src.push(1000 * c + 100 * z + 10 * y + x);
                    }
                }
            }
        }
        let out = p.gather(&src, 0, 0);
        // Voxel (x 3, y 2, z 1): channels 0 and 1 side by side.
        let v = (4 * 3 + 2 * 4 + 3) * 2;
        assert_eq!(&out[v..v + 2], &[123, 1123]);
    }

    #[test]
    fn unnamed_axes_are_time_then_z_y_x() {
        let r = roles(&[3, 5, 6, 7], None).unwrap();
        assert_eq!(
            r,
            vec![Role::Time, Role::Space(2), Role::Space(1), Role::Space(0)]
        );
        let p = Plan::new(&[3, 5, 6, 7], &r).unwrap();
        assert_eq!((p.dims, p.frames), ([7, 6, 5], 3));
        let src: Vec<u32> = (0..3 * 5 * 6 * 7).collect();
        assert_eq!(p.gather(&src, 2, 0)[0], 2 * 5 * 6 * 7);
        assert!(roles(&[2, 2], Some(&["q".to_string(), "x".to_string()])).is_err());
    }
}
