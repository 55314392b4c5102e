//! Tests of [`super::HttpStore`] against the fault-injecting
//! `volscope_testserve::TestServer`.

use std::sync::Arc;
use std::time::Duration;

use zarrs::storage::byte_range::ByteRange;
use zarrs::storage::{ReadableStorageTraits, StorageError, StoreKey};

use super::{HttpConfig, HttpStore};
use volscope_testserve::{Action, Faults, Rule, TempDir, TestServer};

/// Short delays and timeouts so failure tests finish quickly.
fn test_config() -> HttpConfig {
    HttpConfig {
        retry_base_delay: Duration::from_millis(5),
        connect_timeout: Duration::from_secs(2),
        request_timeout: Duration::from_secs(5),
        ..HttpConfig::default()
    }
}

fn key(k: &str) -> StoreKey {
    StoreKey::new(k).expect("valid key")
}

fn data(n: usize) -> Vec<u8> {
    (0..n).map(|i| (i * 7 % 251) as u8).collect()
}

/// A temp dir with `obj` (1000 bytes) and `dir/obj2` (50 bytes), served.
fn setup(faults: Faults) -> (TempDir, TestServer) {
    let dir = TempDir::new("store");
    std::fs::write(dir.path().join("obj"), data(1000)).expect("write");
    std::fs::create_dir_all(dir.path().join("dir")).expect("mkdir");
    std::fs::write(dir.path().join("dir/obj2"), data(50)).expect("write");
    let server = TestServer::start(dir.path(), faults);
    (dir, server)
}

fn store(server: &TestServer) -> HttpStore {
    HttpStore::with_config(&server.url(), test_config()).expect("store")
}

fn partial(
    store: &HttpStore,
    k: &str,
    ranges: Vec<ByteRange>,
) -> Result<Option<Vec<Vec<u8>>>, StorageError> {
    let Some(parts) = store.get_partial_many(&key(k), Box::new(ranges.into_iter()))? else {
        return Ok(None);
    };
    Ok(Some(
        parts
            .map(|p| p.map(|b| b.to_vec()))
            .collect::<Result<_, _>>()?,
    ))
}

fn error_text(result: Result<impl std::fmt::Debug, StorageError>) -> String {
    result.expect_err("expected an error").to_string()
}

#[test]
fn rejects_bad_urls() {
    assert!(HttpStore::new("not a url").is_err());
    let err = HttpStore::new("ftp://example.org/x").expect_err("ftp");
    assert!(err.to_string().contains("ftp"), "{err}");
}

#[test]
fn get_missing_and_ranges() {
    let (_dir, server) = setup(Faults::default());
    let store = store(&server);
    let whole = store.get(&key("obj")).expect("get").expect("present");
    assert_eq!(whole.to_vec(), data(1000));
    assert_eq!(
        store.get(&key("dir/obj2")).expect("get").map(|b| b.len()),
        Some(50)
    );
    assert!(store
        .get(&key("nope/0.0"))
        .expect("404 is not an error")
        .is_none());
    assert_eq!(store.size_key(&key("dir/obj2")).expect("size"), Some(50));
    assert_eq!(store.size_key(&key("nope2")).expect("size"), None);

    // A fresh store, so that nothing comes from the memory cache.
    let store = self::store(&server);
    let d = data(1000);
    let parts = partial(
        &store,
        "obj",
        vec![
            ByteRange::FromStart(10, Some(5)),
            ByteRange::Suffix(4),
            ByteRange::FromStart(990, None),
        ],
    )
    .expect("partial")
    .expect("present");
    assert_eq!(
        parts,
        vec![d[10..15].to_vec(), d[996..].to_vec(), d[990..].to_vec()]
    );
    assert!(
        partial(&store, "missing", vec![ByteRange::FromStart(0, Some(3))])
            .expect("ok")
            .is_none()
    );

    let ranges: Vec<_> = server
        .log()
        .iter()
        .filter_map(|l| l.range.clone())
        .collect();
    for r in ["bytes=10-14", "bytes=-4", "bytes=990-"] {
        assert!(ranges.iter().any(|x| x == r), "{r} not in {ranges:?}");
    }
    // Suffix reads go straight to a range GET: no HEAD first.
    let heads = server.log().iter().filter(|l| l.method == "HEAD").count();
    // (The size of `dir/obj2` came from its cached body.)
    assert_eq!(heads, 1, "only size_key of an unknown key sends HEAD");
}

