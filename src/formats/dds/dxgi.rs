//! DXGI_FORMAT numbers volscope reads and writes, in one table used both
//! ways: number → [`PixelFormat`] for loading, and sample layout → number
//! for writing (and for the GPU upload, which wants the same mapping).
//!
//! UINT/SINT formats load as integers taken at their value
//! (`normalized = false`); UNORM/SNORM ones as normalized integers.

use super::texel::{PixelFormat, Texel};
use crate::volume::{BcFormat, SampleType};

use SampleType::{F16, F32, I16, I8, U16, U8};

/// What a table row stores.
#[derive(Clone, Copy)]
enum Kind {
    /// Plain samples: type, channels, normalized, sRGB.
    P(SampleType, u8, bool, bool),
    /// Other layouts.
    T(Texel, bool, bool),
}

const fn p(ty: SampleType, ch: u8, norm: bool) -> Kind {
    Kind::P(ty, ch, norm, false)
}
const fn bc(f: BcFormat) -> Kind {
    Kind::T(Texel::Block(f), true, false)
}

#[rustfmt::skip]
const TABLE: &[(u32, &str, Kind)] = &[
    (2, "R32G32B32A32_FLOAT", p(F32, 4, false)),
    (6, "R32G32B32_FLOAT", p(F32, 3, false)),
    (10, "R16G16B16A16_FLOAT", p(F16, 4, false)),
    (11, "R16G16B16A16_UNORM", p(U16, 4, true)),
    (12, "R16G16B16A16_UINT", p(U16, 4, false)),
    (13, "R16G16B16A16_SNORM", p(I16, 4, true)),
    (14, "R16G16B16A16_SINT", p(I16, 4, false)),
    (16, "R32G32_FLOAT", p(F32, 2, false)),
    (24, "R10G10B10A2_UNORM", Kind::T(Texel::Rgb10A2, true, false)),
    (26, "R11G11B10_FLOAT", Kind::T(Texel::Rg11B10F, false, false)),
    (28, "R8G8B8A8_UNORM", p(U8, 4, true)),
    (29, "R8G8B8A8_UNORM_SRGB", Kind::P(U8, 4, true, true)),
    (30, "R8G8B8A8_UINT", p(U8, 4, false)),
    (31, "R8G8B8A8_SNORM", p(I8, 4, true)),
    (32, "R8G8B8A8_SINT", p(I8, 4, false)),
    (34, "R16G16_FLOAT", p(F16, 2, false)),
    (35, "R16G16_UNORM", p(U16, 2, true)),
    (36, "R16G16_UINT", p(U16, 2, false)),
    (37, "R16G16_SNORM", p(I16, 2, true)),
    (38, "R16G16_SINT", p(I16, 2, false)),
    (41, "R32_FLOAT", p(F32, 1, false)),
    (49, "R8G8_UNORM", p(U8, 2, true)),
    (50, "R8G8_UINT", p(U8, 2, false)),
    (51, "R8G8_SNORM", p(I8, 2, true)),
    (52, "R8G8_SINT", p(I8, 2, false)),
    (54, "R16_FLOAT", p(F16, 1, false)),
    (56, "R16_UNORM", p(U16, 1, true)),
    (57, "R16_UINT", p(U16, 1, false)),
    (58, "R16_SNORM", p(I16, 1, true)),
    (59, "R16_SINT", p(I16, 1, false)),
    (61, "R8_UNORM", p(U8, 1, true)),
    (62, "R8_UINT", p(U8, 1, false)),
    (63, "R8_SNORM", p(I8, 1, true)),
    (64, "R8_SINT", p(I8, 1, false)),
    (65, "A8_UNORM", p(U8, 1, true)),
    (67, "R9G9B9E5_SHAREDEXP", Kind::T(Texel::Rgb9E5, false, false)),
    (71, "BC1_UNORM", bc(BcFormat::Bc1 { srgb: false })),
    (72, "BC1_UNORM_SRGB", bc(BcFormat::Bc1 { srgb: true })),
    (74, "BC2_UNORM", bc(BcFormat::Bc2 { srgb: false })),
    (75, "BC2_UNORM_SRGB", bc(BcFormat::Bc2 { srgb: true })),
    (77, "BC3_UNORM", bc(BcFormat::Bc3 { srgb: false })),
    (78, "BC3_UNORM_SRGB", bc(BcFormat::Bc3 { srgb: true })),
    (80, "BC4_UNORM", bc(BcFormat::Bc4 { signed: false })),
    (81, "BC4_SNORM", bc(BcFormat::Bc4 { signed: true })),
    (83, "BC5_UNORM", bc(BcFormat::Bc5 { signed: false })),
    (84, "BC5_SNORM", bc(BcFormat::Bc5 { signed: true })),
    (87, "B8G8R8A8_UNORM", Kind::T(Texel::Bgr8 { bytes: 4, alpha: true }, true, false)),
    (88, "B8G8R8X8_UNORM", Kind::T(Texel::Bgr8 { bytes: 4, alpha: false }, true, false)),
    (91, "B8G8R8A8_UNORM_SRGB", Kind::T(Texel::Bgr8 { bytes: 4, alpha: true }, true, true)),
    (93, "B8G8R8X8_UNORM_SRGB", Kind::T(Texel::Bgr8 { bytes: 4, alpha: false }, true, true)),
    (95, "BC6H_UF16", Kind::T(Texel::Block(BcFormat::Bc6h { signed: false }), false, false)),
    (96, "BC6H_SF16", Kind::T(Texel::Block(BcFormat::Bc6h { signed: true }), false, false)),
    (98, "BC7_UNORM", bc(BcFormat::Bc7 { srgb: false })),
    (99, "BC7_UNORM_SRGB", Kind::T(Texel::Block(BcFormat::Bc7 { srgb: true }), true, true)),
];

