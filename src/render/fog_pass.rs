//! Use 5 of the scene preview on the GPU (shaders/fog.wgsl): the volume as
//! fog, view-aligned slabs composited over the colour the scene pass drew
//! and stopped at the surface its G-buffer holds. The geometry of the rays
//! and planes is `scene::fog::FogFrame`, shared with the f64 twins.

use super::camera::Camera;
use super::scene_pass::{SceneImage, SCENE_HALF};
use super::timing::GpuTimer;
use super::{GpuContext, RenderError, VolumeTexture};
use crate::scene::fog::{FogFrame, MAX_SLABS};
use crate::scene::Effect;
use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

/// The pass's WGSL.
pub const FOG_WGSL: &str = include_str!("../../shaders/fog.wgsl");

/// Entries of the transfer-function table the fog reads.
pub const FOG_TABLE_SIZE: usize = 1025;

/// Keep in sync with `struct Fog` in shaders/fog.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct FogUniforms {
    world_from_clip: [[f32; 4]; 4],
    box_from_world: [[f32; 4]; 4],
    eye: [f32; 4],
    forward: [f32; 4],
    plane: [f32; 4],
    eye_box: [f32; 4],
    half: [f32; 4],
    domain: [f32; 4],
    size: [u32; 4],
}

const _: () = assert!(std::mem::size_of::<FogUniforms>() == 240);

/// The fogged image and the pass's time.
#[derive(Debug, Clone)]
pub struct FogImage {
    /// Linear premultiplied RGBA, row 0 at the top.
    pub colour: Vec<[f32; 4]>,
    /// GPU time of the fog dispatch, ms.
    pub ms: f64,
    /// "timestamp" when `ms` came from GPU timestamps, else "wall".
    pub timing: &'static str,
}

/// The pipeline, built once per device.
#[derive(Debug)]
pub struct FogPass {
    pipeline: wgpu::ComputePipeline,
}

