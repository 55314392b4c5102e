//! DDS reader and writer tests: round trips through our writer, files built
//! here by hand (legacy headers, known BC blocks) and hostile headers.

use super::header::{caps, caps2, dim, flags, pf, Dx10, Header, PixelFormat as RawFormat};
use super::*;
use crate::volume::{BcFormat, SampleType, Samples};
use half::f16;

/// Deterministic pseudo-random samples of a type, with NaN and Inf for floats.
pub(crate) fn samples(ty: SampleType, n: usize, seed: u32) -> Samples {
    let mut x = seed.wrapping_mul(2654435761).wrapping_add(12345);
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        x
    };
    match ty {
        SampleType::U8 => Samples::U8((0..n).map(|_| next() as u8).collect()),
        SampleType::I8 => Samples::I8((0..n).map(|_| next() as i8).collect()),
        SampleType::U16 => Samples::U16((0..n).map(|_| next() as u16).collect()),
        SampleType::I16 => Samples::I16((0..n).map(|_| next() as i16).collect()),
        SampleType::F16 => Samples::F16(
            (0..n)
                .map(|i| match i {
                    0 => f16::NAN,
                    1 => f16::INFINITY,
                    _ => f16::from_bits(next() as u16 & 0x7BFF),
                })
                .collect(),
        ),
        SampleType::F32 => Samples::F32(
            (0..n)
                .map(|i| match i {
                    0 => f32::NAN,
                    1 => f32::NEG_INFINITY,
                    _ => (next() as i32) as f32 / 1e5,
                })
                .collect(),
        ),
    }
}

/// A volume with a full mip chain of random data.
pub(crate) fn volume(dims: Dims, ty: SampleType, ch: u8, normalized: bool) -> Volume {
    let levels = (0..dims.full_mip_count())
        .map(|l| samples(ty, dims.mip(l).sample_count(ch).unwrap(), l + 7 * ch as u32))
        .collect();
    let mut v = Volume::with_levels(Grid::unit(dims), ch, levels).unwrap();
    v.normalized = normalized && !ty.is_float();
    v
}

fn load(b: &[u8]) -> Result<Volume> {
    load_bytes(b, &LoadOptions::default())
}

const ALL_TYPES: [SampleType; 6] = [
    SampleType::U8,
    SampleType::I8,
    SampleType::U16,
    SampleType::I16,
    SampleType::F16,
    SampleType::F32,
];

#[test]
fn uncompressed_round_trips_voxel_for_voxel_with_mips() {
    let dims = Dims::new(13, 7, 5);
    for ty in ALL_TYPES {
        for ch in 1..=4u8 {
            for normalized in [true, false] {
                if ty.is_float() && !normalized {
                    continue;
                }
                let v = volume(dims, ty, ch, normalized);
                let bytes = encode(&v, None).unwrap();
                let back = load(&bytes).unwrap();
                let tag = format!("{ty} x{ch} normalized={normalized}");
                assert_eq!(back.dims(), dims, "{tag}");
                assert_eq!(back.levels.len(), 4, "{tag}");
                assert_eq!(back.sample_type(), ty, "{tag}");
                assert_eq!(back.normalized, v.normalized, "{tag}");
                assert!(back.warnings.is_empty(), "{tag}: {:?}", back.warnings);
                let padded = ch == 3 && ty != SampleType::F32;
                for (a, b) in v.levels.iter().zip(&back.levels) {
                    if padded {
                        assert_eq!(back.channels, 4, "{tag}");
                        let want = texel::pad_rgb_to_rgba(a, v.normalized);
                        assert_eq!(want.as_bytes(), b.as_bytes(), "{tag}");
                    } else {
                        assert_eq!(back.channels, ch, "{tag}");
                        assert_eq!(a.as_bytes(), b.as_bytes(), "{tag}");
                    }
                }
            }
        }
    }
}

#[test]
fn srgb_flag_survives_and_maps_to_dxgi() {
    let mut v = volume(Dims::new(5, 4, 3), SampleType::U8, 4, true);
    v.srgb = true;
    assert_eq!(dxgi_for(&v), Some(29));
    let back = load(&encode(&v, None).unwrap()).unwrap();
    assert!(back.srgb);
    assert_eq!(back.levels, v.levels);
    assert_eq!(
        dxgi_for_samples(SampleType::U16, 3, true, false),
        Some((11, true))
    );
    assert_eq!(
        dxgi_for_samples(SampleType::F32, 3, false, false),
        Some((6, false))
    );
    assert_eq!(dxgi_for_bc(BcFormat::Bc7 { srgb: true }), 99);
}

