//! The volume renderer: one `render` call per frame into any target view.
//! A frame places the camera and plans the slices, finds the bricks worth
//! drawing (and, for a streamed volume, loads what arrived), fills the
//! frame block, and records one raster pass or one compute dispatch with
//! the pipelines of [`super::pipelines`].

use super::camera::{Camera, View};
use super::pipelines::{measured_workgroup, Pipelines};
use super::promote::{plan_blend, Blend, Resolve};
use super::slicer::{raster_margin, slice_triangles, SlicePlan};
pub use super::table_read::TableRead;
use super::timing::GpuTimer;
use super::uniforms::{FrameInputs, FrameUniforms};
use super::wgsl::VolumeSource;
use super::{
    Classify, Filter, GpuContext, RenderError, RenderPath, RenderSettings, Target, TargetFormat,
    TfTextures, VolumeTexture,
};
use wgpu::util::DeviceExt;

/// Per-brick flags (1: something to draw), or the value bounds of MIP and
/// MinIP as f32 bit pairs (low, high), memoised in `bricks.rs`.
pub(super) type BrickFlags = std::sync::Arc<Vec<u32>>;

/// Long-lived pipelines and layouts.
#[derive(Debug)]
pub struct VolumeRenderer {
    pipes: Pipelines,
    resolve: Resolve,
    /// The brick flags last uploaded, with their buffer: the flags are
    /// memoised per transfer function (`bricks.rs`), so while they stay the
    /// same Arc the buffer is reused instead of uploaded every frame (1 MiB
    /// for a 512³ volume).
    pub(super) brick_buffer: std::sync::Mutex<Option<(BrickFlags, wgpu::Buffer)>>,
    /// The brick bounds last uploaded for MIP and MinIP (None: the 1-texel
    /// stand-in bound when no frame reads them), with their texture's
    /// view, reused while they stay the same memoised Arc.
    pub(super) bounds_texture: std::sync::Mutex<Option<(Option<BrickFlags>, wgpu::TextureView)>>,
}

/// What both passes of a frame record with.
struct Pass<'a> {
    frame: &'a wgpu::BindGroup,
    uniforms: &'a FrameUniforms,
    target: TargetView<'a>,
    timer: Option<&'a GpuTimer>,
}

/// An error where the mode of `settings` cannot show its channel.
fn check_mode(settings: &RenderSettings) -> Result<(), RenderError> {
    if let Some(why) = settings.mode.unavailable_for(settings.channel) {
        return Err(RenderError::Invalid(format!(
            "mode {} with channel {:?}: {why}",
            settings.mode.name(),
            settings.channel
        )));
    }
    Ok(())
}

/// Projections and iso-surfaces need the whole ray in one invocation, and
/// chunks and the pool are read only by the compute march: such frames run
/// on the compute path whatever was asked, and say so.
fn route(
    volume: &VolumeTexture,
    settings: &RenderSettings,
) -> (Option<RenderSettings>, Option<String>) {
    let chunked = volume.chunks.is_some() || volume.paged.is_some();
    if !(settings.mode.needs_compute() || chunked) || settings.path != RenderPath::Raster {
        return (None, None);
    }
    let note = if chunked {
        "a volume in chunks or streamed renders on the compute path (the slice path reads one texture)"
            .to_string()
    } else {
        format!(
            "{} renders on the compute path (the slice path only composites)",
            settings.mode.name()
        )
    };
    let s = RenderSettings {
        path: RenderPath::Compute,
        ..settings.clone()
    };
    (Some(s), Some(note))
}

/// How long a still waits for the next brick of a streamed source before
/// it gives up (a server that stopped answering).
pub const BRICK_WAIT: std::time::Duration = std::time::Duration::from_secs(60);

/// What to draw: the volume, from where, how.
#[derive(Debug, Clone, Copy)]
pub struct Scene<'a> {
    /// The uploaded volume.
    pub volume: &'a VolumeTexture,
    /// The camera.
    pub camera: &'a Camera,
    /// Everything else about the frame.
    pub settings: &'a RenderSettings,
}

/// A target to draw into: any view of a texture of `format` and size.
#[derive(Debug, Clone, Copy)]
pub struct TargetView<'a> {
    /// The view (render attachment for raster, storage for compute).
    pub view: &'a wgpu::TextureView,
    /// Its format.
    pub format: TargetFormat,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl<'a> From<&'a Target> for TargetView<'a> {
    fn from(t: &'a Target) -> Self {
        Self {
            view: &t.view,
            format: t.format,
            width: t.width,
            height: t.height,
        }
    }
}

