//! The scene preview's GPU pass (shaders/scene.wgsl): a mesh drawn with a
//! depth buffer, lit by the volume as one of the chapter's uses, into a
//! colour target and a G-buffer (position, interpolated normal and
//! tangent, UV) that the f64 twin shades again.

use super::camera::Camera;
use super::{Address, GpuContext, RenderError, Target, TargetFormat, VolumeTexture};
use crate::scene::geometry::{Mesh, Vertex};
use crate::scene::{Effect, Use};
use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

/// The pass's WGSL.
pub const SCENE_WGSL: &str = include_str!("../../shaders/scene.wgsl");

/// Keep in sync with `struct Scene` in shaders/scene.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct SceneUniforms {
    clip_from_world: [[f32; 4]; 4],
    vol_from_world: [[f32; 4]; 4],
    rotation: [[f32; 4]; 4],
    eye: [f32; 4],
    light: [f32; 4],
    params: [f32; 4],
    albedo: [f32; 4],
    domain: [f32; 4],
    modes: [u32; 4],
}

const _: () = assert!(std::mem::size_of::<SceneUniforms>() == 288);

/// Half extent of the box the scene camera frames (the built-in geometry
/// fits in it).
pub const SCENE_HALF: [f64; 3] = [1.5; 3];

/// What the pass drew.
#[derive(Debug, Clone)]
pub struct SceneImage {
    /// Lit colour (linear RGB, A = 1 where the surface is).
    pub colour: Vec<[f32; 4]>,
    /// World position; w = the tangent frame's handedness, 0 where nothing
    /// was drawn.
    pub position: Vec<[f32; 4]>,
    /// Interpolated normal; w = u.
    pub normal: Vec<[f32; 4]>,
    /// Interpolated tangent; w = v.
    pub tangent: Vec<[f32; 4]>,
    /// The eye (world).
    pub eye: [f64; 3],
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Time of the draw: GPU timestamps around the pass where the adapter
    /// has them and they are believable, else submit-to-finished wall time.
    pub ms: f64,
    /// "timestamp" or "wall", as [`super::timing::pick_ms`] decided.
    pub timing: &'static str,
}

/// The pipeline, built once per device.
#[derive(Debug)]
pub struct ScenePass {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
}

const G_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

impl ScenePass {
    /// Build the pipeline.
    pub fn new(ctx: &GpuContext) -> Result<Self, RenderError> {
        let dev = &ctx.device;
        ctx.scoped("building the scene pipeline", || {
            let layout = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("scene"),
                entries: &[
                    wgpu::BindGroupLayoutEntry {
                        binding: 0,
                        visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
                        ty: wgpu::BindingType::Buffer {
                            ty: wgpu::BufferBindingType::Uniform,
                            has_dynamic_offset: false,
                            min_binding_size: None,
                        },
                        count: None,
                    },
                    wgpu::BindGroupLayoutEntry {
                        binding: 1,
                        visibility: wgpu::ShaderStages::FRAGMENT,
                        ty: wgpu::BindingType::Texture {
                            sample_type: wgpu::TextureSampleType::Float { filterable: true },
                            view_dimension: wgpu::TextureViewDimension::D3,
                            multisampled: false,
                        },
                        count: None,
                    },
                    wgpu::BindGroupLayoutEntry {
                        binding: 2,
                        visibility: wgpu::ShaderStages::FRAGMENT,
                        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                        count: None,
                    },
                ],
            });
            let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("scene.wgsl"),
                source: wgpu::ShaderSource::Wgsl(SCENE_WGSL.into()),
            });
            let pl = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("scene"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            let attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x4, 3 => Float32x2];
            let target = Some(wgpu::ColorTargetState {
                format: G_FORMAT,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            });
            let pipeline = dev.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("scene"),
                layout: Some(&pl),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<Vertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &attrs,
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: wgpu::TextureFormat::Depth32Float,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &[target.clone(), target.clone(), target.clone(), target],
                }),
                multiview_mask: None,
                cache: None,
            });
            (pipeline, layout)
        })
        .map(|(pipeline, layout)| Self { pipeline, layout })
    }

    /// Draw `mesh` lit by `vt` as `effect` says, seen by `camera` (framing
    /// [`SCENE_HALF`]), and read the images back.
    #[allow(clippy::too_many_arguments)]
    pub fn render(
        &self,
        ctx: &GpuContext,
        vt: &VolumeTexture,
        mesh: &Mesh,
        effect: &Effect,
        camera: &Camera,
        width: u32,
        height: u32,
    ) -> Result<SceneImage, RenderError> {
        ctx.ensure_alive()?;
        if mesh.vertices.is_empty() || mesh.indices.is_empty() {
            return Err(RenderError::Invalid("the mesh has no triangles".into()));
        }
        let view = camera.view(SCENE_HALF, width, height);
        let u = SceneUniforms::new(effect, &view, vt)?;
        let dev = &ctx.device;
        let targets = (0..4)
            .map(|_| Target::new(ctx, width, height, TargetFormat::Rgba32f))
            .collect::<Result<Vec<_>, _>>()?;
        let timer = super::timing::GpuTimer::new(ctx);
        let wall = ctx.scoped("drawing the scene", || {
            let depth = depth_texture(dev, width, height);
            let depth_view = depth.create_view(&Default::default());
            let bg = self.bind_group(dev, vt, effect, &u);
            let vbuf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("scene vertices"),
                contents: bytemuck::cast_slice(&mesh.vertices),
                usage: wgpu::BufferUsages::VERTEX,
            });
            let ibuf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("scene indices"),
                contents: bytemuck::cast_slice(&mesh.indices),
                usage: wgpu::BufferUsages::INDEX,
            });
            let mut enc = dev.create_command_encoder(&Default::default());
            let draw = SceneDraw {
                targets: &targets,
                depth: &depth_view,
                bind_group: &bg,
                vertices: &vbuf,
                indices: &ibuf,
                index_count: mesh.indices.len() as u32,
            };
            self.record(&mut enc, &draw, timer.as_ref());
            if let Some(t) = timer.as_ref() {
                t.resolve(&mut enc);
            }
            let t0 = std::time::Instant::now();
            ctx.queue.submit([enc.finish()]);
            t0
        })?;
        ctx.wait()?;
        let wall = wall.elapsed().as_secs_f64() * 1e3;
        let ts = match timer.as_ref() {
            Some(t) => Some(t.read_ms(ctx)?),
            None => None,
        };
        let (ms, timing) = super::timing::pick_ms(ts, wall, super::timing::is_software(ctx));
        let mut read = targets
            .iter()
            .map(|t| super::read_target(ctx, t))
            .collect::<Result<Vec<_>, _>>()?;
        let tangent = read.pop().unwrap_or_default();
        let normal = read.pop().unwrap_or_default();
        let position = read.pop().unwrap_or_default();
        let colour = read.pop().unwrap_or_default();
        Ok(SceneImage {
            colour,
            position,
            normal,
            tangent,
            eye: view.eye.to_array(),
            width,
            height,
            ms,
            timing,
        })
    }

    /// The bind group of one draw: the uniforms `u`, `vt`'s view and a
    /// linear sampler addressing as `effect` says.
    fn bind_group(
        &self,
        dev: &wgpu::Device,
        vt: &VolumeTexture,
        effect: &Effect,
        u: &SceneUniforms,
    ) -> wgpu::BindGroup {
        let ubuf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene"),
            contents: bytemuck::bytes_of(u),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let smp = dev.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("scene volume"),
            address_mode_u: super::address_mode(effect.address[0]),
            address_mode_v: super::address_mode(effect.address[1]),
            address_mode_w: super::address_mode(effect.address[2]),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("scene"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: ubuf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&vt.view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&smp),
                },
            ],
        })
    }

    /// Records the pass: every target and the depth cleared, the mesh
    /// drawn, timestamps around it where `timer` is.
    fn record(
        &self,
        enc: &mut wgpu::CommandEncoder,
        draw: &SceneDraw,
        timer: Option<&super::timing::GpuTimer>,
    ) {
        let attachments: Vec<Option<wgpu::RenderPassColorAttachment>> = draw
            .targets
            .iter()
            .map(|t| {
                Some(wgpu::RenderPassColorAttachment {
                    view: &t.view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        store: wgpu::StoreOp::Store,
                    },
                })
            })
            .collect();
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene"),
            color_attachments: &attachments,
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: draw.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: timer.map(|t| wgpu::RenderPassTimestampWrites {
                query_set: &t.query_set,
                beginning_of_pass_write_index: Some(0),
                end_of_pass_write_index: Some(1),
            }),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, draw.bind_group, &[]);
        pass.set_vertex_buffer(0, draw.vertices.slice(..));
        pass.set_index_buffer(draw.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..draw.index_count, 0, 0..1);
    }
}

