//! KTX2 reader and writer tests: round trips through our writer (plain,
//! zstd, zlib), block pass-through, and hostile files made by editing ours.

use super::write::encode_with;
use super::*;
use crate::formats::dds::tests::{samples, volume};
use crate::volume::{BcFormat, SampleType};

pub(super) fn load(b: &[u8]) -> Result<Volume> {
    load_bytes(b, &LoadOptions::default())
}

pub(super) fn set_u32(b: &mut [u8], off: usize, v: u32) {
    b[off..off + 4].copy_from_slice(&v.to_le_bytes());
}
pub(super) fn set_u64(b: &mut [u8], off: usize, v: u64) {
    b[off..off + 8].copy_from_slice(&v.to_le_bytes());
}
pub(super) fn get_u64(b: &[u8], off: usize) -> u64 {
    u64::from_le_bytes(b[off..off + 8].try_into().unwrap())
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
    for codec in [None, Some(Codec::Zstd), Some(Codec::Zlib)] {
        for ty in ALL_TYPES {
            for ch in 1..=4u8 {
                for normalized in [true, false] {
                    if ty.is_float() && !normalized {
                        continue;
                    }
                    let v = volume(dims, ty, ch, normalized);
                    let bytes = encode_with(&v, codec).unwrap();
                    let tag = format!("{ty} x{ch} normalized={normalized} {codec:?}");
                    let back = load(&bytes).unwrap_or_else(|e| panic!("{tag}: {e}"));
                    assert_eq!(back.dims(), dims, "{tag}");
                    assert_eq!(back.channels, ch, "{tag}");
                    assert_eq!(back.sample_type(), ty, "{tag}");
                    assert_eq!(back.normalized, v.normalized, "{tag}");
                    assert_eq!(back.levels.len(), 4, "{tag}");
                    assert!(back.warnings.is_empty(), "{tag}: {:?}", back.warnings);
                    for (a, b) in v.levels.iter().zip(&back.levels) {
                        assert_eq!(a.as_bytes(), b.as_bytes(), "{tag}");
                    }
                }
            }
        }
    }
}

#[test]
fn srgb_round_trips_and_the_dfd_says_so() {
    for ch in 1..=4u8 {
        let mut v = volume(Dims::new(6, 5, 4), SampleType::U8, ch, true);
        v.srgb = true;
        let bytes = encode(&v, false).unwrap();
        let back = load(&bytes).unwrap();
        assert!(back.srgb, "{ch}");
        assert_eq!(back.levels, v.levels);
        let r = ktx2::Reader::new(&bytes[..]).unwrap();
        assert_eq!(r.transfer_function(), Some(ktx2::TransferFunction::SRGB));
        assert_eq!(r.color_model(), Some(ktx2::ColorModel::RGBSDA));
        // The value is NUL-terminated, as the specification asks.
        assert_eq!(
            r.writer(),
            Some(format!("{}\0", super::write::KTX_WRITER).as_str())
        );
        assert_eq!(vk_format_for(&v), Some([15, 22, 29, 43][ch as usize - 1]));
    }
}

#[test]
fn written_files_follow_the_layout_rules() {
    // 3 × u8: texel 3 bytes, so levels sit on multiples of lcm(3, 4) = 12.
    let v = volume(Dims::new(13, 7, 5), SampleType::U8, 3, true);
    let b = encode(&v, false).unwrap();
    let r = ktx2::Reader::new(&b[..]).unwrap();
    let h = r.header();
    assert_eq!((h.pixel_width, h.pixel_height, h.pixel_depth), (13, 7, 5));
    assert_eq!((h.level_count, h.face_count, h.layer_count), (4, 1, 0));
    assert_eq!(h.type_size, 1);
    let mut last = u64::MAX;
    for l in 0..4 {
        let off = get_u64(&b, 80 + 24 * l);
        assert_eq!(off % 12, 0, "level {l}");
        assert!(off < last, "level 0 is stored last");
        last = off;
    }
    assert_eq!(h.index.dfd_byte_offset % 4, 0);
}

#[test]
fn blocks_pass_through_and_decode_the_same() {
    let dims = Dims::new(13, 7, 5);
    let mut src = volume(dims, SampleType::U8, 4, true);
    src.srgb = true;
    let dds = crate::formats::dds::encode(&src, Some(BcFormat::Bc3 { srgb: false })).unwrap();
    let v = crate::formats::dds::load_bytes(&dds, &LoadOptions::default()).unwrap();
    assert_eq!(vk_format_for(&v), Some(138));
    for zstd in [false, true] {
        let back = load(&encode(&v, zstd).unwrap()).unwrap();
        assert_eq!(back.compressed, v.compressed);
        assert_eq!(back.levels, v.levels);
        assert!(back.srgb);
    }
}