#[test]
fn retries_server_errors_then_succeeds() {
    let faults = Faults {
        rules: vec![Rule::new("/obj", Action::Status(500)).times(2)],
        ..Faults::default()
    };
    let (_dir, server) = setup(faults);
    let store = store(&server);
    let got = store.get(&key("obj")).expect("third try works");
    assert_eq!(got.map(|b| b.len()), Some(1000));
    let stats = store.stats();
    assert_eq!((stats.retries, stats.requests, stats.errors), (2, 3, 0));
    assert_eq!(server.requests(), 3);
}

#[test]
fn retries_throttling_and_dropped_connections() {
    let faults = Faults {
        rules: vec![
            Rule::new("/dir/obj2", Action::Status(429)).times(1),
            Rule::new("/obj", Action::ShortBody).times(1),
        ],
        ..Faults::default()
    };
    let (_dir, server) = setup(faults);
    let store = store(&server);
    assert_eq!(
        store
            .get(&key("dir/obj2"))
            .expect("429 is retried")
            .map(|b| b.len()),
        Some(50)
    );
    assert_eq!(
        store
            .get(&key("obj"))
            .expect("short body is retried")
            .map(|b| b.to_vec()),
        Some(data(1000))
    );
    assert_eq!((store.stats().retries, server.requests()), (2, 4));
}

#[test]
fn a_server_without_range_support_is_sliced() {
    let faults = Faults {
        rules: vec![Rule::new("/obj", Action::IgnoreRange)],
        ..Faults::default()
    };
    let (_dir, server) = setup(faults);
    let store = store(&server);
    let d = data(1000);
    let got = partial(&store, "obj", vec![ByteRange::FromStart(10, Some(5))]).expect("sliced");
    assert_eq!(got, Some(vec![d[10..15].to_vec()]));
    // The whole object was kept, so further ranges need no request.
    let got = partial(
        &store,
        "obj",
        vec![ByteRange::Suffix(3), ByteRange::FromStart(0, Some(2))],
    );
    assert_eq!(
        got.expect("cached"),
        Some(vec![d[997..].to_vec(), d[..2].to_vec()])
    );
    assert_eq!(server.requests(), 1);
}

#[test]
fn persistent_errors_name_the_url() {
    let faults = Faults {
        rules: vec![
            Rule::new("/dir/obj2", Action::Status(403)),
            Rule::new("/obj", Action::Status(500)),
        ],
        ..Faults::default()
    };
    let (_dir, server) = setup(faults);
    let store = store(&server);
    let msg = error_text(store.get(&key("obj")));
    assert_eq!(
        msg,
        format!("GET {}/obj: status 500 after 4 tries", server.url())
    );
    assert_eq!(store.stats().errors, 1);
    // 403 is an error, not "missing", and is not retried.
    let msg = error_text(store.get(&key("dir/obj2")));
    assert!(
        msg.contains("status 403") && msg.contains("/dir/obj2"),
        "{msg}"
    );
    assert_eq!(server.requests(), 5);
}

