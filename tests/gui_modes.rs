//! The viewer's 3D modes, window/level presets and the slice ruler, driven
//! through egui_kittest on lavapipe: the Mode menu changes what the 3D view
//! draws, modes that do not apply to colour volumes are greyed, the
//! iso-value slider moves the surface, W/L presets apply from keys and the
//! menu, and Shift+drag measures and profiles a line.

mod gui_common;

use egui::{Key, Modifiers, Vec2};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use gui_common::*;
use volscope::gui::VolscopeApp;
use volscope::render::RenderMode;
use volscope::session::state::{Axis, Mapping, ViewId};

const SIZE: [f32; 2] = [1440.0, 900.0];

fn view_rect(h: &Harness<'_, VolscopeApp>, id: ViewId) -> egui::Rect {
    h.state()
        .view_rects()
        .iter()
        .find(|(v, _)| *v == id)
        .map(|(_, r)| *r)
        .expect("view is laid out")
}

fn steps(h: &mut Harness<'_, VolscopeApp>, n: usize) {
    for _ in 0..n {
        h.step();
    }
}

/// Mean |difference| of two 3D images' RGB, 0-255.
fn image_change(a: &egui::ColorImage, b: &egui::ColorImage) -> f64 {
    assert_eq!(a.size, b.size, "3D image size changed");
    let mut s = 0.0;
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        for c in 0..3 {
            s += (p[c] as f64 - q[c] as f64).abs();
        }
    }
    s / (3 * a.pixels.len()) as f64
}

fn pick_mode(h: &mut Harness<'_, VolscopeApp>, name: &str) {
    h.get_by_label("Mode").scroll_to_me();
    // Let the scroll animation finish before clicking where it ends.
    steps(h, 30);
    h.get_by_label("Mode").click();
    steps(h, 2);
    h.get_by_label(name).click();
    steps(h, 2);
}

fn open_3d_panel(h: &mut Harness<'_, VolscopeApp>) {
    h.get_by_label("3D rendering").click();
    steps(h, 2);
}

#[test]
fn the_mode_menu_switches_what_the_3d_view_draws() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), SIZE);
    h.step();
    settle_3d(&mut h);
    let composite = h.state().last_3d_image().expect("a 3D frame");
    open_3d_panel(&mut h);
    pick_mode(&mut h, "mip");
    assert_eq!(h.state().view().render.mode, RenderMode::Mip);
    settle_3d(&mut h);
    let mip = h.state().last_3d_image().expect("a 3D frame");
    let d = image_change(&composite, &mip);
    eprintln!("composite -> mip: mean change {d:.1}/255");
    assert!(d > 5.0, "the MIP looks like the composite ({d:.2})");
    // Depth cueing shows under MIP only.
    assert!(h.query_all_by_label("Depth cue").next().is_some());
    pick_mode(&mut h, "iso");
    assert_eq!(h.state().view().render.mode, RenderMode::Iso);
    assert!(h.query_all_by_label("Depth cue").next().is_none());
    settle_3d(&mut h);
    let iso = h.state().last_3d_image().expect("a 3D frame");
    assert!(image_change(&mip, &iso) > 5.0, "iso looks like the MIP");

    // The iso slider: arrow keys on it move the value, and the surface.
    let before = h.state().view().render.mode_params.iso;
    h.query_all_by_label("Iso-value")
        .next()
        .expect("the iso-value slider")
        .focus();
    h.step();
    for _ in 0..40 {
        h.key_press(Key::ArrowRight);
        h.step();
    }
    steps(&mut h, 2);
    let after = h.state().view().render.mode_params.iso;
    eprintln!("iso {before} -> {after}");
    assert!(
        after > before,
        "the iso-value did not move: {before} -> {after}"
    );
    settle_3d(&mut h);
    let moved = h.state().last_3d_image().expect("a 3D frame");
    assert!(
        image_change(&iso, &moved) > 0.5,
        "the surface did not move with the iso-value"
    );
    // The session carries the mode and iso-value.
    let s = h.state().session();
    assert_eq!(s.view.render.mode, RenderMode::Iso);
    assert_eq!(s.view.render.mode_params.iso, after);
    if let Ok(img) = h.render() {
        let _ = img.save(std::env::temp_dir().join("volscope-gui-iso.png"));
    }
}

