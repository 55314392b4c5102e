//! ETC1S in KTX2 (BasisLZ supercompression, colour model 163), decoded to
//! RGBA8.
//!
//! BasisLZ keeps one endpoint codebook, one selector codebook and one set of
//! Huffman tables for the whole file (the supercompression global data) and
//! one or two compressed slices per image. Those are exactly the pieces of a
//! `.basis` file, whose transcoder the `basis-universal` crate binds; its
//! KTX2 transcoder is not bound. So volscope lays the KTX2 pieces out as a
//! `.basis` file in memory (header, slice descriptions, codebooks, tables,
//! the level's slices) and lets Binomial's transcoder decode that. Nothing
//! of ETC1S itself is reimplemented here.
//!
//! Images are ordered as the KTX2 specification lists them in the global
//! data: level 0 first; within a level, layer, then face, then z slice.

use super::{FormatError, Result};
use basis_universal::transcoding::{TranscodeParameters, Transcoder, TranscoderTextureFormat};

/// Bytes of the BasisLZ global data header (KTX2 §3.10.2).
const GLOBAL_HEADER: usize = 20;
/// Bytes of one image description in the global data.
const IMAGE_DESC: usize = 20;
/// Bytes of a `.basis` file header (version 0x13) and one slice description.
const BASIS_HEADER: usize = 77;
const BASIS_SLICE: usize = 23;

/// The DFD channel ids of ETC1S samples.
const CHANNEL_RRR: u8 = 3;
const CHANNEL_GGG: u8 = 4;

/// What the DFD's samples say the slices hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Etc1sChannels {
    /// RGB, alpha 255.
    Rgb,
    /// RGB and an alpha slice.
    Rgba,
    /// One channel (RRR).
    R,
    /// Two channels, the second in the alpha slice (RRR + GGG).
    Rg,
}

impl Etc1sChannels {
    /// From the channel ids of the DFD's samples, in order.
    pub fn from_samples(ids: &[u8]) -> Result<Self> {
        match ids {
            [0] => Ok(Self::Rgb),
            [0, 15] => Ok(Self::Rgba),
            [CHANNEL_RRR] => Ok(Self::R),
            [CHANNEL_RRR, CHANNEL_GGG] => Ok(Self::Rg),
            _ => Err(FormatError::invalid(format!(
                "KTX2 ETC1S DFD with sample channels {ids:?} (RGB, RGB+AAA, RRR or RRR+GGG expected)"
            ))),
        }
    }
    pub fn channels(self) -> u8 {
        match self {
            Self::R => 1,
            Self::Rg => 2,
            Self::Rgb | Self::Rgba => 4,
        }
    }
    fn has_alpha_slice(self) -> bool {
        matches!(self, Self::Rgba | Self::Rg)
    }
}

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}
fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

/// One image's slices, as offsets into its level's data.
#[derive(Debug, Clone, Copy)]
struct ImageDesc {
    rgb: (u32, u32),
    alpha: (u32, u32),
}

/// The parsed global data: codebooks and tables (borrowed) and the image
/// descriptions.
pub struct GlobalData<'a> {
    endpoint_count: u16,
    selector_count: u16,
    endpoints: &'a [u8],
    selectors: &'a [u8],
    tables: &'a [u8],
    images: Vec<ImageDesc>,
}

