//! What the command-line tests share: the binary run on the test adapter
//! (lavapipe, with a runtime dir it wants), a run that must succeed, and a
//! render's PNG read back with its summary.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

/// `volscope ARGS` on the llvmpipe adapter.
pub fn volscope(args: &[&str]) -> Output {
    let xdg = std::env::temp_dir().join("volscope-xdg");
    let _ = std::fs::create_dir_all(&xdg);
    Command::new(env!("CARGO_BIN_EXE_volscope"))
        .args(args)
        .env("XDG_RUNTIME_DIR", xdg)
        .env("VOLSCOPE_ADAPTER", "llvmpipe")
        .output()
        .unwrap()
}

/// [`volscope`], which must succeed: its stdout.
pub fn ok(args: &[&str]) -> String {
    let o = volscope(args);
    assert!(
        o.status.success(),
        "volscope {args:?} failed: {}\n(the GPU tests need a Vulkan adapter: install mesa-vulkan-drivers)",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The RGB pixels of a PNG `render` wrote, and its `volscope-render`
/// summary ("" when it has none).
pub fn read_png(p: &Path) -> (Vec<u8>, String) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(p).unwrap()));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0u8; r.output_buffer_size().unwrap()];
    r.next_frame(&mut buf).unwrap();
    let text = r
        .info()
        .uncompressed_latin1_text
        .iter()
        .find(|t| t.keyword == "volscope-render")
        .map(|t| t.text.clone())
        .unwrap_or_default();
    (buf, text)
}
