//! The real app driven through egui_kittest on lavapipe: drops, crosshair,
//! slices, transfer function, screenshots, failed loads, sessions, layout.

mod gui_common;

use egui::{Key, Pos2, Vec2};
use egui_kittest::kittest::Queryable;
use gui_common::*;
use volscope::gui::command::Command;
use volscope::session::state::{Axis, ViewId};
use volscope::session::tf_model;

const SIZE: [f32; 2] = [1440.0, 900.0];

fn view_rect(h: &egui_kittest::Harness<'_, volscope::gui::VolscopeApp>, id: ViewId) -> egui::Rect {
    h.state()
        .view_rects()
        .iter()
        .find(|(v, _)| *v == id)
        .map(|(_, r)| *r)
        .expect("view is laid out")
}

fn click_at(h: &mut egui_kittest::Harness<'_, volscope::gui::VolscopeApp>, p: Pos2) {
    h.hover_at(p);
    h.step();
    h.drag_at(p);
    h.step();
    h.drop_at(p);
    h.step();
}

#[test]
fn a_drop_loads_the_file_and_names_it_in_the_title() {
    let dir = tempfile::tempdir().unwrap();
    let f = write_ramp(dir.path(), 16, 12, 8);
    let mut h = harness(dir.path(), SIZE);
    assert!(h.state().title().contains("default volume"));
    drop_files(&mut h, &[&f]);
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.document().name, "ramp_16x12x8_uint8.raw");
    assert_eq!(app.document().volume.dims().to_array(), [16, 12, 8]);
    assert!(
        app.title().contains("ramp_16x12x8_uint8.raw"),
        "{}",
        app.title()
    );
    assert_eq!(
        app.view().crosshair,
        [8, 6, 4],
        "crosshair centred on the new volume"
    );
    assert_eq!(app.recent().first(), Some(&f));
}

#[test]
fn several_dropped_files_load_in_turn() {
    let dir = tempfile::tempdir().unwrap();
    let a = write_ramp(dir.path(), 4, 4, 4);
    let b = write_ramp(dir.path(), 8, 4, 2);
    let mut h = harness(dir.path(), SIZE);
    drop_files(&mut h, &[&a, &b]);
    settle(&mut h);
    assert_eq!(h.state().files().len(), 2);
    assert_eq!(h.state().document().path.as_ref(), Some(&a));
    h.key_press(Key::CloseBracket);
    h.step();
    settle(&mut h);
    assert_eq!(h.state().document().path.as_ref(), Some(&b));
    h.key_press(Key::CloseBracket);
    h.step();
    settle(&mut h);
    assert_eq!(
        h.state().document().path.as_ref(),
        Some(&a),
        "the list wraps"
    );
}

#[test]
fn clicking_a_slice_view_moves_the_crosshair_and_the_other_views_follow() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), SIZE);
    h.step();
    let before = h.state().view().crosshair;
    let xy = view_rect(&h, ViewId::Slice(Axis::Z));
    let p = xy.center() + Vec2::new(-xy.width() * 0.2, xy.height() * 0.15);
    h.hover_at(p);
    h.step();
    h.step();
    click_at(&mut h, p);
    h.step();
    let after = h.state().view().crosshair;
    assert_ne!(after, before);
    assert!(after[0] < before[0], "left of centre: {after:?}");
    assert!(
        after[1] > before[1],
        "below centre (rows go down): {after:?}"
    );
    assert_eq!(after[2], before[2], "the XY view's own slice is unchanged");
    // The XZ view now shows slice y, the YZ view slice x.
    assert_eq!(h.state().slice_shown(Axis::Y), Some(after[1]));
    assert_eq!(h.state().slice_shown(Axis::X), Some(after[0]));
    // Arrow keys over a view step its slice.
    h.hover_at(p);
    h.key_press(Key::ArrowUp);
    h.step();
    h.step();
    assert_eq!(h.state().view().crosshair[2], after[2] + 1);
    assert_eq!(h.state().slice_shown(Axis::Z), Some(after[2] + 1));
}

