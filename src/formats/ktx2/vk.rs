//! Vulkan formats (vkFormat numbers) volscope reads and writes in KTX2, in
//! one table used both ways, like the DXGI table of the DDS module.
//! Vulkan has 3-channel 8- and 16-bit formats, so nothing is padded here.

use crate::formats::astc::{Footprint, FOOTPRINTS_2D, FOOTPRINTS_3D};
use crate::formats::dds::texel::{Masked, PixelFormat, Texel};
use crate::volume::{BcFormat, SampleType};

use SampleType::{F16, F32, I16, I8, U16, U8};

#[derive(Clone, Copy)]
enum Kind {
    /// Plain samples: type, channels, normalized, sRGB.
    P(SampleType, u8, bool, bool),
    /// Other layouts: texel, normalized, sRGB.
    T(Texel, bool, bool),
    /// Packed 16-bit unorm fields: the masks of R, G, B, A (0 where absent).
    M([u32; 4]),
}

const fn p(ty: SampleType, ch: u8, norm: bool) -> Kind {
    Kind::P(ty, ch, norm, false)
}
const fn srgb(ch: u8) -> Kind {
    Kind::P(U8, ch, true, true)
}
const fn bc(f: BcFormat, srgb: bool) -> Kind {
    Kind::T(Texel::Block(f), true, srgb)
}

