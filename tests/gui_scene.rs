//! The viewer's Scene preview through egui_kittest on lavapipe: turned on
//! from its section, it replaces the 3D image with the volume applied to
//! geometry and shows the error against the analytic effect; the geometry
//! and image switches change the picture; a dropped mesh becomes the
//! geometry and a broken one leaves the last in place.

mod gui_common;

use egui_kittest::kittest::{NodeT, Queryable};
use egui_kittest::Harness;
use gui_common::*;
use volscope::gui::scene_preview::Show;
use volscope::gui::VolscopeApp;

const SIZE: [f32; 2] = [1440.0, 900.0];

fn steps(h: &mut Harness<'_, VolscopeApp>, n: usize) {
    for _ in 0..n {
        h.step();
    }
}

fn click(h: &mut Harness<'_, VolscopeApp>, label: &str) {
    h.get_by_label(label).scroll_to_me();
    steps(h, 30);
    h.get_by_label(label).click();
    steps(h, 3);
}

fn scene_label(h: &Harness<'_, VolscopeApp>) -> Option<String> {
    h.query_all_by_label_contains("scene: ").next().map(|n| {
        n.value()
            .or_else(|| n.accesskit_node().label().map(|s| s.to_string()))
            .unwrap_or_default()
    })
}

#[test]
fn the_scene_section_turns_the_preview_on_and_switches_geometry_and_image() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), SIZE);
    h.step();
    settle_3d(&mut h);
    click(&mut h, "Scene");
    click(&mut h, "Scene preview");
    assert!(
        h.state().view().scene.enabled,
        "the checkbox did not turn it on"
    );
    steps(&mut h, 5);
    let text = scene_label(&h).expect("the preview's error line");
    eprintln!("{text}");
    // The default volume is a bake that names its function: the error is
    // measured, in 8-bit steps.
    assert!(text.contains("baked vs analytic max"), "{text}");
    let before = h.state().view().scene.geometry.clone();
    click(&mut h, "Geometry");
    click(&mut h, "sphere");
    assert_eq!(h.state().view().scene.geometry, "sphere", "was {before}");
    click(&mut h, "|A-B|");
    assert_eq!(h.state().view().scene.show, Show::Difference);
    steps(&mut h, 5);
    assert!(scene_label(&h).is_some());
    // Saved with the session.
    assert!(h.state().session().view.scene.enabled);
}

#[test]
fn the_fog_use_composites_the_volume_over_the_scene_and_measures_it() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), SIZE);
    h.step();
    settle_3d(&mut h);
    click(&mut h, "Scene");
    click(&mut h, "Scene preview");
    steps(&mut h, 5);
    let before = scene_label(&h).expect("the preview's error line");
    click(&mut h, "Use");
    click(&mut h, "fog");
    assert_eq!(
        h.state().view().scene.usage,
        Some(volscope::scene::Use::Fog)
    );
    steps(&mut h, 5);
    let text = scene_label(&h).expect("the fog's error line");
    eprintln!("{before} -> {text}");
    assert!(
        text.contains("fog slabs vs reference integral max"),
        "{text}"
    );
    // The spacing slider appears with the fog and is in the session.
    assert!(h
        .query_all_by_label_contains("Fog slab spacing")
        .next()
        .is_some());
    let mut v = h.state().view().clone();
    v.scene.fog_spacing = 0.5;
    h.state_mut()
        .apply(volscope::gui::command::Command::SetView(Box::new(v)));
    steps(&mut h, 5);
    let finer = scene_label(&h).expect("the fog's error line");
    eprintln!("at 0.5 voxel: {finer}");
    let max = |t: &str| -> f64 {
        t.split("max ")
            .nth(1)
            .and_then(|r| r.split(' ').next())
            .and_then(|x| x.parse().ok())
            .unwrap_or(f64::NAN)
    };
    assert!(max(&finer) < max(&text), "{finer} vs {text}");
    assert_eq!(h.state().session().view.scene.fog_spacing, 0.5);
}

