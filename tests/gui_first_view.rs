//! What a file opens with, through egui_kittest on lavapipe: colour
//! textures in their stored colours in the slice views, the Scene preview
//! on the use the file's recipe or data suggests (on that use's receiver),
//! and the whole box in the 3D view at any window shape and layout.

mod gui_common;

use egui_kittest::Harness;
use gui_common::*;
use std::path::{Path, PathBuf};
use volscope::bake::{bake, BakeOptions, Kind};
use volscope::gui::{AppConfig, VolscopeApp};
use volscope::scene::Use;
use volscope::session::state::{Axis, Layout, Mapping, ViewId};

fn opened(file: &Path, size: [f32; 2]) -> Harness<'static, VolscopeApp> {
    let mut h = harness_with(
        size,
        AppConfig {
            start: Default::default(),
            file: Some(file.to_path_buf()),
            persist: false,
            screenshot_dir: None,
            autosave: None,
        },
    );
    h.step();
    settle(&mut h);
    h
}

fn baked(dir: &Path, kind: Kind, name: &str) -> PathBuf {
    let o = BakeOptions {
        size: Some(16),
        ..Default::default()
    };
    let v = bake(kind, &o, None).unwrap();
    let p = dir.join(name);
    volscope::formats::save(&v, &p, &Default::default()).unwrap();
    p
}

#[test]
fn a_colour_texture_shows_its_stored_colours_and_a_window_is_one_click_away() {
    let dir = tempfile::tempdir().unwrap();
    let marble = baked(dir.path(), Kind::Marble, "marble.ktx2");
    let mut h = opened(&marble, [1400.0, 900.0]);
    assert_eq!(h.state().view().mapping, Mapping::Stored);
    // The XY slice's pixels are the stored RGB, voxel for voxel.
    let v = h.state().document().volume.clone();
    let z = h.state().view().crosshair[2];
    let img = h.state().slice_image(Axis::Z).expect("an XY slice").clone();
    assert_eq!(img.size, [16, 16]);
    let mut differ = 0;
    for j in 0..16u32 {
        for i in 0..16u32 {
            let want = [0, 1, 2].map(|c| (v.value(i, j, z, c) * 255.0).round() as u8);
            // Rows run top to bottom as j falls or rises by the view's
            // convention: accept the pixel in either row.
            let row = |r: u32| img.pixels[(r * 16 + i) as usize].to_array();
            let got = [row(j), row(15 - j)];
            if !got.iter().any(|p| p[..3] == want) {
                differ += 1;
            }
        }
    }
    assert_eq!(differ, 0, "pixels not in their stored colours");
    // One click on Window/level starts a window over the channel's range.
    let label = "Window/level";
    use egui_kittest::kittest::Queryable;
    h.get_by_label(label).scroll_to_me();
    h.step();
    h.get_by_label(label).click();
    for _ in 0..3 {
        h.step();
    }
    assert!(
        matches!(h.state().view().mapping, Mapping::WindowLevel { .. }),
        "{:?}",
        h.state().view().mapping
    );
}

#[test]
fn a_scalar_keeps_the_automatic_window() {
    let dir = tempfile::tempdir().unwrap();
    let p = baked(dir.path(), Kind::PointLight, "light.dds");
    let h = opened(&p, [1400.0, 900.0]);
    assert!(matches!(
        h.state().view().mapping,
        Mapping::WindowLevel { .. }
    ));
}

#[test]
fn the_scene_preview_starts_on_the_files_use_and_receiver() {
    let dir = tempfile::tempdir().unwrap();
    for (kind, name, want, shape) in [
        // Recipes: KTX2 and NIfTI keep them.
        (Kind::Marble, "marble.ktx2", Use::Solid, "vase"),
        (Kind::SpecularLut, "spec.nii", Use::Specular, "sphere"),
        // No room for one: the data decides.
        (Kind::TubeLight, "tube.dds", Use::LightVector, "wall"),
        (Kind::Marble, "marble.dds", Use::Solid, "vase"),
        (Kind::PointLight, "light.dds", Use::Attenuation, "floor"),
    ] {
        let p = baked(dir.path(), kind, name);
        let h = opened(&p, [1400.0, 900.0]);
        let s = &h.state().view().scene;
        assert_eq!((s.usage(), s.geometry.as_str()), (want, shape), "{name}");
        assert_eq!(s.usage, None, "{name}: the use is the file's, not a choice");
    }
}

