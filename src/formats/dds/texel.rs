//! GPU texel layouts as DDS and KTX2 store them, and their decoding to the
//! volume's interleaved samples. Shared by both formats: DXGI and Vulkan
//! formats map to the same few layouts.
//!
//! Packed formats decode to the smallest sample type that holds them
//! exactly: R10G10B10A2 unorm → 4 × u16 unorm (x·65535/1023 rounded, so the
//! 10-bit value comes back exactly by rounding x·1023/65535), and
//! R11G11B10 float → 3 × f16 (the same 5-bit exponent, mantissas padded with
//! zeros: exact, Inf and NaN included).

use crate::formats::{bc, FormatError, Result};
use crate::volume::{BcFormat, Dims, SampleType, Samples};
use half::f16;

/// A file's pixel format: the texel layout and how to read its values.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PixelFormat {
    /// Layout in the file.
    pub texel: Texel,
    /// Integer samples are unorm/snorm (false for UINT/SINT and floats).
    pub normalized: bool,
    /// Colour channels are sRGB-encoded.
    pub srgb: bool,
    /// The format's name in its own API ("R8G8B8A8_UNORM_SRGB", "DXT1").
    pub name: String,
}

impl PixelFormat {
    /// A format from its parts.
    pub fn new(texel: Texel, normalized: bool, srgb: bool, name: impl Into<String>) -> Self {
        Self {
            texel,
            normalized,
            srgb,
            name: name.into(),
        }
    }
}

/// How one texel is laid out in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Texel {
    /// Interleaved little-endian samples, stored as they are.
    Plain {
        /// Sample type.
        ty: SampleType,
        /// Channels, 1 to 4.
        channels: u8,
    },
    /// 8-bit B, G, R (and A when `bytes` is 4 and `alpha`), reordered to RGB(A).
    /// Without `alpha` a fourth byte is padding (X) and is dropped.
    Bgr8 {
        /// Bytes per texel, 3 or 4.
        bytes: u8,
        /// The fourth byte is alpha.
        alpha: bool,
    },
    /// Legacy bit masks in a 1- to 4-byte little-endian word.
    Masked(Masked),
    /// R10G10B10A2 unorm, R in the low bits (DXGI R10G10B10A2_UNORM,
    /// Vulkan A2B10G10R10_UNORM_PACK32).
    Rgb10A2,
    /// R11G11B10 unsigned float, R in the low bits (DXGI R11G11B10_FLOAT,
    /// Vulkan B10G11R11_UFLOAT_PACK32).
    Rg11B10F,
    /// Shared-exponent floats (Vulkan E5B9G9R9_UFLOAT_PACK32, DXGI
    /// R9G9B9E5_SHAREDEXP): three 9-bit mantissas, R in the low bits, and a
    /// 5-bit exponent; decoded to f32, which holds every value exactly.
    Rgb9E5,
    /// 16-bit words holding a `bits`-wide unorm value in their high bits
    /// (Vulkan R10X6…, R12X4… formats); decoded to u16 unorm.
    HighBits {
        /// Significant bits, 10 or 12.
        bits: u8,
        /// Words per texel, 1 to 4.
        channels: u8,
    },
    /// Block-compressed.
    Block(BcFormat),
    /// ASTC blocks (2D or 3D footprints), decoded on the CPU.
    Astc(crate::formats::astc::Footprint),
    /// UASTC 4×4 blocks (KTX2 colour model 166), transcoded to RGBA8.
    Uastc,
}

/// A legacy masked layout: up to four channels, each a contiguous bit mask.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Masked {
    /// Bytes per texel, 1 to 4.
    pub bytes: u8,
    /// Masks of the channels in output order; the first `channels` are used.
    pub masks: [u32; 4],
    /// Channels, 1 to 4.
    pub channels: u8,
    /// Two's complement channels (bump maps).
    pub signed: bool,
}

