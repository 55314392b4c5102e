//! The command line on the new formats' fixtures (tests/data): `info`
//! lists a file's grids, datasets or arrays and says which it shows,
//! `--grid`/`--array`/`--dataset` choose, `check` reads a fog volume's
//! and a level set's class from the file, and `convert` to an engine
//! texture reports what the bake cost against the source.

use serde_json::Value;
use std::path::{Path, PathBuf};
mod cli_common;
use cli_common::{ok, volscope};

fn data(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(p)
        .to_string_lossy()
        .into_owned()
}

fn json(args: &[&str]) -> Value {
    serde_json::from_str(&ok(args)).unwrap()
}

#[test]
fn info_lists_the_grids_and_says_which_it_shows() {
    let j = json(&["info", "--json", &data("nanovdb/mixed_zip.nvdb")]);
    assert_eq!(j["format"], "nanovdb");
    let names: Vec<&str> = j["grids"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| g["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["labels", "density", "velocity", "empty", "mask"]);
    // The first fog volume is the default.
    assert_eq!(
        (j["grid_index"].as_u64(), j["grid"].as_str()),
        (Some(1), Some("density"))
    );
    assert!(j["active_voxels"].as_u64().unwrap() > 0);
    assert!(j["active_stats"]["max"].as_f64().unwrap() > 0.0);
    let j = json(&[
        "info",
        "--json",
        "--grid",
        "velocity",
        &data("nanovdb/mixed_zip.nvdb"),
    ]);
    assert_eq!(j["channels"], 3);
    let out = volscope(&["info", "--grid", "empty", &data("nanovdb/mixed_zip.nvdb")]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("empty"));
}

#[test]
fn index_origin_is_the_files_index_of_voxel_zero_and_the_probe_counts_from_zero() {
    let j = json(&[
        "info",
        "--json",
        "--probe",
        "0,0,0",
        &data("vtk/vti_appended_raw_u16x2_zlib_u64.vti"),
    ]);
    assert_eq!(j["index_origin"], serde_json::json!([2, -1, 0]));
    assert_eq!(j["probes"][0]["ijk"], serde_json::json!([0, 0, 0]));
    let j = json(&[
        "info",
        "--json",
        "--array",
        "wave",
        &data("vtk/vti_appended_raw_u16x2_zlib_u64.vti"),
    ]);
    assert_eq!(j["array"], "wave");
    assert_eq!(j["dims"], serde_json::json!([5, 4, 4]));
    assert!(j["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains("f32")));
    let j = json(&[
        "info",
        "--json",
        "--dataset",
        "/a/b/vol",
        &data("hdf5/nested_groups.h5"),
    ]);
    assert_eq!(j["dataset"], "a/b/vol");
}

fn findings(file: &str, grid: &str) -> Vec<Value> {
    let out = volscope(&["check", "--json", "--grid", grid, &data(file)]);
    let j: Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|_| panic!("{}", String::from_utf8_lossy(&out.stderr)));
    j["findings"].as_array().unwrap().clone()
}

#[test]
fn check_reads_fog_and_level_set_classes_from_the_file() {
    // A fog volume whose active densities reach -2 (and inactive values
    // inside its box, which a renderer also sees, lower) on a background of 0.5.
    let f = findings("vdb/float_inactive.vdb", "density");
    let ids: Vec<&str> = f.iter().map(|x| x["id"].as_str().unwrap()).collect();
    assert!(
        ids.contains(&"negative-density") && ids.contains(&"fog-background"),
        "{ids:?}"
    );
    let neg = f.iter().find(|x| x["id"] == "negative-density").unwrap();
    assert!(neg["value"].as_f64().unwrap() <= -2.0, "{neg}");
    // A level set whose background 1.5 at voxel 0.5 is a 3-voxel band.
    let f = findings("nanovdb/sphere_fp4_zip.nvdb", "ls");
    let band = f
        .iter()
        .find(|x| x["id"] == "level-set-band")
        .expect("a band finding");
    assert_eq!(band["value"].as_f64().unwrap(), 3.0);
    assert_eq!(band["severity"], "info");
}

#[test]
fn convert_to_an_engine_texture_reports_its_error_against_the_source() {
    let tmp = tempfile::tempdir().unwrap();
    let out_dds: PathBuf = tmp.path().join("fog.dds");
    let o = volscope(&[
        "convert",
        "--grid",
        "fog",
        &data("nanovdb/sphere_fp16_blosc.nvdb"),
        out_dds.to_str().unwrap(),
        "--bc",
        "bc4",
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // BC4 holds 8-bit endpoints and 3-bit indices: the error is small but not 0.
    let line = text
        .lines()
        .find(|l| l.starts_with("error against the source"))
        .expect(&text);
    let max: f64 = line
        .split("max ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(max > 0.0 && max < 0.1, "{line}");
    let nii = tmp.path().join("labels.nii");
    let o = volscope(&[
        "convert",
        "--grid",
        "density",
        &data("nanovdb/mixed_zip.nvdb"),
        nii.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("error against the source: R max 0.0000e0 rms 0.0000e0"),
        "{text}"
    );
}
