//! The viewer on anatomical files, driven through egui_kittest: the
//! display convention (radiological / neurological) flips the slice views
//! and is saved in the session, and a file with more than 4 components per
//! voxel is stepped through one component at a time.

mod gui_common;

use egui_kittest::kittest::Queryable;
use gui_common::*;
use volscope::session::orientation::{self, Convention};
use volscope::session::state::Axis;

const SIZE: [f32; 2] = [1440.0, 900.0];

/// A 6×5×4 NRRD in LPS with `comps` components per voxel (component c of
/// voxel (i, j, k) is i + 10j + 100k + 1000c, u16).
fn write_nrrd(dir: &std::path::Path, name: &str, comps: u32) -> std::path::PathBuf {
    let (kind0, size0, dir0) = if comps > 1 {
        ("3D-masked-symmetric-matrix ", format!("{comps} "), "none ")
    } else {
        ("", String::new(), "")
    };
    let header = format!(
        "NRRD0004\ntype: ushort\ndimension: {}\nspace: left-posterior-superior\nsizes: {size0}6 5 4\n\
space directions: {dir0}(1,0,0) (0,1,0) (0,0,1)\nkinds: {kind0}domain domain domain\nendian: little\n\
encoding: raw\nspace origin: (0,0,0)\n\n",
        if comps > 1 { 4 } else { 3 }
    );
    let mut b = header.into_bytes();
    for k in 0..4u16 {
        for j in 0..5u16 {
            for i in 0..6u16 {
                for c in 0..comps as u16 {
                    b.extend_from_slice(&(i + 10 * j + 100 * k + 1000 * c).to_le_bytes());
                }
            }
        }
    }
    let p = dir.join(name);
    std::fs::write(&p, b).unwrap();
    p
}

#[test]
fn the_display_convention_flips_anatomical_slices_and_is_saved() {
    let dir = tempfile::tempdir().unwrap();
    let f = write_nrrd(dir.path(), "lps.nrrd", 1);
    let mut h = harness(dir.path(), SIZE);
    drop_files(&mut h, &[&f]);
    settle(&mut h);
    let grid = h.state().document().volume.grid;
    assert_eq!(grid.frame.name(), "LPS");
    assert_eq!(h.state().view().convention, Convention::Radiological);
    let radio = orientation::of(&grid, Axis::Z, h.state().view().convention);
    assert_eq!(radio.letters, Some(['R', 'L', 'A', 'P']));
    h.get_by_label("Neurological (R on the right)").click();
    settle(&mut h);
    let view = h.state().view().clone();
    assert_eq!(view.convention, Convention::Neurological);
    let neuro = orientation::of(&grid, Axis::Z, view.convention);
    assert_eq!(neuro.letters, Some(['L', 'R', 'A', 'P']));
    assert_ne!(neuro.flip_u, radio.flip_u);
    // Saved with the session.
    let ron = ron::to_string(&view).unwrap();
    let back: volscope::session::state::ViewState = ron::from_str(&ron).unwrap();
    assert_eq!(back.convention, Convention::Neurological);
}

#[test]
fn a_tensor_file_steps_through_its_components() {
    let dir = tempfile::tempdir().unwrap();
    let f = write_nrrd(dir.path(), "dti.nrrd", 7);
    let mut h = harness(dir.path(), SIZE);
    drop_files(&mut h, &[&f]);
    settle(&mut h);
    assert_eq!(h.state().document().components(), Some((0, 7)));
    assert_eq!(h.state().document().volume.value(1, 2, 3, 0), 321.0);
    h.get_by_label(">").click();
    settle(&mut h);
    assert_eq!(h.state().document().components(), Some((1, 7)));
    assert_eq!(h.state().document().volume.value(1, 2, 3, 0), 1321.0);
    assert!(h.query_all_by_label_contains("2 of 7").next().is_some());
    h.get_by_label("<").click();
    settle(&mut h);
    assert_eq!(h.state().document().components(), Some((0, 7)));
}

#[test]
fn ct_window_presets_by_key_and_the_overlay_starts_off_for_physical_data() {
    use volscope::session::state::{Mapping, ViewId};
    let dir = tempfile::tempdir().unwrap();
    let f = write_nrrd(dir.path(), "ct.nrrd", 1);
    let mut h = harness(dir.path(), SIZE);
    drop_files(&mut h, &[&f]);
    settle(&mut h);
    // Integers taken at their value in a patient frame: negative values are
    // data, so the negative/NaN overlay starts off.
    assert!(!h.state().view().bad_value_overlay);
    let rect = h
        .state()
        .view_rects()
        .iter()
        .find(|(v, _)| *v == ViewId::Slice(Axis::Z))
        .map(|(_, r)| *r)
        .expect("XY view laid out");
    h.hover_at(rect.center());
    h.step();
    h.key_press(egui::Key::Num4);
    settle(&mut h);
    assert_eq!(
        h.state().view().mapping,
        Mapping::WindowLevel {
            window: 2800.0,
            level: 600.0
        },
        "key 4 is the bone window"
    );
    h.key_press(egui::Key::Num5);
    settle(&mut h);
    assert_eq!(
        h.state().view().mapping,
        Mapping::WindowLevel {
            window: 1500.0,
            level: -600.0
        },
        "key 5 is the lung window"
    );
    // A texture (normalized raw) keeps the overlay on.
    let ramp = write_ramp(dir.path(), 8, 8, 8);
    drop_files(&mut h, &[&ramp]);
    settle(&mut h);
    assert!(h.state().view().bad_value_overlay);
}
