//! A folder or a set of files holding single-slice DICOM images: grouped by
//! SeriesInstanceUID, sorted by ImagePositionPatient projected on the slice
//! normal (never by file name or InstanceNumber, which need not follow the
//! anatomy), z spacing from the positions, with warnings that say where
//! spacing is uneven or a slice is missing.
//!
//! Files are read in two parallel passes: headers only (to group, sort and
//! check), then the pixel data of the chosen series, where only the pixel
//! data element is parsed, from where the header pass found it.

use super::super::{FormatError, LoadOptions, Result};
use super::geometry::{self, dot};
use super::header::{self, Header};
use super::multiframe::file_rescale;
use super::values::{Raw, Rescale};
use super::{at_file, build, pixels, Placement, Progress};
use crate::volume::{Dims, Volume};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use super::files::expand;
pub use super::files::{collect_files, dir_has_dicom, is_dicom_file};

/// One series found among the files, for listing and picking.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SeriesInfo {
    /// SeriesInstanceUID ("(none)" for files without one).
    pub uid: String,
    /// Modality.
    pub modality: Option<String>,
    /// SeriesDescription.
    pub description: Option<String>,
    /// Number of files.
    pub files: usize,
    /// Columns × rows of the first file.
    pub size: (u32, u32),
}

impl std::fmt::Display for SeriesInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}  {}  \"{}\"  {} file{}, {}x{}",
            self.uid,
            self.modality.as_deref().unwrap_or("?"),
            self.description.as_deref().unwrap_or(""),
            self.files,
            if self.files == 1 { "" } else { "s" },
            self.size.0,
            self.size.1
        )
    }
}

struct Entry {
    path: PathBuf,
    h: Header,
}

/// Read every header in parallel. Files without pixel data (structure
/// sets, plans, reports) are set aside and counted.
fn read_headers(
    files: &[PathBuf],
    opts: &LoadOptions,
    progress: Progress<'_>,
    total: usize,
) -> Result<(Vec<Entry>, Vec<String>)> {
    let done = AtomicUsize::new(0);
    let r: Vec<Result<Entry>> = files
        .par_iter()
        .map(|p| {
            let h = header::open(p, opts, true)
                .map(|(_, h)| h)
                .map_err(|e| at_file(e, &name(p)));
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            Ok(Entry {
                path: p.clone(),
                h: h?,
            })
        })
        .collect();
    let mut entries = Vec::new();
    let mut skipped = Vec::new();
    for e in r {
        let e = e?;
        if e.h.has_pixels {
            entries.push(e);
        } else {
            skipped.push(format!(
                "{} ({})",
                name(&e.path),
                e.h.modality.as_deref().unwrap_or("no pixel data")
            ));
        }
    }
    Ok((entries, skipped))
}

fn group(entries: Vec<Entry>) -> BTreeMap<String, Vec<Entry>> {
    let mut g: BTreeMap<String, Vec<Entry>> = BTreeMap::new();
    for e in entries {
        let uid = e.h.series_uid.clone().unwrap_or_else(|| "(none)".into());
        g.entry(uid).or_default().push(e);
    }
    g
}

fn info(uid: &str, v: &[Entry]) -> SeriesInfo {
    let h = &v[0].h;
    SeriesInfo {
        uid: uid.to_string(),
        modality: h.modality.clone(),
        description: h.series_description.clone(),
        files: v.len(),
        size: (h.cols, h.rows),
    }
}

/// The image series among `paths` (files or folders), without reading
/// pixel data.
pub fn list_series(paths: &[PathBuf], opts: &LoadOptions) -> Result<Vec<SeriesInfo>> {
    let files = expand(paths)?;
    let (entries, _) = read_headers(&files, opts, &|_, _| {}, files.len())?;
    Ok(group(entries).iter().map(|(u, v)| info(u, v)).collect())
}

fn listing(g: &BTreeMap<String, Vec<Entry>>) -> String {
    g.iter()
        .map(|(u, v)| format!("\n  {}", info(u, v)))
        .collect()
}

