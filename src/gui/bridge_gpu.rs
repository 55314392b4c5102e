//! The bridge's GPU side: the renderer on the window's device, the volume
//! and tables uploaded for the last frame, the pre-integration table being
//! made on a worker, and the frame drawn into a target egui shows.

use super::*;

pub(super) struct Gpu {
    pub(super) ctx: GpuContext,
    pub(super) state: RenderState,
    pub(super) renderer: VolumeRenderer,
    pub(super) volume: Option<(usize, bool, VolumeTexture)>,
    pub(super) tables: Option<(u64, [u32; 2], TfTextures)>,
    pub(super) target: Option<(Target, TextureId)>,
    /// A pre-integration table being computed on a worker thread: the
    /// tables' generation, the slab length, and where it arrives.
    pub(super) preint_job: Option<PreintJob>,
    pub(super) last_preint: bool,
    /// Upload notes not yet handed to the app.
    pub(super) notes: Vec<String>,
    /// The streamed volume's state after the last frame.
    pub(super) last_stream: Option<render::paging::StreamStatus>,
    /// A volume being prepared on a worker thread.
    pub(super) pending: Option<crate::gui::volume_upload::PendingUpload>,
}

/// Bricks a viewer frame streams at most: 128 bricks of 32³ u16 are
/// 9 MiB, a few milliseconds of copying on any machine.
const VIEWER_BRICKS_PER_FRAME: usize = 128;

pub(super) struct PreintJob {
    generation: u64,
    delta: f64,
    rx: std::sync::mpsc::Receiver<crate::tf::PreintTable>,
}

pub(super) fn same_delta(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1e-9)
}

/// Upload a pre-integration table as the Rgba32Float texture the renderer
/// reads with `textureLoad`.
pub(super) fn upload_preint(
    ctx: &GpuContext,
    t: &crate::tf::PreintTable,
) -> Result<wgpu::TextureView, render::RenderError> {
    let n = t.size as u32;
    ctx.scoped("uploading the pre-integration table", || {
        let size = wgpu::Extent3d {
            width: n,
            height: n,
            depth_or_array_layers: 1,
        };
        let tex = ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("preint (background)"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba32Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        ctx.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &tex,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(&t.data),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(n * 16),
                rows_per_image: Some(n),
            },
            size,
        );
        tex.create_view(&wgpu::TextureViewDescriptor::default())
    })
}

pub(super) fn gpu_context(rs: &RenderState) -> GpuContext {
    let f = rs.device.features();
    let caps = render::Caps {
        bc: f.contains(wgpu::Features::TEXTURE_COMPRESSION_BC),
        bc_3d: f.contains(
            wgpu::Features::TEXTURE_COMPRESSION_BC
                | wgpu::Features::TEXTURE_COMPRESSION_BC_SLICED_3D,
        ),
        f32_filterable: f.contains(wgpu::Features::FLOAT32_FILTERABLE),
        f32_blendable: f.contains(wgpu::Features::FLOAT32_BLENDABLE),
        norm16: f.contains(wgpu::Features::TEXTURE_FORMAT_16BIT_NORM),
        timestamp: false,
    };
    GpuContext {
        instance: rs.instance.clone(),
        adapter: rs.adapter.clone(),
        device: rs.device.clone(),
        queue: rs.queue.clone(),
        caps,
        limits: rs.device.limits(),
        stream: render::paging::StreamConfig::for_adapter(&rs.adapter.get_info()),
        info: rs.adapter.get_info(),
        lost: Default::default(),
    }
}

impl Gpu {
    pub(super) fn apply_stream(&mut self, (bytes, brick): (Option<u64>, Option<u32>)) {
        self.ctx.stream = render::paging::StreamConfig::for_adapter(&self.ctx.info);
        if let Some(b) = bytes {
            self.ctx.set_gpu_budget(b);
        }
        if let Some(b) = brick {
            self.ctx.set_brick(b);
        }
    }