#[test]
fn hovering_probes_the_voxel_under_the_pointer() {
    let dir = tempfile::tempdir().unwrap();
    let f = write_ramp(dir.path(), 8, 8, 8);
    let mut h = harness(dir.path(), SIZE);
    drop_files(&mut h, &[&f]);
    settle(&mut h);
    let xy = view_rect(&h, ViewId::Slice(Axis::Z));
    let content_centre = xy.center() + Vec2::new(0.0, volscope::gui::views::HEADER / 2.0);
    h.hover_at(content_centre + Vec2::new(1.0, 1.0));
    h.step();
    h.step();
    let p = h.state().probe().expect("probe under the pointer").clone();
    assert_eq!(p.ijk, [4, 4, 4]);
    let expected = (4 + 2 * 4 + 3 * 4) as f32 / 255.0;
    assert_eq!(p.raw, vec!["24".to_string()]);
    assert!((p.decoded[0] - expected).abs() < 1e-6);
    // The probe panel shows it.
    assert!(h.query_all_by_label_contains("4, 4, 4").next().is_some());
}

#[test]
fn editing_the_transfer_function_updates_the_tables() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), SIZE);
    h.step();
    let g0 = h.state().tables_generation();
    h.get_by_label("TF preset").click();
    h.step();
    h.step();
    h.get_by_label("bone").click();
    h.step();
    h.step();
    h.step();
    let mut expected = tf_model::preset("bone").unwrap();
    expected.range = h.state().view().tf.range;
    assert_eq!(h.state().view().tf, expected);
    // Click empty space in the opacity plot to add a point.
    let n = h.state().view().tf.opacity.len();
    let plot = h.state().tf_editor().plot_rect.expect("plot drawn");
    let p = plot.center() + Vec2::new(plot.width() * 0.1, -plot.height() * 0.3);
    click_at(&mut h, p);
    h.step();
    assert_eq!(
        h.state().view().tf.opacity.len(),
        n + 1,
        "a point was added"
    );
    // Drag the new point down: its opacity falls.
    let sel = h.state().view().tf.opacity.clone();
    h.hover_at(p);
    h.step();
    h.drag_at(p);
    h.step();
    for i in 1..=5 {
        h.hover_at(p + Vec2::new(0.0, 8.0 * i as f32));
        h.step();
    }
    h.drop_at(p + Vec2::new(0.0, 40.0));
    h.step();
    let moved = h.state().view().tf.opacity.clone();
    assert_eq!(moved.len(), sel.len());
    let changed: Vec<_> = sel.iter().zip(&moved).filter(|(a, b)| a != b).collect();
    assert_eq!(changed.len(), 1, "one point moved");
    assert!(changed[0].1.a < changed[0].0.a);
    // Pre-integration is recomputed in the background: tables catch up.
    for _ in 0..200 {
        h.step();
        if h.state().tables_generation() > g0 + 2 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    assert!(h.state().tables_generation() > g0 + 2);
}

#[test]
fn a_window_screenshot_is_a_png_of_the_window() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), [900.0, 600.0]);
    h.step();
    h.state_mut().apply(Command::Screenshot(None));
    for _ in 0..5 {
        h.step();
    }
    let shot = h
        .state()
        .last_screenshot()
        .expect("screenshot written")
        .to_path_buf();
    assert!(shot.starts_with(dir.path()));
    let img = image::open(&shot).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (900, 600));
    let first = *img.get_pixel(0, 0);
    let differing = img.pixels().filter(|p| **p != first).count();
    assert!(differing > 10_000, "not blank: {differing} pixels differ");
    // No temporary file is left beside it.
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().flatten().collect();
    assert_eq!(names.len(), 1, "{names:?}");
}