/// A NRRD of 48×20×12 voxels spaced 1, 1 and 3: a box of 48×20×36.
fn anisotropic(dir: &Path) -> PathBuf {
    let p = dir.join("aniso.nrrd");
    let mut b = b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 48 20 12\n\
space: left-posterior-superior\nspace directions: (1,0,0) (0,1,0) (0,0,3)\n\
space origin: (0,0,0)\nencoding: raw\n\n"
        .to_vec();
    b.extend((0..48 * 20 * 12).map(|i| (i % 251) as u8));
    std::fs::write(&p, b).unwrap();
    p
}

/// Every corner of the box inside the 3D view's image.
fn assert_box_in_view(h: &Harness<'_, VolscopeApp>, what: &str) {
    let app = h.state();
    let half = app.document().box_half();
    let (_, r) = *app
        .view_rects()
        .iter()
        .find(|(v, _)| *v == ViewId::Volume)
        .expect("a 3D view");
    let c = r.with_min_y(r.min.y + volscope::gui::views::HEADER);
    let aspect = c.width() / c.height();
    let cam = app.view().camera;
    let m = cam.clip_from_view(aspect) * cam.view_from_world();
    for i in 0..8 {
        let p = glam::Vec3::from(std::array::from_fn::<f32, 3, _>(|a| {
            if i >> a & 1 == 1 {
                half[a]
            } else {
                -half[a]
            }
        }));
        let ndc = m.project_point3(p);
        assert!(
            ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0,
            "{what}: corner {p} at {ndc} is outside the {}x{} view",
            c.width(),
            c.height()
        );
    }
}

#[test]
fn the_first_frame_and_reset_view_fit_the_whole_box() {
    let dir = tempfile::tempdir().unwrap();
    let p = anisotropic(dir.path());
    let mut h = opened(&p, [1400.0, 900.0]);
    settle_3d(&mut h);
    assert_box_in_view(&h, "2x2, 1400x900");
    h.state_mut()
        .apply(volscope::gui::command::Command::SetLayout(
            Layout::OneAndThree,
        ));
    for _ in 0..4 {
        h.step();
    }
    assert_box_in_view(&h, "3D + 3 slices");
    h.state_mut()
        .apply(volscope::gui::command::Command::Maximise(Some(
            ViewId::Volume,
        )));
    for _ in 0..4 {
        h.step();
    }
    assert_box_in_view(&h, "3D maximised");
    // A zoom is the user's, kept; the Reset button fits again.
    h.state_mut()
        .apply(volscope::gui::command::Command::Maximise(None));
    let mut zoomed = h.state().view().camera;
    zoomed.zoom(4.0);
    h.state_mut()
        .apply(volscope::gui::command::Command::Camera(zoomed));
    for _ in 0..4 {
        h.step();
    }
    assert_eq!(h.state().view().camera.distance, zoomed.distance);
    // R over the 3D view is Reset view.
    let (_, r) = *h
        .state()
        .view_rects()
        .iter()
        .find(|(v, _)| *v == ViewId::Volume)
        .unwrap();
    h.hover_at(r.center());
    h.step();
    h.key_press(egui::Key::R);
    for _ in 0..4 {
        h.step();
    }
    let d = h.state().view().camera.distance;
    assert!(
        d > zoomed.distance,
        "R did not reset: {d} after the zoom to {}",
        zoomed.distance
    );
    assert_box_in_view(&h, "after Reset");
    // A tall, narrow window.
    h.set_size(egui::vec2(700.0, 1100.0));
    h.state_mut()
        .apply(volscope::gui::command::Command::SetLayout(Layout::Grid));
    for _ in 0..4 {
        h.step();
    }
    assert_box_in_view(&h, "2x2, 700x1100");
}
