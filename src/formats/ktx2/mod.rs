//! KTX2: the reader ([`Ktx2Loader`]) and the writer ([`encode`]), plus the
//! vkFormat mapping the GPU upload shares.
//!
//! Reads 3D textures (pixelDepth > 0) and 2D ones as depth-1 volumes, in the
//! vkFormats of [`vk`], with their mip chains (level 0 is first in the level
//! index, though stored last), uncompressed or with zstd or zlib
//! supercompression. 2D arrays and cube maps are read as a stack of depth
//! slices (level 0 only); an array of 3D textures gives the volume
//! `LoadOptions::frame`. UASTC and BasisLZ/ETC1S are transcoded (see
//! [`crate::formats::uastc`] and [`crate::formats::etc1s`]).
//!
//! The ktx2 crate parses the structure once volscope has checked, in words a
//! user can act on, that the header, level index and DFD it relies on are
//! inside the file and sane (the crate panics on a DFD texel block dimension
//! of 255).

mod basislz;
pub mod vk;
mod write;

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_basislz;

pub use write::{encode, vk_format_for, vk_format_for_bc, vk_format_for_samples};

use super::dds::texel::{PixelFormat, Texel};
use super::io::{self, Codec};
use super::{FormatError, LoadOptions, Loader, Result};
use crate::volume::{Compressed, Dims, Grid, Samples, Volume};
use std::path::Path;

/// Reader for `.ktx2` files.
pub struct Ktx2Loader;

impl Loader for Ktx2Loader {
    fn name(&self) -> &'static str {
        "ktx2"
    }
    fn sniff(&self, head: &[u8]) -> bool {
        head.starts_with(&ktx2::MAGIC)
    }
    fn claims_name(&self, path: &Path) -> bool {
        path.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("ktx2"))
    }
    fn load(&self, path: &Path, opts: &LoadOptions) -> Result<Volume> {
        let bytes = io::map_file(path)?;
        load_bytes(&bytes, opts)
    }
}

const HEADER: usize = 80;
const LEVEL_ENTRY: u64 = 24;

fn u32_at(b: &[u8], off: usize) -> u32 {
    u32::from_le_bytes([b[off], b[off + 1], b[off + 2], b[off + 3]])
}
fn u64_at(b: &[u8], off: usize) -> u64 {
    u32_at(b, off) as u64 | (u32_at(b, off + 4) as u64) << 32
}

/// One entry of the level index.
#[derive(Debug, Clone, Copy)]
struct LevelEntry {
    offset: u64,
    length: u64,
    uncompressed: u64,
}

/// Check that the level index and every level it names lie inside the file.
fn level_index(b: &[u8], count: u32) -> Result<Vec<LevelEntry>> {
    let len = b.len() as u64;
    let end = HEADER as u64 + LEVEL_ENTRY * count as u64;
    if end > len {
        return Err(FormatError::Truncated {
            what: format!("KTX2 level index of {count} levels"),
            expected: end,
            actual: len,
        });
    }
    (0..count as usize)
        .map(|l| {
            let at = HEADER + 24 * l;
            let e = LevelEntry {
                offset: u64_at(b, at),
                length: u64_at(b, at + 8),
                uncompressed: u64_at(b, at + 16),
            };
            match e.offset.checked_add(e.length) {
                Some(stop) if stop <= len => Ok(e),
                stop => Err(FormatError::Truncated {
                    what: format!(
                        "KTX2 level {l} at offset {} with {} bytes",
                        e.offset, e.length
                    ),
                    expected: stop.unwrap_or(u64::MAX),
                    actual: len,
                }),
            }
        })
        .collect()
}

/// What the first basic DFD block says.
#[derive(Debug, Clone, Default)]
struct DfdBasic {
    model: u8,
    transfer: u8,
    /// Each sample's channel id (the low 4 bits of its channel type).
    channels: Vec<u8>,
}

/// Check the DFD blocks where the ktx2 crate would panic (a texel block
/// dimension byte of 255 overflows its `+ 1`), and return the first basic
/// block's colour model, transfer function and sample channels.
fn check_dfd(b: &[u8], offset: u32, length: u32) -> Result<Option<DfdBasic>> {
    let bad = |what: &str| FormatError::invalid(format!("KTX2 data format descriptor: {what}"));
    let start = offset as usize;
    let stop = start
        .checked_add(length as usize)
        .filter(|&s| s <= b.len() && length >= 4)
        .ok_or_else(|| bad("outside the file"))?;
    let mut at = start + 4;
    let mut model = None;
    while at < stop {
        if stop - at < 8 {
            return Err(bad("a block header is cut short"));
        }
        let first = u32_at(b, at);
        let size = u16::from_le_bytes([b[at + 6], b[at + 7]]) as usize;
        if size < 8 || at + size > stop {
            return Err(bad("a block size runs outside the descriptor"));
        }
        let basic = first == 0;
        if basic {
            if size < 24 {
                return Err(bad("the basic block is shorter than 24 bytes"));
            }
            if b[at + 12..at + 16].contains(&255) {
                return Err(bad("a texel block dimension of 256"));
            }
            if model.is_none() {
                model = Some(DfdBasic {
                    model: b[at + 8],
                    transfer: b[at + 10],
                    channels: (at + 24..at + size)
                        .step_by(16)
                        .filter(|s| s + 16 <= at + size)
                        .map(|s| b[s + 3] & 0x0f)
                        .collect(),
                });
            }
        }
        at += size;
    }
    Ok(model)
}

