//! wgpu snapshots of the main layout on lavapipe.

mod gui_common;

use egui_kittest::SnapshotOptions;
use gui_common::*;

/// lavapipe JIT-compiles shaders for the host CPU and text is rasterised
/// with feathering, so a few pixels may differ slightly between machines:
/// allow a small colour distance and a handful of pixels.
fn options() -> SnapshotOptions {
    SnapshotOptions::new().threshold(1.5).max_failed_pixels(200)
}

#[test]
fn main_layout_default_volume() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), [1280.0, 800.0]);
    for _ in 0..4 {
        h.step();
    }
    h.snapshot_options("main_layout_default", &options());
}

#[test]
fn main_layout_light_vectors_with_arrows() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), [1280.0, 800.0]);
    h.state_mut()
        .show_volume(volscope::gui::default_volume::tube_light_volume());
    for _ in 0..4 {
        h.step();
    }
    h.snapshot_options("main_layout_light_vectors", &options());
}
