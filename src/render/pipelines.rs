//! The volume renderer's pipelines: the frame's bind group layout, the
//! raster and compute modules ([`super::wgsl`]), and the pipelines
//! specialised on a frame's override constants, built once per
//! combination. A variant that fails to build is an error of the scope
//! that builds it, never a fallback to another.

use super::chunks::ChunkKit;
use super::table_read::TableRead;
use super::uniforms::FrameUniforms;
use super::wgsl::{self, VolumeSource};
use super::{GpuContext, RenderError, TargetFormat};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Pixels per compute workgroup (x, y) where nothing else was measured.
/// 8×8 keeps neighbouring rays, which read neighbouring texels, in one
/// workgroup; `volscope perf --workgroups` measures other shapes.
pub const DEFAULT_WORKGROUP: [u32; 2] = [8, 8];

/// The workgroup shape measured fastest on this kind of device.
///
/// NVIDIA: 8×16 (two warps a column of 16 rays). With the stepped march
/// (H100, `bench/results/h100-run19`, 1024², 512 slices) it took 0.38,
/// 0.45 and 1.09 ms at 256³, 512³ and 1024³ against 8×8's 0.38, 0.46 and
/// 1.12; with the general loop (run 18) 0.41 and 0.45 against 0.42 and
/// 0.46. From a pool holding all of 1024³ it was 1.07 against 0.99 ms
/// with skipping and 1.03 against 1.09 without (run 19): even. 16×8 was
/// faster at 1024³ alone (0.94 ms); 16×16 was slower from a pool (1.70
/// against 1.06, run 15). Elsewhere 8×8 ([`DEFAULT_WORKGROUP`]).
pub fn measured_workgroup(info: &wgpu::AdapterInfo) -> [u32; 2] {
    const NVIDIA: u32 = 0x10de;
    if info.vendor == NVIDIA && info.device_type != wgpu::DeviceType::Cpu {
        [8, 16]
    } else {
        DEFAULT_WORKGROUP
    }
}

/// What a specialised pipeline bakes in: the frame block's channel mode,
/// classification, filter and flags (`modes`), its projection, render
/// mode and whether MIP is depth-cued (see CHANNEL_MODE in
/// volume_common.wgsl and DEPTH_CUED in volume_modes.wgsl). All are fixed
/// for a frame, and few combinations occur in a session.
pub type SpecKey = [u32; 7];

/// The key of a frame's uniforms.
pub fn spec_key(u: &FrameUniforms) -> SpecKey {
    let [chan, classify, filter, flags] = u.modes;
    [
        chan,
        classify,
        filter,
        flags,
        u32::from(u.eye[3] > 0.5),
        u.mode[0],
        // Only MIP reads it: other modes share one pipeline whatever it is.
        u32::from(u.mode[0] == super::RenderMode::Mip.code() && u.mode_params[1] > 0.0),
    ]
}