#[test]
fn a_failed_load_keeps_the_volume_and_says_why() {
    let dir = tempfile::tempdir().unwrap();
    let good = write_ramp(dir.path(), 8, 8, 8);
    let bad = dir.path().join("garbage.xyz");
    std::fs::write(&bad, b"this is not a volume").unwrap();
    let mut h = harness(dir.path(), SIZE);
    drop_files(&mut h, &[&good]);
    settle(&mut h);
    h.state_mut().apply(Command::SetCrosshair([1, 2, 3]));
    drop_files(&mut h, &[&bad]);
    settle(&mut h);
    let app = h.state();
    assert_eq!(
        app.document().path.as_ref(),
        Some(&good),
        "old volume stays"
    );
    assert_eq!(app.view().crosshair, [1, 2, 3], "and so does the view");
    assert_eq!(app.log().errors(), 1);
    let last = app.log().entries().last().unwrap();
    assert!(last.text.contains("garbage.xyz"), "{}", last.text);
    assert!(app.title().contains("ramp_8x8x8_uint8.raw"));
    // The error is shown (toast) and the status bar offers the log.
    assert!(h.query_all_by_label_contains("1 error").next().is_some());
}

#[test]
fn a_raw_file_without_a_layout_asks_for_one() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("plain.raw");
    std::fs::write(&f, vec![7u8; 4 * 4 * 4]).unwrap();
    let mut h = harness(dir.path(), SIZE);
    drop_files(&mut h, &[&f]);
    h.step();
    h.step();
    h.step();
    let d = h.state().raw_dialog().expect("dialog open");
    assert_eq!(d.dims, [4, 4, 4], "guessed a cube from the size");
    h.get_by_label("Open").click();
    h.step();
    settle(&mut h);
    assert!(h.state().raw_dialog().is_none());
    assert_eq!(h.state().document().name, "plain.raw");
    assert_eq!(h.state().document().volume.value(1, 1, 1, 0), 7.0 / 255.0);
}

#[test]
fn any_view_can_be_maximised_and_restored() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), SIZE);
    h.step();
    assert_eq!(h.state().view_rects().len(), 4);
    h.get_by_label("Maximise XZ").click();
    h.step();
    h.step();
    assert_eq!(h.state().view().maximised, Some(ViewId::Slice(Axis::Y)));
    assert_eq!(h.state().view_rects().len(), 1);
    h.key_press(Key::Escape);
    h.step();
    h.step();
    assert_eq!(h.state().view_rects().len(), 4);
}

#[test]
fn sessions_round_trip_through_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let f = write_ramp(dir.path(), 8, 8, 8);
    let session = dir.path().join("s.volscope.ron");
    let mut h = harness(dir.path(), SIZE);
    drop_files(&mut h, &[&f]);
    settle(&mut h);
    h.state_mut().apply(Command::SetCrosshair([1, 2, 3]));
    h.state_mut()
        .apply(Command::SaveSession(Some(session.clone())));
    h.state_mut().apply(Command::LoadDefault);
    h.step();
    assert!(h.state().document().path.is_none());
    drop_files(&mut h, &[&session]);
    settle(&mut h);
    assert_eq!(h.state().document().path.as_ref(), Some(&f));
    assert_eq!(h.state().view().crosshair, [1, 2, 3]);
}

#[test]
fn the_3d_view_renders_and_the_shortcut_sheet_opens() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), SIZE);
    h.step();
    let frame = h.state().last_3d_frame().expect("a 3D frame");
    assert!(frame.slices >= 8);
    let img = h.state().last_3d_image().unwrap();
    let centre = img.pixels[img.size[1] / 2 * img.size[0] + img.size[0] / 2];
    let corner = img.pixels[0];
    assert_ne!(centre, corner, "the volume shows in the middle");
    // Pre-integration: its table is computed in the background, then the
    // still frame is drawn again with it.
    settle_3d(&mut h);
    assert!(
        h.state().gpu_error().is_none(),
        "{:?}",
        h.state().gpu_error()
    );
    assert!(h.state().last_3d_preintegrated());
    let cam = h.state().view().camera;
    let r = view_rect(&h, ViewId::Volume);
    h.hover_at(r.center());
    h.key_press(Key::Num1);
    h.step();
    assert_ne!(h.state().view().camera, cam, "key 1 looks along +X");
    h.key_press(Key::F1);
    h.step();
    h.step();
    h.step();
    assert!(h.query_all_by_label("Keyboard shortcuts").next().is_some());
}