#[test]
fn a_dropped_mesh_becomes_the_geometry_and_a_broken_one_keeps_it() {
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("tetra.obj");
    std::fs::write(
        &obj,
        "v 0 0 0\nv 2 0 0\nv 0 2 0\nv 0 0 2\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    let mut h = harness(dir.path(), SIZE);
    h.step();
    drop_files(&mut h, &[&obj]);
    steps(&mut h, 5);
    let s = &h.state().view().scene;
    assert!(s.enabled && s.geometry == "mesh", "{s:?}");
    let bad = dir.path().join("broken.glb");
    std::fs::write(&bad, b"glTF\x02\x00\x00\x00\x10\x00\x00\x00").unwrap();
    drop_files(&mut h, &[&bad]);
    steps(&mut h, 5);
    assert_eq!(
        h.state().view().scene.geometry,
        "mesh",
        "the last geometry was lost"
    );
    assert!(
        h.state()
            .log()
            .entries()
            .iter()
            .any(|e| e.text.contains("broken.glb")),
        "no error naming the file"
    );
}

#[test]
fn a_light_sign_finding_offers_the_scene() {
    // A tube light with its vectors negated (pointing away from the light
    // its attenuation describes): the checks say light-sign, and "show in
    // scene" opens the preview on the wall with the difference image.
    let dir = tempfile::tempdir().unwrap();
    let mut v = volscope::bake::bake(
        volscope::bake::Kind::TubeLight,
        &volscope::bake::BakeOptions {
            size: Some(16),
            ..Default::default()
        },
        None,
    )
    .unwrap();
    if let volscope::volume::Samples::U8(b) = &mut v.levels[0] {
        for (i, x) in b.iter_mut().enumerate() {
            if i % 4 < 3 {
                *x = 255 - *x;
            }
        }
    }
    let p = dir.path().join("tube_negated.nrrd");
    volscope::formats::save(&v, &p, &Default::default()).unwrap();
    let mut h = harness(dir.path(), SIZE);
    drop_files(&mut h, &[&p]);
    settle(&mut h);
    click(&mut h, "Checks");
    for _ in 0..200 {
        h.step();
        if h.query_all_by_label("show in scene").next().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    assert!(
        h.query_all_by_label_contains("light-sign").next().is_some(),
        "no light-sign finding"
    );
    let button = h
        .query_all_by_label("show in scene")
        .next()
        .expect("the scene link");
    button.scroll_to_me();
    steps(&mut h, 30);
    h.query_all_by_label("show in scene")
        .next()
        .unwrap()
        .click();
    steps(&mut h, 3);
    let s = &h.state().view().scene;
    assert!(s.enabled, "{s:?}");
    assert_eq!(s.usage, Some(volscope::scene::Use::LightVector));
    assert_eq!(s.geometry, "wall");
    assert_eq!(s.show, Show::Difference);
}

#[test]
fn the_preview_probes_both_images_and_takes_the_ab_keys_and_ctrl_drag() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), SIZE);
    h.step();
    settle_3d(&mut h);
    click(&mut h, "Scene");
    click(&mut h, "Scene preview");
    assert!(h.state().view().scene.enabled);
    click(&mut h, "Geometry");
    click(&mut h, "sphere");
    assert_eq!(h.state().view().scene.geometry, "sphere");
    let r = h
        .state()
        .view_rects()
        .iter()
        .find(|(v, _)| *v == volscope::session::state::ViewId::Volume)
        .map(|(_, r)| *r)
        .expect("3D view");
    h.hover_at(r.center());
    steps(&mut h, 4);
    let probe = h
        .query_all_by_label_contains("A (baked)")
        .next()
        .map(|n| n.value().unwrap_or_default());
    if probe.is_none() {
        for n in h.query_all_by_label_contains("") {
            if let Some(l) = n.accesskit_node().label() {
                if l.contains("scene") || l.contains("pixel") {
                    eprintln!("label: {l}");
                }
            }
            if let Some(v) = n.value() {
                if v.contains("scene") || v.contains("pixel") {
                    eprintln!("value: {v}");
                }
            }
        }
    }
    let probe = probe.expect("the probe line over the surface");
    eprintln!("{probe}");
    assert!(
        probe.contains("B (analytic)") && probe.contains("LSB"),
        "{probe}"
    );
    h.key_press(egui::Key::B);
    steps(&mut h, 2);
    assert_eq!(h.state().view().scene.show, Show::Analytic);
    h.key_press(egui::Key::D);
    steps(&mut h, 2);
    assert_eq!(h.state().view().scene.show, Show::Difference);
    // Ctrl+drag to the right moves the volume to the right of the view.
    let before = h.state().view().scene.placement.translate;
    h.input_mut()
        .events
        .push(egui::Event::ModifiersChanged(egui::Modifiers::COMMAND));
    h.drag_at(r.center());
    h.step();
    for i in 1..=5 {
        h.hover_at(r.center() + egui::vec2(10.0 * i as f32, 0.0));
        h.step();
    }
    h.drop_at(r.center() + egui::vec2(50.0, 0.0));
    h.step();
    h.input_mut()
        .events
        .push(egui::Event::ModifiersChanged(egui::Modifiers::NONE));
    steps(&mut h, 2);
    let after = h.state().view().scene.placement.translate;
    let moved: f64 = (0..3)
        .map(|i| (after[i] - before[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(moved > 0.05, "placement {before:?} -> {after:?}");
}