impl<'a> GlobalData<'a> {
    /// Parse `sgd`, which must describe `image_count` images.
    pub fn parse(sgd: &'a [u8], image_count: usize) -> Result<Self> {
        let bad = |what: String| FormatError::invalid(format!("KTX2 BasisLZ global data: {what}"));
        if sgd.len() < GLOBAL_HEADER {
            return Err(bad(format!("{} bytes, shorter than its header", sgd.len())));
        }
        let endpoint_count = u16_at(sgd, 0);
        let selector_count = u16_at(sgd, 2);
        let lens = [4, 8, 12, 16].map(|at| u32_at(sgd, at) as u64);
        if endpoint_count == 0 || selector_count == 0 {
            return Err(bad("no endpoints or no selectors".into()));
        }
        if lens[..3].contains(&0) {
            return Err(bad("an empty codebook or table".into()));
        }
        let descs = IMAGE_DESC as u64 * image_count as u64;
        let need = GLOBAL_HEADER as u64 + descs + lens.iter().sum::<u64>();
        if need > sgd.len() as u64 {
            return Err(bad(format!(
                "{} images and codebooks need {need} bytes; it has {}",
                image_count,
                sgd.len()
            )));
        }
        let images = (0..image_count)
            .map(|i| {
                let at = GLOBAL_HEADER + IMAGE_DESC * i;
                ImageDesc {
                    rgb: (u32_at(sgd, at + 4), u32_at(sgd, at + 8)),
                    alpha: (u32_at(sgd, at + 12), u32_at(sgd, at + 16)),
                }
            })
            .collect();
        let mut at = GLOBAL_HEADER + descs as usize;
        let mut take = |n: u64| {
            let s = &sgd[at..at + n as usize];
            at += n as usize;
            s
        };
        Ok(Self {
            endpoint_count,
            selector_count,
            endpoints: take(lens[0]),
            selectors: take(lens[1]),
            tables: take(lens[2]),
            images,
        })
    }
}

/// One level to decode: its stored bytes, size, and which images of the
/// global data are its slices.
pub struct Level<'a> {
    pub data: &'a [u8],
    pub width: u32,
    pub height: u32,
    pub first_image: usize,
    pub images: usize,
}

/// Decode the images of one level to RGBA8 (or R8 / RG8 per `channels`),
/// slice after slice.
pub fn decode_level(g: &GlobalData, level: &Level, channels: Etc1sChannels) -> Result<Vec<u8>> {
    let file = basis_file(g, level, channels)?;
    let mut t = Transcoder::new();
    t.prepare_transcoding(&file).map_err(|()| {
        FormatError::invalid("KTX2 BasisLZ: the codebooks or Huffman tables do not decode")
    })?;
    let texels = level.width as usize * level.height as usize;
    let per = channels.channels() as usize;
    let mut out = Vec::with_capacity(texels * per * level.images);
    for i in 0..level.images {
        let rgba = t
            .transcode_image_level(
                &file,
                TranscoderTextureFormat::RGBA32,
                TranscodeParameters {
                    image_index: i as u32,
                    level_index: 0,
                    ..Default::default()
                },
            )
            .map_err(|e| {
                FormatError::invalid(format!(
                    "KTX2 BasisLZ image {} does not transcode: {e:?}",
                    level.first_image + i
                ))
            })?;
        if rgba.len() < texels * 4 {
            return Err(FormatError::invalid(format!(
                "KTX2 BasisLZ image {} transcoded to {} bytes, not {}",
                level.first_image + i,
                rgba.len(),
                texels * 4
            )));
        }
        match channels {
            Etc1sChannels::Rgb | Etc1sChannels::Rgba => out.extend_from_slice(&rgba[..texels * 4]),
            Etc1sChannels::R => out.extend(rgba.chunks_exact(4).take(texels).map(|p| p[0])),
            Etc1sChannels::Rg => {
                out.extend(rgba.chunks_exact(4).take(texels).flat_map(|p| [p[0], p[3]]))
            }
        }
    }
    t.end_transcoding();
    Ok(out)
}