/// The volume of a 3D texture array of `layers` that `opts.frame` picks
/// (with a warning when there is more than one), or an error past the end.
fn array_layer(opts: &LoadOptions, layers: u64, warnings: &mut Vec<String>) -> Result<u64> {
    if layers <= 1 {
        return Ok(0);
    }
    if opts.frame as u64 >= layers {
        return Err(FormatError::invalid(format!(
            "volume {} asked for, but the KTX2 3D texture array has {layers}",
            opts.frame
        )));
    }
    warnings.push(format!(
        "3D texture array of {layers}: volume {} taken",
        opts.frame
    ));
    Ok(opts.frame as u64)
}

/// Colour models of transcodable universal formats.
const MODEL_ETC1S: u8 = 163;
const MODEL_UASTC: u8 = 166;

/// Read a KTX2 file held in memory, with the recipe its key/value data
/// records.
pub fn load_bytes(b: &[u8], opts: &LoadOptions) -> Result<Volume> {
    let mut v = load_texels(b, opts)?;
    if let Ok(r) = ktx2::Reader::new(b) {
        let recipe = r
            .key_value_data()
            .find(|(k, _)| *k == crate::volume::recipe::KEY)
            .and_then(|(_, value)| crate::volume::Recipe::parse_bytes(value));
        if let Some(recipe) = recipe {
            v.set_recipe(recipe);
        }
    }
    Ok(v)
}

/// The texels of a KTX2 file held in memory.
fn load_texels(b: &[u8], opts: &LoadOptions) -> Result<Volume> {
    let h = read_header(b)?;
    let scheme = h.supercompression_scheme.map_or(0, |s| s.value());
    let vk_number = h.format.map_or(0, |f| f.value());
    let entries = level_index(b, h.level_count.max(1))?;
    let dfd = check_dfd(b, h.index.dfd_byte_offset, h.index.dfd_byte_length)?;
    if scheme == 1 {
        return match dfd {
            Some(d) if d.model == MODEL_ETC1S && vk_number == 0 => {
                basislz::load(b, &h, &entries, &d, opts)
            }
            _ => Err(FormatError::invalid(
                "KTX2 BasisLZ supercompression needs vkFormat 0 and the ETC1S colour model (163) in its DFD",
            )),
        };
    }
    let fmt = pixel_format(b, vk_number, dfd.as_ref().map(|d| d.model))?;
    let codec = match scheme {
        0 => None,
        2 => Some(Codec::Zstd),
        3 => Some(Codec::Zlib),
        s => {
            return Err(FormatError::Unsupported(format!(
                "KTX2 supercompression scheme {s}"
            )))
        }
    };
    let shape = Shape::of(&h, &fmt)?;
    let mut warnings = Vec::new();
    let plan = Plan::new(&shape, &fmt, entries.len(), codec, opts, &mut warnings)?;
    check_levels(&plan, &shape, &fmt, &entries, opts)?;
    let (levels, blocks) = read_levels(b, &plan, &shape, &fmt, &entries, opts, vk_number)?;
    build(fmt, plan.dims, levels, blocks, warnings, vk_number)
}

/// The fixed-size header, parsed once it is known to be in the file.
fn read_header(b: &[u8]) -> Result<ktx2::Header> {
    if !b.starts_with(&ktx2::MAGIC) {
        return Err(FormatError::Incompatible("KTX2"));
    }
    let head: &[u8; HEADER] =
        b.get(..HEADER)
            .and_then(|h| h.try_into().ok())
            .ok_or(FormatError::Truncated {
                what: "KTX2 header".into(),
                expected: HEADER as u64,
                actual: b.len() as u64,
            })?;
    ktx2::Header::from_bytes(head).map_err(|e| FormatError::invalid(format!("KTX2 header: {e}")))
}

