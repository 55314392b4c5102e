use super::*;
use std::io::Write;
use std::path::PathBuf;

/// Says whether an error is the one a hostile case expects.
type Check = fn(&FormatError) -> bool;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data")).join(name)
}

/// The fixtures' pattern i + 10j + 100k, plus `offset`, plus the channel.
fn check_pattern(v: &Volume, offset: f32) {
    assert_eq!(v.dims(), Dims::new(5, 4, 3));
    for k in 0..3 {
        for j in 0..4 {
            for i in 0..5 {
                for c in 0..v.channels {
                    let want = (i + 10 * j + 100 * k) as f32 + offset + c as f32;
                    let got = v.data().get(v.index(i, j, k, c), false);
                    assert_eq!(got, want, "voxel ({i},{j},{k}) channel {c}");
                }
            }
        }
    }
}

fn load(p: &Path) -> Result<Volume> {
    MetaImageLoader.load(p, &LoadOptions::default())
}

fn write(dir: &Path, name: &str, header: &str, data: &[u8]) -> PathBuf {
    let p = dir.join(name);
    let mut b = header.as_bytes().to_vec();
    b.extend_from_slice(data);
    std::fs::write(&p, b).unwrap();
    p
}

#[test]
fn simpleitk_mha_int16() {
    let v = load(&fixture("mha_i16.mha")).unwrap();
    assert_eq!(v.sample_type(), SampleType::I16);
    assert!(!v.normalized);
    assert_eq!(v.grid.spacing, [0.5, 1.5, 2.5]);
    assert_eq!(v.grid.origin, [-1.0, 2.0, -3.0]);
    assert_eq!(v.format, "mha");
    check_pattern(&v, -100.0);
}

#[test]
fn simpleitk_mha_zlib_uint16() {
    let v = load(&fixture("mha_u16_zlib.mha")).unwrap();
    assert_eq!(v.sample_type(), SampleType::U16);
    check_pattern(&v, 1000.0);
}

#[test]
fn simpleitk_mhd_with_raw_file() {
    let v = load(&fixture("mhd_f32.mhd")).unwrap();
    assert_eq!(v.sample_type(), SampleType::F32);
    assert_eq!(v.format, "mhd");
    assert_eq!(v.grid.spacing, [0.5, 1.5, 2.5]);
    check_pattern(&v, 0.5);
}

#[test]
fn simpleitk_vector_image_is_channels() {
    let v = load(&fixture("mha_rgb_u8.mha")).unwrap();
    assert_eq!(v.channels, 3);
    assert!(v.normalized);
    check_pattern(&v, 0.0);
}

#[test]
fn the_registry_sniffs_metaimage() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("renamed.bin");
    std::fs::copy(fixture("mha_i16.mha"), &p).unwrap();
    let v = crate::formats::load(&p, &LoadOptions::default()).unwrap();
    assert_eq!(v.format, "mha");
    assert!(looks_like_metaimage(b"  \r\nNDims = 3"));
    assert!(looks_like_metaimage(b"objecttype = Image"));
    assert!(!looks_like_metaimage(b"NRRD0004"));
}

fn test_volume(ty: SampleType, channels: u8) -> Volume {
    let dims = Dims::new(4, 3, 5);
    let n = dims.sample_count(channels).unwrap();
    let f: Vec<f32> = (0..n).map(|i| (i as f32 * 11.0) % 180.0 - 40.0).collect();
    let s = match ty {
        SampleType::U8 => Samples::U8(f.iter().map(|&x| (x + 40.0) as u8).collect()),
        SampleType::I8 => Samples::I8(f.iter().map(|&x| (x * 0.5) as i8).collect()),
        SampleType::U16 => Samples::U16(f.iter().map(|&x| (x * 300.0 + 15000.0) as u16).collect()),
        SampleType::I16 => Samples::I16(f.iter().map(|&x| (x * 100.0) as i16).collect()),
        SampleType::F16 => Samples::F16(f.iter().map(|&x| half::f16::from_f32(x / 8.0)).collect()),
        SampleType::F32 => Samples::F32(f.iter().map(|&x| x / 3.0).collect()),
    };
    let mut v = Volume::new(dims, channels, s).unwrap();
    v.grid.spacing = [0.3, 2.0, 1.25];
    v.grid.origin = [5.5, -7.0, 100.0];
    v
}