#[test]
fn short_and_overlong_bodies_fail_after_retries() {
    let faults = Faults {
        rules: vec![
            Rule::new("/dir/obj2", Action::WrongLength),
            Rule::new("/obj", Action::ShortBody),
        ],
        ..Faults::default()
    };
    let (_dir, server) = setup(faults);
    let store = store(&server);
    let msg = error_text(store.get(&key("obj")));
    assert!(
        msg.contains(&format!("{}/obj", server.url())) && msg.contains("after 4 tries"),
        "{msg}"
    );
    let msg = error_text(partial(
        &store,
        "dir/obj2",
        vec![ByteRange::FromStart(5, Some(10))],
    ));
    assert!(
        msg.contains("/dir/obj2 (bytes=5-14)") && msg.contains("after 4 tries"),
        "{msg}"
    );
    assert_eq!(server.requests(), 8);
    assert_eq!(store.stats().retries, 6);
}

#[test]
fn a_short_range_answer_is_an_error() {
    let faults = Faults {
        rules: vec![Rule::new("/obj", Action::TruncatedRange)],
        ..Faults::default()
    };
    let (_dir, server) = setup(faults);
    let store = store(&server);
    let msg = error_text(partial(
        &store,
        "obj",
        vec![ByteRange::FromStart(0, Some(100))],
    ));
    assert!(
        msg.contains("wrong length: asked for 100 bytes, got 99"),
        "{msg}"
    );
}

#[test]
fn redirects_are_followed_and_loops_end() {
    let faults = Faults {
        rules: vec![
            Rule::new("/loop", Action::RedirectTo("/loop".into())),
            Rule::new("/ping", Action::RedirectTo("/pong".into())),
            Rule::new("/pong", Action::RedirectTo("/ping".into())),
            Rule::new("/moved", Action::RedirectTo("/obj".into())),
        ],
        ..Faults::default()
    };
    let (_dir, server) = setup(faults);
    let store = store(&server);
    for k in ["loop", "ping"] {
        let msg = error_text(store.get(&key(k)));
        assert!(
            msg.contains("too many redirects") && msg.contains(k),
            "{msg}"
        );
    }
    // 2 loops of 1 + max_redirects requests each, never retried.
    assert_eq!(server.requests(), 12);
    // A redirected range request keeps its Range header.
    let parts = partial(&store, "moved", vec![ByteRange::FromStart(3, Some(4))]).expect("ok");
    assert_eq!(parts, Some(vec![data(1000)[3..7].to_vec()]));
    let last = server.log().pop().expect("logged");
    assert_eq!(
        (last.path.as_str(), last.range.as_deref()),
        ("/obj", Some("bytes=3-6"))
    );
}

#[test]
fn a_dead_server_gives_errors_not_hangs() {
    let faults = Faults {
        die_after: Some(1),
        ..Faults::default()
    };
    let (_dir, server) = setup(faults);
    let store = store(&server);
    assert!(store.get(&key("obj")).expect("first").is_some());
    let msg = error_text(store.get(&key("dir/obj2")));
    assert!(
        msg.contains("/dir/obj2") && msg.contains("after 4 tries"),
        "{msg}"
    );
    server.kill();
    assert!(store.size_key(&key("other")).is_err());
    assert_eq!(store.stats().errors, 2);
}

#[test]
fn killing_the_server_mid_request_fails_the_read() {
    let faults = Faults {
        latency_ms: 300,
        ..Faults::default()
    };
    let (_dir, server) = setup(faults);
    let server = Arc::new(server);
    let store = store(&server);
    let killer = {
        let server = server.clone();
        std::thread::spawn(move || {
            while server.requests() == 0 {
                std::thread::sleep(Duration::from_millis(5));
            }
            server.kill();
        })
    };
    let result = store.get(&key("obj"));
    killer.join().expect("killer");
    assert!(error_text(result).contains("/obj"));
}

