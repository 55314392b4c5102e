//! `-o PATH` is a contract: `bake` and `convert` write exactly PATH (or the
//! numbered slices asked for), stdout names exactly what was written, and a
//! raw name that says another layout is refused before any work, with the
//! name that would work.

mod cli_common;

use cli_common::{ok, volscope};
use std::path::Path;

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// `info --json` of `p`: its dims and channels.
fn dims_of(p: &Path, extra: &[&str]) -> (serde_json::Value, serde_json::Value) {
    let mut args = vec!["info", p.to_str().unwrap(), "--json"];
    args.extend_from_slice(extra);
    let j: serde_json::Value = serde_json::from_str(&ok(&args)).unwrap();
    (j["dims"].clone(), j["channels"].clone())
}

#[test]
fn a_raw_name_of_another_layout_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("tube_32x32x32_uint8.raw");
    let o = volscope(&[
        "bake",
        "tube-light",
        "--format",
        "rgba8",
        "-o",
        p.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("tube_64x64x64_uint8x4.raw"), "{err}");
    assert!(err.contains("--force"), "{err}");
    assert!(names(dir.path()).is_empty(), "{:?}", names(dir.path()));

    // --force writes the path as asked, and stdout names it.
    let out = ok(&[
        "bake",
        "tube-light",
        "--format",
        "rgba8",
        "--force",
        "-o",
        p.to_str().unwrap(),
    ]);
    assert!(out.contains(&format!("wrote {}", p.display())), "{out}");
    assert_eq!(names(dir.path()), ["tube_32x32x32_uint8.raw"]);
    assert_eq!(std::fs::metadata(&p).unwrap().len(), 64 * 64 * 64 * 4);

    // The name that fits is written as it is and reopens as the bake.
    let fits = dir.path().join("tube_64x64x64_uint8x4.raw");
    let out = ok(&[
        "bake",
        "tube-light",
        "--format",
        "rgba8",
        "-o",
        fits.to_str().unwrap(),
    ]);
    assert!(out.contains(&format!("wrote {}", fits.display())), "{out}");
    assert_eq!(
        dims_of(&fits, &[]),
        (serde_json::json!([64, 64, 64]), 4.into())
    );
}

#[test]
fn a_raw_name_without_a_layout_is_written_as_asked_and_says_how_to_open_it() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("t.raw");
    let o = volscope(&[
        "bake",
        "turbulence",
        "--size",
        "16",
        "-o",
        p.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(names(dir.path()), ["t.raw"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--dims 16x16x16"), "{err}");
    let extra = ["--dims", "16x16x16", "--type", "u8"];
    assert_eq!(dims_of(&p, &extra).0, serde_json::json!([16, 16, 16]));
}

#[test]
fn an_image_path_is_one_atlas_that_reopens_as_the_volume() {
    let dir = tempfile::tempdir().unwrap();
    for ext in ["png", "exr"] {
        let p = dir.path().join(format!("m.{ext}"));
        let out = ok(&["bake", "marble", "--size", "16", "-o", p.to_str().unwrap()]);
        assert!(out.contains(&format!("wrote {} (", p.display())), "{out}");
        assert_eq!(
            dims_of(&p, &[]),
            (serde_json::json!([16, 16, 16]), 4.into())
        );
    }
    assert_eq!(names(dir.path()), ["m.exr", "m.png"]);
}

#[test]
fn numbered_slices_are_written_when_asked_and_named_on_stdout() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("m.png");
    let out = ok(&[
        "bake",
        "marble",
        "--size",
        "16",
        "--stack",
        "-o",
        p.to_str().unwrap(),
    ]);
    let first = dir.path().join("m_0000.png");
    let last = dir.path().join("m_0015.png");
    let said = format!("wrote {} … {} (16 slices)", first.display(), last.display());
    assert!(out.contains(&said), "{out}");
    assert_eq!(names(dir.path()).len(), 16);
    assert_eq!(dims_of(&first, &[]).0, serde_json::json!([16, 16, 16]));

    let pat = dir.path().join("pattern").join("s_%03d.exr");
    std::fs::create_dir_all(pat.parent().unwrap()).unwrap();
    let out = ok(&[
        "bake",
        "marble",
        "--size",
        "16",
        "-o",
        pat.to_str().unwrap(),
    ]);
    // Four digits at least, so the files sort by name and by number.
    let first = pat.with_file_name("s_0000.exr");
    assert!(
        out.contains(&format!("wrote {} …", first.display())),
        "{out}"
    );
    assert_eq!(names(pat.parent().unwrap()).len(), 16);
}

#[test]
fn convert_writes_exactly_the_path_and_refuses_a_raw_name_of_another_layout() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("src.nrrd");
    ok(&[
        "bake",
        "sphere",
        "--size",
        "16",
        "-o",
        src.to_str().unwrap(),
    ]);
    let png = dir.path().join("out.png");
    let out = ok(&["convert", src.to_str().unwrap(), png.to_str().unwrap()]);
    assert!(out.contains(&format!("wrote {} (", png.display())), "{out}");
    assert_eq!(dims_of(&png, &[]).0, serde_json::json!([16, 16, 16]));

    let wrong = dir.path().join("out_8x8x8_uint8.raw");
    let o = volscope(&["convert", src.to_str().unwrap(), wrong.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("out_16x16x16_"), "{err}");
    assert!(!wrong.exists());
}
