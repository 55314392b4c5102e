//! Block compression (BC1-BC7) shared by the DDS and KTX2 readers and writers:
//! sizes of block-compressed levels, CPU decoding to the nearest uncompressed
//! sample type (bcdec_rs), and BC1-BC5 encoding (texpresso).
//!
//! Blocks are 4×4 texels of one z-slice; a level holds `depth` slices of
//! blocks back to back, as Direct3D and KTX2 lay them out. Edges of sizes
//! that are not multiples of 4 are padded in the blocks and cropped on decode.
//!
//! Decoded types:
//! - BC1, BC2, BC3, BC7 → 4 × u8 (unorm; the sRGB flag stays with the volume)
//! - BC4 → 1 × u8 (unorm) or 1 × i8 (snorm)
//! - BC5 → 2 × u8 (unorm) or 2 × i8 (snorm)
//! - BC6H → 3 × f16 (the format's own precision, so nothing is lost)

use super::{FormatError, Result};
use crate::volume::{BcFormat, Dims, SampleType, Samples};
use half::f16;
use rayon::prelude::*;
use texpresso_input::{check_input, texpresso_format, texpresso_params, to_bytes};

#[path = "bc_texpresso.rs"]
mod texpresso_input;

/// Sample type of the decoded data.
pub const fn decoded_type(f: BcFormat) -> SampleType {
    match f {
        BcFormat::Bc4 { signed: true } | BcFormat::Bc5 { signed: true } => SampleType::I8,
        BcFormat::Bc6h { .. } => SampleType::F16,
        _ => SampleType::U8,
    }
}

/// Bytes of one level of `dims` (all its slices), or None on overflow.
pub fn level_bytes(f: BcFormat, dims: Dims) -> Option<u64> {
    (dims.w.div_ceil(4) as u64)
        .checked_mul(dims.h.div_ceil(4) as u64)?
        .checked_mul(dims.d as u64)?
        .checked_mul(f.block_bytes() as u64)
}

/// Bytes of the decoded samples of one level of `dims`.
pub fn decoded_bytes(f: BcFormat, dims: Dims) -> Option<u64> {
    dims.byte_count(f.channels(), decoded_type(f).size())
}

/// Decode one level. `blocks` must hold exactly [`level_bytes`] bytes; the
/// caller has checked the decoded size against the memory cap. Slices and
/// block rows are decoded in parallel.
pub fn decode(f: BcFormat, blocks: &[u8], dims: Dims) -> Result<Samples> {
    let need = level_bytes(f, dims)
        .ok_or_else(|| FormatError::invalid(format!("{} level of {dims} overflows", f.name())))?;
    if dims.w == 0 || dims.h == 0 || dims.d == 0 {
        return Err(FormatError::invalid(format!(
            "{} level {dims} has a zero axis",
            f.name()
        )));
    }
    if blocks.len() as u64 != need {
        return Err(FormatError::Truncated {
            what: format!("{} level {dims}", f.name()),
            expected: need,
            actual: blocks.len() as u64,
        });
    }
    let ch = f.channels() as usize;
    Ok(match f {
        BcFormat::Bc6h { signed } => {
            let out = decode_with::<u16, 48>(f, blocks, dims, ch, move |b, t| {
                bcdec_rs::bc6h_half(b, t, 12, signed)
            });
            Samples::F16(out.into_iter().map(f16::from_bits).collect())
        }
        BcFormat::Bc4 { signed } => {
            let out = decode_with::<u8, 16>(f, blocks, dims, ch, move |b, t| {
                bcdec_rs::bc4(b, t, 4, signed)
            });
            signed_or_not(out, signed)
        }
        BcFormat::Bc5 { signed } => {
            let out = decode_with::<u8, 32>(f, blocks, dims, ch, move |b, t| {
                bcdec_rs::bc5(b, t, 8, signed)
            });
            signed_or_not(out, signed)
        }
        BcFormat::Bc1 { .. } => Samples::U8(
            (decode_with::<u8, 64>(f, blocks, dims, ch, |b, t| bcdec_rs::bc1(b, t, 16))).into(),
        ),
        BcFormat::Bc2 { .. } => Samples::U8(
            (decode_with::<u8, 64>(f, blocks, dims, ch, |b, t| bcdec_rs::bc2(b, t, 16))).into(),
        ),
        BcFormat::Bc3 { .. } => Samples::U8(
            (decode_with::<u8, 64>(f, blocks, dims, ch, |b, t| {
                bcdec_rs::bc3(b, t, 16);
                // bcdec_rs rounds BC3's alpha palette differently from its own
                // BC4 (and from bcdec in C, DirectXTex and the D3D spec's
                // reference), off by one on about 9 % of texels; the alpha half
                // of a BC3 block is a BC4 block, so it is decoded as one.
                let mut a = [0u8; 16];
                bcdec_rs::bc4(&b[..8], &mut a, 4, false);
                for (i, &x) in a.iter().enumerate() {
                    t[i * 4 + 3] = x;
                }
            }))
            .into(),
        ),
        BcFormat::Bc7 { .. } => Samples::U8(
            (decode_with::<u8, 64>(f, blocks, dims, ch, |b, t| bcdec_rs::bc7(b, t, 16))).into(),
        ),
    })
}