/// What a frame did.
#[derive(Debug, Clone)]
pub struct FrameInfo {
    /// The camera placed for the box.
    pub view: View,
    /// The slice planes drawn.
    pub plan: SlicePlan,
    /// Bricks skipped as empty / total, when skipping was on.
    pub empty_bricks: Option<(usize, usize)>,
    /// A streamed volume's state after this frame ([`super::paging`]).
    pub stream: Option<super::paging::StreamStatus>,
    /// Said when the raster target could not hold the slices: promoted to
    /// an f32 scratch target, or (no f32 blending) how far off it may be.
    pub note: Option<String>,
}

/// The sampler for the volume.
fn sampler(ctx: &GpuContext, s: &RenderSettings) -> wgpu::Sampler {
    let (f, m) = match s.filter {
        Filter::Nearest => (wgpu::FilterMode::Nearest, wgpu::MipmapFilterMode::Nearest),
        Filter::Trilinear => (wgpu::FilterMode::Linear, wgpu::MipmapFilterMode::Nearest),
        Filter::Quadrilinear => (wgpu::FilterMode::Linear, wgpu::MipmapFilterMode::Linear),
    };
    ctx.device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("volume"),
        address_mode_u: super::address_mode(s.address[0]),
        address_mode_v: super::address_mode(s.address[1]),
        address_mode_w: super::address_mode(s.address[2]),
        mag_filter: f,
        min_filter: f,
        mipmap_filter: m,
        lod_min_clamp: 0.0,
        lod_max_clamp: 32.0,
        compare: None,
        anisotropy_clamp: 1,
        border_color: None,
    })
}

impl VolumeRenderer {
    /// Build every pipeline this device supports.
    pub fn new(ctx: &GpuContext) -> Result<Self, RenderError> {
        Self::with_workgroup(ctx, measured_workgroup(&ctx.info))
    }

    /// Pipelines whose compute path runs `wg` = (x, y) pixels per
    /// workgroup (each at least 1, product at most the device's limit).
    /// The table is read where this device reads it fastest, or where
    /// `$VOLSCOPE_TF_TABLE` says ([`TableRead::for_device`]).
    pub fn with_workgroup(ctx: &GpuContext, wg: [u32; 2]) -> Result<Self, RenderError> {
        Self::with_table(ctx, wg, TableRead::for_device(ctx)?)
    }

    /// Pipelines whose compute march reads the table as `table` says.
    pub fn with_table(
        ctx: &GpuContext,
        wg: [u32; 2],
        table: TableRead,
    ) -> Result<Self, RenderError> {
        Self::with_constants(ctx, wg, table, Vec::new())
    }

