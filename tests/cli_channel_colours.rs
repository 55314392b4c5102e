//! An OME-Zarr image whose `omero` block gives two channels their colours
//! and windows renders in those colours by default: `volscope render`
//! picks the channel mix, reads the windows in the file's values, and the
//! slice view (`--plane`) shows the same colours. The store is written
//! here byte by byte (Zarr v2, no compressor), not by volscope's writer.

mod cli_common;
use cli_common::{ok, read_png};
use serde_json::{json, Value};
use std::path::Path;

const N: usize = 16;

/// Channel 0 ("DAPI", blue) a ball on the left, channel 1 ("GFP", green)
/// a ball on the right, as u16 up to 1000 over a background of 100; the
/// windows are [100, 1000] (so the background is black) and [100, 600].
fn store(dir: &Path) {
    let root = dir.join("cells.ome.zarr");
    std::fs::create_dir_all(root.join("0/0/0/0")).unwrap();
    let attrs = json!({
        "multiscales": [{
            "version": "0.4",
            "axes": [
                {"name": "c", "type": "channel"},
                {"name": "z", "type": "space", "unit": "micrometer"},
                {"name": "y", "type": "space", "unit": "micrometer"},
                {"name": "x", "type": "space", "unit": "micrometer"}
            ],
            "datasets": [{"path": "0", "coordinateTransformations": [
                {"type": "scale", "scale": [1.0, 0.5, 0.5, 0.5]}]}]
        }],
        "omero": {"channels": [
            {"label": "DAPI", "color": "0000FF", "active": true,
             "window": {"start": 100, "end": 1000, "min": 0, "max": 65535}},
            {"label": "GFP", "color": "00FF00", "active": true,
             "window": {"start": 100, "end": 600, "min": 0, "max": 65535}}
        ]}
    });
    std::fs::write(root.join(".zgroup"), r#"{"zarr_format": 2}"#).unwrap();
    std::fs::write(root.join(".zattrs"), attrs.to_string()).unwrap();
    let zarray = json!({
        "zarr_format": 2, "shape": [2, N, N, N], "chunks": [2, N, N, N],
        "dtype": "<u2", "compressor": null, "fill_value": 0, "order": "C",
        "filters": null, "dimension_separator": "/"
    });
    std::fs::write(root.join("0/.zarray"), zarray.to_string()).unwrap();
    let mut bytes = Vec::with_capacity(2 * N * N * N * 2);
    for c in 0..2 {
        let cx = if c == 0 { 4.5 } else { 11.5 };
        for z in 0..N {
            for y in 0..N {
                for x in 0..N {
                    let r = ((x as f64 - cx).powi(2)
                        + (y as f64 - 7.5).powi(2)
                        + (z as f64 - 7.5).powi(2))
                    .sqrt();
                    let v = 100.0 + 900.0 * (1.0 - r / 3.5).clamp(0.0, 1.0);
                    bytes.extend_from_slice(&(v as u16).to_le_bytes());
                }
            }
        }
    }
    std::fs::write(root.join("0/0/0/0/0"), bytes).unwrap();
}

const FACE_ON: [&str; 8] = [
    "--azimuth",
    "0",
    "--elevation",
    "0",
    "--width",
    "64",
    "--height",
    "64",
];

/// `volscope render STORE -o OUT` face-on with `extra`: its pixels and
/// summary.
fn render(store: &str, out: &Path, extra: &[&str]) -> (Vec<u8>, String) {
    let mut args = vec!["render", store, "-o", out.to_str().unwrap()];
    args.extend(FACE_ON);
    args.extend(extra);
    ok(&args);
    read_png(out)
}

/// Mean RGB over the left and the right half of an RGB8 image 64 wide.
fn halves(px: &[u8]) -> [[f64; 3]; 2] {
    let mut sum = [[0.0; 3]; 2];
    for (i, p) in px.chunks(3).enumerate() {
        let half = usize::from(i % 64 >= 32);
        for c in 0..3 {
            sum[half][c] += p[c] as f64 / (32.0 * 64.0);
        }
    }
    sum
}

#[test]
fn the_files_channel_colours_are_the_default_display() {
    let dir = tempfile::tempdir().unwrap();
    store(dir.path());
    let root = dir.path().join("cells.ome.zarr");
    let root = root.to_str().unwrap();
    let info: Value = serde_json::from_str(&ok(&["info", root, "--json"])).unwrap();
    let meta = |k: &str| info["metadata"][k].as_str().map(str::to_string);
    assert_eq!(
        meta("channel names").as_deref(),
        Some("DAPI, GFP"),
        "{info}"
    );
    assert_eq!(meta("channel colours").as_deref(), Some("#0000FF, #00FF00"));

    let (px, text) = render(root, &dir.path().join("mix.png"), &[]);
    let summary: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(summary["settings"]["channel"], "mix", "{summary}");
    let [l, r] = halves(&px);
    eprintln!("mix: left {l:?}, right {r:?}");
    // DAPI blue on the left, GFP green on the right, nothing else.
    assert!(l[2] > 4.0 && l[2] > 4.0 * (l[0] + l[1]), "left {l:?}");
    assert!(r[1] > 4.0 && r[1] > 4.0 * (r[0] + r[2]), "right {r:?}");

    // One channel still goes through the transfer function, in grey.
    let (px, _) = render(root, &dir.path().join("r.png"), &["--channel", "r"]);
    let [l, _] = halves(&px);
    assert!((l[0] - l[2]).abs() < 1.0 && l[0] > 4.0, "grey {l:?}");

    // The slice through both balls shows them in the same colours. Slice
    // z = 7 misses the centres (7.5) by half a voxel on each axis, so
    // DAPI's brightest voxel is 100 + 900·(1 − 0.866/3.5) = 777: 0.752 of
    // its window, sRGB 225 (less between texel centres). GFP's window ends
    // at 600, so it saturates.
    let (px, _) = render(root, &dir.path().join("plane.png"), &["--plane", "z=7"]);
    let peak = |c: usize| px.chunks(3).map(|p| p[c]).max().unwrap();
    assert!((205..=226).contains(&peak(2)), "DAPI peak {}", peak(2));
    assert_eq!(peak(1), 255, "GFP saturates");
    assert!(px.chunks(3).all(|p| p[0] == 0), "no channel is red");
}
