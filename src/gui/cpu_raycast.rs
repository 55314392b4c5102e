//! A small CPU ray caster used by the bridge when no GPU renderer is
//! available: front-to-back compositing of a scalar field through the
//! transfer function's lookup table, one ray per pixel, rows in parallel.
//! It keeps the 3D view alive on machines where the GPU path fails; it
//! holds a copy of the field downsampled to at most [`MAX_EDGE`] voxels a side.

use crate::session::camera::OrbitCamera;
use crate::volume::Volume;
use egui::{Color32, ColorImage};
use glam::Vec3;
use rayon::prelude::*;

/// Longest edge of the field the CPU path keeps.
pub const MAX_EDGE: u32 = 128;

/// A scalar field normalised to [0, 1] (NaN marks non-finite samples).
pub struct Field {
    n: [usize; 3],
    data: Vec<f32>,
    /// Box half-size in world units (longest side 1).
    pub half: Vec3,
    /// Voxels of the original volume along its longest side: opacity in the
    /// transfer function is per voxel.
    pub voxels_across: f32,
}

impl Field {
    /// Take channel `channel` (or Rec. 709 luminance when None and the
    /// volume has 3+ channels) normalised through `normalise`.
    pub fn new(vol: &Volume, channel: Option<u8>, normalise: impl Fn(f32) -> f32) -> Self {
        let d = vol.dims().to_array();
        let step = d
            .iter()
            .map(|&x| x.div_ceil(MAX_EDGE))
            .max()
            .unwrap_or(1)
            .max(1);
        let n = d.map(|x| x.div_ceil(step) as usize);
        let mut data = Vec::with_capacity(n[0] * n[1] * n[2]);
        let c = vol.channels;
        for k in 0..n[2] {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let (x, y, z) = (i as u32 * step, j as u32 * step, k as u32 * step);
                    let v = match channel {
                        Some(ch) if ch < c => vol.value(x, y, z, ch),
                        Some(_) => 0.0,
                        None if c >= 3 => {
                            0.2126 * vol.value(x, y, z, 0)
                                + 0.7152 * vol.value(x, y, z, 1)
                                + 0.0722 * vol.value(x, y, z, 2)
                        }
                        None => vol.value(x, y, z, 0),
                    };
                    data.push(if v.is_finite() {
                        normalise(v)
                    } else {
                        f32::NAN
                    });
                }
            }
        }
        let ext = vol.grid.extent();
        let m = ext.iter().cloned().fold(f64::MIN_POSITIVE, f64::max);
        let half = Vec3::new(
            (ext[0] / m) as f32 * 0.5,
            (ext[1] / m) as f32 * 0.5,
            (ext[2] / m) as f32 * 0.5,
        );
        let voxels_across = d.iter().copied().max().unwrap_or(1) as f32;
        Self {
            n,
            data,
            half,
            voxels_across,
        }
    }

    fn sample(&self, p: Vec3) -> f32 {
        // p in [0,1]^3 texture space, voxel centres at (i + 0.5) / n.
        let mut i0 = [0usize; 3];
        let mut f = [0f32; 3];
        for a in 0..3 {
            let x = (p[a] * self.n[a] as f32 - 0.5).clamp(0.0, (self.n[a] - 1) as f32);
            i0[a] = x as usize;
            f[a] = x - i0[a] as f32;
        }
        let i1 = [0, 1, 2].map(|a| (i0[a] + 1).min(self.n[a] - 1));
        let at = |i: usize, j: usize, k: usize| self.data[(k * self.n[1] + j) * self.n[0] + i];
        let l = |a: f32, b: f32, t: f32| a + (b - a) * t;
        let c00 = l(at(i0[0], i0[1], i0[2]), at(i1[0], i0[1], i0[2]), f[0]);
        let c10 = l(at(i0[0], i1[1], i0[2]), at(i1[0], i1[1], i0[2]), f[0]);
        let c01 = l(at(i0[0], i0[1], i1[2]), at(i1[0], i0[1], i1[2]), f[0]);
        let c11 = l(at(i0[0], i1[1], i1[2]), at(i1[0], i1[1], i1[2]), f[0]);
        l(l(c00, c10, f[1]), l(c01, c11, f[1]), f[2])
    }
}

