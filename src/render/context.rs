//! Headless device setup: pick an adapter, detect the optional features the
//! renderer can use, and open a device with the adapter's own limits.
//!
//! Fallbacks when a feature is missing (each path is chosen in `upload` or
//! `renderer` from [`Caps`], never assumed):
//! - TEXTURE_COMPRESSION_BC + _SLICED_3D missing: BC volumes are drawn from
//!   the CPU-decoded samples the loader keeps in `Volume::levels`.
//! - FLOAT32_FILTERABLE missing: f32 and non-normalized integer volumes are
//!   uploaded as R16Float (11-bit mantissa; integers exact to ±2048).
//! - FLOAT32_BLENDABLE missing: an Rgba32f target request falls back to
//!   Rgba16f for the raster path (compute writes storage, no blending).
//! - TEXTURE_FORMAT_16BIT_NORM missing: u16/i16 unorm/snorm volumes become
//!   R32Float (or R16Float) of the normalized value.
//! - TIMESTAMP_QUERY missing: timings are wall-clock.

use super::RenderError;
use std::sync::{Arc, Mutex};

/// Why the device was lost, once it has been (shared with wgpu's
/// device-lost callback, which runs when the device is polled).
pub type LostFlag = Arc<Mutex<Option<String>>>;

/// Install a device-lost callback on `device` that fills the returned flag
/// with wgpu's reason and message.
pub fn watch_device_loss(device: &wgpu::Device) -> LostFlag {
    let flag: LostFlag = Arc::default();
    let f = flag.clone();
    device.set_device_lost_callback(move |reason, message| {
        let why = match reason {
            wgpu::DeviceLostReason::Destroyed => "the device was destroyed".to_string(),
            _ => format!("{reason:?}"),
        };
        let text = if message.is_empty() {
            why
        } else {
            format!("{why}: {message}")
        };
        log::error!("GPU device lost: {text}");
        if let Ok(mut g) = f.lock() {
            g.get_or_insert(text);
        }
    });
    flag
}

/// Optional features found on the device.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Caps {
    /// BC1-7 textures (2D).
    pub bc: bool,
    /// BC textures may be 3D.
    pub bc_3d: bool,
    /// R32Float/Rgba32Float can be sampled with filtering.
    pub f32_filterable: bool,
    /// Rgba32Float targets can be blended.
    pub f32_blendable: bool,
    /// R16Unorm/R16Snorm formats exist.
    pub norm16: bool,
    /// GPU timestamps around passes.
    pub timestamp: bool,
}

impl Caps {
    fn from_features(f: wgpu::Features) -> Self {
        Self {
            bc: f.contains(wgpu::Features::TEXTURE_COMPRESSION_BC),
            bc_3d: f.contains(
                wgpu::Features::TEXTURE_COMPRESSION_BC
                    | wgpu::Features::TEXTURE_COMPRESSION_BC_SLICED_3D,
            ),
            f32_filterable: f.contains(wgpu::Features::FLOAT32_FILTERABLE),
            f32_blendable: f.contains(wgpu::Features::FLOAT32_BLENDABLE),
            norm16: f.contains(wgpu::Features::TEXTURE_FORMAT_16BIT_NORM),
            timestamp: f.contains(wgpu::Features::TIMESTAMP_QUERY),
        }
    }

    /// The features the renderer asks for when the adapter has them.
    pub fn wanted() -> wgpu::Features {
        wgpu::Features::TEXTURE_COMPRESSION_BC
            | wgpu::Features::TEXTURE_COMPRESSION_BC_SLICED_3D
            | wgpu::Features::FLOAT32_FILTERABLE
            | wgpu::Features::FLOAT32_BLENDABLE
            | wgpu::Features::TEXTURE_FORMAT_16BIT_NORM
            | wgpu::Features::TIMESTAMP_QUERY
    }

