//! `volscope render` end to end on lavapipe: PNG with its tEXt settings,
//! EXR with its header attribute, planes, and clear errors.

mod cli_common;
use cli_common::{ok, read_png, volscope};
use std::path::Path;

fn write_sphere(dir: &Path, n: usize) -> std::path::PathBuf {
    let mut b = Vec::with_capacity(n * n * n * 4);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let c = |x: usize| (x as f32 + 0.5) / n as f32 - 0.5;
                let r = (c(i).powi(2) + c(j).powi(2) + c(k).powi(2)).sqrt();
                b.extend_from_slice(&(1.0 - r / 0.45).clamp(0.0, 1.0).to_le_bytes());
            }
        }
    }
    let p = dir.join("sphere.raw");
    std::fs::write(&p, b).unwrap();
    p
}

#[test]
fn png_carries_its_settings_and_shows_the_volume() {
    let dir = tempfile::tempdir().unwrap();
    let raw = write_sphere(dir.path(), 32);
    let png_path = dir.path().join("out.png");
    let out = ok(&[
        "render",
        raw.to_str().unwrap(),
        "--dims",
        "32x32x32",
        "--type",
        "f32",
        "-o",
        png_path.to_str().unwrap(),
        "--width",
        "64",
        "--height",
        "48",
        "--tf",
        "hot",
        "--slice-count",
        "100",
        "--classify",
        "preint",
    ]);
    assert!(out.contains("100 slices"), "{out}");
    let dec = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(&png_path).unwrap(),
    ));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0u8; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (64, 48));
    let text = r
        .info()
        .uncompressed_latin1_text
        .iter()
        .find(|t| t.keyword == "volscope-render")
        .expect("tEXt chunk")
        .text
        .clone();
    let j: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(j["slices"], 100);
    assert_eq!(j["settings"]["classify"], "preint");
    assert_eq!(j["tf"]["name"], "hot");
    // The centre is lit, the corner is the black background.
    let px = |x: usize, y: usize| &buf[(y * 64 + x) * 3..][..3];
    assert!(px(32, 24)[0] > 40, "{:?}", px(32, 24));
    assert_eq!(px(0, 0), &[0, 0, 0]);
}

#[test]
fn exr_is_linear_with_a_header_attribute_and_planes_work() {
    let dir = tempfile::tempdir().unwrap();
    let raw = write_sphere(dir.path(), 32);
    let exr_path = dir.path().join("out.exr");
    let common = [raw.to_str().unwrap(), "--dims", "32x32x32", "--type", "f32"];
    let mut args = vec!["render"];
    args.extend(common);
    args.extend([
        "-o",
        exr_path.to_str().unwrap(),
        "--width",
        "32",
        "--height",
        "32",
        "--path",
        "compute",
    ]);
    ok(&args);
    let img = exr::prelude::read_all_data_from_file(&exr_path).unwrap();
    // Single-part files do not say whether a custom attribute was the
    // image's or the layer's: look in both.
    let attr = img
        .attributes
        .other
        .iter()
        .chain(
            img.layer_data
                .iter()
                .flat_map(|l| l.attributes.other.iter()),
        )
        .find(|(k, _)| *k == "volscope-render")
        .map(|(_, v)| format!("{v:?}"))
        .expect("header attribute");
    assert!(attr.contains("compute"), "{attr}");
    // A plane through the centre, window/level.
    let plane = dir.path().join("plane.png");
    let mut args = vec!["render"];
    args.extend(common);
    args.extend([
        "-o",
        plane.to_str().unwrap(),
        "--width",
        "32",
        "--height",
        "32",
        "--plane",
        "z=16",
        "--window",
        "0.5,1",
    ]);
    let out = ok(&args);
    assert!(out.contains("plane z=16"), "{out}");
}

#[test]
fn bad_arguments_say_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let raw = write_sphere(dir.path(), 8);
    let o = volscope(&[
        "render",
        raw.to_str().unwrap(),
        "--dims",
        "8x8x8",
        "--type",
        "f32",
        "-o",
        dir.path().join("x.png").to_str().unwrap(),
        "--tf",
        "rainbow",
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("grey, marble, hot, spike, ct"), "{err}");
    let o = volscope(&[
        "render",
        raw.to_str().unwrap(),
        "--dims",
        "8x8x8",
        "--type",
        "f32",
        "-o",
        dir.path().join("x.png").to_str().unwrap(),
        "--plane",
        "z=8",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("0 to 7"), "{err}");
    assert!(!dir.path().join("x.png").exists());
    // An adapter that is not there is named, with the ones that are.
    let o = volscope(&[
        "render",
        raw.to_str().unwrap(),
        "--dims",
        "8x8x8",
        "--type",
        "f32",
        "-o",
        dir.path().join("x.png").to_str().unwrap(),
        "--adapter",
        "no-such-gpu",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("no GPU adapter's name contains 'no-such-gpu'"),
        "{err}"
    );
}

/// `--gpu-budget` under the volume's size streams it; the image written is
/// the full-resolution one (the render waits for every brick the view
/// wants), and the summary says how the pool was used.
#[test]
fn a_gpu_budget_streams_the_volume_and_writes_the_full_resolution_image() {
    let dir = tempfile::tempdir().unwrap();
    let raw = write_sphere(dir.path(), 32);
    let (plain, streamed) = (dir.path().join("a.png"), dir.path().join("b.png"));
    let args = |out: &Path| -> Vec<String> {
        [
            "render",
            raw.to_str().unwrap(),
            "--dims",
            "32x32x32",
            "--type",
            "f32",
            "-o",
            out.to_str().unwrap(),
            "--width",
            "64",
            "--height",
            "64",
            "--tf",
            "hot",
            "--path",
            "compute",
            "--clip",
            "0,0,0,0.2,1,1",
        ]
        .map(String::from)
        .to_vec()
    };
    let a = args(&plain);
    ok(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let mut b = args(&streamed);
    b.extend(["--gpu-budget", "100K", "--brick", "8"].map(String::from));
    let o = volscope(&b.iter().map(String::as_str).collect::<Vec<_>>());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("over the GPU budget of 100 KiB"), "{err}");
    assert!(err.contains("streaming:"), "{err}");
    let (pa, _) = read_png(&plain);
    let (pb, text) = read_png(&streamed);
    let worst = pa
        .iter()
        .zip(&pb)
        .map(|(x, y)| (*x as i32 - *y as i32).abs())
        .max()
        .unwrap();
    assert!(worst <= 1, "streamed PNG differs by {worst} levels");
    assert!(pa.iter().any(|&v| v > 40), "nothing drawn");
    let j: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(
        j["stream"]["pool_bytes"].as_u64().unwrap() <= 100 << 10,
        "{j}"
    );
    assert_eq!(j["stream"]["coarser_than_wanted"], 0, "{j}");
    // A budget too small to stream at all is said, and the volume is still
    // drawn (in one texture).
    let mut c = args(&dir.path().join("c.png"));
    c.extend(["--gpu-budget", "20K", "--brick", "8"].map(String::from));
    let o = volscope(&c.iter().map(String::as_str).collect::<Vec<_>>());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("not streamed"), "{err}");
}