impl Masked {
    /// Check the masks and build the layout; None when a mask is empty, not
    /// contiguous, wider than 16 bits, or (for signed data) not 8 or 16 bits.
    pub fn new(bytes: u8, masks: &[u32], signed: bool) -> Option<Masked> {
        if !(1..=4).contains(&bytes) || masks.is_empty() || masks.len() > 4 {
            return None;
        }
        let limit = if bytes == 4 {
            u32::MAX
        } else {
            (1u32 << (8 * bytes)) - 1
        };
        let mut m = [0u32; 4];
        for (i, &mask) in masks.iter().enumerate() {
            if mask == 0 || mask & !limit != 0 {
                return None;
            }
            let width = mask.count_ones();
            let s = mask >> mask.trailing_zeros();
            let contiguous = s & s.wrapping_add(1) == 0;
            if !contiguous || width > 16 || (signed && width != 8 && width != 16) {
                return None;
            }
            m[i] = mask;
        }
        Some(Masked {
            bytes,
            masks: m,
            channels: masks.len() as u8,
            signed,
        })
    }

    fn widest(&self) -> u32 {
        self.masks[..self.channels as usize]
            .iter()
            .map(|m| m.count_ones())
            .max()
            .unwrap_or(0)
    }

    /// Sample type after decoding: 8 bits or fewer → 8-bit, else 16-bit.
    pub fn decoded_type(&self) -> SampleType {
        match (self.widest() <= 8, self.signed) {
            (true, false) => SampleType::U8,
            (true, true) => SampleType::I8,
            (false, false) => SampleType::U16,
            (false, true) => SampleType::I16,
        }
    }
}

impl Texel {
    /// Channels after decoding.
    pub fn channels(&self) -> u8 {
        match *self {
            Texel::Plain { channels, .. } => channels,
            Texel::Bgr8 { bytes, alpha } => {
                if bytes == 4 && alpha {
                    4
                } else {
                    3
                }
            }
            Texel::Masked(m) => m.channels,
            Texel::Rgb10A2 => 4,
            Texel::Rg11B10F | Texel::Rgb9E5 => 3,
            Texel::HighBits { channels, .. } => channels,
            Texel::Block(f) => f.channels(),
            Texel::Astc(_) | Texel::Uastc => 4,
        }
    }

    /// Sample type after decoding.
    pub fn decoded_type(&self) -> SampleType {
        match *self {
            Texel::Plain { ty, .. } => ty,
            Texel::Bgr8 { .. } => SampleType::U8,
            Texel::Masked(m) => m.decoded_type(),
            Texel::Rgb10A2 => SampleType::U16,
            Texel::Rg11B10F => SampleType::F16,
            Texel::Rgb9E5 => SampleType::F32,
            Texel::HighBits { .. } => SampleType::U16,
            Texel::Block(f) => bc::decoded_type(f),
            Texel::Astc(f) if f.hdr => SampleType::F16,
            Texel::Astc(_) | Texel::Uastc => SampleType::U8,
        }
    }

    /// Bytes one level of `dims` takes in the file, or None on overflow.
    pub fn level_bytes(&self, dims: Dims) -> Option<u64> {
        match *self {
            Texel::Plain { ty, channels } => dims.byte_count(channels, ty.size()),
            Texel::Bgr8 { bytes, .. } => dims.byte_count(1, bytes as usize),
            Texel::Masked(m) => dims.byte_count(1, m.bytes as usize),
            Texel::Rgb10A2 | Texel::Rg11B10F | Texel::Rgb9E5 => dims.byte_count(1, 4),
            Texel::HighBits { channels, .. } => dims.byte_count(channels, 2),
            Texel::Block(f) => bc::level_bytes(f, dims),
            Texel::Astc(f) => f.level_bytes(dims),
            Texel::Uastc => crate::formats::uastc::level_bytes(dims),
        }
    }

    /// Bytes of one level of `dims` after decoding.
    pub fn decoded_bytes(&self, dims: Dims) -> Option<u64> {
        dims.byte_count(self.channels(), self.decoded_type().size())
    }

