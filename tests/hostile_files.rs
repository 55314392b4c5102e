//! Hostile files through the real binary, as tests/hostile.rs: NaN and Inf
//! volumes, truncated and shrinking files, a slice stack with an odd slice,
//! awkward file names, a detached header naming a device, cut DICOM files
//! and the fuzzers' finds. Each run ends with exit code 1 naming the file,
//! or 0, never a panic or a signal.

mod hostile_common;
use hostile_common::*;
use std::ffi::{OsStr, OsString};
use std::os::unix::ffi::{OsStrExt, OsStringExt};
use std::path::Path;
use std::process::Command;
use volscope::formats::{self, SaveOptions};
use volscope::volume::{Dims, Samples, Volume};

#[test]
fn nan_and_inf_floats_load_and_are_counted() {
    let dir = tmp();
    let mut data = vec![1.0f32; 64];
    data[0] = f32::NAN;
    data[1] = f32::NAN;
    data[2] = f32::INFINITY;
    data[3] = f32::NEG_INFINITY;
    data[4] = f32::INFINITY;
    let v = Volume::new(Dims::new(4, 4, 4), 1, Samples::F32(data.into())).expect("volume");
    for ext in ["nrrd", "mha", "dds", "ktx2", "raw"] {
        let p = dir.path().join(format!("nan.{ext}"));
        formats::save(&v, &p, &SaveOptions::default()).expect("save");
        let args: &[&str] = if ext == "raw" {
            &["--dims", "4x4x4", "--type", "f32"]
        } else {
            &[]
        };
        let out = assert_loads(&p, args);
        assert!(out.contains("nan 2 inf 3"), "{ext}: {out}");
    }
    // All NaN.
    let all = Volume::new(
        Dims::new(2, 2, 2),
        1,
        Samples::F32(vec![f32::NAN; 8].into()),
    )
    .expect("volume");
    let p = dir.path().join("allnan.nrrd");
    formats::save(&all, &p, &SaveOptions::default()).expect("save");
    let out = assert_loads(&p, &[]);
    assert!(out.contains("nan 8 inf 0"), "{out}");
    let json = info(&p, &["--json"]);
    assert_exit(&json, &[0], &p);
    let j: serde_json::Value = serde_json::from_slice(&json.stdout).expect("json");
    assert_eq!(j["channels_stats"][0]["nan"], 8);
}

#[test]
fn truncated_files_are_refused() {
    let dir = tmp();
    let v = ramp(16, 16, 8);
    for ext in ["nrrd", "mha", "dds", "ktx2"] {
        let good = encoded(&v, dir.path(), &format!("good.{ext}"));
        let n = good.len();
        let mut cuts: Vec<usize> = vec![0, 1, 4, 16, 64, 100, 128, 200, n / 2, n - 1];
        cuts.retain(|&c| c < n);
        for c in cuts {
            let p = write(dir.path(), format!("cut{c}.{ext}"), &good[..c]);
            let (code, out, _) = assert_handled(&p, &[]);
            assert_eq!(code, 1, "{ext} cut at {c} of {n} loaded: {out}");
        }
    }
    // Raw whose size does not match its name, either way.
    for (name, len) in [("r_16x16x8_uint8.raw", 2047), ("s_16x16x8_uint8.raw", 2049)] {
        let p = write(dir.path(), name, &vec![0u8; len]);
        assert_error(&p, &[]);
    }
}

#[test]
fn file_shrinking_during_load_is_handled() {
    // A 64 MiB raw file cut to a few bytes at staggered moments while the
    // binary reads it. Whatever the moment, the run must end by itself.
    let dir = tmp();
    let p = dir.path().join("shrink_512x512x256_uint8.raw");
    let full = vec![3u8; 512 * 512 * 256];
    for delay_ms in [0u64, 2, 5, 10, 20, 40] {
        std::fs::write(&p, &full).expect("write");
        let child = Command::new("bash")
            .arg("-c")
            .arg(format!("ulimit -v {VMEM_KB}; exec \"$0\" info \"$1\""))
            .arg(env!("CARGO_BIN_EXE_volscope"))
            .arg(&p)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("spawn");
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        std::fs::OpenOptions::new()
            .write(true)
            .open(&p)
            .and_then(|f| f.set_len(100))
            .expect("truncate");
        let out = child.wait_with_output().expect("wait");
        let c = assert_exit(&out, &[0, 1], &p);
        if c == 1 {
            let err = text(&out.stderr);
            assert!(err.contains(&shown_name(&p)), "{err}");
        }
    }
}

