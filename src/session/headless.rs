//! How a view state becomes a 3D render: the renderer's camera, settings
//! and transfer function, and an offscreen render at any size. The 3D view
//! (through the bridge), the image export and `volscope render --session`
//! all go through here, so a session renders the same in the window, in an
//! exported image and headless. Needs no window and no egui context.

use super::camera::OrbitCamera;
use super::state::{AddressMode, ChannelView, Filter, RenderPath, ViewState};
use super::tf_model::TransferFunction;
use crate::render::{
    self, GpuContext, RenderError, Target, TargetFormat, TfTextures, UploadOptions, VolumeRenderer,
    VolumeTexture,
};
use crate::volume::{ChannelSemantics, Volume};
use glam::Vec3;

/// Compute path: rays stop at this opacity. The colour missed is at most
/// 0.5% of the brightest emission, below one 8-bit step of most images,
/// and it saves the march through opaque interiors.
pub const TERMINATION: f32 = 0.995;

/// The renderer's view of the channel setting.
pub fn channel_mode(v: &Volume, c: ChannelView) -> render::ChannelMode {
    use render::ChannelMode as M;
    match c {
        ChannelView::R => M::R,
        ChannelView::G if v.channels > 1 => M::G,
        ChannelView::B if v.channels > 2 => M::B,
        ChannelView::A if v.channels > 3 => M::A,
        ChannelView::G | ChannelView::B | ChannelView::A => M::R,
        ChannelView::Luminance if v.channels >= 3 => M::Luminance,
        ChannelView::Luminance => M::R,
        ChannelView::Rgba if M::default_for(v) == M::Mix => M::Mix,
        ChannelView::Rgba => match v.semantics {
            ChannelSemantics::Bx2Vector if v.channels >= 3 => M::Bx2,
            ChannelSemantics::SnormVector if v.channels >= 3 => M::Vector,
            ChannelSemantics::ColourOpacity if v.channels == 4 => M::Rgba,
            ChannelSemantics::ColourOpacity if v.channels == 3 => M::Luminance,
            _ => M::R,
        },
    }
}

/// The renderer's transfer function for the editor's: opacity per voxel
/// becomes extinction, sampled densely so the curve between points matches.
pub fn render_tf(tf: &TransferFunction) -> crate::tf::TransferFunction {
    const N: usize = 128;
    let opacity = (0..=N)
        .map(|i| {
            let x = i as f32 / N as f32;
            crate::tf::OpacityPoint {
                x,
                tau: crate::tf::tau_from_alpha(tf.eval(x)[3] as f64) as f32,
            }
        })
        .collect();
    let colour = tf
        .colour
        .iter()
        .map(|c| crate::tf::ColourPoint { x: c.x, rgb: c.rgb })
        .collect();
    crate::tf::TransferFunction {
        name: "editor".into(),
        domain: tf.range,
        colour,
        opacity,
    }
}

/// How the volume is uploaded for `view` (colour volumes premultiplied).
pub fn upload_options(vol: &Volume, view: &ViewState) -> UploadOptions {
    UploadOptions {
        mips: false,
        premultiply: channel_mode(vol, view.channel) == render::ChannelMode::Rgba,
        use_bc: true,
    }
}

/// The renderer's camera for the orbit camera (its pan target is not in
/// it: see [`pan_shift_px`]). The GUI measures distances in units of the
/// box's longest side, the renderer in bounding-sphere radii.
pub fn camera(cam: &OrbitCamera, vol: &Volume) -> render::Camera {
    // The GUI measures in boxes whose longest side is 1, the renderer in
    // reference voxels (its box spans `dims · spacing / min(spacing)`), and
    // the distance in bounding-sphere radii. The target moves the eye with
    // it, so a pan is a camera move (exact in perspective too).
    let half = render::upload::world_half_extent(vol);
    let longest = 2.0 * half[0].max(half[1]).max(half[2]).max(1e-9);
    let radius = half.iter().map(|h| h * h).sum::<f64>().sqrt().max(1e-9) / longest;
    render::Camera {
        azimuth_deg: (cam.yaw as f64).to_degrees(),
        elevation_deg: (cam.pitch as f64).to_degrees(),
        distance: cam.distance as f64 / radius,
        ortho: !cam.perspective,
        fov_y_deg: (cam.fov_y as f64).to_degrees(),
        ortho_half_height: cam.view_height() as f64 * 0.5 / radius,
        target: cam.target.map(|t| t as f64 * longest),
    }
}

