//! GPU pass timing with timestamp queries (TIMESTAMP_QUERY), for `--frames`
//! benchmarks. Without the feature, callers time frames by wall clock.

use super::{GpuContext, RenderError};

/// Two timestamps around one pass, resolved and read back.
#[derive(Debug)]
pub struct GpuTimer {
    /// The query set (2 timestamps).
    pub query_set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
    period_ns: f64,
}

impl GpuTimer {
    /// A timer, or None when the device has no timestamp queries.
    pub fn new(ctx: &GpuContext) -> Option<Self> {
        if !ctx.caps.timestamp {
            return None;
        }
        let query_set = ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("frame timer"),
            ty: wgpu::QueryType::Timestamp,
            count: 2,
        });
        let mk = |usage| {
            ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamps"),
                size: 16,
                usage,
                mapped_at_creation: false,
            })
        };
        Some(Self {
            query_set,
            resolve: mk(wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC),
            read: mk(wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ),
            period_ns: ctx.queue.get_timestamp_period() as f64,
        })
    }

    /// Resolve the two timestamps into the readback buffer (after the pass).
    pub fn resolve(&self, enc: &mut wgpu::CommandEncoder) {
        enc.resolve_query_set(&self.query_set, 0..2, &self.resolve, 0);
        enc.copy_buffer_to_buffer(&self.resolve, 0, &self.read, 0, 16);
    }

    /// Milliseconds between the two timestamps of the last submitted frame.
    pub fn read_ms(&self, ctx: &GpuContext) -> Result<f64, RenderError> {
        let slice = self.read.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        ctx.wait()?;
        let ms = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            let t: &[u64] = bytemuck::cast_slice(&view);
            t[1].saturating_sub(t[0]) as f64 * self.period_ns * 1e-6
        };
        self.read.unmap();
        Ok(ms)
    }
}
