//! Limits of the view state, and the repair of a state read from a file.
//!
//! A session file (or eframe's stored session) is user input: a hand-edited
//! or corrupt one may carry a NaN zoom, a zero drag divisor, a 4-billion
//! slice count or a transfer function without points. Those would divide by
//! zero, allocate without bound or draw nothing, so every value is brought
//! back into the range the GUI's own controls allow before it is used.

use super::camera::{OrbitCamera, MAX_PITCH};
use super::state::{Mapping, RenderSettings, SliceZoom, ViewState};
use super::tf_model::TransferFunction;
use std::ops::RangeInclusive;

/// Slices (or ray steps) across the volume, as the render panel allows.
pub const SLICES: RangeInclusive<u32> = 8..=1024;
/// Longest side of the 3D image in pixels, as the render panel allows.
pub const RESOLUTION: RangeInclusive<u32> = 64..=2048;
/// Divisor of slices and resolution while dragging.
pub const DRAG_DIVISOR: RangeInclusive<u32> = 1..=8;
/// Repeats of a slice along each in-plane axis.
pub const TILES: RangeInclusive<u32> = 1..=4;
/// Screen points per texel of a slice view (0 means "fit").
pub const POINTS_PER_TEXEL: RangeInclusive<f32> = 0.05..=2000.0;
/// Camera distance in box units (what [`OrbitCamera::zoom`] keeps to).
pub const DISTANCE: RangeInclusive<f32> = 0.2..=50.0;
/// Vertical field of view, radians (1° to 170°).
pub const FOV_Y: RangeInclusive<f32> = 0.017..=2.97;
/// Depth-cue strength of MIP (per box diagonal).
pub const DEPTH_CUE_MAX: f64 = 20.0;
/// Specular exponent.
pub const SHININESS: RangeInclusive<f32> = 1.0..=256.0;
/// Levoy's gradient magnitude of full opacity (TF units per voxel).
pub const GRADIENT_OPACITY: RangeInclusive<f32> = 0.001..=1.0;
/// Largest |coordinate| of a camera target or slice centre kept.
const MAX_COORD: f32 = 1e6;

fn clamp_u32(v: &mut u32, r: &RangeInclusive<u32>) {
    *v = (*v).clamp(*r.start(), *r.end());
}

/// Clamp a float into `r`; NaN becomes `fallback`.
fn clamp_f32(v: &mut f32, r: &RangeInclusive<f32>, fallback: f32) {
    *v = if v.is_nan() {
        fallback
    } else {
        v.clamp(*r.start(), *r.end())
    };
}

fn coord_ok(v: f32) -> bool {
    v.is_finite() && v.abs() <= MAX_COORD
}

impl ViewState {
    /// Bring every value into the range the GUI allows; an invalid transfer
    /// function is replaced by the default one. Returns true when anything
    /// had to change, so the caller can say so.
    pub fn sanitise(&mut self) -> bool {
        let before = self.clone();
        for z in &mut self.zoom {
            sanitise_zoom(z);
        }
        if let Mapping::WindowLevel { window, level } = &mut self.mapping {
            if !(window.is_finite() && *window > 0.0) {
                *window = 1.0;
            }
            if !level.is_finite() {
                *level = 0.5;
            }
        }
        clamp_u32(&mut self.tiles, &TILES);
        sanitise_camera(&mut self.camera);
        sanitise_render(&mut self.render);
        sanitise_scene(&mut self.scene);
        if self.tf.validate().is_ok() {
            self.tf.colour.sort_by(|a, b| a.x.total_cmp(&b.x));
            self.tf.opacity.sort_by(|a, b| a.x.total_cmp(&b.x));
        } else {
            self.tf = TransferFunction::default();
        }
        // NaN fields make `!=` true even when nothing changed; that is fine.
        *self != before
    }