/// Pick the series: `opts.series` (a UID, or a prefix of just one), else
/// the only one there is.
fn choose(mut g: BTreeMap<String, Vec<Entry>>, opts: &LoadOptions) -> Result<Vec<Entry>> {
    if let Some(want) = &opts.series {
        let hits: Vec<String> = if g.contains_key(want) {
            vec![want.clone()]
        } else {
            g.keys()
                .filter(|k| k.starts_with(want.as_str()))
                .cloned()
                .collect()
        };
        return match hits.as_slice() {
            [one] => Ok(g.remove(one).unwrap_or_default()),
            [] => Err(FormatError::invalid(format!(
                "no series {want} here; the series are:{}",
                listing(&g)
            ))),
            _ => Err(FormatError::invalid(format!(
                "--series {want} matches {} series; give more of the UID:{}",
                hits.len(),
                listing(&g)
            ))),
        };
    }
    if g.len() > 1 {
        return Err(FormatError::invalid(format!(
            "{} series here; pick one with --series UID:{}",
            g.len(),
            listing(&g)
        )));
    }
    Ok(g.into_values().next().unwrap_or_default())
}

/// Load the one series among `paths` (files or folders), or the one named
/// by `opts.series`, reporting progress as (done, total) steps from the
/// worker threads.
pub fn load_series_with_progress(
    paths: &[PathBuf],
    opts: &LoadOptions,
    progress: Progress<'_>,
) -> Result<Volume> {
    let files = expand(paths)?;
    if files.is_empty() {
        return Err(FormatError::invalid("no DICOM files found"));
    }
    let total = files.len() * 2;
    let (entries, skipped) = read_headers(&files, opts, progress, total)?;
    if entries.is_empty() {
        return Err(FormatError::invalid(format!(
            "none of the {} DICOM files holds an image",
            files.len()
        )));
    }
    let series = choose(group(entries), opts)?;
    let mut v = if series.len() == 1 {
        let v = super::load_file(&series[0].path, opts)
            .map_err(|e| at_file(e, &name(&series[0].path)))?;
        progress(total, total);
        v
    } else {
        stack(series, opts, progress, total)?
    };
    if !skipped.is_empty() {
        let shown = skipped.len().min(5);
        let mut w = format!(
            "left out {} file{} without an image: {}",
            skipped.len(),
            if skipped.len() == 1 { "" } else { "s" },
            skipped[..shown].join(", ")
        );
        if skipped.len() > shown {
            w.push_str(", ...");
        }
        v.warnings.push(w);
    }
    Ok(v)
}

/// Sort, check and read a series of two or more files.
fn stack(
    mut s: Vec<Entry>,
    opts: &LoadOptions,
    progress: Progress<'_>,
    total: usize,
) -> Result<Volume> {
    s.sort_by(|a, b| a.path.cmp(&b.path));
    let first = s[0].h.clone();
    let (iop, mut warnings) = check_slices(&s, &first)?;
    let nrm = iop
        .as_ref()
        .and_then(geometry::normal)
        .unwrap_or([0.0, 0.0, 1.0]);
    let (s, placed) = order_slices(s, nrm, opts, &mut warnings)?;
    let z_spacing = slice_spacing(&s, &first, placed.as_deref(), &mut warnings);
    if let Some(w) = drift(&s, &first, nrm) {
        warnings.push(w);
    }
    let depth = u32::try_from(s.len()).map_err(|_| FormatError::invalid("too many slices"))?;
    let dims = Dims::new(first.cols, first.rows, depth);
    opts.check_size(
        || format!("a series of {} slices of {}", s.len(), first.describe()),
        dims.byte_count(first.samples as u8, 4),
    )?;
    let raw = read_slices(&s, opts, progress, total)?;
    let rescale: Vec<Rescale> = s.iter().map(|e| file_rescale(&e.h)).collect();
    let (a, b) = (s[0].h.position, s[s.len() - 1].h.position);
    build(
        &first,
        raw,
        Placement {
            dims,
            rescale,
            z_spacing,
            origin: a.unwrap_or([0.0; 3]),
            step: match (&placed, a, b) {
                (Some(_), Some(a), Some(b)) => super::multiframe::step_between(a, b, s.len()),
                _ => None,
            },
            orientation: iop,
            pixel_spacing: first.pixel_spacing,
            window: first.window,
            warnings,
        },
        opts,
    )
}