fn smooth(dims: Dims, ch: u8) -> Vec<Samples> {
    (0..dims.full_mip_count())
        .map(|l| {
            let d = dims.mip(l);
            let mut s = Vec::new();
            for k in 0..d.d {
                for j in 0..d.h {
                    for i in 0..d.w {
                        for c in 0..ch as u32 {
                            let x = (i * 6 + j * 4 + k * 2 + c * 20).min(255) as u8;
                            s.push(if c == 3 { 255 } else { x });
                        }
                    }
                }
            }
            Samples::U8(s.into())
        })
        .collect()
}

#[test]
fn bc_writes_load_back_close_and_pass_through_unchanged() {
    let dims = Dims::new(13, 7, 5);
    for (f, ch) in [
        (BcFormat::Bc1 { srgb: false }, 4u8),
        (BcFormat::Bc3 { srgb: false }, 4),
        (BcFormat::Bc4 { signed: false }, 1),
        (BcFormat::Bc5 { signed: false }, 2),
    ] {
        let v = Volume::with_levels(Grid::unit(dims), ch, smooth(dims, ch)).unwrap();
        let bytes = encode(&v, Some(f)).unwrap();
        let back = load(&bytes).unwrap();
        let c = back.compressed.as_ref().expect("blocks kept");
        assert_eq!(c.format, f);
        assert_eq!(c.levels.len(), 4);
        assert_eq!(back.levels.len(), 4);
        for (a, b) in v.levels.iter().zip(&back.levels) {
            let (Samples::U8(a), Samples::U8(b)) = (a, b) else {
                panic!("{} decodes to u8", f.name())
            };
            let e = a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).max().unwrap();
            assert!(e <= 12, "{}: max error {e}", f.name());
        }
        // The kept blocks are written as they are.
        assert_eq!(encode(&back, Some(f)).unwrap(), bytes, "{}", f.name());
    }
}

#[test]
fn bc_writer_refuses_bc7_without_blocks() {
    let v = volume(Dims::new(4, 4, 1), SampleType::U8, 4, true);
    assert!(matches!(
        encode(&v, Some(BcFormat::Bc7 { srgb: false })),
        Err(FormatError::Unsupported(_))
    ));
}

/// A DDS file with the given headers and data.
fn file(h: Header, data: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    h.write(&mut out);
    out.extend_from_slice(data);
    out
}

fn legacy(w: u32, ht: u32, d: u32, mips: u32, pf: RawFormat) -> Header {
    Header {
        flags: flags::CAPS
            | flags::HEIGHT
            | flags::WIDTH
            | flags::PIXELFORMAT
            | flags::PITCH
            | if d > 0 { flags::DEPTH } else { 0 }
            | if mips > 1 { flags::MIPMAPCOUNT } else { 0 },
        height: ht,
        width: w,
        pitch: 0,
        depth: d,
        mip_count: mips,
        pf,
        caps: caps::TEXTURE | caps::COMPLEX,
        caps2: if d > 0 { caps2::VOLUME } else { 0 },
        dx10: None,
    }
}

fn masks(flags: u32, bits: u32, masks: [u32; 4]) -> RawFormat {
    RawFormat {
        flags,
        fourcc: [0; 4],
        bits,
        masks,
    }
}

fn fourcc(c: &[u8; 4]) -> RawFormat {
    RawFormat {
        flags: pf::FOURCC,
        fourcc: *c,
        bits: 0,
        masks: [0; 4],
    }
}

fn dx10(w: u32, ht: u32, d: u32, mips: u32, format: u32, dimension: u32) -> Header {
    let mut h = legacy(w, ht, d, mips, fourcc(b"DX10"));
    h.dx10 = Some(Dx10 {
        format,
        dimension,
        misc: 0,
        array_size: 1,
        misc2: 0,
    });
    h
}

