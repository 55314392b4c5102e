//! NanoVDB files written by Debian's nanovdb_convert and python3-openvdb
//! (tests/data/nanovdb, made by make_nanovdb_fixtures.sh) against what
//! NanoVDB's own headers read there (expected.json, from
//! nvdb_expected.cpp): probes, active counts and statistics, geometry,
//! and the refusals. The real corpus is checked by `scripts/conformance
//! ../shared/data/real-formats`.

use super::*;
use crate::formats::sparse::reference::{ints, num, probes_and_world};
use std::path::PathBuf;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/nanovdb")
}

#[test]
fn every_grid_reads_as_nanovdb_reads_it() {
    let text = std::fs::read_to_string(dir().join("expected.json")).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let files = doc["files"].as_array().unwrap();
    assert_eq!(files.len(), 6);
    let mut read = 0;
    for f in files {
        let name = f["file"].as_str().unwrap();
        for (n, g) in f["grids"].as_array().unwrap().iter().enumerate() {
            let opts = LoadOptions {
                grid: Some(n.to_string()),
                ..LoadOptions::default()
            };
            let r = NanoVdbLoader.load(&dir().join(name), &opts);
            if g.get("empty").is_some() {
                let e = r.unwrap_err().to_string();
                assert!(e.contains("empty"), "{name} {n}: {e}");
                continue;
            }
            if g.get("refused").is_some() {
                assert!(
                    r.is_err(),
                    "{name} {n}: read a grid NanoVDB's types do not cover here"
                );
                continue;
            }
            let v = r.unwrap_or_else(|e| panic!("{name} grid {n}: {e}"));
            read += 1;
            let bb = g["index_bbox"].as_array().unwrap();
            let lo = ints(&bb[0]);
            let hi = ints(&bb[1]);
            assert_eq!(v.source.index_origin.unwrap().to_vec(), lo, "{name} {n}");
            let dims: Vec<u32> = (0..3).map(|a| (hi[a] - lo[a] + 1) as u32).collect();
            assert_eq!(v.dims().to_array().to_vec(), dims, "{name} {n}");
            assert_eq!(
                v.source.active_voxels,
                Some(g["active_voxel_count"].as_u64().unwrap())
            );
            let st = &g["stats"];
            let a = v.source.active_stats.unwrap();
            // The values are f32 (the JSON prints them to 17 digits, which
            // serde_json reads back to within one f64 step): compare as f32.
            assert_eq!(a.min as f32, num(&st["min"]) as f32, "{name} {n}");
            assert_eq!(a.max as f32, num(&st["max"]) as f32, "{name} {n}");
            assert!((a.mean - num(&st["mean"])).abs() <= 1e-9 * num(&st["mean"]).abs().max(1.0));
            probes_and_world(
                &v,
                &g["probes"],
                &g["world_from_index"],
                &lo,
                &format!("{name} grid {n}"),
            );
        }
    }
    assert_eq!(read, 14);
}

#[test]
fn a_grid_is_picked_by_name_and_the_default_is_the_first_fog_volume() {
    let p = dir().join("mixed_zip.nvdb");
    let v = NanoVdbLoader.load(&p, &LoadOptions::default()).unwrap();
    assert_eq!(v.source.chosen.as_ref().unwrap().1, "density");
    assert!(crate::volume::kind::is_fog(&v));
    let o = LoadOptions {
        grid: Some("velocity".into()),
        ..LoadOptions::default()
    };
    let v = NanoVdbLoader.load(&p, &o).unwrap();
    assert_eq!(v.channels, 3);
    let o = LoadOptions {
        grid: Some("nope".into()),
        ..LoadOptions::default()
    };
    let e = NanoVdbLoader.load(&p, &o).unwrap_err().to_string();
    assert!(e.contains("labels") && e.contains("velocity"), "{e}");
}

#[test]
fn cut_files_are_errors() {
    let bytes = std::fs::read(dir().join("sphere_fp4_zip.nvdb")).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("cut.nvdb");
    for k in 0..100 {
        std::fs::write(&p, &bytes[..bytes.len() * k / 100]).unwrap();
        assert!(
            NanoVdbLoader.load(&p, &LoadOptions::default()).is_err(),
            "cut at {k}%"
        );
    }
}
