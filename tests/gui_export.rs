//! Image export and sessions, driven through the real app on lavapipe: the
//! export dialog writes PNG and EXR at a chosen size with the settings
//! embedded; a saved session renders headless (`volscope render
//! --session`) to the same image as the viewer's export; layouts move the
//! views where they should be.

mod gui_common;

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use gui_common::*;
use std::path::Path;
use std::process::Command as Process;
use volscope::formats::image_out;
use volscope::gui::command::Command;
use volscope::gui::VolscopeApp;
use volscope::session::compose::{ExportFormat, ExportSettings, ExportSize, ExportViews};
use volscope::session::state::{Layout, RenderPath, ViewId};
use volscope::session::tf_model;
use volscope::session::Session;

const SIZE: [f32; 2] = [1200.0, 800.0];

fn exr_pixels(p: &Path) -> (usize, usize, Vec<[f32; 4]>) {
    use exr::prelude::*;
    let img = read_first_rgba_layer_from_file(
        p,
        |res, _| {
            (
                res.width(),
                res.height(),
                vec![[0.0f32; 4]; res.width() * res.height()],
            )
        },
        |(w, _, px), pos, (r, g, b, a): (f32, f32, f32, f32)| {
            px[pos.y() * *w + pos.x()] = [r, g, b, a];
        },
    )
    .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    img.layer_data.channel_data.pixels
}

/// The session embedded in an image, from its settings text.
fn embedded(text: &str) -> (serde_json::Value, Session) {
    let j: serde_json::Value = serde_json::from_str(text).expect("settings are JSON");
    let s: Session = serde_json::from_value(j["session"].clone()).expect("a session in them");
    (j, s)
}

/// Distinct colours, a measure of "not blank".
fn distinct(px: impl Iterator<Item = [u8; 3]>) -> usize {
    let mut v: Vec<[u8; 3]> = px.collect();
    v.sort_unstable();
    v.dedup();
    v.len()
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn export(h: &mut Harness<'_, VolscopeApp>, s: ExportSettings) {
    h.state_mut().apply(Command::Export(s));
    h.step();
    let log = h.state().log();
    assert_eq!(
        log.errors(),
        0,
        "{:?}",
        log.entries().last().map(|e| &e.text)
    );
}

#[test]
fn the_export_dialog_writes_exr_and_png_at_a_chosen_size_with_the_settings() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), SIZE);
    settle_3d(&mut h);
    // F12 before any export opens the dialog.
    h.key_press(egui::Key::F12);
    // A new window is measured in its first frame and drawn in the next.
    h.step();
    h.step();
    h.step();
    assert!(h.state().export_dialog().is_some(), "F12 opens the dialog");
    h.get_by_label("EXR (linear float)").click();
    h.get_by_label("Custom size").click();
    h.step();
    let exr_path = dir.path().join("chosen.exr");
    {
        let d = h.state_mut().export_dialog_mut().unwrap();
        d.size = [160, 120];
        d.file = exr_path.display().to_string();
    }
    h.step();
    h.get_by_label("Export").click();
    h.step();
    h.step();
    assert!(h.state().export_dialog().is_none(), "the dialog closes");
    let (w, hgt, px) = exr_pixels(&exr_path);
    assert_eq!((w, hgt), (160, 120));
    // Not blank: the centre is covered, the corner is not, and many values differ.
    let covered = px.iter().filter(|p| p[3] > 0.05).count();
    assert!(covered > 160 * 120 / 10, "only {covered} pixels covered");
    assert!(px[0][3] < 0.01, "corner is background: {:?}", px[0]);
    let mut vals: Vec<u32> = px.iter().map(|p| p[0].to_bits()).collect();
    vals.sort_unstable();
    vals.dedup();
    assert!(vals.len() > 500, "only {} distinct values", vals.len());
    let text = image_out::read_exr_settings(&exr_path).expect("EXR attribute");
    let (j, s) = embedded(&text);
    assert_eq!(s.view, *h.state().view(), "embedded settings = the app's");
    assert_eq!(j["width"], 160);
    assert_eq!(j["views"], "3d");
    assert_eq!(j["slices"], h.state().view().render.slices);

    // F12 again: the same settings under a fresh name in the same folder.
    h.key_press(egui::Key::F12);
    h.step();
    let again = h.state().last_screenshot().unwrap().to_path_buf();
    assert_ne!(again, exr_path);
    assert_eq!(again.parent(), Some(dir.path()));
    assert_eq!(exr_pixels(&again).2, px, "same settings, same image");

    // All views as PNG through the command the dialog sends.
    let png_path = dir.path().join("all.png");
    export(
        &mut h,
        ExportSettings {
            views: ExportViews::All,
            format: ExportFormat::Png,
            size: ExportSize::Custom([200, 150]),
            path: Some(png_path.clone()),
        },
    );
    let img = image::open(&png_path).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (200, 150));
    let colours = distinct(img.pixels().map(|p| p.0));
    assert!(colours > 200, "only {colours} colours");
    // The XY view is the top-right cell of the 2×2 grid (x 101..200,
    // y 0..74); the slice fitted in it is grey (r = g = b) under the
    // window/level mapping, unlike the 3D view's colours and background.
    let (mut grey, mut all) = (0, 0);
    for y in 8..66 {
        for x in 118..184 {
            let c = img.get_pixel(x, y).0;
            all += 1;
            grey += usize::from(c[0] == c[1] && c[1] == c[2]);
        }
    }
    assert!(grey * 10 > all * 9, "XY cell: {grey} of {all} pixels grey");
    let (j, s) = embedded(&image_out::read_png_settings(&png_path).expect("tEXt"));
    assert_eq!(s.view, *h.state().view());
    assert_eq!(j["views"], "all");
    // Only the images: no temporary files.
    let names = files_in(dir.path());
    assert_eq!(names.len(), 3, "{names:?}");
}