fn signed_or_not(v: Vec<u8>, signed: bool) -> Samples {
    if signed {
        Samples::I8(v.into_iter().map(|b| b as i8).collect())
    } else {
        Samples::U8(v.into())
    }
}

/// Decode every block with `dec` into a 4×4 scratch block of `N` values
/// (`ch` per texel, rows of 4 texels), then copy the part inside the image.
fn decode_with<T, const N: usize>(
    f: BcFormat,
    blocks: &[u8],
    dims: Dims,
    ch: usize,
    dec: impl Fn(&[u8], &mut [T]) + Sync,
) -> Vec<T>
where
    T: Copy + Default + Send + Sync,
{
    let (w, h) = (dims.w as usize, dims.h as usize);
    let bb = f.block_bytes();
    let bw = w.div_ceil(4);
    let bh = h.div_ceil(4);
    let slice_in = bw * bh * bb;
    let slice_out = w * h * ch;
    let mut out = vec![T::default(); slice_out * dims.d as usize];
    out.par_chunks_mut(slice_out)
        .zip(blocks.par_chunks(slice_in))
        .for_each(|(o, b)| {
            // One chunk of output = one row of blocks (4 texel rows, fewer at the bottom).
            o.par_chunks_mut(w * 4 * ch)
                .zip(b.par_chunks(bw * bb))
                .for_each(|(rows, brow)| {
                    let n_rows = rows.len() / (w * ch);
                    let mut tmp = [T::default(); N];
                    for (bx, blk) in brow.chunks_exact(bb).enumerate() {
                        dec(blk, &mut tmp);
                        let x0 = bx * 4;
                        let n = (w - x0).min(4) * ch;
                        for py in 0..n_rows {
                            let dst = (py * w + x0) * ch;
                            rows[dst..dst + n].copy_from_slice(&tmp[py * 4 * ch..py * 4 * ch + n]);
                        }
                    }
                });
        });
    out
}

/// How hard the encoder tries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quality {
    /// texpresso's cluster fit: good quality, the default for volumes up to
    /// 16 M voxels.
    Cluster,
    /// texpresso's range fit: several times faster, used above that.
    Range,
}

impl Quality {
    /// The sensible choice for a level of `voxels` texels.
    pub fn for_voxels(voxels: u64) -> Self {
        if voxels > 1 << 24 {
            Quality::Range
        } else {
            Quality::Cluster
        }
    }
}

