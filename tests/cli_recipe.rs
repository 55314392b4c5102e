//! A bake records its recipe wherever the format has room, read back here
//! both by volscope (`info`, `check`, `scene`) and by the formats' own
//! crates or by their specs' byte layout, so the record is one other tools
//! see. Where a format has no room (DDS), the user names the function.

mod cli_common;
use cli_common::{ok, volscope};
use serde_json::Value;
use std::path::Path;

fn json(args: &[&str]) -> Value {
    serde_json::from_str(&ok(args)).expect("JSON on stdout")
}

fn bake(dir: &Path, kind: &str, name: &str, extra: &[&str]) -> String {
    let out = dir.join(name).to_str().unwrap().to_string();
    let mut args = vec!["bake", kind, "--size", "16", "-o", &out];
    args.extend_from_slice(extra);
    ok(&args);
    out
}

/// The recipe's JSON as each format's own reader (or its spec) finds it.
fn recorded_by_the_format(path: &str) -> Value {
    let bytes = std::fs::read(path).unwrap();
    let text = match Path::new(path).extension().unwrap().to_str().unwrap() {
        "ktx2" => {
            let r = ktx2::Reader::new(&bytes[..]).unwrap();
            let (_, v) = r
                .key_value_data()
                .find(|(k, _)| *k == "volscope-recipe")
                .expect("no volscope-recipe key");
            String::from_utf8(v.strip_suffix(&[0]).unwrap_or(v).to_vec()).unwrap()
        }
        "png" => {
            let r = png::Decoder::new(std::io::Cursor::new(&bytes))
                .read_info()
                .unwrap();
            let t = r.info().uncompressed_latin1_text.iter();
            t.clone()
                .find(|t| t.keyword == "volscope-recipe")
                .expect("no volscope-recipe text")
                .text
                .clone()
        }
        "exr" => {
            let m = exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(&bytes), false)
                .unwrap();
            let attrs = &m.headers[0].own_attributes.other;
            let key = "volscope-recipe";
            match attrs.iter().find(|(k, _)| *k == key) {
                Some((_, exr::meta::attribute::AttributeValue::Text(t))) => t.to_string(),
                other => panic!("no volscope-recipe text attribute: {other:?}"),
            }
        }
        "nii" => {
            // NIfTI-1: extender byte 348 set, then esize, ecode 6 (comment)
            // and the text, before vox_offset.
            assert_eq!(bytes[348], 1, "no extension flag");
            let int = |at: usize| i32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
            let (esize, ecode) = (int(352) as usize, int(356));
            assert_eq!((ecode, esize % 16), (6, 0));
            let vox = f32::from_le_bytes(bytes[108..112].try_into().unwrap());
            assert_eq!(vox as usize, 352 + esize, "vox_offset skips the extension");
            let body = std::str::from_utf8(&bytes[360..352 + esize]).unwrap();
            let body = body.trim_end_matches('\0');
            body.strip_prefix("volscope-recipe ")
                .expect("comment names the recipe")
                .to_string()
        }
        "mha" | "nrrd" => {
            let head = String::from_utf8_lossy(&bytes[..bytes.len().min(4096)]).into_owned();
            let line = head
                .lines()
                .find_map(|l| {
                    l.strip_prefix("VolscopeRecipe = ")
                        .or_else(|| l.strip_prefix("volscope-recipe:="))
                })
                .expect("no recipe field");
            line.to_string()
        }
        e => panic!("no reader for .{e}"),
    };
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}: {text}"))
}

