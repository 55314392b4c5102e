//! `convert IN OUT.ome.zarr`: the store read back by volscope holds the
//! source's values at every level's place, and zarr-python with
//! ome-zarr-py (where `$VOLSCOPE_PYTHON`, else `python3`, imports them)
//! read the same values, shapes and transforms. Without those modules the
//! second check says so and is skipped.

use serde_json::Value;
use std::path::Path;
mod cli_common;
use cli_common::{ok, volscope};
use std::process::Command;

fn fixture(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(p)
        .to_string_lossy()
        .into_owned()
}

/// A 37×30×21 u16 raw volume of a closed formula, with a spacing.
fn source(dir: &Path) -> String {
    let (w, h, d) = (37usize, 30usize, 21usize);
    let mut bytes = Vec::new();
    for k in 0..d {
        for j in 0..h {
            for i in 0..w {
                let v = (i * 7 + j * 131 + k * 1009) % 65521;
                bytes.extend_from_slice(&(v as u16).to_le_bytes());
            }
        }
    }
    let p = dir.join("src_37x30x21_uint16.raw");
    std::fs::write(&p, bytes).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn a_written_store_reads_back_exactly_at_every_level() {
    let d = tempfile::tempdir().unwrap();
    let src = source(d.path());
    let out = d.path().join("out.ome.zarr");
    let o = out.to_string_lossy().into_owned();
    let text = ok(&[
        "convert", &src, &o, "--chunk", "8", "--shard", "2", "--codec", "blosc",
    ]);
    assert!(text.contains("R max 0.0000e0 rms 0.0000e0"), "{text}");
    let j: Value = serde_json::from_str(&ok(&["info", "--json", &o])).unwrap();
    assert_eq!(j["format"], "ome-zarr");
    assert_eq!(j["dims"], serde_json::json!([37, 30, 21]));
    // 37x30x21 -> 18x15x10 -> 9x7x5 -> 4x3x2: until one 8-voxel chunk holds it.
    let shapes: Vec<Value> = j["levels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["shape"].clone())
        .collect();
    assert_eq!(
        shapes,
        [[21, 30, 37], [10, 15, 18], [5, 7, 9], [2, 3, 4]].map(|s| serde_json::json!(s))
    );
    // Level 1 voxel (0,0,0) is the mean of level 0's first 2x2x2 block.
    let l1: Value = serde_json::from_str(&ok(&[
        "info", "--json", "--level", "1", "--probe", "0,0,0", &o,
    ]))
    .unwrap();
    let v = |i: usize, j: usize, k: usize| ((i * 7 + j * 131 + k * 1009) % 65521) as f64;
    let mut mean = 0.0;
    for (i, j, k) in [
        (0, 0, 0),
        (1, 0, 0),
        (0, 1, 0),
        (1, 1, 0),
        (0, 0, 1),
        (1, 0, 1),
        (0, 1, 1),
        (1, 1, 1),
    ] {
        mean += v(i, j, k) / 8.0;
    }
    assert_eq!(l1["probes"][0]["stored"][0].as_f64().unwrap(), mean.round());
    // Level 1's voxel centre sits half a level-0 voxel in.
    assert_eq!(l1["origin"], serde_json::json!([0.5, 0.5, 0.5]));
    assert_eq!(l1["spacing"], serde_json::json!([2.0, 2.0, 2.0]));
}

#[test]
fn a_path_that_is_not_a_store_is_refused_before_any_work() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("taken.zarr");
    std::fs::write(&p, "not a store").unwrap();
    let out = volscope(&["convert", "/nonexistent-input.raw", &p.to_string_lossy()]);
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{e}");
    assert!(e.contains("not a Zarr store"), "{e}");
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "not a store");
}

#[test]
fn zarr_python_and_ome_zarr_read_what_volscope_writes() {
    let py = std::env::var("VOLSCOPE_PYTHON").unwrap_or_else(|_| "python3".into());
    let probe = Command::new(&py)
        .args(["-c", "import zarr, ome_zarr, numpy"])
        .output();
    if !probe.is_ok_and(|o| o.status.success()) {
        eprintln!("skipped: {py} cannot import zarr, ome_zarr and numpy (scripts/test makes a venv with them)");
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let src = source(d.path());
    let rgb = fixture("nrrd_rgb_u8.nrrd");
    for (input, name, extra) in [
        (
            src.as_str(),
            "grey.ome.zarr",
            vec!["--chunk", "8", "--codec", "zstd"],
        ),
        (
            src.as_str(),
            "sharded.ome.zarr",
            vec!["--chunk", "8", "--shard", "2", "--codec", "gzip"],
        ),
        (
            rgb.as_str(),
            "rgb.ome.zarr",
            vec!["--chunk", "4", "--codec", "blosc"],
        ),
    ] {
        let out = d.path().join(name);
        let o = out.to_string_lossy().into_owned();
        let mut args = vec!["convert", input, o.as_str()];
        args.extend(extra);
        ok(&args);
        // The source as volscope reads it, in C order with channels first.
        let asked = d.path().join(format!("{name}.expected.raw"));
        let said = ok(&[
            "convert",
            input,
            &asked.to_string_lossy(),
            "--format",
            "raw",
        ]);
        // The raw writer may add the layout to the name; it says where.
        let raw = said
            .lines()
            .find_map(|l| l.strip_prefix("wrote "))
            .and_then(|l| l.split(" (").next())
            .map(std::path::PathBuf::from)
            .unwrap_or(asked);
        let info: Value = serde_json::from_str(&ok(&["info", "--json", input])).unwrap();
        let script = r#"
import json, sys, numpy as np, zarr
from ome_zarr.io import parse_url
from ome_zarr.reader import Reader
info = json.loads(sys.argv[1])
w, h, d = info["dims"]; ch = info["channels"]
dt = {"u8": np.uint8, "u16": "<u2", "i16": "<i2", "f32": "<f4"}[info["sample_type"]]
src = np.fromfile(sys.argv[3], dtype=dt).reshape(d, h, w, ch)
src = np.moveaxis(src, 3, 0) if ch > 1 else src[..., 0]
g = zarr.open_group(sys.argv[2], mode="r")
a = np.asarray(g["0"][:])
assert a.shape == src.shape, (a.shape, src.shape)
assert (a == src).all(), "values differ"
nodes = list(Reader(parse_url(sys.argv[2]))())
m = nodes[0].metadata
ct = m["coordinateTransformations"]
sp = info["spacing"]; org = info["origin"]
want = [sp[2], sp[1], sp[0]]
lead = [1.0] if ch > 1 else []
assert ct[0][0]["scale"] == lead + want, ct[0]
assert ct[1][0]["scale"] == lead + [2 * x for x in want], ct[1]
assert ct[1][1]["translation"] == ([0.0] if ch > 1 else []) + [org[2 - i] + want[i] / 2 for i in range(3)], ct[1]
assert [a.name if hasattr(a, "name") else a["name"] for a in m["axes"]] == (["c"] if ch > 1 else []) + ["z", "y", "x"]
print("ok", a.shape, len(nodes[0].data))
"#;
        let out = Command::new(&py)
            .args([
                "-c",
                script,
                &serde_json::to_string(&info).unwrap(),
                &o,
                &raw.to_string_lossy(),
            ])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{name}: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}
