//! The KTX2 writer: header, level index (level 0 first), a basic data format
//! descriptor made by the ktx2 crate for the vkFormat (so `ktx info` and
//! toktx accept it), a `KTXwriter` key, and the levels stored smallest first.

use super::vk;
use crate::formats::io::Codec;
use crate::formats::writers::no_format_for;
use crate::formats::{bc, FormatError, Result};
use crate::volume::{BcFormat, Compressed, SampleType, Volume};
use std::borrow::Cow;
use std::io::Write;

/// The vkFormat for plain samples. Vulkan has 3-channel formats of every
/// size, so nothing is padded; sRGB applies to normalized u8.
pub fn vk_format_for_samples(
    ty: SampleType,
    channels: u8,
    normalized: bool,
    srgb: bool,
) -> Option<u32> {
    vk::for_plain(ty, channels, normalized, srgb)
}

/// The vkFormat of a block-compression format (BC1 is written as
/// BC1_RGBA, which matches Direct3D's BC1).
pub fn vk_format_for_bc(f: BcFormat) -> u32 {
    vk::for_bc(f)
}

/// The vkFormat [`encode`] writes for `v`: its blocks' format when it holds
/// block-compressed data, else the format of its samples.
pub fn vk_format_for(v: &Volume) -> Option<u32> {
    match usable_blocks(v) {
        Some(c) => Some(vk::for_bc(c.format)),
        None => vk_format_for_samples(v.sample_type(), v.channels, v.normalized, v.srgb),
    }
}

/// The volume's blocks, when they fit its levels.
fn usable_blocks(v: &Volume) -> Option<&Compressed> {
    let c = v.compressed.as_ref()?;
    let fits = c.levels.len() == v.levels.len()
        && c.levels.iter().enumerate().all(|(l, b)| {
            bc::level_bytes(c.format, v.dims().mip(l as u32)) == Some(b.len() as u64)
        });
    fits.then_some(c)
}

/// The `KTXwriter` value.
pub(crate) const KTX_WRITER: &str = concat!("volscope ", env!("CARGO_PKG_VERSION"));