#[test]
fn slice_stack_with_an_odd_slice_is_refused() {
    let dir = tmp();
    let stack = dir.path().join("stack");
    let slices = SaveOptions {
        stack: true,
        ..SaveOptions::default()
    };
    formats::save(&ramp(8, 8, 3), &stack.join("s.png"), &slices).expect("save");
    let odd = dir.path().join("odd");
    formats::save(&ramp(4, 4, 1), &odd.join("o.png"), &slices).expect("save");
    let odd_file = std::fs::read_dir(&odd)
        .expect("odd")
        .filter_map(|e| e.ok())
        .find(|e| e.path().extension() == Some(OsStr::new("png")))
        .expect("an odd slice")
        .path();
    std::fs::copy(&odd_file, stack.join("s_0003.png")).expect("copy");
    assert!(assert_error(&stack, &[]).contains("s_0003.png"));
    // The same stack opened through one of its files.
    let err = assert_error(&stack.join("s_0000.png"), &[]);
    assert!(err.contains("s_0003.png"), "{err}");
}

#[test]
fn awkward_file_names_work() {
    let dir = tmp();
    let good = encoded(&ramp(4, 4, 4), dir.path(), "good.nrrd");
    // Not UTF-8.
    let mut raw_name = b"vol\xff\xfe-".to_vec();
    raw_name.extend_from_slice(b".nrrd");
    let name = OsString::from_vec(raw_name);
    let p = write(dir.path(), &name, &good);
    assert!(assert_loads(&p, &[]).contains("4x4x4"));
    let mut bad_name = b"bad\xff\xfe-".to_vec();
    bad_name.extend_from_slice(b".nrrd");
    let p = write(dir.path(), OsStr::from_bytes(&bad_name), &good[..40]);
    let err = assert_error(&p, &[]);
    assert!(err.contains('\u{FFFD}'), "{err}");
    // 255 bytes, the most a Linux file name holds.
    let long = format!("{}.nrrd", "a".repeat(250));
    assert_eq!(long.len(), 255);
    let p = write(dir.path(), &long, &good);
    assert!(assert_loads(&p, &[]).contains("4x4x4"));
    let long_bad = format!("{}.nrrd", "b".repeat(250));
    let p = write(dir.path(), &long_bad, &good[..40]);
    assert_error(&p, &[]);
    // A raw name-convention file under a non-UTF-8 name: no layout can be
    // read from the name, so it is refused in words.
    let mut raw = b"v_4x4x4_uint8\xff".to_vec();
    raw.extend_from_slice(b".raw");
    let p = write(dir.path(), OsStr::from_bytes(&raw), &[0u8; 64]);
    assert_handled(&p, &[]);
}

#[test]
fn detached_header_naming_a_device_is_refused() {
    let dir = tmp();
    for target in ["/dev/zero", "/dev/urandom", "/dev/stdin", "/proc/self/mem"] {
        let h = format!(
            "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\ndata file: {target}\n"
        );
        let name = format!("dev{}.nhdr", target.replace('/', "_"));
        let p = write(dir.path(), &name, h.as_bytes());
        let err = assert_error(&p, &[]);
        assert!(err.contains(target), "{err}");
        let m = format!(
            "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_UCHAR\nElementDataFile = {target}\n"
        );
        let p = write(dir.path(), name.replace(".nhdr", ".mhd"), m.as_bytes());
        assert_error(&p, &[]);
    }
    // A folder as the data file.
    std::fs::create_dir(dir.path().join("sub")).expect("mkdir");
    let h = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\ndata file: sub\n";
    let p = write(dir.path(), "folder.nhdr", h.as_bytes());
    assert_error(&p, &[]);
}

#[test]
fn truncated_dicom_is_refused() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let dir = tmp();
    for name in [
        "dicom_jpeg.dcm",
        "dicom_deflate.dcm",
        "dicom_enhanced.dcm",
        "dicom_mixed/slice0.dcm",
    ] {
        let good = std::fs::read(src.join(name)).expect("fixture");
        let n = good.len();
        let stem = name.replace('/', "_").replace(".dcm", "");
        for c in [
            0,
            100,
            128,
            132,
            140,
            200,
            300,
            n / 2,
            n - 200,
            n - 10,
            n - 1,
        ] {
            if c >= n {
                continue;
            }
            let p = write(dir.path(), format!("{stem}_cut{c}.dcm"), &good[..c]);
            let (code, out, _) = assert_handled(&p, &[]);
            // The last bytes may be padding a decoder does without.
            if c + 10 < n {
                assert_eq!(code, 1, "{name} cut at {c} of {n} loaded: {out}");
            }
        }
    }
}

/// Inputs the fuzz targets found to crash or exhaust memory, kept under
/// tests/hostile/ (see the README there): each must now end in an error
/// that names the file (or a load).
#[test]
fn fuzz_finds_are_handled() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/hostile");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).expect("tests/hostile") {
        let p = e.expect("entry").path();
        if p.extension().is_some_and(|x| x == "md") {
            continue;
        }
        // Copy each under a name of its own, so that the folder's other
        // files are not taken for slices of a series or stack.
        let d = tmp();
        let q = d.path().join(p.file_name().expect("name"));
        std::fs::copy(&p, &q).expect("copy");
        assert_handled(&q, &[]);
        n += 1;
    }
    assert!(n > 0, "no files in {}", dir.display());
}
