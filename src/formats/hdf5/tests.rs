//! HDF5 files written by h5py (tests/data/hdf5, made by
//! make_hdf5_fixtures.py) against what h5py reads there (expected.json):
//! every numeric dataset's probes and statistics through `--dataset`, the
//! axis names h5py wrote, the default choice, BigDataViewer levels, and
//! refusals. The real corpus is checked by `scripts/conformance
//! ../shared/data/real-formats`.

use super::*;
use std::path::PathBuf;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/hdf5")
}

fn open(file: &str, dataset: Option<&str>, frame: usize) -> Result<Volume> {
    let o = LoadOptions {
        dataset: dataset.map(str::to_string),
        frame,
        ..LoadOptions::default()
    };
    Hdf5Loader.load(&dir().join(file), &o)
}

/// (x, y, z, channel, time) of an h5py index, by the axis names h5py
/// wrote, or the last three axes as z, y, x and any before as time.
fn place(index: &[u64], labels: Option<Vec<String>>) -> ([u32; 3], usize, usize) {
    let n = index.len();
    let names = labels.unwrap_or_else(|| {
        (0..n)
            .map(|a| match n - a {
                1 => "x",
                2 => "y",
                3 => "z",
                _ => "t",
            })
            .map(String::from)
            .collect()
    });
    let (mut xyz, mut c, mut t) = ([0u32; 3], 0, 0);
    for (a, name) in names.iter().enumerate() {
        let i = index[a];
        match name.as_str() {
            "x" => xyz[0] = i as u32,
            "y" => xyz[1] = i as u32,
            "z" => xyz[2] = i as u32,
            "c" => c = i as usize,
            _ => t = i as usize,
        }
    }
    (xyz, c, t)
}

#[test]
fn every_numeric_dataset_reads_as_h5py_reads_it() {
    let text = std::fs::read_to_string(dir().join("expected.json")).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut checked = 0;
    for f in doc["files"].as_array().unwrap() {
        let file = f["file"].as_str().unwrap();
        for ds in f["datasets"].as_array().unwrap() {
            let path = ds["path"].as_str().unwrap();
            let shape: Vec<u64> = ds["shape"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_u64().unwrap())
                .collect();
            let Some(probes) = ds["probes"].as_array() else {
                // Compound, string, an unknown filter: refused by name.
                assert!(open(file, Some(path), 0).is_err(), "{file} {path}");
                continue;
            };
            // A 0-D dataset opens as one voxel; two unnamed leading axes
            // (a 5-D array) cannot be told apart.
            if shape.len() > 4 {
                assert!(
                    open(file, Some(path), 0).is_err(),
                    "{file} {path}: a {}-D dataset",
                    shape.len()
                );
                continue;
            }
            let labels: Option<Vec<String>> = ds["labels"].as_array().map(|l| {
                l.iter()
                    .map(|s| s.as_str().unwrap_or("").to_lowercase())
                    .collect()
            });
            for p in probes {
                let index: Vec<u64> = p["index"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_u64().unwrap())
                    .collect();
                let (xyz, c, t) = place(&index, labels.clone());
                let v = open(file, Some(path), t).unwrap_or_else(|e| panic!("{file} {path}: {e}"));
                let got = v
                    .data()
                    .get(v.index(xyz[0], xyz[1], xyz[2], c as u8), false)
                    as f64;
                let want = p["value"].as_f64().unwrap();
                assert_eq!(got, want as f32 as f64, "{file} {path} at {index:?}");
            }
            checked += 1;
        }
    }
    assert!(checked >= 30, "{checked} datasets checked");
}

#[test]
fn the_default_dataset_is_the_largest_volume_and_bdv_levels_are_mips() {
    let v = open("multi_rank.h5", None, 0).unwrap();
    assert_eq!(v.source.chosen.as_ref().unwrap().1, "volume");
    assert!(v.source.contents.len() >= 6);
    let v = open("bdv_pyramid.h5", None, 0).unwrap();
    assert_eq!(v.source.chosen.as_ref().unwrap().1, "t00000/s00/0/cells");
    assert_eq!(v.dims(), Dims::new(16, 12, 8));
    assert_eq!(v.mip_levels(), 3);
    // Level 1's first voxel is h5py's t00000/s00/1/cells[0, 0, 0].
    assert_eq!(v.levels[1].get(0, false), 50.0);
    let v = open("zyxc_dimension_labels_u8.h5", None, 0).unwrap();
    assert_eq!((v.dims(), v.channels), (Dims::new(12, 10, 6), 3));
    let v = open("tzyx_u16.h5", None, 2).unwrap();
    assert!(v.warnings.iter().any(|w| w.contains("3 volumes")));
    let e = open("multi_rank.h5", Some("nope"), 0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("volume") && e.contains("image"), "{e}");
}

#[test]
fn element_size_gives_the_spacing_in_micrometres() {
    // h5py wrote element_size_um = [2.0, 0.5, 0.25] (z, y, x).
    let v = open("string_attributes.h5", None, 0).unwrap();
    assert_eq!(v.grid.spacing, [0.25, 0.5, 2.0]);
    assert!(v
        .metadata
        .iter()
        .any(|(k, u)| k == "space units" && u == "µm"));
}
