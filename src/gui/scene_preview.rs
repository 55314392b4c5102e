//! The viewer's Scene preview: the 3D view shows the volume applied to
//! geometry as the chapter's shaders apply it (render::scene_pass), or the
//! analytic version of the effect, or |baked − analytic| as a heat map,
//! with the error over the lit surface. The state is saved in the session;
//! the GPU objects live here, on the window's device.

use crate::mesh::{Mesh, Shape};
use crate::render::fog_pass::FogPass;
use crate::render::scene_pass::{SceneImage, ScenePass, SCENE_HALF};
use crate::render::{Camera, GpuContext, UploadOptions, VolumeTexture};
use crate::scene::compare::{covered, error_over, heat_over, shade_all, surfaces, SurfaceError};
use crate::scene::fog::{self, FogFrame, Twin};
use crate::scene::shade::{from_analytic, from_texture, Surface};
use crate::scene::{Analytic, Effect, Use};
use crate::session::camera::OrbitCamera;
use crate::volume::Volume;
use egui::{ColorImage, TextureHandle, TextureOptions};
use std::sync::Arc;

pub use crate::session::scene_state::{SceneState, Show};

/// The GPU side, kept between frames.
#[derive(Default)]
pub struct ScenePreview {
    pass: Option<ScenePass>,
    fog: Option<FogPass>,
    volume: Option<(usize, VolumeTexture)>,
    /// The user's mesh, from the last .glb/.gltf/.obj dropped.
    pub mesh: Option<(String, Arc<Mesh>)>,
    last: Option<(String, TextureHandle, Option<SurfaceError>)>,
    /// The last frame's baked and analytic colours, for the probe.
    probe: Option<Probe>,
}

/// What the probe reads: both images of the last frame.
struct Probe {
    width: u32,
    baked: Vec<[f32; 4]>,
    analytic: Option<Vec<[f64; 4]>>,
}

/// World units per screen point at the orbit camera's target, for
/// dragging the placement (the scene camera frames the same view).
pub fn world_per_point(cam: &OrbitCamera, height_points: f32) -> f32 {
    let c = camera(cam);
    let radius = (3.0f64).sqrt() * SCENE_HALF[0];
    let h = if c.ortho {
        2.0 * c.ortho_half_height * radius
    } else {
        2.0 * c.distance * radius * (c.fov_y_deg.to_radians() * 0.5).tan()
    };
    (h / height_points.max(1.0) as f64) as f32
}

/// The scene camera for the 3D view's orbit camera: the same direction,
/// its distance measured in the scene's bounding radii.
pub fn camera(cam: &OrbitCamera) -> Camera {
    let radius = (3.0f64).sqrt() * SCENE_HALF[0];
    Camera {
        azimuth_deg: (cam.yaw as f64).to_degrees(),
        elevation_deg: (cam.pitch as f64).to_degrees(),
        distance: (cam.distance as f64 * 2.0 * SCENE_HALF[0] / radius).max(0.3),
        ortho: !cam.perspective,
        fov_y_deg: (cam.fov_y as f64).to_degrees(),
        ..Camera::default()
    }
}

impl ScenePreview {
    /// The baked and analytic values at pixel `px` of the last frame, as
    /// a line of text; None off the surface.
    pub fn probe(&self, px: [u32; 2]) -> Option<String> {
        let p = self.probe.as_ref()?;
        let i = (px[1] * p.width + px[0]) as usize;
        let a = p.baked.get(i)?;
        if a[3] <= 0.0 {
            return None;
        }
        let mut t = format!(
            "pixel ({}, {}): A (baked) {:.4} {:.4} {:.4}",
            px[0], px[1], a[0], a[1], a[2]
        );
        if let Some(b) = p.analytic.as_ref().and_then(|b| b.get(i)) {
            let d = (0..3)
                .map(|c| (a[c] as f64 - b[c]).abs() * 255.0)
                .fold(0.0, f64::max);
            t += &format!(
                "   B (analytic) {:.4} {:.4} {:.4}   |A-B| {d:.2} LSB",
                b[0], b[1], b[2]
            );
        }
        Some(t)
    }

    /// The preview's image for this frame and the error over the lit
    /// surface (None without an analytic function), drawn on `gpu`.
    pub fn frame(
        &mut self,
        ui: &egui::Context,
        gpu: &GpuContext,
        vol: &Volume,
        state: &SceneState,
        cam: &OrbitCamera,
        size: [u32; 2],
    ) -> Result<(egui::TextureId, Option<SurfaceError>), String> {
        let usage = state.usage();
        let key = format!(
            "{:p} {state:?} {usage:?} {:?} {size:?} {}",
            vol as *const Volume,
            cam,
            self.mesh.as_ref().map_or("", |m| m.0.as_str())
        );
        if let Some((k, t, e)) = &self.last {
            if *k == key {
                return Ok((t.id(), *e));
            }
        }
        self.prepare(gpu, vol, usage)?;
        let (Some(pass), Some((_, vt))) = (&self.pass, &self.volume) else {
            return Err("no scene pipeline".into());
        };
        let builtin;
        let mesh: &Mesh = match (state.geometry.as_str(), &self.mesh) {
            ("mesh", Some((_, m))) => m,
            (g, _) => {
                builtin = Shape::parse(g).unwrap_or(Shape::Wall).mesh();
                &builtin
            }
        };
        let analytic = crate::scene::named::analytic_for(vol, state.analytic.as_deref());
        let effect = effect_for(vol, state, usage, analytic.as_ref());
        if usage == Use::LightVector && vol.channels < 4 {
            return Err("the light-vector use needs RGB + A (a tube light)".into());
        }
        let img = pass
            .render(
                gpu,
                vt,
                mesh,
                &effect,
                &camera(cam),
                size[0].max(1),
                size[1].max(1),
            )
            .map_err(|e| e.to_string())?;
        let s = surfaces(&img.position, &img.normal, &img.tangent);
        let (baked, exact, mask) = match (&self.fog, usage) {
            (Some(fog_pass), Use::Fog) => {
                fog_images(gpu, fog_pass, vt, vol, &img, &s, &effect, &camera(cam))?
            }
            _ => (
                img.colour.clone(),
                analytic
                    .as_ref()
                    .map(|a| shade_all(&effect, &s, img.eye, from_analytic(&effect, a))),
                covered(&s),
            ),
        };
        let (px, err) = shown_pixels(state.show, &baked, exact.as_deref(), &mask, img.width);
        self.probe = Some(Probe {
            width: img.width,
            baked,
            analytic: exact,
        });
        let rgb = crate::render::readback::to_srgb8(&px, [0.08, 0.08, 0.1]);
        let image = ColorImage::from_rgb([img.width as usize, img.height as usize], &rgb);
        let tex = ui.load_texture("scene-preview", image, TextureOptions::LINEAR);
        let tid = tex.id();
        self.last = Some((key, tex, err));
        Ok((tid, err))
    }