#[test]
fn two_d_files_load_as_depth_one_and_arrays_as_slices() {
    let v = volume(Dims::new(5, 3, 1), SampleType::U16, 2, true);
    let mut b = encode(&v, false).unwrap();
    set_u32(&mut b, 28, 0); // pixelDepth 0: a 2D texture
    let back = load(&b).unwrap();
    assert_eq!(back.dims(), Dims::new(5, 3, 1));
    assert_eq!(back.levels, v.levels);

    let mut one = Volume::new(Dims::new(4, 2, 3), 1, samples(SampleType::U8, 24, 3)).unwrap();
    one.normalized = true;
    let mut b = encode(&one, true).unwrap();
    set_u32(&mut b, 28, 0);
    set_u32(&mut b, 32, 3); // layerCount 3
    let back = load(&b).unwrap();
    assert_eq!(back.dims(), Dims::new(4, 2, 3));
    assert_eq!(back.levels, one.levels);
    assert_eq!(back.warnings.len(), 1);
}

#[test]
fn level_index_past_the_end_is_truncated() {
    let v = volume(Dims::new(8, 8, 8), SampleType::U8, 1, true);
    let good = encode(&v, false).unwrap();
    let mut b = good.clone();
    set_u64(&mut b, 80, good.len() as u64 + 100);
    let e = load(&b).unwrap_err();
    assert!(matches!(e, FormatError::Truncated { .. }), "{e}");
    let mut b = good.clone();
    set_u64(&mut b, 80 + 8, u64::MAX);
    let e = load(&b).unwrap_err();
    assert!(matches!(e, FormatError::Truncated { .. }), "{e}");
    // The file cut short: level 0 is stored last.
    let e = load(&good[..good.len() - 10]).unwrap_err();
    assert!(matches!(e, FormatError::Truncated { .. }), "{e}");
    // A level count of 255 needs an index longer than the file.
    let mut b = good.clone();
    set_u32(&mut b, 40, 255);
    let e = load(&b).unwrap_err();
    assert!(
        matches!(e, FormatError::Truncated { expected: 6200, .. }),
        "{e}"
    );
    let e = load(&good[..50]).unwrap_err();
    assert!(
        matches!(e, FormatError::Truncated { expected: 80, .. }),
        "{e}"
    );
}

#[test]
fn truncated_or_lying_zstd_levels_are_errors() {
    let mut v = Volume::new(
        Dims::new(32, 32, 8),
        1,
        samples(SampleType::U16, 32 * 32 * 8, 9),
    )
    .unwrap();
    v.normalized = true;
    let good = encode(&v, true).unwrap();
    // Halve level 0's stored length: the zstd frame ends early.
    let mut b = good.clone();
    let len = get_u64(&b, 88);
    set_u64(&mut b, 88, len / 2);
    let e = load(&b).unwrap_err();
    assert!(
        matches!(&e, FormatError::Invalid(s) if s.contains("truncated")),
        "{e}"
    );
    // An uncompressed length that disagrees with the format.
    let mut b = good.clone();
    set_u64(&mut b, 96, 5);
    let e = load(&b).unwrap_err();
    assert!(
        matches!(&e, FormatError::Invalid(s) if s.contains("uncompressed")),
        "{e}"
    );
    // Garbage instead of a zstd frame.
    let mut b = good;
    let off = get_u64(&b, 80) as usize;
    b[off..off + 8].copy_from_slice(&[0xAA; 8]);
    let e = load(&b).unwrap_err();
    assert!(matches!(e, FormatError::Invalid(_)), "{e}");
}

#[test]
fn mislabelled_uastc_basislz_and_unknown_formats_are_refused() {
    let v = volume(Dims::new(4, 4, 4), SampleType::U8, 4, true);
    let good = encode(&v, false).unwrap();
    let dfd = u32::from_le_bytes(good[48..52].try_into().unwrap()) as usize;
    // vkFormat 0 with a UASTC colour model: read as UASTC, whose 4×4×4
    // level is 64 bytes, not the 256 this file holds.
    let mut b = good.clone();
    set_u32(&mut b, 12, 0);
    b[dfd + 4 + 8] = 166;
    let e = load(&b).unwrap_err();
    assert!(e.to_string().contains("UASTC"), "{e}");
    // Supercompression scheme 1.
    let mut b = good.clone();
    set_u32(&mut b, 44, 1);
    let e = load(&b).unwrap_err();
    assert!(
        matches!(&e, FormatError::Invalid(s) if s.contains("BasisLZ")),
        "{e}"
    );
    // ETC2, a real vkFormat volscope does not read.
    let mut b = good.clone();
    set_u32(&mut b, 12, 147);
    let e = load(&b).unwrap_err();
    assert!(
        matches!(&e, FormatError::Unsupported(s) if s.contains("147")),
        "{e}"
    );
    // An unknown supercompression scheme.
    let mut b = good.clone();
    set_u32(&mut b, 44, 77);
    let e = load(&b).unwrap_err();
    assert!(
        matches!(&e, FormatError::Unsupported(s) if s.contains("77")),
        "{e}"
    );
}

