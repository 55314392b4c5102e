//! Image slice stacks: volumes made of 2D PNG, EXR or TIFF images.
//!
//! Owns the [`ImageLoader`] (PNG, EXR and TIFF files), [`load_dir`] (a
//! folder of slices) and [`write_stack`] (one image per slice), and the
//! single-image decoders the slice atlas ([`super::atlas`]) reuses.
//!
//! A single file is read by these rules, in order:
//! 1. with `opts.atlas` set, as a slice atlas (one image holding a grid of
//!    tiles, see [`super::atlas`]);
//! 2. a TIFF with several full-resolution pages is a multi-page volume, one
//!    page per slice (reduced-resolution pages, such as thumbnails, are
//!    skipped);
//! 3. a file whose name holds a number (`slice_0007.png`, `ct12.png`) with
//!    sibling files of the same prefix and suffix and other numbers loads the
//!    whole numbered sequence, in natural numeric order;
//! 4. otherwise the image is a volume one slice deep.
//!
//! Image row 0 (the top row) becomes y = 0, and slice k of a stack is z = k.
//! Every slice of a stack must match the first in size, sample type and
//! channel count; a mismatch is an error naming the file and both shapes.
//!
//! What the samples mean:
//! - PNG: 8-bit → u8, 16-bit → u16, both normalized. PNG colour is sRGB by
//!   convention, so RGB and RGBA images get `srgb = true`; grey and
//!   grey+alpha are taken as data (`srgb = false`). Palette and low-bit-depth
//!   images are expanded to 8 bits.
//! - EXR: f16 and f32 channels are kept as they are, u32 channels become
//!   f32; EXR is linear, so `srgb = false`.
//! - TIFF: 8/16-bit integers and 16/32-bit floats. Grey integer pages are
//!   taken as measured values (microscopy counts, CT numbers) and are not
//!   normalized; RGB(A) integer pages are colour, normalized and sRGB.
//!   ImageJ files give their voxel spacing.
//!
//! Slices are decoded in parallel (rayon), straight into the one buffer of
//! the volume, whose size is checked against the memory cap first.

mod exr;
mod png;
mod sequence;
mod tiff;
mod write;

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tiff_tests;

pub use write::{is_numbered, slice_path, write_stack};

use super::{atlas, io, FormatError, LoadOptions, Loader, Result};
use crate::volume::{recipe, Dims, Grid, Recipe, SampleType, Samples, Volume};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// Reader for PNG, EXR and TIFF files: a single image, a multi-page TIFF, a
/// numbered sequence, or (with `--atlas`) a slice atlas.
pub struct ImageLoader;

impl Loader for ImageLoader {
    fn name(&self) -> &'static str {
        "image"
    }

    fn sniff(&self, head: &[u8]) -> bool {
        Kind::sniff(head).is_some()
    }

    fn claims_name(&self, path: &Path) -> bool {
        Kind::from_name(path).is_some()
    }

    fn load(&self, path: &Path, opts: &LoadOptions) -> Result<Volume> {
        let mut v = load_image(path, opts)?;
        if let Some(r) = recorded_recipe(path) {
            v.set_recipe(r);
        }
        Ok(v)
    }
}

/// The bake recipe a PNG's text or an EXR's attributes record, if any.
fn recorded_recipe(path: &Path) -> Option<Recipe> {
    let bytes = io::map_file(path).ok()?;
    Recipe::parse(&header_text(&bytes, recipe::KEY)?)
}