impl FogPass {
    /// Build the pipeline.
    pub fn new(ctx: &GpuContext) -> Result<Self, RenderError> {
        let dev = &ctx.device;
        ctx.scoped("building the fog pipeline", || {
            let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("fog.wgsl"),
                source: wgpu::ShaderSource::Wgsl(FOG_WGSL.into()),
            });
            dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("fog"),
                layout: None,
                module: &module,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                cache: None,
            })
        })
        .map(|pipeline| Self { pipeline })
    }

    /// Fog `img` (drawn by the scene pass with `camera` and `effect`) with
    /// the volume `vt` of box half extent `half` (voxels).
    pub fn apply(
        &self,
        ctx: &GpuContext,
        vt: &VolumeTexture,
        half: [f64; 3],
        img: &SceneImage,
        camera: &Camera,
        effect: &Effect,
    ) -> Result<FogImage, RenderError> {
        ctx.ensure_alive()?;
        let (w, h) = (img.width, img.height);
        let n = (w as usize) * (h as usize);
        if img.colour.len() != n || img.position.len() != n || n == 0 {
            return Err(RenderError::Invalid("the scene image is empty".into()));
        }
        let view = camera.view(SCENE_HALF, w, h);
        let frame = FogFrame::new(effect, half, &view).ok_or_else(|| {
            RenderError::Invalid("the placement's scale is zero on some axis".into())
        })?;
        let fog = &effect.fog;
        let f = |m: glam::DMat4| m.to_cols_array_2d().map(|c| c.map(|x| x as f32));
        let v4 = |v: glam::DVec3, w: f64| [v.x as f32, v.y as f32, v.z as f32, w as f32];
        let u = FogUniforms {
            world_from_clip: f(view.world_from_clip),
            box_from_world: f(frame.box_from_world),
            eye: v4(view.eye, if view.ortho { 1.0 } else { 0.0 }),
            forward: v4(view.forward, view.near),
            plane: v4(frame.plane, fog.spacing),
            eye_box: v4(frame.eye, 0.0),
            half: v4(glam::DVec3::from(half), 0.0),
            domain: [fog.tf.domain[0], fog.tf.domain[1], 0.0, 0.0],
            size: [w, h, FOG_TABLE_SIZE as u32, MAX_SLABS],
        };
        let table = crate::tf::bake_1d(&fog.tf, FOG_TABLE_SIZE);
        let bytes = (n * 16) as u64;
        let io = ctx.scoped("setting up the fog", || {
            self.bind(&ctx.device, vt, img, &table, &u, bytes)
        })?;
        let (ms, timing) = self.dispatch(ctx, &io, w, h)?;
        let slice = io.read.slice(..);
        super::readback::map_read(ctx, &slice)?;
        let colour = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            bytemuck::pod_collect_to_vec::<u8, [f32; 4]>(&view)
        };
        io.read.unmap();
        Ok(FogImage { colour, ms, timing })
    }

    /// The buffers of one pass (`img`'s colour and position, the baked
    /// `table`, the uniforms `u`, an output of `bytes` and its readback)
    /// bound beside `vt` with a linear sampler.
    fn bind(
        &self,
        dev: &wgpu::Device,
        vt: &VolumeTexture,
        img: &SceneImage,
        table: &[[f32; 4]],
        u: &FogUniforms,
        bytes: u64,
    ) -> FogIo {
        let storage = |label, data: &[u8]| {
            dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: data,
                usage: wgpu::BufferUsages::STORAGE,
            })
        };
        let colour = storage("fog colour", bytemuck::cast_slice(&img.colour));
        let position = storage("fog position", bytemuck::cast_slice(&img.position));
        let table = storage("fog table", bytemuck::cast_slice(table));
        let uniform = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("fog"),
            contents: bytemuck::bytes_of(u),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let out = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("fog out"),
            size: bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let read = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("fog readback"),
            size: bytes,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let smp = dev.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("fog volume"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let entries = [
            uniform.as_entire_binding(),
            wgpu::BindingResource::TextureView(&vt.view),
            wgpu::BindingResource::Sampler(&smp),
            colour.as_entire_binding(),
            position.as_entire_binding(),
            table.as_entire_binding(),
            out.as_entire_binding(),
        ];
        let entries: Vec<wgpu::BindGroupEntry> = entries
            .into_iter()
            .enumerate()
            .map(|(i, resource)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource,
            })
            .collect();
        let bind_group = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("fog"),
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        FogIo {
            bind_group,
            out,
            read,
            bytes,
        }
    }

    /// Runs the pass over `w`×`h` pixels and copies the output to the
    /// readback buffer, waited for: its time and how it was taken
    /// ([`super::timing::submit_timed`]).
    fn dispatch(
        &self,
        ctx: &GpuContext,
        io: &FogIo,
        w: u32,
        h: u32,
    ) -> Result<(f64, &'static str), RenderError> {
        let timer = GpuTimer::new(ctx);
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("fog") });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("fog"),
                timestamp_writes: timer.as_ref().map(|t| wgpu::ComputePassTimestampWrites {
                    query_set: &t.query_set,
                    beginning_of_pass_write_index: Some(0),
                    end_of_pass_write_index: Some(1),
                }),
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &io.bind_group, &[]);
            pass.dispatch_workgroups(w.div_ceil(8), h.div_ceil(8), 1);
        }
        if let Some(t) = timer.as_ref() {
            t.resolve(&mut enc);
        }
        enc.copy_buffer_to_buffer(&io.out, 0, &io.read, 0, io.bytes);
        super::timing::submit_timed(ctx, enc, timer.as_ref())
    }
}

/// What one fog pass binds, writes and reads back.
struct FogIo {
    bind_group: wgpu::BindGroup,
    /// The fogged colour, one `[f32; 4]` per pixel.
    out: wgpu::Buffer,
    /// `out` copied for mapping.
    read: wgpu::Buffer,
    /// Bytes of `out`.
    bytes: u64,
}