#[rustfmt::skip]
const TABLE: &[(u32, &str, Kind)] = &[
    (9, "R8_UNORM", p(U8, 1, true)),
    (10, "R8_SNORM", p(I8, 1, true)),
    (13, "R8_UINT", p(U8, 1, false)),
    (14, "R8_SINT", p(I8, 1, false)),
    (15, "R8_SRGB", srgb(1)),
    (16, "R8G8_UNORM", p(U8, 2, true)),
    (17, "R8G8_SNORM", p(I8, 2, true)),
    (20, "R8G8_UINT", p(U8, 2, false)),
    (21, "R8G8_SINT", p(I8, 2, false)),
    (22, "R8G8_SRGB", srgb(2)),
    (23, "R8G8B8_UNORM", p(U8, 3, true)),
    (24, "R8G8B8_SNORM", p(I8, 3, true)),
    (27, "R8G8B8_UINT", p(U8, 3, false)),
    (28, "R8G8B8_SINT", p(I8, 3, false)),
    (29, "R8G8B8_SRGB", srgb(3)),
    (30, "B8G8R8_UNORM", Kind::T(Texel::Bgr8 { bytes: 3, alpha: false }, true, false)),
    (36, "B8G8R8_SRGB", Kind::T(Texel::Bgr8 { bytes: 3, alpha: false }, true, true)),
    (37, "R8G8B8A8_UNORM", p(U8, 4, true)),
    (38, "R8G8B8A8_SNORM", p(I8, 4, true)),
    (41, "R8G8B8A8_UINT", p(U8, 4, false)),
    (42, "R8G8B8A8_SINT", p(I8, 4, false)),
    (43, "R8G8B8A8_SRGB", srgb(4)),
    (44, "B8G8R8A8_UNORM", Kind::T(Texel::Bgr8 { bytes: 4, alpha: true }, true, false)),
    (50, "B8G8R8A8_SRGB", Kind::T(Texel::Bgr8 { bytes: 4, alpha: true }, true, true)),
    (2, "R4G4B4A4_UNORM_PACK16", Kind::M([0xF000, 0x0F00, 0x00F0, 0x000F])),
    (3, "B4G4R4A4_UNORM_PACK16", Kind::M([0x00F0, 0x0F00, 0xF000, 0x000F])),
    (4, "R5G6B5_UNORM_PACK16", Kind::M([0xF800, 0x07E0, 0x001F, 0])),
    (5, "B5G6R5_UNORM_PACK16", Kind::M([0x001F, 0x07E0, 0xF800, 0])),
    (6, "R5G5B5A1_UNORM_PACK16", Kind::M([0xF800, 0x07C0, 0x003E, 0x0001])),
    (7, "B5G5R5A1_UNORM_PACK16", Kind::M([0x003E, 0x07C0, 0xF800, 0x0001])),
    (8, "A1R5G5B5_UNORM_PACK16", Kind::M([0x7C00, 0x03E0, 0x001F, 0x8000])),
    (64, "A2B10G10R10_UNORM_PACK32", Kind::T(Texel::Rgb10A2, true, false)),
    (70, "R16_UNORM", p(U16, 1, true)),
    (71, "R16_SNORM", p(I16, 1, true)),
    (74, "R16_UINT", p(U16, 1, false)),
    (75, "R16_SINT", p(I16, 1, false)),
    (76, "R16_SFLOAT", p(F16, 1, false)),
    (77, "R16G16_UNORM", p(U16, 2, true)),
    (78, "R16G16_SNORM", p(I16, 2, true)),
    (81, "R16G16_UINT", p(U16, 2, false)),
    (82, "R16G16_SINT", p(I16, 2, false)),
    (83, "R16G16_SFLOAT", p(F16, 2, false)),
    (84, "R16G16B16_UNORM", p(U16, 3, true)),
    (85, "R16G16B16_SNORM", p(I16, 3, true)),
    (88, "R16G16B16_UINT", p(U16, 3, false)),
    (89, "R16G16B16_SINT", p(I16, 3, false)),
    (90, "R16G16B16_SFLOAT", p(F16, 3, false)),
    (91, "R16G16B16A16_UNORM", p(U16, 4, true)),
    (92, "R16G16B16A16_SNORM", p(I16, 4, true)),
    (95, "R16G16B16A16_UINT", p(U16, 4, false)),
    (96, "R16G16B16A16_SINT", p(I16, 4, false)),
    (97, "R16G16B16A16_SFLOAT", p(F16, 4, false)),
    (100, "R32_SFLOAT", p(F32, 1, false)),
    (103, "R32G32_SFLOAT", p(F32, 2, false)),
    (106, "R32G32B32_SFLOAT", p(F32, 3, false)),
    (109, "R32G32B32A32_SFLOAT", p(F32, 4, false)),
    (122, "B10G11R11_UFLOAT_PACK32", Kind::T(Texel::Rg11B10F, false, false)),
    (123, "E5B9G9R9_UFLOAT_PACK32", Kind::T(Texel::Rgb9E5, false, false)),
    (131, "BC1_RGB_UNORM_BLOCK", bc(BcFormat::Bc1 { srgb: false }, false)),
    (132, "BC1_RGB_SRGB_BLOCK", bc(BcFormat::Bc1 { srgb: true }, true)),
    (133, "BC1_RGBA_UNORM_BLOCK", bc(BcFormat::Bc1 { srgb: false }, false)),
    (134, "BC1_RGBA_SRGB_BLOCK", bc(BcFormat::Bc1 { srgb: true }, true)),
    (135, "BC2_UNORM_BLOCK", bc(BcFormat::Bc2 { srgb: false }, false)),
    (136, "BC2_SRGB_BLOCK", bc(BcFormat::Bc2 { srgb: true }, true)),
    (137, "BC3_UNORM_BLOCK", bc(BcFormat::Bc3 { srgb: false }, false)),
    (138, "BC3_SRGB_BLOCK", bc(BcFormat::Bc3 { srgb: true }, true)),
    (139, "BC4_UNORM_BLOCK", bc(BcFormat::Bc4 { signed: false }, false)),
    (140, "BC4_SNORM_BLOCK", bc(BcFormat::Bc4 { signed: true }, false)),
    (141, "BC5_UNORM_BLOCK", bc(BcFormat::Bc5 { signed: false }, false)),
    (142, "BC5_SNORM_BLOCK", bc(BcFormat::Bc5 { signed: true }, false)),
    (143, "BC6H_UFLOAT_BLOCK", Kind::T(Texel::Block(BcFormat::Bc6h { signed: false }), false, false)),
    (144, "BC6H_SFLOAT_BLOCK", Kind::T(Texel::Block(BcFormat::Bc6h { signed: true }), false, false)),
    (145, "BC7_UNORM_BLOCK", bc(BcFormat::Bc7 { srgb: false }, false)),
    (146, "BC7_SRGB_BLOCK", bc(BcFormat::Bc7 { srgb: true }, true)),
    (1000156007, "R10X6_UNORM_PACK16", Kind::T(Texel::HighBits { bits: 10, channels: 1 }, true, false)),
    (1000156008, "R10X6G10X6_UNORM_2PACK16", Kind::T(Texel::HighBits { bits: 10, channels: 2 }, true, false)),
    (1000156009, "R10X6G10X6B10X6A10X6_UNORM_4PACK16", Kind::T(Texel::HighBits { bits: 10, channels: 4 }, true, false)),
    (1000156017, "R12X4_UNORM_PACK16", Kind::T(Texel::HighBits { bits: 12, channels: 1 }, true, false)),
    (1000156018, "R12X4G12X4_UNORM_2PACK16", Kind::T(Texel::HighBits { bits: 12, channels: 2 }, true, false)),
    (1000156019, "R12X4G12X4B12X4A12X4_UNORM_4PACK16", Kind::T(Texel::HighBits { bits: 12, channels: 4 }, true, false)),
    (1000340000, "A4R4G4B4_UNORM_PACK16", Kind::M([0x0F00, 0x00F0, 0x000F, 0xF000])),
    (1000340001, "A4B4G4R4_UNORM_PACK16", Kind::M([0x000F, 0x00F0, 0x0F00, 0xF000])),
    (1000470000, "A1B5G5R5_UNORM_PACK16", Kind::M([0x001F, 0x03E0, 0x7C00, 0x8000])),
    (1000470001, "A8_UNORM", p(U8, 1, true)),
];

