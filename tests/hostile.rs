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

mod hostile_common;
use hostile_common::*;
use std::io::Write;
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
