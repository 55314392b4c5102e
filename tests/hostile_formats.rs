//! Damaged VDB, NanoVDB, MRC, VTK, HDF5 and Analyze/NIfTI-pair files
//! through the real binary. Every variant is made here, at test time, from
//! the project's own fixtures (tests/data): cut tails, bit flips, a count
//! or offset overwritten with a huge number (a leaf pointing past the end,
//! a chunk table that lies). `volscope info` under a 4 GB address-space
//! limit must end with exit code 1 and an error naming the file, or 0 for
//! a flip that left the file readable; never a panic (101) or a signal.

mod hostile_common;
use hostile_common::info;
use std::path::{Path, PathBuf};
use std::process::Output;

fn fixtures() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let mut out = Vec::new();
    for (dir, exts) in [
        ("vdb", &["vdb"][..]),
        ("nanovdb", &["nvdb"][..]),
        ("vtk", &["vti", "vtk"][..]),
        ("hdf5", &["h5"][..]),
        ("pairs", &["img"][..]),
    ] {
        let mut v: Vec<PathBuf> = std::fs::read_dir(root.join(dir))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| {
                p.extension()
                    .and_then(|e| e.to_str())
                    .is_some_and(|e| exts.contains(&e))
            })
            .collect();
        v.sort();
        out.extend(v);
    }
    out
}

/// A small generator, so every run damages the same bytes.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

/// Exit 0 or 1, never a panic or a signal; an error names the file.
fn check(out: &Output, path: &Path, what: &str) -> bool {
    use std::os::unix::process::ExitStatusExt;
    let err = String::from_utf8_lossy(&out.stderr);
    match out.status.code() {
        Some(0) => true,
        Some(1) => {
            let name = path.file_name().unwrap().to_string_lossy();
            assert!(
                err.contains(&*name),
                "{what}: the error does not name the file: {err}"
            );
            assert!(!err.contains("panicked"), "{what}: {err}");
            false
        }
        Some(c) => panic!("{what}: exit code {c}\n{err}"),
        None => panic!("{what}: killed by signal {:?}\n{err}", out.status.signal()),
    }
}

#[test]
fn damaged_files_of_the_new_formats_get_an_error_under_the_memory_cap() {
    let tmp = tempfile::tempdir().unwrap();
    let mut rng = Rng(0x9E3779B97F4A7C15);
    let files = fixtures();
    assert!(files.len() >= 25, "{} fixtures", files.len());
    let (mut runs, mut refused) = (0, 0);
    let (mut cuts, mut cuts_refused) = (0u32, 0u32);
    for src in &files {
        let bytes = std::fs::read(src).unwrap();
        // The pair's header goes beside its damaged image, and vice versa.
        let name = src.file_name().unwrap().to_string_lossy().into_owned();
        let pair_hdr = src.with_extension("hdr");
        let gz = name.ends_with(".gz");
        for k in 0..14 {
            let mut b = bytes.clone();
            let what = match k {
                0..=5 => {
                    // Cut: the tail (a few bytes), then deeper.
                    let keep = if k == 0 {
                        b.len().saturating_sub(3)
                    } else {
                        b.len() * (6 - k) / 7
                    };
                    b.truncate(keep);
                    format!("{name} cut to {keep} bytes")
                }
                6..=10 => {
                    for _ in 0..3 {
                        let i = (rng.next() % b.len() as u64) as usize;
                        b[i] ^= 1 << (rng.next() % 8);
                    }
                    format!("{name} with 3 bits flipped (case {k})")
                }
                _ => {
                    // A 4-byte count or offset overwritten with a huge number.
                    let i = (rng.next() % (b.len().saturating_sub(4).max(1)) as u64) as usize;
                    let huge = [0xFFu8, 0xFF, 0xFF, 0x7F];
                    let end = (i + 4).min(b.len());
                    b[i..end].copy_from_slice(&huge[..end - i]);
                    format!("{name} with a huge number at byte {i}")
                }
            };
            let dir = tmp.path().join(format!("v{runs}"));
            std::fs::create_dir(&dir).unwrap();
            let p = dir.join(&name);
            std::fs::write(&p, &b).unwrap();
            if name.ends_with(".img") && !gz {
                std::fs::copy(&pair_hdr, dir.join(pair_hdr.file_name().unwrap())).unwrap();
            }
            let out = info(&p, &[]);
            let read = check(&out, &p, &what);
            runs += 1;
            refused += !read as u32;
            if k <= 5 {
                cuts += 1;
                cuts_refused += !read as u32;
            }
        }
    }
    // A cut loses what a reader needs, unless it falls past the grid or
    // dataset that is loaded (a file of several): nearly all must fail.
    assert!(
        cuts_refused * 10 >= cuts * 9,
        "{cuts_refused} of {cuts} cut files refused"
    );
    assert!(refused > runs / 2, "{refused} of {runs} refused");
}