    /// Decode one level; `bytes` must be exactly [`Texel::level_bytes`] long.
    pub fn decode(&self, bytes: &[u8], dims: Dims) -> Result<Samples> {
        let need = self
            .level_bytes(dims)
            .ok_or_else(|| FormatError::invalid(format!("level {dims} overflows")))?;
        if bytes.len() as u64 != need {
            return Err(FormatError::Truncated {
                what: format!("level {dims}"),
                expected: need,
                actual: bytes.len() as u64,
            });
        }
        Ok(match *self {
            Texel::Plain { ty, .. } => Samples::from_bytes(ty, bytes, false),
            Texel::Bgr8 { bytes: n, alpha } => {
                let keep = if n == 4 && alpha { 4 } else { 3 };
                let mut out = Vec::with_capacity(bytes.len() / n as usize * keep);
                for p in bytes.chunks_exact(n as usize) {
                    out.extend_from_slice(&[p[2], p[1], p[0]]);
                    if keep == 4 {
                        out.push(p[3]);
                    }
                }
                Samples::U8(out.into())
            }
            Texel::Masked(m) => decode_masked(&m, bytes),
            Texel::Rgb10A2 => Samples::U16(
                bytes
                    .chunks_exact(4)
                    .flat_map(|p| {
                        let v = u32::from_le_bytes([p[0], p[1], p[2], p[3]]);
                        let c = |x: u32| ((x * 65535 + 511) / 1023) as u16;
                        [
                            c(v & 0x3FF),
                            c((v >> 10) & 0x3FF),
                            c((v >> 20) & 0x3FF),
                            ((v >> 30) * 21845) as u16,
                        ]
                    })
                    .collect(),
            ),
            Texel::Rg11B10F => Samples::F16(
                bytes
                    .chunks_exact(4)
                    .flat_map(|p| {
                        let v = u32::from_le_bytes([p[0], p[1], p[2], p[3]]);
                        [
                            f16::from_bits(((v & 0x7FF) << 4) as u16),
                            f16::from_bits((((v >> 11) & 0x7FF) << 4) as u16),
                            f16::from_bits((((v >> 22) & 0x3FF) << 5) as u16),
                        ]
                    })
                    .collect(),
            ),
            Texel::Rgb9E5 => Samples::F32(
                bytes
                    .chunks_exact(4)
                    .flat_map(|p| {
                        let v = u32::from_le_bytes([p[0], p[1], p[2], p[3]]);
                        // Khronos Data Format 1.3 §10.3: m × 2^(e − 15 − 9).
                        let scale = 2f32.powi((v >> 27) as i32 - 24);
                        [v & 0x1FF, (v >> 9) & 0x1FF, (v >> 18) & 0x1FF].map(|m| m as f32 * scale)
                    })
                    .collect(),
            ),
            Texel::HighBits { bits, .. } => Samples::U16(
                bytes
                    .chunks_exact(2)
                    .map(|p| {
                        let x = u16::from_le_bytes([p[0], p[1]]) as u32 >> (16 - bits as u32);
                        rescale(x, bits as u32, 16) as u16
                    })
                    .collect(),
            ),
            Texel::Block(f) => bc::decode(f, bytes, dims)?,
            Texel::Astc(f) => crate::formats::astc::decode(f, bytes, dims),
            Texel::Uastc => crate::formats::uastc::decode(bytes, dims)?,
        })
    }
}

/// Rescale an unsigned `from`-bit value to `to` bits, rounding to nearest.
fn rescale(x: u32, from: u32, to: u32) -> u32 {
    if from == to {
        return x;
    }
    let (mf, mt) = ((1u64 << from) - 1, (1u64 << to) - 1);
    ((x as u64 * mt + mf / 2) / mf) as u32
}

fn decode_masked(m: &Masked, bytes: &[u8]) -> Samples {
    let n = m.bytes as usize;
    let ty = m.decoded_type();
    let to = 8 * ty.size() as u32;
    let chans = &m.masks[..m.channels as usize];
    let words = bytes.chunks_exact(n).map(|p| {
        let mut w = [0u8; 4];
        w[..n].copy_from_slice(p);
        u32::from_le_bytes(w)
    });
    // Signed channels are exactly 8 or 16 bits wide (checked in Masked::new).
    let field = move |v: u32, mask: u32| (v & mask) >> mask.trailing_zeros();
    match ty {
        SampleType::U8 => Samples::U8(
            words
                .flat_map(|v| {
                    chans
                        .iter()
                        .map(move |&k| rescale(field(v, k), k.count_ones(), to) as u8)
                })
                .collect(),
        ),
        SampleType::U16 => Samples::U16(
            words
                .flat_map(|v| {
                    chans
                        .iter()
                        .map(move |&k| rescale(field(v, k), k.count_ones(), to) as u16)
                })
                .collect(),
        ),
        SampleType::I8 => Samples::I8(
            words
                .flat_map(|v| chans.iter().map(move |&k| field(v, k) as u8 as i8))
                .collect(),
        ),
        _ => Samples::I16(
            words
                .flat_map(|v| chans.iter().map(move |&k| field(v, k) as u16 as i16))
                .collect(),
        ),
    }
}

