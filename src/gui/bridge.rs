//! The one place where the GUI reaches the 3D renderer (`crate::render`).
//! The 3D view hands it a [`FrameRequest`] (volume, camera, size, slice
//! count, transfer function) and gets back an egui texture to draw; nothing
//! else in `gui/` knows how the image was made.
//!
//! The renderer draws offscreen into an Rgba16Float target (linear,
//! premultiplied) on egui's own device; the target is registered with
//! egui-wgpu as a native texture and drawn as an image, so screenshots and
//! tests see exactly what the user sees. When there is no wgpu device, or
//! the GPU path fails, frames come from a small CPU ray caster instead and
//! the failure is reported once.
//!
//! A lost device (driver reset, GPU removed) is reported as
//! `RenderError::DeviceLost`: the GPU objects are dropped and built again on
//! the window's device from the CPU volume, keeping the request (volume,
//! camera, transfer function, settings); after three losses the CPU path
//! takes over. Upload notes (downsampling over the 3D texture limit and
//! format fallbacks) are handed to the app as messages for its log.
//!
//! When egui's own device is lost, nothing of the window can be drawn any
//! more, whatever the bridge does (eframe 0.37 never rebuilds its
//! `RenderState`): the bridge watches that device and reports the loss
//! ([`Bridge::window_device_lost`]), and the app starts again on its
//! session (see [`super::restart`]).
//!
//! Frames are cached on their request: an unchanged request costs nothing,
//! so the view can ask every frame.

use super::cpu_raycast::{self, Field};
use super::tf_worker::TfTables;
use crate::render::{
    self, GpuContext, Target, TargetFormat, TfTextures, VolumeRenderer, VolumeTexture,
};
use crate::session::camera::OrbitCamera;
use crate::session::headless;
use crate::session::state::{AddressMode, ChannelView, Filter, RenderSettings, ViewState};
use crate::session::tf_model::TransferFunction;
use crate::volume::Volume;
use eframe::egui_wgpu::RenderState;
use egui::{ColorImage, TextureHandle, TextureId, TextureOptions};
use std::sync::Arc;
use std::time::Instant;

#[path = "bridge_cpu.rs"]
mod cpu;
#[path = "bridge_gpu.rs"]
mod gpu;
use gpu::Gpu;

/// What to render this frame.
pub struct FrameRequest<'a> {
    /// The volume.
    pub volume: &'a Arc<Volume>,
    /// Camera, its pan target included.
    pub camera: OrbitCamera,
    /// Image size in pixels.
    pub size: [u32; 2],
    /// Slices across the volume.
    pub slices: u32,
    /// Transfer function tables (CPU path) and their generation.
    pub tables: &'a TfTables,
    /// The transfer function.
    pub tf: &'a TransferFunction,
    /// Which channels the transfer function sees.
    pub channel: ChannelView,
    /// Sampler filter.
    pub filter: Filter,
    /// Address mode per axis.
    pub address: [AddressMode; 3],
    /// Rendering settings.
    pub settings: RenderSettings,
    /// A reduced-quality frame while the camera moves: post-classification
    /// instead of pre-integration (whose table depends on the slab length,
    /// which changes with every rotation).
    pub moving: bool,
}

impl FrameRequest<'_> {
    /// The view state this request draws, as `headless::settings` reads it.
    fn view_state(&self) -> ViewState {
        ViewState {
            camera: self.camera,
            channel: self.channel,
            filter: self.filter,
            address: self.address,
            render: self.settings,
            tf: self.tf.clone(),
            ..ViewState::default()
        }
    }
}

/// What was shown.
#[derive(Debug, Clone, Copy)]
pub struct FrameInfo {
    /// Texture to draw.
    pub texture: TextureId,
    /// Its size in pixels.
    pub size: [u32; 2],
    /// Milliseconds the last render took (GPU work waited for).
    pub render_ms: f32,
    /// Slices drawn by the last render.
    pub slices: u32,
    /// True when this call rendered (false: cached).
    pub rendered: bool,
    /// A streamed volume's state after the frame: while bricks are still
    /// loading the frame is not cached and another is asked for.
    pub stream: Option<render::paging::StreamStatus>,
}

#[derive(Debug, Clone, PartialEq)]
struct FrameKey {
    volume: usize,
    channel: ChannelView,
    camera: OrbitCamera,
    size: [u32; 2],
    slices: u32,
    generation: u64,
    range: [u32; 2],
    settings: RenderSettings,
    filter: Filter,
    address: [AddressMode; 3],
    moving: bool,
}