/// The renderer's settings for `view` with `slices` slices, post-classified
/// (callers switch to pre-integration when its table is ready).
pub fn settings(view: &ViewState, vol: &Volume, slices: u32) -> render::RenderSettings {
    render::RenderSettings {
        path: match view.render.path {
            RenderPath::Slices => render::RenderPath::Raster,
            RenderPath::Compute => render::RenderPath::Compute,
        },
        classify: render::Classify::Post,
        // Gradients of a nearest-filtered volume are zero inside every
        // voxel and infinite between them: the lit modes always filter.
        filter: match view.filter {
            _ if matches!(
                view.render.mode,
                render::RenderMode::Iso | render::RenderMode::Shaded
            ) =>
            {
                render::Filter::Trilinear
            }
            Filter::Nearest => render::Filter::Nearest,
            Filter::Linear => render::Filter::Trilinear,
        },
        address: view.address.map(|a| match a {
            AddressMode::Clamp => render::Address::Clamp,
            AddressMode::Repeat => render::Address::Repeat,
            AddressMode::Mirror => render::Address::Mirror,
        }),
        channel: channel_mode(vol, view.channel),
        slices: Some(slices.clamp(1, render::MAX_SLICES)),
        // With a quality target the threshold follows the error budget
        // (a quarter of it goes to early termination).
        termination: if view.render.quality_lsb > 0.0 {
            render::quality::termination_for(view.render.quality_lsb as f64, &render_tf(&view.tf))
        } else {
            TERMINATION
        },
        // A mode that does not apply to the channel (greyed in the panel,
        // but a session may carry it) composites instead.
        mode: match view
            .render
            .mode
            .unavailable_for(channel_mode(vol, view.channel))
        {
            None => view.render.mode,
            Some(_) => render::RenderMode::Composite,
        },
        params: view.render.mode_params,
        clip: view.render.clip,
        mix: match channel_mode(vol, view.channel) {
            render::ChannelMode::Mix => render::ChannelMix::for_volume(vol),
            _ => render::ChannelMix::default(),
        },
        ..render::RenderSettings::default()
    }
}

/// True when `view` asks for pre-integration and the channel is a scalar.
pub fn wants_preint(view: &ViewState, vol: &Volume) -> bool {
    view.render.preintegrated && channel_mode(vol, view.channel).is_scalar()
}

/// The pan of the orbit camera as an image shift in pixels for an image
/// `height_px` tall: the view draws the centred render shifted, which is
/// exact for orthographic views and for the target plane of perspective ones.
pub fn pan_shift_px(cam: &OrbitCamera, height_px: f32) -> [f32; 2] {
    let (_, right, up) = cam.basis();
    let t = Vec3::from(cam.target);
    let k = height_px / cam.view_height().max(1e-6);
    [-t.dot(right) * k, t.dot(up) * k]
}

/// The best offscreen format for a still image: RGBA32F where the device
/// can blend into it (or the compute path, which does not blend), else
/// RGBA16F, as `volscope render --target auto` chooses.
pub fn still_target(ctx: &GpuContext, path: render::RenderPath) -> TargetFormat {
    if path == render::RenderPath::Compute || ctx.caps.f32_blendable {
        TargetFormat::Rgba32f
    } else {
        TargetFormat::Rgba16f
    }
}

/// A finished offscreen render of the 3D view.
#[derive(Debug, Clone)]
pub struct Rendered {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Linear premultiplied RGBA, rows top to bottom.
    pub px: Vec<[f32; 4]>,
    /// The camera used.
    pub camera: render::Camera,
    /// The settings used (classification as drawn).
    pub settings: render::RenderSettings,
    /// The offscreen format.
    pub target: TargetFormat,
    /// Slices drawn.
    pub slices: u32,
    /// Slab length in voxels.
    pub delta: f64,
}

