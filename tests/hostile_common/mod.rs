//! What the hostile-file tests share: `volscope info` under a memory limit,
//! the checks of how it ended, and small fixtures and headers.
#![allow(dead_code)]

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use volscope::formats::{self, SaveOptions};
use volscope::volume::{Dims, Samples, Volume};

/// Address-space limit for the child, in KiB (about 3.8 GiB).
pub const VMEM_KB: u64 = 4_000_000;

/// Run `volscope info PATH ARGS...` under the memory limit.
pub fn info(path: &Path, args: &[&str]) -> Output {
    let script = format!("ulimit -v {VMEM_KB}; exec \"$0\" info \"$@\"");
    Command::new("bash")
        .arg("-c")
        .arg(script)
        .arg(env!("CARGO_BIN_EXE_volscope"))
        .arg(path)
        .args(args)
        .output()
        .expect("run bash")
}

pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The run ended by itself with one of `codes`; on failure, show everything.
pub fn assert_exit(out: &Output, codes: &[i32], path: &Path) -> i32 {
    use std::os::unix::process::ExitStatusExt;
    match out.status.code() {
        Some(c) if codes.contains(&c) => c,
        Some(c) => panic!(
            "{}: exit code {c}, wanted one of {codes:?}\nstdout: {}\nstderr: {}",
            path.display(),
            text(&out.stdout),
            text(&out.stderr)
        ),
        None => panic!(
            "{}: killed by signal {:?}\nstderr: {}",
            path.display(),
            out.status.signal(),
            text(&out.stderr)
        ),
    }
}

/// The file name as the binary prints it (lossily, for non-UTF-8 names).
pub fn shown_name(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// Exit code 1, and stderr names the file.
pub fn assert_error(path: &Path, args: &[&str]) -> String {
    let out = info(path, args);
    assert_exit(&out, &[1], path);
    let err = text(&out.stderr);
    assert!(
        err.contains(&shown_name(path)),
        "error does not name {}: {err}",
        path.display()
    );
    err
}

/// Exit code 1 naming the file, or 0; returns (code, stdout, stderr).
pub fn assert_handled(path: &Path, args: &[&str]) -> (i32, String, String) {
    let out = info(path, args);
    let c = assert_exit(&out, &[0, 1], path);
    let err = text(&out.stderr);
    if c == 1 {
        assert!(
            err.contains(&shown_name(path)),
            "error does not name {}: {err}",
            path.display()
        );
    }
    (c, text(&out.stdout), err)
}

/// Exit code 0; returns stdout.
pub fn assert_loads(path: &Path, args: &[&str]) -> String {
    let out = info(path, args);
    assert_exit(&out, &[0], path);
    text(&out.stdout)
}

pub fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().expect("tempdir")
}

pub fn write(dir: &Path, name: impl AsRef<OsStr>, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name.as_ref());
    std::fs::write(&p, bytes).expect("write fixture");
    p
}

/// A small u8 ramp volume.
pub fn ramp(w: u32, h: u32, d: u32) -> Volume {
    let n = (w * h * d) as usize;
    let data = (0..n).map(|i| (i * 7 % 256) as u8).collect();
    let mut v = Volume::new(Dims::new(w, h, d), 1, Samples::U8(data)).expect("volume");
    v.normalized = true;
    v
}

/// `v` written by our own writer for `name`'s extension, as bytes.
pub fn encoded(v: &Volume, dir: &Path, name: &str) -> Vec<u8> {
    let p = dir.join(name);
    formats::save(v, &p, &SaveOptions::default()).expect("save");
    std::fs::read(&p).expect("read back")
}

pub fn nrrd_header(sizes: &str, ty: &str, encoding: &str) -> String {
    let dim = sizes.split_whitespace().count();
    format!("NRRD0004\ntype: {ty}\ndimension: {dim}\nsizes: {sizes}\nendian: little\nencoding: {encoding}\n\n")
}

pub fn mha_header(sizes: &str, ty: &str) -> String {
    let n = sizes.split_whitespace().count();
    format!("ObjectType = Image\nNDims = {n}\nDimSize = {sizes}\nElementType = {ty}\nElementDataFile = LOCAL\n")
}

/// Dimension sets no loader may accept as they are: a zero axis, 2^31 on one
/// axis, 65536³, and products that overflow u64.
pub const BAD_SIZES: &[&str] = &[
    "0 8 8",
    "8 0 8",
    "2147483648 1 1",
    "2147483648 2147483648 1",
    "65536 65536 65536",
    "4294967296 4294967296 4294967296",
    "18446744073709551615 18446744073709551615 2",
    "99999999999999999999999 1 1",
    "-1 8 8",
];
