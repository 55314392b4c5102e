//! `volscope render URL` of a multiscale OME-Zarr store on the loopback
//! test server, on lavapipe: the pool starts from the coarsest level and
//! fetches the bricks of finer levels the view needs as the frames ask
//! for them. The image written is the same as the store's folder loaded
//! whole; a view of part of the volume fetches part of the store; a chunk
//! that fails mid-stream fails the render with its name.

mod cli_common;
use cli_common::{ok, volscope};
use serde_json::Value;
use std::path::Path;
use volscope_testserve::{Action, Faults, Rule, TestServer};

/// A 64³ u16 turbulence volume written as OME-Zarr by volscope's writer:
/// chunks of 16³, levels 64³, 32³ and 16³.
fn store(dir: &Path) {
    let nrrd = dir.join("t.nrrd");
    let nrrd = nrrd.to_str().unwrap();
    ok(&[
        "bake",
        "turbulence",
        "--size",
        "64",
        "--format",
        "r16",
        "-o",
        nrrd,
    ]);
    let zarr = dir.join("t.ome.zarr");
    ok(&[
        "convert",
        nrrd,
        zarr.to_str().unwrap(),
        "--chunk",
        "16",
        "--levels",
        "3",
    ]);
}

/// The pixels and the summary of a PNG `render` wrote.
fn read_png(p: &Path) -> (Vec<u8>, Value) {
    let (px, text) = cli_common::read_png(p);
    (px, serde_json::from_str(&text).expect("the render summary"))
}

/// The display range is fixed: a streamed render's default range is the
/// coarsest level's, which averaging narrows.
const VIEW: [&str; 6] = [
    "--range",
    "18000,46000",
    "--width",
    "160",
    "--height",
    "120",
];

/// Bricks of 8³ in a budget of about 1000 (2916 bytes each: the u16
/// values are not normalized, so the texels are f32): level 0's 512 are
/// more than the quarter of the pool a pinned level may take, so the
/// pinned level is 32³ (64 bricks) and level 0 streams; and the pool holds
/// both, so a still is level 0 wherever the view wants it.
const BUDGET: [&str; 4] = ["--gpu-budget", "3M", "--brick", "8"];

fn render(target: &str, out: &Path, extra: &[&str]) -> (Vec<u8>, Value) {
    let mut args = vec!["render", target, "-o", out.to_str().unwrap()];
    args.extend(VIEW);
    args.extend(extra);
    ok(&args);
    read_png(out)
}

#[test]
fn a_served_multiscale_renders_from_its_bricks_as_its_folder_loaded_whole() {
    let dir = tempfile::tempdir().unwrap();
    store(dir.path());
    let folder = dir.path().join("t.ome.zarr");
    let (whole, _) = render(
        folder.to_str().unwrap(),
        &dir.path().join("whole.png"),
        &["--path", "compute"],
    );
    let server = TestServer::start(dir.path(), Faults::default());
    let url = format!("{}/t.ome.zarr", server.url());
    let (px, j) = render(
        &url,
        &dir.path().join("streamed.png"),
        &[
            BUDGET[0],
            BUDGET[1],
            BUDGET[2],
            BUDGET[3],
            "--progressive",
            "8",
        ],
    );
    let s = &j["stream"];
    // Level 0's 512 bricks and the pinned level's 64 came from the store.
    assert_eq!(s["bricks_fetched"], 576, "{j}");
    assert_eq!(s["resident"], s["capacity"], "{j}");
    assert_eq!(s["coarser_than_wanted"], 0, "{j}");
    assert!(s["bytes_fetched"].as_u64().unwrap() > 0, "{j}");
    assert!(
        j["timing"]["first_image_ms"].as_f64().unwrap()
            <= j["timing"]["full_resolution_ms"].as_f64().unwrap()
    );
    assert_eq!(j["dims"], "64x64x64", "the pool's level 0 is the store's");
    // 8-bit output of the same texels: within one step (the pool and the
    // single texture round their coordinates apart).
    let worst = px
        .iter()
        .zip(&whole)
        .map(|(a, b)| a.abs_diff(*b))
        .max()
        .unwrap();
    assert!(worst <= 1, "streamed and whole differ by {worst}");
    assert!(whole.iter().any(|&v| v > 40), "the image shows the volume");
}

#[test]
fn a_view_of_a_corner_fetches_only_the_bricks_it_needs() {
    let dir = tempfile::tempdir().unwrap();
    store(dir.path());
    let server = TestServer::start(dir.path(), Faults::default());
    let url = format!("{}/t.ome.zarr", server.url());
    let extra = BUDGET;
    let (_, all) = render(&url, &dir.path().join("all.png"), &extra);
    let mut corner = extra.to_vec();
    corner.extend(["--clip", "0,0,0,0.25,0.25,0.25"]);
    let (_, part) = render(&url, &dir.path().join("corner.png"), &corner);
    let bricks = |j: &Value| j["stream"]["bricks_fetched"].as_u64().unwrap();
    let bytes = |j: &Value| j["stream"]["bytes_fetched"].as_u64().unwrap();
    // A quarter of each axis is a 64th of level 0's bricks (and their
    // neighbours at the clip's faces), and the coarse levels.
    assert!(
        bricks(&part) * 4 < bricks(&all),
        "{} of {}",
        bricks(&part),
        bricks(&all)
    );
    assert!(
        bytes(&part) * 2 < bytes(&all),
        "{} of {} bytes",
        bytes(&part),
        bytes(&all)
    );
}

#[test]
fn a_chunk_that_fails_mid_stream_fails_the_render_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    store(dir.path());
    // The coarsest level and the metadata answer; level 0's chunks 500.
    let server = TestServer::start(
        dir.path(),
        Faults {
            rules: vec![Rule::new("/t.ome.zarr/0/c/", Action::Status(500))],
            ..Faults::default()
        },
    );
    let url = format!("{}/t.ome.zarr", server.url());
    let out = dir.path().join("never.png");
    let mut args = vec!["render", &url, "-o", out.to_str().unwrap()];
    args.extend(BUDGET);
    let o = volscope(&args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("a brick could not be read"), "{err}");
    assert!(err.contains("/0/c/") && err.contains("500"), "{err}");
    assert!(!out.exists(), "nothing is written when the render fails");
}
