//! wgpu setup shared by the window and the tests: which adapter, which
//! optional features and limits to ask for. egui-wgpu asks for none of the
//! optional features, so the device is requested here with those the
//! adapter has among the ones the renderer can use, and the adapter's own
//! limits (3D textures beyond 2048, buffers beyond 256 MiB).

use eframe::egui_wgpu::{WgpuSetup, WgpuSetupCreateNew};
use std::sync::Arc;

/// Optional features the renderer uses when present.
pub fn wanted_features() -> wgpu::Features {
    wgpu::Features::FLOAT32_FILTERABLE
        | wgpu::Features::FLOAT32_BLENDABLE
        | wgpu::Features::TEXTURE_COMPRESSION_BC
        | wgpu::Features::TEXTURE_COMPRESSION_BC_SLICED_3D
        | wgpu::Features::TEXTURE_FORMAT_16BIT_NORM
}

/// The device descriptor for `adapter`.
pub fn device_descriptor(adapter: &wgpu::Adapter) -> wgpu::DeviceDescriptor<'static> {
    let mut features = adapter.features() & wanted_features();
    if !features.contains(wgpu::Features::TEXTURE_COMPRESSION_BC) {
        features.remove(wgpu::Features::TEXTURE_COMPRESSION_BC_SLICED_3D);
    }
    wgpu::DeviceDescriptor {
        label: Some("volscope device"),
        required_features: features,
        required_limits: adapter.limits(),
        ..Default::default()
    }
}

/// The setup for the window (`prefer_cpu` false) or for tests (true: the
/// CPU adapter — lavapipe — first, Vulkan before GL).
pub fn setup(prefer_cpu: bool) -> WgpuSetup {
    let mut s = WgpuSetupCreateNew::without_display_handle();
    s.instance_descriptor
        .backends
        .remove(wgpu::Backends::BROWSER_WEBGPU);
    s.device_descriptor = Arc::new(device_descriptor);
    if prefer_cpu {
        s.native_adapter_selector = Some(Arc::new(|adapters, _surface| {
            let mut a: Vec<&wgpu::Adapter> = adapters.iter().collect();
            a.sort_by_key(|a| {
                let i = a.get_info();
                let backend = match i.backend {
                    wgpu::Backend::Vulkan => 0,
                    wgpu::Backend::Metal | wgpu::Backend::Dx12 => 1,
                    wgpu::Backend::Gl => 2,
                    _ => 3,
                };
                let cpu = if i.device_type == wgpu::DeviceType::Cpu {
                    0
                } else {
                    1
                };
                (cpu, backend)
            });
            a.first()
                .map(|a| (*a).clone())
                .ok_or_else(|| "no GPU adapter found".to_owned())
        }));
    }
    WgpuSetup::CreateNew(s)
}

/// One line saying what to install when no adapter could be created.
pub fn explain_start_failure(e: &str) -> String {
    let lower = e.to_ascii_lowercase();
    if lower.contains("adapter")
        || lower.contains("vulkan")
        || lower.contains("surface")
        || lower.contains("device")
    {
        format!(
            "cannot start the GPU ({e}). Install a Vulkan driver (Debian/Ubuntu: apt-get install mesa-vulkan-drivers libvulkan1), or try WGPU_BACKEND=opengl"
        )
    } else {
        format!("cannot open the window: {e}")
    }
}

/// The window's present mode: `VOLSCOPE_PRESENT_MODE` = `fifo`, `mailbox`,
/// `immediate`, `auto-vsync` or `auto-no-vsync` (the default).
pub fn present_mode() -> wgpu::PresentMode {
    match std::env::var("VOLSCOPE_PRESENT_MODE").as_deref() {
        Ok("fifo") => wgpu::PresentMode::Fifo,
        Ok("mailbox") => wgpu::PresentMode::Mailbox,
        Ok("immediate") => wgpu::PresentMode::Immediate,
        Ok("auto-vsync") => wgpu::PresentMode::AutoVsync,
        _ => wgpu::PresentMode::AutoNoVsync,
    }
}
