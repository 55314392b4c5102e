//! A dropped folder of DICOM slices opens as one volume, and the loader
//! reports how many of its files have been read.

mod gui_common;

use gui_common::*;
use std::path::PathBuf;
use volscope::gui::loader::{load_document_with_progress, LoadRequest};

fn series() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/dicom_series")
}

#[test]
fn a_dropped_dicom_folder_opens_as_a_volume() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), [1440.0, 900.0]);
    drop_files(&mut h, &[&series()]);
    settle(&mut h);
    let d = h.state().document();
    assert_eq!(d.volume.format, "dicom");
    assert_eq!(d.volume.dims().to_array(), [16, 16, 8]);
    assert!(
        h.state().title().contains("dicom_series"),
        "{}",
        h.state().title()
    );
}

#[test]
fn loading_a_series_reports_files_read() {
    let seen = std::sync::Mutex::new(Vec::new());
    let req = LoadRequest {
        path: series(),
        raw: None,
        reload: false,
        component: 0,
    };
    let d = load_document_with_progress(
        &req,
        &|done, total| seen.lock().unwrap().push((done, total)),
        0,
    )
    .expect("the series loads");
    assert_eq!(d.volume.dims().to_array(), [16, 16, 8]);
    let seen = seen.into_inner().unwrap();
    assert!(!seen.is_empty(), "progress was reported");
    let total = seen[0].1;
    assert!(total >= 8, "{seen:?}");
    assert!(seen.iter().all(|&(d, t)| t == total && d <= t), "{seen:?}");
    assert!(
        seen.iter().any(|&(d, _)| d == total),
        "it reaches the end: {seen:?}"
    );
}

#[test]
fn the_slice_views_start_with_the_files_window() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), [1440.0, 900.0]);
    drop_files(&mut h, &[&series()]);
    settle(&mut h);
    assert_eq!(h.state().document().file_window(), Some((40.0, 400.0)));
    assert_eq!(
        h.state().view().mapping,
        volscope::session::state::Mapping::WindowLevel {
            window: 400.0,
            level: 40.0
        }
    );
}