/// The texel format: the vkFormat, or UASTC where vkFormat is 0 and the
/// DFD's colour model names it. The crate re-checks the whole structure
/// first; its errors are structural.
fn pixel_format(b: &[u8], vk_number: u32, model: Option<u8>) -> Result<PixelFormat> {
    if vk_number == 0 && model != Some(MODEL_UASTC) {
        return Err(match model {
            Some(MODEL_ETC1S) => {
                FormatError::invalid("KTX2 ETC1S colour model without BasisLZ supercompression")
            }
            _ => FormatError::Unsupported(
                "KTX2 with VK_FORMAT_UNDEFINED and no universal format".into(),
            ),
        });
    }
    ktx2::Reader::new(b).map_err(|e| FormatError::invalid(format!("KTX2 structure: {e}")))?;
    let uastc = (vk_number == 0).then(|| PixelFormat::new(Texel::Uastc, true, false, "UASTC 4x4"));
    uastc.or_else(|| vk::format(vk_number)).ok_or_else(|| {
        FormatError::Unsupported(format!(
            "KTX2 vkFormat {vk_number} (volscope reads R/RG/RGB/RGBA of 8, 16 and 32 bits, the packed 16- and 32-bit formats, BC1-BC7 and ASTC)"
        ))
    })
}

/// What the header says the texture is: a volume or 2D, its faces and
/// layers, and the size of level 0.
struct Shape {
    volume: bool,
    layers: u32,
    base: Dims,
    kind: &'static str,
}

impl Shape {
    fn of(h: &ktx2::Header, fmt: &PixelFormat) -> Result<Shape> {
        let w = h.pixel_width;
        if h.pixel_height == 0 && h.pixel_depth > 0 {
            return Err(FormatError::invalid(format!(
                "KTX2 3D texture {w}x0x{}: height 0",
                h.pixel_depth
            )));
        }
        let volume = h.pixel_depth > 0;
        if let Texel::Astc(f) = fmt.texel {
            if f.block[2] > 1 && !volume {
                return Err(FormatError::invalid(format!(
                    "KTX2 pixelDepth is 0, but {} has 3D blocks: only a 3D texture can use them",
                    fmt.name
                )));
            }
        }
        let faces = h.face_count;
        if faces != 1 && faces != 6 {
            return Err(FormatError::invalid(format!(
                "KTX2 face count {faces} (1 or 6 expected)"
            )));
        }
        if volume && faces == 6 {
            return Err(FormatError::invalid("KTX2 3D texture with 6 cube faces"));
        }
        let layers = h.layer_count.max(1).checked_mul(faces).ok_or_else(|| {
            FormatError::invalid(format!(
                "KTX2 {} layers of {faces} faces overflow",
                h.layer_count
            ))
        })?;
        let kind = if volume {
            "3D texture"
        } else if faces == 6 {
            "cube map"
        } else if layers > 1 {
            "2D texture array"
        } else {
            "2D texture"
        };
        Ok(Shape {
            volume,
            layers,
            base: Dims::new(w, h.pixel_height.max(1), h.pixel_depth.max(1)),
            kind,
        })
    }

    fn overflow(&self, fmt: &PixelFormat) -> FormatError {
        FormatError::invalid(format!("KTX2 {} {} overflows", fmt.name, self.base))
    }

    fn what(&self, fmt: &PixelFormat, l: usize) -> String {
        format!("KTX2 {} {} {} level {l}", self.kind, self.base, fmt.name)
    }
}

/// Which levels are read into what: the volume's dims, the levels used,
/// the layer taken (None: every surface, as depth slices), and the bytes
/// of one surface and of the whole of each level, and how levels are
/// supercompressed.
struct Plan {
    dims: Dims,
    codec: Option<Codec>,
    used: usize,
    layer: Option<u64>,
    surface: Vec<u64>,
    whole: Vec<u64>,
}

impl Plan {
    fn new(
        shape: &Shape,
        fmt: &PixelFormat,
        entries: usize,
        codec: Option<Codec>,
        opts: &LoadOptions,
        warnings: &mut Vec<String>,
    ) -> Result<Plan> {
        let (base, kind, layers) = (shape.base, shape.kind, shape.layers);
        let full = base.full_mip_count();
        let n_levels = if entries as u32 > full {
            warnings.push(format!(
                "header claims {entries} mip levels; {base} has at most {full}, so {full} were read"
            ));
            full
        } else {
            entries as u32
        };
        let surface: Vec<u64> = (0..n_levels)
            .map(|l| {
                fmt.texel
                    .level_bytes(base.mip(l))
                    .ok_or_else(|| shape.overflow(fmt))
            })
            .collect::<Result<_>>()?;
        let (dims, used, layer) = if !shape.volume && layers > 1 {
            warnings.push(if n_levels > 1 {
                format!("{kind} of {layers} surfaces read as {layers} depth slices; its {n_levels} mip levels were dropped")
            } else {
                format!("{kind} of {layers} surfaces read as {layers} depth slices")
            });
            (Dims::new(base.w, base.h, layers), 1, None)
        } else {
            let layer = array_layer(opts, layers as u64, warnings)?;
            (base, n_levels as usize, Some(layer))
        };
        let whole: Vec<u64> = surface
            .iter()
            .map(|s| {
                s.checked_mul(layers as u64)
                    .ok_or_else(|| shape.overflow(fmt))
            })
            .collect::<Result<_>>()?;
        Ok(Plan {
            dims,
            codec,
            used,
            layer,
            surface,
            whole,
        })
    }
}

