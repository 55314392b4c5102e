//! A folder or a set of files holding single-slice DICOM images: grouped by
//! SeriesInstanceUID, sorted by ImagePositionPatient projected on the slice
//! normal (never by file name or InstanceNumber, which need not follow the
//! anatomy), z spacing from the positions, with warnings that say where
//! spacing is uneven or a slice is missing.
//!
//! Files are read in two parallel passes: headers only (to group, sort and
//! check), then the pixel data of the chosen series.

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

/// Folders deeper than this below the one given are not searched.
const MAX_DEPTH: usize = 4;
/// More files than this in one folder tree is refused, not scanned.
const MAX_FILES: usize = 100_000;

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

/// True when a file looks like DICOM: a .dcm/.dicom name, or "DICM" at
/// byte 128 (files named for another format are not opened). DICOMDIR
/// index files are not images and are left out.
pub fn is_dicom_file(path: &Path) -> bool {
    if path
        .file_name()
        .is_some_and(|n| n.eq_ignore_ascii_case("DICOMDIR"))
    {
        return false;
    }
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("dcm") || e.eq_ignore_ascii_case("dicom"))
    {
        return true;
    }
    // Files of the other formats a volume folder holds are not opened.
    const OTHERS: [&str; 16] = [
        "png", "exr", "tif", "tiff", "jpg", "jpeg", "bmp", "raw", "nrrd", "nhdr", "nii", "gz",
        "mha", "mhd", "dds", "ktx2",
    ];
    if path
        .extension()
        .is_some_and(|e| OTHERS.iter().any(|o| e.eq_ignore_ascii_case(o)))
    {
        return false;
    }
    super::super::io::read_head(path, 4096)
        .map(|h| h.get(128..132) == Some(b"DICM") || super::bare::sniff(&h))
        .unwrap_or(false)
}

/// The DICOM files in a folder and its subfolders (a few levels down, as
/// exported from a CD or PACS), sorted by path. Hidden entries and links to
/// folders are skipped.
pub fn collect_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let mut seen = 0usize;
    walk(dir, 0, &mut out, &mut seen)?;
    out.sort();
    Ok(out)
}

fn walk(dir: &Path, depth: usize, out: &mut Vec<PathBuf>, seen: &mut usize) -> Result<()> {
    let mut entries: Vec<_> = std::fs::read_dir(dir)?.filter_map(|e| e.ok()).collect();
    entries.sort_by_key(|e| e.file_name());
    for e in entries {
        if e.file_name().to_string_lossy().starts_with('.') {
            continue;
        }
        let Ok(ft) = e.file_type() else { continue };
        let p = e.path();
        if ft.is_dir() {
            if depth < MAX_DEPTH {
                walk(&p, depth + 1, out, seen)?;
            }
        } else if p.is_file() {
            *seen += 1;
            if *seen > MAX_FILES {
                return Err(FormatError::invalid(format!(
                    "more than {MAX_FILES} files below {}: pick the series folder itself",
                    dir.display()
                )));
            }
            if is_dicom_file(&p) {
                out.push(p);
            }
        }
    }
    Ok(())
}

/// True when a folder (or a subfolder, a few levels down) holds a DICOM file.
pub fn dir_has_dicom(dir: &Path) -> bool {
    fn any(dir: &Path, depth: usize, budget: &mut usize) -> bool {
        let Ok(rd) = std::fs::read_dir(dir) else {
            return false;
        };
        let mut subdirs = Vec::new();
        for e in rd.filter_map(|e| e.ok()) {
            if *budget == 0 {
                return false;
            }
            *budget -= 1;
            if e.file_name().to_string_lossy().starts_with('.') {
                continue;
            }
            let Ok(ft) = e.file_type() else { continue };
            let p = e.path();
            if ft.is_dir() {
                subdirs.push(p);
            } else if p.is_file() && is_dicom_file(&p) {
                return true;
            }
        }
        depth < MAX_DEPTH && subdirs.iter().any(|d| any(d, depth + 1, budget))
    }
    let mut budget = 10_000;
    any(dir, 0, &mut budget)
}

/// Files given, with folders among them replaced by the DICOM files in them.
fn expand(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            out.extend(collect_files(p)?);
        } else {
            out.push(p.clone());
        }
    }
    out.sort();
    out.dedup();
    Ok(out)
}