#[test]
fn projections_are_greyed_for_colour_volumes() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("tube_8x8x8_rgba8.raw");
    std::fs::write(&p, vec![128u8; 8 * 8 * 8 * 4]).unwrap();
    let mut h = harness(dir.path(), SIZE);
    drop_files(&mut h, &[&p]);
    settle(&mut h);
    assert_eq!(h.state().document().volume.channels, 4);
    open_3d_panel(&mut h);
    pick_mode(&mut h, "mip");
    assert_eq!(
        h.state().view().render.mode,
        RenderMode::Composite,
        "a disabled mode was picked"
    );
    // Composite stays available.
    h.key_press(Key::Escape);
    steps(&mut h, 2);
    pick_mode(&mut h, "composite");
    assert_eq!(h.state().view().render.mode, RenderMode::Composite);
}

#[test]
fn window_level_presets_apply_from_keys_and_the_menu() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), SIZE);
    h.step();
    let xy = view_rect(&h, ViewId::Slice(Axis::Z));
    h.hover_at(xy.center());
    steps(&mut h, 2);
    h.key_press(Key::Num4);
    steps(&mut h, 2);
    assert_eq!(
        h.state().view().mapping,
        Mapping::WindowLevel {
            window: 2800.0,
            level: 600.0
        },
        "key 4 is bone"
    );
    h.hover_at(xy.center());
    h.key_press(Key::Num5);
    steps(&mut h, 2);
    assert_eq!(
        h.state().view().mapping,
        Mapping::WindowLevel {
            window: 1500.0,
            level: -600.0
        },
        "key 5 is lung"
    );
    // The menu names the current preset and applies another.
    h.get_by_label("CT preset").scroll_to_me();
    steps(&mut h, 30);
    h.get_by_label("CT preset").click();
    steps(&mut h, 2);
    h.get_by_label_contains("Brain").click();
    steps(&mut h, 2);
    assert_eq!(
        h.state().view().mapping,
        Mapping::WindowLevel {
            window: 80.0,
            level: 40.0
        }
    );
}

#[test]
fn shift_drag_measures_a_line_and_plots_its_profile() {
    let dir = tempfile::tempdir().unwrap();
    let f = write_ramp(dir.path(), 32, 32, 8);
    let mut h = harness(dir.path(), SIZE);
    drop_files(&mut h, &[&f]);
    settle(&mut h);
    let crosshair = h.state().view().crosshair;
    let xy = view_rect(&h, ViewId::Slice(Axis::Z));
    let c = xy.center() + Vec2::new(0.0, volscope::gui::views::HEADER / 2.0);
    let (a, b) = (c - Vec2::new(60.0, 0.0), c + Vec2::new(60.0, 0.0));
    h.input_mut()
        .events
        .push(egui::Event::ModifiersChanged(Modifiers::SHIFT));
    h.hover_at(a);
    h.step();
    h.drag_at(a);
    h.step();
    for i in 1..=6 {
        h.hover_at(a + (b - a) * (i as f32 / 6.0));
        h.step();
    }
    h.drop_at(b);
    h.step();
    h.input_mut()
        .events
        .push(egui::Event::ModifiersChanged(Modifiers::NONE));
    steps(&mut h, 2);
    let r = h.state().view().ruler.expect("a ruler after Shift+drag");
    assert_eq!(r.axis, Axis::Z);
    assert!(
        (r.b[0] - r.a[0]) > 5.0 && (r.b[1] - r.a[1]).abs() < 0.5,
        "horizontal ruler: {r:?}"
    );
    assert_eq!(h.state().view().crosshair, crosshair, "the crosshair moved");
    // The raw ramp is texture data: the length is in voxels, and the
    // profile window shows it.
    let len = r.length(&h.state().document().volume);
    assert_eq!(len.unit, "voxels");
    assert!((len.value - (r.b[0] - r.a[0]) as f64).abs() < 1e-3);
    let label = format!("length {} voxels", volscope::volume::sig6(len.value));
    assert!(
        h.query_all_by_label_contains(&label).next().is_some(),
        "no '{label}' in the profile window"
    );
    // The values along it rise with x (value = i + 2j + 3k).
    let p = r.profile(&h.state().document().volume, 0);
    assert!(p.last().unwrap().1 > p[0].1);
    h.get_by_label("Clear").click();
    steps(&mut h, 2);
    assert!(h.state().view().ruler.is_none());
}