#[test]
fn a_saved_session_renders_the_same_headless_as_in_the_viewer() {
    let dir = tempfile::tempdir().unwrap();
    let vol = write_ramp(dir.path(), 24, 20, 16);
    let mut h = harness(dir.path(), SIZE);
    drop_files(&mut h, &[&vol]);
    settle(&mut h);
    // A view unlike the defaults: camera turned, zoomed and panned, the
    // fire preset, 96 slices, pre-integrated (the default).
    let mut cam = h.state().view().camera;
    cam.orbit(80.0, -30.0);
    cam.zoom(1.3);
    cam.target = [0.05, -0.03, 0.0];
    h.state_mut().apply(Command::Camera(cam));
    let mut tf = tf_model::preset("fire").unwrap();
    tf.range = h.state().view().tf.range;
    h.state_mut().apply(Command::SetTf(tf));
    let mut v = h.state().view().clone();
    v.render.slices = 96;
    v.crosshair = [5, 7, 3];
    h.state_mut().apply(Command::SetView(Box::new(v)));
    settle_3d(&mut h);
    let session = dir.path().join("view.volscope.ron");
    h.state_mut()
        .apply(Command::SaveSession(Some(session.clone())));
    let gui_exr = dir.path().join("gui.exr");
    let gui_png = dir.path().join("gui-all.png");
    export(
        &mut h,
        ExportSettings {
            views: ExportViews::Volume3d,
            format: ExportFormat::Exr,
            size: ExportSize::Custom([96, 80]),
            path: Some(gui_exr.clone()),
        },
    );
    export(
        &mut h,
        ExportSettings {
            views: ExportViews::All,
            format: ExportFormat::Png,
            size: ExportSize::Custom([160, 120]),
            path: Some(gui_png.clone()),
        },
    );
    // The same session through the CLI, on the same adapter.
    let adapter = h.state().adapter_name().to_string();
    let adapter = adapter
        .rsplit_once(" (")
        .map_or(adapter.as_str(), |(n, _)| n);
    let cli = |out: &Path, size: &str, views: &str| {
        let o = Process::new(env!("CARGO_BIN_EXE_volscope"))
            .args(["render", "--session"])
            .arg(&session)
            .arg("-o")
            .arg(out)
            .args(["--size", size, "--views", views, "--adapter", adapter])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        assert!(
            o.status.success(),
            "{text}{}",
            String::from_utf8_lossy(&o.stderr)
        );
        text
    };
    let cli_exr = dir.path().join("cli.exr");
    let said = cli(&cli_exr, "96x80", "3d");
    assert!(said.contains("96 slices"), "{said}");
    let cli_png = dir.path().join("cli-all.png");
    cli(&cli_png, "160x120", "all");

    // Tolerance: both run the same shaders on lavapipe through the same
    // code (gui::scene), each on its own device; lavapipe is deterministic,
    // so the images should agree to float rounding. 1e-4 of linear value
    // allows for that and still fails on any setting that differs (a
    // slice more or less changes values by ~1e-3, a camera step by more).
    let (a, b) = (exr_pixels(&gui_exr), exr_pixels(&cli_exr));
    assert_eq!((a.0, a.1), (96, 80));
    assert_eq!((b.0, b.1), (96, 80));
    let max =
        a.2.iter()
            .zip(&b.2)
            .flat_map(|(p, q)| (0..4).map(move |c| (p[c] - q[c]).abs()))
            .fold(0.0f32, f32::max);
    eprintln!("session render, viewer vs CLI: max |Δ| = {max:e} (linear)");
    assert!(max <= 1e-4, "viewer and CLI differ by {max}");
    let covered = a.2.iter().filter(|p| p[3] > 0.05).count();
    assert!(
        covered > 300,
        "the image is not blank: {covered} pixels covered"
    );
    // The pan moved the image: its coverage is not centred.
    let centroid_x =
        a.2.iter()
            .enumerate()
            .filter(|(_, p)| p[3] > 0.05)
            .map(|(i, _)| (i % 96) as f64)
            .sum::<f64>()
            / covered as f64;
    assert!(
        (centroid_x - 47.5).abs() > 1.0,
        "pan not applied: x̄ = {centroid_x}"
    );

    let (pa, pb) = (
        image::open(&gui_png).unwrap().to_rgb8(),
        image::open(&cli_png).unwrap().to_rgb8(),
    );
    assert_eq!(pa.dimensions(), pb.dimensions());
    let max8 = pa
        .as_raw()
        .iter()
        .zip(pb.as_raw())
        .map(|(x, y)| x.abs_diff(*y))
        .max()
        .unwrap();
    eprintln!("all views PNG, viewer vs CLI: max |Δ| = {max8} of 255");
    assert!(max8 <= 1, "composites differ by {max8}/255");

    // The CLI embeds the session it rendered, which is the app's view.
    let (j, s) = embedded(&image_out::read_exr_settings(&cli_exr).unwrap());
    assert_eq!(s.view, *h.state().view());
    assert_eq!(j["settings"]["classify"], "preint");
    assert_eq!(j["slices"], 96);
}