/// Render the 3D view of `view` at `size` pixels offscreen, at full quality
/// (the still frame: all slices, pre-integrated when asked for), and read
/// it back. `vt` must be uploaded with [`upload_options`]; `tables` built
/// from [`render_tf`] of the view's transfer function.
pub fn render_3d(
    ctx: &GpuContext,
    renderer: &VolumeRenderer,
    vt: &VolumeTexture,
    tables: &mut TfTextures,
    vol: &Volume,
    view: &ViewState,
    size: [u32; 2],
) -> Result<Rendered, RenderError> {
    let [w, h] = size;
    let cam = camera(&view.camera, vol);
    let mut settings = settings(view, vol, view.render.slices);
    if wants_preint(view, vol) {
        settings.classify = render::Classify::Preint;
    }
    let target = still_target(ctx, settings.path);
    let out = Target::new(ctx, w, h, target)?;
    let (info, _) = renderer.render_complete(
        ctx,
        render::renderer::Scene {
            volume: vt,
            camera: &cam,
            settings: &settings,
        },
        tables,
        &out,
        None,
    )?;
    ctx.wait()?;
    let px = render::read_target(ctx, &out)?;
    let [sx, sy] = pan_shift_px(&view.camera, h as f32).map(|s| s.round() as i64);
    Ok(Rendered {
        width: w,
        height: h,
        px: shift(&px, w, h, sx, sy),
        camera: cam,
        settings,
        target,
        slices: info.plan.count,
        delta: info.plan.delta,
    })
}

/// Move an image by (dx, dy) pixels; what comes in is transparent.
pub fn shift(px: &[[f32; 4]], w: u32, h: u32, dx: i64, dy: i64) -> Vec<[f32; 4]> {
    if dx == 0 && dy == 0 {
        return px.to_vec();
    }
    let (w, h) = (w as i64, h as i64);
    let mut out = vec![[0.0; 4]; px.len()];
    for y in 0..h {
        let sy = y - dy;
        if !(0..h).contains(&sy) {
            continue;
        }
        for x in 0..w {
            let sx = x - dx;
            if (0..w).contains(&sx) {
                out[(y * w + x) as usize] = px[(sy * w + sx) as usize];
            }
        }
    }
    out
}

/// A renderer of its own for headless use (`volscope render --session`):
/// a device, the pipelines, the uploaded volume and the tables.
pub struct Headless {
    /// The device.
    pub ctx: GpuContext,
    renderer: VolumeRenderer,
    vt: VolumeTexture,
    tables: TfTextures,
}

impl Headless {
    /// Open a device, upload `vol` and the view's transfer function.
    pub fn new(ctx: GpuContext, vol: &Volume, view: &ViewState) -> Result<Self, RenderError> {
        let renderer = VolumeRenderer::new(&ctx)?;
        let vt = VolumeTexture::new(&ctx, vol, upload_options(vol, view))?;
        let tables = TfTextures::new(&ctx, &render_tf(&view.tf))?;
        Ok(Self {
            ctx,
            renderer,
            vt,
            tables,
        })
    }

    /// Upload notes (downsampling, format fallbacks).
    pub fn notes(&self) -> &[String] {
        &self.vt.notes
    }

    /// [`render_3d`] with this renderer.
    pub fn render(
        &mut self,
        vol: &Volume,
        view: &ViewState,
        size: [u32; 2],
    ) -> Result<Rendered, RenderError> {
        render_3d(
            &self.ctx,
            &self.renderer,
            &self.vt,
            &mut self.tables,
            vol,
            view,
            size,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shifting_moves_pixels_and_clears_what_comes_in() {
        // Pixel i holds i + 1, so a cleared pixel (0) is told apart.
        let px: Vec<[f32; 4]> = (0..6).map(|i| [i as f32 + 1.0; 4]).collect();
        let s = shift(&px, 3, 2, 1, 0);
        assert_eq!(s[0], [0.0; 4]);
        assert_eq!(s[1], [1.0; 4]);
        assert_eq!(s[2], [2.0; 4]);
        assert_eq!(s[3], [0.0; 4]);
        let s = shift(&px, 3, 2, 0, -1);
        assert_eq!(s[0], [4.0; 4]);
        assert_eq!(s[3], [0.0; 4]);
    }

    #[test]
    fn panning_right_moves_the_image_left() {
        let mut cam = OrbitCamera {
            yaw: 0.0,
            pitch: 0.0,
            ..Default::default()
        };
        // Looking down -z from +z: right is +x.
        cam.target = [0.1, 0.0, 0.0];
        let [dx, dy] = pan_shift_px(&cam, 100.0);
        let expect = -0.1 * 100.0 / (2.0 * cam.distance * (cam.fov_y * 0.5).tan());
        assert!((dx - expect).abs() < 1e-3 && dy.abs() < 1e-4, "{dx} {dy}");
    }
}