#[test]
fn memory_cache_answers_repeats() {
    let (_dir, server) = setup(Faults::default());
    let store = store(&server);
    store.get(&key("obj")).expect("get");
    store.get(&key("obj")).expect("get");
    // Ranges of a cached whole object are cut from it.
    let parts = partial(&store, "obj", vec![ByteRange::FromStart(1, Some(2))]).expect("ok");
    assert_eq!(parts, Some(vec![data(1000)[1..3].to_vec()]));
    assert_eq!(store.size_key(&key("obj")).expect("size"), Some(1000));
    // Missing keys are remembered as missing.
    assert!(store.get(&key("missing")).expect("ok").is_none());
    assert!(store.get(&key("missing")).expect("ok").is_none());
    assert_eq!(server.requests(), 2);
    let stats = store.stats();
    assert_eq!((stats.requests, stats.memory_hits), (2, 3));
    assert_eq!(stats.bytes_fetched, 1000);
}

#[test]
fn disk_cache_survives_a_new_store() {
    let (_dir, server) = setup(Faults::default());
    let cache = TempDir::new("cache");
    let open = || {
        store(&server)
            .with_disk_cache(cache.path(), 1 << 20)
            .expect("cache")
    };
    let ranges = || vec![ByteRange::FromStart(10, Some(20)), ByteRange::Suffix(10)];
    let first = open();
    let whole = first.get(&key("obj")).expect("get");
    let parts = partial(&first, "dir/obj2", ranges()).expect("partial");
    assert_eq!(first.stats().requests, 3);
    drop(first);

    let second = open();
    assert_eq!(second.get(&key("obj")).expect("get"), whole);
    assert_eq!(
        partial(&second, "dir/obj2", ranges()).expect("partial"),
        parts
    );
    let stats = second.stats();
    assert_eq!((stats.requests, stats.disk_hits), (0, 3));
    assert_eq!(server.requests(), 3);

    // Damaged entries are ignored and fetched again.
    for entry in std::fs::read_dir(cache.path()).expect("dir") {
        let path = entry.expect("entry").path();
        let len = std::fs::metadata(&path).expect("meta").len();
        std::fs::File::options()
            .write(true)
            .open(&path)
            .and_then(|f| f.set_len(len / 2))
            .expect("truncate");
    }
    let third = open();
    assert_eq!(third.get(&key("obj")).expect("get"), whole);
    assert_eq!((third.stats().requests, third.stats().disk_hits), (1, 0));
}

#[test]
fn concurrency_is_bounded() {
    let dir = TempDir::new("many");
    for i in 0..32 {
        std::fs::write(dir.path().join(format!("c{i}")), data(100)).expect("write");
    }
    let server = TestServer::start(
        dir.path(),
        Faults {
            latency_ms: 50,
            ..Faults::default()
        },
    );
    let config = HttpConfig {
        max_in_flight: 4,
        ..test_config()
    };
    let store = Arc::new(HttpStore::with_config(&server.url(), config).expect("store"));
    let threads: Vec<_> = (0..32)
        .map(|i| {
            let store = store.clone();
            std::thread::spawn(move || store.get(&key(&format!("c{i}"))).map(|b| b.is_some()))
        })
        .collect();
    for t in threads {
        assert!(t.join().expect("thread").expect("get"));
    }
    assert_eq!(server.requests(), 32);
    assert!(server.max_in_flight() <= 4, "{}", server.max_in_flight());
    assert_eq!(store.stats().in_flight, 0);
}

#[test]
fn oversized_objects_are_refused_before_reading() {
    let (_dir, server) = setup(Faults::default());
    let config = HttpConfig {
        max_object_bytes: 100,
        ..test_config()
    };
    let store = HttpStore::with_config(&server.url(), config).expect("store");
    let msg = error_text(store.get(&key("obj")));
    assert!(
        msg.contains("Content-Length 1000 exceeds the 100-byte limit"),
        "{msg}"
    );
    assert_eq!(store.stats().bytes_fetched, 0);
    assert_eq!(
        store.get(&key("dir/obj2")).expect("small").map(|b| b.len()),
        Some(50)
    );
}

