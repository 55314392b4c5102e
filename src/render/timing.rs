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
        super::readback::map_read(ctx, &slice)?;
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

/// Submits `enc` and waits for it: the time of its pass, from `timer`'s
/// timestamps where there is one, as [`pick_ms`] decides.
pub fn submit_timed(
    ctx: &GpuContext,
    enc: wgpu::CommandEncoder,
    timer: Option<&GpuTimer>,
) -> Result<(f64, &'static str), RenderError> {
    let t0 = std::time::Instant::now();
    ctx.queue.submit([enc.finish()]);
    ctx.wait()?;
    let wall = t0.elapsed().as_secs_f64() * 1e3;
    let ts = match timer {
        Some(t) => Some(t.read_ms(ctx)?),
        None => None,
    };
    Ok(pick_ms(ts, wall, is_software(ctx)))
}

/// The most the wall clock adds to a frame for submitting it and waiting
/// for it (seen: about 0.5 ms on an H100, less on lavapipe).
pub const WALL_OVERHEAD_MS: f64 = 1.0;

/// The frame time to report from a timestamp reading and the wall clock of
/// the same frame (submit to finished), and which one it is. `software`:
/// the device is a CPU one (lavapipe).
///
/// Timestamps are right on real GPUs, where the wall clock adds submit and
/// poll overhead and whatever the CPU did for the frame: on an H100 the
/// 1024³ frames with empty-space skipping took 1.1 ms by the timestamps
/// and 3.4 ms by the wall clock, which reported them 3× too slow
/// (`bench/results/h100-run14`). lavapipe writes compute-pass timestamps
/// before the work has run (seen: 0.08 ms timestamps for 4 ms frames), so
/// there a timestamp far below a wall time that is itself well above the
/// overhead is not believed. "Far below" means under half the wall time
/// and more than [`WALL_OVERHEAD_MS`] short of it.
pub fn pick_ms(timestamp: Option<f64>, wall_ms: f64, software: bool) -> (f64, &'static str) {
    match timestamp {
        Some(t)
            if t.is_finite()
                && t > 0.0
                && (!software || t >= 0.5 * wall_ms || wall_ms - t <= WALL_OVERHEAD_MS) =>
        {
            (t, "timestamp")
        }
        _ => (wall_ms, "wall"),
    }
}

/// True on a CPU device, whose timestamps [`pick_ms`] checks.
pub fn is_software(ctx: &GpuContext) -> bool {
    ctx.info.device_type == wgpu::DeviceType::Cpu
}

#[cfg(test)]
mod tests {
    use super::pick_ms;

    #[test]
    fn implausible_timestamps_fall_back_to_the_wall_clock() {
        let sw = true;
        assert_eq!(pick_ms(Some(3.0), 3.4, sw), (3.0, "timestamp"));
        assert_eq!(pick_ms(Some(0.08), 4.0, sw), (4.0, "wall"));
        assert_eq!(pick_ms(None, 4.0, sw), (4.0, "wall"));
        // Tiny frames: the wall clock is mostly overhead, trust the GPU.
        assert_eq!(pick_ms(Some(0.05), 0.4, sw), (0.05, "timestamp"));
        // A fast GPU frame beside the fixed submit-and-wait overhead.
        assert_eq!(pick_ms(Some(0.5), 1.1, sw), (0.5, "timestamp"));
        assert_eq!(pick_ms(Some(0.3), 1.5, sw), (1.5, "wall"));
        assert_eq!(pick_ms(Some(f64::NAN), 2.0, sw), (2.0, "wall"));
        // A real GPU's timestamps stand, however much the CPU added.
        assert_eq!(pick_ms(Some(1.1), 3.4, false), (1.1, "timestamp"));
        assert_eq!(pick_ms(Some(f64::NAN), 2.0, false), (2.0, "wall"));
        assert_eq!(pick_ms(None, 2.0, false), (2.0, "wall"));
    }
}
