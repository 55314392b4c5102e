//! TIFF slices and multi-page TIFF volumes through the `tiff` crate:
//! 8/16-bit unsigned and signed integers, 16/32-bit floats, grey, grey+alpha,
//! RGB and RGBA, chunky or planar, any compression the crate reads.
//!
//! Every full-resolution page is a slice; pages flagged as reduced-resolution
//! (thumbnails, pyramid levels) are skipped. All slices must match the first.
//! Strip and tile extents are checked against the file size before decoding,
//! so a page claiming more data than the file holds is reported as truncated,
//! and the whole volume is checked against the memory cap before anything is
//! allocated. Pages decode in parallel, each worker with its own decoder.
//!
//! ImageJ files (`ImageJ=` in the image description) give their voxel
//! spacing: x and y from the resolution tags, z from `spacing=`.

use super::{alloc_len, bytes_mut, guard, Kind, Shape};
use crate::formats::{FormatError, LoadOptions, Result};
use crate::volume::{Dims, Grid, SampleType, Samples, Volume};
use rayon::prelude::*;
use std::io::Cursor;
use tiff::decoder::{ifd::Value, Decoder, Limits};
use tiff::tags::Tag;
use tiff::{ColorType, TiffError};

type Dec<'a> = Decoder<Cursor<&'a [u8]>>;

/// What the page directories of a TIFF say.
pub(super) struct TiffProbe {
    /// Shape of every page used.
    pub shape: Shape,
    /// Directory indices of the full-resolution pages, in file order.
    pub pages: Vec<usize>,
    /// Voxel spacing from ImageJ metadata.
    pub spacing: Option<[f64; 3]>,
    /// Unit of the spacing, when given.
    pub unit: Option<String>,
    /// The pages hold 64-bit floats, loaded as f32.
    pub f64: bool,
}

fn limits(opts: &LoadOptions) -> Limits {
    let cap = usize::try_from(opts.max_bytes).unwrap_or(usize::MAX);
    let mut l = Limits::default();
    l.decoding_buffer_size = cap;
    l.intermediate_buffer_size = cap.max(l.intermediate_buffer_size);
    l.ifd_value_size = 8 << 20;
    l
}

fn open<'a>(bytes: &'a [u8], opts: &LoadOptions) -> Result<Dec<'a>> {
    Ok(Decoder::new(Cursor::new(bytes))
        .map_err(map_err)?
        .with_limits(limits(opts)))
}

/// Walk every page directory: shapes, page list, size checks, spacing.
pub(super) fn probe(bytes: &[u8], opts: &LoadOptions) -> Result<TiffProbe> {
    guard("TIFF", || probe_inner(bytes, opts))
}

fn probe_inner(bytes: &[u8], opts: &LoadOptions) -> Result<TiffProbe> {
    let mut dec = open(bytes, opts)?;
    let mut shape: Option<Shape> = None;
    let mut pages = Vec::new();
    let mut spacing = None;
    let mut unit = None;
    let mut f64 = false;
    let mut index = 0usize;
    loop {
        let reduced = dec
            .find_tag_unsigned::<u32>(Tag::NewSubfileType)
            .map_err(map_err)?
            .is_some_and(|t| t & 1 != 0);
        if !reduced || (index == 0 && !dec.more_images()) {
            let s = page_shape(&mut dec)?;
            match shape {
                None => {
                    shape = Some(s);
                    (spacing, unit) = imagej_spacing(&mut dec)?;
                    f64 = file_is_f64(&mut dec)?;
                }
                Some(first) if first != s => {
                    return Err(FormatError::invalid(format!(
                    "TIFF page {} is {s} but page {} is {first}; every page of a volume must match",
                    index + 1,
                    pages.first().map_or(1, |p| p + 1)
                )))
                }
                Some(_) => {}
            }
            check_extents(&mut dec, &s, bytes.len() as u64, index)?;
            pages.push(index);
        }
        if !dec.more_images() {
            break;
        }
        dec.next_image().map_err(map_err)?;
        index += 1;
    }
    let shape =
        shape.ok_or_else(|| FormatError::invalid("the TIFF has no full-resolution page"))?;
    Ok(TiffProbe {
        shape,
        pages,
        f64,
        spacing,
        unit,
    })
}