#[test]
fn a_file_changed_on_disk_is_reloaded_keeping_the_view() {
    let dir = tempfile::tempdir().unwrap();
    let f = write_ramp(dir.path(), 8, 8, 8);
    let mut h = harness(dir.path(), SIZE);
    drop_files(&mut h, &[&f]);
    settle(&mut h);
    h.state_mut().apply(Command::SetCrosshair([1, 2, 3]));
    assert_eq!(h.state().document().volume.value(0, 0, 0, 0), 0.0);
    std::thread::sleep(std::time::Duration::from_millis(20));
    std::fs::write(&f, vec![255u8; 512]).unwrap();
    // The app looks at the file about once a second.
    let t = std::time::Instant::now();
    while h.state().document().volume.value(0, 0, 0, 0) != 1.0 {
        assert!(t.elapsed().as_secs() < 10, "not reloaded");
        h.step();
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert_eq!(h.state().view().crosshair, [1, 2, 3]);
    assert!(h
        .state()
        .log()
        .entries()
        .iter()
        .any(|e| e.text.contains("changed on disk")));
}

#[test]
fn xz_and_yz_views_show_z_upwards() {
    let dir = tempfile::tempdir().unwrap();
    let f = write_ramp(dir.path(), 8, 8, 8);
    let mut h = harness(dir.path(), SIZE);
    drop_files(&mut h, &[&f]);
    settle(&mut h);
    for axis in [Axis::Y, Axis::X] {
        let r = view_rect(&h, ViewId::Slice(axis));
        let content = r.center() + Vec2::new(0.0, volscope::gui::views::HEADER / 2.0);
        h.hover_at(content + Vec2::new(0.0, -r.height() * 0.3));
        h.step();
        h.step();
        let top = h.state().probe().unwrap().ijk[2];
        h.hover_at(content + Vec2::new(0.0, r.height() * 0.3));
        h.step();
        h.step();
        let bottom = h.state().probe().unwrap().ijk[2];
        assert!(
            top > bottom,
            "{axis:?}: z {top} at the top, {bottom} at the bottom"
        );
    }
}

#[test]
fn quality_target_sets_the_slices_and_shows_the_predicted_error() {
    // Picking "≤ 1 LSB" in the 3D panel measures the default volume in the
    // background, then sets the slice count from the plan and shows the
    // predicted error beside the setting.
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), SIZE);
    h.step();
    h.get_by_label("3D rendering").click();
    h.step();
    h.step();
    h.get_by_label("Quality").scroll_to_me();
    // Let the scroll animation end before clicking where it ends.
    for _ in 0..30 {
        h.step();
    }
    h.get_by_label("Quality").click();
    h.step();
    h.step();
    h.get_by_label("≤ 1 LSB").click();
    h.step();
    h.step();
    assert_eq!(h.state().view().render.quality_lsb, 1.0);
    let mut shown = false;
    for _ in 0..1200 {
        h.step();
        if h.query_all_by_label_contains("predicted error ≤")
            .next()
            .is_some()
            || h.query_all_by_label_contains("target not reached")
                .next()
                .is_some()
        {
            shown = true;
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert!(shown, "no predicted error after 60 s");
    h.step();
    let slices = h.state().view().render.slices;
    eprintln!("quality ≤ 1 LSB on the default volume: {slices} slices");
    assert!(
        volscope::render::quality::LADDER.contains(&slices),
        "{slices}"
    );
    if let Ok(img) = h.render() {
        let _ = img.save(std::env::temp_dir().join("volscope-quality-panel.png"));
    }
}
