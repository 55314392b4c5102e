//! The orbit camera and the per-frame view it gives for a box and an image.
//!
//! Matrices are built by hand in f64 (right-handed view space looking down
//! −z, WebGPU clip space with z in [0, 1], the same convention as glam's
//! `camera::rh::proj::directx`): the CPU reference renderer needs them in
//! double precision, and the GPU gets the same numbers rounded to f32.

use glam::{DMat4, DVec3, DVec4};
use serde::{Deserialize, Serialize};

/// An orbit camera around a target point (the volume's centre unless
/// panned).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    /// Rotation about +y in degrees; 0 looks down −z.
    pub azimuth_deg: f64,
    /// Tilt above the xz plane in degrees.
    pub elevation_deg: f64,
    /// Distance from the centre in bounding-sphere radii (1 = on the sphere;
    /// below √3/… the eye is inside the box and slices clip at the near plane).
    pub distance: f64,
    /// Orthographic instead of perspective.
    pub ortho: bool,
    /// Vertical field of view (perspective) in degrees.
    pub fov_y_deg: f64,
    /// Orthographic: half the view height in bounding-sphere radii.
    pub ortho_half_height: f64,
    /// The point looked at and orbited, in world units (the box is centred
    /// on the origin). Panning moves it: the viewer pans by moving the
    /// camera, so perspective parallax stays right.
    #[serde(default)]
    pub target: [f64; 3],
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            azimuth_deg: 30.0,
            elevation_deg: 20.0,
            distance: 3.0,
            ortho: false,
            fov_y_deg: 40.0,
            ortho_half_height: 1.05,
            target: [0.0; 3],
        }
    }
}

/// Box axes along the world axes: textures, and volumes with no rotation.
pub const IDENTITY_AXES: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// A camera placed for one box and image size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Eye position (world).
    pub eye: DVec3,
    /// Unit view direction.
    pub forward: DVec3,
    /// Unit image-right direction.
    pub right: DVec3,
    /// Unit image-up direction.
    pub up: DVec3,
    /// Orthographic projection.
    pub ortho: bool,
    /// Near and far clip depths along `forward`.
    pub near: f64,
    /// Far clip depth.
    pub far: f64,
    /// Depth range of the box along `forward` (may start behind the eye).
    pub box_depth: (f64, f64),
    /// World from view, clip from world and its inverse.
    pub clip_from_world: DMat4,
    /// Inverse of `clip_from_world`.
    pub world_from_clip: DMat4,
    /// Image size in pixels.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// World size of one pixel at depth 1 (perspective) or anywhere (ortho).
    pub pixel_footprint: f64,
}

impl Camera {
    /// Place the camera for a box of half extent `half` (world units, centred
    /// on the origin) and an image of `width`×`height`.
    pub fn view(&self, half: [f64; 3], width: u32, height: u32) -> View {
        self.view_placed(half, IDENTITY_AXES, width, height)
    }

    /// [`Camera::view`] for a box whose axes point along `axes` in the world
    /// (`axes[a]`: the unit world direction of box axis a, an orthonormal
    /// set, a reflection allowed). The camera orbits in the world; the view
    /// returned is expressed in box space (the box axis-aligned and centred
    /// on the origin), so the renderers march the box as they always do and
    /// a flipped or rotated volume lands where its affine puts it.
    pub fn view_placed(
        &self,
        half: [f64; 3],
        axes: [[f64; 3]; 3],
        width: u32,
        height: u32,
    ) -> View {
        let half = DVec3::from(half);
        let radius = half.length().max(1e-9);
        let (az, el) = (
            self.azimuth_deg.to_radians(),
            self.elevation_deg.to_radians(),
        );
        let dir_to_eye = DVec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos());
        let dist = if self.distance.is_finite() {
            self.distance.max(0.0)
        } else {
            3.0
        };
        let target = DVec3::from(self.target);
        let target = if target.is_finite() {
            target
        } else {
            DVec3::ZERO
        };
        let eye = target + dir_to_eye * dist * radius;
        let forward = -dir_to_eye;
        // d(dir_to_eye)/d(elevation): never parallel to the view direction.
        let up = DVec3::new(-el.sin() * az.sin(), el.cos(), -el.sin() * az.cos());
        let right = forward.cross(up).normalize();
        let up = right.cross(forward).normalize();
        // World to box: the transpose of the orthonormal box-to-world axes.
        let m = glam::DMat3::from_cols_array_2d(&axes).transpose();
        let (eye, forward, right, up) = (m * eye, m * forward, m * right, m * up);
        let (dmin, dmax) = depth_range(half, eye, forward);
        let near = (dmin - 0.01 * radius).max(1e-3 * radius);
        let far = dmax.max(near * 2.0) + 0.01 * radius;
        let aspect = width.max(1) as f64 / height.max(1) as f64;
        let world_from_view = DMat4::from_cols(
            right.extend(0.0),
            up.extend(0.0),
            (-forward).extend(0.0),
            eye.extend(1.0),
        );
        let view_from_world = world_from_view.inverse();
        let (clip_from_view, footprint) = self.projection((near, far), aspect, radius, height);
        let clip_from_world = clip_from_view * view_from_world;
        View {
            eye,
            forward,
            right,
            up,
            ortho: self.ortho,
            near,
            far,
            box_depth: (dmin, dmax),
            clip_from_world,
            world_from_clip: clip_from_world.inverse(),
            width: width.max(1),
            height: height.max(1),
            pixel_footprint: footprint,
        }
    }

    /// Clip from view for the clip depths `(near, far)` and an image of
    /// `aspect` and `height` pixels (a box of `radius`), and the world size
    /// of one pixel at depth 1 (perspective) or anywhere (ortho).
    fn projection(
        &self,
        (near, far): (f64, f64),
        aspect: f64,
        radius: f64,
        height: u32,
    ) -> (DMat4, f64) {
        if self.ortho {
            let h = self.ortho_half_height.max(1e-6) * radius;
            let w = h * aspect;
            (
                DMat4::from_cols(
                    DVec4::new(1.0 / w, 0.0, 0.0, 0.0),
                    DVec4::new(0.0, 1.0 / h, 0.0, 0.0),
                    DVec4::new(0.0, 0.0, 1.0 / (near - far), 0.0),
                    DVec4::new(0.0, 0.0, near / (near - far), 1.0),
                ),
                2.0 * h / height.max(1) as f64,
            )
        } else {
            let fov = self.fov_y_deg.clamp(1.0, 170.0).to_radians();
            let f = 1.0 / (0.5 * fov).tan();
            (
                DMat4::from_cols(
                    DVec4::new(f / aspect, 0.0, 0.0, 0.0),
                    DVec4::new(0.0, f, 0.0, 0.0),
                    DVec4::new(0.0, 0.0, far / (near - far), -1.0),
                    DVec4::new(0.0, 0.0, near * far / (near - far), 0.0),
                ),
                2.0 / f / height.max(1) as f64,
            )
        }
    }
}