/// The ASTC footprint of a vkFormat number.
pub fn astc(n: u32) -> Option<Footprint> {
    let fp = |block, srgb, hdr| Some(Footprint { block, srgb, hdr });
    if (157..=184).contains(&n) {
        // UNORM 157 + 2i, SRGB 158 + 2i.
        return fp(
            FOOTPRINTS_2D[((n - 157) / 2) as usize],
            (n - 157) % 2 == 1,
            false,
        );
    }
    if (1000066000..1000066014).contains(&n) {
        // SFLOAT 1000066000 + i.
        return fp(FOOTPRINTS_2D[(n - 1000066000) as usize], false, true);
    }
    if (1000288000..1000288030).contains(&n) {
        // 1000288000 + 3i: UNORM, SRGB, SFLOAT.
        let i = n - 1000288000;
        return fp(FOOTPRINTS_3D[(i / 3) as usize], i % 3 == 1, i % 3 == 2);
    }
    None
}

/// The pixel format of a vkFormat number, or None when volscope does not
/// read it.
pub fn format(n: u32) -> Option<PixelFormat> {
    if let Some(f) = astc(n) {
        let name = ktx2::Format::new(n).map_or_else(|| f.name(), |k| format!("{k:?}"));
        return Some(PixelFormat::new(Texel::Astc(f), !f.hdr, f.srgb, name));
    }
    TABLE
        .iter()
        .find(|(k, _, _)| *k == n)
        .map(|(_, name, k)| match *k {
            Kind::P(ty, channels, norm, srgb) => {
                PixelFormat::new(Texel::Plain { ty, channels }, norm, srgb, *name)
            }
            Kind::T(t, norm, srgb) => PixelFormat::new(t, norm, srgb, *name),
            Kind::M(masks) => {
                let n = masks.iter().take_while(|&&m| m != 0).count();
                let m = Masked::new(2, &masks[..n], false)
                    .unwrap_or_else(|| unreachable!("the table's masks are valid"));
                PixelFormat::new(Texel::Masked(m), true, false, *name)
            }
        })
}

/// The name of a vkFormat number volscope reads ("R8G8B8A8_SRGB").
pub fn name(n: u32) -> Option<&'static str> {
    TABLE.iter().find(|(k, _, _)| *k == n).map(|(_, s, _)| *s)
}

/// True for BC1 formats without alpha, whose decoded alpha must read 1.
pub fn is_bc1_rgb(n: u32) -> bool {
    n == 131 || n == 132
}

/// The vkFormat for plain samples. sRGB applies to normalized u8 only.
pub fn for_plain(ty: SampleType, channels: u8, normalized: bool, srgb: bool) -> Option<u32> {
    let normalized = normalized || ty.is_float();
    let srgb = srgb && ty == SampleType::U8 && normalized;
    TABLE.iter().find_map(|(n, _, k)| match *k {
        Kind::P(t, c, nm, s)
            if t == ty && c == channels && (nm || t.is_float()) == normalized && s == srgb =>
        {
            Some(*n)
        }
        _ => None,
    })
}

/// The vkFormat of a block-compression format (BC1 with alpha, as DXGI's
/// BC1 is).
pub fn for_bc(f: BcFormat) -> u32 {
    match f {
        BcFormat::Bc1 { srgb } => 133 + srgb as u32,
        BcFormat::Bc2 { srgb } => 135 + srgb as u32,
        BcFormat::Bc3 { srgb } => 137 + srgb as u32,
        BcFormat::Bc4 { signed } => 139 + signed as u32,
        BcFormat::Bc5 { signed } => 141 + signed as u32,
        BcFormat::Bc6h { signed } => 143 + signed as u32,
        BcFormat::Bc7 { srgb } => 145 + srgb as u32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_matches_the_ktx2_crate_and_round_trips() {
        for (n, name, _) in TABLE {
            let f = ktx2::Format::new(*n).unwrap();
            assert_eq!(format!("{f:?}"), *name);
            let pf = format(*n).unwrap();
            match pf.texel {
                // A8_UNORM shares R8_UNORM's layout; the writer picks R8.
                Texel::Plain { ty, channels } if *n != 1000470001 => {
                    assert_eq!(
                        for_plain(ty, channels, pf.normalized, pf.srgb),
                        Some(*n),
                        "{name}"
                    )
                }
                Texel::Block(b) if !is_bc1_rgb(*n) => assert_eq!(for_bc(b), *n, "{name}"),
                _ => {}
            }
        }
    }
}
