//! Shared harness: write the input to a file on tmpfs under the extension the
//! format claims, and load it through the registry with a small memory cap,
//! as a user's drop would.

use std::path::PathBuf;
use volscope::formats::{self, LoadOptions};

/// Load `data` as a file named `fuzz.EXT`. Errors are fine; panics, hangs and
/// huge allocations are the bugs.
pub fn load_as(ext: &str, data: &[u8]) {
    let dir = std::env::var_os("FUZZ_TMP").map_or_else(|| PathBuf::from("/dev/shm"), PathBuf::from);
    let p = dir.join(format!("volscope-fuzz-{}-{}.{ext}", std::process::id(), ext.replace('.', "_")));
    if std::fs::write(&p, data).is_err() {
        return;
    }
    let opts = LoadOptions {
        max_bytes: 64 << 20,
        ..Default::default()
    };
    let _ = formats::load(&p, &opts);
}
