//! Orthogonal planes: one axial (z), coronal (y) or sagittal (x) slice of
//! the volume, shown through the transfer function's colour or a
//! window/level grey ramp, letterboxed to the target at its physical aspect.
//!
//! Orientation: a z slice shows +x to the right and +y up; an x slice +y
//! right and +z up; a y slice +x right and +z up.

use super::uniforms::tex_transform;
use super::{
    Address, ChannelMode, Filter, GpuContext, RenderError, Target, TargetFormat, TfTextures,
    VolumeTexture,
};
use bytemuck::{Pod, Zeroable};
use serde::{Deserialize, Serialize};
use wgpu::util::DeviceExt;

/// Plane shader source.
pub const PLANE_WGSL: &str = include_str!("../../shaders/plane.wgsl");

/// Which slice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlaneView {
    /// Axis normal to the plane: 0 = x (sagittal), 1 = y (coronal), 2 = z (axial).
    pub axis: usize,
    /// Voxel index along that axis.
    pub index: u32,
}

impl PlaneView {
    /// Parse `x=INDEX`, `y=INDEX` or `z=INDEX`.
    pub fn parse(s: &str) -> Option<Self> {
        let (a, i) = s.split_once('=')?;
        let axis = match a.trim().to_ascii_lowercase().as_str() {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => return None,
        };
        Some(Self {
            axis,
            index: i.trim().parse().ok()?,
        })
    }
}

/// How a plane is shown.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlaneSettings {
    /// Nearest or (bi)linear; quadrilinear is treated as linear.
    pub filter: Filter,
    /// Address modes (used with `tile`).
    pub address: [Address; 3],
    /// Show texture space over [−N, N].
    pub tile: u32,
    /// Channel interpretation.
    pub channel: ChannelMode,
    /// Window/level as (lo, hi) of a grey ramp, instead of the transfer function.
    pub window: Option<[f32; 2]>,
    /// The channels' colours and windows of [`ChannelMode::Mix`].
    pub mix: super::ChannelMix,
}

/// Keep in sync with `struct Plane` in shaders/plane.wgsl (240 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct PlaneUniforms {
    origin: [f32; 4],
    axis_u: [f32; 4],
    axis_v: [f32; 4],
    tex_scale: [f32; 4],
    tex_offset: [f32; 4],
    rect: [f32; 4],
    tf: [f32; 4],
    window: [f32; 4],
    modes: [u32; 4],
    mix_colour: [[f32; 4]; 4],
    mix_lo: [f32; 4],
    mix_inv: [f32; 4],
}

const _: () = assert!(std::mem::size_of::<PlaneUniforms>() == 240);

/// Long-lived plane pipelines.
#[derive(Debug)]
pub struct PlaneRenderer {
    layout: wgpu::BindGroupLayout,
    pipelines: Vec<(TargetFormat, wgpu::RenderPipeline)>,
}

impl PlaneRenderer {
    /// Build the pipelines.
    pub fn new(ctx: &GpuContext) -> Result<Self, RenderError> {
        let dev = &ctx.device;
        ctx.scoped("building the plane pipelines", || {
            let frag = wgpu::ShaderStages::FRAGMENT;
            let layout = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("plane"),
                entries: &[
                    wgpu::BindGroupLayoutEntry {
                        binding: 0,
                        visibility: frag,
                        ty: wgpu::BindingType::Buffer {
                            ty: wgpu::BufferBindingType::Uniform,
                            has_dynamic_offset: false,
                            min_binding_size: None,
                        },
                        count: None,
                    },
                    wgpu::BindGroupLayoutEntry {
                        binding: 1,
                        visibility: frag,
                        ty: wgpu::BindingType::Texture {
                            sample_type: wgpu::TextureSampleType::Float { filterable: true },
                            view_dimension: wgpu::TextureViewDimension::D3,
                            multisampled: false,
                        },
                        count: None,
                    },
                    wgpu::BindGroupLayoutEntry {
                        binding: 2,
                        visibility: frag,
                        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                        count: None,
                    },
                    wgpu::BindGroupLayoutEntry {
                        binding: 3,
                        visibility: frag,
                        ty: wgpu::BindingType::Texture {
                            sample_type: wgpu::TextureSampleType::Float { filterable: false },
                            view_dimension: wgpu::TextureViewDimension::D1,
                            multisampled: false,
                        },
                        count: None,
                    },
                ],
            });
            let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("plane.wgsl"),
                source: wgpu::ShaderSource::Wgsl(PLANE_WGSL.into()),
            });
            let pl = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("plane"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            let pipelines = TargetFormat::ALL
                .iter()
                .map(|f| {
                    let p = dev.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                        label: Some("plane"),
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
                    (*f, p)
                })
                .collect();
            Self { layout, pipelines }
        })
    }

    /// Draw one plane into `target`.
    pub fn render(
        &self,
        ctx: &GpuContext,
        volume: &VolumeTexture,
        tables: &TfTextures,
        plane: PlaneView,
        s: &PlaneSettings,
        target: &Target,
    ) -> Result<(), RenderError> {
        let sd = volume.source_dims.to_array();
        if plane.axis > 2 || plane.index >= sd[plane.axis] {
            return Err(RenderError::Invalid(format!(
                "plane {}={}: the volume has {} slices along {} (0 to {})",
                ["x", "y", "z"][plane.axis.min(2)],
                plane.index,
                sd[plane.axis.min(2)],
                ["x", "y", "z"][plane.axis.min(2)],
                sd[plane.axis.min(2)].saturating_sub(1)
            )));
        }
        let u = PlaneUniforms::new(volume, tables, plane, s, target);
        let pipe = self
            .pipelines
            .iter()
            .find(|(f, _)| *f == target.format)
            .map(|(_, p)| p)
            .ok_or_else(|| RenderError::Unsupported("no plane pipeline for this target".into()))?;
        let dev = &ctx.device;
        ctx.scoped("drawing the plane", || {
            let bg = self.bind_group(dev, volume, tables, s, &u);
            let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("plane"),
            });
            {
                let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("plane"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &target.view,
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
            ctx.queue.submit([enc.finish()]);
        })
    }

    /// The bind group of one draw: the uniforms `u`, the volume with a
    /// sampler filtering and addressing as `s` says, and the table.
    fn bind_group(
        &self,
        dev: &wgpu::Device,
        volume: &VolumeTexture,
        tables: &TfTextures,
        s: &PlaneSettings,
        u: &PlaneUniforms,
    ) -> wgpu::BindGroup {
        let ubuf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("plane"),
            contents: bytemuck::bytes_of(u),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let f = if s.filter == Filter::Nearest {
            wgpu::FilterMode::Nearest
        } else {
            wgpu::FilterMode::Linear
        };
        let smp = dev.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("plane"),
            address_mode_u: super::address_mode(s.address[0]),
            address_mode_v: super::address_mode(s.address[1]),
            address_mode_w: super::address_mode(s.address[2]),
            mag_filter: f,
            min_filter: f,
            ..Default::default()
        });
        dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("plane"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: ubuf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&volume.view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&smp),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(&tables.table_view),
                },
            ],
        })
    }
}

