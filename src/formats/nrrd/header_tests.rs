//! NRRD header tests: sizes that overflow, gzip bombs, short data,
//! malformed and oversized headers, byte and line skips, a fourth axis, and
//! wide integers.

use super::tests::{gz, load, write_nrrd, Check};
use super::*;

const HDR: &str = "NRRD0004\ntype: uchar\ndimension: 3\nencoding: raw\n";

#[test]
fn overflowing_sizes_are_refused_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_nrrd(
        dir.path(),
        "big.nrrd",
        &format!("{HDR}sizes: 4294967295 4294967295 4294967295\n\n"),
        &[0; 16],
    );
    let e = load(&p).unwrap_err();
    assert!(
        matches!(&e, FormatError::Invalid(m) if m.contains("overflows")),
        "{e}"
    );
    let p = write_nrrd(
        dir.path(),
        "huge.nrrd",
        &format!("{HDR}sizes: 65536 65536 65536\n\n"),
        &[0; 16],
    );
    assert!(matches!(load(&p), Err(FormatError::TooLarge { .. })));
    let p = write_nrrd(
        dir.path(),
        "wide.nrrd",
        &format!("{HDR}sizes: 4294967296 1 1\n\n"),
        &[0; 16],
    );
    assert!(matches!(load(&p), Err(FormatError::Invalid(_))));
}

#[test]
fn gzip_bomb_stops_at_the_header_size() {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    let chunk = vec![0u8; 1 << 20];
    for _ in 0..100 {
        e.write_all(&chunk).unwrap();
    }
    let bomb = e.finish().unwrap();
    assert!(bomb.len() < 1_000_000, "{}", bomb.len());
    let dir = tempfile::tempdir().unwrap();
    let p = write_nrrd(
        dir.path(),
        "bomb.nrrd",
        "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 10 10 10\nencoding: gzip\n\n",
        &bomb,
    );
    let t = std::time::Instant::now();
    let err = load(&p).unwrap_err();
    assert!(
        matches!(&err, FormatError::Invalid(m) if m.contains("more than the 1000 bytes")),
        "{err}"
    );
    assert!(t.elapsed().as_secs() < 5, "took {:?}", t.elapsed());
}

#[test]
fn short_data_is_truncated() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_nrrd(
        dir.path(),
        "short.nrrd",
        "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 8 8 8\nendian: little\nencoding: raw\n\n",
        &[0; 100],
    );
    let e = load(&p).unwrap_err();
    assert!(
        matches!(
            e,
            FormatError::Truncated {
                expected: 1024,
                actual: 100,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("8x8x8 uint16"), "{e}");
    let p = write_nrrd(
        dir.path(),
        "shortgz.nrrd",
        "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 8 8 8\nencoding: gzip\n\n",
        &gz(&[1; 500]),
    );
    assert!(matches!(load(&p), Err(FormatError::Truncated { .. })));
}

#[test]
fn malformed_headers_say_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&str, Check)] = &[
        ("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 0 4\nencoding: raw\n\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("size 0"))
        }),
        ("NRRD0004\ntype: complex\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n", |e| {
            matches!(e, FormatError::Unsupported(m) if m.contains("complex"))
        }),
        ("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nfoo: bar\n\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("unknown NRRD field 'foo'"))
        }),
        ("NRRD0004\ntype: short\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("endian"))
        }),
        ("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2\nencoding: raw\n\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("2 entries"))
        }),
        ("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\n\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("'encoding'"))
        }),
        ("NRRD0004\ntype: uchar\ntype: uchar\n\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("twice"))
        }),
        ("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: bzip2\n\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("Bzip2"))
        }),
        ("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: LIST\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("LIST"))
        }),
        ("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: s%03d.raw 1 2 0\n\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("never ends"))
        }),
        ("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: s%03d%d.raw 1 2 1\n\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("exactly one"))
        }),
        ("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: s%d.raw 1 3 1\n\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("split evenly"))
        }),
        ("NRRD0009\ntype: uchar\n\n", |e| matches!(e, FormatError::Unsupported(_))),
        ("NRRD0004\ntype: uchar\ndimension: 6\nsizes: 2 2 2 2 2 2\nencoding: raw\n\n", |e| {
            matches!(e, FormatError::Unsupported(m) if m.contains("6 axes"))
        }),
        ("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nspace directions: (1,0,0) (0,1,0) (0,0,1)\nencoding: raw\n\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("needs 'space'"))
        }),
        ("NRRD0004\ntype: uchar\ndimension: 4\nsizes: 9 2 2 2\nkinds: vector domain domain domain\nencoding: raw\n\n", |e| {
            matches!(e, FormatError::Truncated { .. })
        }),
    ];
    for (i, (h, ok)) in cases.iter().enumerate() {
        let p = write_nrrd(dir.path(), &format!("bad{i}.nrrd"), h, &[0; 64]);
        let e = load(&p).unwrap_err();
        assert!(ok(&e), "case {i}: {e}");
    }
}