/// The override constants of a key. The raster shader has no RENDER_MODE
/// or DEPTH_CUED (it only composites), so it takes the first five.
fn spec_constants(k: &SpecKey) -> [(&'static str, f64); 7] {
    [
        ("CHANNEL_MODE", f64::from(k[0])),
        ("CLASSIFY_MODE", f64::from(k[1])),
        ("FILTER_MODE", f64::from(k[2])),
        ("FLAGS", f64::from(k[3])),
        ("PROJECTION", f64::from(k[4])),
        ("RENDER_MODE", f64::from(k[5])),
        ("DEPTH_CUED", f64::from(k[6])),
    ]
}

pub(super) fn idx(f: TargetFormat) -> usize {
    match f {
        TargetFormat::Rgba8 => 0,
        TargetFormat::Rgba16f => 1,
        TargetFormat::Rgba32f => 2,
    }
}

/// One target format's compute module over the single texture, and its
/// output group's layout (which the chunked and paged modules share).
#[derive(Debug)]
struct ComputeKit {
    output_layout: wgpu::BindGroupLayout,
    module: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
}

/// Every pipeline of a [`super::VolumeRenderer`].
#[derive(Debug)]
pub struct Pipelines {
    /// Group 0: the frame block, the volume, its sampler and the tables.
    pub layout: wgpu::BindGroupLayout,
    raster_module: wgpu::ShaderModule,
    raster_layout: wgpu::PipelineLayout,
    /// Formats the device can blend into.
    raster_ok: [bool; 3],
    raster: Mutex<HashMap<(usize, SpecKey), wgpu::RenderPipeline>>,
    compute: Vec<ComputeKit>,
    specialised: Mutex<HashMap<(usize, SpecKey), wgpu::ComputePipeline>>,
    kits: Mutex<HashMap<(usize, VolumeSource), Arc<ChunkKit>>>,
    kit_specialised: Mutex<HashMap<(usize, VolumeSource, SpecKey), wgpu::ComputePipeline>>,
    workgroup: [u32; 2],
    table: TableRead,
    /// Further overrides of every compute pipeline (bench code's ABLATE).
    extra: Vec<(&'static str, f64)>,
}

impl Pipelines {
    /// Build the layouts and modules, and each compute pipeline once
    /// unspecialised, so that a shader error surfaces here rather than
    /// mid-frame.
    pub fn new(
        ctx: &GpuContext,
        wg: [u32; 2],
        table: TableRead,
        extra: Vec<(&'static str, f64)>,
    ) -> Result<Self, RenderError> {
        let lim = &ctx.limits;
        if wg[0] == 0
            || wg[1] == 0
            || wg[0] > lim.max_compute_workgroup_size_x
            || wg[1] > lim.max_compute_workgroup_size_y
            || wg[0] * wg[1] > lim.max_compute_invocations_per_workgroup
        {
            return Err(RenderError::Invalid(format!(
                "workgroup {}x{} is outside this device's limits",
                wg[0], wg[1]
            )));
        }
        let dev = &ctx.device;
        ctx.scoped("building the volume pipelines", || {
            let layout = frame_layout(dev);
            let raster_module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("slice_raster.wgsl"),
                source: wgpu::ShaderSource::Wgsl(wgsl::raster().into()),
            });
            let raster_layout = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("raster"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            let raster_ok =
                TargetFormat::ALL.map(|f| f != TargetFormat::Rgba32f || ctx.caps.f32_blendable);
            for f in TargetFormat::ALL.into_iter().filter(|f| raster_ok[idx(*f)]) {
                drop(build_raster(dev, &raster_module, &raster_layout, f, &[]));
            }
            let compute = TargetFormat::ALL
                .map(|f| {
                    let output_layout = output_layout(dev, f);
                    let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
                        label: Some("slice_compute.wgsl"),
                        source: wgpu::ShaderSource::Wgsl(
                            wgsl::compute(f, VolumeSource::Texture).into(),
                        ),
                    });
                    let layout = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some("compute"),
                        bind_group_layouts: &[Some(&layout), Some(&output_layout)],
                        immediate_size: 0,
                    });
                    let generic = compute_constants(None, table, wg, &extra);
                    drop(build_compute(dev, &layout, &module, &generic));
                    ComputeKit {
                        output_layout,
                        module,
                        layout,
                    }
                })
                .into();
            (layout, raster_module, raster_layout, raster_ok, compute)
        })
        .map(
            |(layout, raster_module, raster_layout, raster_ok, compute)| Self {
                layout,
                raster_module,
                raster_layout,
                raster_ok,
                raster: Default::default(),
                compute,
                specialised: Default::default(),
                kits: Default::default(),
                kit_specialised: Default::default(),
                workgroup: wg,
                table,
                extra,
            },
        )
    }

    /// Pixels per compute workgroup (x, y).
    pub fn workgroup(&self) -> [u32; 2] {
        self.workgroup
    }

    /// Where the compute march reads the table.
    pub fn table(&self) -> TableRead {
        self.table
    }

    /// The compute output group's layout for `format`.
    pub fn output_layout(&self, format: TargetFormat) -> &wgpu::BindGroupLayout {
        &self.compute[idx(format)].output_layout
    }

    fn build_compute(
        &self,
        ctx: &GpuContext,
        layout: &wgpu::PipelineLayout,
        module: &wgpu::ShaderModule,
        key: &SpecKey,
    ) -> wgpu::ComputePipeline {
        let c = compute_constants(Some(key), self.table, self.workgroup, &self.extra);
        build_compute(&ctx.device, layout, module, &c)
    }

    /// The compute pipeline for `format` reading `source`, with the
    /// frame's modes and projection baked in; for chunks and the pool, the
    /// kit whose group 2 it binds.
    pub fn compute(
        &self,
        ctx: &GpuContext,
        format: TargetFormat,
        source: VolumeSource,
        u: &FrameUniforms,
    ) -> (Option<Arc<ChunkKit>>, wgpu::ComputePipeline) {
        let f = idx(format);
        let key = spec_key(u);
        if source == VolumeSource::Texture {
            let mut map = self.specialised.lock().unwrap_or_else(|p| p.into_inner());
            let k = &self.compute[f];
            let p = map
                .entry((f, key))
                .or_insert_with(|| self.build_compute(ctx, &k.layout, &k.module, &key));
            return (None, p.clone());
        }
        let kit = {
            let mut kits = self.kits.lock().unwrap_or_else(|p| p.into_inner());
            kits.entry((f, source))
                .or_insert_with(|| {
                    let out = &self.compute[f].output_layout;
                    Arc::new(ChunkKit::new(
                        &ctx.device,
                        &self.layout,
                        out,
                        format,
                        source,
                    ))
                })
                .clone()
        };
        let mut map = self
            .kit_specialised
            .lock()
            .unwrap_or_else(|p| p.into_inner());
        let p = map
            .entry((f, source, key))
            .or_insert_with(|| self.build_compute(ctx, &kit.layout, &kit.module, &key));
        (Some(kit.clone()), p.clone())
    }

    /// The raster pipeline for `format` with the frame's modes and
    /// projection baked in.
    pub fn raster(
        &self,
        ctx: &GpuContext,
        format: TargetFormat,
        u: &FrameUniforms,
    ) -> Result<wgpu::RenderPipeline, RenderError> {
        if !self.raster_ok[idx(format)] {
            return Err(RenderError::Unsupported(
                "this device cannot blend into an Rgba32Float target (no FLOAT32_BLENDABLE); use rgba16f".into(),
            ));
        }
        let key = (idx(format), spec_key(u));
        let mut map = self.raster.lock().unwrap_or_else(|p| p.into_inner());
        let p = map.entry(key).or_insert_with(|| {
            let constants = spec_constants(&key.1);
            build_raster(
                &ctx.device,
                &self.raster_module,
                &self.raster_layout,
                format,
                &constants[..5],
            )
        });
        Ok(p.clone())
    }
}