#[test]
fn writer_round_trips_compressed_and_not() {
    let dir = tempfile::tempdir().unwrap();
    for compress in [false, true] {
        for ty in [
            SampleType::U8,
            SampleType::I8,
            SampleType::U16,
            SampleType::I16,
            SampleType::F16,
            SampleType::F32,
        ] {
            for c in [1, 2, 4] {
                let v = test_volume(ty, c);
                let p = dir.path().join("rt.mha");
                std::fs::write(&p, encode(&v, compress).unwrap()).unwrap();
                let back = load(&p).unwrap();
                assert_eq!(back.dims(), v.dims());
                assert_eq!(back.channels, c);
                let want = if ty == SampleType::F16 {
                    v.data().convert(SampleType::F32, false)
                } else {
                    v.data().clone()
                };
                assert_eq!(back.data(), &want, "{ty} x{c} compress={compress}");
                assert_eq!(back.grid.spacing, v.grid.spacing);
                assert_eq!(back.grid.origin, v.grid.origin);
            }
        }
    }
    let v = Volume::new(Dims::new(16, 16, 16), 1, Samples::U16(vec![7; 4096].into())).unwrap();
    let z = encode(&v, true).unwrap();
    assert!(z.len() < encode(&v, false).unwrap().len());
    assert!(String::from_utf8_lossy(&z).contains("CompressedDataSize = "));
}

const HDR: &str = "ObjectType = Image\nNDims = 3\nBinaryData = True\n";

#[test]
fn hostile_headers_get_specific_errors() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&str, Check)] = &[
        ("ObjectType = Image\nNDims = 3\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("no DimSize"))
        }),
        ("NDims = 3\nDimSize = 2 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("NDims is 3"))
        }),
        ("NDims = 3\nDimSize = 2 0 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("size 0"))
        }),
        ("NDims = 3\nDimSize = 2 2 2\nElementType = MET_COMPLEX\nElementDataFile = LOCAL\n", |e| {
            matches!(e, FormatError::Unsupported(m) if m.contains("MET_COMPLEX"))
        }),
        ("NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = LIST\n", |e| {
            matches!(e, FormatError::Unsupported(m) if m.contains("LIST"))
        }),
        ("NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = s%03d.raw 1 2 1\n", |e| {
            matches!(e, FormatError::Unsupported(m) if m.contains("pattern"))
        }),
        ("NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("ElementDataFile line missing"))
        }),
        ("NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementNumberOfChannels = 7\nElementDataFile = LOCAL\n", |e| {
            matches!(e, FormatError::Unsupported(m) if m.contains("1 to 4 channels"))
        }),
        ("ObjectType = Tube\nNDims = 3\nElementDataFile = LOCAL\n", |e| {
            matches!(e, FormatError::Unsupported(m) if m.contains("Tube"))
        }),
        ("NDims = 3\nDimSize = 4294967295 4294967295 4294967295\nElementType = MET_DOUBLE\nElementDataFile = LOCAL\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("overflows"))
        }),
        ("NDims = 3\nDimSize = 8 8 8\nElementType = MET_SHORT\nElementDataFile = LOCAL\n", |e| {
            matches!(e, FormatError::Truncated { expected: 1024, actual: 4, .. })
        }),
        ("NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nCompressedData = True\nCompressedDataSize = 999\nElementDataFile = LOCAL\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("Zlib"))
        }),
        ("NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nthis line has no equals sign\nElementDataFile = LOCAL\n", |e| {
            matches!(e, FormatError::Invalid(m) if m.contains("Key = Value"))
        }),
    ];
    for (i, (h, ok)) in cases.iter().enumerate() {
        let p = write(dir.path(), &format!("bad{i}.mha"), h, &[1, 2, 3, 4]);
        let e = load(&p).unwrap_err();
        assert!(ok(&e), "case {i}: {e}");
    }
    let p = write(dir.path(), "eof.mha", "NDims = 3\nDimSize = 2 2 2\n", &[]);
    let e = load(&p).unwrap_err();
    assert!(
        matches!(&e, FormatError::Invalid(m) if m.contains("no ElementDataFile")),
        "{e}"
    );
}

