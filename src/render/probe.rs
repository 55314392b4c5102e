//! The trilinear texel-rate probe: how many filtered 3D-texture samples per
//! second this device delivers at best. `volscope perf` divides the
//! renderer's useful samples per second by this number, so a row reads as
//! "this fraction of what the texture units can do" rather than a bare time.
//!
//! The probe marches axis-aligned rays with coherent neighbours through the
//! same texture and sampler kind the renderer uses (level 0, linear filter,
//! clamp), with no blending, no transfer function and nothing written but one
//! sum per ray: an upper bound for any ray marcher on that texture.

use super::timing::GpuTimer;
use super::{GpuContext, RenderError, VolumeTexture};
use std::time::Instant;

/// How long the probe keeps the GPU busy before it times anything.
pub const WARM_UP: std::time::Duration = std::time::Duration::from_millis(400);

/// The probe's WGSL source.
pub const PROBE_WGSL: &str = include_str!("../../shaders/texel_probe.wgsl");

/// What one probe measured.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct ProbeResult {
    /// Rays (one per invocation).
    pub rays: u64,
    /// Trilinear samples per ray.
    pub steps: u32,
    /// Fastest timed dispatch in ms.
    pub ms: f64,
    /// Filtered samples per second.
    pub samples_per_s: f64,
    /// True when the time came from GPU timestamps, false for wall clock.
    pub timestamp: bool,
    /// The first ray's sum, read back so a test can check that the probe
    /// really sampled the texture.
    pub first_sum: f32,
}

/// Run the probe on `volume` with `width`×`height` rays of `steps` samples:
/// dispatches back to back for at least [`WARM_UP`] first, then `frames`
/// timed ones, of which the fastest is reported. On an H200 the probe
/// read 86 G samples/s in some runs and 489 G in others (runs 7, 9 and
/// 10) while the renderer's own rows did not change; the likely cause is a
/// single 6 ms warm-up leaving the clocks where an idle GPU keeps them. As
/// an upper bound, the probe takes its best time, not its median.
pub fn texel_rate(
    ctx: &GpuContext,
    volume: &VolumeTexture,
    width: u32,
    height: u32,
    steps: u32,
    frames: u32,
) -> Result<ProbeResult, RenderError> {
    if width == 0 || height == 0 || steps == 0 {
        return Err(RenderError::Invalid(
            "the texel probe needs at least one ray and one step".into(),
        ));
    }
    let probe = Probe::new(ctx, volume, width, height, steps)?;
    let warm = Instant::now();
    let mut warmed = 0;
    while warmed < 3 || warm.elapsed() < WARM_UP {
        probe.dispatch(ctx, false)?;
        warmed += 1;
        if warmed >= 10_000 {
            break;
        }
    }
    let mut times = Vec::with_capacity(frames.max(1) as usize);
    let mut all_timestamps = true;
    for _ in 0..frames.max(1) {
        let (ms, kind) = probe.dispatch(ctx, true)?;
        all_timestamps &= kind == "timestamp";
        times.push(ms);
    }
    times.sort_by(f64::total_cmp);
    let ms = times[0];
    let first_sum = probe.first_sum(ctx)?;
    let rays = u64::from(width) * u64::from(height);
    Ok(ProbeResult {
        rays,
        steps,
        ms,
        samples_per_s: rays as f64 * f64::from(steps) / (ms * 1e-3).max(1e-12),
        timestamp: all_timestamps,
        first_sum,
    })
}

/// The probe's pipeline and buffers for one volume and ray count.
struct Probe {
    pipeline: wgpu::ComputePipeline,
    bind_group: wgpu::BindGroup,
    /// One sum per ray.
    sums: wgpu::Buffer,
    /// The first ray's sum, mapped for reading.
    read: wgpu::Buffer,
    timer: Option<GpuTimer>,
    width: u32,
    height: u32,
}