/// The name of a file in messages.
pub fn name(p: &Path) -> String {
    p.file_name().map_or_else(
        || p.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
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

fn same_layout(a: &Header, b: &Header) -> bool {
    (
        a.rows,
        a.cols,
        a.samples,
        a.bits_allocated,
        a.signed,
        &a.photometric,
    ) == (
        b.rows,
        b.cols,
        b.samples,
        b.bits_allocated,
        b.signed,
        &b.photometric,
    )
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
    pixels::check_supported(&first).map_err(|e| at_file(e, &name(&s[0].path)))?;
    for e in &s {
        if e.h.frames > 1 {
            return Err(FormatError::Unsupported(format!(
                "a series of multi-frame files ({} has {} frames; open each file on its own)",
                name(&e.path),
                e.h.frames
            )));
        }
        if !same_layout(&first, &e.h) {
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
    let mut warnings = Vec::new();
    let iop = match first.orientation {
        Some(o) => Some(o),
        None => {
            warnings.push(format!(
                "{} has no ImageOrientationPatient: slices taken as axial",
                name(&s[0].path)
            ));
            None
        }
    };
    if let Some(o) = &iop {
        for e in &s {
            if let Some(p) = &e.h.orientation {
                if o.iter().zip(p).any(|(a, b)| (a - b).abs() > 1e-3) {
                    return Err(FormatError::invalid(format!(
                        "the slices do not share one orientation: {} is {}, {} is {}",
                        name(&s[0].path),
                        geometry::describe(o),
                        name(&e.path),
                        geometry::describe(p)
                    )));
                }
            }
        }
    }
    let nrm = iop
        .as_ref()
        .and_then(geometry::normal)
        .unwrap_or([0.0, 0.0, 1.0]);
    let mut placed = if let Some(missing) = s.iter().find(|e| e.h.position.is_none()) {
        warnings.push(format!(
            "{} has no ImagePositionPatient: slices ordered by InstanceNumber, z spacing from the header",
            name(&missing.path)
        ));
        s.sort_by_key(|e| e.h.instance.unwrap_or(i64::MAX));
        None
    } else {
        let key = |e: &Entry| e.h.position.map_or(0.0, |p| dot(p, nrm));
        s.sort_by(|a, b| {
            key(a)
                .total_cmp(&key(b))
                .then(a.h.instance.cmp(&b.h.instance))
        });
        Some(s.iter().map(key).collect::<Vec<f64>>())
    };
    if let Some(z) = &placed {
        let (kept, z2, w) = one_volume(std::mem::take(&mut s), z, opts)?;
        s = kept;
        warnings.extend(w);
        placed = Some(z2);
    }
    let z_spacing = match &placed {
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
    };
    if let (Some(a), Some(b)) = (s[0].h.position, s[s.len() - 1].h.position) {
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let along = dot(d, nrm);
        let side = [
            d[0] - along * nrm[0],
            d[1] - along * nrm[1],
            d[2] - along * nrm[2],
        ];
        let drift = dot(side, side).sqrt();
        let px = first.pixel_spacing.map_or(1.0, |p| p[0].min(p[1]));
        if drift > 0.5 * px {
            warnings.push(format!(
                "slice positions drift {} mm sideways from {} to {} (gantry tilt?): the volume is shown unsheared",
                geometry::num(drift),
                name(&s[0].path),
                name(&s[s.len() - 1].path)
            ));
        }
    }
    let frame_len = first.frame_samples().unwrap_or(0) as usize;
    let depth = u32::try_from(s.len()).map_err(|_| FormatError::invalid("too many slices"))?;
    let dims = Dims::new(first.cols, first.rows, depth);
    opts.check_size(
        || format!("a series of {} slices of {}", s.len(), first.describe()),
        dims.byte_count(first.samples as u8, 4),
    )?;
    let done = AtomicUsize::new(s.len().min(total / 2));
    let slabs: Vec<Result<Raw>> = s
        .par_iter()
        .map(|e| {
            let r = (|| {
                let (obj, h) = header::open(&e.path, opts, false)?;
                if !same_layout(&first, &h) {
                    return Err(FormatError::invalid("the file changed while it was read"));
                }
                let raw = pixels::decode(&obj, &h, opts)?;
                if raw.len() != frame_len {
                    return Err(FormatError::invalid(format!(
                        "decoded {} samples where {} has {frame_len}",
                        raw.len(),
                        h.describe()
                    )));
                }
                Ok(raw)
            })()
            .map_err(|err| at_file(err, &name(&e.path)));
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            r
        })
        .collect();
    let mut slabs = slabs.into_iter();
    let mut raw = slabs
        .next()
        .ok_or_else(|| FormatError::invalid("empty series"))??;
    for r in slabs {
        if !raw.append(r?) {
            return Err(FormatError::invalid(
                "slices decode to different sample types",
            ));
        }
    }
    let rescale: Vec<Rescale> = s.iter().map(|e| file_rescale(&e.h)).collect();
    let window = first.window;
    build(
        &first,
        raw,
        Placement {
            dims,
            rescale,
            z_spacing,
            origin: s[0].h.position.unwrap_or([0.0; 3]),
            step: match (&placed, s[0].h.position, s[s.len() - 1].h.position) {
                (Some(_), Some(a), Some(b)) => super::multiframe::step_between(a, b, s.len()),
                _ => None,
            },
            orientation: iop,
            pixel_spacing: first.pixel_spacing,
            window,
            warnings,
        },
        opts,
    )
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
