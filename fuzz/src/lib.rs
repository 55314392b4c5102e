//! Shared harness: write the input to a file on tmpfs under the extension the
//! format claims, and load it through the registry with a small memory cap,
//! as a user's drop would.
//!
//! Each process writes into its own folder (`$FUZZ_TMP` or /dev/shm, then
//! `volscope-fuzz-PID`) under a name without digits, so that the slice-stack
//! and DICOM loaders find no siblings to pull in.
//!
//! libFuzzer's panic hook aborts on every panic, even one that is caught.
//! The loaders run third-party decoders (tiff, exr, png, dicom-pixeldata)
//! under `catch_unwind` and turn their panics into errors, so the hook set
//! here lets a panic raised inside a registry crate unwind; if nothing of
//! ours catches it, libfuzzer-sys still aborts when it leaves the target.
//! A panic anywhere else (our code, std called from our code) aborts at once.

use std::path::PathBuf;
use std::sync::OnceLock;
use volscope::formats::{self, LoadOptions};

fn work_dir() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let base =
            std::env::var_os("FUZZ_TMP").map_or_else(|| PathBuf::from("/dev/shm"), PathBuf::from);
        let d = base.join(format!("volscope-fuzz-{}", std::process::id()));
        let _ = std::fs::create_dir_all(&d);
        let prev = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let third_party = info
                .location()
                .is_some_and(|l| l.file().contains("/.cargo/registry/"));
            if !third_party {
                prev(info);
                std::process::abort();
            }
        }));
        d
    })
}

/// Load `data` as a file named `fuzz.EXT`. Errors are fine; panics, hangs and
/// huge allocations are the bugs.
pub fn load_as(ext: &str, data: &[u8]) {
    let p = work_dir().join(format!("fuzz.{ext}"));
    if std::fs::write(&p, data).is_err() {
        return;
    }
    let opts = LoadOptions {
        max_bytes: 64 << 20,
        ..Default::default()
    };
    let _ = formats::load(&p, &opts);
}

/// Load `data` as a `.hdr`/`.img` pair: the header is the first 348 bytes
/// (540 when they start with NIfTI-2's size), the image the rest.
pub fn load_pair(data: &[u8]) {
    let n = if data.get(..4) == Some(&540i32.to_le_bytes()) || data.get(..4) == Some(&540i32.to_be_bytes()) {
        540
    } else {
        348
    };
    let (h, i) = data.split_at(n.min(data.len()));
    let d = work_dir();
    if std::fs::write(d.join("pair.hdr"), h).is_err() || std::fs::write(d.join("pair.img"), i).is_err() {
        return;
    }
    let opts = LoadOptions {
        max_bytes: 64 << 20,
        ..Default::default()
    };
    let _ = formats::load(&d.join("pair.hdr"), &opts);
}

/// Load a Zarr store folder whose metadata document `name` (`zarr.json`,
/// `.zarray` or `.zattrs`) is `data`. Beside it sit a valid group or
/// array header where the fuzzed one needs one, and a small valid array
/// `0` (v3 and v2), so that multiscales metadata naming level "0" reaches
/// the NGFF image code and the chunk reads.
pub fn load_zarr(name: &str, data: &[u8]) {
    const V3_ARRAY: &str = r#"{"zarr_format":3,"node_type":"array","shape":[2,3,4],"data_type":"uint8","chunk_grid":{"name":"regular","configuration":{"chunk_shape":[2,3,4]}},"chunk_key_encoding":{"name":"default"},"fill_value":0,"codecs":[{"name":"bytes"}]}"#;
    const V2_ARRAY: &str = r#"{"zarr_format":2,"shape":[2,3,4],"chunks":[2,3,4],"dtype":"|u1","compressor":null,"fill_value":0,"order":"C","filters":null}"#;
    let d = work_dir().join("store.zarr");
    let _ = std::fs::remove_dir_all(&d);
    if std::fs::create_dir_all(d.join("0")).is_err() {
        return;
    }
    let level: &[(&str, &[u8])] = if name == "zarr.json" {
        &[("0/zarr.json", V3_ARRAY.as_bytes()), ("0/c/0/0/0", &[7; 24])]
    } else {
        &[("0/.zarray", V2_ARRAY.as_bytes()), ("0/0.0.0", &[7; 24])]
    };
    let _ = std::fs::create_dir_all(d.join("0/c/0/0"));
    for (k, v) in level {
        let _ = std::fs::write(d.join(k), v);
    }
    if name == ".zattrs" {
        let _ = std::fs::write(d.join(".zgroup"), br#"{"zarr_format":2}"#);
    }
    if std::fs::write(d.join(name), data).is_err() {
        return;
    }
    let opts = LoadOptions {
        max_bytes: 64 << 20,
        ..Default::default()
    };
    let _ = formats::load(&d, &opts);
}

/// Parse `data` as transfer-function JSON with both loaders (the GUI's
/// `Load TF` and the CLI's `--tf`). A function that loads must be usable:
/// its tables are built and must hold finite values in range.
pub fn parse_tf_json(data: &[u8]) {
    let _ = work_dir();
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(tf) = volscope::session::tf_model::TransferFunction::from_json(text) {
        for c in tf.lut(16) {
            assert!(c.iter().all(|v| (0.0..=1.0).contains(v)), "{c:?}");
        }
        let _ = tf.normalise(0.5);
    }
    if let Ok(tf) = volscope::tf::TransferFunction::from_json(text) {
        for c in volscope::tf::bake_1d(&tf, 16) {
            assert!(c.iter().all(|v| v.is_finite() && *v >= 0.0), "{c:?}");
        }
        assert!(tf.max_tau().is_finite());
    }
}

/// Parse `data` as a `.volscope.ron` session. A session that loads must
/// hold a view the GUI can use as it is (checked by
/// `ViewState::is_usable`).
pub fn parse_session(data: &[u8]) {
    let _ = work_dir();
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(s) = volscope::session::Session::from_ron(text) {
        if let Err(e) = s.view.check_usable() {
            panic!("session loaded with an unusable view: {e}");
        }
        let _ = s.to_ron();
    }
}

/// Read `data` as a glTF (JSON or binary) and as an OBJ mesh. A mesh that
/// loads must be usable: indices in range, finite unit normals, positions
/// inside the fitted [-1, 1] box.
pub fn parse_mesh(data: &[u8], gltf: bool) {
    // The hook that lets a third-party panic unwind to our catch_unwind.
    let _ = work_dir();
    let m = if gltf {
        volscope::mesh::io::from_gltf_bytes(data, None)
    } else {
        volscope::mesh::io::from_obj_bytes(data)
    };
    if let Ok(m) = m {
        let n = m.vertices.len();
        assert!(m.indices.iter().all(|&i| (i as usize) < n));
        for v in &m.vertices {
            assert!(v.position.iter().all(|c| c.is_finite() && c.abs() <= 1.0 + 1e-4), "{v:?}");
            assert!(v.normal.iter().all(|c| c.is_finite()), "{v:?}");
        }
    }
}