    /// Make the GPU objects this frame needs that are not there yet: the
    /// scene pass, `vol`'s texture (again when the volume changed) and,
    /// for fog, the fog pass.
    fn prepare(&mut self, gpu: &GpuContext, vol: &Volume, usage: Use) -> Result<(), String> {
        if self.pass.is_none() {
            self.pass = Some(ScenePass::new(gpu).map_err(|e| e.to_string())?);
        }
        let id = vol as *const Volume as usize;
        if self.volume.as_ref().is_none_or(|(k, _)| *k != id) {
            let vt = VolumeTexture::new(
                gpu,
                vol,
                UploadOptions {
                    mips: false,
                    premultiply: false,
                    use_bc: true,
                },
            )
            .map_err(|e| e.to_string())?;
            self.volume = Some((id, vt));
        }
        if usage == Use::Fog && self.fog.is_none() {
            self.fog = Some(FogPass::new(gpu).map_err(|e| e.to_string())?);
        }
        Ok(())
    }
}

/// The effect the preview applies: `state`'s placement and use, bump only
/// on the wall, the fog's albedo and slab spacing for fog, and the
/// analytic function's largest frequency where the file names one.
fn effect_for(vol: &Volume, state: &SceneState, usage: Use, analytic: Option<&Analytic>) -> Effect {
    Effect {
        usage,
        placement: state.placement,
        bump: if state.geometry == "wall" {
            state.bump
        } else {
            0.0
        },
        octant: crate::scene::octant_bake(&vol.metadata),
        kmax: analytic.map_or(64.0, |a| a.kmax()),
        albedo: if usage == Use::Fog {
            fog::FOG_ALBEDO
        } else {
            Effect::default().albedo
        },
        fog: fog::FogParams {
            spacing: state.fog_spacing.clamp(0.05, 8.0),
            ..fog::default_params(vol)
        },
        ..Effect::default()
    }
}

/// The fog's images: the fog pass over the lit surface `img`, the
/// reference integral through the same slabs, and the pixels the fog
/// covers.
#[allow(clippy::too_many_arguments)]
fn fog_images(
    gpu: &GpuContext,
    fog_pass: &FogPass,
    vt: &VolumeTexture,
    vol: &Volume,
    img: &SceneImage,
    s: &[Option<Surface>],
    effect: &Effect,
    cam: &Camera,
) -> Result<Images, String> {
    let half = crate::view::world_half_extent(vol);
    let fogged = fog_pass
        .apply(gpu, vt, half, img, cam, effect)
        .map_err(|e| e.to_string())?;
    let view = cam.view(SCENE_HALF, img.width, img.height);
    let frame = FogFrame::new(effect, half, &view).ok_or("the placement cannot be inverted")?;
    let under = shade_all(effect, s, img.eye, from_texture(effect, vol));
    // 1e-4 per pixel: a quarter of an 8-bit step, and fast
    // enough to follow the camera.
    let exact = fog::render(
        &frame,
        &view,
        &fog::ref_volume(vol),
        &effect.fog,
        &img.position,
        &under,
        Twin::Exact(crate::reference::RefOptions {
            tol: 1e-4,
            ..Default::default()
        }),
    );
    let mask = fog::mask(&frame, &view, &img.position);
    Ok((fogged.colour, Some(exact), mask))
}

/// The baked image, the exact one (None without a reference) and the
/// pixels where they are compared.
type Images = (Vec<[f32; 4]>, Option<Vec<[f64; 4]>>, Vec<bool>);

/// The pixels shown (baked, exact or their difference as `show` says) and
/// the error over `mask`; without an exact image, the baked one and no
/// error.
fn shown_pixels(
    show: Show,
    baked: &[[f32; 4]],
    exact: Option<&[[f64; 4]]>,
    mask: &[bool],
    width: u32,
) -> (Vec<[f32; 4]>, Option<SurfaceError>) {
    match exact {
        Some(exact) => {
            let err = error_over(baked, exact, mask, width);
            let px = match show {
                Show::Baked => baked.to_vec(),
                Show::Analytic => exact.iter().map(|p| p.map(|c| c as f32)).collect(),
                Show::Difference => heat_over(baked, exact, mask, err.max_lsb.max(1.0)),
            };
            (px, Some(err))
        }
        None => (baked.to_vec(), None),
    }
}