/// A PNG, EXR or TIFF: an atlas (as asked, or as it records), a multi-page
/// TIFF, or one slice of a numbered sequence.
fn load_image(path: &Path, opts: &LoadOptions) -> Result<Volume> {
    if let Some(layout) = &opts.atlas {
        return atlas::load(path, layout, opts);
    }
    let bytes = io::map_file(path)?;
    let kind = Kind::sniff(&bytes).ok_or(FormatError::Incompatible("PNG, EXR or TIFF"))?;
    // An atlas volscope wrote says its layout, so it opens as a volume.
    if let Some(layout) = atlas::recorded_layout(&bytes) {
        drop(bytes);
        return atlas::load(path, &layout, opts);
    }
    if kind == Kind::Tiff {
        let probe = tiff::probe(&bytes, opts)?;
        if probe.pages.len() > 1 {
            return tiff::load_pages(&bytes, &probe, opts);
        }
    }
    drop(bytes);
    match sequence::numbered_siblings(path)? {
        Some(files) => {
            let mut v = load_files(&files, opts, true)?;
            v.warnings.extend(sequence::gap_warning(&files));
            Ok(v)
        }
        None => load_files(&[path.to_path_buf()], opts, false),
    }
}

/// Load a folder of slices: its PNG, EXR and TIFF files (chosen by
/// extension; hidden files, subfolders and other files are ignored) in
/// natural numeric order, `slice2` before `slice10`. A folder holding a single
/// multi-page TIFF loads that file's pages.
pub fn load_dir(dir: &Path, opts: &LoadOptions) -> Result<Volume> {
    let files = sequence::list_dir(dir)?;
    if let [one] = files.as_slice() {
        let name = file_name(one);
        let bytes = io::map_file(one).map_err(|e| in_file(&name, e))?;
        if Kind::sniff(&bytes) == Some(Kind::Tiff) {
            let probe = tiff::probe(&bytes, opts).map_err(|e| in_file(&name, e))?;
            if probe.pages.len() > 1 {
                return tiff::load_pages(&bytes, &probe, opts).map_err(|e| in_file(&name, e));
            }
        }
    }
    let mut v = load_files(&files, opts, true)?;
    if let Some(r) = files.first().and_then(|f| recorded_recipe(f)) {
        v.set_recipe(r);
    }
    Ok(v)
}

/// The image formats a slice can be in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(in crate::formats) enum Kind {
    /// Portable Network Graphics.
    Png,
    /// OpenEXR.
    Exr,
    /// TIFF (classic or BigTIFF).
    Tiff,
}

impl Kind {
    /// The format whose signature starts `head`.
    pub(in crate::formats) fn sniff(head: &[u8]) -> Option<Kind> {
        match head.get(..4)? {
            [0x89, b'P', b'N', b'G'] => Some(Kind::Png),
            [0x76, 0x2f, 0x31, 0x01] => Some(Kind::Exr),
            b"II*\0" | b"MM\0*" | b"II+\0" | b"MM\0+" => Some(Kind::Tiff),
            _ => None,
        }
    }

    /// The format a file name's extension suggests.
    pub(in crate::formats) fn from_name(path: &Path) -> Option<Kind> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "png" => Some(Kind::Png),
            "exr" => Some(Kind::Exr),
            "tif" | "tiff" => Some(Kind::Tiff),
            _ => None,
        }
    }

    /// Short name, as `Volume::format` holds it.
    pub(in crate::formats) fn name(self) -> &'static str {
        match self {
            Kind::Png => "png",
            Kind::Exr => "exr",
            Kind::Tiff => "tiff",
        }
    }

    /// Read an image's header: its shape, and for TIFF its page list.
    fn probe(self, bytes: &[u8], opts: &LoadOptions) -> Result<Probe> {
        guard(self.name(), || self.probe_inner(bytes, opts))
    }

    fn probe_inner(self, bytes: &[u8], opts: &LoadOptions) -> Result<Probe> {
        Ok(match self {
            Kind::Png => Probe::flat(png::probe(bytes)?),
            Kind::Exr => Probe::flat(exr::probe(bytes, opts)?),
            Kind::Tiff => {
                let t = tiff::probe(bytes, opts)?;
                Probe {
                    shape: t.shape,
                    pages: t.pages.len(),
                    spacing: t.spacing,
                }
            }
        })
    }

    /// Decode the (first) image into `out`, which holds exactly
    /// `shape.bytes()` bytes in the in-memory layout of `shape.ty`.
    /// Returns warnings (EXR channels left out).
    fn decode_into(
        self,
        bytes: &[u8],
        shape: &Shape,
        out: &mut [u8],
        opts: &LoadOptions,
        parallel: bool,
    ) -> Result<Vec<String>> {
        guard(self.name(), || match self {
            Kind::Png => png::decode_into(bytes, shape, out).map(|()| Vec::new()),
            Kind::Exr => exr::decode_into(bytes, shape, out, parallel),
            Kind::Tiff => tiff::decode_first(bytes, shape, out, opts).map(|()| Vec::new()),
        })
    }

    /// How to read the samples of this format (see the module docs).
    fn finish(self, v: &mut Volume) {
        let ty = v.sample_type();
        let colour = v.channels >= 3;
        match self {
            Kind::Png => {
                v.normalized = true;
                v.srgb = colour;
            }
            Kind::Exr => {
                v.normalized = false;
                v.srgb = false;
            }
            Kind::Tiff => {
                v.normalized = colour && !ty.is_float();
                v.srgb = colour && !ty.is_float();
            }
        }
        v.format = self.name().to_string();
    }
}