/// Lay one level out as a `.basis` file: header, a slice description per
/// slice, the codebooks and tables, then the level's bytes. Slice offsets
/// in KTX2 are from the level's start; in `.basis` from the file's.
fn basis_file(g: &GlobalData, level: &Level, channels: Etc1sChannels) -> Result<Vec<u8>> {
    let bad = |what: String| FormatError::invalid(format!("KTX2 BasisLZ: {what}"));
    let descs = g
        .images
        .get(level.first_image..level.first_image + level.images)
        .ok_or_else(|| {
            bad(format!(
                "the global data lacks images {}..",
                level.first_image
            ))
        })?;
    let alpha = channels.has_alpha_slice();
    let (w, h) = (level.width, level.height);
    if w > u16::MAX as u32 || h > u16::MAX as u32 {
        return Err(bad(format!("a {w}x{h} slice is larger than ETC1S allows")));
    }
    let slice_count = level.images * if alpha { 2 } else { 1 };
    let cb_max = (1u64 << 24) - 1;
    if g.endpoints.len() as u64 > cb_max || g.selectors.len() as u64 > cb_max {
        return Err(bad("a codebook larger than 16 MiB".into()));
    }
    let slices_at = BASIS_HEADER;
    let endpoints_at = slices_at + BASIS_SLICE * slice_count;
    let selectors_at = endpoints_at + g.endpoints.len();
    let tables_at = selectors_at + g.selectors.len();
    let data_at = tables_at + g.tables.len();
    let total = data_at + level.data.len();
    if total > u32::MAX as usize {
        return Err(bad("a level larger than 4 GiB".into()));
    }
    let mut f = Vec::with_capacity(total);
    let put = |f: &mut Vec<u8>, v: u64, n: usize| f.extend_from_slice(&v.to_le_bytes()[..n]);
    put(&mut f, 0x4273, 2); // "sB"
    put(&mut f, 0x13, 2); // version
    put(&mut f, BASIS_HEADER as u64, 2);
    put(&mut f, 0, 2); // header CRC16: not checked by the transcoder's validation
    put(&mut f, (total - BASIS_HEADER) as u64, 4);
    put(&mut f, 0, 2); // data CRC16
    put(&mut f, slice_count as u64, 3);
    put(&mut f, level.images as u64, 3);
    put(&mut f, 0, 1); // ETC1S
    put(&mut f, 1 | if alpha { 4 } else { 0 }, 2); // ETC1S, has alpha slices
    put(&mut f, 1, 1); // 2D array: every image the same size
    put(&mut f, 0, 3); // us per frame
    put(&mut f, 0, 4); // reserved
    put(&mut f, 0, 8); // user data
    put(&mut f, g.endpoint_count as u64, 2);
    put(&mut f, endpoints_at as u64, 4);
    put(&mut f, g.endpoints.len() as u64, 3);
    put(&mut f, g.selector_count as u64, 2);
    put(&mut f, selectors_at as u64, 4);
    put(&mut f, g.selectors.len() as u64, 3);
    put(&mut f, tables_at as u64, 4);
    put(&mut f, g.tables.len() as u64, 4);
    put(&mut f, slices_at as u64, 4);
    put(&mut f, 0, 8); // extended data
    debug_assert_eq!(f.len(), BASIS_HEADER);
    let stored = level.data.len() as u64;
    for (i, d) in descs.iter().enumerate() {
        let image = level.first_image + i;
        let mut parts = vec![(d.rgb, 0u64)];
        if alpha {
            if d.alpha.1 == 0 {
                return Err(bad(format!("image {image} has no alpha slice")));
            }
            parts.push((d.alpha, 1));
        }
        for ((ofs, len), flags) in parts {
            if len == 0 || ofs as u64 + len as u64 > stored {
                return Err(bad(format!(
                    "image {image}: a slice of {len} bytes at {ofs} lies outside its level of {stored} bytes"
                )));
            }
            put(&mut f, i as u64, 3);
            put(&mut f, 0, 1); // level
            put(&mut f, flags, 1);
            put(&mut f, w as u64, 2);
            put(&mut f, h as u64, 2);
            put(&mut f, w.div_ceil(4) as u64, 2);
            put(&mut f, h.div_ceil(4) as u64, 2);
            put(&mut f, (data_at as u64) + ofs as u64, 4);
            put(&mut f, len as u64, 4);
            put(&mut f, 0, 2); // slice CRC16
        }
    }
    f.extend_from_slice(g.endpoints);
    f.extend_from_slice(g.selectors);
    f.extend_from_slice(g.tables);
    f.extend_from_slice(level.data);
    Ok(f)
}