impl Probe {
    /// Build the pipeline and buffers for `width`×`height` rays of `steps`
    /// samples through `volume`.
    fn new(
        ctx: &GpuContext,
        volume: &VolumeTexture,
        width: u32,
        height: u32,
        steps: u32,
    ) -> Result<Self, RenderError> {
        let dev = &ctx.device;
        let (pipeline, bind_group, sums, read) = ctx.scoped("building the texel probe", || {
            let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("texel probe"),
                source: wgpu::ShaderSource::Wgsl(PROBE_WGSL.into()),
            });
            let pipeline = dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("texel probe"),
                layout: None,
                module: &module,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                cache: None,
            });
            let sums = dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("texel probe sums"),
                size: u64::from(width) * u64::from(height) * 4,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let read = dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("texel probe readback"),
                size: 4,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            });
            let params: [u32; 4] = [width, height, steps, 0];
            let bind_group = bind_group(ctx, &pipeline, volume, &sums, params);
            (pipeline, bind_group, sums, read)
        })?;
        Ok(Self {
            pipeline,
            bind_group,
            sums,
            read,
            timer: GpuTimer::new(ctx),
            width,
            height,
        })
    }

    /// One dispatch of every ray, waited for: its time and how it was
    /// taken ([`super::timing::pick_ms`]), from timestamps only when
    /// `timed`.
    fn dispatch(&self, ctx: &GpuContext, timed: bool) -> Result<(f64, &'static str), RenderError> {
        let timer = self.timer.as_ref().filter(|_| timed);
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("texel probe"),
            });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("texel probe"),
                timestamp_writes: timer.map(|t| wgpu::ComputePassTimestampWrites {
                    query_set: &t.query_set,
                    beginning_of_pass_write_index: Some(0),
                    end_of_pass_write_index: Some(1),
                }),
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.dispatch_workgroups(self.width.div_ceil(8), self.height.div_ceil(8), 1);
        }
        if let Some(t) = timer {
            t.resolve(&mut enc);
        }
        super::timing::submit_timed(ctx, enc, timer)
    }

    /// The first ray's sum, read back.
    fn first_sum(&self, ctx: &GpuContext) -> Result<f32, RenderError> {
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("texel probe readback"),
            });
        enc.copy_buffer_to_buffer(&self.sums, 0, &self.read, 0, 4);
        ctx.queue.submit([enc.finish()]);
        let slice = self.read.slice(..);
        super::readback::map_read(ctx, &slice)?;
        let first_sum = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            bytemuck::pod_read_unaligned::<f32>(&view[..4])
        };
        self.read.unmap();
        Ok(first_sum)
    }
}

/// The probe's bind group: `volume` with a linear sampler, the sums and
/// the parameters (width, height, steps).
fn bind_group(
    ctx: &GpuContext,
    pipeline: &wgpu::ComputePipeline,
    volume: &VolumeTexture,
    sums: &wgpu::Buffer,
    params: [u32; 4],
) -> wgpu::BindGroup {
    let dev = &ctx.device;
    let sampler = dev.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("texel probe"),
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    });
    let uniform = dev.create_buffer(&wgpu::BufferDescriptor {
        label: Some("texel probe params"),
        size: 16,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    ctx.queue
        .write_buffer(&uniform, 0, bytemuck::cast_slice(&params));
    dev.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("texel probe"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&volume.view),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::Sampler(&sampler),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: sums.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: uniform.as_entire_binding(),
            },
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::{ContextOptions, UploadOptions};
    use crate::volume::{Dims, Samples, Volume};

    /// The probe must really sample: a constant 0.5 texture gives every ray
    /// the sum steps × 0.5 (checked by reading the sums back), and the rate
    /// is a positive finite number.
    #[test]
    fn probe_samples_and_reports_a_rate() {
        let ctx = match GpuContext::new(&ContextOptions {
            adapter: None,
            prefer_cpu: true,
        }) {
            Ok(c) => c,
            Err(e) => {
                panic!("no GPU adapter for the probe test (install mesa-vulkan-drivers): {e}")
            }
        };
        let v = Volume::new(Dims::new(8, 8, 8), 1, Samples::U8(vec![128; 512].into())).unwrap();
        let vt = VolumeTexture::new(
            &ctx,
            &v,
            UploadOptions {
                mips: false,
                premultiply: false,
                use_bc: false,
            },
        )
        .unwrap();
        let r = texel_rate(&ctx, &vt, 16, 16, 32, 2).unwrap();
        assert_eq!(r.rays, 256);
        assert!(
            r.samples_per_s.is_finite() && r.samples_per_s > 0.0,
            "{r:?}"
        );
        // 32 samples of 128/255 each; unorm filtering is exact to ~1e-6.
        let want = 32.0 * 128.0 / 255.0;
        assert!(
            (r.first_sum - want).abs() < 1e-3,
            "sum {} want {want}",
            r.first_sum
        );
        assert!(texel_rate(&ctx, &vt, 0, 16, 32, 1).is_err());
    }
}