#[test]
fn legacy_a8r8g8b8_volume_is_swizzled_to_rgba() {
    let pf = masks(
        pf::RGB | pf::ALPHAPIXELS,
        32,
        [0xFF0000, 0xFF00, 0xFF, 0xFF000000],
    );
    // Two voxels (2x1x1 per slice, depth 2), bytes B, G, R, A.
    let data = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16];
    let v = load(&file(legacy(2, 1, 2, 1, pf), &data)).unwrap();
    assert_eq!(v.dims(), Dims::new(2, 1, 2));
    assert_eq!(v.channels, 4);
    assert_eq!(
        v.data(),
        &Samples::U8(vec![3, 2, 1, 4, 7, 6, 5, 8, 11, 10, 9, 12, 15, 14, 13, 16].into())
    );
    assert!(v.normalized);
    // A8B8G8R8 is already RGBA.
    let pf = masks(
        pf::RGB | pf::ALPHAPIXELS,
        32,
        [0xFF, 0xFF00, 0xFF0000, 0xFF000000],
    );
    let v = load(&file(legacy(2, 1, 2, 1, pf), &data)).unwrap();
    assert_eq!(v.data(), &Samples::U8(data.to_vec().into()));
}

#[test]
fn legacy_l8_volume_with_mips() {
    let pf = masks(pf::LUMINANCE, 8, [0xFF, 0, 0, 0]);
    // 4x2x2 → 2x1x1 → 1x1x1: 16 + 2 + 1 bytes.
    let data: Vec<u8> = (0..19).collect();
    let v = load(&file(legacy(4, 2, 2, 3, pf), &data)).unwrap();
    assert_eq!((v.channels, v.levels.len()), (1, 3));
    assert_eq!(v.levels[0], Samples::U8((0..16).collect()));
    assert_eq!(v.levels[1], Samples::U8(vec![16, 17].into()));
    assert_eq!(v.levels[2], Samples::U8(vec![18].into()));
    assert_eq!(v.metadata[0].1, "L8");
}

#[test]
fn legacy_a8l8_l16_and_float_fourccs() {
    let f = file(
        legacy(
            2,
            1,
            0,
            1,
            masks(pf::LUMINANCE | pf::ALPHAPIXELS, 16, [0xFF, 0, 0, 0xFF00]),
        ),
        &[10, 20, 30, 40],
    );
    let v = load(&f).unwrap();
    assert_eq!(
        (v.channels, v.data()),
        (2, &Samples::U8(vec![10, 20, 30, 40].into()))
    );
    assert_eq!(v.dims(), Dims::new(2, 1, 1));

    let f = file(
        legacy(2, 1, 0, 1, masks(pf::LUMINANCE, 16, [0xFFFF, 0, 0, 0])),
        &[1, 2, 3, 4],
    );
    assert_eq!(
        load(&f).unwrap().data(),
        &Samples::U16(vec![0x0201, 0x0403].into())
    );

    let mut rgba16f = Vec::new();
    for x in [0.5f32, -1.0, 2.0, 1.0] {
        rgba16f.extend_from_slice(&f16::from_f32(x).to_le_bytes());
    }
    let v = load(&file(
        legacy(1, 1, 1, 1, fourcc(&113u32.to_le_bytes())),
        &rgba16f,
    ))
    .unwrap();
    assert_eq!(v.channels, 4);
    assert_eq!(v.data().to_f32(false), vec![0.5, -1.0, 2.0, 1.0]);

    let v = load(&file(
        legacy(1, 1, 1, 1, fourcc(&114u32.to_le_bytes())),
        &f32::NAN.to_le_bytes(),
    ))
    .unwrap();
    assert!(v.data().get(0, false).is_nan());
    assert!(!v.normalized);
}

fn dxt1_block() -> [u8; 8] {
    // Red and blue endpoints, 4-colour mode, index = x in every row.
    let mut b = [0u8; 8];
    b[..2].copy_from_slice(&0xF800u16.to_le_bytes());
    b[2..4].copy_from_slice(&0x001Fu16.to_le_bytes());
    b[4..].copy_from_slice(&[0xE4; 4]);
    b
}

#[test]
fn legacy_dxt1_2d_loads_cropped_with_blocks_kept() {
    // 5x3 needs 2x1 blocks.
    let mut data = dxt1_block().to_vec();
    data.extend_from_slice(&dxt1_block());
    let v = load(&file(legacy(5, 3, 0, 1, fourcc(b"DXT1")), &data)).unwrap();
    assert_eq!(v.dims(), Dims::new(5, 3, 1));
    assert_eq!(v.channels, 4);
    let c = v.compressed.as_ref().unwrap();
    assert_eq!(c.format, BcFormat::Bc1 { srgb: false });
    assert_eq!(c.levels, vec![data]);
    let want = [
        [255, 0, 0, 255],
        [0, 0, 255, 255],
        [170, 0, 85, 255],
        [85, 0, 170, 255],
    ];
    let Samples::U8(s) = v.data() else { panic!() };
    for j in 0..3 {
        for i in 0..5 {
            assert_eq!(&s[(j * 5 + i) * 4..][..4], &want[i % 4], "texel {i},{j}");
        }
    }
}

