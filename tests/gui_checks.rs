//! The checks panel: the report of `volscope check`, computed in the
//! background on load, with a "show" button that moves the slice views to a
//! finding's worst voxel.

mod gui_common;

use egui_kittest::kittest::Queryable;
use gui_common::*;

#[test]
fn show_moves_the_crosshair_to_the_worst_voxel() {
    let dir = tempfile::tempdir().unwrap();
    // A smooth f32 volume with one NaN at (5, 2, 3): the "non-finite"
    // error is the first finding and names that voxel.
    let (w, h, d) = (8u32, 6u32, 4u32);
    let mut bytes = Vec::new();
    for k in 0..d {
        for j in 0..h {
            for i in 0..w {
                let v = if (i, j, k) == (5, 2, 3) {
                    f32::NAN
                } else {
                    (i + j + k) as f32 / 20.0
                };
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    let f = dir.path().join("nan_8x6x4_float32.raw");
    std::fs::write(&f, bytes).unwrap();
    let mut hs = harness(dir.path(), [1440.0, 900.0]);
    drop_files(&mut hs, &[&f]);
    settle(&mut hs);
    for _ in 0..200 {
        if hs.state().document().checks.get().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
        hs.step();
    }
    let report = hs
        .state()
        .document()
        .checks
        .get()
        .expect("checks ran in the background")
        .clone();
    assert_eq!(report.findings[0].id, "non-finite");
    assert_eq!(report.findings[0].voxel, Some([5, 2, 3]));
    hs.get_by_label("Checks").click();
    hs.step();
    hs.step();
    assert_ne!(hs.state().view().crosshair, [5, 2, 3]);
    hs.get_all_by_label("show")
        .next()
        .expect("a show button")
        .click();
    hs.step();
    hs.step();
    assert_eq!(hs.state().view().crosshair, [5, 2, 3]);
}
