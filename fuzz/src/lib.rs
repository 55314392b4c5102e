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
