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
use std::sync::Arc;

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
        let off = Caps::from_features(f);
        self.bc &= !off.bc;
        self.bc_3d &= !off.bc_3d;
        self.f32_filterable &= !off.f32_filterable;
        self.f32_blendable &= !off.f32_blendable;
        self.norm16 &= !off.norm16;
        self.timestamp &= !off.timestamp;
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
}

const NO_ADAPTER_HELP: &str = "on Debian/Ubuntu install a software Vulkan driver with \
     `apt-get install mesa-vulkan-drivers libvulkan1`, or set WGPU_BACKEND=gl to try OpenGL";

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
        let adapter = candidates.swap_remove(0);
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
        Ok(Self {
            instance,
            adapter,
            device,
            queue,
            caps: Caps::from_features(features),
            limits,
            info,
        })
    }

    /// One line naming the adapter, for logs and reports.
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?}, driver {})",
            self.info.name, self.info.device_type, self.info.backend, self.info.driver
        )
    }

    /// Run `f` inside validation and out-of-memory error scopes and turn a
    /// captured error into [`RenderError::Gpu`].
    pub fn scoped<T>(&self, what: &'static str, f: impl FnOnce() -> T) -> Result<T, RenderError> {
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let val = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let out = f();
        let e1 = pollster::block_on(val.pop());
        let e2 = pollster::block_on(oom.pop());
        match e1.or(e2) {
            Some(e) => Err(RenderError::Gpu {
                what,
                message: e.to_string(),
            }),
            None => Ok(out),
        }
    }

    /// Wait for all submitted work (lavapipe can take seconds per frame).
    pub fn wait(&self) -> Result<(), RenderError> {
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: Some(std::time::Duration::from_secs(120)),
            })
            .map(|_| ())
            .map_err(|e| RenderError::Readback(e.to_string()))
    }
}
