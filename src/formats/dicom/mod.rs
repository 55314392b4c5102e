//! DICOM: one multi-frame file (RT dose, enhanced CT/MR) or a series of
//! single-slice files (a CT or MR folder) as one volume, on dicom-object and
//! dicom-pixeldata.
//!
//! Every file is first walked by [`scan`], which checks each element length
//! against the file size, so that no hostile header makes dicom-object
//! allocate what the file does not hold. Values are rescaled to physical
//! units (HU, Gy) and are not normalized. Patient-identifying fields reach
//! [`Volume::metadata`] only with [`LoadOptions::show_phi`].
//!
//! Layout: [`header`] reads attributes, [`pixels`] decodes pixel data,
//! [`values`] rescales, [`multiframe`] places the frames of one file,
//! [`series`] groups and sorts files, [`geometry`] and [`metadata`] hold
//! what both share.

mod bare;
mod files;
pub mod geometry;
pub mod header;
pub mod metadata;
pub mod multiframe;
pub mod pixels;
mod rle;
pub mod scan;
pub mod series;
#[cfg(test)]
mod testfile;
pub mod values;

/// Load the series among `paths`, reading files in parallel and reporting
/// progress. Where the files hold several series, `opts.series` picks one
/// (the error lists them otherwise); [`list_series`] lists them up front.
pub use series::load_series_with_progress;
pub use series::{collect_files, dir_has_dicom, is_dicom_file, list_series, SeriesInfo};

use super::{FormatError, LoadOptions, Loader, Result};
use crate::volume::{Dims, Frame, Grid, Volume};
use std::path::{Path, PathBuf};
use values::{Raw, Rescale};

/// Progress of a series load: called as (steps done, steps in all) from
/// the worker threads.
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// Reader for `.dcm` / `.dicom` files and anything with "DICM" at byte 128.
pub struct DicomLoader;

impl Loader for DicomLoader {
    fn name(&self) -> &'static str {
        "dicom"
    }
    fn sniff(&self, head: &[u8]) -> bool {
        head.get(128..132) == Some(b"DICM") || bare::sniff(head)
    }
    fn claims_name(&self, path: &Path) -> bool {
        path.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("dcm") || e.eq_ignore_ascii_case("dicom"))
    }
    fn load(&self, path: &Path, opts: &LoadOptions) -> Result<Volume> {
        load_file(path, opts)
    }
}

/// Load one file: its frames become the slices (one frame: depth 1).
pub fn load_file(path: &Path, opts: &LoadOptions) -> Result<Volume> {
    let (obj, h) = header::open(path, opts, false)?;
    pixels::check_supported(&h)?;
    // The layout holds a few words per frame: make sure the frames are
    // within the cap and in the file before it is built.
    let (_, stored) = pixels::sizes(&h, opts)?;
    pixels::check_frames_present(&obj, &h, stored)?;
    let f = multiframe::layout(&obj, &h);
    let dims = Dims::new(h.cols, h.rows, h.frames);
    // The volume's sample size: f32 when a fractional scale applies.
    let fractional = f
        .rescale
        .iter()
        .any(|r| r.slope != 1.0 || r.intercept.fract() != 0.0);
    let out_bytes = match (h.bits_allocated, fractional) {
        (32, _) | (_, true) => 4,
        (8, false) if h.samples > 1 || f.rescale.iter().all(|r| *r == Rescale::IDENTITY) => 1,
        _ => 2,
    };
    opts.check_size(
        || format!("{} as {out_bytes}-byte samples", h.describe()),
        dims.byte_count(h.samples as u8, out_bytes),
    )?;
    let raw = pixels::decode(&obj, &h, opts)?;
    let frame_len = h.frame_samples().unwrap_or(0) as usize;
    let raw = if f.order.iter().enumerate().all(|(k, &i)| k == i) {
        raw
    } else {
        raw.permute(&f.order, frame_len)
    };
    build(
        &h,
        vec![raw],
        Placement {
            dims,
            rescale: f.rescale,
            z_spacing: f.z_spacing,
            origin: f.origin,
            step: f.step,
            orientation: f.orientation,
            pixel_spacing: f.pixel_spacing,
            window: f.window,
            warnings: f.warnings,
        },
        opts,
    )
}

/// Load a folder holding DICOM files (see [`load_series_with_progress`]).
pub fn load_dir(dir: &Path, opts: &LoadOptions) -> Result<Volume> {
    load_series(&[dir.to_path_buf()], opts)
}

/// Load the series among `paths` (files, or folders to search).
pub fn load_series(paths: &[PathBuf], opts: &LoadOptions) -> Result<Volume> {
    load_series_with_progress(paths, opts, &|_, _| {})
}

/// Where the slices go and how their values scale.
struct Placement {
    dims: Dims,
    rescale: Vec<Rescale>,
    z_spacing: f64,
    origin: [f64; 3],
    /// World step between slices from their positions (None: the normal
    /// times `z_spacing`).
    step: Option<[f64; 3]>,
    orientation: Option<[f64; 6]>,
    pixel_spacing: Option<[f64; 2]>,
    window: Option<(f64, f64)>,
    warnings: Vec<String>,
}

