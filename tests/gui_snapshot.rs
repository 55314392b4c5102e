//! wgpu snapshots of the main layout on lavapipe.

mod gui_common;

use egui_kittest::SnapshotOptions;
use gui_common::*;

/// lavapipe JIT-compiles shaders for the host CPU and text is rasterised
/// with feathering, so a few pixels may differ slightly between machines:
/// allow a small colour distance and a handful of pixels.
/// Hide the status bar: it shows frame and render times, which differ
/// from run to run.
fn mask_status(h: &mut egui_kittest::Harness<'_, volscope::gui::VolscopeApp>) {
    let size = h.ctx.content_rect().size();
    h.mask(egui::Rect::from_min_max(
        egui::pos2(0.0, size.y - 26.0),
        egui::pos2(size.x, size.y),
    ));
}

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
    settle_3d(&mut h);
    mask_status(&mut h);
    h.snapshot_options("main_layout_default", &options());
}

#[test]
fn main_layout_light_vectors_with_arrows() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), [1280.0, 800.0]);
    h.state_mut()
        .show_volume(volscope::session::default_volume::tube_light_volume());
    for _ in 0..4 {
        h.step();
    }
    settle_3d(&mut h);
    mask_status(&mut h);
    h.snapshot_options("main_layout_light_vectors", &options());
}

#[test]
fn light_vectors_xz_maximised_with_probe() {
    use volscope::gui::command::Command;
    use volscope::session::state::{Axis, ViewId};
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), [1280.0, 800.0]);
    h.state_mut()
        .show_volume(volscope::session::default_volume::tube_light_volume());
    h.state_mut()
        .apply(Command::Maximise(Some(ViewId::Slice(Axis::Y))));
    h.step();
    h.step();
    let r = h.state().view_rects()[0].1;
    h.hover_at(r.center() + egui::Vec2::new(-120.0, -90.0));
    for _ in 0..3 {
        h.step();
    }
    assert!(h.state().probe().and_then(|p| p.vector).is_some());
    settle_3d(&mut h);
    mask_status(&mut h);
    h.snapshot_options("light_vectors_xz_probe", &options());
}

#[test]
fn texel_values_are_printed_when_zoomed_in() {
    use volscope::gui::command::Command;
    use volscope::session::state::{Axis, SliceZoom, ViewId};
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), [1280.0, 800.0]);
    h.state_mut()
        .apply(Command::Maximise(Some(ViewId::Slice(Axis::Z))));
    h.state_mut().apply(Command::SetZoom(
        Axis::Z,
        SliceZoom {
            points_per_texel: 64.0,
            centre: Some([20.0, 20.0]),
        },
    ));
    for _ in 0..3 {
        h.step();
    }
    settle_3d(&mut h);
    mask_status(&mut h);
    h.snapshot_options("texel_values", &options());
}