/// The shape of the current page.
fn page_shape(dec: &mut Dec<'_>) -> Result<Shape> {
    let (w, h) = dec.dimensions().map_err(map_err)?;
    if w == 0 || h == 0 {
        return Err(FormatError::invalid(format!(
            "TIFF page size {w}x{h} has a zero side"
        )));
    }
    let ct = dec.colortype().map_err(map_err)?;
    let (channels, bits) = match ct {
        ColorType::Gray(b) => (1, b),
        ColorType::GrayA(b) => (2, b),
        ColorType::RGB(b) => (3, b),
        ColorType::RGBA(b) => (4, b),
        ColorType::Multiband {
            bit_depth,
            num_samples: n @ 1..=4,
        } => (n as u8, bit_depth),
        other => {
            return Err(FormatError::Unsupported(format!(
                "TIFF {other:?} pixels (volscope reads grey, grey+alpha, RGB and RGBA)"
            )))
        }
    };
    let format = dec
        .find_tag_unsigned_vec::<u16>(Tag::SampleFormat)
        .map_err(map_err)?
        .and_then(|v| v.first().copied())
        .unwrap_or(1);
    let ty = match (format, bits) {
        (1, 8) => SampleType::U8,
        (1, 16) => SampleType::U16,
        (2, 8) => SampleType::I8,
        (2, 16) => SampleType::I16,
        (3, 16) => SampleType::F16,
        (3, 32) => SampleType::F32,
        // float64 is held as f32 (see `decode_page`), with a warning.
        (3, 64) => SampleType::F32,
        (f, b) => {
            let kind = match f {
                1 => "unsigned integer",
                2 => "signed integer",
                3 => "float",
                _ => "unknown-format",
            };
            return Err(FormatError::Unsupported(format!(
                "{b}-bit {kind} TIFF samples (volscope reads 8/16-bit integers and 16/32/64-bit floats)"
            )));
        }
    };
    Ok(Shape { w, h, channels, ty })
}

/// Every strip or tile must lie inside the file, and uncompressed pages
/// must hold at least the bytes their size calls for.
fn check_extents(dec: &mut Dec<'_>, s: &Shape, file_len: u64, index: usize) -> Result<()> {
    let (offs, counts) = match dec.find_tag(Tag::TileOffsets).map_err(map_err)? {
        Some(_) => (Tag::TileOffsets, Tag::TileByteCounts),
        None => (Tag::StripOffsets, Tag::StripByteCounts),
    };
    let offsets = dec
        .find_tag_unsigned_vec::<u64>(offs)
        .map_err(map_err)?
        .unwrap_or_default();
    let sizes = dec
        .find_tag_unsigned_vec::<u64>(counts)
        .map_err(map_err)?
        .unwrap_or_default();
    if offsets.is_empty() || offsets.len() != sizes.len() {
        return Err(FormatError::invalid(format!(
            "TIFF page {}: {} data offsets but {} byte counts",
            index + 1,
            offsets.len(),
            sizes.len()
        )));
    }
    let mut sum = 0u64;
    for (i, (&o, &n)) in offsets.iter().zip(&sizes).enumerate() {
        let end = o.saturating_add(n);
        if end > file_len {
            return Err(FormatError::Truncated {
                what: format!(
                    "TIFF page {} data block {i} ({n} bytes at offset {o})",
                    index + 1
                ),
                expected: end,
                actual: file_len,
            });
        }
        sum = sum.saturating_add(n);
    }
    let compression = dec
        .find_tag_unsigned::<u16>(Tag::Compression)
        .map_err(map_err)?
        .unwrap_or(1);
    let need = s.bytes().unwrap_or(u64::MAX);
    if compression == 1 && sum < need {
        return Err(FormatError::Truncated {
            what: format!("TIFF page {}: uncompressed {s}", index + 1),
            expected: need,
            actual: sum,
        });
    }
    Ok(())
}

