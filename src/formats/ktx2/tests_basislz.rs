//! BasisLZ/ETC1S KTX2: files made from `.basis` files that Binomial's own
//! encoder writes (through the basis-universal crate), repacked into KTX2
//! as the KTX2 specification lays BasisLZ out (§3.10.2: global data of
//! codebooks, tables and one description per image; slices in the levels).
//! The decode must equal the `.basis` transcoder's own output of the
//! encoder's file, texel for texel, and stay near the source pixels.

use super::tests::{get_u64, load, set_u32, set_u64};
use super::*;
use basis_universal::encoding::{Compressor, CompressorParams};
use basis_universal::transcoding::{TranscodeParameters, Transcoder, TranscoderTextureFormat};
use basis_universal::BasisTextureFormat;

fn u32_le(b: &[u8], at: usize, n: usize) -> u32 {
    let mut v = [0u8; 4];
    v[..n].copy_from_slice(&b[at..at + n]);
    u32::from_le_bytes(v)
}

/// Source slices: smooth colour ramps that move with z, alpha a ramp too.
fn source(w: u32, h: u32, d: u32) -> Vec<Vec<u8>> {
    (0..d)
        .map(|z| {
            (0..w * h)
                .flat_map(|i| {
                    let (x, y) = (i % w, i / w);
                    [
                        (x * 255 / (w - 1)) as u8,
                        (y * 255 / (h - 1)) as u8,
                        (z * 255 / d.max(2).saturating_sub(1)) as u8,
                        (255 - (x + y) * 255 / (w + h - 2)) as u8,
                    ]
                })
                .collect()
        })
        .collect()
}

/// Binomial's encoder: each slice is one image of a `.basis` file.
fn encode_basis(slices: &[Vec<u8>], w: u32, h: u32, alpha: bool) -> Vec<u8> {
    let mut p = CompressorParams::new();
    p.set_basis_format(BasisTextureFormat::ETC1S);
    p.set_etc1s_quality_level(200);
    p.set_generate_mipmaps(false);
    for (i, s) in slices.iter().enumerate() {
        let rgb: Vec<u8>;
        let (data, ch) = if alpha {
            (s.as_slice(), 4)
        } else {
            rgb = s.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
            (rgb.as_slice(), 3)
        };
        p.source_image_mut(i as u32).init(data, w, h, ch);
    }
    let mut c = Compressor::new(1);
    unsafe {
        assert!(c.init(&p));
        c.process().expect("the ETC1S encoder runs");
    }
    c.basis_file().to_vec()
}

/// Repack a `.basis` file's images as the z slices of a KTX2 3D texture
/// with BasisLZ supercompression.
fn basis_to_ktx2(basis: &[u8], w: u32, h: u32, d: u32, srgb: bool) -> Vec<u8> {
    let total_slices = u32_le(basis, 14, 3) as usize;
    let flags = u32_le(basis, 21, 2);
    let alpha = flags & 4 != 0;
    let field = |at: usize, n: usize| u32_le(basis, at, n) as usize;
    let (ep_n, ep_at, ep_len) = (field(39, 2), field(41, 4), field(45, 3));
    let (se_n, se_at, se_len) = (field(48, 2), field(50, 4), field(54, 3));
    let (tb_at, tb_len) = (field(57, 4), field(61, 4));
    let descs = field(65, 4);
    // Slices, in image order: (image, is alpha, bytes).
    let mut level = Vec::new();
    let mut images = vec![[0u32; 4]; d as usize];
    for s in 0..total_slices {
        let at = descs + 23 * s;
        let image = field(at, 3);
        let is_alpha = basis[at + 4] & 1 != 0;
        let (ofs, len) = (field(at + 13, 4), field(at + 17, 4));
        let k = if is_alpha { 2 } else { 0 };
        images[image][k] = level.len() as u32;
        images[image][k + 1] = len as u32;
        level.extend_from_slice(&basis[ofs..ofs + len]);
    }
    let mut sgd = Vec::new();
    sgd.extend_from_slice(&(ep_n as u16).to_le_bytes());
    sgd.extend_from_slice(&(se_n as u16).to_le_bytes());
    for n in [ep_len, se_len, tb_len, 0] {
        sgd.extend_from_slice(&(n as u32).to_le_bytes());
    }
    for im in &images {
        sgd.extend_from_slice(&0u32.to_le_bytes()); // imageFlags
        for v in im {
            sgd.extend_from_slice(&v.to_le_bytes());
        }
    }
    sgd.extend_from_slice(&basis[ep_at..ep_at + ep_len]);
    sgd.extend_from_slice(&basis[se_at..se_at + se_len]);
    sgd.extend_from_slice(&basis[tb_at..tb_at + tb_len]);

    // DFD: one basic block, ETC1S model, one sample per slice kind.
    let samples: &[u8] = if alpha { &[0, 15] } else { &[0] };
    let mut block = Vec::new();
    block.extend_from_slice(&0u32.to_le_bytes());
    block.extend_from_slice(&2u16.to_le_bytes());
    block.extend_from_slice(&((24 + 16 * samples.len()) as u16).to_le_bytes());
    block.extend_from_slice(&[163, 1, if srgb { 2 } else { 1 }, 0, 3, 3, 0, 0]);
    block.extend_from_slice(&[0; 8]);
    for (i, &ch) in samples.iter().enumerate() {
        block.extend_from_slice(&((64 * i) as u16).to_le_bytes());
        block.extend_from_slice(&[63, ch, 0, 0, 0, 0]);
        block.extend_from_slice(&0u32.to_le_bytes());
        block.extend_from_slice(&u32::MAX.to_le_bytes());
    }
    let mut dfd = ((4 + block.len()) as u32).to_le_bytes().to_vec();
    dfd.extend_from_slice(&block);

    let dfd_at = 80 + 24;
    let sgd_at = (dfd_at + dfd.len()).next_multiple_of(8);
    let level_at = sgd_at + sgd.len();
    let mut f = ktx2::MAGIC.to_vec();
    for v in [0, 1, w, h, d, 0, 1, 1, 1] {
        f.extend_from_slice(&v.to_le_bytes());
    }
    for v in [dfd_at as u32, dfd.len() as u32, 0, 0] {
        f.extend_from_slice(&v.to_le_bytes());
    }
    for v in [sgd_at as u64, sgd.len() as u64] {
        f.extend_from_slice(&v.to_le_bytes());
    }
    for v in [level_at as u64, level.len() as u64, 0] {
        f.extend_from_slice(&v.to_le_bytes());
    }
    f.extend_from_slice(&dfd);
    f.resize(sgd_at, 0);
    f.extend_from_slice(&sgd);
    f.extend_from_slice(&level);
    f
}