/// Size, channels and sample type of one decoded 2D image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(in crate::formats) struct Shape {
    /// Width in pixels.
    pub w: u32,
    /// Height in pixels.
    pub h: u32,
    /// Interleaved channels, 1 to 4.
    pub channels: u8,
    /// Sample type.
    pub ty: SampleType,
}

impl Shape {
    /// Bytes of one image, checked.
    pub(in crate::formats) fn bytes(&self) -> Option<u64> {
        (self.w as u64)
            .checked_mul(self.h as u64)?
            .checked_mul(self.channels as u64)?
            .checked_mul(self.ty.size() as u64)
    }

    /// Samples of one image (pixels × channels).
    pub(in crate::formats) fn samples(&self) -> Option<usize> {
        (self.w as usize)
            .checked_mul(self.h as usize)?
            .checked_mul(self.channels as usize)
    }
}

impl std::fmt::Display for Shape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let ch = match self.channels {
            1 => "1 channel".to_string(),
            n => format!("{n} channels"),
        };
        write!(f, "{}x{} {} ({ch})", self.w, self.h, self.ty)
    }
}

/// What a header says about one image file.
struct Probe {
    shape: Shape,
    pages: usize,
    spacing: Option<[f64; 3]>,
}

impl Probe {
    fn flat(shape: Shape) -> Probe {
        Probe {
            shape,
            pages: 1,
            spacing: None,
        }
    }
}

/// A decoded single image, as the atlas reader takes it.
pub(in crate::formats) struct Image {
    /// The format it came from.
    pub kind: Kind,
    /// Its shape.
    pub shape: Shape,
    /// Interleaved samples, row 0 first.
    pub samples: Samples,
    /// Things noticed while decoding.
    pub warnings: Vec<String>,
}

/// Decode the one image (first page of a TIFF) in `bytes`, checking the
/// memory cap before allocating it.
pub(in crate::formats) fn decode_image(bytes: &[u8], opts: &LoadOptions) -> Result<Image> {
    let kind = Kind::sniff(bytes).ok_or(FormatError::Incompatible("PNG, EXR or TIFF"))?;
    let probe = kind.probe(bytes, opts)?;
    let shape = probe.shape;
    let len = alloc_len(opts, || format!("a {shape} image"), shape.bytes(), shape.ty)?;
    let mut samples = Samples::zeros(shape.ty, len);
    let warnings = kind.decode_into(bytes, &shape, bytes_mut(&mut samples), opts, true)?;
    Ok(Image {
        kind,
        shape,
        samples,
        warnings,
    })
}

/// Encode one PNG image (see [`write_stack`] for the types it takes).
pub(in crate::formats) fn encode_png(
    shape: &Shape,
    data: &[u8],
    texts: &[(&str, &str)],
) -> Result<Vec<u8>> {
    png::encode_with_text(shape, data, texts)
}