/// Pad 3-channel samples to 4 with an opaque alpha (1.0, or the type's
/// maximum for normalized integers, or 1 for integers taken at their value).
pub fn pad_rgb_to_rgba(s: &Samples, normalized: bool) -> Samples {
    fn pad<T: Copy>(v: &[T], one: T) -> Vec<T> {
        v.chunks_exact(3)
            .flat_map(|p| [p[0], p[1], p[2], one])
            .collect()
    }
    match s {
        Samples::U8(v) => Samples::U8(pad(v, if normalized { u8::MAX } else { 1 }).into()),
        Samples::I8(v) => Samples::I8(pad(v, if normalized { i8::MAX } else { 1 }).into()),
        Samples::U16(v) => Samples::U16(pad(v, if normalized { u16::MAX } else { 1 }).into()),
        Samples::I16(v) => Samples::I16(pad(v, if normalized { i16::MAX } else { 1 }).into()),
        Samples::F16(v) => Samples::F16(pad(v, f16::ONE).into()),
        Samples::F32(v) => Samples::F32(pad(v, 1.0).into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packed_formats_decode_exactly() {
        let d = Dims::new(1, 1, 1);
        // R = 1023, G = 0, B = 512, A = 2.
        let v: u32 = 1023 | (512 << 20) | (2 << 30);
        let s = Texel::Rgb10A2.decode(&v.to_le_bytes(), d).unwrap();
        assert_eq!(s, Samples::U16(vec![65535, 0, 32800, 43690].into()));
        for x in 0..1024u32 {
            let y = (x * 65535 + 511) / 1023;
            assert_eq!((y as f64 * 1023.0 / 65535.0).round() as u32, x);
        }
        // R = 1.0 (e=15, m=0), G = +Inf (e=31, m=0), B = 0.5 (e=14).
        let v: u32 = (15 << 6) | ((31 << 6) << 11) | ((14 << 5) << 22);
        let Samples::F16(f) = Texel::Rg11B10F.decode(&v.to_le_bytes(), d).unwrap() else {
            panic!()
        };
        assert_eq!(f[0].to_f32(), 1.0);
        assert!(f[1].to_f32().is_infinite());
        assert_eq!(f[2].to_f32(), 0.5);
    }

    #[test]
    fn masks_rescale_and_reject_nonsense() {
        // R5G6B5: pure white and pure red.
        let m = Masked::new(2, &[0xF800, 0x07E0, 0x001F], false).unwrap();
        assert_eq!(m.decoded_type(), SampleType::U8);
        let s = Texel::Masked(m)
            .decode(&[0xFF, 0xFF, 0x00, 0xF8], Dims::new(2, 1, 1))
            .unwrap();
        assert_eq!(s, Samples::U8(vec![255, 255, 255, 255, 0, 0].into()));
        assert!(Masked::new(2, &[0xF00F], false).is_none());
        assert!(Masked::new(1, &[0x1FF], false).is_none());
        assert!(Masked::new(2, &[0x0F], true).is_none());
        let q = Masked::new(2, &[0xFF, 0xFF00], true).unwrap();
        let s = Texel::Masked(q)
            .decode(&[0x80, 0x7F], Dims::new(1, 1, 1))
            .unwrap();
        assert_eq!(s, Samples::I8(vec![-128, 127].into()));
    }

    #[test]
    fn padding_adds_opaque_alpha() {
        let s = pad_rgb_to_rgba(&Samples::U8(vec![1, 2, 3, 4, 5, 6].into()), true);
        assert_eq!(s, Samples::U8(vec![1, 2, 3, 255, 4, 5, 6, 255].into()));
        let s = pad_rgb_to_rgba(&Samples::I16(vec![1, 2, 3].into()), false);
        assert_eq!(s, Samples::I16(vec![1, 2, 3, 1].into()));
    }
}
