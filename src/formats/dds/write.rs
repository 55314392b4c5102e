//! The DDS writer: a DX10 header with TEXTURE3D, all mip levels present.

use super::dxgi;
use super::header::{caps, caps2, dim, flags, pf, Dx10, Header, PixelFormat};
use super::texel::pad_rgb_to_rgba;
use crate::formats::writers::no_format_for;
use crate::formats::{bc, Result};
use crate::volume::{BcFormat, ChannelSemantics, SampleType, Volume};
use std::borrow::Cow;

/// The DXGI format for plain samples, and whether 3 channels must be padded
/// to 4 to get it. DXGI has no 3-channel 8- or 16-bit formats, so RGB of
/// those types maps to the RGBA format (the writer adds an opaque alpha);
/// 3 × f32 has R32G32B32_FLOAT. One- and two-channel sRGB u8 have no DXGI
/// format either and map to UNORM (the sRGB flag is not kept).
pub fn dxgi_for_samples(
    ty: SampleType,
    channels: u8,
    normalized: bool,
    srgb: bool,
) -> Option<(u32, bool)> {
    let exact = |c: u8| {
        dxgi::for_plain(ty, c, normalized, srgb)
            .or_else(|| dxgi::for_plain(ty, c, normalized, false))
    };
    match exact(channels) {
        Some(n) => Some((n, false)),
        None if channels == 3 => exact(4).map(|n| (n, true)),
        None => None,
    }
}

/// The DXGI format of a block-compression format.
pub fn dxgi_for_bc(f: BcFormat) -> u32 {
    dxgi::for_bc(f)
}

/// The DXGI format [`encode`] writes for `v` without block compression.
pub fn dxgi_for(v: &Volume) -> Option<u32> {
    dxgi_for_samples(v.sample_type(), v.channels, v.normalized, v.srgb).map(|(n, _)| n)
}

/// The sRGB form of a colour BC format when the volume is sRGB.
fn with_srgb(f: BcFormat, srgb: bool) -> BcFormat {
    match f {
        BcFormat::Bc1 { srgb: s } => BcFormat::Bc1 { srgb: s || srgb },
        BcFormat::Bc2 { srgb: s } => BcFormat::Bc2 { srgb: s || srgb },
        BcFormat::Bc3 { srgb: s } => BcFormat::Bc3 { srgb: s || srgb },
        BcFormat::Bc7 { srgb: s } => BcFormat::Bc7 { srgb: s || srgb },
        other => other,
    }
}

/// The block-compressed levels of `v` in format `f`: the volume's own
/// blocks when it was loaded with exactly these, else encoded now.
pub(crate) fn bc_levels(v: &Volume, f: BcFormat) -> Result<Vec<Cow<'_, [u8]>>> {
    let dims = v.dims();
    if let Some(c) = &v.compressed {
        let fits = c.format == f
            && c.levels.len() == v.levels.len()
            && c.levels
                .iter()
                .enumerate()
                .all(|(l, b)| bc::level_bytes(f, dims.mip(l as u32)) == Some(b.len() as u64));
        if fits {
            return Ok(c
                .levels
                .iter()
                .map(|b| Cow::Borrowed(b.as_slice()))
                .collect());
        }
    }
    let perceptual = v.semantics == ChannelSemantics::ColourOpacity && v.channels >= 3;
    v.levels
        .iter()
        .enumerate()
        .map(|(l, s)| {
            bc::encode(
                f,
                s,
                dims.mip(l as u32),
                v.channels,
                v.normalized,
                perceptual,
            )
            .map(Cow::Owned)
        })
        .collect()
}

/// Encode `v` as a DDS file: DX10 header, TEXTURE3D (also for depth 1), all
/// mip levels.
///
/// Without `bc` the samples are written as they are, in the DXGI format of
/// [`dxgi_for_samples`]; RGB volumes of 8- or 16-bit samples are padded to
/// RGBA with A = 1, since DXGI has no such 3-channel formats. With `bc`
/// (BC1-BC5) every level is encoded slice by slice; colour formats take the
/// sRGB variant when the volume is sRGB. If the volume was loaded with
/// blocks of that same format they are written unchanged (this is also the
/// only way BC6H and BC7 are written).
pub fn encode(v: &Volume, bc: Option<BcFormat>) -> Result<Vec<u8>> {
    let dims = v.dims();
    let n = v.levels.len() as u32;
    let (format, payload, pitch): (u32, Vec<Cow<'_, [u8]>>, u64) = match bc {
        Some(f) => {
            let f = with_srgb(f, v.srgb);
            let slice =
                bc::level_bytes(f, crate::volume::Dims::new(dims.w, dims.h, 1)).unwrap_or(u64::MAX);
            (dxgi::for_bc(f), bc_levels(v, f)?, slice)
        }
        None => {
            let ty = v.sample_type();
            let (format, pad) = dxgi_for_samples(ty, v.channels, v.normalized, v.srgb)
                .ok_or_else(|| no_format_for(v, "DDS"))?;
            let levels = v
                .levels
                .iter()
                .map(|s| {
                    if pad {
                        Cow::Owned(pad_rgb_to_rgba(s, v.normalized).as_bytes().to_vec())
                    } else {
                        Cow::Borrowed(s.as_bytes())
                    }
                })
                .collect();
            let texel = ty.size() as u64 * if pad { 4 } else { v.channels as u64 };
            (format, levels, dims.w as u64 * texel)
        }
    };
    let mut fl = flags::CAPS | flags::HEIGHT | flags::WIDTH | flags::PIXELFORMAT | flags::DEPTH;
    fl |= if bc.is_some() {
        flags::LINEARSIZE
    } else {
        flags::PITCH
    };
    let mut cp = caps::TEXTURE | caps::COMPLEX;
    if n > 1 {
        fl |= flags::MIPMAPCOUNT;
        cp |= caps::MIPMAP;
    }
    let h = Header {
        flags: fl,
        height: dims.h,
        width: dims.w,
        pitch: pitch.min(u32::MAX as u64) as u32,
        depth: dims.d,
        mip_count: n,
        pf: PixelFormat {
            flags: pf::FOURCC,
            fourcc: *b"DX10",
            bits: 0,
            masks: [0; 4],
        },
        caps: cp,
        caps2: caps2::VOLUME,
        dx10: Some(Dx10 {
            format,
            dimension: dim::TEXTURE3D,
            misc: 0,
            array_size: 1,
            misc2: 0,
        }),
    };
    let body: usize = payload.iter().map(|p| p.len()).sum();
    let mut out = Vec::with_capacity(super::header::DX10_LEN + body);
    h.write(&mut out);
    for p in &payload {
        out.extend_from_slice(p);
    }
    Ok(out)
}