/// The text under `key` in a PNG's or EXR's header, if it has one.
pub(in crate::formats) fn header_text(bytes: &[u8], key: &str) -> Option<String> {
    match Kind::sniff(bytes)? {
        Kind::Png => png::text(bytes, key),
        Kind::Exr => exr::text(bytes, key),
        _ => None,
    }
}

/// Fail when an image of this shape cannot be written as PNG (not u8/u16).
pub(in crate::formats) fn check_png(shape: &Shape) -> Result<()> {
    png::check_encodable(shape)
}

/// Encode one EXR image from the first `shape.samples()` samples of `data`.
pub(in crate::formats) fn encode_exr(
    shape: &Shape,
    data: &Samples,
    normalized: bool,
    texts: &[(&str, &str)],
) -> Result<Vec<u8>> {
    exr::encode(shape, data, 0, normalized, texts)
}

/// Apply the format's sample conventions (normalized, sRGB, format name).
pub(in crate::formats) fn finish_volume(kind: Kind, v: &mut Volume) {
    kind.finish(v)
}

/// Check `bytes` against the memory cap and turn it into a sample count.
pub(in crate::formats) fn alloc_len(
    opts: &LoadOptions,
    what: impl FnOnce() -> String,
    bytes: Option<u64>,
    ty: SampleType,
) -> Result<usize> {
    let b = opts.check_size(what, bytes)?;
    usize::try_from(b / ty.size() as u64)
        .map_err(|_| FormatError::invalid("the volume does not fit this machine's address space"))
}

/// A typed sample buffer viewed as bytes in its in-memory layout.
pub(in crate::formats) fn bytes_mut(s: &mut Samples) -> &mut [u8] {
    match s {
        Samples::U8(v) => v,
        Samples::I8(v) => bytemuck::cast_slice_mut(v),
        Samples::U16(v) => bytemuck::cast_slice_mut(v),
        Samples::I16(v) => bytemuck::cast_slice_mut(v),
        Samples::F16(v) => bytemuck::cast_slice_mut(v),
        Samples::F32(v) => bytemuck::cast_slice_mut(v),
    }
}

/// Run a third-party decoder so that a panic inside it (a bug on malformed
/// input) becomes an error instead of taking the program down.
fn guard<T>(format: &str, f: impl FnOnce() -> Result<T>) -> Result<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|_| {
        Err(FormatError::invalid(format!(
            "the {format} decoder failed on malformed data in this file"
        )))
    })
}