#[test]
fn hostile_dfd_and_shapes_do_not_panic() {
    let v = volume(Dims::new(4, 4, 4), SampleType::U8, 1, true);
    let good = encode(&v, false).unwrap();
    let dfd = u32::from_le_bytes(good[48..52].try_into().unwrap()) as usize;
    let mut b = good.clone();
    b[dfd + 4 + 12] = 255; // texel block dimension 256
    let e = load(&b).unwrap_err();
    assert!(matches!(e, FormatError::Invalid(_)), "{e}");
    let mut b = good.clone();
    set_u32(&mut b, 52, 2); // DFD length shorter than its own size field
    assert!(matches!(load(&b), Err(FormatError::Invalid(_))));
    let mut b = good.clone();
    set_u32(&mut b, 48, u32::MAX);
    assert!(matches!(load(&b), Err(FormatError::Invalid(_))));
    let mut b = good.clone();
    set_u32(&mut b, 20, 0); // width 0
    assert!(matches!(load(&b), Err(FormatError::Invalid(_))));
    let mut b = good.clone();
    set_u32(&mut b, 36, 6); // a cube of 3D textures
    assert!(matches!(load(&b), Err(FormatError::Invalid(_))));
    let mut b = good.clone();
    set_u32(&mut b, 20, 1 << 31); // width 2^31: the level is far too short
    let e = load(&b).unwrap_err();
    assert!(matches!(e, FormatError::Truncated { .. }), "{e}");
    let opts = LoadOptions {
        max_bytes: 10,
        ..Default::default()
    };
    let e = load_bytes(&good, &opts).unwrap_err();
    assert!(matches!(e, FormatError::TooLarge { .. }), "{e}");
}

#[test]
fn registry_sniffs_ktx2_despite_the_extension() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("scan.dds");
    let v = volume(Dims::new(3, 3, 2), SampleType::F32, 2, false);
    std::fs::write(&p, encode(&v, true).unwrap()).unwrap();
    let back = crate::formats::load(&p, &LoadOptions::default()).unwrap();
    assert_eq!(back.format, "ktx2");
    for (a, b) in v.levels.iter().zip(&back.levels) {
        assert_eq!(a.as_bytes(), b.as_bytes());
    }
    assert!(Ktx2Loader.claims_name(Path::new("x.KTX2")));
}

/// A file of `ty` × `ch` texels relabelled as vkFormat `vk`: the same bytes,
/// read as the other layout.
fn relabelled(ty: SampleType, ch: u8, vk: u32) -> (Volume, Volume) {
    let mut v = volume(Dims::new(4, 4, 2), ty, ch, true);
    v.levels.truncate(1);
    let mut b = encode(&v, false).unwrap();
    set_u32(&mut b, 12, vk);
    (v, load(&b).unwrap())
}

#[test]
fn shared_exponent_and_packed_formats_decode_by_their_spec() {
    // E5B9G9R9: channel = mantissa · 2^(exponent − 24) (Khronos Data Format §10.3).
    let (src, v) = relabelled(SampleType::U8, 4, 123);
    let raw = src.data().as_bytes();
    assert_eq!((v.channels, v.sample_type()), (3, SampleType::F32));
    for (t, px) in raw.chunks_exact(4).enumerate() {
        let w = u32::from_le_bytes(px.try_into().unwrap());
        let e = (w >> 27) as i32;
        for c in 0..3 {
            let m = (w >> (9 * c)) & 0x1FF;
            let want = m as f64 * 2f64.powi(e - 24);
            assert_eq!(
                v.data().get(t * 3 + c as usize, false) as f64,
                want,
                "texel {t} channel {c}"
            );
        }
    }
    // A1B5G5R5: R in bits 0–4, G 5–9, B 10–14, A 15; 5-bit fields to 8 bits.
    let (src, v) = relabelled(SampleType::U8, 2, 1000470000);
    assert_eq!((v.channels, v.sample_type()), (4, SampleType::U8));
    for (t, px) in src.data().as_bytes().chunks_exact(2).enumerate() {
        let w = u16::from_le_bytes([px[0], px[1]]) as u32;
        let five = |x: u32| ((x * 255 + 15) / 31) as f32;
        let want = [
            five(w & 31),
            five((w >> 5) & 31),
            five((w >> 10) & 31),
            255.0 * (w >> 15) as f32,
        ];
        for (c, &wv) in want.iter().enumerate() {
            assert_eq!(v.data().get(t * 4 + c, false), wv, "texel {t} channel {c}");
        }
    }
    // R10X6: ten significant bits at the top of each word, to u16 unorm.
    let (src, v) = relabelled(SampleType::U16, 1, 1000156007);
    assert_eq!((v.channels, v.sample_type()), (1, SampleType::U16));
    for (t, px) in src.data().as_bytes().chunks_exact(2).enumerate() {
        let x = (u16::from_le_bytes([px[0], px[1]]) >> 6) as u32;
        let want = ((x * 65535 + 511) / 1023) as f32;
        assert_eq!(v.data().get(t, false), want, "texel {t}");
    }
    // A8_UNORM: the bytes as they are, one channel.
    let (src, v) = relabelled(SampleType::U8, 1, 1000470001);
    assert_eq!(v.data(), src.data());
}