/// Memory (decoded levels, blocks kept, and one decompressed level at a
/// time) within the cap, and uncompressed levels as long as they must be.
fn check_levels(
    plan: &Plan,
    shape: &Shape,
    fmt: &PixelFormat,
    entries: &[LevelEntry],
    opts: &LoadOptions,
) -> Result<()> {
    let codec = plan.codec;
    let mut need = 0u64;
    for l in 0..plan.used as u32 {
        let ld = plan.dims.mip(l);
        let mut add = fmt.texel.decoded_bytes(ld);
        if let Texel::Block(_) = fmt.texel {
            add = add.and_then(|a| a.checked_add(fmt.texel.level_bytes(ld)?));
        }
        need = add
            .and_then(|a| need.checked_add(a))
            .ok_or_else(|| shape.overflow(fmt))?;
    }
    if codec.is_none() {
        let levels = entries.iter().zip(&plan.whole).take(plan.used);
        for (l, (e, &whole)) in levels.enumerate() {
            if e.length < whole {
                return Err(FormatError::Truncated {
                    what: shape.what(fmt, l),
                    expected: whole,
                    actual: e.length,
                });
            }
        }
    }
    let biggest = plan.whole[..plan.used].iter().copied().max().unwrap_or(0);
    opts.check_size(
        || format!("KTX2 {} {} {}", shape.kind, shape.base, fmt.name),
        need.checked_add(if codec.is_some() { biggest } else { 0 }),
    )?;
    Ok(())
}

/// Each level used, decompressed and decoded, with its blocks where the
/// format is block-compressed (kept for the GPU).
fn read_levels(
    b: &[u8],
    plan: &Plan,
    shape: &Shape,
    fmt: &PixelFormat,
    entries: &[LevelEntry],
    opts: &LoadOptions,
    vk_number: u32,
) -> Result<(Vec<Samples>, Vec<Vec<u8>>)> {
    let mut levels: Vec<Samples> = Vec::with_capacity(plan.used);
    let mut blocks = Vec::new();
    for (l, &e) in entries.iter().enumerate().take(plan.used) {
        let expected = plan.whole[l];
        let stored = &b[e.offset as usize..(e.offset + e.length) as usize];
        let data: std::borrow::Cow<'_, [u8]> = match plan.codec {
            Some(c) => {
                if e.uncompressed != expected {
                    return Err(FormatError::invalid(format!(
                        "{}: the level index says {} bytes uncompressed; the format needs {expected}",
                        shape.what(fmt, l),
                        e.uncompressed
                    )));
                }
                io::decompress(c, stored, opts.max_bytes, Some(expected))?.into()
            }
            None => {
                if e.length < expected {
                    return Err(FormatError::Truncated {
                        what: shape.what(fmt, l),
                        expected,
                        actual: e.length,
                    });
                }
                stored.into()
            }
        };
        let raw: &[u8] = match plan.layer {
            Some(k) => {
                let s = plan.surface[l];
                &data[(k * s) as usize..((k + 1) * s) as usize]
            }
            None => &data[..expected as usize],
        };
        let mut s = fmt.texel.decode(raw, plan.dims.mip(l as u32))?;
        if vk::is_bc1_rgb(vk_number) {
            if let Samples::U8(v) = &mut s {
                v.iter_mut().skip(3).step_by(4).for_each(|a| *a = 255);
            }
        }
        levels.push(s);
        if let Texel::Block(_) = fmt.texel {
            blocks.push(raw.to_vec());
        }
    }
    Ok((levels, blocks))
}

fn build(
    fmt: PixelFormat,
    dims: Dims,
    levels: Vec<Samples>,
    blocks: Vec<Vec<u8>>,
    warnings: Vec<String>,
    vk_number: u32,
) -> Result<Volume> {
    let mut v = Volume::with_levels(Grid::unit(dims), fmt.texel.channels(), levels)?;
    v.normalized = fmt.normalized && !fmt.texel.decoded_type().is_float();
    v.srgb = fmt.srgb;
    v.format = "ktx2".into();
    if let Texel::Block(f) = fmt.texel {
        v.compressed = Some(Compressed {
            format: f,
            levels: blocks,
        });
    }
    v.metadata
        .push(("pixel format".into(), format!("{} ({vk_number})", fmt.name)));
    v.warnings = warnings;
    Ok(v)
}
