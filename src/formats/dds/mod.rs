//! DirectDraw Surface (DDS): the reader ([`DdsLoader`]) and the writer
//! ([`encode`]), plus the DXGI mapping the GPU upload shares.
//!
//! Reads volume textures with the legacy header (DDSCAPS2_VOLUME) and with
//! the DX10 header (TEXTURE3D), plain 2D textures as depth-1 volumes, and
//! their mip chains (every axis halving, depth too) into `Volume::levels`.
//! 2D texture arrays and cube maps are read as a stack of depth slices
//! (level 0 only); a 3D texture array gives the volume `LoadOptions::frame`.
//! Block-compressed data is decoded on the CPU (see [`super::bc`]) and the
//! original blocks are kept in `Volume::compressed` for direct upload.
//!
//! The header is parsed by hand ([`header`]) rather than through ddsfile,
//! which reads the whole file into a second buffer and drops the number of an
//! unknown DXGI format before it can be reported.

pub mod dxgi;
pub mod header;
pub mod legacy;
pub mod texel;
mod write;

#[cfg(test)]
pub(crate) mod tests;

pub use write::{dxgi_for, dxgi_for_bc, dxgi_for_samples, encode};

use super::{io, FormatError, LoadOptions, Loader, Result};
use crate::volume::{Compressed, Dims, Grid, Samples, Volume};
use header::{caps2, dim, flags, Header, MISC_TEXTURECUBE};
use std::path::Path;
use texel::{PixelFormat, Texel};

/// Reader for `.dds` files.
pub struct DdsLoader;

impl Loader for DdsLoader {
    fn name(&self) -> &'static str {
        "dds"
    }
    fn sniff(&self, head: &[u8]) -> bool {
        head.starts_with(header::MAGIC)
    }
    fn claims_name(&self, path: &Path) -> bool {
        path.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("dds"))
    }
    fn load(&self, path: &Path, opts: &LoadOptions) -> Result<Volume> {
        let bytes = io::map_file(path)?;
        load_bytes(&bytes, opts)
    }
}

/// How the file's surfaces are arranged.
struct Shape {
    /// Size of level 0 of one surface.
    dims: Dims,
    /// Surfaces (array elements × cube faces), each with its own mip chain.
    layers: u32,
    /// The surfaces are volumes (else 2D images).
    volume: bool,
    /// Words for messages ("3D texture", "cube map").
    kind: &'static str,
}

fn shape(h: &Header) -> Result<Shape> {
    let (w, ht) = (h.width, h.height);
    if w == 0 || ht == 0 {
        return Err(FormatError::invalid(format!(
            "DDS header says {w}x{ht}: a zero axis"
        )));
    }
    // Writers that leave every optional field 0 (Magnum's zero-fields
    // fixtures) mean one slice, as Direct3D and Magnum read them.
    let volume_depth = h.depth.max(1);
    match h.dx10 {
        Some(mut x) => {
            // Pillow writes 0 for a single texture; Direct3D means 1.
            x.array_size = x.array_size.max(1);
            match x.dimension {
                dim::TEXTURE3D => Ok(Shape {
                    dims: Dims::new(w, ht, volume_depth),
                    layers: x.array_size,
                    volume: true,
                    kind: "3D texture",
                }),
                dim::TEXTURE2D | dim::TEXTURE1D => {
                    let cube = x.misc & MISC_TEXTURECUBE != 0;
                    let layers = if cube {
                        x.array_size.checked_mul(6).ok_or_else(|| {
                            FormatError::invalid(format!(
                                "DDS cube array of {} cubes overflows",
                                x.array_size
                            ))
                        })?
                    } else {
                        x.array_size
                    };
                    Ok(Shape {
                        dims: Dims::new(w, ht, 1),
                        layers,
                        volume: false,
                        kind: if cube { "cube map" } else { "2D texture array" },
                    })
                }
                d => Err(FormatError::invalid(format!(
                    "DDS DX10 resource dimension {d} (2, 3 or 4 expected)"
                ))),
            }
        }
        None => {
            if h.caps2 & caps2::VOLUME != 0 && h.caps2 & caps2::CUBEMAP != 0 {
                return Err(FormatError::invalid(
                    "DDS caps2 says both volume texture and cube map",
                ));
            }
            if h.caps2 & caps2::VOLUME != 0 || (h.flags & flags::DEPTH != 0 && h.depth > 1) {
                Ok(Shape {
                    dims: Dims::new(w, ht, volume_depth),
                    layers: 1,
                    volume: true,
                    kind: "3D texture",
                })
            } else if h.caps2 & caps2::CUBEMAP != 0 {
                let faces = (h.caps2 & caps2::CUBEMAP_FACES).count_ones();
                if faces == 0 {
                    return Err(FormatError::invalid("DDS cube map with no faces"));
                }
                Ok(Shape {
                    dims: Dims::new(w, ht, 1),
                    layers: faces,
                    volume: false,
                    kind: "cube map",
                })
            } else {
                Ok(Shape {
                    dims: Dims::new(w, ht, 1),
                    layers: 1,
                    volume: false,
                    kind: "2D texture",
                })
            }
        }
    }
}

