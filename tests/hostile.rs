//! Hostile files through the real binary: `volscope info FILE` under a
//! 4 GB address-space limit must end with exit code 1 (an error that names
//! the file) or 0 (loaded, perhaps with warnings), never with a panic (101)
//! or a signal (an allocation the limit refused, a stack overflow, SIGBUS).
//!
//! Every file is written by the test itself into a temporary folder: bad
//! dimensions in raw flags and in NRRD/MetaImage headers, sizes that
//! overflow 64 bits, a gzip bomb, broken KTX2 and DDS headers, NaN/Inf
//! volumes, truncated and shrinking files, a slice stack with an odd slice,
//! awkward file names, a detached header naming /dev/zero, cut DICOM files.

use std::ffi::{OsStr, OsString};
use std::io::Write;
use std::os::unix::ffi::{OsStrExt, OsStringExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use volscope::formats::{self, SaveOptions};
use volscope::volume::{Dims, Samples, Volume};

/// Address-space limit for the child, in KiB (about 3.8 GiB).
const VMEM_KB: u64 = 4_000_000;

/// Run `volscope info PATH ARGS...` under the memory limit.
fn info(path: &Path, args: &[&str]) -> Output {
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

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The run ended by itself with one of `codes`; on failure, show everything.
fn assert_exit(out: &Output, codes: &[i32], path: &Path) -> i32 {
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
fn shown_name(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// Exit code 1, and stderr names the file.
fn assert_error(path: &Path, args: &[&str]) -> String {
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
fn assert_handled(path: &Path, args: &[&str]) -> (i32, String, String) {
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
fn assert_loads(path: &Path, args: &[&str]) -> String {
    let out = info(path, args);
    assert_exit(&out, &[0], path);
    text(&out.stdout)
}

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().expect("tempdir")
}

fn write(dir: &Path, name: impl AsRef<OsStr>, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name.as_ref());
    std::fs::write(&p, bytes).expect("write fixture");
    p
}

/// A small u8 ramp volume.
fn ramp(w: u32, h: u32, d: u32) -> Volume {
    let n = (w * h * d) as usize;
    let data = (0..n).map(|i| (i * 7 % 256) as u8).collect();
    let mut v = Volume::new(Dims::new(w, h, d), 1, Samples::U8(data)).expect("volume");
    v.normalized = true;
    v
}

/// `v` written by our own writer for `name`'s extension, as bytes.
fn encoded(v: &Volume, dir: &Path, name: &str) -> Vec<u8> {
    let p = dir.join(name);
    formats::save(v, &p, &SaveOptions::default()).expect("save");
    std::fs::read(&p).expect("read back")
}

fn nrrd_header(sizes: &str, ty: &str, encoding: &str) -> String {
    let dim = sizes.split_whitespace().count();
    format!("NRRD0004\ntype: {ty}\ndimension: {dim}\nsizes: {sizes}\nendian: little\nencoding: {encoding}\n\n")
}

fn mha_header(sizes: &str, ty: &str) -> String {
    let n = sizes.split_whitespace().count();
    format!("ObjectType = Image\nNDims = {n}\nDimSize = {sizes}\nElementType = {ty}\nElementDataFile = LOCAL\n")
}

/// Dimension sets no loader may accept as they are: a zero axis, 2^31 on one
/// axis, 65536³, and products that overflow u64.
const BAD_SIZES: &[&str] = &[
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

#[test]
fn raw_flags_with_bad_dims_are_refused() {
    let dir = tmp();
    let p = write(dir.path(), "vol.raw", &[0u8; 512]);
    for dims in [
        "0x8x8",
        "8x8x0",
        "2147483648x1x1",
        "2147483648x2147483648x2",
        "65536x65536x65536",
        "4294967295x4294967295x4294967295",
    ] {
        for ty in ["u8", "f32"] {
            let err = assert_error(&p, &["--dims", dims, "--type", ty]);
            assert!(!err.contains("panicked"), "{err}");
        }
    }
    for ch in ["0", "5", "255"] {
        assert_error(&p, &["--dims", "8x8x8", "--channels", ch]);
    }
}

#[test]
fn raw_names_with_bad_dims_are_refused() {
    let dir = tmp();
    for name in [
        "v_0x8x8_uint8.raw",
        "v_2147483648x1x1_uint8.raw",
        "v_65536x65536x65536_float32.raw",
        "v_4294967295x4294967295x4294967295_uint16.raw",
        "v_8x8x8_uint8.raw",
    ] {
        let p = write(dir.path(), name, &[1u8; 100]);
        assert_error(&p, &[]);
    }
}

#[test]
fn nrrd_headers_with_bad_sizes_are_refused() {
    let dir = tmp();
    for (i, sizes) in BAD_SIZES.iter().enumerate() {
        for ty in ["uchar", "float", "double"] {
            let mut b = nrrd_header(sizes, ty, "raw").into_bytes();
            b.extend_from_slice(&[0u8; 4096]);
            let p = write(dir.path(), format!("bad{i}_{ty}.nrrd"), &b);
            assert_error(&p, &[]);
            let mut g = nrrd_header(sizes, ty, "gzip").into_bytes();
            g.extend_from_slice(&gzip_zeros(1 << 16));
            let p = write(dir.path(), format!("bad{i}_{ty}_gz.nrrd"), &g);
            assert_error(&p, &[]);
        }
    }
}

#[test]
fn metaimage_headers_with_bad_sizes_are_refused() {
    let dir = tmp();
    for (i, sizes) in BAD_SIZES.iter().enumerate() {
        for ty in ["MET_UCHAR", "MET_FLOAT"] {
            let mut b = mha_header(sizes, ty).into_bytes();
            b.extend_from_slice(&[0u8; 4096]);
            let p = write(dir.path(), format!("bad{i}_{ty}.mha"), &b);
            assert_error(&p, &[]);
        }
    }
    // Compressed, with a CompressedDataSize far past the end.
    let mut b = "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_UCHAR\nCompressedData = True\nCompressedDataSize = 18446744073709551615\nElementDataFile = LOCAL\n".as_bytes().to_vec();
    b.extend_from_slice(&[0x78, 0x9c, 0, 0]);
    let p = write(dir.path(), "huge_compressed.mha", &b);
    assert_error(&p, &[]);
}

#[test]
fn nifti_headers_with_bad_dims_are_refused() {
    let dir = tmp();
    // A minimal NIfTI-1 single file: 348-byte header, 4 bytes of extension
    // flags, data at 352.
    let header = |dims: [i16; 3], datatype: i16, bitpix: i16| {
        let mut h = vec![0u8; 352];
        h[0..4].copy_from_slice(&348i32.to_le_bytes());
        h[40..42].copy_from_slice(&3i16.to_le_bytes());
        for (k, d) in dims.iter().enumerate() {
            h[42 + 2 * k..44 + 2 * k].copy_from_slice(&d.to_le_bytes());
        }
        for k in 3..7 {
            h[42 + 2 * k..44 + 2 * k].copy_from_slice(&1i16.to_le_bytes());
        }
        h[70..72].copy_from_slice(&datatype.to_le_bytes());
        h[72..74].copy_from_slice(&bitpix.to_le_bytes());
        for k in 0..8 {
            h[76 + 4 * k..80 + 4 * k].copy_from_slice(&1f32.to_le_bytes());
        }
        h[108..112].copy_from_slice(&352f32.to_le_bytes());
        h[112..116].copy_from_slice(&1f32.to_le_bytes());
        h[344..348].copy_from_slice(b"n+1\0");
        h
    };
    let mut good = header([4, 4, 4], 2, 8);
    good.extend_from_slice(&[9u8; 64]);
    let p = write(dir.path(), "good.nii", &good);
    assert!(assert_loads(&p, &[]).contains("4x4x4"));
    for (i, dims) in [
        [0, 4, 4],
        [-1, 4, 4],
        [32767, 32767, 32767],
        [i16::MIN, 1, 1],
    ]
    .into_iter()
    .enumerate()
    {
        let mut b = header(dims, 64, 64);
        b.extend_from_slice(&[0u8; 64]);
        let p = write(dir.path(), format!("bad{i}.nii"), &b);
        assert_error(&p, &[]);
    }
}

/// `n` zero bytes, gzipped, without holding them all in memory.
fn gzip_zeros(n: usize) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    let chunk = vec![0u8; 1 << 20];
    let mut left = n;
    while left > 0 {
        let k = left.min(chunk.len());
        e.write_all(&chunk[..k]).expect("gzip");
        left -= k;
    }
    e.finish().expect("gzip")
}

#[test]
fn nrrd_gzip_bomb_is_refused() {
    let dir = tmp();
    let mut b = nrrd_header("10 10 10", "uchar", "gzip").into_bytes();
    let z = gzip_zeros(100 << 20);
    assert!(z.len() < 1 << 20, "bomb of {} bytes", z.len());
    b.extend_from_slice(&z);
    let p = write(dir.path(), "bomb.nrrd", &b);
    let err = assert_error(&p, &[]);
    assert!(err.contains("1000"), "{err}");
    // The same claim with a memory cap of 1 MiB: refused the same way.
    assert_error(&p, &["--max-memory", "1M"]);
}

#[test]
fn ktx2_level_index_past_the_end_is_refused() {
    let dir = tmp();
    let good = encoded(&ramp(8, 8, 8), dir.path(), "good.ktx2");
    assert!(assert_loads(&dir.path().join("good.ktx2"), &[]).contains("8x8x8"));
    let len = good.len() as u64;
    for (i, (offset, length)) in [
        (len, 512u64),
        (len + 1000, 512),
        (u64::MAX - 10, 512),
        (80, u64::MAX),
        (u64::MAX, u64::MAX),
    ]
    .into_iter()
    .enumerate()
    {
        let mut b = good.clone();
        b[80..88].copy_from_slice(&offset.to_le_bytes());
        b[88..96].copy_from_slice(&length.to_le_bytes());
        let p = write(dir.path(), format!("past{i}.ktx2"), &b);
        assert_error(&p, &[]);
    }
    // A level count far beyond the file.
    let mut b = good.clone();
    b[40..44].copy_from_slice(&u32::MAX.to_le_bytes());
    let p = write(dir.path(), "levels.ktx2", &b);
    assert_error(&p, &[]);
    // Dimensions of 2^31 and 65536³ in an otherwise good file.
    for (i, (w, h, d)) in [(1u32 << 31, 1u32, 1u32), (65536, 65536, 65536), (0, 8, 8)]
        .into_iter()
        .enumerate()
    {
        let mut b = good.clone();
        b[20..24].copy_from_slice(&w.to_le_bytes());
        b[24..28].copy_from_slice(&h.to_le_bytes());
        b[28..32].copy_from_slice(&d.to_le_bytes());
        let p = write(dir.path(), format!("dims{i}.ktx2"), &b);
        assert_error(&p, &[]);
    }
}

#[test]
fn dds_with_255_mips_is_handled() {
    let dir = tmp();
    let good = encoded(&ramp(8, 8, 8), dir.path(), "good.dds");
    let mut b = good.clone();
    let flags = u32::from_le_bytes(b[8..12].try_into().expect("4 bytes")) | 0x20000;
    b[8..12].copy_from_slice(&flags.to_le_bytes());
    b[28..32].copy_from_slice(&255u32.to_le_bytes());
    let p = write(dir.path(), "mips255.dds", &b);
    // 8x8x8 has 4 levels at most; the file holds one, so it is short.
    let err = assert_error(&p, &[]);
    assert!(err.contains("mip") || err.contains("header says"), "{err}");
    // A 1x1x1 texture claiming 255 levels loads with a warning.
    let one = encoded(&ramp(1, 1, 1), dir.path(), "one.dds");
    let mut b = one;
    b[28..32].copy_from_slice(&255u32.to_le_bytes());
    let p = write(dir.path(), "one_mips255.dds", &b);
    let (c, out, _) = assert_handled(&p, &[]);
    assert_eq!(c, 0);
    assert!(out.contains("255"), "{out}");
}

/// A DX10 DDS header: 4x4x4 3D texture of DXGI format `format`.
fn dx10(format: u32, data: usize) -> Vec<u8> {
    let mut b = Vec::new();
    let mut put = |v: u32| b.extend_from_slice(&v.to_le_bytes());
    put(u32::from_le_bytes(*b"DDS "));
    put(124);
    put(0x1 | 0x2 | 0x4 | 0x1000 | 0x800000);
    put(4); // height
    put(4); // width
    put(0);
    put(4); // depth
    put(1);
    for _ in 0..11 {
        put(0);
    }
    put(32);
    put(0x4);
    put(u32::from_le_bytes(*b"DX10"));
    for _ in 0..5 {
        put(0);
    }
    put(0x1000);
    put(0x200000);
    put(0);
    put(0);
    put(0);
    put(format);
    put(4); // TEXTURE3D
    put(0);
    put(1);
    put(0);
    b.extend(std::iter::repeat_n(0u8, data));
    b
}

#[test]
fn dds_dx10_unknown_format_is_refused() {
    let dir = tmp();
    let p = write(dir.path(), "r8.dds", &dx10(61, 64));
    assert!(assert_loads(&p, &[]).contains("4x4x4"));
    for (i, f) in [0u32, 9999, 190, u32::MAX].into_iter().enumerate() {
        let p = write(dir.path(), format!("unknown{i}.dds"), &dx10(f, 64));
        let err = assert_error(&p, &[]);
        assert!(err.contains(&f.to_string()), "{err}");
    }
}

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
    formats::save(
        &ramp(8, 8, 3),
        &stack.join("s.png"),
        &SaveOptions::default(),
    )
    .expect("save");
    let odd = dir.path().join("odd");
    formats::save(&ramp(4, 4, 1), &odd.join("o.png"), &SaveOptions::default()).expect("save");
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