#[test]
fn header_size_is_capped() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = String::from("NRRD0004\n");
    while h.len() < 2 << 20 {
        h += "# a comment line that goes on and on\n";
    }
    let p = write_nrrd(dir.path(), "long.nrrd", &h, &[]);
    let e = load(&p).unwrap_err();
    assert!(
        matches!(&e, FormatError::Invalid(m) if m.contains("longer than")),
        "{e}"
    );
    let p = write_nrrd(
        dir.path(),
        "line.nrrd",
        &format!("NRRD0004\ncontent: {}\n\n", "x".repeat(100_000)),
        &[],
    );
    let e = load(&p).unwrap_err();
    assert!(
        matches!(&e, FormatError::Invalid(m) if m.contains("longer than")),
        "{e}"
    );
}

#[test]
fn byte_skip_line_skip_and_hex() {
    let dir = tempfile::tempdir().unwrap();
    // byte skip -1: the data is the last 8 bytes.
    let p = write_nrrd(
        dir.path(),
        "tail.nrrd",
        "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nbyte skip: -1\n\n",
        &[9, 9, 9, 0, 1, 2, 3, 4, 5, 6, 7],
    );
    assert_eq!(load(&p).unwrap().data(), &Samples::U8((0..8).collect()));
    // Detached data with a text preamble of two lines and 3 more bytes.
    std::fs::write(
        dir.path().join("d.dat"),
        b"line one\nline two\nXYZ\x01\x00\x02\x00",
    )
    .unwrap();
    let p = write_nrrd(
        dir.path(),
        "d.nhdr",
        "NRRD0004\ntype: ushort\ndimension: 2\nsizes: 2 1\nendian: little\nencoding: raw\ndatafile: d.dat\nline skip: 2\nbyte skip: 3\n",
        &[],
    );
    let v = load(&p).unwrap();
    assert_eq!(v.dims(), Dims::new(2, 1, 1));
    assert_eq!(v.data(), &Samples::U16(vec![1, 2].into()));
    // gzip with byte skip: skipped after decompression.
    let p = write_nrrd(
        dir.path(),
        "skipgz.nrrd",
        "NRRD0004\ntype: uchar\ndimension: 1\nsizes: 3\nencoding: gzip\nbyte skip: 2\n\n",
        &gz(&[100, 101, 7, 8, 9]),
    );
    assert_eq!(load(&p).unwrap().data(), &Samples::U8(vec![7, 8, 9].into()));
    // hex, big endian.
    let p = write_nrrd(
        dir.path(),
        "h.nrrd",
        "NRRD0004\ntype: short\ndimension: 1\nsizes: 2\nendian: big\nencoding: hex\n\n",
        b"ff fe\n00 10\n",
    );
    assert_eq!(load(&p).unwrap().data(), &Samples::I16(vec![-2, 16].into()));
}

#[test]
fn fourth_axis_is_time_and_frames_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<u8> = (0..24).collect();
    let p = write_nrrd(
        dir.path(),
        "t.nrrd",
        "NRRD0004\ntype: uchar\ndimension: 4\nsizes: 2 2 2 3\nkinds: domain domain domain time\nencoding: raw\n\n",
        &data,
    );
    let opts = LoadOptions {
        frame: 1,
        ..Default::default()
    };
    let v = NrrdLoader.load(&p, &opts).unwrap();
    assert_eq!(v.dims(), Dims::new(2, 2, 2));
    assert_eq!(v.channels, 1);
    assert_eq!(v.data(), &Samples::U8((8..16).collect()));
    assert!(v.warnings[0].contains("3 volumes; showing volume 1"));
    let opts = LoadOptions {
        frame: 3,
        ..Default::default()
    };
    let e = NrrdLoader.load(&p, &opts).unwrap_err();
    assert!(
        matches!(&e, FormatError::Invalid(m) if m.contains("out of range")),
        "{e}"
    );
    // Without kinds a small first axis of a 4D file is channels.
    let p = write_nrrd(
        dir.path(),
        "c.nrrd",
        "NRRD0004\ntype: uchar\ndimension: 4\nsizes: 3 2 2 2\nencoding: raw\n\n",
        &data,
    );
    let v = load(&p).unwrap();
    assert_eq!((v.channels, v.dims()), (3, Dims::new(2, 2, 2)));
    assert!(!v.normalized);
}

#[test]
fn wide_integers_load_as_f32_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<u8> = [-5i32, 70000]
        .iter()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    let p = write_nrrd(
        dir.path(),
        "i.nrrd",
        "NRRD0004\ntype: int\ndimension: 1\nsizes: 2\nendian: little\nencoding: raw\nspacings: 0.5\n\n",
        &data,
    );
    let v = load(&p).unwrap();
    assert_eq!(v.data(), &Samples::F32(vec![-5.0, 70000.0].into()));
    assert_eq!(v.grid.spacing, [0.5, 1.0, 1.0]);
    assert!(v.warnings.iter().any(|w| w.contains("int32")));
    assert!(!v.normalized);
}