/// Encode one level with texpresso (BC1-BC5 only), slice by slice in parallel.
///
/// The input is converted to 8 bits first: floats and normalized integers
/// are taken as values in [0, 1] (or [-1, 1] for signed BC4/BC5); u8 is used
/// as it is. BC1-BC3 take RGB(A) from 3-4 channels, and replicate one channel
/// as grey (two channels as grey + alpha). BC4 needs exactly one channel and
/// BC5 exactly two. `perceptual` weighs colour error by luminance (for
/// colour); otherwise channels count equally (for data).
pub fn encode(
    f: BcFormat,
    samples: &Samples,
    dims: Dims,
    channels: u8,
    normalized: bool,
    perceptual: bool,
) -> Result<Vec<u8>> {
    let tf = texpresso_format(f)?;
    let signed = matches!(
        f,
        BcFormat::Bc4 { signed: true } | BcFormat::Bc5 { signed: true }
    );
    let want = match f {
        BcFormat::Bc4 { .. } => Some(1),
        BcFormat::Bc5 { .. } => Some(2),
        _ => None,
    };
    check_input(f, want, samples, dims, channels, normalized)?;
    let bytes = to_bytes(samples, signed);
    let (w, h) = (dims.w as usize, dims.h as usize);
    let c = channels as usize;
    let params = texpresso_params(dims, perceptual);
    let slice_out = tf.compressed_size(w, h);
    let mut out = vec![0u8; slice_out * dims.d as usize];
    out.par_chunks_mut(slice_out)
        .zip(bytes.par_chunks(w * h * c))
        .for_each(|(o, src)| {
            let rgba: Vec<u8> = src
                .chunks_exact(c)
                .flat_map(|p| match *p {
                    [l] => [l, l, l, 255],
                    [l, a] if want.is_none() => [l, l, l, a],
                    [r, g] => [r, g, 0, 255],
                    [r, g, b] => [r, g, b, 255],
                    [r, g, b, a] => [r, g, b, a],
                    _ => [0, 0, 0, 255],
                })
                .collect();
            tf.compress(&rgba, w, h, params, o);
        });
    if signed {
        // Endpoints back to two's complement; indices are unchanged.
        for blk in out.chunks_exact_mut(8) {
            blk[0] ^= 0x80;
            blk[1] ^= 0x80;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Little-endian bit writer for building BC6H/BC7 blocks by the spec.
    struct Bits {
        v: u128,
        n: u32,
    }
    impl Bits {
        fn new() -> Self {
            Bits { v: 0, n: 0 }
        }
        fn put(&mut self, value: u32, bits: u32) {
            self.v |= ((value as u128) & ((1u128 << bits) - 1)) << self.n;
            self.n += bits;
        }
        fn block(self) -> [u8; 16] {
            assert_eq!(self.n, 128);
            self.v.to_le_bytes()
        }
    }

    /// A smooth ramp; the fourth channel is opaque unless `alpha_ramp`.
    fn ramp(dims: Dims, ch: u8, alpha_ramp: bool) -> Vec<u8> {
        let mut v = Vec::new();
        for k in 0..dims.d {
            for j in 0..dims.h {
                for i in 0..dims.w {
                    for c in 0..ch as u32 {
                        let x = (i * 6 + j * 4 + k * 2 + c * 20).min(255) as u8;
                        v.push(if c == 3 && !alpha_ramp { 255 } else { x });
                    }
                }
            }
        }
        v
    }

    fn max_err(a: &[u8], b: &[u8]) -> u8 {
        a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).max().unwrap()
    }

    #[test]
    fn bc4_smooth_ramp_is_within_4_levels() {
        let dims = Dims::new(13, 7, 5);
        let src: Vec<u8> = (0..dims.voxel_count().unwrap())
            .map(|i| {
                let (x, y) = (i % 13, (i / 13) % 7);
                (x * 6 + y * 2) as u8
            })
            .collect();
        let f = BcFormat::Bc4 { signed: false };
        let blocks = encode(f, &Samples::U8(src.clone().into()), dims, 1, true, false).unwrap();
        assert_eq!(blocks.len() as u64, level_bytes(f, dims).unwrap());
        let Samples::U8(back) = decode(f, &blocks, dims).unwrap() else {
            panic!("BC4 unorm decodes to u8")
        };
        assert!(max_err(&src, &back) < 4, "{}", max_err(&src, &back));
    }

    #[test]
    fn bc4_and_bc5_signed_round_trip_closely() {
        let dims = Dims::new(8, 4, 2);
        let n = dims.voxel_count().unwrap();
        let src: Vec<i8> = (0..n)
            .map(|i| ((i % 8) as i32 * 5 + ((i / 8) % 4) as i32 * 3 - 100) as i8)
            .collect();
        let f = BcFormat::Bc4 { signed: true };
        let blocks = encode(f, &Samples::I8(src.clone().into()), dims, 1, true, false).unwrap();
        let Samples::I8(back) = decode(f, &blocks, dims).unwrap() else {
            panic!("BC4 snorm decodes to i8")
        };
        let e = src
            .iter()
            .zip(&back)
            .map(|(a, b)| (*a as i32 - *b as i32).abs())
            .max();
        assert!(e.unwrap() < 4, "{e:?}");

        let src2: Vec<i8> = (0..n * 2)
            .map(|i| ((i * 7) % 250) as i32 - 125)
            .map(|x| x as i8)
            .collect();
        let f = BcFormat::Bc5 { signed: true };
        let blocks = encode(f, &Samples::I8(src2.clone().into()), dims, 2, true, false).unwrap();
        let Samples::I8(back) = decode(f, &blocks, dims).unwrap() else {
            panic!("BC5 snorm decodes to i8")
        };
        // Not smooth data: only bounded by the 8-level palette spacing.
        let e = src2
            .iter()
            .zip(&back)
            .map(|(a, b)| (*a as i32 - *b as i32).abs())
            .max();
        assert!(e.unwrap() <= 40, "{e:?}");
    }

    #[test]
    fn bc1_to_bc5_encode_decode_error_is_bounded() {
        let dims = Dims::new(13, 7, 3);
        let cases = [
            (BcFormat::Bc1 { srgb: false }, 4u8, 12u8),
            (BcFormat::Bc2 { srgb: false }, 4, 12),
            (BcFormat::Bc3 { srgb: false }, 4, 12),
            (BcFormat::Bc4 { signed: false }, 1, 4),
            (BcFormat::Bc5 { signed: false }, 2, 4),
        ];
        for (f, ch, bound) in cases {
            let src = ramp(dims, ch, !matches!(f, BcFormat::Bc1 { .. }));
            let blocks =
                encode(f, &Samples::U8(src.clone().into()), dims, ch, true, false).unwrap();
            let Samples::U8(back) = decode(f, &blocks, dims).unwrap() else {
                panic!("{} decodes to u8", f.name())
            };
            assert_eq!(
                back.len(),
                dims.voxel_count().unwrap() * f.channels() as usize
            );
            if ch == 4 {
                // Colour within the bound; BC1 alpha is 1 bit, so only RGB there.
                let rgb = |v: &[u8]| {
                    v.chunks(4)
                        .flat_map(|p| p[..3].to_vec())
                        .collect::<Vec<_>>()
                };
                let e = max_err(&rgb(&src), &rgb(&back));
                assert!(e < bound, "{}: {e}", f.name());
                if !matches!(f, BcFormat::Bc1 { .. }) {
                    let a = |v: &[u8]| v.chunks(4).map(|p| p[3]).collect::<Vec<_>>();
                    let e = max_err(&a(&src), &a(&back));
                    // BC2 alpha is 4 bits: error up to 8.5 levels.
                    assert!(e <= 9, "{} alpha: {e}", f.name());
                }
            } else {
                let e = max_err(&src, &back);
                assert!(e < bound, "{}: {e}", f.name());
            }
        }
    }

    #[test]
    fn encoder_refuses_what_it_cannot_do() {
        let dims = Dims::new(4, 4, 1);
        let s = Samples::U8(vec![0; 32].into());
        assert!(matches!(
            encode(BcFormat::Bc4 { signed: false }, &s, dims, 2, true, false),
            Err(FormatError::Unsupported(_))
        ));
        assert!(matches!(
            encode(BcFormat::Bc7 { srgb: false }, &s, dims, 2, true, false),
            Err(FormatError::Unsupported(_))
        ));
        let i = Samples::I16(vec![0; 16].into());
        assert!(matches!(
            encode(BcFormat::Bc1 { srgb: false }, &i, dims, 1, false, false),
            Err(FormatError::Unsupported(_))
        ));
    }

    #[test]
    fn bc1_block_by_hand_decodes_and_crops() {
        // Red and blue endpoints, 4-colour mode, index = x for every row.
        let mut blk = Vec::new();
        blk.extend_from_slice(&0xF800u16.to_le_bytes());
        blk.extend_from_slice(&0x001Fu16.to_le_bytes());
        // Texel indices 2 bits each, x fastest: 0,1,2,3 per row = 0b11_10_01_00.
        blk.extend_from_slice(&[0xE4; 4]);
        let dims = Dims::new(3, 2, 1);
        let Samples::U8(v) = decode(BcFormat::Bc1 { srgb: false }, &blk, dims).unwrap() else {
            panic!()
        };
        let want = [[255, 0, 0, 255], [0, 0, 255, 255], [170, 0, 85, 255]];
        for y in 0..2 {
            for x in 0..3 {
                assert_eq!(&v[(y * 3 + x) * 4..][..4], &want[x]);
            }
        }
    }

    #[test]
    fn bc7_mode6_blocks_by_hand() {
        // Mode 6: one subset, 7-bit RGBA endpoints plus a p-bit each, 4-bit
        // indices with the anchor's top bit implied.
        let solid = {
            let mut b = Bits::new();
            b.put(1 << 6, 7);
            for c in [100u32, 50, 25, 127] {
                b.put(c, 7);
                b.put(c, 7);
            }
            b.put(1, 1);
            b.put(1, 1);
            b.put(0, 63);
            b.block()
        };
        let dims = Dims::new(4, 4, 1);
        let Samples::U8(v) = decode(BcFormat::Bc7 { srgb: true }, &solid, dims).unwrap() else {
            panic!()
        };
        for p in v.chunks(4) {
            assert_eq!(p, [201, 101, 51, 255]);
        }
        // Gradient: endpoint 0 black (p=0), endpoint 1 white (p=1), texel i
        // takes index i; the spec's 4-bit weights give the expected values.
        let grad = {
            let mut b = Bits::new();
            b.put(1 << 6, 7);
            for _ in 0..4 {
                b.put(0, 7);
                b.put(127, 7);
            }
            b.put(0, 1);
            b.put(1, 1);
            b.put(0, 3);
            for i in 1..16 {
                b.put(i, 4);
            }
            b.block()
        };
        let Samples::U8(v) = decode(BcFormat::Bc7 { srgb: false }, &grad, dims).unwrap() else {
            panic!()
        };
        let w = [
            0u32, 4, 9, 13, 17, 21, 26, 30, 34, 38, 43, 47, 51, 55, 60, 64,
        ];
        for (i, p) in v.chunks(4).enumerate() {
            let e = ((w[i] * 255 + 32) >> 6) as u8;
            assert_eq!(p, [e, e, e, e], "texel {i}");
        }
    }

    #[test]
    fn bc6h_mode11_block_by_hand() {
        // Mode 11 (bits 00011): one region, 10-bit endpoints, no deltas.
        let make = |r: u32, g: u32, b: u32| {
            let mut bits = Bits::new();
            bits.put(0b00011, 5);
            for c in [r, g, b] {
                bits.put(c, 10);
            }
            for _ in 0..3 {
                bits.put(0, 10);
            }
            bits.put(0, 63);
            bits.block()
        };
        let f = BcFormat::Bc6h { signed: false };
        let dims = Dims::new(2, 3, 1);
        let blk = make(1023, 0, 512);
        let Samples::F16(v) = decode(f, &blk, dims).unwrap() else {
            panic!("BC6H decodes to f16")
        };
        assert_eq!(v.len(), 2 * 3 * 3);
        // Unsigned unquantize: max → 0xFFFF, 0 → 0, else ((x << 16) + 0x8000) >> 10;
        // then the half is (x * 31) >> 6.
        let mid = (((((512u32 << 16) + 0x8000) >> 10) * 31) >> 6) as u16;
        for p in v.chunks(3) {
            assert_eq!(p[0].to_f32(), 65504.0);
            assert_eq!(p[1].to_f32(), 0.0);
            assert_eq!(p[2].to_bits(), mid);
        }
    }

    #[test]
    fn wrong_block_count_is_truncated() {
        let e = decode(BcFormat::Bc1 { srgb: false }, &[0; 15], Dims::new(8, 4, 1)).unwrap_err();
        assert!(
            matches!(
                e,
                FormatError::Truncated {
                    expected: 16,
                    actual: 15,
                    ..
                }
            ),
            "{e}"
        );
        let e = decode(BcFormat::Bc1 { srgb: false }, &[], Dims::new(0, 4, 1)).unwrap_err();
        assert!(matches!(e, FormatError::Invalid(_)), "{e}");
    }
}
