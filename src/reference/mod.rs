//! The ground-truth renderer: the emission-absorption integral along every
//! pixel ray, in f64, to a chosen tolerance, with no slices at all.
//!
//! It shares the GPU paths' optical model and conventions and nothing of
//! their discretization: the same camera and rays ([`Camera`],
//! [`View::pixel_ray`]), the same transfer-function semantics (extinction τ
//! per reference voxel, emission E, premultiplied linear RGBA over a
//! transparent black background), the same trilinear reconstruction of the
//! same texels with clamp-to-edge addressing, and the same near-plane start
//! of perspective rays. Each ray is split where it crosses a voxel cell
//! boundary (inside one cell trilinear interpolation is a cubic in the ray
//! parameter) and where the value crosses a transfer-function control point
//! (where τ and E have kinks); each piece is integrated adaptively
//! ([`integrate`]). [`metrics`] compares a renderer's image against it.
//!
//! Only scalar volumes (channel 0 through the transfer function) are
//! modelled; the renderer's other channel modes are not.

pub mod integrate;
pub mod metrics;
pub mod modes;

use crate::tf::TransferFunction;
use crate::view::{world_half_extent, Camera, View};
use crate::volume::Volume;
use glam::DVec3;
use rayon::prelude::*;

pub use integrate::{integrate_ray, RefOptions};
pub use metrics::{compare, Metrics};

/// A scalar volume as the reference reconstructs it.
#[derive(Debug, Clone)]
pub struct RefVolume {
    /// Samples per axis (x, y, z).
    pub dims: [usize; 3],
    /// Scalar values, x fastest.
    pub values: Vec<f64>,
    /// Box half extent in world units (reference voxels).
    pub half_extent: [f64; 3],
    /// World directions of the box axes ([`crate::view::box_axes`]).
    pub box_axes: [[f64; 3]; 3],
}

impl RefVolume {
    /// Channel 0 of a volume, in the shader-visible units (unorm integers
    /// in [0, 1], floats as stored), with the renderer's world box.
    pub fn from_volume(v: &Volume) -> Self {
        let d = v.dims().to_array().map(|x| x as usize);
        let ch = v.channels.max(1) as usize;
        let all = v.data().to_f32(v.normalized);
        let values = all.iter().step_by(ch).map(|&x| x as f64).collect();
        Self {
            dims: d,
            values,
            half_extent: world_half_extent(v),
            box_axes: crate::view::box_axes(v),
        }
    }

    /// From raw values (x fastest) and a half extent.
    pub fn new(dims: [usize; 3], values: Vec<f64>, half_extent: [f64; 3]) -> Option<Self> {
        let n = dims.iter().try_fold(1usize, |a, &b| a.checked_mul(b))?;
        (n == values.len() && n > 0).then_some(Self {
            dims,
            values,
            half_extent,
            box_axes: crate::view::IDENTITY_AXES,
        })
    }

    /// Continuous texel coordinate (sample i sits at i) of world point p on
    /// axis a.
    #[inline]
    pub fn texel_coord(&self, p: DVec3, a: usize) -> f64 {
        (p[a] / (2.0 * self.half_extent[a]) + 0.5) * self.dims[a] as f64 - 0.5
    }

    fn at(&self, i: usize, j: usize, k: usize) -> f64 {
        let [nx, ny, _] = self.dims;
        self.values[(k * ny + j) * nx + i]
    }

    /// Trilinear value at world point p, clamped to the edge samples.
    pub fn sample(&self, p: DVec3) -> f64 {
        let mut i0 = [0usize; 3];
        let mut i1 = [0usize; 3];
        let mut f = [0.0; 3];
        for a in 0..3 {
            let n = self.dims[a];
            let x = self.texel_coord(p, a).clamp(0.0, (n - 1) as f64);
            let x = if x.is_nan() { 0.0 } else { x };
            let i = (x.floor() as usize).min(n.saturating_sub(2));
            i0[a] = i;
            i1[a] = (i + 1).min(n - 1);
            f[a] = (x - i as f64).clamp(0.0, 1.0);
        }
        let l = |a: f64, b: f64, t: f64| a + (b - a) * t;
        let c00 = l(
            self.at(i0[0], i0[1], i0[2]),
            self.at(i1[0], i0[1], i0[2]),
            f[0],
        );
        let c10 = l(
            self.at(i0[0], i1[1], i0[2]),
            self.at(i1[0], i1[1], i0[2]),
            f[0],
        );
        let c01 = l(
            self.at(i0[0], i0[1], i1[2]),
            self.at(i1[0], i0[1], i1[2]),
            f[0],
        );
        let c11 = l(
            self.at(i0[0], i1[1], i1[2]),
            self.at(i1[0], i1[1], i1[2]),
            f[0],
        );
        l(l(c00, c10, f[1]), l(c01, c11, f[1]), f[2])
    }
}

/// The parameter interval [t0, t1] of a ray inside the box and in front of
/// the renderer's near plane, or None.
pub fn ray_interval(view: &View, half: [f64; 3], origin: DVec3, dir: DVec3) -> Option<(f64, f64)> {
    let h = DVec3::from(half);
    let inv = dir.map(|d| 1.0 / if d.abs() < 1e-20 { 1e-20 } else { d });
    let a = (-h - origin) * inv;
    let b = (h - origin) * inv;
    let lo = a.min(b).max_element();
    let hi = a.max(b).min_element();
    let start = if view.ortho {
        0.0
    } else {
        view.near / dir.dot(view.forward).max(1e-4)
    };
    let lo = lo.max(start);
    (hi > lo).then_some((lo, hi))
}

/// Render `width`×`height` premultiplied linear RGBA (row 0 at the top) of
/// `vol` through `tf` seen by `camera`, each pixel to `opts.tol`.
pub fn render(
    vol: &RefVolume,
    tf: &TransferFunction,
    camera: &Camera,
    width: u32,
    height: u32,
    opts: &RefOptions,
) -> Vec<[f64; 4]> {
    let view = camera.view_placed(vol.half_extent, vol.box_axes, width, height);
    let w = width.max(1);
    (0..w * height.max(1))
        .into_par_iter()
        .map(|i| {
            let (origin, dir) = view.pixel_ray(i % w, i / w);
            match ray_interval(&view, vol.half_extent, origin, dir) {
                Some((t0, t1)) => integrate_ray(vol, tf, origin, dir, t0, t1, opts),
                None => [0.0; 4],
            }
        })
        .collect()
}

#[cfg(test)]
mod tests;