/// The slices one volume can hold: single frames of one layout and one
/// orientation. Returns the orientation (None, with a warning, where the
/// first file has none).
fn check_slices(s: &[Entry], first: &Header) -> Result<(Option<[f64; 6]>, Vec<String>)> {
    pixels::check_supported(first).map_err(|e| at_file(e, &name(&s[0].path)))?;
    for e in s {
        if e.h.frames > 1 {
            return Err(FormatError::Unsupported(format!(
                "a series of multi-frame files ({} has {} frames; open each file on its own)",
                name(&e.path),
                e.h.frames
            )));
        }
        if !pixels::same_layout(first, &e.h) {
            return Err(FormatError::invalid(format!(
                "the slices of this series differ in size or type: {} is {} {}, {} is {} {}",
                name(&s[0].path),
                first.describe(),
                first.photometric,
                name(&e.path),
                e.h.describe(),
                e.h.photometric
            )));
        }
    }
    let Some(o) = first.orientation else {
        let w = format!(
            "{} has no ImageOrientationPatient: slices taken as axial",
            name(&s[0].path)
        );
        return Ok((None, vec![w]));
    };
    for e in s {
        if let Some(p) = &e.h.orientation {
            if o.iter().zip(p).any(|(a, b)| (a - b).abs() > 1e-3) {
                return Err(FormatError::invalid(format!(
                    "the slices do not share one orientation: {} is {}, {} is {}",
                    name(&s[0].path),
                    geometry::describe(&o),
                    name(&e.path),
                    geometry::describe(p)
                )));
            }
        }
    }
    Ok((Some(o), Vec::new()))
}

/// The slices in order along the normal `nrm`, one volume of a 4D series
/// kept, with each one's position along it; by InstanceNumber, and no
/// positions, where a file has no ImagePositionPatient.
fn order_slices(
    mut s: Vec<Entry>,
    nrm: [f64; 3],
    opts: &LoadOptions,
    warnings: &mut Vec<String>,
) -> Result<(Vec<Entry>, Option<Vec<f64>>)> {
    if let Some(missing) = s.iter().find(|e| e.h.position.is_none()) {
        warnings.push(format!(
            "{} has no ImagePositionPatient: slices ordered by InstanceNumber, z spacing from the header",
            name(&missing.path)
        ));
        s.sort_by_key(|e| e.h.instance.unwrap_or(i64::MAX));
        return Ok((s, None));
    }
    let key = |e: &Entry| e.h.position.map_or(0.0, |p| dot(p, nrm));
    s.sort_by(|a, b| {
        key(a)
            .total_cmp(&key(b))
            .then(a.h.instance.cmp(&b.h.instance))
    });
    let z: Vec<f64> = s.iter().map(key).collect();
    let (kept, z, w) = one_volume(s, &z, opts)?;
    warnings.extend(w);
    Ok((kept, Some(z)))
}

/// The spacing between slices: from their positions where they have them,
/// else from the header's SpacingBetweenSlices or SliceThickness.
fn slice_spacing(
    s: &[Entry],
    first: &Header,
    placed: Option<&[f64]>,
    warnings: &mut Vec<String>,
) -> f64 {
    match placed {
        Some(z) => {
            let names: Vec<String> = s.iter().map(|e| name(&e.path)).collect();
            match geometry::spacing(z, &|i| names[i].clone()) {
                Some((sp, w)) => {
                    warnings.extend(w);
                    sp
                }
                None => first.slice_thickness.unwrap_or(1.0),
            }
        }
        None => first
            .spacing_between
            .or(first.slice_thickness)
            .filter(|t| *t > 0.0)
            .unwrap_or(1.0),
    }
}