#[test]
fn a_session_file_opens_from_file_open_and_drop_with_its_layout() {
    let dir = tempfile::tempdir().unwrap();
    let vol = write_ramp(dir.path(), 8, 8, 8);
    let mut h = harness(dir.path(), SIZE);
    drop_files(&mut h, &[&vol]);
    settle(&mut h);
    h.state_mut().apply(Command::SetLayout(Layout::Row));
    let mut v = h.state().view().clone();
    v.render.path = RenderPath::Compute;
    h.state_mut().apply(Command::SetView(Box::new(v)));
    let session = dir.path().join("s.volscope.ron");
    h.state_mut()
        .apply(Command::SaveSession(Some(session.clone())));
    let text = std::fs::read_to_string(&session).unwrap();
    assert!(text.contains("layout: Row"), "{text}");
    h.state_mut().apply(Command::SetLayout(Layout::Grid));
    h.state_mut().apply(Command::LoadDefault);
    h.step();
    // File → Open hands the path to the same place a drop does.
    h.state_mut().apply(Command::Open(session.clone()));
    settle(&mut h);
    assert_eq!(h.state().document().path.as_ref(), Some(&vol));
    assert_eq!(h.state().view().layout, Layout::Row);
    assert_eq!(h.state().view().render.path, RenderPath::Compute);
}