impl FrameKey {
    /// The key of `req` drawn at `size` (already clamped).
    fn of(req: &FrameRequest<'_>, size: [u32; 2]) -> Self {
        Self {
            volume: Arc::as_ptr(req.volume) as usize,
            channel: req.channel,
            camera: req.camera,
            size,
            slices: req.slices,
            generation: req.tables.generation,
            range: req.tf.range.map(f32::to_bits),
            settings: req.settings,
            filter: req.filter,
            address: req.address,
            moving: req.moving,
        }
    }
}

/// The CPU path's field, keyed on (volume, channel, range bits).
type FieldCache = Option<((usize, ChannelView, [u32; 2]), Field)>;

/// Device losses the bridge recovers from before it gives up on the GPU.
const MAX_RECOVERIES: u32 = 3;

/// A message for the app's log: true when it is an error.
pub type BridgeMessage = (bool, String);

/// The bridge to the renderer.
pub struct Bridge {
    adapter: String,
    render_state: Option<RenderState>,
    /// Filled when the window's own device is lost (its one device-lost
    /// callback; the renderer's contexts get flags of their own).
    window_lost: render::context::LostFlag,
    messages: Vec<BridgeMessage>,
    recoveries: u32,
    max_3d: Option<u32>,
    budget: (Option<u64>, Option<u32>),
    gpu: Option<Gpu>,
    gpu_error: Option<String>,
    field: FieldCache,
    cpu_texture: Option<TextureHandle>,
    last: Option<(FrameKey, FrameInfo)>,
    cpu_image: Option<ColorImage>,
    /// The ray debugger's CPU copy of the volume as uploaded, keyed on
    /// (volume, premultiplied).
    ray_volume: Option<((usize, bool), Arc<render::cpu_slicer::CpuVolume>)>,
    /// The ray debugger's 1D table, keyed on (generation, range bits).
    ray_table: Option<(RayTableKey, Vec<[f32; 4]>)>,
    /// Level-0 bytes past which the 3D view's volume is prepared on a
    /// worker thread.
    background_bytes: u64,
}

pub use crate::session::headless::{channel_mode, render_tf};

/// What the ray debugger's 1D table was built for: (generation, range bits).
type RayTableKey = (u64, [u32; 2]);

/// Most texel values the ray debugger copies to the CPU (256 MiB of f32).
const RAY_DEBUG_MAX_VALUES: u64 = 1 << 26;

impl Bridge {
    /// A bridge for the window's wgpu state (None: CPU rendering only).
    pub fn new(render_state: Option<&RenderState>) -> Self {
        let mut gpu_error = None;
        let gpu = render_state.and_then(|rs| match Gpu::new(rs, None) {
            Ok(g) => Some(g),
            Err(e) => {
                log::error!("3D renderer unavailable, using the CPU: {e}");
                gpu_error = Some(e.to_string());
                None
            }
        });
        let adapter = render_state.map_or_else(
            || "no GPU adapter".to_string(),
            |rs| {
                let i = rs.adapter.get_info();
                format!("{} ({:?})", i.name, i.backend)
            },
        );
        Self {
            adapter,
            window_lost: render_state
                .map(|rs| render::context::watch_device_loss(&rs.device))
                .unwrap_or_default(),
            render_state: render_state.cloned(),
            messages: Vec::new(),
            recoveries: 0,
            max_3d: None,
            budget: (None, None),
            gpu,
            gpu_error,
            field: None,
            cpu_texture: None,
            last: None,
            cpu_image: None,
            ray_volume: None,
            ray_table: None,
            background_bytes: super::volume_upload::BACKGROUND_BYTES,
        }
    }

    /// Messages for the app's log since the last call (upload notes, device
    /// losses and recoveries).
    pub fn take_messages(&mut self) -> Vec<BridgeMessage> {
        std::mem::take(&mut self.messages)
    }

    /// How many times the GPU objects were rebuilt after a device loss.
    pub fn recoveries(&self) -> u32 {
        self.recoveries
    }

    /// Mark the device as lost, as a driver reset would: the next frame
    /// finds the loss and rebuilds (the recovery path's test hook; the
    /// window's device itself stays usable).
    pub fn simulate_device_loss(&mut self) {
        if let Some(g) = &self.gpu {
            g.ctx.mark_lost("simulated device loss");
        }
        self.last = None;
    }

    /// Why the window's own device was lost, once it has been: then
    /// nothing more can be drawn in this window (see [`super::restart`]).
    pub fn window_device_lost(&self) -> Option<String> {
        if let Some(rs) = &self.render_state {
            // The callback runs when the device is polled.
            let _ = rs.device.poll(wgpu::PollType::Poll);
        }
        self.window_lost.lock().ok()?.clone()
    }

    /// Destroy the window's own device, as a driver reset would (the test
    /// hook behind [`super::restart::ENV_DESTROY_AFTER`]).
    pub fn destroy_window_device(&self) {
        if let Some(rs) = &self.render_state {
            log::warn!("destroying the window's GPU device (test hook)");
            rs.device.destroy();
        }
    }

