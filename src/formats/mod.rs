//! File formats: one module per format, plus the registry that picks one.
//!
//! The registry tries loaders in a fixed order, first by magic bytes, then by
//! extension. A loader that recognises its magic owns the file: its errors are
//! "mine, but broken" and are returned as they are. Only
//! [`FormatError::Incompatible`] lets the next loader try. Raw comes last
//! because it has no magic at all.
//!
//! This module never imports the GPU or the UI.

pub mod astc;
pub mod atlas;
pub mod axes;
pub mod bc;
pub mod blosc;
pub mod dds;
pub mod dicom;
pub mod error;
pub mod etc1s;
pub mod hdf5;
pub mod image_out;
pub mod io;
pub mod ktx2;
pub mod metaimage;
pub mod mrc;
pub mod nanovdb;
pub mod nifti;
pub mod nrrd;
pub mod options;
pub mod raw;
pub mod samples;
pub mod scalar;
pub mod sparse;
pub mod stack;
pub mod uastc;
pub mod vdb;
pub mod vtk;
pub mod writers;
pub mod zarr;

pub use error::{human_bytes, FileError, FormatError, Result};
pub use options::{AtlasLayout, LoadOptions, RawLayout};
pub use writers::{
    save, save_with_warnings, write_atomic, writer_for, writer_names, writes_stack, SaveOptions,
};

use crate::volume::Volume;
use std::path::Path;

/// One file format's reader.
pub trait Loader: Sync {
    /// Short name shown by `info` ("nrrd").
    fn name(&self) -> &'static str;
    /// True when the first bytes of a file are this format's signature.
    /// Formats without a signature return false.
    fn sniff(&self, head: &[u8]) -> bool;
    /// True when the file name suggests this format (checked after magic).
    fn claims_name(&self, path: &Path) -> bool;
    /// Read the file. Return [`FormatError::Incompatible`] only when it is
    /// not this format at all.
    fn load(&self, path: &Path, opts: &LoadOptions) -> Result<Volume>;
}

/// The loaders in the order they are tried. Order matters only for the
/// extension pass: every magic below is distinct. Raw is last since any file
/// could be raw.
pub fn loaders() -> &'static [&'static dyn Loader] {
    &[
        &dds::DdsLoader,
        &ktx2::Ktx2Loader,
        &nrrd::NrrdLoader,
        &nifti::NiftiLoader,
        &nifti::pair::PairLoader,
        &dicom::DicomLoader,
        &metaimage::MetaImageLoader,
        &mrc::MrcLoader,
        &nanovdb::NanoVdbLoader,
        &vdb::VdbLoader,
        &vtk::VtkLoader,
        &hdf5::Hdf5Loader,
        &stack::ImageLoader,
        &raw::RawLoader,
    ]
}

/// Bytes read to sniff magic numbers: enough for NIfTI's 348-byte header
/// and the DICOM preamble.
const HEAD_BYTES: usize = 1024;

/// Load a volume from a file or a folder of slices.
///
/// A mapped file that another program cuts short during the load reads as
/// zeros past the cut (see [`io::shrink_count`]); the load then fails rather
/// than return those zeros.
pub fn load(path: &Path, opts: &LoadOptions) -> std::result::Result<Volume, FileError> {
    load_with_progress(path, opts, &|_, _| {})
}

/// [`load`], calling `progress(done, total)` as the files of a DICOM series
/// folder are read (from worker threads), so a viewer can show how far a
/// thousand-file folder has got. Single files report nothing.
pub fn load_with_progress(
    path: &Path,
    opts: &LoadOptions,
    progress: dicom::Progress<'_>,
) -> std::result::Result<Volume, FileError> {
    let cuts = io::shrink_count();
    let r = load_inner(path, opts, progress);
    if io::shrink_count() != cuts {
        return Err(FormatError::Io(std::io::Error::other(
            "the file was cut short while it was being read (is another program writing it?); load it again",
        ))
        .at(path));
    }
    r.map_err(|e| e.at(path))
}

fn load_inner(path: &Path, opts: &LoadOptions, progress: dicom::Progress<'_>) -> Result<Volume> {
    if let Some(url) = path.to_str().filter(|s| zarr::is_url(s)) {
        return finish(zarr::load_url(url, opts)?, "zarr");
    }
    if let Some(dir) = zarr::store_dir_of(path) {
        return finish(zarr::load_dir(dir, opts)?, "zarr");
    }
    let meta = std::fs::metadata(path)?;
    if meta.is_dir() {
        if dicom::dir_has_dicom(path) {
            let v = dicom::load_series_with_progress(&[path.to_path_buf()], opts, progress)?;
            return finish(v, "dicom");
        }
        return stack::load_dir(path, opts);
    }
    let head = io::read_head(path, HEAD_BYTES)?;
    for l in loaders() {
        if l.sniff(&head) {
            return finish(l.load(path, opts)?, l.name());
        }
    }
    for l in loaders() {
        if l.claims_name(path) {
            match l.load(path, opts) {
                Err(FormatError::Incompatible(_)) => continue,
                r => return finish(r?, l.name()),
            }
        }
    }
    if opts.raw.is_some() {
        return finish(raw::RawLoader.load(path, opts)?, "raw");
    }
    Err(FormatError::Unsupported(
        "this file's format (no known signature or extension; for headerless data give --dims and --type)"
            .into(),
    ))
}

fn finish(mut v: Volume, name: &str) -> Result<Volume> {
    if v.format.is_empty() {
        v.format = name.to_string();
    }
    Ok(v)
}
