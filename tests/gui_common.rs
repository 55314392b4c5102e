//! Shared helpers for the GUI tests: a harness driving the real app on the
//! software Vulkan adapter, simulated drops, and fixtures.

#![allow(dead_code)]

use egui_kittest::Harness;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use volscope::gui::{AppConfig, VolscopeApp};

/// A dropped file, as the window integration hands it over.
#[derive(Debug)]
pub struct PathDrop(pub PathBuf);

impl egui::DroppedFile for PathDrop {
    fn path(&self) -> &Path {
        &self.0
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

/// The app in a harness of `size` points, screenshots going to `dir`.
pub fn harness(dir: &Path, size: [f32; 2]) -> Harness<'static, VolscopeApp> {
    harness_with(
        size,
        AppConfig {
            start: Default::default(),
            file: None,
            persist: false,
            screenshot_dir: Some(dir.to_path_buf()),
            autosave: None,
        },
    )
}

/// The app started with `config` in a harness of `size` points.
pub fn harness_with(size: [f32; 2], config: AppConfig) -> Harness<'static, VolscopeApp> {
    Harness::builder()
        .with_size(size)
        // Real frame spacing, so two clicks in a row make a double-click.
        .with_step_dt(1.0 / 60.0)
        .wgpu_setup(volscope::gui::gpu::setup(true))
        .build_eframe(move |cc| VolscopeApp::new(cc, config))
}

/// Simulate dropping files on the window.
pub fn drop_files(h: &mut Harness<'_, VolscopeApp>, files: &[&Path]) {
    for f in files {
        h.input_mut()
            .dropped_files
            .push(Arc::new(PathDrop(f.to_path_buf())));
    }
    h.step();
}

/// Step until no load is running (and a few frames more for the result).
pub fn settle(h: &mut Harness<'_, VolscopeApp>) {
    for _ in 0..1000 {
        h.step();
        if !h.state().is_loading() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    assert!(!h.state().is_loading(), "load did not finish");
    h.step();
    h.step();
}

/// Write a u8 ramp volume named by the raw convention; value = (i + 2j + 3k) mod 256.
pub fn write_ramp(dir: &Path, w: u32, hgt: u32, d: u32) -> PathBuf {
    let p = dir.join(format!("ramp_{w}x{hgt}x{d}_uint8.raw"));
    let mut bytes = Vec::new();
    for k in 0..d {
        for j in 0..hgt {
            for i in 0..w {
                bytes.push(((i + 2 * j + 3 * k) % 256) as u8);
            }
        }
    }
    std::fs::write(&p, bytes).unwrap();
    p
}

/// Step until the 3D view has its final still frame (pre-integration
/// table computed in the background and drawn).
pub fn settle_3d(h: &mut Harness<'_, VolscopeApp>) {
    for _ in 0..400 {
        h.step();
        if !h.state().is_refining() && !h.state().is_loading() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    h.step();
}