    pub(super) fn new(rs: &RenderState, max_3d: Option<u32>) -> Result<Self, render::RenderError> {
        let mut ctx = gpu_context(rs);
        if let Some(n) = max_3d.or_else(render::context::max_texture_3d_override) {
            ctx.limits.max_texture_dimension_3d = ctx.limits.max_texture_dimension_3d.min(n);
        }
        let renderer = VolumeRenderer::new(&ctx)?;
        Ok(Gpu {
            ctx,
            state: rs.clone(),
            renderer,
            volume: None,
            tables: None,
            target: None,
            preint_job: None,
            last_stream: None,
            pending: None,
            last_preint: false,
            notes: Vec::new(),
        })
    }

    /// Give the egui texture of the target back to egui's renderer.
    pub(super) fn release(self) {
        if let Some((_, id)) = self.target {
            self.state.renderer.write().free_texture(&id);
        }
    }
}

impl Gpu {
    /// Upload `vol` unless it is the one on the GPU already; true once it
    /// is. With `background` (the window to wake, level-0 bytes), a volume
    /// over those bytes is prepared on a worker thread (false until it is
    /// ready, and the window repaints then); without, this waits for it.
    pub(super) fn ensure_volume(
        &mut self,
        vol: &Arc<Volume>,
        premultiply: bool,
        background: Option<(&egui::Context, u64)>,
    ) -> Result<bool, render::RenderError> {
        use crate::gui::volume_upload::{in_background, PendingUpload};
        let key = (Arc::as_ptr(vol) as usize, premultiply);
        if self.volume.as_ref().map(|(k, p, _)| (*k, *p)) == Some(key) {
            return Ok(true);
        }
        if self.pending.as_ref().map(|p| p.key) != Some(key) {
            // The old texture goes first, to leave its memory to the new
            // one. A worker still preparing another volume finishes on its
            // own and its result is dropped.
            self.volume = None;
            self.pending = None;
            let opts = render::UploadOptions {
                mips: false,
                premultiply,
                use_bc: true,
            };
            if vol.streamed.is_some() {
                // Only the coarse level is uploaded now; the pool's bricks
                // arrive over the next frames from the store's workers.
                let t = VolumeTexture::streamed(&self.ctx, vol, opts)?;
                self.install(key, t);
                return Ok(true);
            }
            match background {
                Some((w, bytes)) if in_background(vol, bytes) => {
                    self.pending =
                        Some(PendingUpload::start(&self.ctx, vol, opts, key, w.clone())?);
                    return Ok(false);
                }
                _ => {
                    let t = VolumeTexture::new_shared(&self.ctx, vol, opts)?;
                    self.install(key, t);
                    return Ok(true);
                }
            }
        }
        let ready = match background {
            Some(_) => self.pending.as_ref().and_then(|p| p.poll()),
            None => self.pending.take().map(|p| p.wait()),
        };
        match ready {
            None => Ok(false),
            Some(r) => {
                self.pending = None;
                self.install(key, r?);
                Ok(true)
            }
        }
    }

    pub(super) fn install(&mut self, (vkey, premultiply): (usize, bool), t: VolumeTexture) {
        if let Some(p) = &t.paged {
            // A few bricks per frame, so the view stays interactive while
            // it refines; at about a pixel per texel unless the pool
            // holds the whole volume.
            p.set_full_resolution(p.layout.holds_all());
            p.set_max_loads(VIEWER_BRICKS_PER_FRAME);
        }
        for n in &t.notes {
            log::info!("upload: {n}");
            self.notes.push(format!("3D view: {n}"));
        }
        self.volume = Some((vkey, premultiply, t));
    }

    /// An offscreen still of `view` at `size` (see [`headless::render_3d`]),
    /// on the window's device with the volume already uploaded.
    pub(super) fn export(
        &mut self,
        vol: &Arc<Volume>,
        view: &ViewState,
        size: [u32; 2],
    ) -> Result<headless::Rendered, render::RenderError> {
        self.ctx.ensure_alive()?;
        self.ensure_volume(vol, headless::upload_options(vol, view).premultiply, None)?;
        let mut tables = TfTextures::new(&self.ctx, &render_tf(&view.tf))?;
        let Some((_, _, vt)) = &self.volume else {
            return Err(render::RenderError::Invalid(
                "renderer state incomplete".into(),
            ));
        };
        headless::render_3d(&self.ctx, &self.renderer, vt, &mut tables, vol, view, size)
    }