fn format_of(name: &str, k: Kind) -> PixelFormat {
    match k {
        Kind::P(ty, channels, norm, srgb) => {
            PixelFormat::new(Texel::Plain { ty, channels }, norm, srgb, name)
        }
        Kind::T(t, norm, srgb) => {
            let srgb = srgb
                || matches!(
                    t,
                    Texel::Block(
                        BcFormat::Bc1 { srgb: true }
                            | BcFormat::Bc2 { srgb: true }
                            | BcFormat::Bc3 { srgb: true }
                            | BcFormat::Bc7 { srgb: true }
                    )
                );
            PixelFormat::new(t, norm, srgb, name)
        }
    }
}

/// The pixel format of a DXGI_FORMAT number, or None when volscope does not
/// read it.
pub fn format(n: u32) -> Option<PixelFormat> {
    TABLE
        .iter()
        .find(|(k, _, _)| *k == n)
        .map(|(_, name, k)| format_of(name, *k))
}

/// Typeless DXGI formats and the typed format they are read as (UNORM, or
/// FLOAT for 32-bit channels). Writers such as Pillow use them for BCn.
#[rustfmt::skip]
const TYPELESS: &[(u32, &str, u32)] = &[
    (1, "R32G32B32A32_TYPELESS", 2), (5, "R32G32B32_TYPELESS", 6),
    (9, "R16G16B16A16_TYPELESS", 11), (23, "R10G10B10A2_TYPELESS", 24),
    (27, "R8G8B8A8_TYPELESS", 28), (33, "R16G16_TYPELESS", 35),
    (48, "R8G8_TYPELESS", 49), (53, "R16_TYPELESS", 56), (60, "R8_TYPELESS", 61),
    (70, "BC1_TYPELESS", 71), (73, "BC2_TYPELESS", 74), (76, "BC3_TYPELESS", 77),
    (79, "BC4_TYPELESS", 80), (82, "BC5_TYPELESS", 83), (90, "B8G8R8A8_TYPELESS", 87),
    (92, "B8G8R8X8_TYPELESS", 88), (94, "BC6H_TYPELESS", 95), (97, "BC7_TYPELESS", 98),
];

/// For a typeless DXGI format: its name and the typed format read instead.
pub fn typeless(n: u32) -> Option<(&'static str, u32)> {
    TYPELESS
        .iter()
        .find(|(k, _, _)| *k == n)
        .map(|(_, name, t)| (*name, *t))
}

/// The name of a DXGI_FORMAT number volscope reads.
pub fn name(n: u32) -> Option<&'static str> {
    TABLE.iter().find(|(k, _, _)| *k == n).map(|(_, s, _)| *s)
}

/// The DXGI format for plain samples, exactly (no padding, no sRGB fallback).
pub fn for_plain(ty: SampleType, channels: u8, normalized: bool, srgb: bool) -> Option<u32> {
    // Floats have no normalized/integer distinction.
    let normalized = normalized || ty.is_float();
    let srgb = srgb && ty == SampleType::U8 && normalized;
    TABLE.iter().find_map(|(n, _, k)| match *k {
        Kind::P(t, c, nm, s)
            if t == ty && c == channels && (nm || t.is_float()) == normalized && s == srgb =>
        {
            // A8_UNORM is alpha-only; R8_UNORM is the one-channel format.
            (*n != 65).then_some(*n)
        }
        _ => None,
    })
}

/// The DXGI format of a block-compression format.
pub fn for_bc(f: BcFormat) -> u32 {
    match f {
        BcFormat::Bc1 { srgb } => 71 + srgb as u32,
        BcFormat::Bc2 { srgb } => 74 + srgb as u32,
        BcFormat::Bc3 { srgb } => 77 + srgb as u32,
        BcFormat::Bc4 { signed } => 80 + signed as u32,
        BcFormat::Bc5 { signed } => 83 + signed as u32,
        BcFormat::Bc6h { signed } => 95 + signed as u32,
        BcFormat::Bc7 { srgb } => 98 + srgb as u32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_consistent_both_ways() {
        for (n, name, _) in TABLE {
            let f = format(*n).unwrap();
            assert_eq!(f.name, *name);
            match f.texel {
                Texel::Plain { ty, channels } if *n != 65 => {
                    assert_eq!(
                        for_plain(ty, channels, f.normalized, f.srgb),
                        Some(*n),
                        "{name}"
                    );
                }
                Texel::Block(b) => {
                    assert_eq!(for_bc(b), *n, "{name}");
                    assert_eq!(b.name().contains("SRGB"), f.srgb, "{name}");
                }
                _ => {}
            }
        }
        assert_eq!(for_plain(SampleType::U8, 3, true, false), None);
        assert_eq!(for_plain(SampleType::F32, 3, false, false), Some(6));
        assert!(format(9999).is_none());
        for (n, _, t) in TYPELESS {
            assert!(format(*n).is_none() && format(*t).is_some(), "{n}");
        }
    }
}