/// What one draw of the pass binds and writes.
struct SceneDraw<'a> {
    /// Colour, position, normal and tangent.
    targets: &'a [Target],
    depth: &'a wgpu::TextureView,
    bind_group: &'a wgpu::BindGroup,
    vertices: &'a wgpu::Buffer,
    indices: &'a wgpu::Buffer,
    index_count: u32,
}

/// The depth buffer of a `width`×`height` draw.
fn depth_texture(dev: &wgpu::Device, width: u32, height: u32) -> wgpu::Texture {
    dev.create_texture(&wgpu::TextureDescriptor {
        label: Some("scene depth"),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Depth32Float,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    })
}

impl SceneUniforms {
    /// The uniforms of `effect` seen from `view`; an error where the
    /// placement cannot be inverted.
    fn new(
        effect: &Effect,
        view: &super::camera::View,
        vt: &VolumeTexture,
    ) -> Result<Self, RenderError> {
        let vol_from_world = effect.placement.volume_from_world().ok_or_else(|| {
            RenderError::Invalid("the placement's scale is zero on some axis".into())
        })?;
        let rot = glam::DMat4::from_mat3(effect.placement.rotation());
        let f = |m: glam::DMat4| m.to_cols_array_2d().map(|c| c.map(|x| x as f32));
        let light = effect.light_position();
        let mirror = Address::mirror_once_bits(&effect.address);
        Ok(Self {
            clip_from_world: f(view.clip_from_world),
            vol_from_world: f(vol_from_world),
            rotation: f(rot),
            eye: [view.eye.x as f32, view.eye.y as f32, view.eye.z as f32, 1.0],
            light: [
                light.x as f32,
                light.y as f32,
                light.z as f32,
                effect.ambient as f32,
            ],
            params: [
                effect.diffuse as f32,
                effect.kmax as f32,
                effect.k as f32,
                effect.bump as f32,
            ],
            albedo: [
                effect.albedo[0] as f32,
                effect.albedo[1] as f32,
                effect.albedo[2] as f32,
                1.0,
            ],
            domain: [effect.domain[0] as f32, effect.domain[1] as f32, 0.0, 0.0],
            modes: [
                match effect.usage {
                    Use::Attenuation => 0,
                    Use::LightVector => 1,
                    Use::Solid => 2,
                    Use::Specular => 3,
                    Use::Fog => 4,
                },
                u32::from(effect.octant),
                mirror,
                u32::from(vt.source_channels >= 3),
            ],
        })
    }
}
