//! DICOM end to end: the real files in ../shared/data/dicom/ against a
//! reference reader, and the small fixtures in tests/data/ written by
//! tests/data/make_dicom_series.py (a series with shuffled names and a gap,
//! a second series, mixed sizes, enhanced multi-frame, deflate, JPEG, and
//! an unsupported JPEG 2000 file).
//!
//! Where ../shared is missing (a user's own checkout) the tests that need it
//! print why they skip and pass; the rest still run.

use std::path::{Path, PathBuf};
use std::process::Command;
use volscope::formats::{self, dicom, FormatError, LoadOptions};
use volscope::volume::{Dims, SampleType, Volume};

fn shared() -> Option<PathBuf> {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/dicom");
    if d.is_dir() {
        Some(d)
    } else {
        eprintln!(
            "skipping: {} is not here (it comes with the project's shared data, not with a checkout)",
            d.display()
        );
        None
    }
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn load(p: &Path) -> Volume {
    formats::load(p, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn meta<'a>(v: &'a Volume, key: &str) -> Option<&'a str> {
    v.metadata
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
}

/// What pydicom 3.0.2 with numpy gives for each shared file: dims as
/// (Columns, Rows, NumberOfFrames); spacing as (PixelSpacing[1],
/// PixelSpacing[0], z) with z from GridFrameOffsetVector steps or
/// SliceThickness; values `pixel_array * DoseGridScaling` for RT dose and
/// `pixel_array * RescaleSlope + RescaleIntercept` otherwise; origin from
/// ImagePositionPatient. Obtained with `pydicom.dcmread(f)` and numpy's
/// min/max/mean on those arrays.
struct Reference {
    file: &'static str,
    dims: [u32; 3],
    spacing: [f64; 3],
    origin: [f64; 3],
    min: f64,
    max: f64,
    mean: f64,
    ty: SampleType,
}

const REFERENCE: [Reference; 6] = [
    Reference {
        file: "CT_small.dcm",
        dims: [128, 128, 1],
        spacing: [0.661468, 0.661468, 5.0],
        origin: [-158.135803, -179.035797, -75.699997],
        min: -896.0,
        max: 1167.0,
        mean: -119.0738525390625,
        ty: SampleType::I16,
    },
    Reference {
        file: "MR_small.dcm",
        dims: [64, 64, 1],
        spacing: [0.3125, 0.3125, 0.8],
        origin: [-83.9063, -91.2, 6.6406],
        min: 127.0,
        max: 2145.0,
        mean: 518.88134765625,
        ty: SampleType::I16,
    },
    Reference {
        file: "MR_small_bigendian.dcm",
        dims: [64, 64, 1],
        spacing: [0.3125, 0.3125, 0.8],
        origin: [-83.9063, -91.2, 6.6406],
        min: 127.0,
        max: 2145.0,
        mean: 518.88134765625,
        ty: SampleType::I16,
    },
    Reference {
        file: "rtdose.dcm",
        dims: [10, 10, 15],
        spacing: [10.0, 10.0, 5.0],
        origin: [189.43125, 199.43125, -761.87],
        min: 0.795,
        max: 1.254,
        mean: 1.0132733333333332,
        ty: SampleType::F32,
    },
    Reference {
        file: "rtdose_expb.dcm",
        dims: [10, 10, 15],
        spacing: [10.0, 10.0, 5.0],
        origin: [189.43125, 199.43125, -761.87],
        min: 0.795,
        max: 1.254,
        mean: 1.0132733333333332,
        ty: SampleType::F32,
    },
    Reference {
        file: "rtdose_rle.dcm",
        dims: [10, 10, 15],
        spacing: [10.0, 10.0, 5.0],
        origin: [189.43125, 199.43125, -761.87],
        min: 0.795,
        max: 1.254,
        mean: 1.0132733333333332,
        ty: SampleType::F32,
    },
];

#[test]
fn shared_files_match_the_reference_reader() {
    let Some(dir) = shared() else { return };
    for r in &REFERENCE {
        let v = load(&dir.join(r.file));
        let d = v.dims();
        assert_eq!([d.w, d.h, d.d], r.dims, "{}", r.file);
        assert_eq!(v.sample_type(), r.ty, "{}", r.file);
        assert!(!v.normalized, "{}", r.file);
        for a in 0..3 {
            assert!(
                (v.grid.spacing[a] - r.spacing[a]).abs() < 1e-9,
                "{} spacing {:?}",
                r.file,
                v.grid.spacing
            );
            assert!(
                (v.grid.origin[a] - r.origin[a]).abs() < 1e-9,
                "{} origin {:?}",
                r.file,
                v.grid.origin
            );
        }
        let s = &v.stats()[0];
        // f32 storage of Gy values: a relative tolerance of f32 precision.
        let tol = |x: f64| 1e-6 * x.abs().max(1.0);
        assert!(
            (s.min - r.min).abs() < tol(r.min),
            "{} min {}",
            r.file,
            s.min
        );
        assert!(
            (s.max - r.max).abs() < tol(r.max),
            "{} max {}",
            r.file,
            s.max
        );
        assert!(
            (s.mean - r.mean).abs() < tol(r.mean),
            "{} mean {}",
            r.file,
            s.mean
        );
        assert_eq!(v.format, "dicom");
        assert!(v.warnings.is_empty(), "{}: {:?}", r.file, v.warnings);
    }
}

#[test]
fn shared_voxels_sit_where_the_reference_puts_them() {
    let Some(dir) = shared() else { return };
    // pydicom: CT a[0,0] = -849, a[7,5] (row 7, column 5) = -829.
    let ct = load(&dir.join("CT_small.dcm"));
    assert_eq!(ct.value(0, 0, 0, 0), -849.0);
    assert_eq!(ct.value(5, 7, 0, 0), -829.0);
    // MR a[0,0] = 905, a[7,5] = 533.
    let mr = load(&dir.join("MR_small.dcm"));
    assert_eq!(mr.value(0, 0, 0, 0), 905.0);
    assert_eq!(mr.value(5, 7, 0, 0), 533.0);
    // RT dose a[frame 0, 0, 0] = 1.249, a[14, 9, 9] = 0.799, a[3, 2, 1] = 1.139
    // (frames ascend in z already: GridFrameOffsetVector is 0, 5, ... 70).
    let d = load(&dir.join("rtdose.dcm"));
    assert!((d.value(0, 0, 0, 0) - 1.249).abs() < 1e-6);
    assert!((d.value(9, 9, 14, 0) - 0.799).abs() < 1e-6);
    assert!((d.value(1, 2, 3, 0) - 1.139).abs() < 1e-6);
}

#[test]
fn the_three_rtdose_variants_give_identical_volumes() {
    let Some(dir) = shared() else { return };
    let a = load(&dir.join("rtdose.dcm"));
    for f in ["rtdose_expb.dcm", "rtdose_rle.dcm"] {
        let b = load(&dir.join(f));
        assert_eq!(a.grid, b.grid, "{f}");
        assert_eq!(a.data(), b.data(), "{f}");
        assert_eq!(meta(&a, "units"), meta(&b, "units"), "{f}");
    }
}

#[test]
fn shared_metadata_says_modality_units_window_and_hides_the_patient() {
    let Some(dir) = shared() else { return };
    let ct = load(&dir.join("CT_small.dcm"));
    assert_eq!(meta(&ct, "modality"), Some("CT"));
    assert_eq!(meta(&ct, "units"), Some("HU"));
    assert!(meta(&ct, "orientation").unwrap().starts_with("axial"));
    let mr = load(&dir.join("MR_small.dcm"));
    assert_eq!(meta(&mr, "window"), Some("center 600 width 1600"));
    let dose = load(&dir.join("rtdose.dcm"));
    // This grid's DoseUnits is RELATIVE, not GY.
    assert_eq!(meta(&dose, "units"), Some("relative dose"));
    for v in [&ct, &mr, &dose] {
        assert!(meta(v, "patient name").is_none());
        assert!(v
            .metadata
            .iter()
            .all(|(_, x)| !x.contains("CompressedSamples") && !x.contains("Lastname")));
    }
    let opts = LoadOptions {
        show_phi: true,
        ..Default::default()
    };
    let ct = formats::load(&dir.join("CT_small.dcm"), &opts).unwrap();
    assert_eq!(meta(&ct, "patient name"), Some("CompressedSamples^CT1"));
}

#[test]
fn truncated_file_is_a_clear_error_naming_it() {
    let Some(dir) = shared() else { return };
    let p = dir.join("MR_truncated.dcm");
    let e = formats::load(&p, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(
            e.error,
            FormatError::Truncated {
                expected: 8192,
                actual: 8130,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("MR_truncated.dcm"), "{e}");
}

#[test]
fn a_shared_file_in_a_folder_of_its_own_is_a_series_of_one() {
    let Some(dir) = shared() else { return };
    let t = tempfile::tempdir().unwrap();
    std::fs::copy(dir.join("CT_small.dcm"), t.path().join("CT_small.dcm")).unwrap();
    let v = load(t.path());
    assert_eq!(v.dims(), Dims::new(128, 128, 1));
    assert_eq!(v.stats()[0].min, -896.0);
}

#[test]
fn series_loads_in_position_order_and_reports_the_gap() {
    let v = load(&data("dicom_series"));
    assert_eq!(v.dims(), Dims::new(16, 16, 8));
    assert_eq!(v.sample_type(), SampleType::I16);
    assert_eq!(v.grid.spacing, [0.5, 0.75, 2.5]);
    assert_eq!(v.grid.origin, [-10.0, -20.0, 0.0]);
    // Stored 1000 + 100 p + x + 16 y at position index p (5 is missing),
    // rescaled by -1024.
    let positions = [0, 1, 2, 3, 4, 6, 7, 8];
    for (k, p) in positions.iter().enumerate() {
        for (x, y) in [(0u32, 0u32), (3, 5), (15, 15)] {
            let want = (1000 + 100 * p + x as i32 + 16 * y as i32 - 1024) as f32;
            assert_eq!(v.value(x, y, k as u32, 0), want, "slice {k} ({x},{y})");
        }
    }
    assert_eq!(v.warnings.len(), 1, "{:?}", v.warnings);
    let w = &v.warnings[0];
    assert!(
        w.contains("missing") && w.contains("z = 10") && w.contains("z = 15"),
        "{w}"
    );
    assert_eq!(meta(&v, "window"), Some("center 40 width 400"));
    assert_eq!(meta(&v, "series"), Some("test CT series"));
}

#[test]
fn dropped_files_make_a_series_too() {
    let files: Vec<PathBuf> = std::fs::read_dir(data("dicom_series"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    let v = dicom::load_series(&files[..3], &LoadOptions::default()).unwrap();
    assert_eq!(v.dims().d, 3);
}

fn two_series_dir() -> tempfile::TempDir {
    let t = tempfile::tempdir().unwrap();
    for sub in ["dicom_series", "dicom_series_b"] {
        for e in std::fs::read_dir(data(sub)).unwrap() {
            let p = e.unwrap().path();
            std::fs::copy(&p, t.path().join(p.file_name().unwrap())).unwrap();
        }
    }
    t
}

#[test]
fn several_series_are_listed_and_picked() {
    let t = two_series_dir();
    let e = formats::load(t.path(), &LoadOptions::default()).unwrap_err();
    let s = e.to_string();
    assert!(s.contains("2 series") && s.contains("--series"), "{s}");
    assert!(
        s.contains("1.2.826.0.1.3680043.10.1436.2") && s.contains("1.2.826.0.1.3680043.10.1436.3")
    );
    let list = dicom::list_series(&[t.path().to_path_buf()], &LoadOptions::default()).unwrap();
    assert_eq!(list.len(), 2);
    assert_eq!((list[1].files, list[1].size), (3, (8, 8)));
    let opts = LoadOptions {
        series: Some("1.2.826.0.1.3680043.10.1436.3".into()),
        ..Default::default()
    };
    let v = formats::load(t.path(), &opts).unwrap();
    assert_eq!(v.dims(), Dims::new(8, 8, 3));
    assert_eq!(v.sample_type(), SampleType::U16);
    assert_eq!(v.value(0, 0, 2, 0), 30.0);
    assert_eq!(v.grid.spacing[2], 4.0);
}

#[test]
fn mixed_sizes_are_an_error_naming_both_files() {
    let e = formats::load(&data("dicom_mixed"), &LoadOptions::default()).unwrap_err();
    let s = e.to_string();
    assert!(matches!(e.error, FormatError::Invalid(_)), "{s}");
    assert!(
        s.contains("slice0.dcm is 16x16") && s.contains("slice1.dcm is 8x8"),
        "{s}"
    );
}

#[test]
fn enhanced_multiframe_is_sorted_by_its_frame_positions() {
    let v = load(&data("dicom_enhanced.dcm"));
    assert_eq!(v.dims(), Dims::new(8, 8, 4));
    assert_eq!(v.grid.spacing, [0.6, 0.8, 3.0]);
    assert_eq!(v.grid.origin, [5.0, 6.0, 0.0]);
    // Frame i (stored 1000 + 10 i) sits at z = 9 - 3 i: slice k is frame 3 - k.
    for k in 0..4 {
        assert_eq!(
            v.value(0, 0, k, 0),
            (1000 + 10 * (3 - k as i32) - 1024) as f32
        );
    }
    assert_eq!(meta(&v, "window"), Some("center 50 width 350"));
    assert_eq!(meta(&v, "units"), Some("HU"));
    assert!(v.warnings.is_empty(), "{:?}", v.warnings);
}

#[test]
fn deflate_and_jpeg_decode() {
    let v = load(&data("dicom_deflate.dcm"));
    assert_eq!(v.dims(), Dims::new(8, 8, 1));
    // Stored x * 8 + y by numpy's (row, column) = (y, x) indexing.
    assert_eq!(v.value(3, 5, 0, 0), 29.0);
    let j = load(&data("dicom_jpeg.dcm"));
    assert_eq!(j.dims(), Dims::new(16, 16, 1));
    assert_eq!(j.sample_type(), SampleType::U8);
    // Four flat 8x8 blocks: 16, 96, 160, 240 (baseline JPEG may be off by one).
    for (x, y, want) in [(2, 2, 16.0), (12, 2, 96.0), (2, 12, 160.0), (12, 12, 240.0)] {
        assert!(
            (j.value(x, y, 0, 0) - want).abs() <= 1.0,
            "({x},{y}) = {}",
            j.value(x, y, 0, 0)
        );
    }
}

#[test]
fn jpeg_2000_says_which_compression_is_not_supported() {
    let e = formats::load(&data("dicom_j2k.dcm"), &LoadOptions::default()).unwrap_err();
    assert!(matches!(e.error, FormatError::Unsupported(_)), "{e}");
    let s = e.to_string();
    assert!(
        s.contains("compressed with JPEG 2000") && s.contains("not supported"),
        "{s}"
    );
}

#[test]
fn non_dicom_with_a_dcm_name_is_an_error_naming_the_file() {
    let t = tempfile::tempdir().unwrap();
    let p = t.path().join("scan.dcm");
    std::fs::write(&p, b"P5\n16 16\n255\n").unwrap();
    let e = formats::load(&p, &LoadOptions::default()).unwrap_err();
    let s = e.to_string();
    assert!(
        s.contains("scan.dcm") && s.contains("not a DICOM file"),
        "{s}"
    );
}

fn volscope() -> Command {
    Command::new(env!("CARGO_BIN_EXE_volscope"))
}

#[test]
fn cli_info_series_flags() {
    let out = volscope()
        .args(["info", "--json"])
        .arg(data("dicom_series"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["format"], "dicom");
    assert_eq!(j["dims"], serde_json::json!([16, 16, 8]));
    assert_eq!(j["metadata"]["units"], "HU");
    assert_eq!(j["metadata"]["modality"], "CT");
    assert!(j["metadata"]["patient name"].is_null());
    let out = volscope()
        .args(["info", "--json", "--show-phi"])
        .arg(data("dicom_series"))
        .output()
        .unwrap();
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["metadata"]["patient name"], "Test^Patient");

    let t = two_series_dir();
    let out = volscope().arg("info").arg(t.path()).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--series"));
    let out = volscope()
        .args([
            "info",
            "--json",
            "--series",
            "1.2.826.0.1.3680043.10.1436.3",
        ])
        .arg(t.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["dims"], serde_json::json!([8, 8, 3]));
}