#[test]
fn every_format_with_room_keeps_the_recipe() {
    let dir = tempfile::tempdir().unwrap();
    for ext in ["ktx2", "exr", "png", "nii", "mha", "nrrd"] {
        let f = bake(
            dir.path(),
            "marble",
            &format!("m.{ext}"),
            &["--octaves", "3"],
        );
        let on_disk = recorded_by_the_format(&f);
        for (k, want) in [("kind", "marble"), ("size", "16"), ("octaves", "3")] {
            assert_eq!(on_disk[k], want, "{ext}: {on_disk}");
        }
        assert!(on_disk["volscope version"].is_string(), "{ext}: {on_disk}");
        let info = json(&["info", &f, "--json"]);
        assert_eq!(info["recipe"], on_disk, "{ext}: info reads it back");
        let text = ok(&["info", &f]);
        assert!(text.contains("recipe:    marble"), "{ext}: {text}");
    }
    let dds = bake(dir.path(), "marble", "m.dds", &[]);
    assert!(json(&["info", &dds, "--json"])["recipe"].is_null());
}

#[test]
fn check_expects_what_the_recipe_says() {
    let dir = tempfile::tempdir().unwrap();
    for (kind, name, expect) in [
        ("marble", "m.ktx2", "noise"),
        ("tube-light", "t.ktx2", "vector"),
        ("point-light", "p.nii", "attenuation"),
        ("specular-lut", "s.nrrd", "lut"),
    ] {
        let f = bake(dir.path(), kind, name, &[]);
        let o = volscope(&["check", &f, "--json"]);
        let r: Value = serde_json::from_slice(&o.stdout).expect("JSON report");
        assert_eq!(r["expect"], expect, "{kind}: {r}");
        assert!(
            r["summary"].as_str().unwrap().contains(kind),
            "{kind}: the summary names the recipe: {}",
            r["summary"]
        );
    }
    // The same tube light in DDS keeps no recipe, and is checked as its
    // semantics say.
    let dds = bake(dir.path(), "tube-light", "t.dds", &[]);
    let o = volscope(&["check", &dds, "--json"]);
    let r: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_ne!(r["expect"], "vector", "{r}");
}

/// The scene's JSON names `usage` on `geometry`.
fn assert_stage(j: &Value, usage: &str, geometry: &str) {
    assert_eq!(
        (j["use"].as_str(), j["geometry"].as_str()),
        (Some(usage), Some(geometry)),
        "{j}"
    );
}

#[test]
fn scene_takes_use_and_function_from_the_recipe_or_the_data() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("s.png");
    let png = png.to_str().unwrap();
    let scene = |f: &str, extra: &[&str]| {
        let mut a = vec!["scene", f, "--size", "48x48", "-o", png, "--json"];
        a.extend_from_slice(extra);
        json(&a)
    };
    // The marble's recipe: the solid use on the vase, measured.
    let m = bake(dir.path(), "marble", "m.ktx2", &[]);
    let j = scene(&m, &[]);
    assert_stage(&j, "solid", "vase");
    assert!(j["max_lsb"].as_f64().is_some(), "{j}");
    // A tube light in DDS: unit vectors say light vector, on the wall, with
    // nothing to compare with until the function is named.
    let t = bake(dir.path(), "tube-light", "t.dds", &[]);
    let j = scene(&t, &[]);
    assert_stage(&j, "light-vector", "wall");
    assert!(j["max_lsb"].is_null(), "{j}");
    // Named, the function takes the bake's defaults: the same error as the
    // same bake whose KTX2 recipe names it.
    let named = scene(&t, &["--analytic", "tube-light"]);
    let t2 = bake(dir.path(), "tube-light", "t.ktx2", &[]);
    let recorded = scene(&t2, &[]);
    assert!(named["max_lsb"].as_f64().is_some(), "{named}");
    assert_eq!(
        named["max_lsb"], recorded["max_lsb"],
        "{named} vs {recorded}"
    );
    // A point light in DDS: a falloff from the centre is an attenuation,
    // seen on the floor.
    let p = bake(dir.path(), "point-light", "p.dds", &[]);
    let j = scene(&p, &[]);
    assert_stage(&j, "attenuation", "floor");
    // A name that is no function is refused with the list.
    let o = volscope(&["scene", &t, "--analytic", "sphere", "-o", png]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("tube-light"), "{err}");
}