fn imagej_spacing(dec: &mut Dec<'_>) -> Result<(Option<[f64; 3]>, Option<String>)> {
    let desc = match dec.find_tag(Tag::ImageDescription) {
        Ok(Some(Value::Ascii(s))) => s,
        _ => return Ok((None, None)),
    };
    if !desc.starts_with("ImageJ=") {
        return Ok((None, None));
    }
    let key = |k: &str| {
        desc.lines()
            .find_map(|l| l.strip_prefix(k)?.strip_prefix('='))
            .map(str::trim)
    };
    let res = |tag: Tag, dec: &mut Dec<'_>| match dec.find_tag(tag) {
        Ok(Some(Value::Rational(n, d))) if n > 0 && d > 0 => d as f64 / n as f64,
        _ => 1.0,
    };
    let z = key("spacing")
        .and_then(|s| s.parse::<f64>().ok())
        .filter(|z| z.is_finite() && *z > 0.0)
        .unwrap_or(1.0);
    let x = res(Tag::XResolution, dec);
    let y = res(Tag::YResolution, dec);
    Ok((Some([x, y, z]), key("unit").map(str::to_owned)))
}

/// Decode the current page of `dec` into `out`.
fn decode_page(dec: &mut Dec<'_>, shape: &Shape, out: &mut [u8]) -> Result<()> {
    let got = page_shape(dec)?;
    if got != *shape {
        return Err(FormatError::invalid(format!(
            "TIFF page is {got}, not the {shape} expected"
        )));
    }
    if file_is_f64(dec)? {
        // Decode the page as stored (8 bytes a sample), then round to f32.
        let mut wide = vec![0u8; out.len() * 2];
        decode_raw(dec, shape, &mut wide, 8)?;
        for (dst, src) in out.chunks_exact_mut(4).zip(wide.chunks_exact(8)) {
            let x = f64::from_ne_bytes(src.try_into().unwrap_or([0; 8]));
            dst.copy_from_slice(&(x as f32).to_ne_bytes());
        }
        return Ok(());
    }
    decode_raw(dec, shape, out, shape.ty.size())
}

/// True when the current page holds 64-bit floats.
fn file_is_f64(dec: &mut Dec<'_>) -> Result<bool> {
    let bits = match dec.colortype().map_err(map_err)? {
        ColorType::Gray(b) | ColorType::GrayA(b) | ColorType::RGB(b) | ColorType::RGBA(b) => b,
        ColorType::Multiband { bit_depth, .. } => bit_depth,
        _ => 0,
    };
    let format = dec
        .find_tag_unsigned_vec::<u16>(Tag::SampleFormat)
        .map_err(map_err)?
        .and_then(|v| v.first().copied())
        .unwrap_or(1);
    Ok(bits == 64 && format == 3)
}

/// Read the page's bytes into `out` (`size` bytes a sample, as stored),
/// interleaving planar pages.
fn decode_raw(dec: &mut Dec<'_>, shape: &Shape, out: &mut [u8], size: usize) -> Result<()> {
    let layout = dec.image_buffer_layout().map_err(map_err)?;
    let row = shape.w as usize * shape.channels as usize * size;
    if layout.complete_len != out.len() {
        return Err(FormatError::invalid(format!(
            "the TIFF decoder lays a {shape} page out in {} bytes, not {}",
            layout.complete_len,
            out.len()
        )));
    }
    if layout.planes <= 1 {
        if layout.row_stride.is_some_and(|r| r.get() != row) {
            return Err(FormatError::Unsupported("padded TIFF rows".into()));
        }
        return dec.read_image_bytes(out).map_err(map_err);
    }
    // Planar: one plane per channel, then interleave.
    let plane = shape.w as usize * shape.h as usize * size;
    if layout.planes != shape.channels as usize
        || layout.plane_stride.map(|p| p.get()) != Some(plane)
    {
        return Err(FormatError::Unsupported(format!(
            "planar TIFF with {} planes for {} channels",
            layout.planes, shape.channels
        )));
    }
    let mut tmp = vec![0u8; out.len()];
    dec.read_image_bytes(&mut tmp).map_err(map_err)?;
    let ch = shape.channels as usize;
    for (c, p) in tmp.chunks_exact(plane).enumerate() {
        for (dst, src) in out
            .chunks_exact_mut(size)
            .skip(c)
            .step_by(ch)
            .zip(p.chunks_exact(size))
        {
            dst.copy_from_slice(src);
        }
    }
    Ok(())
}

