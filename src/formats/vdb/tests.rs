//! OpenVDB files written by OpenVDB itself (tests/data/vdb, made by
//! make_vdb_fixtures.py and its C++ helper against Debian's OpenVDB 10)
//! against what OpenVDB reads there (expected.json): every value type the
//! reader takes, zip and Blosc, half storage, inactive values and tiles,
//! instanced trees, a frustum map and a 4096³ active tile. The real
//! corpus is checked by `scripts/conformance ../shared/data/real-formats`.

use super::*;
use crate::formats::sparse::reference::{ints, num, probes_and_world};
use std::path::PathBuf;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/vdb")
}

#[test]
fn every_grid_reads_as_openvdb_reads_it() {
    let text = std::fs::read_to_string(dir().join("expected.json")).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let files = doc["files"].as_array().unwrap();
    assert_eq!(files.len(), 12);
    let mut read = 0;
    for f in files {
        let name = f["file"].as_str().unwrap();
        let grids = f["grids"].as_array().unwrap();
        for (n, g) in grids.iter().enumerate() {
            // By name where it is unique: the reference lists grids in its
            // own order, not always the file's.
            let gname = g["name"].as_str().unwrap();
            let unique = grids.iter().filter(|h| h["name"] == gname).count() == 1;
            let opts = LoadOptions {
                grid: Some(if unique {
                    gname.to_string()
                } else {
                    n.to_string()
                }),
                max_bytes: 1 << 30,
                ..LoadOptions::default()
            };
            let r = VdbLoader.load(&dir().join(name), &opts);
            if g["is_linear"] == false {
                let e = r.unwrap_err().to_string();
                assert!(e.contains("NonlinearFrustumMap"), "{name}: {e}");
                continue;
            }
            if g["active_voxel_count"].as_u64().unwrap() > 1 << 30 {
                let e = r.unwrap_err().to_string();
                assert!(
                    e.contains("4096x4096x4096")
                        && e.contains("memory cap")
                        && e.contains("about 645³"),
                    "{name}: {e}"
                );
                continue;
            }
            let v = r.unwrap_or_else(|e| panic!("{name} grid {n}: {e}"));
            read += 1;
            let bb = g["active_bbox"].as_array().unwrap();
            let (lo, hi) = (ints(&bb[0]), ints(&bb[1]));
            assert_eq!(v.source.index_origin.unwrap().to_vec(), lo, "{name} {n}");
            let dims: Vec<u32> = (0..3).map(|a| (hi[a] - lo[a] + 1) as u32).collect();
            assert_eq!(v.dims().to_array().to_vec(), dims, "{name} {n}");
            assert_eq!(v.source.active_voxels, g["active_voxel_count"].as_u64());
            let st = &g["stats"];
            if st.get("min").is_some() {
                let a = v.source.active_stats.unwrap();
                assert_eq!(a.min as f32, num(&st["min"]) as f32, "{name} {n}");
                assert_eq!(a.max as f32, num(&st["max"]) as f32, "{name} {n}");
                assert!(
                    (a.mean - num(&st["mean"])).abs() <= 1e-6 * num(&st["mean"]).abs().max(1.0),
                    "{name} {n}"
                );
            }
            probes_and_world(
                &v,
                &g["probes"],
                &g["world_from_voxel"],
                &lo,
                &format!("{name} grid {n}"),
            );
        }
    }
    assert!(read >= 10, "{read} grids read");
}

#[test]
fn inactive_values_inside_the_box_are_the_trees_not_the_background() {
    let v = VdbLoader
        .load(&dir().join("float_inactive.vdb"), &LoadOptions::default())
        .unwrap();
    let bg = 0.5;
    let data = v.data().to_f32(false);
    let inactive_not_bg = data.iter().filter(|&&x| x != bg).count() as u64;
    // More voxels differ from the background than are active: inactive
    // leaf values and tiles are read as stored.
    assert!(
        inactive_not_bg > v.source.active_voxels.unwrap(),
        "{inactive_not_bg}"
    );
}

#[test]
fn cut_files_are_errors() {
    let bytes = std::fs::read(dir().join("float_zip.vdb")).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("cut.vdb");
    for k in 0..100 {
        std::fs::write(&p, &bytes[..bytes.len() * k / 100]).unwrap();
        assert!(
            VdbLoader.load(&p, &LoadOptions::default()).is_err(),
            "cut at {k}%"
        );
    }
}
