//! The desktop GUI: an eframe 0.37 (wgpu) app with a 3D view and three
//! orthogonal slice views (2×2, 3D + 3 slices, or a row), a side panel (volume, probe,
//! slice display, 3D rendering, transfer function), a status bar and a log.
//!
//! How it is built (egui's `wrap_app.rs` pattern): views and panels read
//! state and return [`command::Command`]s, which [`app::VolscopeApp`]
//! applies after layout (`apply.rs`). Loads and transfer-function tables are
//! computed on worker threads. [`bridge`] is the only module that reaches
//! the 3D renderer; the renderer never imports egui. [`scene`] turns a view
//! state into the renderer's camera and settings, and [`export`] composes
//! offscreen images from it, shared with `volscope render --session`.
//!
//! Errors are `anyhow` at this edge and are shown once: as a toast and in
//! the log panel. A failed load keeps the current volume on screen.

pub mod app;
mod apply;
pub mod bridge;
pub mod camera;
pub mod command;
pub mod compare;
pub mod cpu_raycast;
pub mod default_volume;
pub mod document;
pub mod export;
pub mod gpu;
mod input;
pub mod loader;
pub mod log;
pub mod panels;
pub mod probe;
pub mod quality;
pub mod scene;
pub mod screenshot;
pub mod session;
pub mod slice;
pub mod state;
pub mod tf_editor;
pub mod tf_model;
pub mod tf_worker;
pub mod views;

pub use app::{AppConfig, VolscopeApp};

use std::path::PathBuf;

/// Native options for the window.
pub fn native_options() -> eframe::NativeOptions {
    eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("volscope")
            .with_app_id("volscope")
            .with_inner_size([1400.0, 900.0])
            .with_min_inner_size([640.0, 420.0])
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        wgpu_options: eframe::egui_wgpu::WgpuConfiguration {
            wgpu_setup: gpu::setup(false),
            surface: eframe::egui_wgpu::SurfaceConfig {
                present_mode: gpu::present_mode(),
                desired_maximum_frame_latency: Some(2),
            },
            ..Default::default()
        },
        dithering: std::env::var_os("VOLSCOPE_DITHER").is_none_or(|v| v != "0"),
        persist_window: true,
        ..Default::default()
    }
}

/// Open the window on `file` (None: the default volume or the last
/// session's file). Returns when the window closes.
pub fn run(file: Option<PathBuf>) -> anyhow::Result<()> {
    let config = AppConfig {
        file,
        persist: std::env::var_os("VOLSCOPE_NO_SESSION").is_none(),
        screenshot_dir: None,
    };
    eframe::run_native(
        "volscope",
        native_options(),
        Box::new(move |cc| Ok(Box::new(VolscopeApp::new(cc, config)))),
    )
    .map_err(|e| anyhow::anyhow!(gpu::explain_start_failure(&e.to_string())))
}
