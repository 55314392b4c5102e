//! A/B comparison in the GUI: load B beside A (Shift+drop), swap the views
//! between them, the difference heat map and its probe, and a B that does
//! not fit A refused with everything kept as it was.

mod gui_common;

use egui::{Color32, Key, Modifiers, Pos2, Vec2};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use gui_common::*;
use std::path::{Path, PathBuf};
use volscope::bake::{bake, BakeOptions, Kind};
use volscope::gui::compare::CompareMode;
use volscope::gui::VolscopeApp;
use volscope::session::state::{Axis, ViewId};
use volscope::volume::Samples;

const SIZE: [f32; 2] = [1440.0, 900.0];
const N: u32 = 16;
/// The voxel B changes; z = 8 is the slice the XY view shows on load
/// (the crosshair starts at the centre).
const CHANGED: [u32; 3] = [5, 6, 8];
/// How much B's stored byte differs there.
const DELTA: u8 = 40;

fn sphere_bytes() -> Vec<u8> {
    let v = bake(
        Kind::Sphere,
        &BakeOptions {
            size: Some(N),
            ..Default::default()
        },
        None,
    )
    .unwrap();
    match v.data() {
        Samples::U8(b) => b.clone().into_vec(),
        other => panic!("expected u8, got {:?}", other.sample_type()),
    }
}

fn index(ijk: [u32; 3]) -> usize {
    (ijk[0] + N * (ijk[1] + N * ijk[2])) as usize
}

/// A: the baked sphere; B: a copy with one voxel lowered by `DELTA`.
/// Returns (A's path, B's path, A's byte there, B's byte there).
fn write_pair(dir: &Path) -> (PathBuf, PathBuf, u8, u8) {
    let a = sphere_bytes();
    let mut b = a.clone();
    let i = index(CHANGED);
    assert!(a[i] >= DELTA + 20, "the sphere is bright there: {}", a[i]);
    b[i] = a[i] - DELTA;
    let pa = dir.join(format!("sphere_{N}x{N}x{N}_uint8.raw"));
    let pb = dir.join(format!("sphereb_{N}x{N}x{N}_uint8.raw"));
    std::fs::write(&pa, &a).unwrap();
    std::fs::write(&pb, &b).unwrap();
    (pa, pb, a[i], b[i])
}

/// Drop one file with Shift held: compare with it.
fn shift_drop(h: &mut Harness<'_, VolscopeApp>, f: &Path) {
    h.input_mut()
        .events
        .push(egui::Event::ModifiersChanged(Modifiers::SHIFT));
    drop_files(h, &[f]);
    h.input_mut()
        .events
        .push(egui::Event::ModifiersChanged(Modifiers::NONE));
    h.step();
}

/// Screen point of voxel (i, j)'s centre in the XY view at fit zoom (the
/// geometry of `slice_view::effective_zoom`: 95% of the content, centred).
fn xy_point(h: &Harness<'_, VolscopeApp>, i: u32, j: u32) -> Pos2 {
    let r = h
        .state()
        .view_rects()
        .iter()
        .find(|(v, _)| *v == ViewId::Slice(Axis::Z))
        .map(|(_, r)| *r)
        .expect("XY view laid out");
    let content =
        egui::Rect::from_min_max(r.min + Vec2::new(0.0, volscope::gui::views::HEADER), r.max);
    let ppt = (content.width() / N as f32).min(content.height() / N as f32) * 0.95;
    content.center()
        + Vec2::new(
            (i as f32 + 0.5 - N as f32 / 2.0) * ppt,
            (j as f32 + 0.5 - N as f32 / 2.0) * ppt,
        )
}

fn xy_pixel(h: &Harness<'_, VolscopeApp>, i: u32, j: u32) -> Color32 {
    let img = h.state().slice_image(Axis::Z).expect("XY image drawn");
    assert_eq!(img.size, [N as usize, N as usize]);
    img.pixels[(j * N + i) as usize]
}

fn mode(h: &Harness<'_, VolscopeApp>) -> CompareMode {
    h.state().comparison().expect("a comparison").mode
}