#[test]
fn zlib_bomb_is_stopped_at_the_header_size() {
    let mut e = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
    let chunk = vec![0u8; 1 << 20];
    for _ in 0..100 {
        e.write_all(&chunk).unwrap();
    }
    let bomb = e.finish().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "bomb.mha",
        "NDims = 3\nDimSize = 10 10 10\nElementType = MET_UCHAR\nCompressedData = True\nElementDataFile = LOCAL\n",
        &bomb,
    );
    let err = load(&p).unwrap_err();
    assert!(
        matches!(&err, FormatError::Invalid(m) if m.contains("more than the 1000 bytes")),
        "{err}"
    );
}

#[test]
fn byte_order_ascii_header_size_and_frames() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "be.mha",
        &format!("{HDR}DimSize = 2 1 1\nElementByteOrderMSB = True\nElementType = MET_USHORT\nElementSize = 3 4 5\nPosition = 1 2 3\nElementDataFile = LOCAL\n"),
        &[1, 2, 0, 9],
    );
    let v = load(&p).unwrap();
    assert_eq!(v.data(), &Samples::U16(vec![0x0102, 9].into()));
    assert_eq!(v.grid.spacing, [3.0, 4.0, 5.0]);
    assert_eq!(v.grid.origin, [1.0, 2.0, 3.0]);
    let p = write(
        dir.path(),
        "a.mha",
        "NDims = 2\nDimSize = 3 1\nBinaryData = False\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n",
        b"1.5 -2\n 1e3\n",
    );
    let v = load(&p).unwrap();
    assert_eq!(v.dims(), Dims::new(3, 1, 1));
    assert_eq!(v.data(), &Samples::F32(vec![1.5, -2.0, 1000.0].into()));
    // A separate data file with a 5-byte preamble, and HeaderSize -1.
    std::fs::write(dir.path().join("d.raw"), [7, 7, 7, 7, 7, 10, 20]).unwrap();
    for hs in ["5", "-1"] {
        let p = write(
            dir.path(),
            "d.mhd",
            &format!("NDims = 1\nDimSize = 2\nHeaderSize = {hs}\nElementType = MET_CHAR\nElementDataFile = d.raw\n"),
            &[],
        );
        assert_eq!(load(&p).unwrap().data(), &Samples::I8(vec![10, 20].into()));
    }
    // 4D: volume 2 of 3.
    let data: Vec<u8> = (0..12).collect();
    let p = write(
        dir.path(),
        "t.mha",
        "NDims = 4\nDimSize = 2 2 1 3\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n",
        &data,
    );
    let opts = LoadOptions {
        frame: 2,
        ..Default::default()
    };
    let v = MetaImageLoader.load(&p, &opts).unwrap();
    assert_eq!(v.data(), &Samples::U8(vec![8, 9, 10, 11].into()));
    assert!(v.warnings[0].contains("showing volume 2"));
    let opts = LoadOptions {
        frame: 3,
        ..Default::default()
    };
    assert!(MetaImageLoader.load(&p, &opts).is_err());
    // 32-bit integers become f32 with a warning.
    let p = write(
        dir.path(),
        "i.mha",
        "NDims = 1\nDimSize = 1\nElementType = MET_INT\nElementDataFile = LOCAL\n",
        &(-123456i32).to_le_bytes(),
    );
    let v = load(&p).unwrap();
    assert_eq!(v.data(), &Samples::F32(vec![-123456.0].into()));
    assert!(v.warnings.iter().any(|w| w.contains("int32")));
}