    /// Install a finished pre-integration table; true when the frame should
    /// be drawn again.
    pub(super) fn poll_preint(&mut self) -> bool {
        let Some(job) = &self.preint_job else {
            return false;
        };
        let Ok(table) = job.rx.try_recv() else {
            return false;
        };
        let generation = job.generation;
        self.preint_job = None;
        let Some((g, _, tables)) = &mut self.tables else {
            return false;
        };
        if *g != generation {
            // The transfer function changed meanwhile: draw again, which
            // starts a job for the new one.
            return true;
        }
        match upload_preint(&self.ctx, &table) {
            Ok(view) => {
                tables.preint_view = view;
                tables.preint = Some(table);
                true
            }
            Err(e) => {
                log::error!("{e}");
                false
            }
        }
    }

    /// Whether the pre-integrated table for slabs of `delta` is in place;
    /// when not, start computing it on a worker thread.
    pub(super) fn preint_ready(&mut self, ctx: &egui::Context, delta: f64) -> bool {
        let Some((generation, _, tables)) = &self.tables else {
            return false;
        };
        if tables
            .preint
            .as_ref()
            .is_some_and(|t| same_delta(t.delta, delta))
        {
            return true;
        }
        let running = self
            .preint_job
            .as_ref()
            .is_some_and(|j| j.generation == *generation && same_delta(j.delta, delta));
        if !running {
            let (tx, rx) = std::sync::mpsc::channel();
            let tf = tables.tf.clone();
            let size = tables.preint_size;
            let wake = ctx.clone();
            let spawned = std::thread::Builder::new()
                .name("volscope-preint".into())
                .spawn(move || {
                    let _ = tx.send(crate::tf::preintegrate(&tf, size, delta));
                    wake.request_repaint();
                });
            if spawned.is_ok() {
                self.preint_job = Some(PreintJob {
                    generation: *generation,
                    delta,
                    rx,
                });
            }
        }
        false
    }

    pub(super) fn frame(
        &mut self,
        ctx: &egui::Context,
        req: &FrameRequest<'_>,
        cam: &OrbitCamera,
        size: [u32; 2],
        background_bytes: u64,
    ) -> Result<Option<TextureId>, render::RenderError> {
        self.ctx.ensure_alive()?;
        let vol = req.volume;
        let mode = channel_mode(vol, req.channel);
        let premultiply = mode == render::ChannelMode::Rgba;
        if !self.ensure_volume(vol, premultiply, Some((ctx, background_bytes)))? {
            return Ok(None);
        }
        let range = req.tf.range.map(f32::to_bits);
        let generation = req.tables.generation;
        if self.tables.as_ref().map(|(g, r, _)| (*g, *r)) != Some((generation, range)) {
            let t = TfTextures::new(&self.ctx, &render_tf(req.tf))?;
            self.tables = Some((generation, range, t));
        }
        let [w, h] = size;
        if self.target.as_ref().map(|(t, _)| (t.width, t.height)) != Some((w, h)) {
            let target = Target::new(&self.ctx, w, h, TargetFormat::Rgba16f)?;
            let mut r = self.state.renderer.write();
            let id = match self.target.take() {
                Some((_, id)) => {
                    r.update_egui_texture_from_wgpu_texture(
                        &self.ctx.device,
                        &target.view,
                        wgpu::FilterMode::Linear,
                        id,
                    );
                    id
                }
                None => r.register_native_texture(
                    &self.ctx.device,
                    &target.view,
                    wgpu::FilterMode::Linear,
                ),
            };
            self.target = Some((target, id));
        }
        let Some((_, _, volume)) = &self.volume else {
            return Err(render::RenderError::Invalid(
                "renderer state incomplete".into(),
            ));
        };
        let view = req.view_state();
        let camera = headless::camera(cam, vol);
        let settings = headless::settings(&view, vol, req.slices);
        // Pre-integration for still frames, once its table (which depends on
        // the slab length) has been computed in the background; until then,
        // and while the camera moves, post-classification.
        let mut settings = settings;
        if !req.moving && headless::wants_preint(&view, vol) {
            let (_, plan) = VolumeRenderer::plan(volume, &camera, &settings, w, h)?;
            if self.preint_ready(ctx, plan.delta) {
                settings.classify = render::Classify::Preint;
            }
        }
        let (Some((_, _, volume)), Some((_, _, tables)), Some((target, id))) =
            (&self.volume, &mut self.tables, &self.target)
        else {
            return Err(render::RenderError::Invalid(
                "renderer state incomplete".into(),
            ));
        };
        self.last_preint = settings.classify == render::Classify::Preint;
        let info = self.renderer.render_to_view(
            &self.ctx,
            render::Scene {
                volume,
                camera: &camera,
                settings: &settings,
            },
            tables,
            render::TargetView::from(target),
            None,
        )?;
        self.last_stream = info.stream;
        self.ctx.wait()?;
        Ok(Some(*id))
    }
}