    /// Report the window's device as lost without touching it (kittest's
    /// harness keeps drawing with it).
    pub fn simulate_window_device_loss(&self, why: &str) {
        if let Ok(mut g) = self.window_lost.lock() {
            g.get_or_insert_with(|| why.to_string());
        }
    }

    /// Use a smaller 3D texture limit than the device's (None: the
    /// device's): volumes over it are downsampled on upload, with a note.
    pub fn set_max_texture_3d(&mut self, n: Option<u32>) {
        self.max_3d = n;
        if let Some(g) = &mut self.gpu {
            let real = g.ctx.device.limits().max_texture_dimension_3d;
            g.ctx.limits.max_texture_dimension_3d = n.map_or(real, |n| real.min(n));
            g.volume = None;
        }
        self.last = None;
    }

    /// Use a GPU memory budget for the volume and a brick edge (None: the
    /// default or `$VOLSCOPE_GPU_BUDGET` / `$VOLSCOPE_BRICK`): a volume
    /// over the budget streams.
    pub fn set_gpu_budget(&mut self, bytes: Option<u64>, brick: Option<u32>) {
        self.budget = (bytes, brick);
        if let Some(g) = &mut self.gpu {
            g.apply_stream(self.budget);
            g.volume = None;
        }
        self.last = None;
    }

    /// Drop the GPU objects after a loss and build them again on the
    /// window's device; false when that is not possible (CPU from now on).
    fn recover(&mut self, why: &str) -> bool {
        if let Some(g) = self.gpu.take() {
            g.release();
        }
        self.recoveries += 1;
        if self.recoveries > MAX_RECOVERIES {
            let msg = format!(
                "the GPU device was lost again ({why}) after {MAX_RECOVERIES} recoveries: \
                 using the CPU from now on; the volume and settings are kept"
            );
            self.gpu_error = Some(msg.clone());
            self.messages.push((true, msg));
            return false;
        }
        let Some(rs) = &self.render_state else {
            return false;
        };
        match Gpu::new(rs, self.max_3d).map(|mut g| {
            g.apply_stream(self.budget);
            g
        }) {
            Ok(g) => {
                self.gpu = Some(g);
                self.messages.push((
                    true,
                    format!(
                        "the GPU device was lost ({why}): the renderer was recreated; \
                         the volume and settings are kept"
                    ),
                ));
                true
            }
            Err(e) => {
                let msg = format!(
                    "the GPU device was lost ({why}) and the renderer could not be \
                     recreated ({e}): using the CPU from now on"
                );
                self.gpu_error = Some(msg.clone());
                self.messages.push((true, msg));
                false
            }
        }
    }

    /// The adapter's name and backend, for the status bar.
    pub fn adapter_name(&self) -> &str {
        &self.adapter
    }