#[test]
fn the_zlib_stream_is_trusted_over_a_wrong_compressed_data_size() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<u8> = (0..=255u8).cycle().take(4096).collect();
    let mut e = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
    e.write_all(&data).unwrap();
    let z = e.finish().unwrap();
    for size in [z.len() / 2, z.len() + 100] {
        let h = format!(
            "NDims = 3\nDimSize = 16 16 16\nElementType = MET_UCHAR\nCompressedData = True\nCompressedDataSize = {size}\nElementDataFile = LOCAL\n"
        );
        let p = write(dir.path(), "z.mha", &h, &z);
        let v = load(&p).unwrap();
        assert_eq!(v.data(), &Samples::U8(data.clone().into()));
        assert!(
            v.warnings.iter().any(|w| w.contains("CompressedDataSize")),
            "{:?}",
            v.warnings
        );
    }
    // A stream that really is short is still an error.
    let h = "NDims = 3\nDimSize = 16 16 16\nElementType = MET_UCHAR\nCompressedData = True\nElementDataFile = LOCAL\n";
    let p = write(dir.path(), "short.mha", h, &z[..z.len() / 2]);
    assert!(load(&p).is_err());
}

#[test]
fn transform_matrix_and_orientation_place_the_volume_in_lps() {
    let dir = tempfile::tempdir().unwrap();
    // Axis i runs toward -y (anterior in LPS), j toward +x (left).
    let h = "NDims = 3\nDimSize = 2 3 4\nElementType = MET_UCHAR\nTransformMatrix = 0 -1 0 1 0 0 0 0 1\n\
Offset = 10 20 30\nElementSpacing = 0.5 2 3\nAnatomicalOrientation = PRI\nElementDataFile = LOCAL\n";
    let p = write(dir.path(), "t.mha", h, &[7u8; 24]);
    let v = load(&p).unwrap();
    assert_eq!(v.grid.frame, crate::volume::Frame::Lps);
    assert_eq!(v.grid.world_from_voxel([1.0, 1.0, 1.0]), [12.0, 19.5, 33.0]);
    assert_eq!(v.grid.axis_codes(), Some(['A', 'L', 'S']));
    // The writer keeps both, and reads back the same affine.
    let b = encode(&v, false).unwrap();
    let p2 = write(dir.path(), "back.mha", "", &b);
    let back = load(&p2).unwrap();
    assert_eq!(back.grid.frame, crate::volume::Frame::Lps);
    assert_eq!(
        back.grid.world_from_voxel_matrix(),
        v.grid.world_from_voxel_matrix()
    );
}

/// From `map_min` on, uncompressed binary data whose bytes are the samples
/// views the map (detached, with a HeaderSize skip and frames), reads as
/// the read file does and is not held against the cap; compressed or
/// big-endian data is read, within the cap.
#[test]
fn large_binary_data_is_mapped_and_read_alike() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<u8> = (0..100u32).map(|i| (i * 37 % 251) as u8).collect();
    std::fs::write(dir.path().join("d.raw"), &data).unwrap();
    let mapped = |frame| LoadOptions {
        map_min: 0,
        max_bytes: 4,
        frame,
        ..Default::default()
    };
    let read = |frame| LoadOptions {
        frame,
        ..Default::default()
    };
    let hdr = |order: &str| {
        format!(
            "NDims = 4\nDimSize = 2 2 2 3\nElementType = MET_USHORT\nBinaryDataByteOrderMSB = {order}\nHeaderSize = 4\nElementDataFile = d.raw\n"
        )
    };
    let p = write(dir.path(), "d.mhd", &hdr("False"), &[]);
    for f in 0..3 {
        let m = MetaImageLoader.load(&p, &mapped(f)).unwrap();
        let r = MetaImageLoader.load(&p, &read(f)).unwrap();
        assert!(m.data().is_mapped() && !r.data().is_mapped(), "frame {f}");
        assert_eq!(m.data(), r.data(), "frame {f}");
        assert_eq!(m.data().as_bytes(), &data[4 + f * 16..4 + f * 16 + 16]);
        assert_eq!(m.bytes_in_memory(), 0);
    }
    let be = write(dir.path(), "be.mhd", &hdr("True"), &[]);
    let e = MetaImageLoader.load(&be, &mapped(0)).unwrap_err();
    assert!(matches!(e, FormatError::TooLarge { .. }), "{e}");
}