/// Decode the first full-resolution page of a TIFF (a slice of a stack).
pub(super) fn decode_first(
    bytes: &[u8],
    shape: &Shape,
    out: &mut [u8],
    opts: &LoadOptions,
) -> Result<()> {
    let probe = probe_inner(bytes, opts)?;
    let mut dec = open(bytes, opts)?;
    if let Some(&p) = probe.pages.first() {
        if p > 0 {
            dec.seek_to_image(p).map_err(map_err)?;
        }
    }
    decode_page(&mut dec, shape, out)
}

/// Load every full-resolution page of a multi-page TIFF as one volume.
pub(super) fn load_pages(bytes: &[u8], probe: &TiffProbe, opts: &LoadOptions) -> Result<Volume> {
    let shape = probe.shape;
    let depth = u32::try_from(probe.pages.len())
        .map_err(|_| FormatError::invalid("too many TIFF pages"))?;
    let page_bytes = shape
        .bytes()
        .and_then(|b| usize::try_from(b).ok())
        .ok_or_else(|| FormatError::invalid(format!("a {shape} page does not fit in memory")))?;
    let len = alloc_len(
        opts,
        || format!("{depth} TIFF pages of {shape}"),
        shape.bytes().and_then(|b| b.checked_mul(depth as u64)),
        shape.ty,
    )?;
    let mut samples = Samples::zeros(shape.ty, len);
    // Contiguous runs of pages, one decoder each: a decoder finds page k by
    // walking the directory chain, so runs keep that walk short.
    let runs = (rayon::current_num_threads() * 2).clamp(1, probe.pages.len());
    let per_run = probe.pages.len().div_ceil(runs);
    let results: Vec<Result<()>> = bytes_mut(&mut samples)
        .par_chunks_mut(page_bytes * per_run)
        .enumerate()
        .map(|(r, chunk)| {
            guard("TIFF", || {
                let mut dec = open(bytes, opts)?;
                let pages = probe.pages.iter().skip(r * per_run);
                for (out, &p) in chunk.chunks_exact_mut(page_bytes).zip(pages) {
                    dec.seek_to_image(p).map_err(map_err)?;
                    decode_page(&mut dec, &shape, out).map_err(|e| page_error(p, e))?;
                }
                Ok(())
            })
        })
        .collect();
    results.into_iter().collect::<Result<()>>()?;
    let mut grid = Grid::unit(Dims::new(shape.w, shape.h, depth));
    if let Some(s) = probe.spacing {
        grid.spacing = s;
    }
    let mut v = Volume::with_levels(grid, shape.channels, vec![samples])?;
    Kind::Tiff.finish(&mut v);
    if probe.f64 {
        v.warnings
            .push("64-bit float samples are held as 32-bit floats (rounded to f32)".into());
    }
    v.metadata.push(("pages".into(), depth.to_string()));
    if let Some(u) = &probe.unit {
        v.metadata.push(("unit".into(), u.clone()));
    }
    Ok(v)
}

fn page_error(p: usize, e: FormatError) -> FormatError {
    match e {
        FormatError::Invalid(m) => FormatError::Invalid(format!("TIFF page {}: {m}", p + 1)),
        other => other,
    }
}

fn map_err(e: TiffError) -> FormatError {
    match e {
        TiffError::IoError(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
            FormatError::invalid("the TIFF data ends early: the file is truncated")
        }
        // The decoder reads from memory: any other I/O error is corrupt
        // data (a bad deflate or LZW stream).
        TiffError::IoError(e) => FormatError::invalid(format!("the TIFF data is corrupt: {e}")),
        TiffError::UnsupportedError(e) => FormatError::Unsupported(format!("this TIFF ({e})")),
        TiffError::LimitsExceeded => FormatError::invalid(
            "the TIFF needs more memory than the memory cap allows (raise it with --max-memory)",
        ),
        other => FormatError::invalid(format!("the TIFF is malformed: {other}")),
    }
}