/// The `.basis` transcoder's RGBA8 of each image, stacked.
fn transcode_basis(basis: &[u8], d: u32) -> Vec<u8> {
    let mut t = Transcoder::new();
    t.prepare_transcoding(basis).unwrap();
    (0..d)
        .flat_map(|i| {
            t.transcode_image_level(
                basis,
                TranscoderTextureFormat::RGBA32,
                TranscodeParameters {
                    image_index: i,
                    level_index: 0,
                    ..Default::default()
                },
            )
            .unwrap()
        })
        .collect()
}

fn u8s(v: &Volume) -> &[u8] {
    match v.data() {
        Samples::U8(px) => px,
        other => panic!("RGBA8 expected, got {:?}", other.sample_type()),
    }
}

#[test]
fn etc1s_volumes_decode_as_binomials_transcoder_does_and_near_the_source() {
    // ETC1S gives each 4x4 block one colour line, so the ramps are gentle
    // (4 levels a texel across x) for the closeness check to mean much.
    let (w, h, d) = (64, 32, 3);
    let src = source(w, h, d);
    for alpha in [false, true] {
        let basis = encode_basis(&src, w, h, alpha);
        let file = basis_to_ktx2(&basis, w, h, d, alpha);
        let v = load_bytes(&file, &LoadOptions::default()).unwrap();
        assert_eq!((v.dims(), v.channels), (Dims::new(w, h, d), 4));
        assert_eq!(v.srgb, alpha, "the DFD's transfer function");
        assert!(v.normalized);
        let px = u8s(&v);
        assert_eq!(px, transcode_basis(&basis, d).as_slice(), "alpha {alpha}");
        // ETC1S is lossy: a smooth ramp comes back within a few levels.
        let flat: Vec<u8> = src.concat();
        let mut worst = [0f64; 4];
        for (c, worst) in worst.iter_mut().enumerate() {
            let sq: f64 = px
                .iter()
                .zip(&flat)
                .skip(c)
                .step_by(4)
                .map(|(&a, &b)| (a as f64 - b as f64).powi(2))
                .sum();
            *worst = (sq / (w * h * d) as f64).sqrt();
        }
        eprintln!("ETC1S rms per channel vs the source (alpha {alpha}): {worst:.2?}");
        let rgb_rms = worst[..3].iter().cloned().fold(0.0, f64::max);
        assert!(rgb_rms < 12.0, "RGB rms {worst:?} (alpha {alpha})");
        if alpha {
            assert!(worst[3] < 12.0, "alpha rms {worst:?}");
        } else {
            assert!(px.iter().skip(3).step_by(4).all(|&a| a == 255));
        }
    }
}

#[test]
fn damaged_etc1s_files_are_refused_or_decoded_never_crash() {
    let (w, h, d) = (8, 8, 3);
    let basis = encode_basis(&source(w, h, d), w, h, true);
    let good = basis_to_ktx2(&basis, w, h, d, false);
    let sgd_at = get_u64(&good, 64) as usize;
    let sgd_len = get_u64(&good, 72) as usize;
    // The global data cut short.
    let mut b = good.clone();
    set_u64(&mut b, 72, 10);
    let e = load(&b).unwrap_err();
    assert!(e.to_string().contains("global data"), "{e}");
    // An image's slice pointing past its level.
    let mut b = good.clone();
    set_u32(&mut b, sgd_at + 20 + 4, 1 << 20);
    let e = load(&b).unwrap_err();
    assert!(e.to_string().contains("outside its level"), "{e}");
    // The global data running outside the file.
    let mut b = good.clone();
    set_u64(&mut b, 64, good.len() as u64);
    assert!(load(&b).is_err());
    // A DFD sample that ETC1S does not have.
    let mut b = good.clone();
    let dfd = u32::from_le_bytes(good[48..52].try_into().unwrap()) as usize;
    b[dfd + 4 + 24 + 3] = 7;
    let e = load(&b).unwrap_err();
    assert!(e.to_string().contains("sample channels"), "{e}");
    // Flipped bytes in the codebooks, tables and slices.
    let mut x = 0x9e3779b9u32;
    for n in 0..200 {
        let mut b = good.clone();
        for _ in 0..1 + n % 4 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let at = sgd_at
                + 20
                + 20 * d as usize
                + x as usize % (b.len() - sgd_at - 20 - 20 * d as usize);
            b[at] ^= 1 << (x >> 29);
        }
        let _ = load(&b);
    }
    assert!(sgd_len > 0);
}
