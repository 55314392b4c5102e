//! Zarr and OME-Zarr through the command line, from a folder and from the
//! loopback test server: the same `info --json` either way (the fetch
//! counts aside), and faults of the network and of the metadata each
//! ending in an error that says what went wrong, never a hang or a crash.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use volscope_testserve::{Action, Faults, Rule, TestServer};

fn volscope(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_volscope"))
        .args(args)
        .output()
        .unwrap()
}

fn zarr_data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/zarr")
}

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/real-formats")
}

/// `info --json` of `target`, without what only a fetch has.
fn info(target: &str) -> Value {
    let out = volscope(&["info", "--json", target]);
    assert!(
        out.status.success(),
        "{target}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut j: Value = serde_json::from_slice(&out.stdout).unwrap();
    j["metadata"].as_object_mut().unwrap().remove("fetched");
    j
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_served_store_reads_as_the_folder_does() {
    let server = TestServer::start(&zarr_data(), Faults::default());
    let mut n = 0;
    for store in [
        "v3_u16_sharded.zarr",
        "v2_i16_lz4.zarr",
        "v2_f16_forder_missing.zarr",
        "ome_v05_czyx.ome.zarr",
        "ome_v04_tzyx.ome.zarr",
        "bf2raw.zarr",
    ] {
        let disk = info(&zarr_data().join(store).to_string_lossy());
        let url = format!("{}/{store}", server.url());
        assert_eq!(info(&url), disk, "{store}");
        n += 1;
    }
    assert_eq!(n, 6);
    // Shards were read by range, not whole.
    assert!(server
        .log()
        .iter()
        .any(|l| l.path.contains("v3_u16_sharded") && l.range.is_some()));
}

#[test]
fn every_corpus_store_reads_the_same_over_http() {
    let root = corpus();
    let Ok(text) = std::fs::read_to_string(root.join("manifest.json")) else {
        eprintln!("skipped: {} is absent", root.display());
        return;
    };
    let manifest: Value = serde_json::from_str(&text).unwrap();
    let server = TestServer::start(&root, Faults::default());
    let mut n = 0;
    for e in manifest["entries"].as_array().unwrap() {
        let file = e["file"].as_str().unwrap();
        if !e["format"].as_str().unwrap().contains("Zarr") {
            continue;
        }
        let disk = info(&root.join(file).to_string_lossy());
        assert_eq!(info(&format!("{}/{file}", server.url())), disk, "{file}");
        n += 1;
    }
    assert_eq!(n, 24, "Zarr entries in the manifest");
}

#[test]
fn a_coarse_level_opens_on_request() {
    let store = zarr_data().join("ome_v04_tzyx.ome.zarr");
    let out = volscope(&["info", "--json", "--level", "9", &store.to_string_lossy()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let j: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["dims"], serde_json::json!([2, 2, 2]));
    assert_eq!(j["level_index"], 2);
    // Level 2's scale: 3 nm × 10/2.
    assert_eq!(j["spacing"], serde_json::json!([15.0, 15.0, 15.0]));
}

#[test]
fn network_faults_end_in_errors_that_name_what_failed() {
    let store = "v3_u16_sharded.zarr";
    // Nothing listening.
    let out = volscope(&["info", "http://127.0.0.1:9/a.zarr"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("127.0.0.1:9"), "{}", stderr(&out));

    // A chunk that keeps failing: retried, then an error naming it.
    let faults = Faults {
        rules: vec![Rule::new("/c/", Action::Status(500))],
        ..Faults::default()
    };
    let server = TestServer::start(&zarr_data(), faults);
    let out = volscope(&["info", &format!("{}/{store}", server.url())]);
    let e = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{e}");
    assert!(e.contains("500") && e.contains("/c/"), "{e}");

    // Failing twice then answering: the retries carry it.
    let faults = Faults {
        rules: vec![Rule::new("/c/", Action::Status(503)).times(2)],
        ..Faults::default()
    };
    let server = TestServer::start(&zarr_data(), faults);
    let out = volscope(&["info", &format!("{}/{store}", server.url())]);
    assert!(out.status.success(), "{}", stderr(&out));

    // Short bodies and lying lengths.
    for action in [Action::ShortBody, Action::WrongLength] {
        let faults = Faults {
            rules: vec![Rule::new("zarr.json", action.clone())],
            ..Faults::default()
        };
        let server = TestServer::start(&zarr_data(), faults);
        let out = volscope(&["info", &format!("{}/{store}", server.url())]);
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{action:?}: {e}");
        assert!(e.contains("zarr.json"), "{action:?}: {e}");
    }

    // A redirect loop.
    let faults = Faults {
        rules: vec![Rule::new(
            "zarr.json",
            Action::RedirectTo(format!("/{store}/zarr.json")),
        )],
        ..Faults::default()
    };
    let server = TestServer::start(&zarr_data(), faults);
    let out = volscope(&["info", &format!("{}/{store}", server.url())]);
    let e = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{e}");
    assert!(e.to_lowercase().contains("redirect"), "{e}");

    // The server dies after the metadata.
    let faults = Faults {
        die_after: Some(2),
        ..Faults::default()
    };
    let server = TestServer::start(&zarr_data(), faults);
    let out = volscope(&["info", &format!("{}/{store}", server.url())]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
}

#[test]
fn a_missing_chunk_over_http_reads_as_the_fill_value() {
    // v2_f16_forder_missing has one chunk never written: a 404 there.
    let server = TestServer::start(&zarr_data(), Faults::default());
    let url = format!("{}/v2_f16_forder_missing.zarr", server.url());
    let out = volscope(&["info", "--json", "--probe", "5,5,3", &url]);
    assert!(out.status.success(), "{}", stderr(&out));
    let j: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["probes"][0]["value"][0], 7.0);
}

/// A store folder of one array with `zarr.json` replaced by `meta`.
fn lying_store(meta: &str) -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    let s = d.path().join("a.zarr");
    std::fs::create_dir(&s).unwrap();
    std::fs::write(s.join("zarr.json"), meta).unwrap();
    d
}

#[test]
fn metadata_that_lies_or_asks_too_much_is_refused() {
    let array = |shape: &str, dtype: &str, codecs: &str| {
        format!(
            r#"{{"zarr_format":3,"node_type":"array","shape":{shape},"data_type":"{dtype}",
            "chunk_grid":{{"name":"regular","configuration":{{"chunk_shape":[4,4,4]}}}},
            "chunk_key_encoding":{{"name":"default"}},"fill_value":0,"codecs":{codecs}}}"#
        )
    };
    let bytes = r#"[{"name":"bytes","configuration":{"endian":"little"}}]"#;
    let cases = [
        // A huge declared shape: refused before anything is fetched.
        (array("[100000,100000,100000]", "uint16", bytes), "cap"),
        // A codec volscope does not know.
        (
            array(
                "[8,8,8]",
                "uint16",
                r#"[{"name":"bytes"},{"name":"made.up"}]"#,
            ),
            "made.up",
        ),
        // A data type volscope does not show.
        (array("[8,8,8]", "complex64", bytes), "complex64"),
        // A node type that is neither.
        (
            r#"{"zarr_format":3,"node_type":"table"}"#.to_string(),
            "node_type",
        ),
        // Not JSON at all.
        ("{\"zarr_format\":3,".to_string(), "JSON"),
    ];
    for (meta, word) in cases {
        let d = lying_store(&meta);
        let p = d.path().join("a.zarr");
        let out = volscope(&["info", "--max-memory", "64M", &p.to_string_lossy()]);
        let e = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{word}: {e}");
        assert!(e.contains(word), "{word}: {e}");
        assert!(e.contains("a.zarr"), "{word}: {e}");
    }
    // A chunk shorter than its shape says reads as an error, not garbage.
    let d = lying_store(&array("[4,4,4]", "uint16", bytes));
    let p = d.path().join("a.zarr");
    std::fs::create_dir_all(p.join("c/0/0")).unwrap();
    std::fs::write(p.join("c/0/0/0"), [1u8; 10]).unwrap();
    let out = volscope(&["info", &p.to_string_lossy()]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
}
