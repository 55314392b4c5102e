//! The desktop GUI: an eframe 0.37 (wgpu) app with a 3D view and three
//! orthogonal slice views (2×2, 3D + 3 slices, or a row), a side panel (volume, probe,
//! slice display, 3D rendering, transfer function), a status bar and a log.
//!
//! How it is built (egui's `wrap_app.rs` pattern): views and panels read
//! state and return [`command::Command`]s, which [`app::VolscopeApp`]
//! applies after layout (`apply.rs`). Loads and transfer-function tables are
//! computed on worker threads. [`bridge`] is the only module that reaches
//! the 3D renderer; the renderer never imports egui. What is shown (the view
//! state, the session, the headless render and the exported picture) lives
//! in [`crate::session`], below this module and the CLI.
//!
//! Errors are `anyhow` at this edge and are shown once: as a toast and in
//! the log panel. A failed load keeps the current volume on screen.
//!
//! Without the `app` feature only the toast model is built here; the
//! serialisable model is [`crate::session`].

#[cfg(feature = "app")]
pub mod app;
#[cfg(feature = "app")]
mod apply;
#[cfg(feature = "app")]
pub mod autosave;
#[cfg(feature = "app")]
pub mod bridge;
#[cfg(feature = "app")]
pub mod command;
#[cfg(feature = "app")]
pub mod compare;
#[cfg(feature = "app")]
pub mod cpu_raycast;
#[cfg(feature = "app")]
pub mod document;
#[cfg(feature = "app")]
pub mod gpu;
#[cfg(feature = "app")]
mod input;
#[cfg(feature = "app")]
pub mod loader;
#[cfg(feature = "app")]
pub mod log;
#[cfg(feature = "app")]
pub mod panels;
#[cfg(feature = "app")]
mod parts;
#[cfg(feature = "app")]
pub mod probe;
#[cfg(feature = "app")]
pub mod quality;
#[cfg(feature = "app")]
pub mod restart;
#[cfg(feature = "app")]
pub mod scene_preview;
#[cfg(feature = "app")]
pub mod screenshot;
#[cfg(feature = "app")]
pub mod tf_editor;
#[cfg(feature = "app")]
pub mod tf_worker;
pub mod toast_burst;
#[cfg(feature = "app")]
pub mod views;
#[cfg(feature = "app")]
pub mod volume_upload;
pub mod wl_presets;

#[cfg(feature = "app")]
pub use app::{AppConfig, VolscopeApp};

#[cfg(feature = "app")]
use std::path::PathBuf;

/// Native options for the window.
#[cfg(feature = "app")]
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
        // Off unless VOLSCOPE_DITHER=1: the window then shows the rendered
        // colours exactly (dithering moves each pixel by up to half a step,
        // which a colour picker or a window screenshot would read), and a
        // software rasterizer does not shade the noise for every fragment.
        dithering: std::env::var_os("VOLSCOPE_DITHER").is_some_and(|v| v == "1"),
        persist_window: true,
        ..Default::default()
    }
}

/// Open the window on `file` (None: the default volume or the last
/// session's file). Returns when the window closes.
#[cfg(feature = "app")]
pub fn run(
    file: Option<PathBuf>,
    start: crate::session::start_view::StartView,
) -> anyhow::Result<()> {
    let persist = std::env::var_os("VOLSCOPE_NO_SESSION").is_none();
    let config = AppConfig {
        file,
        start,
        persist,
        screenshot_dir: None,
        autosave: persist.then(autosave::default_path).flatten(),
    };
    eframe::run_native(
        "volscope",
        native_options(),
        Box::new(move |cc| Ok(Box::new(VolscopeApp::new(cc, config).clear_to_panel_fill()))),
    )
    .map_err(|e| anyhow::anyhow!(gpu::explain_start_failure(&e.to_string())))
}

#[cfg(all(test, feature = "app"))]
mod tests {
    use eframe::egui_wgpu::SurfaceErrorAction as Action;
    use wgpu::CurrentSurfaceTexture as Status;

    /// A resized window's surface goes stale (Outdated) and a compositor
    /// restart loses it (Lost); egui-wgpu's painter acts on what
    /// `on_surface_status` answers. Our window options must keep the
    /// handler that reconfigures or recreates the surface rather than one
    /// that skips frames forever (scripts/gui-resize checks it for real).
    #[test]
    fn outdated_and_lost_surfaces_are_reconfigured_and_recreated() {
        let opts = super::native_options();
        let on = &opts.wgpu_options.on_surface_status;
        assert!(matches!(on(&Status::Outdated), Action::Reconfigure));
        assert!(matches!(on(&Status::Lost), Action::RecreateSurface));
        assert!(matches!(on(&Status::Occluded), Action::SkipFrame));
        assert!(matches!(on(&Status::Timeout), Action::SkipFrame));
    }
}