    /// [`Self::with_table`] with further override constants set in every
    /// compute pipeline: bench code measures what pieces of the march cost
    /// this way (ABLATE in volume_common.wgsl); the product sets none.
    pub fn with_constants(
        ctx: &GpuContext,
        wg: [u32; 2],
        table: TableRead,
        constants: Vec<(&'static str, f64)>,
    ) -> Result<Self, RenderError> {
        Ok(Self {
            pipes: Pipelines::new(ctx, wg, table, constants)?,
            resolve: Resolve::new(ctx)?,
            brick_buffer: Default::default(),
            bounds_texture: Default::default(),
        })
    }

    /// Pixels per compute workgroup (x, y).
    pub fn workgroup(&self) -> [u32; 2] {
        self.pipes.workgroup()
    }

    /// Where this renderer's compute march reads the table.
    pub fn table_read(&self) -> TableRead {
        self.pipes.table()
    }

    /// Place the camera and plan the slices for a frame.
    pub fn plan(
        volume: &VolumeTexture,
        camera: &Camera,
        settings: &RenderSettings,
        width: u32,
        height: u32,
    ) -> Result<(View, SlicePlan), RenderError> {
        let view = camera.view_placed(volume.half_extent, volume.box_axes, width, height);
        let plan = SlicePlan::new(&view, settings.spacing, settings.slices)?;
        Ok((view, plan))
    }

    /// Render one frame into `target` (cleared first). The work is
    /// submitted, not waited for; read the target back or call
    /// [`GpuContext::wait`].
    pub fn render(
        &self,
        ctx: &GpuContext,
        scene: Scene<'_>,
        tables: &mut TfTextures,
        target: &Target,
        timer: Option<&GpuTimer>,
    ) -> Result<FrameInfo, RenderError> {
        self.render_to_view(ctx, scene, tables, target.into(), timer)
    }

    /// Like [`Self::render`], but a raster frame blends straight into the
    /// target even past [`blend_capacity`](super::promote::blend_capacity):
    /// for measuring what a narrow target costs (tests, `volscope bench`).
    pub fn render_blending_in_target(
        &self,
        ctx: &GpuContext,
        scene: Scene<'_>,
        tables: &mut TfTextures,
        target: &Target,
        timer: Option<&GpuTimer>,
    ) -> Result<FrameInfo, RenderError> {
        self.render_impl(ctx, scene, tables, target.into(), timer, false)
    }

    /// Render into any view of a `format` texture of `width`×`height`
    /// (storage binding is needed for the compute path, render attachment
    /// for the raster path). A raster frame with more slices than the
    /// format blends within 1/255 is composited in f32 and copied (see
    /// [`super::promote`]); [`FrameInfo::note`] says so.
    pub fn render_to_view(
        &self,
        ctx: &GpuContext,
        scene: Scene<'_>,
        tables: &mut TfTextures,
        target: TargetView<'_>,
        timer: Option<&GpuTimer>,
    ) -> Result<FrameInfo, RenderError> {
        self.render_impl(ctx, scene, tables, target, timer, true)
    }

    fn render_impl(
        &self,
        ctx: &GpuContext,
        scene: Scene<'_>,
        tables: &mut TfTextures,
        target: TargetView<'_>,
        timer: Option<&GpuTimer>,
        promote: bool,
    ) -> Result<FrameInfo, RenderError> {
        ctx.ensure_alive()?;
        let Scene {
            volume,
            camera,
            settings,
        } = scene;
        check_mode(settings)?;
        let (rerouted, mode_note) = route(volume, settings);
        let settings = rerouted.as_ref().unwrap_or(settings);
        let (view, plan) = Self::plan(volume, camera, settings, target.width, target.height)?;
        let preint = settings.classify == Classify::Preint && settings.channel.is_scalar();
        if preint && plan.count > 0 {
            tables.ensure_preint(ctx, plan.delta)?;
        }
        let (occupancy, empty) = self.occupancy(volume, tables, settings, &view, &plan);
        let stream = match &volume.paged {
            Some(p) => Some(Self::stream(
                ctx,
                p,
                volume,
                settings,
                &view,
                occupancy.as_ref(),
            )?),
            None => None,
        };
        // What MIP and MinIP skip by: each brick's value bounds.
        let bounds = Self::projection_bounds(ctx, volume, settings);
        let uniforms = FrameUniforms::new(&FrameInputs {
            view: &view,
            plan: &plan,
            settings,
            volume,
            domain: tables.tf.domain,
            table_size: tables.table_size,
            preint: tables.preint_params(),
            bricks: volume
                .bricks
                .as_ref()
                .map(|b| b.dims)
                .filter(|_| occupancy.is_some() || bounds.is_some()),
        });
        let promote = settings.path == RenderPath::Raster && promote;
        let (scratch, note) = blend_scratch(ctx, &target, plan.count, promote, mode_note)?;
        let dev = &ctx.device;
        ctx.scoped("drawing the volume", || -> Result<(), RenderError> {
            let frame = self.frame_group(ctx, &uniforms, volume, tables, settings);
            let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("volume frame"),
            });
            let pass = Pass {
                frame: &frame,
                uniforms: &uniforms,
                target,
                timer,
            };
            match settings.path {
                RenderPath::Raster => self.record_raster(
                    ctx,
                    &mut enc,
                    &pass,
                    volume,
                    &view,
                    &plan,
                    scratch.as_ref(),
                )?,
                RenderPath::Compute => self.record_compute(
                    ctx,
                    &mut enc,
                    &pass,
                    volume,
                    (occupancy.as_ref(), bounds.as_ref()),
                ),
            }
            if let Some(t) = timer {
                t.resolve(&mut enc);
            }
            ctx.queue.submit([enc.finish()]);
            Ok(())
        })??;
        Ok(FrameInfo {
            view,
            plan,
            empty_bricks: empty,
            stream,
            note,
        })
    }

    /// Group 0 of a frame: its block, the volume, the sampler, the tables.
    fn frame_group(
        &self,
        ctx: &GpuContext,
        uniforms: &FrameUniforms,
        volume: &VolumeTexture,
        tables: &TfTextures,
        settings: &RenderSettings,
    ) -> wgpu::BindGroup {
        let dev = &ctx.device;
        let ubuf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("frame"),
            contents: bytemuck::bytes_of(uniforms),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let smp = sampler(ctx, settings);
        let view = |v| wgpu::BindingResource::TextureView(v);
        dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("volume frame"),
            layout: &self.pipes.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: ubuf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: view(&volume.view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&smp),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: view(&tables.pair_view),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: view(&tables.preint_view),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: tables.pair_buffer.as_entire_binding(),
                },
            ],
        })
    }

    /// The slices, blended into the target or into an f32 scratch target
    /// resolved into it.
    #[allow(clippy::too_many_arguments)]
    fn record_raster(
        &self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        pass: &Pass<'_>,
        volume: &VolumeTexture,
        view: &View,
        plan: &SlicePlan,
        scratch: Option<&Target>,
    ) -> Result<(), RenderError> {
        let dev = &ctx.device;
        let t = &pass.target;
        let (blend_view, blend_format) = match scratch {
            Some(s) => (&s.view, TargetFormat::Rgba32f),
            None => (t.view, t.format),
        };
        let pipe = self.pipes.raster(ctx, blend_format, pass.uniforms)?;
        let verts = slice_triangles(view, volume.half_extent, plan, raster_margin(view));
        let vbuf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("slices"),
            contents: if verts.is_empty() {
                &[0u8; 12]
            } else {
                bytemuck::cast_slice(&verts)
            },
            usage: wgpu::BufferUsages::VERTEX,
        });
        let mut rp = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("slices"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: blend_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: pass.timer.map(|t| wgpu::RenderPassTimestampWrites {
                query_set: &t.query_set,
                beginning_of_pass_write_index: Some(0),
                end_of_pass_write_index: Some(1),
            }),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if !verts.is_empty() {
            rp.set_pipeline(&pipe);
            rp.set_bind_group(0, pass.frame, &[]);
            rp.set_vertex_buffer(0, vbuf.slice(..));
            rp.draw(0..verts.len() as u32, 0..1);
        }
        drop(rp);
        if let Some(s) = scratch {
            self.resolve.record(dev, enc, &s.view, t.view, t.format);
        }
        Ok(())
    }

    /// One invocation a pixel, reading the volume from its one texture,
    /// its chunks or the brick pool, skipping bricks by the busy flags
    /// (composites) or the value bounds (MIP and MinIP) where given.
    fn record_compute(
        &self,
        ctx: &GpuContext,
        enc: &mut wgpu::CommandEncoder,
        pass: &Pass<'_>,
        volume: &VolumeTexture,
        (occupancy, bounds): (Option<&BrickFlags>, Option<&BrickFlags>),
    ) {
        let dev = &ctx.device;
        let t = &pass.target;
        let source = match (&volume.chunks, &volume.paged) {
            (Some(c), _) => VolumeSource::Chunks(c.views.len()),
            (None, Some(_)) => VolumeSource::Paged,
            (None, None) => VolumeSource::Texture,
        };
        let (kit, pipe) = self.pipes.compute(ctx, t.format, source, pass.uniforms);
        let group2 = kit.map(|k| match (&volume.chunks, &volume.paged) {
            (Some(c), _) => k.bind(dev, c),
            (None, Some(pv)) => pv.bind(dev, &k.chunk_layout),
            (None, None) => unreachable!("a kit is only made for chunks or the pool"),
        });
        let bbuf = self.brick_buffer(dev, occupancy);
        let grid = volume.bricks.as_ref().map_or([1; 3], |b| b.dims);
        let bview = self.bounds_view(ctx, bounds.map(|b| (b, grid)));
        let out = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("compute output"),
            layout: self.pipes.output_layout(t.format),
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(t.view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: bbuf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(&bview),
                },
            ],
        });
        let mut cp = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("march"),
            timestamp_writes: pass.timer.map(|t| wgpu::ComputePassTimestampWrites {
                query_set: &t.query_set,
                beginning_of_pass_write_index: Some(0),
                end_of_pass_write_index: Some(1),
            }),
        });
        cp.set_pipeline(&pipe);
        cp.set_bind_group(0, pass.frame, &[]);
        cp.set_bind_group(1, &out, &[]);
        if let Some(g) = &group2 {
            cp.set_bind_group(2, g, &[]);
        }
        let wg = self.pipes.workgroup();
        cp.dispatch_workgroups(t.width.div_ceil(wg[0]), t.height.div_ceil(wg[1]), 1);
    }
}

/// How a frame blends: in the target, or (a raster frame with `promote`
/// and more `slices` than the target's format blends within 1/255) in an
/// f32 scratch target, which is made here. The frame's note is the
/// promotion's or overflow's message, else `mode_note`.
fn blend_scratch(
    ctx: &GpuContext,
    target: &TargetView<'_>,
    slices: u32,
    promote: bool,
    mode_note: Option<String>,
) -> Result<(Option<Target>, Option<String>), RenderError> {
    let blend = if promote {
        plan_blend(target.format, slices, ctx.caps.f32_blendable)
    } else {
        Blend::InTarget
    };
    let scratch = match &blend {
        Blend::Promote(_) => Some(Target::new(
            ctx,
            target.width,
            target.height,
            TargetFormat::Rgba32f,
        )?),
        _ => None,
    };
    let note = match blend {
        Blend::InTarget => mode_note,
        Blend::Promote(m) => {
            log::debug!("{m}");
            Some(m)
        }
        Blend::Overflow(m) => {
            log::warn!("{m}");
            Some(m)
        }
    };
    Ok((scratch, note))
}
