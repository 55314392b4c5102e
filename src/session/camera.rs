//! The 3D view's orbit camera: yaw/pitch around a target, a distance, and a
//! perspective or orthographic projection. World units here are the
//! volume's box scaled so its longest side is 1, centred on the origin.

use glam::{Mat4, Vec3};
use serde::{Deserialize, Serialize};

/// A view along an axis, for the "view along ±X/±Y/±Z" buttons and keys.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisView {
    /// Looking along +X (from −X).
    PosX,
    /// Looking along −X.
    NegX,
    /// Looking along +Y.
    PosY,
    /// Looking along −Y.
    NegY,
    /// Looking along +Z.
    PosZ,
    /// Looking along −Z.
    NegZ,
}

impl AxisView {
    /// All six, in button order.
    pub const ALL: [AxisView; 6] = [
        AxisView::PosX,
        AxisView::NegX,
        AxisView::PosY,
        AxisView::NegY,
        AxisView::PosZ,
        AxisView::NegZ,
    ];

    /// Button label.
    pub fn label(self) -> &'static str {
        match self {
            AxisView::PosX => "+X",
            AxisView::NegX => "−X",
            AxisView::PosY => "+Y",
            AxisView::NegY => "−Y",
            AxisView::PosZ => "+Z",
            AxisView::NegZ => "−Z",
        }
    }
}

/// Orbit camera state.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct OrbitCamera {
    /// Rotation around the world up axis (y), radians.
    pub yaw: f32,
    /// Elevation, radians, within ±89°.
    pub pitch: f32,
    /// Distance from the target, in box units.
    pub distance: f32,
    /// Point orbited around.
    pub target: [f32; 3],
    /// Perspective (true) or orthographic.
    pub perspective: bool,
    /// Vertical field of view for perspective, radians.
    pub fov_y: f32,
    /// The half extents of the box the camera was fitted to, while it
    /// stays fitted (until a zoom or a pan): the view keeps the whole box
    /// in as its aspect changes (a layout switch, a panel resized, the
    /// first frames' layout settling). Turning keeps it, since the fit is
    /// of the box's bounding sphere.
    #[serde(skip)]
    pub fitted: Option<[f32; 3]>,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self {
            yaw: 0.6,
            pitch: 0.45,
            distance: 2.2,
            target: [0.0; 3],
            perspective: true,
            fov_y: 40f32.to_radians(),
            fitted: None,
        }
    }
}

/// Two cameras are the same when they show the same view: whether one is
/// still fitted to a box is how it reacts to the next layout, not part of
/// what it shows (and not saved).
impl PartialEq for OrbitCamera {
    fn eq(&self, o: &Self) -> bool {
        (
            self.yaw,
            self.pitch,
            self.distance,
            self.target,
            self.perspective,
            self.fov_y,
        ) == (o.yaw, o.pitch, o.distance, o.target, o.perspective, o.fov_y)
    }
}

/// Largest elevation, within ±89° so the up vector never flips.
pub const MAX_PITCH: f32 = 1.553; // 89°

impl OrbitCamera {
    /// Orbit by screen-space drag (radians per point given by `speed`).
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * 0.01;
        self.pitch = (self.pitch + dy * 0.01).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// Pan the target in the view plane by a drag of (dx, dy) points in a
    /// view `height` points tall.
    pub fn pan(&mut self, dx: f32, dy: f32, height: f32) {
        let (_, right, up) = self.basis();
        let scale = self.view_height() / height.max(1.0);
        let t = Vec3::from(self.target) - right * dx * scale + up * dy * scale;
        self.target = t.to_array();
        self.fitted = None;
    }