fn rect_of(h: &Harness<'_, VolscopeApp>, id: ViewId) -> egui::Rect {
    h.state()
        .view_rects()
        .iter()
        .find(|(v, _)| *v == id)
        .map(|(_, r)| *r)
        .expect("view is laid out")
}

#[test]
fn switching_layout_moves_the_views() {
    use volscope::session::state::Axis;
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), SIZE);
    h.step();
    h.step();
    let ids = [
        ViewId::Volume,
        ViewId::Slice(Axis::Z),
        ViewId::Slice(Axis::Y),
        ViewId::Slice(Axis::X),
    ];
    let area = ids
        .iter()
        .map(|i| rect_of(&h, *i))
        .reduce(|a, b| a.union(b))
        .unwrap();
    let gap = 2.0;
    let near = |a: f32, b: f32| (a - b).abs() < 0.51;
    // 2×2: four equal quarters.
    assert_eq!(h.state().view().layout, Layout::Grid);
    let q = rect_of(&h, ViewId::Volume);
    assert!(
        near(q.width(), (area.width() - gap) / 2.0),
        "{q:?} in {area:?}"
    );
    assert!(near(rect_of(&h, ids[3]).min.x, q.max.x + gap));

    // L: 3D + 3 slices. The 3D view is two thirds wide and full height;
    // the slices are stacked in the last third.
    h.key_press(egui::Key::L);
    h.step();
    h.step();
    assert_eq!(h.state().view().layout, Layout::OneAndThree);
    let big = rect_of(&h, ViewId::Volume);
    assert!(near(big.height(), area.height()), "{big:?}");
    assert!(
        (big.width() - (area.width() - gap) * 2.0 / 3.0).abs() <= 1.0,
        "{big:?}"
    );
    let small: Vec<egui::Rect> = ids[1..].iter().map(|i| rect_of(&h, *i)).collect();
    let small_h = (area.height() - 2.0 * gap) / 3.0;
    for (k, r) in small.iter().enumerate() {
        assert!(near(r.min.x, big.max.x + gap), "{r:?}");
        assert!(near(r.max.x, area.max.x), "{r:?}");
        assert!(near(r.height(), small_h), "{r:?}");
        assert!(
            near(r.min.y, area.min.y + k as f32 * (small_h + gap)),
            "{r:?}"
        );
    }

    // The menu's radio: a row of four equal columns, in view order.
    h.get_by_label("View").click();
    h.step();
    h.step();
    h.step();
    h.get_by_label("Layout: Row of four").click();
    h.step();
    h.step();
    assert_eq!(h.state().view().layout, Layout::Row);
    let cw = (area.width() - 3.0 * gap) / 4.0;
    for (k, id) in ids.iter().enumerate() {
        let r = rect_of(&h, *id);
        assert!(
            near(r.width(), cw) && near(r.height(), area.height()),
            "{r:?}"
        );
        assert!(
            near(r.min.x, area.min.x + k as f32 * (cw + gap)),
            "{id:?} {r:?}"
        );
    }
    // Maximising still works from any layout, and Esc comes back to it.
    h.state_mut()
        .apply(Command::Maximise(Some(ViewId::Slice(Axis::Y))));
    h.step();
    assert_eq!(h.state().view_rects().len(), 1);
    assert!(near(rect_of(&h, ids[2]).width(), area.width()));
    h.key_press(egui::Key::Escape);
    h.step();
    h.step();
    assert_eq!(h.state().view_rects().len(), 4);
    assert_eq!(h.state().view().layout, Layout::Row);
    // The layout is part of the session.
    let s = h.state().session();
    assert_eq!(
        Session::from_ron(&s.to_ron().unwrap()).unwrap().view.layout,
        Layout::Row
    );
}