#[test]
fn dx10_bc7_and_bc6h_volumes_from_known_blocks() {
    // BC7 mode 6, all endpoints R=100 G=50 B=25 A=127 (7 bits) with p-bits
    // 1: every texel is (201, 101, 51, 255).
    let mut bits: u128 = 1 << 6;
    let mut at = 7;
    for c in [100u128, 50, 25, 127] {
        bits |= c << at;
        bits |= c << (at + 7);
        at += 14;
    }
    bits |= 0b11 << at;
    let blk = bits.to_le_bytes();
    let data: Vec<u8> = blk.repeat(2);
    let v = load(&file(dx10(3, 4, 2, 1, 99, dim::TEXTURE3D), &data)).unwrap();
    assert_eq!(v.dims(), Dims::new(3, 4, 2));
    assert!(v.srgb);
    assert_eq!(
        v.compressed.as_ref().unwrap().format,
        BcFormat::Bc7 { srgb: true }
    );
    let Samples::U8(s) = v.data() else { panic!() };
    assert_eq!(s.len(), 3 * 4 * 2 * 4);
    for p in s.chunks(4) {
        assert_eq!(p, [201, 101, 51, 255]);
    }

    // BC6H mode 11 (00011), endpoint 0 = (1023, 0, 0): R is the largest half.
    let bits: u128 = 0b00011 | (1023 << 5);
    let v = load(&file(
        dx10(4, 4, 1, 1, 95, dim::TEXTURE3D),
        &bits.to_le_bytes(),
    ))
    .unwrap();
    assert_eq!((v.channels, v.sample_type()), (3, SampleType::F16));
    assert!(!v.normalized);
    for p in v.data().to_f32(false).chunks(3) {
        assert_eq!(p, [65504.0, 0.0, 0.0]);
    }
}

#[test]
fn dx10_2d_and_texture_array_as_slices() {
    let v = load(&file(dx10(2, 2, 0, 1, 61, dim::TEXTURE2D), &[1, 2, 3, 4])).unwrap();
    assert_eq!(v.dims(), Dims::new(2, 2, 1));
    let mut h = dx10(2, 1, 0, 2, 61, dim::TEXTURE2D);
    h.dx10.as_mut().unwrap().array_size = 3;
    // Each layer: 2 bytes of level 0, 1 byte of level 1.
    let v = load(&file(h, &[1, 2, 9, 3, 4, 9, 5, 6, 9])).unwrap();
    assert_eq!(v.dims(), Dims::new(2, 1, 3));
    assert_eq!(v.data(), &Samples::U8(vec![1, 2, 3, 4, 5, 6].into()));
    assert_eq!(v.levels.len(), 1);
    assert_eq!(v.warnings.len(), 1);
}

#[test]
fn mip_count_255_is_clamped_and_checked() {
    let pf = masks(pf::LUMINANCE, 8, [0xFF, 0, 0, 0]);
    // 4x4x4 has 3 levels: 64 + 8 + 1 bytes. With only level 0 present the
    // header's promise is not kept.
    let e = load(&file(legacy(4, 4, 4, 255, pf), &[0; 64])).unwrap_err();
    assert!(
        matches!(
            e,
            FormatError::Truncated {
                expected: 73,
                actual: 64,
                ..
            }
        ),
        "{e}"
    );
    let v = load(&file(legacy(4, 4, 4, 255, pf), &[0; 73])).unwrap();
    assert_eq!(v.levels.len(), 3);
    assert!(v.warnings[0].contains("255"), "{:?}", v.warnings);
}

