//! `volscope check` and `volscope diff` end to end: exit codes, the JSON
//! fields the README documents, and heat maps.

use std::path::Path;
use std::process::Command;

fn volscope() -> Command {
    Command::new(env!("CARGO_BIN_EXE_volscope"))
}

/// A 1 − r²/radius² falloff at texel centres, as u8.
fn ball(path: &Path, n: u32, radius: f64) {
    let mut out = Vec::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let c = |x: u32| -1.0 + (2.0 * x as f64 + 1.0) / n as f64;
                let r2 = (c(i).powi(2) + c(j).powi(2) + c(k).powi(2)) / (radius * radius);
                out.push((255.0 * (1.0 - r2).max(0.0)) as u8);
            }
        }
    }
    std::fs::write(path, out).unwrap();
}

#[test]
fn clean_attenuation_exits_0_with_documented_json() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("ball_32x32x32_uint8.raw");
    ball(&p, 32, 0.9);
    let out = volscope()
        .args([
            "check",
            "--json",
            "--expect",
            "attenuation",
            "--fail-on",
            "warn",
        ])
        .arg(&p)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(j["summary"]
        .as_str()
        .unwrap()
        .contains("0 error(s), 0 warning(s)"));
    let f = j["findings"].as_array().unwrap();
    assert!(!f.is_empty());
    for x in f {
        for key in [
            "id",
            "severity",
            "message",
            "value",
            "threshold",
            "voxel",
            "advice",
        ] {
            assert!(x.get(key).is_some(), "finding lacks {key}: {x}");
        }
    }
    let sym = f
        .iter()
        .find(|x| x["id"] == "symmetry")
        .expect("symmetry finding");
    assert!(sym["advice"].as_str().unwrap().contains("8× smaller"));
    assert_eq!(j["storage"]["mirror_saving"], 8);
}

#[test]
fn attenuation_that_misses_zero_fails_on_warn() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("wide_32x32x32_uint8.raw");
    ball(&p, 32, 2.0);
    let out = volscope()
        .args(["check", "--expect", "attenuation", "--fail-on", "warn"])
        .arg(&p)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("edge-nonzero"), "{text}");
    // The default --fail-on error lets a warning pass.
    let out = volscope()
        .args(["check", "--expect", "attenuation"])
        .arg(&p)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
}

#[test]
fn unreadable_file_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("short_8x8x8_uint8.raw");
    std::fs::write(&p, [1u8; 10]).unwrap();
    let out = volscope().arg("check").arg(&p).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("short_8x8x8_uint8.raw"));
}

#[test]
fn diff_reports_and_writes_heat_maps() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a_32x32x32_uint8.raw");
    let b = dir.path().join("b_32x32x32_uint8.raw");
    ball(&a, 32, 0.9);
    ball(&b, 32, 0.9);
    let mut bytes = std::fs::read(&b).unwrap();
    bytes[5 + 32 * 6 + 32 * 32 * 7] ^= 0x40;
    std::fs::write(&b, bytes).unwrap();
    let heat = dir.path().join("heat");
    let out = volscope()
        .arg("diff")
        .arg(&a)
        .arg(&b)
        .arg("--json")
        .arg("--out")
        .arg(&heat)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        j["channels"][0]["worst_voxel"],
        serde_json::json!([5, 6, 7])
    );
    assert_eq!(j["worst_slices"], serde_json::json!([7]));
    assert!((j["channels"][0]["max"].as_f64().unwrap() - 64.0 / 255.0).abs() < 1e-6);
    let png = heat.join("diff_z0007.png");
    let img = image::open(&png).expect("heat map is a PNG").to_rgb8();
    assert_eq!(img.dimensions(), (32, 32));
    assert_eq!(
        img.get_pixel(5, 6).0,
        [255, 255, 255],
        "the changed voxel is the hottest"
    );
    assert_eq!(img.get_pixel(0, 0).0, [0, 0, 0]);
}