fn pixel_format(h: &Header, warnings: &mut Vec<String>) -> Result<PixelFormat> {
    let Some(x) = h.dx10 else {
        return legacy::format(&h.pf, warnings);
    };
    if let Some(f) = dxgi::format(x.format) {
        return Ok(f);
    }
    if let Some(f) = dxgi::typeless(x.format).and_then(|(name, typed)| {
        let f = dxgi::format(typed)?;
        warnings.push(format!("{name} is typeless; read as {}", f.name));
        Some(f)
    }) {
        return Ok(f);
    }
    Err(FormatError::Unsupported(format!(
        "DDS DXGI format {} (volscope reads R8/R16/R32F, RG and RGBA of 8, 16 and 32 bits, R10G10B10A2, R11G11B10F and BC1-BC7)",
        x.format
    )))
}

/// Read a DDS file held in memory.
pub fn load_bytes(b: &[u8], opts: &LoadOptions) -> Result<Volume> {
    let (h, data_off) = Header::parse(b)?;
    let mut warnings = Vec::new();
    let fmt = pixel_format(&h, &mut warnings)?;
    let sh = shape(&h)?;
    if sh.volume && h.depth == 0 {
        warnings.push("the header says depth 0: read as one slice".into());
    }
    let sizes = Sizes::of(&sh, &fmt, h.mip_count, &mut warnings)?;
    let what = || sizes.describe(&sh, &fmt);
    let avail = (b.len() - data_off) as u64;
    if avail < sizes.total {
        return Err(FormatError::Truncated {
            what: what(),
            expected: sizes.total,
            actual: avail,
        });
    }
    if avail > sizes.total {
        warnings.push(format!(
            "{} bytes after the image data were ignored",
            avail - sizes.total
        ));
    }
    let (dims, parts) = chosen_parts(&sh, &sizes, opts, &mut warnings)?;
    // Memory: decoded levels, plus the blocks kept for upload.
    let mut need = 0u64;
    for l in 0..parts.len() as u32 {
        let ld = dims.mip(l);
        need = fmt
            .texel
            .decoded_bytes(ld)
            .and_then(|x| need.checked_add(x))
            .ok_or_else(|| overflow(&sh, &fmt))?;
        if let Texel::Block(_) = fmt.texel {
            need = fmt
                .texel
                .level_bytes(ld)
                .and_then(|x| need.checked_add(x))
                .ok_or_else(|| overflow(&sh, &fmt))?;
        }
    }
    opts.check_size(what, Some(need))?;
    let (levels, blocks) = read_parts(&b[data_off..], &parts, &fmt, dims)?;
    finish(&h, fmt, dims, levels, blocks, warnings)
}

fn overflow(sh: &Shape, fmt: &PixelFormat) -> FormatError {
    FormatError::invalid(format!("DDS {} {} overflows", fmt.name, sh.dims))
}

/// The bytes of the levels of one surface, as the header's mip count
/// (capped at the full chain, with a warning) gives them.
struct Sizes {
    n_levels: u32,
    level_sizes: Vec<u64>,
    layer_bytes: u64,
    total: u64,
}

impl Sizes {
    fn of(
        sh: &Shape,
        fmt: &PixelFormat,
        mip_count: u32,
        warnings: &mut Vec<String>,
    ) -> Result<Self> {
        let full = sh.dims.full_mip_count();
        let claimed = mip_count.max(1);
        let n_levels = if claimed > full {
            warnings.push(format!(
                "header claims {claimed} mip levels; {} has at most {full}, so {full} were read",
                sh.dims
            ));
            full
        } else {
            claimed
        };
        let overflow = || overflow(sh, fmt);
        let level_sizes: Vec<u64> = (0..n_levels)
            .map(|l| fmt.texel.level_bytes(sh.dims.mip(l)).ok_or_else(overflow))
            .collect::<Result<_>>()?;
        let layer_bytes = level_sizes
            .iter()
            .try_fold(0u64, |a, &s| a.checked_add(s))
            .ok_or_else(overflow)?;
        let total = layer_bytes
            .checked_mul(sh.layers as u64)
            .ok_or_else(overflow)?;
        Ok(Sizes {
            n_levels,
            level_sizes,
            layer_bytes,
            total,
        })
    }