    /// Pretend some features are missing (to exercise fallbacks in tests).
    pub fn without(mut self, f: wgpu::Features) -> Self {
        use wgpu::Features as F;
        let has = |x: F| f.contains(x);
        if has(F::TEXTURE_COMPRESSION_BC) {
            self.bc = false;
            self.bc_3d = false;
        }
        if has(F::TEXTURE_COMPRESSION_BC_SLICED_3D) {
            self.bc_3d = false;
        }
        self.f32_filterable &= !has(F::FLOAT32_FILTERABLE);
        self.f32_blendable &= !has(F::FLOAT32_BLENDABLE);
        self.norm16 &= !has(F::TEXTURE_FORMAT_16BIT_NORM);
        self.timestamp &= !has(F::TIMESTAMP_QUERY);
        self
    }
}

/// How to pick the adapter.
#[derive(Debug, Clone, Default)]
pub struct ContextOptions {
    /// Only adapters whose name contains this (case-insensitive). Falls back
    /// to the environment variable `VOLSCOPE_ADAPTER` when None.
    pub adapter: Option<String>,
    /// Prefer a CPU adapter (lavapipe): tests do, so results are the same
    /// on every machine.
    pub prefer_cpu: bool,
}

/// An open device and what it can do.
#[derive(Debug, Clone)]
pub struct GpuContext {
    /// The wgpu instance.
    pub instance: wgpu::Instance,
    /// The adapter chosen.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// Optional features enabled.
    pub caps: Caps,
    /// The device limits (the adapter's own).
    pub limits: wgpu::Limits,
    /// Adapter name, type and backend, for reports.
    pub info: wgpu::AdapterInfo,
    /// Set when the device is lost (see [`watch_device_loss`]).
    pub lost: LostFlag,
    /// The GPU budget a volume may take before it streams, and the brick
    /// size it streams in ([`super::paging`]).
    pub stream: super::paging::StreamConfig,
}

/// How long to wait for one frame before calling the GPU stuck. Generous:
/// a 1024² frame of 1024 pre-integrated slices through a 512³ volume takes
/// minutes on a 2-core software rasterizer (lavapipe), and was cut off at
/// the former 120 s.
pub const FRAME_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(900);

const NO_ADAPTER_HELP: &str = "on Debian/Ubuntu install a software Vulkan driver with \
     `apt-get install mesa-vulkan-drivers libvulkan1`, or set WGPU_BACKEND=gl to try OpenGL";

/// The adapter to open of `adapters` (found for `backends`): of those
/// whose name holds the one asked for (`opts.adapter`, else
/// `VOLSCOPE_ADAPTER`), a discrete GPU first, or the CPU with
/// `opts.prefer_cpu`; an error naming what was found when none is.
fn pick_adapter(
    adapters: Vec<wgpu::Adapter>,
    opts: &ContextOptions,
    backends: wgpu::Backends,
) -> Result<wgpu::Adapter, RenderError> {
    let wanted_name = opts
        .adapter
        .clone()
        .or_else(|| std::env::var("VOLSCOPE_ADAPTER").ok())
        .filter(|s| !s.is_empty())
        .map(|s| s.to_lowercase());
    let names: Vec<String> = adapters
        .iter()
        .map(|a| {
            let i = a.get_info();
            format!("{} ({:?}, {:?})", i.name, i.device_type, i.backend)
        })
        .collect();
    let mut candidates: Vec<wgpu::Adapter> = adapters
        .into_iter()
        .filter(|a| {
            wanted_name
                .as_ref()
                .is_none_or(|n| a.get_info().name.to_lowercase().contains(n))
        })
        .collect();
    if candidates.is_empty() {
        return Err(RenderError::NoAdapter(
            match (&wanted_name, names.is_empty()) {
                (_, true) => {
                    format!("no GPU adapter found for backends {backends:?}: {NO_ADAPTER_HELP}")
                }
                (Some(n), false) => format!(
                    "no GPU adapter's name contains '{n}'; found: {}",
                    names.join("; ")
                ),
                (None, false) => format!("no usable GPU adapter: {NO_ADAPTER_HELP}"),
            },
        ));
    }
    let rank = |t: wgpu::DeviceType| -> u8 {
        use wgpu::DeviceType as D;
        match (t, opts.prefer_cpu) {
            (D::Cpu, true) => 0,
            (D::DiscreteGpu, _) => 1,
            (D::IntegratedGpu, _) => 2,
            (D::VirtualGpu, _) => 3,
            (D::Cpu, false) => 4,
            (D::Other, _) => 5,
        }
    };
    candidates.sort_by_key(|a| rank(a.get_info().device_type));
    Ok(candidates.swap_remove(0))
}