/// The placement in LPS: column i is the row direction (ImageOrientation
/// Patient[0..3]) times the column spacing, column j the column direction
/// times the row spacing, column k the step between slice positions (the
/// normal times the slice spacing where positions do not give it). Without
/// ImageOrientationPatient there is no patient frame.
fn grid_of(p: &Placement, ps: [f64; 2]) -> Grid {
    let Some(iop) = p.orientation.filter(|o| geometry::normal(o).is_some()) else {
        return Grid::axis_aligned(p.dims, [ps[0], ps[1], p.z_spacing], p.origin);
    };
    let nrm = geometry::normal(&iop).unwrap_or([0.0, 0.0, 1.0]);
    let unit = |v: [f64; 3]| {
        let n = geometry::dot(v, v).sqrt();
        v.map(|x| x / n)
    };
    let (r, c) = (
        unit([iop[0], iop[1], iop[2]]),
        unit([iop[3], iop[4], iop[5]]),
    );
    // The slices' own direction (a gantry tilt shears it off the normal),
    // scaled so that one step along the normal is the slice spacing: a
    // missing slice (reported) does not stretch the others.
    let k = p
        .step
        .filter(|s| s.iter().all(|x| x.is_finite()))
        .map(unit)
        .filter(|d| geometry::dot(*d, nrm) > 0.1)
        .map_or(nrm.map(|x| x * p.z_spacing), |d| {
            let along = geometry::dot(d, nrm);
            d.map(|x| x * p.z_spacing / along)
        });
    Grid::from_columns(
        p.dims,
        [r.map(|x| x * ps[0]), c.map(|x| x * ps[1]), k],
        p.origin,
        Frame::Lps,
    )
}

/// Assemble the volume from the stored values of its slices (one buffer
/// per file, all of one kind) and their placement.
fn build(
    h: &header::Header,
    slabs: Vec<Raw>,
    mut p: Placement,
    opts: &LoadOptions,
) -> Result<Volume> {
    let raw = values::join(slabs);
    let channels = h.samples as u8;
    // Rows x columns x samples per pixel, as the header's frame_samples
    // (checked when the pixels were decoded).
    let frame_len = p.dims.w as usize * p.dims.h as usize * channels as usize;
    let samples = if channels == 1 {
        values::finish(raw, &p.rescale, frame_len)
    } else {
        values::finish(raw, &[], frame_len)
    };
    let mut warnings = std::mem::take(&mut p.warnings);
    let ps = match p.pixel_spacing {
        Some([r, c]) if r > 0.0 && c > 0.0 => [c, r],
        _ => {
            warnings.push("no PixelSpacing: x and y spacing set to 1".into());
            [1.0, 1.0]
        }
    };
    // The orientation and window in words, with the grid: all that the
    // volume takes from geometry.rs.
    let orientation = p.orientation.as_ref().map(geometry::describe);
    let window = p.window.map(window_text);
    let grid = grid_of(&p, ps);
    let metadata = metadata::build(h, orientation, window, opts.show_phi);
    let mut v = Volume::with_levels(grid, channels, vec![samples])?;
    // Grey values are physical (HU, Gy, MR intensity); colour is unorm.
    v.normalized = channels > 1;
    v.srgb = false;
    v.format = "dicom".into();
    v.metadata = metadata;
    v.warnings = warnings;
    Ok(v)
}

/// A window (centre, width) for the metadata.
fn window_text((c, w): (f64, f64)) -> String {
    format!("center {} width {}", geometry::num(c), geometry::num(w))
}

/// Put the file's name into an error from one file of a series.
fn at_file(e: FormatError, name: &str) -> FormatError {
    match e {
        FormatError::Incompatible(f) => FormatError::invalid(format!("{name}: not a {f} file")),
        FormatError::Io(e) => {
            FormatError::Io(std::io::Error::new(e.kind(), format!("{name}: {e}")))
        }
        FormatError::Invalid(m) if m.starts_with(name) => FormatError::Invalid(m),
        FormatError::Invalid(m) => FormatError::Invalid(format!("{name}: {m}")),
        FormatError::Unsupported(m) if m.starts_with(name) => FormatError::Unsupported(m),
        FormatError::Unsupported(m) => FormatError::Unsupported(format!("{name}: {m}")),
        FormatError::Truncated {
            what,
            expected,
            actual,
        } if !what.contains(name) => FormatError::Truncated {
            what: format!("{what} of {name}"),
            expected,
            actual,
        },
        FormatError::TooLarge { what, needed, cap } if !what.contains(name) => {
            FormatError::TooLarge {
                what: format!("{name}: {what}"),
                needed,
                cap,
            }
        }
        e => e,
    }
}

#[cfg(test)]
mod tests;