    /// Why this state cannot be used as it is, if it cannot (the invariant
    /// [`ViewState::sanitise`] establishes; the fuzz targets check it).
    pub fn check_usable(&self) -> Result<(), String> {
        for z in &self.zoom {
            let p = z.points_per_texel;
            if !(p == 0.0 || POINTS_PER_TEXEL.contains(&p)) {
                return Err(format!("slice zoom {p}"));
            }
            if z.centre.is_some_and(|c| !c.iter().all(|&v| coord_ok(v))) {
                return Err(format!("slice centre {:?}", z.centre));
            }
        }
        if let Mapping::WindowLevel { window, level } = self.mapping {
            if !(window.is_finite() && window > 0.0 && level.is_finite()) {
                return Err(format!("window {window}, level {level}"));
            }
        }
        let r = &self.render;
        if !(SLICES.contains(&r.slices)
            && RESOLUTION.contains(&r.resolution)
            && DRAG_DIVISOR.contains(&r.drag_divisor)
            && TILES.contains(&self.tiles))
        {
            return Err(format!("render settings {r:?}, tiles {}", self.tiles));
        }
        let c = &self.camera;
        if !(c.yaw.is_finite()
            && (-MAX_PITCH..=MAX_PITCH).contains(&c.pitch)
            && DISTANCE.contains(&c.distance)
            && FOV_Y.contains(&c.fov_y)
            && c.target.iter().all(|&v| coord_ok(v)))
        {
            return Err(format!("camera {c:?}"));
        }
        self.tf.validate().map_err(|e| e.to_string())?;
        let sorted = |xs: &mut dyn Iterator<Item = f32>| {
            let v: Vec<f32> = xs.collect();
            v.windows(2).all(|w| w[0] <= w[1])
        };
        if !sorted(&mut self.tf.colour.iter().map(|s| s.x))
            || !sorted(&mut self.tf.opacity.iter().map(|s| s.x))
        {
            return Err("transfer function points out of order".into());
        }
        Ok(())
    }
}

fn sanitise_zoom(z: &mut SliceZoom) {
    let p = z.points_per_texel;
    if !(p == 0.0 || POINTS_PER_TEXEL.contains(&p)) {
        // Not finite or negative: fit to the view; finite: clamp.
        z.points_per_texel = if p.is_finite() && p > 0.0 {
            p.clamp(*POINTS_PER_TEXEL.start(), *POINTS_PER_TEXEL.end())
        } else {
            0.0
        };
    }
    if z.centre.is_some_and(|c| !c.iter().all(|&v| coord_ok(v))) {
        z.centre = None;
    }
}

fn sanitise_camera(c: &mut OrbitCamera) {
    let d = OrbitCamera::default();
    if !c.yaw.is_finite() {
        c.yaw = d.yaw;
    }
    clamp_f32(&mut c.pitch, &(-MAX_PITCH..=MAX_PITCH), d.pitch);
    clamp_f32(&mut c.distance, &DISTANCE, d.distance);
    clamp_f32(&mut c.fov_y, &FOV_Y, d.fov_y);
    if !c.target.iter().all(|&v| coord_ok(v)) {
        c.target = d.target;
    }
}

/// A session's scene preview: a placement that cannot be inverted (a zero
/// or non-finite scale) or a shape nobody knows falls back to the default.
fn sanitise_scene(s: &mut crate::session::scene_state::SceneState) {
    let d = crate::session::scene_state::SceneState::default();
    let p = &s.placement;
    let finite = p
        .translate
        .iter()
        .chain(&p.rotate_deg)
        .chain(&p.scale)
        .all(|x| x.is_finite() && x.abs() <= 1e6);
    if !finite || p.scale.iter().any(|x| x.abs() < 1e-3) {
        s.placement = d.placement;
    }
    if !(s.bump.is_finite() && (0.0..=1.0).contains(&s.bump)) {
        s.bump = d.bump;
    }
    if s.geometry != "mesh" && crate::mesh::Shape::parse(&s.geometry).is_none() {
        s.geometry = d.geometry;
    }
}