impl PlaneUniforms {
    /// The uniforms of `plane` (an index within the volume) drawn into
    /// `target` as `s` says.
    fn new(
        volume: &VolumeTexture,
        tables: &TfTextures,
        plane: PlaneView,
        s: &PlaneSettings,
        target: &Target,
    ) -> Self {
        let sd = volume.source_dims.to_array();
        let r = (plane.index as f32 + 0.5) / sd[plane.axis] as f32;
        let (ua, va) = match plane.axis {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        let mut origin = [0.0f32; 4];
        origin[plane.axis] = r;
        let mut axis_u = [0.0f32; 4];
        axis_u[ua] = 1.0;
        let mut axis_v = [0.0f32; 4];
        axis_v[va] = 1.0;
        let h = volume.half_extent;
        // Tiling repeats the slice within its plane; the index still picks
        // the slice, so the normal axis is left alone.
        let (scale, offset) = tex_transform(s.tile);
        let mut tex_scale = [scale as f32; 4];
        let mut tex_offset = [offset as f32; 4];
        tex_scale[plane.axis] = 1.0;
        tex_offset[plane.axis] = 0.0;
        let mut flags = volume.premultiplied as u32;
        for (a, m) in s.address.iter().enumerate() {
            if *m == Address::MirrorOnce && a != plane.axis {
                flags |= 2 << a;
            }
        }
        let (mix_colour, mix_lo, mix_inv) = s.mix.uniform_rows();
        Self {
            origin,
            axis_u,
            axis_v,
            tex_scale,
            tex_offset,
            rect: letterbox(h[ua] / h[va], target.width as f64, target.height as f64),
            tf: [
                tables.tf.domain[0],
                tables.tf.domain[1],
                tables.table_size as f32,
                0.0,
            ],
            window: match s.window {
                Some([lo, hi]) => [lo, hi, 1.0, 0.0],
                None => [0.0, 1.0, 0.0, 0.0],
            },
            modes: [
                s.channel.code(),
                flags,
                volume.channels as u32,
                volume.source_channels as u32,
            ],
            mix_colour,
            mix_lo,
            mix_inv,
        }
    }
}

/// The rectangle (x, y, width, height) of a plane of `aspect` centred in a
/// `w`×`hh` target, as large as fits.
fn letterbox(aspect: f64, w: f64, hh: f64) -> [f32; 4] {
    let (rw, rh) = if w / hh > aspect {
        (hh * aspect, hh)
    } else {
        (w, w / aspect)
    };
    [
        ((w - rw) * 0.5) as f32,
        ((hh - rh) * 0.5) as f32,
        rw as f32,
        rh as f32,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_names() {
        assert_eq!(
            PlaneView::parse("z=12"),
            Some(PlaneView { axis: 2, index: 12 })
        );
        assert_eq!(PlaneView::parse("X = 3").map(|p| p.axis), Some(0));
        assert_eq!(PlaneView::parse("w=3"), None);
        assert_eq!(PlaneView::parse("z=-1"), None);
    }
}