/// The key/value data: `KTXwriter`, then the recipe where the volume has
/// one. The spec wants the keys sorted by their bytes, which this order is
/// ('K' before 'v'), each entry padded to 4 bytes.
fn key_value_data(v: &Volume) -> Vec<u8> {
    let mut out = Vec::new();
    let recipe = v.recipe.as_ref().map(|r| r.to_json());
    let entries = std::iter::once(("KTXwriter", KTX_WRITER.to_string()))
        .chain(recipe.map(|r| (crate::volume::recipe::KEY, r)));
    for (key, value) in entries {
        let mut kv = key.as_bytes().to_vec();
        kv.push(0);
        kv.extend_from_slice(value.as_bytes());
        kv.push(0);
        out.extend_from_slice(&(kv.len() as u32).to_le_bytes());
        out.extend_from_slice(&kv);
        while !out.len().is_multiple_of(4) {
            out.push(0);
        }
    }
    out
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Encode `v` as KTX2 with all its mip levels. Volumes holding
/// block-compressed data (`v.compressed`) are written as those blocks;
/// others as their samples in the vkFormat of [`vk_format_for_samples`].
/// A depth-1 volume is written as a 3D texture of depth 1. With `zstd` each
/// level is Zstandard-supercompressed.
pub fn encode(v: &Volume, zstd: bool) -> Result<Vec<u8>> {
    encode_with(v, zstd.then_some(Codec::Zstd))
}

/// [`encode`] with a choice of supercompression (zstd or zlib; gzip is not
/// a KTX2 scheme and is refused).
pub(crate) fn encode_with(v: &Volume, codec: Option<Codec>) -> Result<Vec<u8>> {
    let scheme: u32 = match codec {
        None => 0,
        Some(Codec::Zstd) => 2,
        Some(Codec::Zlib) => 3,
        Some(c @ (Codec::Gzip | Codec::Bzip2)) => {
            return Err(FormatError::Unsupported(format!(
                "{c:?} supercompression in KTX2"
            )))
        }
    };
    let dims = v.dims();
    let (vk_number, levels, texel_bytes) = level_bytes(v)?;
    let (dfd, type_size) = dfd_for(vk_number)?;
    let kvd = key_value_data(v);

    let n = levels.len();
    let dfd_offset = 80 + 24 * n;
    let kvd_offset = dfd_offset + dfd.len();
    let mut pos = (kvd_offset + kvd.len()) as u64;
    // Level alignment: lcm(texel block size, 4), or 1 when supercompressed.
    let align = if codec.is_some() {
        1
    } else {
        texel_bytes * 4 / gcd(texel_bytes, 4)
    };
    let stored = supercompress(&levels, codec)?;
    // Smallest level first in the file; the index lists level 0 first.
    let mut index = vec![(0u64, 0u64, 0u64); n];
    for l in (0..n).rev() {
        pos = pos.div_ceil(align) * align;
        index[l] = (pos, stored[l].len() as u64, levels[l].len() as u64);
        pos += stored[l].len() as u64;
    }
    let mut out = Vec::with_capacity(pos as usize);
    out.extend_from_slice(&ktx2::MAGIC);
    for x in [
        vk_number,
        type_size,
        dims.w,
        dims.h,
        dims.d,
        0,
        1,
        n as u32,
        scheme,
        dfd_offset as u32,
        dfd.len() as u32,
        kvd_offset as u32,
        kvd.len() as u32,
    ] {
        out.extend_from_slice(&x.to_le_bytes());
    }
    out.extend_from_slice(&[0u8; 16]);
    for (o, len, un) in &index {
        for x in [o, len, un] {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    out.extend_from_slice(&dfd);
    out.extend_from_slice(&kvd);
    for l in (0..n).rev() {
        out.resize(index[l].0 as usize, 0);
        out.extend_from_slice(&stored[l]);
    }
    Ok(out)
}

/// The vkFormat, the bytes of each level and the bytes of one texel block.
type LevelBytes<'a> = (u32, Vec<Cow<'a, [u8]>>, u64);

/// The vkFormat, the bytes of each level (the blocks kept from the file,
/// else the samples) and the bytes of one texel block.
fn level_bytes(v: &Volume) -> Result<LevelBytes<'_>> {
    Ok(match usable_blocks(v) {
        Some(c) => {
            let levels = c
                .levels
                .iter()
                .map(|b| Cow::Borrowed(b.as_slice()))
                .collect();
            (vk::for_bc(c.format), levels, c.format.block_bytes() as u64)
        }
        None => {
            let ty = v.sample_type();
            let n = vk_format_for_samples(ty, v.channels, v.normalized, v.srgb)
                .ok_or_else(|| no_format_for(v, "KTX2"))?;
            let levels = v
                .levels
                .iter()
                .map(|s| Cow::Borrowed(s.as_bytes()))
                .collect();
            (n, levels, (ty.size() * v.channels as usize) as u64)
        }
    })
}

/// The data format descriptor of a vkFormat (with its total size in
/// front), and the format's type size.
fn dfd_for(vk_number: u32) -> Result<(Vec<u8>, u32)> {
    let format = ktx2::Format::new(vk_number).ok_or_else(|| FormatError::invalid("vkFormat 0"))?;
    let (basic, type_size) = ktx2::dfd::Basic::from_format(format).map_err(|e| {
        FormatError::invalid(format!("no data format descriptor for {format:?}: {e}"))
    })?;
    let block = ktx2::dfd::Block::Basic(basic).to_vec();
    let mut dfd = ((block.len() + 4) as u32).to_le_bytes().to_vec();
    dfd.extend_from_slice(&block);
    Ok((dfd, type_size))
}

/// Each level as stored: as it is, or zstd or zlib compressed.
fn supercompress<'a>(levels: &[Cow<'a, [u8]>], codec: Option<Codec>) -> Result<Vec<Cow<'a, [u8]>>> {
    Ok(match codec {
        Some(Codec::Zstd) => levels
            .iter()
            .map(|l| {
                Cow::Owned(ruzstd::encoding::compress_to_vec(
                    &l[..],
                    ruzstd::encoding::CompressionLevel::Fastest,
                ))
            })
            .collect(),
        Some(_) => levels
            .iter()
            .map(|l| {
                let mut e =
                    flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
                e.write_all(l)?;
                Ok(Cow::Owned(e.finish()?))
            })
            .collect::<Result<_>>()?,
        None => levels.to_vec(),
    })
}