#[test]
fn a_b_toggle_and_the_difference_view_find_the_changed_voxel() {
    let dir = tempfile::tempdir().unwrap();
    let (pa, pb, va, vb) = write_pair(dir.path());
    let mut h = harness(dir.path(), SIZE);
    drop_files(&mut h, &[&pa]);
    settle(&mut h);
    assert!(h.state().comparison().is_none());
    shift_drop(&mut h, &pb);
    settle(&mut h);
    let app = h.state();
    assert_eq!(
        app.document().name,
        pa.file_name().unwrap().to_str().unwrap()
    );
    let c = app.comparison().expect("B loaded and compared");
    assert_eq!(c.b.name, pb.file_name().unwrap().to_str().unwrap());
    assert_eq!(c.mode, CompareMode::A);
    // One voxel differs by DELTA steps of 1/255: the report says so.
    let want = DELTA as f64 / 255.0;
    assert!(
        (c.report.channels[0].max - want).abs() < 1e-6,
        "{:?}",
        c.report.channels
    );
    assert_eq!(c.report.channels[0].worst_voxel, CHANGED);
    let rms = (want * want / (N * N * N) as f64).sqrt();
    assert!((c.report.channels[0].rms - rms).abs() < 1e-6);
    assert!((c.max - want as f32).abs() < 1e-6);
    assert_eq!(app.view().crosshair[2], CHANGED[2]);
    // The panel shows the numbers and the scale in file steps.
    assert!(h
        .query_all_by_label_contains("40 steps of 1/255")
        .next()
        .is_some());

    // A on screen: the XY pixel at the changed voxel is A's.
    h.step();
    let pix_a = xy_pixel(&h, CHANGED[0], CHANGED[1]);
    let neighbour_a = xy_pixel(&h, CHANGED[0] + 1, CHANGED[1]);

    // The key B swaps to B: that pixel changes, its neighbour does not, and
    // the probe reads B's value.
    h.key_press(Key::B);
    h.step();
    h.step();
    assert_eq!(mode(&h), CompareMode::B);
    assert_eq!(
        h.state().shown_document().name,
        "sphereb_16x16x16_uint8.raw"
    );
    let pix_b = xy_pixel(&h, CHANGED[0], CHANGED[1]);
    assert_ne!(pix_a, pix_b, "the XY view shows B");
    assert_eq!(xy_pixel(&h, CHANGED[0] + 1, CHANGED[1]), neighbour_a);
    let at = xy_point(&h, CHANGED[0], CHANGED[1]);
    h.hover_at(at);
    h.step();
    h.step();
    let p = h.state().probe().expect("probe over the XY view").clone();
    assert_eq!(p.ijk, CHANGED);
    assert_eq!(p.raw, vec![vb.to_string()]);
    // The labelled control swaps back to A.
    h.get_by_label("Show A").click();
    h.step();
    h.step();
    assert_eq!(mode(&h), CompareMode::A);
    assert_eq!(xy_pixel(&h, CHANGED[0], CHANGED[1]), pix_a);

    // Difference view: only the changed voxel is lit, at the top of the
    // scale; the probe reports A, B and A - B there.
    h.get_by_label("Difference |A-B|").click();
    h.step();
    h.step();
    assert_eq!(mode(&h), CompareMode::Difference);
    let img = h.state().slice_image(Axis::Z).unwrap().clone();
    for j in 0..N {
        for i in 0..N {
            let c = img.pixels[(j * N + i) as usize];
            if [i, j] == [CHANGED[0], CHANGED[1]] {
                assert_eq!(c, Color32::WHITE, "the largest |A-B| is white");
            } else {
                assert_eq!(c, Color32::BLACK, "({i}, {j}) is equal in A and B");
            }
        }
    }
    h.hover_at(at + Vec2::new(1.0, 0.0));
    h.step();
    h.step();
    let p = h.state().probe().expect("probe over the heat map").clone();
    assert_eq!(p.ijk, CHANGED);
    let cp = p.compare.expect("the probe reads A and B");
    let (fa, fb) = (va as f32 / 255.0, vb as f32 / 255.0);
    assert!((cp.a[0] - fa).abs() < 1e-6, "{cp:?}");
    assert!((cp.b[0] - fb).abs() < 1e-6, "{cp:?}");
    assert!((cp.diff[0] - DELTA as f32 / 255.0).abs() < 1e-6, "{cp:?}");
    // The probe panel lists the three.
    assert!(h.query_by_label("A-B").is_some());
    // A neighbour reads equal.
    h.hover_at(xy_point(&h, CHANGED[0] + 1, CHANGED[1]));
    h.step();
    h.step();
    let p = h.state().probe().unwrap().clone();
    assert_eq!(p.ijk, [CHANGED[0] + 1, CHANGED[1], CHANGED[2]]);
    assert_eq!(p.compare.unwrap().diff, vec![0.0]);
    // D toggles the difference view off again.
    h.key_press(Key::D);
    h.step();
    assert_eq!(mode(&h), CompareMode::A);

    if let Some(out) = std::env::var_os("VOLSCOPE_COMPARE_SHOT") {
        h.get_by_label("Difference |A-B|").click();
        h.step();
        h.hover_at(at);
        // Let the toasts time out (a few seconds at the harness' 60 steps
        // per second) so they do not cover the colour bar.
        for _ in 0..700 {
            h.step();
        }
        let img = h.render().expect("render the window");
        img.save(&out).expect("write the screenshot");
    }
}

