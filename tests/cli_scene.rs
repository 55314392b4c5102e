//! `volscope scene` end to end on lavapipe: a bake written to NRRD keeps
//! the function it bakes, the JSON error figures, the user's meshes (OBJ
//! and a binary glTF written here byte by byte), clear errors for broken
//! meshes, and a volume that names no function rendered without one.

mod cli_common;
use cli_common::volscope;
use std::path::Path;

fn json(args: &[&str]) -> serde_json::Value {
    let o = volscope(args);
    assert!(
        o.status.success(),
        "volscope {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("JSON on stdout")
}

/// A binary glTF holding one quad (two triangles) facing +z, 2 units wide.
fn write_glb(path: &Path) {
    let mut bin = Vec::new();
    for v in [
        [-1.0f32, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ] {
        for c in v {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    for i in [0u16, 1, 2, 0, 2, 3] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    let json = r#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":60}],
"bufferViews":[{"buffer":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":12}],
"accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-1,-1,0],"max":[1,1,0]},
{"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0}"#;
    let mut j = json.as_bytes().to_vec();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + j.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&j);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    std::fs::write(path, out).unwrap();
}

#[test]
fn a_baked_tube_light_is_measured_on_the_wall_and_on_the_users_meshes() {
    let dir = tempfile::tempdir().unwrap();
    let tube = dir.path().join("tube.nrrd");
    let o = volscope(&[
        "bake",
        "tube-light",
        "--size",
        "32",
        "-o",
        tube.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let png = dir.path().join("wall.png");
    let j = json(&[
        "scene",
        tube.to_str().unwrap(),
        "--compare",
        "-o",
        png.to_str().unwrap(),
        "--json",
    ]);
    // The NRRD kept the bake's kind, so the use and the receiver follow.
    assert_eq!(j["use"], "light-vector");
    assert_eq!(j["geometry"], "wall");
    let max = j["max_lsb"].as_f64().unwrap();
    let rms = j["rms_lsb"].as_f64().unwrap();
    assert!(max > 0.0 && rms > 0.0 && rms < max, "{j}");
    assert!(j["worst_pixel"].as_array().unwrap().len() == 2);
    assert!(j["gpu_vs_f64_twin_max_lsb"].as_f64().unwrap() <= 2.0, "{j}");
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (3 * 384, 384), "three panels");

    // The same on a glTF quad and an OBJ tetrahedron.
    let glb = dir.path().join("quad.glb");
    write_glb(&glb);
    let j = json(&[
        "scene",
        tube.to_str().unwrap(),
        "--geometry",
        glb.to_str().unwrap(),
        "--place",
        "0,0,0.2,0,0,0,1",
        "-o",
        dir.path().join("glb.png").to_str().unwrap(),
        "--json",
    ]);
    assert!(j["pixels"].as_u64().unwrap() > 1000, "{j}");
    let obj = dir.path().join("tetra.obj");
    std::fs::write(
        &obj,
        "v 0 0 0\nv 2 0 0\nv 0 2 0\nv 0 0 2\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    let j = json(&[
        "scene",
        tube.to_str().unwrap(),
        "--geometry",
        obj.to_str().unwrap(),
        "-o",
        dir.path().join("obj.png").to_str().unwrap(),
        "--json",
    ]);
    assert!(j["pixels"].as_u64().unwrap() > 100, "{j}");
}

#[test]
fn broken_meshes_get_an_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let tube = dir.path().join("tube.nrrd");
    assert!(volscope(&[
        "bake",
        "tube-light",
        "--size",
        "8",
        "-o",
        tube.to_str().unwrap()
    ])
    .status
    .success());
    let glb = dir.path().join("quad.glb");
    write_glb(&glb);
    let bytes = std::fs::read(&glb).unwrap();
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("truncated.glb", bytes[..bytes.len() - 20].to_vec()),
        (
            "garbage.glb",
            b"glTF\x02\x00\x00\x00\xff\xff\xff\xffJSON".to_vec(),
        ),
        (
            "bad-index.obj",
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n".to_vec(),
        ),
        ("empty.obj", Vec::new()),
    ];
    for (name, data) in cases {
        let p = dir.path().join(name);
        std::fs::write(&p, data).unwrap();
        let o = volscope(&[
            "scene",
            tube.to_str().unwrap(),
            "--geometry",
            p.to_str().unwrap(),
            "-o",
            dir.path().join("x.png").to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{name}: accepted");
        assert!(
            err.contains(name),
            "{name}: the error does not name the file: {err}"
        );
        assert!(!err.contains("panicked"), "{name}: {err}");
    }
}

/// A marble baked to DDS, which keeps no record of the function it bakes.
fn marble_without_recipe(dir: &Path) -> std::path::PathBuf {
    let marble = dir.join("marble.dds");
    assert!(volscope(&[
        "bake",
        "marble",
        "--size",
        "16",
        "-o",
        marble.to_str().unwrap()
    ])
    .status
    .success());
    let info =
        String::from_utf8_lossy(&volscope(&["info", marble.to_str().unwrap()]).stdout).into_owned();
    assert!(
        info.contains("format:") && !info.contains("kind:") && !info.contains("marble"),
        "the DDS names its function: {info}"
    );
    marble
}

#[test]
fn a_solid_texture_renders_without_the_analytic_function() {
    let dir = tempfile::tempdir().unwrap();
    let marble = marble_without_recipe(dir.path());
    let png = dir.path().join("vase.png");
    let j = json(&[
        "scene",
        marble.to_str().unwrap(),
        "--use",
        "solid",
        "--geometry",
        "vase",
        "--size",
        "64x64",
        "-o",
        png.to_str().unwrap(),
        "--json",
    ]);
    assert!(png.is_file(), "no image written");
    assert_eq!(j["use"], "solid", "{j}");
    assert_eq!(j["geometry"], "vase", "{j}");
    for k in ["max_lsb", "rms_lsb", "worst_pixel", "analytic_ms"] {
        assert!(j[k].is_null(), "{k} is not null: {j}");
    }
    assert!(j["baked_ms"].as_f64().is_some_and(|t| t >= 0.0), "{j}");
}

#[test]
fn compare_without_the_analytic_function_says_how_to_name_it() {
    let dir = tempfile::tempdir().unwrap();
    let marble = marble_without_recipe(dir.path());
    let png = dir.path().join("vase.png");
    let o = volscope(&[
        "scene",
        marble.to_str().unwrap(),
        "--use",
        "solid",
        "--compare",
        "--size",
        "32x32",
        "-o",
        png.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "accepted: {err}");
    assert!(
        err.contains("--compare needs the analytic function")
            && err.contains("--analytic KIND")
            && err.contains("marble"),
        "{err}"
    );
    assert!(!png.exists(), "an image was written");
}