/// A warning where the positions drift sideways by more than half a pixel
/// from the first slice to the last (a gantry tilt the volume does not
/// shear for).
fn drift(s: &[Entry], first: &Header, nrm: [f64; 3]) -> Option<String> {
    let (a, b) = (s[0].h.position?, s[s.len() - 1].h.position?);
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let along = dot(d, nrm);
    let side = [
        d[0] - along * nrm[0],
        d[1] - along * nrm[1],
        d[2] - along * nrm[2],
    ];
    let drift = dot(side, side).sqrt();
    let px = first.pixel_spacing.map_or(1.0, |p| p[0].min(p[1]));
    (drift > 0.5 * px).then(|| {
        format!(
            "slice positions drift {} mm sideways from {} to {} (gantry tilt?): the volume is shown unsheared",
            geometry::num(drift),
            name(&s[0].path),
            name(&s[s.len() - 1].path)
        )
    })
}

/// Each slice's pixels, read once, in parallel, in order; all of one
/// sample type.
fn read_slices(
    s: &[Entry],
    opts: &LoadOptions,
    progress: Progress<'_>,
    total: usize,
) -> Result<Vec<Raw>> {
    let done = AtomicUsize::new(s.len().min(total / 2));
    let slabs: Vec<Result<Raw>> = s
        .par_iter()
        .map(|e| {
            let r =
                pixels::read_slice(&e.path, &e.h, opts).map_err(|err| at_file(err, &name(&e.path)));
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            r
        })
        .collect();
    let mut out: Vec<Raw> = Vec::with_capacity(slabs.len());
    for r in slabs {
        let r = r?;
        if out
            .first()
            .is_some_and(|f| std::mem::discriminant(f) != std::mem::discriminant(&r))
        {
            return Err(FormatError::invalid(
                "slices decode to different sample types",
            ));
        }
        out.push(r);
    }
    if out.is_empty() {
        return Err(FormatError::invalid("empty series"));
    }
    Ok(out)
}

/// Keep one volume of a series whose positions repeat: a 4D series (the
/// same positions once per time point) gives the volume `opts.frame`; any
/// other repeat is a duplicate slice, an error that names both files.
fn one_volume(
    s: Vec<Entry>,
    z: &[f64],
    opts: &LoadOptions,
) -> Result<(Vec<Entry>, Vec<f64>, Vec<String>)> {
    const TOL: f64 = 0.01;
    let mut clusters: Vec<Vec<usize>> = Vec::new();
    for i in 0..z.len() {
        match clusters.last_mut() {
            Some(c) if (z[i] - z[c[0]]).abs() < TOL => c.push(i),
            _ => clusters.push(vec![i]),
        }
    }
    if clusters.len() == z.len() {
        return Ok((s, z.to_vec(), Vec::new()));
    }
    let k = clusters[0].len();
    if clusters.iter().any(|c| c.len() != k) || clusters.len() < 2 {
        let c = clusters
            .iter()
            .find(|c| c.len() > 1)
            .cloned()
            .unwrap_or_default();
        let (a, b) = (
            c.first().copied().unwrap_or(0),
            c.get(1).copied().unwrap_or(0),
        );
        return Err(FormatError::invalid(format!(
            "{} and {} are both at z = {}: a duplicate slice, or a series that mixes acquisitions",
            name(&s[a].path),
            name(&s[b].path),
            geometry::num(z[a])
        )));
    }
    if opts.frame >= k {
        return Err(FormatError::invalid(format!(
            "--frame {}: this series holds {k} volumes (0 to {})",
            opts.frame,
            k - 1
        )));
    }
    let mut keep = Vec::with_capacity(clusters.len());
    for c in &clusters {
        let mut c = c.clone();
        c.sort_by(|&a, &b| {
            let (x, y) = (&s[a].h, &s[b].h);
            (x.temporal, x.acquisition, x.instance)
                .cmp(&(y.temporal, y.acquisition, y.instance))
                .then(s[a].path.cmp(&s[b].path))
        });
        keep.push(c[opts.frame]);
    }
    let z2 = keep.iter().map(|&i| z[i]).collect();
    let mut slots: Vec<Option<Entry>> = s.into_iter().map(Some).collect();
    let kept = keep.iter().filter_map(|&i| slots[i].take()).collect();
    let w = vec![format!(
        "the series holds {k} volumes at the same {} positions (4D): loaded volume {} (choose with --frame)",
        clusters.len(),
        opts.frame
    )];
    Ok((kept, z2, w))
}

/// The name of a file in messages.
pub fn name(p: &Path) -> String {
    p.file_name().map_or_else(
        || p.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}
