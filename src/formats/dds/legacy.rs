//! Pixel formats of DDS files without the DX10 header: FourCC codes (DXTn,
//! ATI1/2, the numeric D3DFMT float codes) and bit masks (L8, A8, A8L8,
//! L16, A8R8G8B8, A8B8G8R8, R5G6B5, V8U8...).
//!
//! Masked formats are read generically: each mask becomes one channel,
//! rescaled to 8 bits when it is 8 bits wide or fewer and to 16 bits
//! otherwise (so A8R8G8B8 is swizzled to RGBA8, and A2B10G10R10 becomes
//! RGBA16 unorm). Formats without alpha keep their 3 channels (X8R8G8B8 →
//! RGB8).

use super::header::{pf, PixelFormat as RawFormat};
use super::texel::{Masked, PixelFormat, Texel};
use crate::formats::{FormatError, Result};
use crate::volume::{BcFormat, SampleType};

/// Names of the common masked layouts, for `info`.
#[rustfmt::skip]
const MASK_NAMES: &[(u32, [u32; 4], &str)] = &[
    (32, [0xFF0000, 0xFF00, 0xFF, 0xFF000000], "A8R8G8B8"),
    (32, [0xFF0000, 0xFF00, 0xFF, 0], "X8R8G8B8"),
    (32, [0xFF, 0xFF00, 0xFF0000, 0xFF000000], "A8B8G8R8"),
    (32, [0xFF, 0xFF00, 0xFF0000, 0], "X8B8G8R8"),
    (24, [0xFF0000, 0xFF00, 0xFF, 0], "R8G8B8"),
    (32, [0x3FF, 0xFFC00, 0x3FF00000, 0xC0000000], "A2B10G10R10"),
    (32, [0x3FF00000, 0xFFC00, 0x3FF, 0xC0000000], "A2R10G10B10"),
    (32, [0xFFFF, 0xFFFF0000, 0, 0], "G16R16"),
    (16, [0xF800, 0x7E0, 0x1F, 0], "R5G6B5"),
    (16, [0x7C00, 0x3E0, 0x1F, 0x8000], "A1R5G5B5"),
    (16, [0xF00, 0xF0, 0xF, 0xF000], "A4R4G4B4"),
    (8, [0xFF, 0, 0, 0], "L8"),
    (16, [0xFFFF, 0, 0, 0], "L16"),
    (16, [0xFF, 0, 0, 0xFF00], "A8L8"),
    (8, [0, 0, 0, 0xFF], "A8"),
    (16, [0xFF, 0xFF00, 0, 0], "V8U8"),
    (32, [0xFF, 0xFF00, 0xFF0000, 0xFF000000], "Q8W8V8U8"),
    (32, [0xFFFF, 0xFFFF0000, 0, 0], "V16U16"),
];

fn fourcc_text(c: [u8; 4]) -> String {
    if c.iter().all(|b| b.is_ascii_graphic() || *b == b' ') {
        format!("'{}'", String::from_utf8_lossy(&c))
    } else {
        format!("{}", u32::from_le_bytes(c))
    }
}

