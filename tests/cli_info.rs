//! `volscope info` end to end: the JSON fields the README documents, and exit
//! codes on bad input (1 with a message naming the file, never a panic).

use std::path::Path;
use std::process::Command;

fn volscope() -> Command {
    Command::new(env!("CARGO_BIN_EXE_volscope"))
}

fn write(p: &Path, bytes: &[u8]) {
    std::fs::write(p, bytes).expect("write fixture");
}

#[test]
fn info_json_fields_describe_a_raw_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("ramp_4x3x2_uint16.raw");
    // value = i + 4j + 12k, so min 0, max 23, mean 11.5.
    let bytes: Vec<u8> = (0..24u16).flat_map(|v| v.to_le_bytes()).collect();
    write(&p, &bytes);
    let out = volscope()
        .arg("info")
        .arg(&p)
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["format"], "raw");
    assert_eq!(j["dims"], serde_json::json!([4, 3, 2]));
    assert_eq!(j["channels"], 1);
    assert_eq!(j["sample_type"], "u16");
    assert_eq!(j["spacing"], serde_json::json!([1.0, 1.0, 1.0]));
    assert_eq!(j["mip_levels"], 1);
    assert_eq!(j["bytes"], 48);
    let s = &j["channels_stats"][0];
    let scale = 65535.0;
    assert!((s["min"].as_f64().unwrap() - 0.0).abs() < 1e-12);
    assert!((s["max"].as_f64().unwrap() * scale - 23.0).abs() < 1e-3);
    assert!((s["mean"].as_f64().unwrap() * scale - 11.5).abs() < 1e-3);
    assert_eq!(s["nan"], 0);
    assert_eq!(s["inf"], 0);
}

/// Past `$VOLSCOPE_MAP_MIN` a raw file's level 0 is mapped: it is not held
/// in memory, so the memory cap does not refuse it, and it reads as the
/// read file does. Under the default threshold the same cap refuses it.
#[test]
fn a_mapped_raw_file_is_not_held_against_the_memory_cap() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("ramp_4x3x2_uint16.raw");
    let bytes: Vec<u8> = (0..24u16).flat_map(|v| v.to_le_bytes()).collect();
    write(&p, &bytes);
    let info = |map_min: Option<&str>| {
        let mut c = volscope();
        c.arg("info")
            .arg(&p)
            .args(["--json", "--max-memory", "16", "--probe", "3,2,1"]);
        match map_min {
            Some(m) => c.env("VOLSCOPE_MAP_MIN", m),
            None => c.env_remove("VOLSCOPE_MAP_MIN"),
        };
        c.output().unwrap()
    };
    let refused = info(None);
    assert_eq!(refused.status.code(), Some(1));
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        err.contains("memory cap") && err.contains("ramp_4x3x2_uint16.raw"),
        "{err}"
    );
    let out = info(Some("0"));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["bytes"], 0);
    assert_eq!(j["bytes_mapped"], 48);
    assert!((j["channels_stats"][0]["max"].as_f64().unwrap() * 65535.0 - 23.0).abs() < 1e-3);
    // Voxel (3, 2, 1) holds 3 + 4·2 + 12·1.
    assert_eq!(j["probes"][0]["stored"][0].as_f64(), Some(23.0));
}

#[test]
fn raw_flags_override_the_name_and_count_nan() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("data.bin");
    let vals = [
        1.0f32,
        f32::NAN,
        f32::INFINITY,
        -3.0,
        0.5,
        f32::NAN,
        2.0,
        0.0,
    ];
    let bytes: Vec<u8> = vals.iter().flat_map(|v| v.to_be_bytes()).collect();
    write(&p, &bytes);
    let out = volscope()
        .args([
            "info", "--json", "--dims", "2x2x2", "--type", "f32", "--endian", "big",
        ])
        .arg(&p)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let s = &j["channels_stats"][0];
    assert_eq!(s["nan"], 2);
    assert_eq!(s["inf"], 1);
    assert_eq!(s["min"], -3.0);
    assert_eq!(s["max"], 2.0);
}

#[test]
fn bad_input_is_one_line_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let short = dir.path().join("short_8x8x8_uint8.raw");
    write(&short, &[0u8; 100]);
    let junk = dir.path().join("junk.xyz");
    write(&junk, b"hello");
    let missing = dir.path().join("missing.nrrd");
    for (p, needle) in [
        (&short, "512 bytes; file has 100"),
        (&junk, "not supported"),
        (&missing, "No such file"),
    ] {
        let out = volscope().arg("info").arg(p).output().unwrap();
        assert_eq!(out.status.code(), Some(1), "{}", p.display());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(&*p.to_string_lossy()), "{err}");
        assert!(err.contains(needle), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn memory_cap_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("big_64x64x64_float32.raw");
    write(&p, &vec![0u8; 64 * 64 * 64 * 4]);
    let out = volscope()
        .arg("info")
        .arg(&p)
        .args(["--max-memory", "64K"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("memory cap is 64.0 KiB"), "{err}");
}