fn file_name(p: &Path) -> String {
    p.file_name().map_or_else(
        || p.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// Say which file of a stack an error is about (the registry attaches only
/// the folder or the first file).
fn in_file(name: &str, e: FormatError) -> FormatError {
    match e {
        FormatError::Incompatible(f) => FormatError::Invalid(format!("{name} is not a {f} image")),
        FormatError::Io(e) => {
            FormatError::Io(std::io::Error::new(e.kind(), format!("{name}: {e}")))
        }
        FormatError::Invalid(m) => FormatError::Invalid(format!("{name}: {m}")),
        FormatError::Unsupported(m) => FormatError::Unsupported(format!("{m} (in {name})")),
        FormatError::Truncated {
            what,
            expected,
            actual,
        } => FormatError::Truncated {
            what: format!("{name}: {what}"),
            expected,
            actual,
        },
        FormatError::TooLarge { what, needed, cap } => FormatError::TooLarge {
            what: format!("{name}: {what}"),
            needed,
            cap,
        },
    }
}

/// Load `files` as the slices of one volume, in the order given. With
/// `name_files`, each error names the file it concerns; without, errors are
/// left as they are (for a lone file, which the registry names).
fn load_files(files: &[PathBuf], opts: &LoadOptions, name_files: bool) -> Result<Volume> {
    let many = files.len() > 1;
    let name = |k: usize| file_name(&files[k]);
    let tag = |k: usize, e: FormatError| {
        if name_files {
            in_file(&name(k), e)
        } else {
            e
        }
    };
    let first = files
        .first()
        .ok_or_else(|| FormatError::invalid("no slices to load"))?;
    let (kind, probe) = {
        let bytes = io::map_file(first).map_err(|e| tag(0, e))?;
        let kind = Kind::sniff(&bytes)
            .ok_or(FormatError::Incompatible("PNG, EXR or TIFF"))
            .map_err(|e| tag(0, e))?;
        let probe = kind.probe(&bytes, opts).map_err(|e| tag(0, e))?;
        (kind, probe)
    };
    let shape = probe.shape;
    let depth = u32::try_from(files.len())
        .map_err(|_| FormatError::invalid(format!("{} slices: too many", files.len())))?;
    let slice_bytes = shape
        .bytes()
        .and_then(|b| usize::try_from(b).ok())
        .filter(|&b| b > 0)
        .ok_or_else(|| FormatError::invalid(format!("a {shape} slice does not fit in memory")))?;
    let len = alloc_len(
        opts,
        || format!("{depth} slices of {shape}"),
        shape.bytes().and_then(|b| b.checked_mul(depth as u64)),
        shape.ty,
    )?;
    let mut samples = Samples::zeros(shape.ty, len);

    let failed = AtomicBool::new(false);
    let first_error: Mutex<Option<(usize, FormatError)>> = Mutex::new(None);
    let warnings: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let first_name = name(0);
    bytes_mut(&mut samples)
        .par_chunks_mut(slice_bytes)
        .enumerate()
        .for_each(|(k, out)| {
            if failed.load(Ordering::Relaxed) {
                return;
            }
            let r = read_slice(&files[k], &shape, &first_name, out, opts, many);
            match r {
                Ok(w) => {
                    if k == 0 {
                        if let Ok(mut all) = warnings.lock() {
                            all.extend(w);
                        }
                    }
                }
                Err(e) => {
                    failed.store(true, Ordering::Relaxed);
                    if let Ok(mut slot) = first_error.lock() {
                        if slot.as_ref().is_none_or(|(j, _)| k < *j) {
                            *slot = Some((k, e));
                        }
                    }
                }
            }
        });
    if let Some((k, e)) = first_error.into_inner().ok().flatten() {
        return Err(tag(k, e));
    }
    let dims = Dims::new(shape.w, shape.h, depth);
    let mut grid = Grid::unit(dims);
    if let Some(s) = probe.spacing {
        grid.spacing = s;
    }
    let mut v = Volume::with_levels(grid, shape.channels, vec![samples])?;
    kind.finish(&mut v);
    v.warnings = warnings.into_inner().unwrap_or_default();
    if many {
        v.metadata.push(("slices".into(), slices_line(files)));
    }
    Ok(v)
}

/// "N files, first … last", for the metadata.
fn slices_line(files: &[PathBuf]) -> String {
    format!(
        "{} files, {} … {}",
        files.len(),
        file_name(&files[0]),
        file_name(&files[files.len() - 1])
    )
}

/// Decode one slice file into `out`, checked to be one image of the first
/// slice's `shape`; returns its warnings.
fn read_slice(
    file: &Path,
    shape: &Shape,
    first_name: &str,
    out: &mut [u8],
    opts: &LoadOptions,
    many: bool,
) -> Result<Vec<String>> {
    let bytes = io::map_file(file)?;
    let kind = Kind::sniff(&bytes).ok_or(FormatError::Incompatible("PNG, EXR or TIFF"))?;
    let p = kind.probe(&bytes, opts)?;
    if p.pages > 1 {
        return Err(FormatError::invalid(format!(
            "it holds {} pages; a slice of a stack is one image (open a multi-page TIFF on its own)",
            p.pages
        )));
    }
    if p.shape != *shape {
        return Err(FormatError::invalid(format!(
            "the slice is {} but the first slice {first_name} is {shape}; every slice must match",
            p.shape
        )));
    }
    kind.decode_into(&bytes, shape, out, opts, !many)
}