impl GpuContext {
    /// Open a headless device. Backends: Vulkan unless `WGPU_BACKEND` says
    /// otherwise.
    pub fn new(opts: &ContextOptions) -> Result<Self, RenderError> {
        pollster::block_on(Self::new_async(opts))
    }

    async fn new_async(opts: &ContextOptions) -> Result<Self, RenderError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = wgpu::Backends::VULKAN;
        let desc = desc.with_env();
        let backends = desc.backends;
        let instance = wgpu::Instance::new(desc);
        let adapters = instance.enumerate_adapters(backends).await;
        let adapter = pick_adapter(adapters, opts, backends)?;
        let info = adapter.get_info();
        let features = adapter.features() & Caps::wanted();
        let limits = adapter.limits();
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("volscope"),
                required_features: features,
                required_limits: limits.clone(),
                experimental_features: wgpu::ExperimentalFeatures::disabled(),
                memory_hints: wgpu::MemoryHints::Performance,
                trace: wgpu::Trace::Off,
            })
            .await
            .map_err(|e| RenderError::NoDevice(format!("{} : {e}", info.name)))?;
        // Errors outside an error scope are logged, never a panic: every
        // operation that can fail runs inside `scoped`.
        device.on_uncaptured_error(Arc::new(|e: wgpu::Error| {
            log::error!("wgpu: {e}");
        }));
        let lost = watch_device_loss(&device);
        let mut limits = limits;
        if let Some(n) = max_texture_3d_override() {
            limits.max_texture_dimension_3d = limits.max_texture_dimension_3d.min(n);
        }
        Ok(Self {
            lost,
            instance,
            adapter,
            device,
            queue,
            caps: Caps::from_features(features),
            limits,
            stream: super::paging::StreamConfig::for_adapter(&info),
            info,
        })
    }

    /// Treat the device's 3D texture limit as at most `n` (at least 2), so
    /// that volumes past it are chunked or downsampled as on a smaller GPU.
    pub fn limit_texture_3d(&mut self, n: u32) {
        self.limits.max_texture_dimension_3d = self.limits.max_texture_dimension_3d.min(n.max(2));
    }

    /// Stream volumes over `bytes` of GPU memory (at least 1 KiB).
    pub fn set_gpu_budget(&mut self, bytes: u64) {
        self.stream.budget = bytes.max(1 << 10);
    }

    /// Stream in bricks of `edge`³ texels (4 to 512).
    pub fn set_brick(&mut self, edge: u32) {
        self.stream.brick = edge.clamp(4, 512);
    }

    /// One line naming the adapter, for logs and reports.
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?}, driver {})",
            self.info.name, self.info.device_type, self.info.backend, self.info.driver
        )
    }

    /// Why the device was lost, if it has been.
    pub fn lost_reason(&self) -> Option<String> {
        self.lost.lock().ok().and_then(|g| g.clone())
    }

    /// Err([`RenderError::DeviceLost`]) once the device is lost.
    pub fn check_lost(&self) -> Result<(), RenderError> {
        match self.lost_reason() {
            Some(why) => Err(RenderError::DeviceLost(why)),
            None => Ok(()),
        }
    }

    /// Let wgpu notice a loss (a destroyed device reports it only when
    /// polled) and fail with [`RenderError::DeviceLost`] before anything is
    /// created on a dead device: some wgpu helpers panic there.
    pub fn ensure_alive(&self) -> Result<(), RenderError> {
        self.check_lost()?;
        let _ = self.device.poll(wgpu::PollType::Poll);
        self.check_lost()
    }

    /// Mark the device as lost without touching it (a driver reset cannot
    /// be provoked on demand; tests of the recovery path use this).
    pub fn mark_lost(&self, why: &str) {
        if let Ok(mut g) = self.lost.lock() {
            g.get_or_insert_with(|| why.to_string());
        }
    }

    /// A fresh device on the same adapter with the same features and
    /// limits (after a loss); when the adapter is gone too, a new context
    /// picked as `fallback` says.
    pub fn reopen(&self, fallback: &ContextOptions) -> Result<Self, RenderError> {
        let features = self.device.features();
        let limits = self.device.limits();
        let req = self.adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("volscope (recreated)"),
            required_features: features,
            required_limits: limits.clone(),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        });
        match pollster::block_on(req) {
            Ok((device, queue)) => {
                device.on_uncaptured_error(Arc::new(|e: wgpu::Error| {
                    log::error!("wgpu: {e}");
                }));
                let lost = watch_device_loss(&device);
                Ok(Self {
                    instance: self.instance.clone(),
                    adapter: self.adapter.clone(),
                    device,
                    queue,
                    caps: self.caps,
                    limits: self.limits.clone(),
                    info: self.info.clone(),
                    stream: self.stream,
                    lost,
                })
            }
            Err(e) => {
                log::warn!(
                    "could not reopen {}: {e}; choosing an adapter again",
                    self.info.name
                );
                Self::new(fallback)
            }
        }
    }

    /// Run `f` inside validation and out-of-memory error scopes and turn a
    /// captured error into [`RenderError::Gpu`].
    pub fn scoped<T>(&self, what: &'static str, f: impl FnOnce() -> T) -> Result<T, RenderError> {
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let val = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let out = f();
        let e1 = pollster::block_on(val.pop());
        let e2 = pollster::block_on(oom.pop());
        self.check_lost()?;
        match e1.or(e2) {
            Some(e) => Err(RenderError::Gpu {
                what,
                message: e.to_string(),
            }),
            None => Ok(out),
        }
    }

    /// Wait for all submitted work (lavapipe can take seconds per frame).
    /// A lost device (wgpu reports the loss while polling) gives
    /// [`RenderError::DeviceLost`].
    /// Submit the uploads queued so far and wait for them, so that their
    /// staging buffers are freed: `write_texture` copies its data into a
    /// staging buffer that lives until the next submission completes, so a
    /// volume uploaded in many writes without one would be in memory twice.
    pub fn flush_uploads(&self) {
        self.queue.submit(std::iter::empty());
        if let Err(e) = self.wait() {
            log::warn!("waiting for uploads: {e}");
        }
    }

    pub fn wait(&self) -> Result<(), RenderError> {
        self.check_lost()?;
        let r = self.device.poll(wgpu::PollType::Wait {
            submission_index: None,
            timeout: Some(FRAME_TIMEOUT),
        });
        self.check_lost()?;
        r.map(|_| ())
            .map_err(|e| RenderError::Readback(e.to_string()))
    }
}

/// `$VOLSCOPE_MAX_TEXTURE_3D`: a 3D texture limit below the device's, for
/// trying chunking on small volumes (tests, CI, the viewer).
pub fn max_texture_3d_override() -> Option<u32> {
    std::env::var("VOLSCOPE_MAX_TEXTURE_3D")
        .ok()
        .and_then(|v| v.trim().parse::<u32>().ok())
        .map(|n| n.max(2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn features_switch_off_one_at_a_time() {
        let all = Caps::from_features(Caps::wanted());
        assert!(all.bc && all.bc_3d && all.f32_filterable && all.timestamp);
        let c = all.without(wgpu::Features::TEXTURE_COMPRESSION_BC_SLICED_3D);
        assert!(c.bc && !c.bc_3d);
        let c = all.without(wgpu::Features::TEXTURE_COMPRESSION_BC);
        assert!(!c.bc && !c.bc_3d);
        let c = all.without(wgpu::Features::FLOAT32_BLENDABLE);
        assert!(!c.f32_blendable && c.f32_filterable);
    }
}