/// Writes a plain and a sharded array with zarrs's filesystem store, then
/// reads them back over HTTP.
#[test]
fn zarrs_reads_arrays_over_http() {
    use zarrs::array::{codec, data_type, ArrayBuilder, ArraySubset};
    use zarrs::filesystem::FilesystemStore;

    let dir = TempDir::new("zarr");
    let fs_store = Arc::new(FilesystemStore::new(dir.path()).expect("fs store"));
    zarrs::group::GroupBuilder::new()
        .build(fs_store.clone(), "/")
        .expect("group")
        .store_metadata()
        .expect("group metadata");
    let values: Vec<u16> = (0..64 * 64).map(|i| (i * 3 % 65_521) as u16).collect();
    let all = ArraySubset::new_with_ranges(&[0..64, 0..64]);
    let gzip = || -> Vec<Arc<dyn zarrs::array::BytesToBytesCodecTraits>> {
        vec![Arc::new(codec::GzipCodec::new(5).expect("gzip"))]
    };
    let plain = ArrayBuilder::new(vec![64, 64], vec![16, 16], data_type::uint16(), 0u16)
        .bytes_to_bytes_codecs(gzip())
        .build(fs_store.clone(), "/plain")
        .expect("plain array");
    plain.store_metadata().expect("metadata");
    // Leave chunk (3, 3) unwritten: it must read as the fill value.
    plain
        .store_array_subset(
            &ArraySubset::new_with_ranges(&[0..48, 0..64]),
            values[..48 * 64].to_vec(),
        )
        .expect("store");
    let sharded = ArrayBuilder::new(vec![64, 64], vec![32, 32], data_type::uint16(), 0u16)
        .subchunk_shape(vec![8, 8])
        .bytes_to_bytes_codecs(gzip())
        .build(fs_store.clone(), "/sharded")
        .expect("sharded array");
    sharded.store_metadata().expect("metadata");
    sharded
        .store_array_subset(&all, values.clone())
        .expect("store");

    let server = TestServer::start(dir.path(), Faults::default());
    let http = Arc::new(store(&server));
    zarrs::group::Group::open(http.clone(), "/").expect("group over http");

    let remote = zarrs::array::Array::open(http.clone(), "/plain").expect("open plain");
    let local = zarrs::array::Array::open(fs_store.clone(), "/plain").expect("open local");
    let a: Vec<u16> = remote.retrieve_array_subset(&all).expect("remote read");
    let b: Vec<u16> = local.retrieve_array_subset(&all).expect("local read");
    assert_eq!(a, b);
    assert!(a[48 * 64..].iter().all(|v| *v == 0));

    // Through a store rooted at the array, as `Array::open(store, "/")`.
    let rooted =
        HttpStore::with_config(&format!("{}/sharded", server.url()), test_config()).expect("store");
    let remote = zarrs::array::Array::open(Arc::new(rooted), "/").expect("open sharded");
    let local = zarrs::array::Array::open(fs_store, "/sharded").expect("open local");
    let before = server.log().len();
    let window = ArraySubset::new_with_ranges(&[3..13, 40..45]);
    let a: Vec<u16> = remote.retrieve_array_subset(&window).expect("remote read");
    let b: Vec<u16> = local.retrieve_array_subset(&window).expect("local read");
    assert_eq!(a, b);
    let log = server.log()[before..].to_vec();
    let shard_reads: Vec<_> = log
        .iter()
        .filter(|l| l.path.starts_with("/sharded/c/"))
        .collect();
    assert!(!shard_reads.is_empty(), "{log:?}");
    assert!(
        shard_reads
            .iter()
            .all(|l| l.method == "HEAD" || l.range.is_some()),
        "{log:?}"
    );
    assert!(
        shard_reads
            .iter()
            .any(|l| l.range.as_deref().is_some_and(|r| r.starts_with("bytes=-"))),
        "{log:?}"
    );
    let full: Vec<u16> = remote.retrieve_array_subset(&all).expect("all");
    assert_eq!(full, values);
}