/// The least and greatest depth along `forward` from `eye` of the corners
/// of a box of half extent `half`.
fn depth_range(half: DVec3, eye: DVec3, forward: DVec3) -> (f64, f64) {
    let corners = (0..8).map(|i| {
        DVec3::new(
            if i & 1 == 0 { -half.x } else { half.x },
            if i & 2 == 0 { -half.y } else { half.y },
            if i & 4 == 0 { -half.z } else { half.z },
        )
    });
    let (mut dmin, mut dmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for c in corners {
        let d = (c - eye).dot(forward);
        dmin = dmin.min(d);
        dmax = dmax.max(d);
    }
    (dmin, dmax)
}

impl View {
    /// The ray through the centre of pixel (x, y) (row 0 at the top):
    /// origin and unit direction. Perspective rays start at the eye,
    /// orthographic ones on the near plane. The compute shader does the same
    /// in f32.
    pub fn pixel_ray(&self, x: u32, y: u32) -> (DVec3, DVec3) {
        let ndc_x = (x as f64 + 0.5) / self.width as f64 * 2.0 - 1.0;
        let ndc_y = 1.0 - (y as f64 + 0.5) / self.height as f64 * 2.0;
        let un = |z: f64| {
            let p = self.world_from_clip * DVec4::new(ndc_x, ndc_y, z, 1.0);
            p.truncate() / p.w
        };
        let (pn, pf) = (un(0.0), un(1.0));
        if self.ortho {
            (pn, self.forward)
        } else {
            (self.eye, (pf - pn).normalize())
        }
    }

    /// Depth of the ray origin along `forward` (0 for perspective).
    pub fn origin_depth(&self, origin: DVec3) -> f64 {
        (origin - self.eye).dot(self.forward)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_view_sees_the_box_centre_at_the_image_centre() {
        let v = Camera::default().view([16.0; 3], 64, 48);
        let c = v.clip_from_world * DVec4::new(0.0, 0.0, 0.0, 1.0);
        assert!((c.x / c.w).abs() < 1e-12 && (c.y / c.w).abs() < 1e-12);
        let z = c.z / c.w;
        assert!(z > 0.0 && z < 1.0);
        assert!((v.forward.length() - 1.0).abs() < 1e-12);
        assert!(v.forward.dot(v.up).abs() < 1e-12);
    }

    #[test]
    fn azimuth_zero_looks_down_minus_z_with_y_up() {
        let cam = Camera {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
            ..Camera::default()
        };
        let v = cam.view([1.0; 3], 10, 10);
        assert!((v.forward - DVec3::new(0.0, 0.0, -1.0)).length() < 1e-12);
        assert!((v.up - DVec3::Y).length() < 1e-12);
        assert!((v.right - DVec3::X).length() < 1e-12);
        // Straight down works too.
        let top = Camera {
            elevation_deg: 90.0,
            ..cam
        }
        .view([1.0; 3], 10, 10);
        assert!(top.right.is_finite() && top.up.is_finite());
    }

    #[test]
    fn a_target_moves_the_eye_and_stays_at_the_image_centre() {
        for ortho in [false, true] {
            let target = [3.0, -2.0, 1.5];
            let v = Camera {
                ortho,
                target,
                ..Camera::default()
            }
            .view([16.0; 3], 64, 48);
            let c = v.clip_from_world * DVec3::from(target).extend(1.0);
            assert!((c.x / c.w).abs() < 1e-12 && (c.y / c.w).abs() < 1e-12);
            let centred = Camera {
                ortho,
                ..Camera::default()
            }
            .view([16.0; 3], 64, 48);
            assert!((v.eye - centred.eye - DVec3::from(target)).length() < 1e-12);
            assert!((v.forward - centred.forward).length() < 1e-12);
        }
    }

    #[test]
    fn pixel_rays_pass_through_their_pixels() {
        for ortho in [false, true] {
            let cam = Camera {
                ortho,
                ..Camera::default()
            };
            let v = cam.view([8.0, 4.0, 2.0], 32, 16);
            let (o, d) = v.pixel_ray(5, 11);
            let p = o + d * (v.near + v.far) * 0.5;
            let c = v.clip_from_world * p.extend(1.0);
            let px = (c.x / c.w + 1.0) * 0.5 * 32.0;
            let py = (1.0 - c.y / c.w) * 0.5 * 16.0;
            assert!(
                (px - 5.5).abs() < 1e-9 && (py - 11.5).abs() < 1e-9,
                "{px} {py}"
            );
        }
    }
}