/// The pixel format a legacy header describes. Notes on repaired headers go
/// to `warnings`.
pub fn format(raw: &RawFormat, warnings: &mut Vec<String>) -> Result<PixelFormat> {
    if raw.flags & pf::FOURCC != 0 {
        return fourcc(raw.fourcc);
    }
    if raw.flags & pf::YUV != 0 {
        return Err(FormatError::Unsupported("DDS YUV pixel formats".into()));
    }
    let bytes = match raw.bits {
        8 | 16 | 24 | 32 => (raw.bits / 8) as u8,
        b => {
            return Err(FormatError::invalid(format!(
                "DDS masked pixel format of {b} bits per texel (8, 16, 24 or 32 expected)"
            )))
        }
    };
    let [mut r, g, b, mut a] = raw.masks;
    let limit = if bytes == 4 {
        u32::MAX
    } else {
        (1u32 << raw.bits) - 1
    };
    if raw.flags & pf::LUMINANCE != 0 && (r == 0 || r & !limit != 0) && bytes <= 2 {
        // Some writers (Pillow among them) leave the masks of L8 / A8L8
        // meaningless; the bit count alone says the layout.
        let alpha = raw.flags & pf::ALPHAPIXELS != 0 && bytes == 2;
        (r, a) = match (bytes, alpha) {
            (1, _) => (0xFF, 0),
            (2, true) => (0xFF, 0xFF00),
            _ => (0xFFFF, 0),
        };
        warnings.push(format!(
            "luminance mask {:#x} does not fit {} bits; read by the bit count",
            raw.masks[0], raw.bits
        ));
    }
    let alpha = raw.flags & (pf::ALPHAPIXELS | pf::ALPHA) != 0 && a != 0;
    let signed = raw.flags & pf::BUMPDUDV != 0;
    let mut chans: Vec<u32> = Vec::with_capacity(4);
    if raw.flags & pf::LUMINANCE != 0 {
        chans.push(r);
    } else if raw.flags & (pf::RGB | pf::BUMPDUDV) != 0 {
        chans.push(r);
        if g != 0 {
            chans.push(g);
        }
        if b != 0 {
            if g == 0 {
                return Err(FormatError::Unsupported(
                    "DDS masks with blue but no green".into(),
                ));
            }
            chans.push(b);
        }
    } else if raw.flags & pf::ALPHA == 0 {
        return Err(FormatError::invalid(format!(
            "DDS pixel format flags 0x{:x} name no FourCC, RGB, luminance or alpha data",
            raw.flags
        )));
    }
    if alpha {
        chans.push(a);
    }
    let m = Masked::new(bytes, &chans, signed).ok_or_else(|| {
        FormatError::Unsupported(format!(
            "DDS {}-bit masks R={r:#x} G={g:#x} B={b:#x} A={a:#x} (each must be one run of 1 to 16 bits)",
            raw.bits
        ))
    })?;
    let a_used = if alpha { a } else { 0 };
    let used = if raw.flags & pf::LUMINANCE != 0 {
        [r, 0, 0, a_used]
    } else if raw.flags & (pf::RGB | pf::BUMPDUDV) != 0 {
        [r, g, b, a_used]
    } else {
        [0, 0, 0, a_used]
    };
    let name = MASK_NAMES
        .iter()
        .find(|(bits, masks, _)| *bits == raw.bits && *masks == used)
        .map_or_else(
            || format!("{}-bit masked ({} of R G B A)", raw.bits, m.channels),
            |(_, _, n)| n.to_string(),
        );
    Ok(PixelFormat::new(Texel::Masked(m), true, false, name))
}