impl Bridge {
    /// The frame drawn on the GPU, once more after recovering from a lost
    /// device. `Some(None)`: the CPU draws it (no GPU path, or the GPU just
    /// failed and was dropped); `None`: the volume is still preparing on a
    /// worker thread, which wakes the window when done.
    pub(super) fn gpu_texture(
        &mut self,
        ctx: &egui::Context,
        req: &FrameRequest<'_>,
        size: [u32; 2],
    ) -> Option<Option<TextureId>> {
        let camera = &req.camera;
        let bb = self.background_bytes;
        let mut result = self
            .gpu
            .as_mut()
            .map(|g| g.frame(ctx, req, camera, size, bb));
        if let Some(Err(render::RenderError::DeviceLost(why))) = &result {
            let why = why.clone();
            log::error!("3D view: the GPU device was lost: {why}");
            result = if self.recover(&why) {
                self.gpu
                    .as_mut()
                    .map(|g| g.frame(ctx, req, camera, size, bb))
            } else {
                None
            };
        }
        if let Some(g) = &mut self.gpu {
            self.messages.extend(g.notes.drain(..).map(|n| (false, n)));
        }
        match result {
            Some(Ok(Some(id))) => Some(Some(id)),
            Some(Ok(None)) => {
                // Until it is done the seconds shown count up.
                self.last = None;
                ctx.request_repaint_after(std::time::Duration::from_millis(250));
                None
            }
            Some(Err(e)) => {
                let msg = format!("3D rendering failed, using the CPU from now on: {e}");
                log::error!("{msg}");
                self.gpu_error = Some(msg.clone());
                self.messages.push((true, msg));
                if let Some(g) = self.gpu.take() {
                    g.release();
                }
                Some(None)
            }
            None => Some(None),
        }
    }

    /// Cache the frame just drawn under `key`, or, while a streamed
    /// volume's bricks are still arriving, ask for another frame instead.
    pub(super) fn keep_or_refine(&mut self, ctx: &egui::Context, key: FrameKey, info: FrameInfo) {
        if let Some(s) = info.stream.filter(|s| !s.complete()) {
            // Refine over the next frames while the view is still; while
            // the bricks are on their way from a store, look again soon
            // instead of drawing the same frame at once.
            self.last = None;
            // A frame costs a software GPU far more CPU than the bricks
            // do: while more are on their way, draw a few times a second.
            if s.source.in_flight > 0 {
                let after = if s.uploaded == 0 { 40 } else { 250 };
                ctx.request_repaint_after(std::time::Duration::from_millis(after));
            } else {
                ctx.request_repaint();
            }
        } else {
            self.last = Some((key, info));
        }
    }
}