    /// Which path produces the image, for the status bar.
    pub fn path_name(&self) -> &'static str {
        if self.gpu.is_some() {
            "the GPU renderer"
        } else {
            "CPU ray casting"
        }
    }

    /// True while a pre-integration table is being computed for the frame
    /// on screen (it will be drawn again once the table arrives).
    pub fn preint_pending(&self) -> bool {
        self.gpu.as_ref().is_some_and(|g| g.preint_job.is_some())
    }

    /// True when the last GPU frame was pre-integrated.
    pub fn last_preintegrated(&self) -> bool {
        self.gpu.as_ref().is_some_and(|g| g.last_preint)
    }

    /// Why the GPU path is off, if it is.
    pub fn gpu_error(&self) -> Option<&str> {
        self.gpu_error.as_deref()
    }

    /// The last frame as an sRGB image (reads the GPU target back).
    pub fn read_last_image(&self) -> Option<ColorImage> {
        match &self.gpu {
            Some(g) => {
                let (t, _) = g.target.as_ref()?;
                let px = render::read_target(&g.ctx, t).ok()?;
                let bytes = render::readback::to_srgb8(&px, cpu_raycast::BACKGROUND);
                Some(ColorImage::from_rgb(
                    [t.width as usize, t.height as usize],
                    &bytes,
                ))
            }
            None => self.cpu_image.clone(),
        }
    }

    /// The name of the device exports are drawn on.
    pub fn export_adapter(&self) -> String {
        match &self.gpu {
            Some(g) => g.ctx.describe(),
            None => "CPU ray casting".to_string(),
        }
    }

    /// Render the 3D view of `view` offscreen at `size` pixels, at full
    /// quality, for an exported image: on the GPU when it is there (see
    /// [`headless::render_3d`]), else with the CPU ray caster.
    pub fn export_3d(
        &mut self,
        vol: &Arc<Volume>,
        view: &ViewState,
        tables: &TfTables,
        size: [u32; 2],
    ) -> anyhow::Result<headless::Rendered> {
        if size[0] == 0 || size[1] == 0 || size[0] > 8192 || size[1] > 8192 {
            anyhow::bail!(
                "an image of {}x{} pixels: each side must be 1 to 8192",
                size[0],
                size[1]
            );
        }
        if let Some(g) = &mut self.gpu {
            return g.export(vol, view, size).map_err(anyhow::Error::from);
        }
        let channel = match channel_mode(vol, view.channel) {
            render::ChannelMode::G => Some(1),
            render::ChannelMode::B => Some(2),
            render::ChannelMode::A => Some(3),
            render::ChannelMode::Luminance => None,
            _ => Some(0),
        };
        let tf = view.tf.clone();
        let field = Field::new(vol, channel, move |v| tf.normalise(v));
        let mut centred = view.camera;
        centred.target = [0.0; 3];
        let img = cpu_raycast::render(
            &field,
            &tables.lut,
            &centred,
            size[0],
            size[1],
            view.render.slices,
        );
        let px: Vec<[f32; 4]> = img
            .pixels
            .iter()
            .map(|c| {
                let l = |v: u8| egui::ecolor::linear_f32_from_gamma_u8(v);
                [l(c.r()), l(c.g()), l(c.b()), 1.0]
            })
            .collect();
        let [sx, sy] =
            headless::pan_shift_px(&view.camera, size[1] as f32).map(|s| s.round() as i64);
        Ok(headless::Rendered {
            width: size[0],
            height: size[1],
            px: headless::shift(&px, size[0], size[1], sx, sy),
            camera: headless::camera(&view.camera, vol),
            settings: headless::settings(view, vol, view.render.slices),
            target: TargetFormat::Rgba8,
            slices: view.render.slices,
            delta: 0.0,
        })
    }

    /// How long the 3D view's volume has been preparing on a worker thread,
    /// while it is.
    pub fn preparing(&self) -> Option<std::time::Duration> {
        Some(self.gpu.as_ref()?.pending.as_ref()?.started.elapsed())
    }

    /// Prepare volumes over `bytes` (level 0) on a worker thread (default
    /// [`super::volume_upload::BACKGROUND_BYTES`]; tests lower it).
    pub fn set_background_upload_bytes(&mut self, bytes: u64) {
        self.background_bytes = bytes;
    }

    /// The window's GPU context, when the GPU path is up (the scene preview
    /// draws on it too).
    pub fn gpu_context(&self) -> Option<&GpuContext> {
        self.gpu.as_ref().map(|g| &g.ctx)
    }

    /// Render (or reuse) the frame for `req`.
    pub fn frame(&mut self, ctx: &egui::Context, req: &FrameRequest<'_>) -> Option<FrameInfo> {
        let size = req.size.map(|x| x.clamp(1, 4096));
        let camera = req.camera;
        let key = FrameKey::of(req, size);
        if let Some(g) = &mut self.gpu {
            if g.poll_preint() {
                // A pre-integrated table arrived: draw the still frame again with it.
                self.last = None;
            }
        }
        if let Some((k, info)) = &self.last {
            if *k == key {
                return Some(FrameInfo {
                    rendered: false,
                    ..*info
                });
            }
        }
        let t = Instant::now();
        let texture = match self.gpu_texture(ctx, req, size)? {
            Some(id) => id,
            None => self.cpu_frame(ctx, req, &camera, size)?,
        };
        let stream = self.gpu.as_ref().and_then(|g| g.last_stream);
        let info = FrameInfo {
            texture,
            size,
            render_ms: t.elapsed().as_secs_f32() * 1000.0,
            slices: req.slices,
            rendered: true,
            stream,
        };
        if let Some(s) = stream.filter(|s| s.uploaded > 0) {
            log::info!("3D view: {}", s.describe());
        }
        self.keep_or_refine(ctx, key, info);
        Some(info)
    }
}

/// The quality model (src/render/quality.rs) for the render panel: a probe
/// of the volume and transfer function against the f64 reference, and
/// what a target error turns into.
pub use crate::render::quality::{Probe as QualityProbe, QualityPlan, TARGETS_LSB};

/// The renderer's path and classification for the panel's settings.
pub fn quality_modes(s: &RenderSettings) -> (render::RenderPath, render::Classify) {
    (
        match s.path {
            crate::session::state::RenderPath::Slices => render::RenderPath::Raster,
            crate::session::state::RenderPath::Compute => render::RenderPath::Compute,
        },
        if s.preintegrated {
            render::Classify::Preint
        } else {
            render::Classify::Post
        },
    )
}

/// A probe of `volume` through `tf` from the default view.
pub fn quality_probe(volume: &Volume, tf: &TransferFunction) -> QualityProbe {
    QualityProbe::new(volume, &render_tf(tf), &render::Camera::default())
}
