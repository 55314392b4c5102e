//! Which parts of the 3D view's box outline an iso-surface hides. The
//! outline is painted over the rendered image, so without this its far
//! edges would show through the surface. Each point of an edge is tested
//! by marching the ray from the eye to it through the volume on the CPU,
//! with the renderer's crossing rule (the first change of side of the
//! iso-value), at half-voxel steps: a few hundred thousand trilinear
//! samples a frame for a 512³ volume, a few milliseconds.

use crate::render::ChannelMode;
use crate::session::camera::OrbitCamera;
use crate::volume::Volume;
use glam::{Mat3, Vec3};

/// An iso-surface to test outline points against.
pub struct Occluder<'a> {
    vol: &'a Volume,
    /// The channel the surface is of; None for luminance.
    channel: Option<u8>,
    iso: f32,
    half: Vec3,
    box_from_world: Mat3,
    step: f32,
}

impl<'a> Occluder<'a> {
    /// The iso-surface at `iso` of the scalar `mode` reads, in the box of
    /// half extent `half` turned by `world_from_box`; None when the mode has
    /// no scalar surface.
    pub fn new(
        vol: &'a Volume,
        mode: ChannelMode,
        iso: f64,
        half: Vec3,
        world_from_box: Mat3,
    ) -> Option<Self> {
        let channel = match mode {
            ChannelMode::R => Some(0),
            ChannelMode::G => Some(1),
            ChannelMode::B => Some(2),
            ChannelMode::A => Some(3),
            ChannelMode::Luminance => None,
            _ => return None,
        };
        let d = vol.dims().to_array();
        let step = (0..3)
            .map(|a| 2.0 * half[a] / d[a] as f32)
            .fold(f32::INFINITY, f32::min)
            * 0.5;
        Some(Self {
            vol,
            channel: channel.map(|c: u8| c.min(vol.channels - 1)),
            iso: iso as f32,
            half,
            box_from_world: world_from_box.transpose(),
            step,
        })
    }

    /// The scalar at box-local point q (trilinear, clamped to the edges).
    fn value(&self, q: Vec3) -> f32 {
        let d = self.vol.dims().to_array();
        let mut i0 = [0u32; 3];
        let mut i1 = [0u32; 3];
        let mut f = [0.0f32; 3];
        for a in 0..3 {
            let x = ((q[a] / (2.0 * self.half[a]) + 0.5) * d[a] as f32 - 0.5)
                .clamp(0.0, (d[a] - 1) as f32);
            let i = (x as u32).min(d[a].saturating_sub(2));
            i0[a] = i;
            i1[a] = (i + 1).min(d[a] - 1);
            f[a] = x - i as f32;
        }
        let at = |i: u32, j: u32, k: u32| match self.channel {
            Some(c) => self.vol.value(i, j, k, c),
            None => {
                let c = |n: u8| self.vol.value(i, j, k, n.min(self.vol.channels - 1));
                0.2126 * c(0) + 0.7152 * c(1) + 0.0722 * c(2)
            }
        };
        let l = |a: f32, b: f32, t: f32| a + (b - a) * t;
        let (x0, x1) = (i0[0], i1[0]);
        let c00 = l(at(x0, i0[1], i0[2]), at(x1, i0[1], i0[2]), f[0]);
        let c10 = l(at(x0, i1[1], i0[2]), at(x1, i1[1], i0[2]), f[0]);
        let c01 = l(at(x0, i0[1], i1[2]), at(x1, i0[1], i1[2]), f[0]);
        let c11 = l(at(x0, i1[1], i1[2]), at(x1, i1[1], i1[2]), f[0]);
        l(l(c00, c10, f[1]), l(c01, c11, f[1]), f[2])
    }

    /// True when the surface lies between the eye and world point `p` (a
    /// point on the box's outline).
    pub fn hides(&self, cam: &OrbitCamera, p: Vec3) -> bool {
        let (fwd, _, _) = cam.basis();
        let (origin, dir) = if cam.perspective {
            let e = cam.eye();
            (e, (p - e).normalize_or(fwd))
        } else {
            (p - fwd * 1e3, fwd)
        };
        let (o, d) = (self.box_from_world * origin, self.box_from_world * dir);
        let target = (p - origin).dot(dir);
        // Where the ray enters the box (local, axis-aligned).
        let inv = Vec3::ONE / d.map(|x| if x.abs() < 1e-12 { 1e-12 } else { x });
        let a = (-self.half - o) * inv;
        let b = (self.half - o) * inv;
        let t_in = a.min(b).max_element().max(0.0);
        // Stop a step short of the point itself: it is on the box's face.
        let t_end = target - self.step;
        if t_end <= t_in {
            return false;
        }
        let mut t = t_in;
        let mut prev = self.value(o + d * t);
        while t < t_end {
            t = (t + self.step).min(t_end);
            let s = self.value(o + d * t);
            if !s.is_nan() && !prev.is_nan() && (prev >= self.iso) != (s >= self.iso) {
                return true;
            }
            prev = s;
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Dims, Samples};

    #[test]
    fn a_solid_ball_hides_the_far_side_of_the_box_only() {
        // Distance from the centre, 16³: the iso-surface 4 is a ball of
        // radius 4 voxels.
        let n = 16u32;
        let mut s = Vec::new();
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let c = |x: u32| x as f32 + 0.5 - n as f32 / 2.0;
                    s.push((c(i).powi(2) + c(j).powi(2) + c(k).powi(2)).sqrt());
                }
            }
        }
        let v = Volume::new(Dims::new(n, n, n), 1, Samples::F32(s.into())).unwrap();
        let half = Vec3::splat(0.5);
        let occ = Occluder::new(&v, ChannelMode::R, 4.0, half, Mat3::IDENTITY).unwrap();
        let cam = OrbitCamera {
            yaw: 0.0,
            pitch: 0.0,
            distance: 3.0,
            perspective: true,
            ..OrbitCamera::default()
        };
        // The eye is on +z: the far face's centre is behind the ball, the
        // near face's centre and a far corner are not.
        assert!(occ.hides(&cam, Vec3::new(0.0, 0.0, -0.5)));
        assert!(!occ.hides(&cam, Vec3::new(0.0, 0.0, 0.5)));
        assert!(!occ.hides(&cam, Vec3::new(0.5, 0.5, -0.5)));
        assert!(Occluder::new(&v, ChannelMode::Rgba, 4.0, half, Mat3::IDENTITY).is_none());
    }
}