fn fourcc(c: [u8; 4]) -> Result<PixelFormat> {
    use SampleType::{F16, F32, I16, U16};
    let block = |f: BcFormat, name: &str| {
        Ok(PixelFormat::new(
            Texel::Block(f),
            true,
            false,
            name.to_string(),
        ))
    };
    let plain = |ty: SampleType, channels: u8, norm: bool, name: &str| {
        Ok(PixelFormat::new(
            Texel::Plain { ty, channels },
            norm,
            false,
            name.to_string(),
        ))
    };
    match &c {
        b"DXT1" => block(BcFormat::Bc1 { srgb: false }, "DXT1"),
        b"DXT2" => block(BcFormat::Bc2 { srgb: false }, "DXT2"),
        b"DXT3" => block(BcFormat::Bc2 { srgb: false }, "DXT3"),
        b"DXT4" => block(BcFormat::Bc3 { srgb: false }, "DXT4"),
        b"DXT5" => block(BcFormat::Bc3 { srgb: false }, "DXT5"),
        b"ATI1" | b"BC4U" => block(BcFormat::Bc4 { signed: false }, "BC4U"),
        b"BC4S" => block(BcFormat::Bc4 { signed: true }, "BC4S"),
        b"ATI2" | b"BC5U" => block(BcFormat::Bc5 { signed: false }, "BC5U"),
        b"BC5S" => block(BcFormat::Bc5 { signed: true }, "BC5S"),
        _ => match u32::from_le_bytes(c) {
            36 => plain(U16, 4, true, "A16B16G16R16"),
            110 => plain(I16, 4, true, "Q16W16V16U16"),
            111 => plain(F16, 1, false, "R16F"),
            112 => plain(F16, 2, false, "G16R16F"),
            113 => plain(F16, 4, false, "A16B16G16R16F"),
            114 => plain(F32, 1, false, "R32F"),
            115 => plain(F32, 2, false, "G32R32F"),
            116 => plain(F32, 4, false, "A32B32G32R32F"),
            _ => Err(FormatError::Unsupported(format!(
                "DDS FourCC {}",
                fourcc_text(c)
            ))),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn format_(raw: &RawFormat) -> Result<PixelFormat> {
        format(raw, &mut Vec::new())
    }

    fn masked(flags: u32, bits: u32, masks: [u32; 4]) -> RawFormat {
        RawFormat {
            flags,
            fourcc: [0; 4],
            bits,
            masks,
        }
    }

    #[test]
    fn common_masks_are_named_and_shaped() {
        let f = format_(&masked(pf::LUMINANCE, 8, [0xFF, 0, 0, 0])).unwrap();
        assert_eq!((f.name.as_str(), f.texel.channels()), ("L8", 1));
        let f = format_(&masked(pf::ALPHA, 8, [0, 0, 0, 0xFF])).unwrap();
        assert_eq!((f.name.as_str(), f.texel.channels()), ("A8", 1));
        let f = format_(&masked(
            pf::LUMINANCE | pf::ALPHAPIXELS,
            16,
            [0xFF, 0, 0, 0xFF00],
        ))
        .unwrap();
        assert_eq!((f.name.as_str(), f.texel.channels()), ("A8L8", 2));
        let f = format_(&masked(pf::LUMINANCE, 16, [0xFFFF, 0, 0, 0])).unwrap();
        assert_eq!(f.texel.decoded_type(), SampleType::U16);
        let f = format_(&masked(pf::RGB, 32, [0xFF0000, 0xFF00, 0xFF, 0])).unwrap();
        assert_eq!((f.name.as_str(), f.texel.channels()), ("X8R8G8B8", 3));
        let f = format_(&masked(pf::BUMPDUDV, 16, [0xFF, 0xFF00, 0, 0])).unwrap();
        assert_eq!(f.texel.decoded_type(), SampleType::I8);
    }

    #[test]
    fn meaningless_luminance_masks_are_read_by_bit_count() {
        let mut w = Vec::new();
        let f = format(
            &masked(pf::LUMINANCE, 8, [0xFF000000, 0xFF000000, 0xFF000000, 0]),
            &mut w,
        )
        .unwrap();
        assert_eq!((f.name.as_str(), f.texel.channels()), ("L8", 1));
        assert_eq!(w.len(), 1);
    }

    #[test]
    fn unknown_fourcc_and_bad_masks_are_refused() {
        let raw = RawFormat {
            flags: pf::FOURCC,
            fourcc: *b"ETC1",
            bits: 0,
            masks: [0; 4],
        };
        let e = format_(&raw).unwrap_err();
        assert!(
            matches!(&e, FormatError::Unsupported(s) if s.contains("'ETC1'")),
            "{e}"
        );
        assert!(matches!(
            format_(&masked(pf::RGB, 12, [0xF, 0xF0, 0xF00, 0])),
            Err(FormatError::Invalid(_))
        ));
        assert!(matches!(
            format_(&masked(pf::RGB, 32, [0xFFFFFFFF, 0, 0, 0])),
            Err(FormatError::Unsupported(_))
        ));
    }
}
