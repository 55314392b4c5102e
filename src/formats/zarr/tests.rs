//! Zarr stores written by zarr-python (tests/data/zarr, made by
//! make_zarr_fixtures.py) against what zarr-python reads there
//! (expected.json): probes by array index and statistics. The real corpus
//! is checked by `scripts/conformance ../shared/data/real-formats`.

use super::*;
use std::path::PathBuf;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/zarr")
}

fn expected() -> serde_json::Value {
    let text = std::fs::read_to_string(dir().join("expected.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn open(store: &str) -> Result<Volume> {
    crate::formats::load(&dir().join(store), &LoadOptions::default()).map_err(|e| e.error)
}

/// Value at a C-order `index` of an array whose axes are `names`.
fn at(v: &Volume, index: &[u64], names: &[&str]) -> f64 {
    let (mut xyz, mut c) = ([0u32; 3], 0u8);
    for (a, n) in names.iter().enumerate() {
        match *n {
            "x" => xyz[0] = index[a] as u32,
            "y" => xyz[1] = index[a] as u32,
            "z" => xyz[2] = index[a] as u32,
            "c" => c = index[a] as u8,
            _ => assert_eq!(index[a], 0, "a probe off frame 0"),
        }
    }
    v.data().get(v.index(xyz[0], xyz[1], xyz[2], c), false) as f64
}

fn check(store: &str, names: &[&str]) -> Volume {
    let doc = expected();
    let e = &doc[store];
    let v = open(store).unwrap_or_else(|e| panic!("{store}: {e}"));
    for p in e["probes"].as_array().unwrap() {
        let index: Vec<u64> = p["array_index"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_u64().unwrap())
            .collect();
        if names.first() == Some(&"t") && index[0] != 0 {
            continue;
        }
        let want = p["value"]
            .as_f64()
            .unwrap_or_else(|| p["value"].as_bool().unwrap() as u8 as f64);
        assert_eq!(at(&v, &index, names), want, "{store} at {index:?}");
    }
    v
}

#[test]
fn plain_arrays_read_as_zarr_python_reads_them() {
    let v = check("v3_u16_sharded.zarr", &["z", "y", "x"]);
    assert_eq!(v.dims(), Dims::new(8, 6, 5));
    assert_eq!(v.format, "zarr");
    let v = check("v3_f32_be_transpose.zarr", &["z", "y", "x"]);
    assert_eq!(v.dims(), Dims::new(6, 5, 4));
    let v = check("v2_f16_forder_missing.zarr", &["z", "y", "x"]);
    assert_eq!(v.dims(), Dims::new(6, 6, 4));
    // The chunk never written reads as the fill value, 7.
    assert_eq!(v.data().get(v.index(5, 5, 3, 0), false), 7.0);
    check("v2_i16_lz4.zarr", &["z", "y", "x"]);
    let v = check("v3_bool_2d.zarr", &["y", "x"]);
    assert_eq!(v.dims(), Dims::new(7, 6, 1));
}

#[test]
fn statistics_match_zarr_python() {
    let doc = expected();
    for store in [
        "v3_u16_sharded.zarr",
        "v2_i16_lz4.zarr",
        "v3_f32_be_transpose.zarr",
    ] {
        let v = open(store).unwrap();
        let s = &doc[store]["stats"];
        let d = v.data();
        let n = d.len();
        let vals: Vec<f64> = (0..n).map(|i| d.get(i, false) as f64).collect();
        let mean = vals.iter().sum::<f64>() / n as f64;
        assert_eq!(
            vals.iter().cloned().fold(f64::MAX, f64::min),
            s["min"].as_f64().unwrap(),
            "{store}"
        );
        assert_eq!(
            vals.iter().cloned().fold(f64::MIN, f64::max),
            s["max"].as_f64().unwrap(),
            "{store}"
        );
        assert!(
            (mean - s["mean"].as_f64().unwrap()).abs() < 1e-9 * mean.abs().max(1.0),
            "{store}"
        );
    }
}

#[test]
fn strings_are_refused_by_name() {
    let e = open("v3_strings.zarr").unwrap_err();
    assert!(e.to_string().contains("variable-length"), "{e}");
}

#[test]
fn a_store_named_by_its_metadata_file_opens() {
    let v = crate::formats::load(
        &dir().join("v3_u16_sharded.zarr/zarr.json"),
        &LoadOptions::default(),
    )
    .unwrap();
    assert_eq!(v.dims(), Dims::new(8, 6, 5));
}

#[test]
fn a_shape_past_the_cap_is_refused_before_reading() {
    let o = LoadOptions {
        max_bytes: 100,
        ..LoadOptions::default()
    };
    let e = crate::formats::load(&dir().join("v3_u16_sharded.zarr"), &o).unwrap_err();
    assert!(matches!(e.error, FormatError::TooLarge { .. }), "{e}");
}

#[test]
fn an_ngff_05_image_has_levels_units_channels_and_its_omero_window() {
    let v = check("ome_v05_czyx.ome.zarr", &["c", "z", "y", "x"]);
    assert_eq!(v.format, "ome-zarr");
    assert_eq!(v.dims(), Dims::new(12, 8, 4));
    assert_eq!(v.channels, 2);
    // Level 1 halves y and x only: listed, not a mip.
    assert_eq!(v.levels.len(), 1);
    assert_eq!(v.source.contents.len(), 2);
    assert_eq!(v.source.contents[1]["shape"], json!([2, 4, 4, 6]));
    // world = scale · index + translation, x fastest: (0.25, 0.5, 2.0), z at 10.
    let m = v.grid.world_from_voxel_matrix();
    assert_eq!([m[0][0], m[1][1], m[2][2]], [0.25, 0.5, 2.0]);
    assert_eq!([m[0][3], m[1][3], m[2][3]], [0.0, 0.0, 10.0]);
    let meta = |k: &str| {
        v.metadata
            .iter()
            .find(|(a, _)| a == k)
            .map(|(_, b)| b.clone())
    };
    assert_eq!(meta("space units").as_deref(), Some("µm"));
    assert_eq!(meta("channel names").as_deref(), Some("DAPI, GFP"));
    assert_eq!(meta("channel colours").as_deref(), Some("#0000FF, #00FF00"));
    assert_eq!(meta("window").as_deref(), Some("center 110 width 180"));
    assert_eq!(meta("labels").as_deref(), Some("nuclei"));
}

#[test]
fn an_ngff_04_time_series_opens_frame_0_with_halving_levels_as_mips() {
    let v = check("ome_v04_tzyx.ome.zarr", &["t", "z", "y", "x"]);
    assert_eq!(v.dims(), Dims::new(10, 10, 10));
    // 10 -> 5 halves; 5 -> 2 is volscope's own 5 >> 1 = 2 too.
    assert_eq!(v.levels.len(), 3);
    let doc = expected();
    let full = &doc["ome_v04_tzyx.ome.zarr"];
    assert_eq!(full["levels"][2], json!([2, 2, 2, 2]));
    let m = v.grid.world_from_voxel_matrix();
    assert_eq!([m[0][0], m[1][1], m[2][2]], [3.0, 3.0, 3.0]);
    let o = LoadOptions {
        frame: 1,
        ..LoadOptions::default()
    };
    let v1 = crate::formats::load(&dir().join("ome_v04_tzyx.ome.zarr"), &o).unwrap();
    assert_ne!(v1.data().get(0, false), v.data().get(0, false));
}

#[test]
fn a_bioformats2raw_layout_opens_its_first_image_and_lists_the_rest() {
    let v = check("bf2raw.zarr", &["z", "y", "x"]);
    assert_eq!(v.dims(), Dims::new(5, 4, 3));
    let w = v.warnings.join("\n");
    assert!(w.contains("2 images (0, 1)"), "{w}");
}