#[test]
fn hostile_headers_give_the_right_errors() {
    let e = load(&file(dx10(4, 4, 1, 1, 9999, dim::TEXTURE3D), &[0; 64])).unwrap_err();
    assert!(
        matches!(&e, FormatError::Unsupported(s) if s.contains("9999")),
        "{e}"
    );

    // Depth 0 means one slice (Magnum's zero-fields fixtures), with a warning.
    let v = load(&file(dx10(4, 4, 0, 1, 61, dim::TEXTURE3D), &[0; 16])).unwrap();
    assert_eq!(v.dims(), Dims::new(4, 4, 1));
    assert!(
        v.warnings.iter().any(|w| w.contains("depth 0")),
        "{:?}",
        v.warnings
    );
    let mut h = legacy(4, 4, 0, 1, masks(pf::LUMINANCE, 8, [0xFF, 0, 0, 0]));
    h.caps2 = caps2::VOLUME;
    assert_eq!(load(&file(h, &[0; 16])).unwrap().dims(), Dims::new(4, 4, 1));

    let e = load(&file(dx10(1 << 31, 1, 1, 1, 61, dim::TEXTURE3D), &[0; 64])).unwrap_err();
    assert!(
        matches!(
            e,
            FormatError::Truncated {
                expected: 2147483648,
                actual: 64,
                ..
            }
        ),
        "{e}"
    );
    let e = load(&file(
        dx10(1 << 31, 1 << 31, 1 << 31, 1, 2, dim::TEXTURE3D),
        &[],
    ))
    .unwrap_err();
    assert!(matches!(e, FormatError::Invalid(_)), "{e}");

    let e = load(&file(dx10(0, 4, 1, 1, 61, dim::TEXTURE3D), &[])).unwrap_err();
    assert!(matches!(e, FormatError::Invalid(_)), "{e}");

    let e = load(&file(dx10(4, 4, 2, 1, 28, dim::TEXTURE3D), &[0; 100])).unwrap_err();
    assert!(
        matches!(
            e,
            FormatError::Truncated {
                expected: 128,
                actual: 100,
                ..
            }
        ),
        "{e}"
    );

    let e = load(&file(dx10(4, 4, 2, 1, 28, dim::TEXTURE3D), &[])[..140]).unwrap_err();
    assert!(
        matches!(e, FormatError::Truncated { expected: 148, .. }),
        "{e}"
    );
    let e = load(b"DDS \x7c\x00\x00\x00").unwrap_err();
    assert!(
        matches!(e, FormatError::Truncated { expected: 128, .. }),
        "{e}"
    );

    let mut h = dx10(4, 4, 1, 1, 61, 7);
    assert!(matches!(
        load(&file(h, &[0; 16])),
        Err(FormatError::Invalid(_))
    ));
    // Array size 0 (as Pillow writes it) is one texture.
    h = dx10(4, 4, 1, 1, 61, dim::TEXTURE3D);
    h.dx10.as_mut().unwrap().array_size = 0;
    assert_eq!(load(&file(h, &[7; 16])).unwrap().dims(), Dims::new(4, 4, 1));

    // A header that claims more than the memory cap, with the data there.
    let opts = LoadOptions {
        max_bytes: 100,
        ..Default::default()
    };
    let e = load_bytes(
        &file(dx10(8, 8, 8, 1, 61, dim::TEXTURE3D), &[0; 512]),
        &opts,
    )
    .unwrap_err();
    assert!(matches!(e, FormatError::TooLarge { .. }), "{e}");
}

#[test]
fn registry_sniffs_dds_despite_the_extension() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("volume.raw");
    let v = volume(Dims::new(3, 2, 2), SampleType::U16, 1, true);
    std::fs::write(&p, encode(&v, None).unwrap()).unwrap();
    let back = crate::formats::load(&p, &LoadOptions::default()).unwrap();
    assert_eq!(back.format, "dds");
    assert_eq!(back.levels, v.levels);
    assert!(DdsLoader.claims_name(Path::new("a.DDS")));
}

#[test]
fn texture3d_array_gives_the_asked_frame() {
    let mut h = dx10(2, 1, 2, 1, 61, dim::TEXTURE3D);
    h.dx10.as_mut().unwrap().array_size = 2;
    let f = file(h, &[1, 2, 3, 4, 5, 6, 7, 8]);
    let opts = LoadOptions {
        frame: 1,
        ..Default::default()
    };
    let v = load_bytes(&f, &opts).unwrap();
    assert_eq!(v.data(), &Samples::U8(vec![5, 6, 7, 8].into()));
    let opts = LoadOptions {
        frame: 2,
        ..Default::default()
    };
    assert!(matches!(
        load_bytes(&f, &opts),
        Err(FormatError::Invalid(_))
    ));
}