    /// Zoom by a factor (> 1 moves closer).
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance / factor).clamp(0.2, 50.0);
            self.fitted = None;
        }
    }

    /// Look along an axis, keeping the distance.
    pub fn look_along(&mut self, v: AxisView) {
        let half = std::f32::consts::FRAC_PI_2;
        let (yaw, pitch) = match v {
            AxisView::PosX => (-half, 0.0),
            AxisView::NegX => (half, 0.0),
            AxisView::PosY => (0.0, -MAX_PITCH),
            AxisView::NegY => (0.0, MAX_PITCH),
            AxisView::PosZ => (std::f32::consts::PI, 0.0),
            AxisView::NegZ => (0.0, 0.0),
        };
        self.yaw = yaw;
        self.pitch = pitch;
        self.target = [0.0; 3];
    }

    /// Reset to the default view, keeping the projection.
    pub fn reset(&mut self) {
        *self = Self {
            perspective: self.perspective,
            ..Self::default()
        };
    }

    /// The distance at which a box of half extents `half` (world units:
    /// the longest side is 1) fits, whole, a view of `aspect` =
    /// width/height, whatever its turn: its bounding sphere inside the
    /// narrower of the two fields of view, with 4 % to spare.
    pub fn fit_distance(&self, half: [f32; 3], aspect: f32) -> f32 {
        let r = Vec3::from(half).length().max(1e-3);
        let half_v = self.fov_y.clamp(0.05, 3.0) * 0.5;
        let half_h = (half_v.tan() * aspect.clamp(0.05, 20.0)).atan();
        // Within the session limits (state_limits::DISTANCE).
        (r / half_v.min(half_h).sin() * 1.04).clamp(0.2, 50.0)
    }

    /// [`OrbitCamera::reset`], then back off until the box fits.
    pub fn reset_fitted(&mut self, half: [f32; 3], aspect: f32) {
        self.reset();
        self.distance = self.fit_distance(half, aspect);
        self.fitted = Some(half);
    }

    /// While fitted, move to the distance at which the box fits a view of
    /// `aspect`; otherwise (the user zoomed or panned) leave the camera be.
    pub fn keep_fitted(&mut self, aspect: f32) {
        if let Some(half) = self.fitted {
            let d = self.fit_distance(half, aspect);
            if (d - self.distance).abs() > 1e-5 * d {
                self.distance = d;
            }
        }
    }

    /// Eye position in world space.
    pub fn eye(&self) -> Vec3 {
        let dir = Vec3::new(
            self.pitch.cos() * self.yaw.sin(),
            self.pitch.sin(),
            self.pitch.cos() * self.yaw.cos(),
        );
        Vec3::from(self.target) + dir * self.distance
    }

    /// (forward, right, up) unit vectors.
    pub fn basis(&self) -> (Vec3, Vec3, Vec3) {
        let fwd = (Vec3::from(self.target) - self.eye()).normalize_or(Vec3::NEG_Z);
        let right = fwd.cross(Vec3::Y).normalize_or(Vec3::X);
        let up = right.cross(fwd);
        (fwd, right, up)
    }

    /// Height of the view at the target plane, in world units.
    pub fn view_height(&self) -> f32 {
        2.0 * self.distance * (self.fov_y * 0.5).tan()
    }

    /// `view_from_world` (right-handed, looking down −z).
    pub fn view_from_world(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye(), Vec3::from(self.target), Vec3::Y)
    }

    /// `clip_from_view` in wgpu's clip space (depth 0..1).
    pub fn clip_from_view(&self, aspect: f32) -> Mat4 {
        let aspect = aspect.max(1e-3);
        if self.perspective {
            glam::camera::rh::proj::directx::perspective(self.fov_y, aspect, 0.01, 100.0)
        } else {
            let h = self.view_height() * 0.5;
            let w = h * aspect;
            glam::camera::rh::proj::directx::orthographic(-w, w, -h, h, 0.01, 100.0)
        }
    }

    /// A ray (origin, unit direction) through the normalised view point
    /// `(u, v)` in [-1, 1]² (v up), for an image of `aspect` = width/height.
    pub fn ray(&self, u: f32, v: f32, aspect: f32) -> (Vec3, Vec3) {
        let (fwd, right, up) = self.basis();
        let h = self.view_height() * 0.5;
        let w = h * aspect;
        if self.perspective {
            let d = (fwd * self.distance + right * (u * w) + up * (v * h)).normalize();
            (self.eye(), d)
        } else {
            let o = self.eye() + right * (u * w) + up * (v * h);
            (o, fwd)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fitted_camera_sees_every_corner_of_any_box() {
        for (half, aspect) in [
            ([0.5, 0.5, 0.5], 1.0),
            ([0.5, 0.47, 0.3], 0.72),
            ([0.5, 0.05, 0.05], 1.8),
            ([0.06, 0.5, 0.5], 0.5),
        ] {
            let mut c = OrbitCamera::default();
            c.reset_fitted(half, aspect);
            let m = c.clip_from_view(aspect) * c.view_from_world();
            for i in 0..8 {
                let p = Vec3::new(
                    if i & 1 == 0 { -half[0] } else { half[0] },
                    if i & 2 == 0 { -half[1] } else { half[1] },
                    if i & 4 == 0 { -half[2] } else { half[2] },
                );
                let q = m * p.extend(1.0);
                let ndc = q.truncate() / q.w;
                assert!(
                    ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0,
                    "{half:?} {aspect}: {ndc}"
                );
            }
        }
        // The old default clipped a cube's corners.
        let c = OrbitCamera::default();
        assert!(c.distance < c.fit_distance([0.5; 3], 1.0));
    }

    #[test]
    fn axis_views_look_along_their_axis() {
        let mut c = OrbitCamera::default();
        c.look_along(AxisView::PosX);
        let (f, _, _) = c.basis();
        assert!((f - Vec3::X).length() < 1e-3, "{f}");
        c.look_along(AxisView::NegZ);
        assert!((c.basis().0 - Vec3::NEG_Z).length() < 1e-3);
        c.look_along(AxisView::PosY);
        assert!(c.basis().0.y > 0.99);
    }

    #[test]
    fn centre_ray_hits_the_target_and_zoom_is_clamped() {
        let mut c = OrbitCamera::default();
        for persp in [true, false] {
            c.perspective = persp;
            let (o, d) = c.ray(0.0, 0.0, 1.5);
            let to_t = Vec3::from(c.target) - o;
            assert!(to_t.normalize().dot(d) > 0.9999);
        }
        c.zoom(1e9);
        assert_eq!(c.distance, 0.2);
        c.zoom(f32::NAN);
        assert_eq!(c.distance, 0.2);
        c.pitch = 0.0;
        c.orbit(0.0, 1e6);
        assert!(c.pitch <= MAX_PITCH);
    }

    /// Screen position in points (y down) of world point `p` in a view of
    /// `w × h` points, through the same matrices the bounding box uses.
    fn project(c: &OrbitCamera, p: Vec3, w: f32, h: f32) -> (f32, f32) {
        let clip = c.clip_from_view(w / h) * c.view_from_world() * p.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        ((ndc.x + 1.0) * 0.5 * w, (1.0 - ndc.y) * 0.5 * h)
    }

    #[test]
    fn pan_keeps_the_grabbed_point_under_the_cursor() {
        // A point at the orbit target's depth, under the cursor at (sx, sy),
        // follows a drag of (dx, dy) points exactly; the same holds after an
        // orbit that leaves the target off the view axis through the origin.
        let (w, h) = (640.0f32, 400.0f32);
        for persp in [true, false] {
            let mut c = OrbitCamera {
                perspective: persp,
                target: [0.2, -0.1, 0.15],
                ..OrbitCamera::default()
            };
            c.orbit(37.0, -12.0);
            let (sx, sy) = (500.0f32, 90.0f32);
            let (o, d) = c.ray(sx / w * 2.0 - 1.0, 1.0 - sy / h * 2.0, w / h);
            let (fwd, _, _) = c.basis();
            let t = (Vec3::from(c.target) - o).dot(fwd) / d.dot(fwd);
            let grabbed = o + d * t;
            let (px, py) = project(&c, grabbed, w, h);
            assert!(
                (px - sx).abs() < 1e-2 && (py - sy).abs() < 1e-2,
                "{px} {py}"
            );
            let (dx, dy) = (-73.0f32, 41.0f32);
            c.pan(dx, dy, h);
            let (qx, qy) = project(&c, grabbed, w, h);
            assert!(
                (qx - (sx + dx)).abs() < 1e-2 && (qy - (sy + dy)).abs() < 1e-2,
                "perspective {persp}: ({qx}, {qy}), want ({}, {})",
                sx + dx,
                sy + dy
            );
        }
    }

    #[test]
    fn pan_moves_the_target_in_the_view_plane() {
        let mut c = OrbitCamera::default();
        let (f, _, _) = c.basis();
        c.pan(10.0, 0.0, 100.0);
        let t = Vec3::from(c.target);
        assert!(t.length() > 0.0);
        assert!(t.dot(f).abs() < 1e-4);
    }

    /// The box's eight corners in normalised device coordinates.
    fn corners_ndc(c: &OrbitCamera, half: [f32; 3], aspect: f32) -> Vec<glam::Vec3> {
        let m = c.clip_from_view(aspect) * c.view_from_world();
        (0..8)
            .map(|i| {
                let p = Vec3::from(std::array::from_fn::<f32, 3, _>(|a| {
                    if i >> a & 1 == 1 {
                        half[a]
                    } else {
                        -half[a]
                    }
                }));
                m.project_point3(p)
            })
            .collect()
    }

    #[test]
    fn a_fitted_box_stays_in_view_at_any_aspect_and_turn() {
        // Flat, tall and long boxes (CT_AVM's is 0.5 x 0.47 x 0.42).
        for half in [
            [0.5, 0.47, 0.42],
            [0.5, 0.1, 0.05],
            [0.05, 0.5, 0.2],
            [0.1, 0.1, 0.5],
        ] {
            for perspective in [true, false] {
                let mut c = OrbitCamera {
                    perspective,
                    ..Default::default()
                };
                c.reset_fitted(half, 2.4);
                for aspect in [0.3, 0.72, 1.0, 1.6, 4.0] {
                    c.keep_fitted(aspect);
                    for turn in 0..6 {
                        let mut t = c;
                        t.orbit(97.0 * turn as f32, 23.0 * turn as f32);
                        for p in corners_ndc(&t, half, aspect) {
                            assert!(
                                p.x.abs() <= 1.0 && p.y.abs() <= 1.0,
                                "{half:?} at aspect {aspect}, turn {turn}: corner at {p}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn a_zoom_or_a_pan_ends_the_fit() {
        let half = [0.5, 0.2, 0.3];
        let mut c = OrbitCamera::default();
        c.reset_fitted(half, 2.0);
        c.keep_fitted(0.5);
        assert_eq!(c.distance, c.fit_distance(half, 0.5));
        c.zoom(2.0);
        let zoomed = c.distance;
        c.keep_fitted(1.0);
        assert_eq!(c.distance, zoomed, "the user's zoom is kept");
        c.reset_fitted(half, 1.0);
        c.pan(10.0, 0.0, 100.0);
        let d = c.distance;
        c.keep_fitted(3.0);
        assert_eq!(c.distance, d);
    }
}