/// A compute pipeline's overrides: the key's (None: the generic pipeline,
/// which reads the frame block), the table read, the workgroup shape and
/// any further ones.
fn compute_constants(
    key: Option<&SpecKey>,
    table: TableRead,
    wg: [u32; 2],
    extra: &[(&'static str, f64)],
) -> Vec<(&'static str, f64)> {
    let mut c = key.map_or_else(Vec::new, |k| spec_constants(k).to_vec());
    c.extend([
        (
            "TABLE_IN_BUFFER",
            f64::from(u8::from(table == TableRead::Buffer)),
        ),
        ("WG_X", f64::from(wg[0])),
        ("WG_Y", f64::from(wg[1])),
    ]);
    c.extend(extra.iter().copied());
    c
}

fn build_compute(
    dev: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    constants: &[(&str, f64)],
) -> wgpu::ComputePipeline {
    dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("slice compute"),
        layout: Some(layout),
        module,
        entry_point: Some("cs_main"),
        compilation_options: wgpu::PipelineCompilationOptions {
            constants,
            // The march uses no workgroup memory.
            zero_initialize_workgroup_memory: false,
        },
        cache: None,
    })
}

fn tex_entry(
    binding: u32,
    dim: wgpu::TextureViewDimension,
    filterable: bool,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension: dim,
            multisampled: false,
        },
        count: None,
    }
}

/// Group 0 of both paths.
fn frame_layout(dev: &wgpu::Device) -> wgpu::BindGroupLayout {
    let storage = |binding| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    };
    dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("volume frame"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX
                    | wgpu::ShaderStages::FRAGMENT
                    | wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(
                        std::mem::size_of::<FrameUniforms>() as u64
                    ),
                },
                count: None,
            },
            tex_entry(1, wgpu::TextureViewDimension::D3, true),
            wgpu::BindGroupLayoutEntry {
                binding: 2,
                visibility: wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Uint,
                    view_dimension: wgpu::TextureViewDimension::D1,
                    multisampled: false,
                },
                ..tex_entry(3, wgpu::TextureViewDimension::D1, false)
            },
            tex_entry(4, wgpu::TextureViewDimension::D2, false),
            storage(5),
        ],
    })
}

/// Group 1 of the compute path: the output image, the brick flags and the
/// bricks' value bounds (MIP and MinIP).
fn output_layout(dev: &wgpu::Device, f: TargetFormat) -> wgpu::BindGroupLayout {
    dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("compute output"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::StorageTexture {
                    access: wgpu::StorageTextureAccess::WriteOnly,
                    format: f.wgpu(),
                    view_dimension: wgpu::TextureViewDimension::D2,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage { read_only: true },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 2,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D3,
                    multisampled: false,
                },
                count: None,
            },
        ],
    })
}

/// The raster pipeline for target format `f`, with `constants` for the
/// fragment stage's overrides (see CHANNEL_MODE in volume_common.wgsl).
fn build_raster(
    dev: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    f: TargetFormat,
    constants: &[(&str, f64)],
) -> wgpu::RenderPipeline {
    let blend = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
        operation: wgpu::BlendOperation::Add,
    };
    let attrs = [wgpu::VertexAttribute {
        format: wgpu::VertexFormat::Float32x3,
        offset: 0,
        shader_location: 0,
    }];
    dev.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("slice raster"),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: 12,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &attrs,
            })],
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some("fs_main"),
            compilation_options: wgpu::PipelineCompilationOptions {
                constants,
                zero_initialize_workgroup_memory: true,
            },
            targets: &[Some(wgpu::ColorTargetState {
                format: f.wgpu(),
                blend: Some(wgpu::BlendState {
                    color: blend,
                    alpha: blend,
                }),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}