/// The newest "could not compare" line in the log.
fn last_compare_error(h: &Harness<'_, VolscopeApp>) -> String {
    h.state()
        .log()
        .entries()
        .iter()
        .rev()
        .find(|e| e.text.contains("could not compare"))
        .map(|e| e.text.clone())
        .expect("a refusal in the log")
}

#[test]
fn a_b_that_does_not_fit_a_is_refused_and_nothing_changes() {
    let dir = tempfile::tempdir().unwrap();
    let (pa, pb, _, _) = write_pair(dir.path());
    let small = dir.path().join("small_16x16x8_uint8.raw");
    std::fs::write(&small, vec![7u8; 16 * 16 * 8]).unwrap();
    let broken = dir.path().join("broken_16x16x16_uint8.raw");
    std::fs::write(&broken, [1u8; 10]).unwrap();
    let mut h = harness(dir.path(), SIZE);
    drop_files(&mut h, &[&pa]);
    settle(&mut h);

    // No comparison yet: a wrong-sized B leaves none.
    shift_drop(&mut h, &small);
    settle(&mut h);
    assert!(h.state().comparison().is_none());
    let err = last_compare_error(&h);
    assert!(
        err.contains("small_16x16x8_uint8.raw") && err.contains("dimensions differ"),
        "{err}"
    );
    assert_eq!(h.state().document().name, "sphere_16x16x16_uint8.raw");

    // With B loaded and shown, a wrong-sized or unreadable C changes nothing.
    shift_drop(&mut h, &pb);
    settle(&mut h);
    h.key_press(Key::B);
    h.step();
    let before = h.state().comparison().unwrap().report.channels[0].max;
    for bad in [&small, &broken] {
        shift_drop(&mut h, bad);
        settle(&mut h);
        let app = h.state();
        let c = app.comparison().expect("the comparison is kept");
        assert_eq!(c.b.name, "sphereb_16x16x16_uint8.raw");
        assert_eq!(c.mode, CompareMode::B);
        assert_eq!(c.report.channels[0].max, before);
        assert_eq!(app.document().name, "sphere_16x16x16_uint8.raw");
        let err = last_compare_error(&h);
        let name = bad.file_name().unwrap().to_str().unwrap();
        assert!(
            err.contains("could not compare") && err.contains(name),
            "{err}"
        );
    }
    // Closing forgets B and shows A again.
    h.get_by_label("Close comparison").click();
    h.step();
    assert!(h.state().comparison().is_none());
    assert_eq!(h.state().shown_document().name, "sphere_16x16x16_uint8.raw");
}