fn sanitise_render(r: &mut RenderSettings) {
    clamp_u32(&mut r.slices, &SLICES);
    clamp_u32(&mut r.resolution, &RESOLUTION);
    clamp_u32(&mut r.drag_divisor, &DRAG_DIVISOR);
    let d = crate::render::ModeParams::default();
    let m = &mut r.mode_params;
    if !(m.iso.is_finite() && m.iso.abs() <= 1e30) {
        m.iso = d.iso;
    }
    if !(m.depth_cue.is_finite() && (0.0..=DEPTH_CUE_MAX).contains(&m.depth_cue)) {
        m.depth_cue = 0.0;
    }
    for (w, fallback) in [
        (&mut m.ambient, d.ambient),
        (&mut m.diffuse, d.diffuse),
        (&mut m.specular, d.specular),
    ] {
        clamp_f32(w, &(0.0..=2.0), fallback);
    }
    clamp_f32(&mut m.shininess, &SHININESS, d.shininess);
    if let crate::render::Light::Fixed(l) = m.light {
        let n = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        m.light = if n.is_finite() && n > 0.0 {
            crate::render::Light::Fixed(l.map(|x| x / n))
        } else {
            crate::render::Light::Headlight
        };
    }
    if let Some(s) = &mut m.surface {
        for c in s.iter_mut() {
            clamp_f32(c, &(0.0..=1.0), 1.0);
        }
    }
    if let Some(g) = &mut m.gradient_opacity {
        clamp_f32(g, &GRADIENT_OPACITY, 0.1);
    }
    m.depth_out = false;
    if let Some(c) = &r.clip {
        let ok = (0..3).all(|a| {
            c[0][a].is_finite()
                && c[1][a].is_finite()
                && 0.0 <= c[0][a]
                && c[0][a] < c[1][a]
                && c[1][a] <= 1.0
        });
        if !ok {
            r.clip = None;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::session::tf_model::OpacityStop;

    #[test]
    fn the_default_state_is_usable_and_left_alone() {
        let mut v = ViewState::default();
        assert_eq!(v.check_usable(), Ok(()));
        assert!(!v.sanitise());
        assert_eq!(v, ViewState::default());
    }

    #[test]
    fn hostile_values_are_repaired() {
        let mut v = ViewState::default();
        v.zoom[0].points_per_texel = f32::NAN;
        v.zoom[1].points_per_texel = 1e9;
        v.zoom[2].centre = Some([f32::INFINITY, 0.0]);
        v.mapping = Mapping::WindowLevel {
            window: 0.0,
            level: f32::NAN,
        };
        v.tiles = 0;
        v.render.slices = u32::MAX;
        v.render.resolution = 0;
        v.render.drag_divisor = 0;
        v.scene.placement.scale = [0.0, 1.0, f64::NAN];
        v.scene.bump = f64::INFINITY;
        v.scene.geometry = "teapot".into();
        v.camera.distance = -1.0;
        v.camera.pitch = 7.0;
        v.camera.fov_y = f32::NAN;
        v.camera.target = [1e30, 0.0, 0.0];
        v.tf.opacity.clear();
        assert!(v.check_usable().is_err());
        assert!(v.sanitise());
        assert_eq!(v.check_usable(), Ok(()));
        assert_eq!(v.zoom[0].points_per_texel, 0.0, "NaN zoom fits the view");
        assert_eq!(v.zoom[1].points_per_texel, 2000.0);
        assert_eq!(v.zoom[2].centre, None);
        assert_eq!(
            v.mapping,
            Mapping::WindowLevel {
                window: 1.0,
                level: 0.5
            }
        );
        assert_eq!(
            (v.tiles, v.render.slices, v.render.resolution),
            (1, 1024, 64)
        );
        assert_eq!(v.render.drag_divisor, 1);
        assert_eq!(v.camera.distance, 0.2);
        assert_eq!(v.camera.pitch, MAX_PITCH);
        assert_eq!(v.camera.fov_y, OrbitCamera::default().fov_y);
        assert_eq!(v.camera.target, [0.0; 3]);
        assert_eq!(v.tf, TransferFunction::default());
        let d = crate::session::scene_state::SceneState::default();
        assert_eq!(
            v.scene.placement, d.placement,
            "a zero scale cannot be inverted"
        );
        assert_eq!((v.scene.bump, v.scene.geometry.as_str()), (d.bump, "vase"));
    }

    #[test]
    fn unsorted_points_are_sorted() {
        let mut v = ViewState::default();
        v.tf.opacity = vec![
            OpacityStop { x: 0.9, a: 0.1 },
            OpacityStop { x: 0.1, a: 0.2 },
        ];
        assert!(v.check_usable().is_err());
        v.sanitise();
        let xs: Vec<f32> = v.tf.opacity.iter().map(|s| s.x).collect();
        assert_eq!(xs, vec![0.1, 0.9]);
    }
}