    /// The texture in words, for messages.
    fn describe(&self, sh: &Shape, fmt: &PixelFormat) -> String {
        let mut s = format!("DDS {} {} {}", sh.kind, sh.dims, fmt.name);
        if self.n_levels > 1 {
            s += &format!(", {} mip levels", self.n_levels);
        }
        if sh.layers > 1 {
            s += &format!(", {} surfaces", sh.layers);
        }
        s
    }
}

/// The (offset, length) ranges of the image data one level is gathered from.
type Ranges = Vec<(u64, u64)>;

/// Which surface and which levels become the volume: the volume's dims,
/// and for each level the (offset, length) ranges of the image data it is
/// gathered from. A 3D texture array gives the volume `opts.frame`; 2D
/// arrays and cube maps give their surfaces as slices of level 0.
fn chosen_parts(
    sh: &Shape,
    sizes: &Sizes,
    opts: &LoadOptions,
    warnings: &mut Vec<String>,
) -> Result<(Dims, Vec<Ranges>)> {
    if sh.volume || sh.layers == 1 {
        let layer = if sh.layers > 1 {
            if opts.frame as u64 >= sh.layers as u64 {
                return Err(FormatError::invalid(format!(
                    "volume {} asked for, but the DDS 3D texture array has {}",
                    opts.frame, sh.layers
                )));
            }
            warnings.push(format!(
                "3D texture array of {}: volume {} taken",
                sh.layers, opts.frame
            ));
            opts.frame as u64
        } else {
            0
        };
        let mut off = layer * sizes.layer_bytes;
        let parts = sizes
            .level_sizes
            .iter()
            .map(|&s| {
                let r = vec![(off, s)];
                off += s;
                r
            })
            .collect();
        return Ok((sh.dims, parts));
    }
    let what = if sh.kind == "cube map" {
        format!(
            "cube map: the {} faces are shown as slices (+X, −X, +Y, −Y, +Z, −Z{})",
            sh.layers,
            if sh.layers > 6 { " per cube" } else { "" }
        )
    } else {
        format!("{}: the {} layers are shown as slices", sh.kind, sh.layers)
    };
    if sizes.n_levels > 1 {
        warnings.push(format!(
            "{what}; its {} mip levels were dropped",
            sizes.n_levels
        ));
    } else {
        warnings.push(what);
    }
    let parts = (0..sh.layers as u64)
        .map(|l| (l * sizes.layer_bytes, sizes.level_sizes[0]))
        .collect();
    Ok((Dims::new(sh.dims.w, sh.dims.h, sh.layers), vec![parts]))
}

/// Decode each level from its ranges of `data`, keeping the blocks of a
/// block-compressed format for upload.
fn read_parts(
    data: &[u8],
    parts: &[Ranges],
    fmt: &PixelFormat,
    dims: Dims,
) -> Result<(Vec<Samples>, Vec<Vec<u8>>)> {
    let mut levels = Vec::with_capacity(parts.len());
    let mut blocks = Vec::new();
    for (l, ranges) in parts.iter().enumerate() {
        // One range is read straight from the file; array slices are gathered.
        let raw: std::borrow::Cow<'_, [u8]> = match ranges[..] {
            [(o, s)] => data[o as usize..(o + s) as usize].into(),
            _ => ranges
                .iter()
                .flat_map(|&(o, s)| data[o as usize..(o + s) as usize].iter().copied())
                .collect::<Vec<u8>>()
                .into(),
        };
        levels.push(fmt.texel.decode(&raw, dims.mip(l as u32))?);
        if let Texel::Block(_) = fmt.texel {
            blocks.push(raw.into_owned());
        }
    }
    Ok((levels, blocks))
}

/// The volume from its levels, with the format's flags and metadata.
fn finish(
    h: &Header,
    fmt: PixelFormat,
    dims: Dims,
    levels: Vec<Samples>,
    blocks: Vec<Vec<u8>>,
    mut warnings: Vec<String>,
) -> Result<Volume> {
    let channels = fmt.texel.channels();
    let mut v = Volume::with_levels(Grid::unit(dims), channels, levels)?;
    v.normalized = fmt.normalized && !fmt.texel.decoded_type().is_float();
    v.srgb = fmt.srgb;
    v.format = "dds".into();
    if let Texel::Block(f) = fmt.texel {
        v.compressed = Some(Compressed {
            format: f,
            levels: blocks,
        });
    }
    if fmt.name == "DXT2" || fmt.name == "DXT4" {
        warnings.push(format!("{}: colour is premultiplied by alpha", fmt.name));
    }
    v.metadata.push(("pixel format".into(), fmt.name.clone()));
    v.metadata.push((
        "header".into(),
        if h.dx10.is_some() { "DX10" } else { "legacy" }.into(),
    ));
    v.warnings = warnings;
    Ok(v)
}