/// Background colour of the 3D view.
pub const BACKGROUND: [f32; 3] = [0.08, 0.08, 0.1];

/// Render `field` seen by `cam` into a `w × h` image with `slices` samples
/// across the box, through the 256-entry `lut`.
pub fn render(
    field: &Field,
    lut: &[[f32; 4]],
    cam: &OrbitCamera,
    w: u32,
    h: u32,
    slices: u32,
) -> ColorImage {
    let (w, h) = (w.max(1), h.max(1));
    let aspect = w as f32 / h as f32;
    let dt = 1.0 / slices.max(1) as f32;
    let power = dt * field.voxels_across;
    let lut_n = lut.len().max(1);
    let corrected: Vec<[f32; 4]> = lut
        .iter()
        .map(|c| {
            let a = 1.0 - (1.0 - c[3].clamp(0.0, 1.0)).powf(power);
            [c[0] * a, c[1] * a, c[2] * a, a]
        })
        .collect();
    let mut pixels = vec![Color32::BLACK; (w * h) as usize];
    pixels
        .par_chunks_mut(w as usize)
        .enumerate()
        .for_each(|(y, row)| {
            for (x, px) in row.iter_mut().enumerate() {
                let u = (x as f32 + 0.5) / w as f32 * 2.0 - 1.0;
                let v = 1.0 - (y as f32 + 0.5) / h as f32 * 2.0;
                let (o, d) = cam.ray(u, v, aspect);
                let mut acc = [0f32; 4];
                if let Some((t0, t1)) = hit_box(o, d, field.half) {
                    let mut t = t0 + dt * 0.5;
                    while t < t1 && acc[3] < 0.995 {
                        let p = (o + d * t) / (field.half * 2.0) + Vec3::splat(0.5);
                        let s = field.sample(p);
                        if s.is_finite() {
                            let i = ((s.clamp(0.0, 1.0) * lut_n as f32) as usize).min(lut_n - 1);
                            if let Some(c) = corrected.get(i) {
                                let k = 1.0 - acc[3];
                                for ch in 0..4 {
                                    acc[ch] += k * c[ch];
                                }
                            }
                        }
                        t += dt;
                    }
                }
                let k = 1.0 - acc[3];
                let out = [0, 1, 2].map(|c| acc[c] + k * BACKGROUND[c]);
                *px = Color32::from_rgb(to_srgb8(out[0]), to_srgb8(out[1]), to_srgb8(out[2]));
            }
        });
    ColorImage::new([w as usize, h as usize], pixels)
}

fn to_srgb8(x: f32) -> u8 {
    (x.clamp(0.0, 1.0) * 255.0).round() as u8
}

fn hit_box(o: Vec3, d: Vec3, half: Vec3) -> Option<(f32, f32)> {
    let inv = d.recip();
    let a = (-half - o) * inv;
    let b = (half - o) * inv;
    let t0 = a.min(b).max_element().max(0.0);
    let t1 = a.max(b).min_element();
    (t1 > t0).then_some((t0, t1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::session::tf_model::TransferFunction;

    #[test]
    fn renders_the_volume_in_the_middle_only() {
        let v = crate::session::default_volume::default_volume();
        let f = Field::new(&v, Some(0), |x| x);
        let lut = TransferFunction::grey().lut(256);
        let img = render(&f, &lut, &OrbitCamera::default(), 64, 48, 64);
        assert_eq!(img.size, [64, 48]);
        let bg = Color32::from_rgb(
            to_srgb8(BACKGROUND[0]),
            to_srgb8(BACKGROUND[1]),
            to_srgb8(BACKGROUND[2]),
        );
        assert_eq!(img.pixels[0], bg, "corner misses the box");
        let centre = img.pixels[24 * 64 + 32];
        assert!(
            centre.r() > bg.r() + 20,
            "centre shows the volume: {centre:?}"
        );
    }
}
