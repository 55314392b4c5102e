//! Raster blending into a target too narrow for the slice count.
//!
//! The raster path composites by fixed-function blending, so every slab is
//! rounded to the target's precision as it lands. An 8-bit target drops any
//! slab worth under half a step, and lavapipe's half-float blend rounds
//! toward zero, so the error grows with every slab. The compute path
//! composites in f32 registers and rounds once, so it has no such limit.
//!
//! [`blend_capacity`] is the most slices a format is trusted to blend
//! within one 8-bit step (numbers below). Past it the renderer *promotes*:
//! it blends into an Rgba32Float scratch target (where the device can blend
//! f32, FLOAT32_BLENDABLE) and copies that into the caller's target once,
//! so the caller's format costs a single rounding. Where f32 blending is
//! missing it blends in the target as before and says how far off that may
//! be ([`FrameInfo::note`](super::renderer::FrameInfo)).

use super::{GpuContext, RenderError, TargetFormat};

/// The most slices a raster frame blends straight into a target of `f`
/// while staying within one 8-bit step of the exact composite.
///
/// Measured by `thin_slices_per_target` (tests/accuracy_render.rs) on
/// lavapipe, blending in the target (promotion off), on a face-on slab of
/// optical depth 1 cut into N slabs: RGBA16F is 0.45 LSB off at N = 16,
/// 0.89 at 32 and first exceeds 1 LSB at N = 64 (1.57; 43 at 2048); RGBA8
/// is 0.64 LSB off at 4 and first exceeds 1 LSB at N = 8 (1.07; 161 at
/// 1024, where every slab rounds away). The capacities are half the first
/// failing count.
pub fn blend_capacity(f: TargetFormat) -> u32 {
    match f {
        TargetFormat::Rgba8 => 4,
        TargetFormat::Rgba16f => 32,
        TargetFormat::Rgba32f => u32::MAX,
    }
}

/// The copy of the f32 scratch target into the target.
pub const RESOLVE_WGSL: &str = include_str!("../../shaders/resolve.wgsl");

/// The copy from the f32 scratch target into a narrower one.
#[derive(Debug)]
pub struct Resolve {
    layout: wgpu::BindGroupLayout,
    pipelines: Vec<(TargetFormat, wgpu::RenderPipeline)>,
}

impl Resolve {
    /// Build the copy pipelines (one per narrow format).
    pub fn new(ctx: &GpuContext) -> Result<Self, RenderError> {
        let dev = &ctx.device;
        ctx.scoped("building the target copy pipelines", || {
            let layout = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("resolve"),
                entries: &[wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                }],
            });
            let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("resolve"),
                source: wgpu::ShaderSource::Wgsl(RESOLVE_WGSL.into()),
            });
            let pl = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("resolve"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            let pipelines = [TargetFormat::Rgba8, TargetFormat::Rgba16f]
                .into_iter()
                .map(|f| {
                    let p = dev.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                        label: Some("resolve"),
                        layout: Some(&pl),
                        vertex: wgpu::VertexState {
                            module: &module,
                            entry_point: Some("vs_main"),
                            compilation_options: Default::default(),
                            buffers: &[],
                        },
                        primitive: wgpu::PrimitiveState::default(),
                        depth_stencil: None,
                        multisample: wgpu::MultisampleState::default(),
                        fragment: Some(wgpu::FragmentState {
                            module: &module,
                            entry_point: Some("fs_main"),
                            compilation_options: Default::default(),
                            targets: &[Some(wgpu::ColorTargetState {
                                format: f.wgpu(),
                                blend: None,
                                write_mask: wgpu::ColorWrites::ALL,
                            })],
                        }),
                        multiview_mask: None,
                        cache: None,
                    });
                    (f, p)
                })
                .collect();
            Self { layout, pipelines }
        })
    }

    /// Record the copy of `src` (Rgba32Float) into `dst` (of `format`).
    pub fn record(
        &self,
        dev: &wgpu::Device,
        enc: &mut wgpu::CommandEncoder,
        src: &wgpu::TextureView,
        dst: &wgpu::TextureView,
        format: TargetFormat,
    ) {
        let Some((_, pipe)) = self.pipelines.iter().find(|(f, _)| *f == format) else {
            return;
        };
        let bg = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("resolve"),
            layout: &self.layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(src),
            }],
        });
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("resolve"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: dst,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(pipe);
        pass.set_bind_group(0, &bg, &[]);
        pass.draw(0..3, 0..1);
    }
}

/// What a raster frame into `format` with `slices` planes should do.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Blend {
    /// Blend in the target: it holds the slices.
    InTarget,
    /// Blend in an f32 scratch target, then copy (with the reason).
    Promote(String),
    /// Blend in the target although it cannot hold the slices (the reason).
    Overflow(String),
}

/// Decide how to blend `slices` raster slabs into a `format` target.
pub fn plan_blend(format: TargetFormat, slices: u32, f32_blendable: bool) -> Blend {
    let cap = blend_capacity(format);
    if slices <= cap {
        return Blend::InTarget;
    }
    let name = match format {
        TargetFormat::Rgba8 => "RGBA8",
        TargetFormat::Rgba16f => "RGBA16F",
        TargetFormat::Rgba32f => "RGBA32F",
    };
    if f32_blendable {
        Blend::Promote(format!(
            "{name} blending holds at most {cap} slices within 1/255; \
             {slices} slices were composited in RGBA32F and converted once"
        ))
    } else {
        Blend::Overflow(format!(
            "{name} blending holds at most {cap} slices within 1/255 and this device \
             cannot blend RGBA32F: {slices} slices may be off by more than 1/255 \
             (the compute path composites in f32)"
        ))
    }
}
