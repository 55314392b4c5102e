//! HDF5 (`.h5`, `.hdf5`, `.he5`): tomography stacks (Data Exchange
//! `exchange/data`), ilastik and vigra exports, BigDataViewer pyramids, and
//! any numeric dataset of a simulation's file ([`read`] holds the reader).
//!
//! Read through the pure-Rust `rust-hdf5` crate, so the README's two
//! set-up commands need no HDF5 C library. Of the pure-Rust readers that
//! resolve here it is the one that reads every layout of the fixtures
//! (gzip, shuffle, LZF, scale-offset, Fletcher-32, compact storage, every
//! chunk index and the layout version HDF5 2.0 writes); hdf5-pure fails on
//! the last, hdf5-reader lacks LZF, Blosc and Zstandard.
//!
//! `--dataset PATH` picks a dataset; the default is the largest of three
//! or more dimensions (else the largest), and `info` lists them all.
//! Named axes (DIMENSION_LABELS, `axistags`) are used by name; a channel
//! axis of up to 4 entries becomes channels, a longer one components
//! (`--component`), a time axis frames (`--frame`). A BigDataViewer file
//! opens its first time point and setup, with the coarser levels as mips
//! where they halve each axis. `element_size_um` gives the spacing in µm.

mod attrs;
pub mod layout;
pub mod read;
#[cfg(test)]
mod tests;
mod types;

use super::axes::{self, FramePick, Plan};
use super::nrrd::elements::{pick_frame, Elem};
use super::{FormatError, LoadOptions, Loader, Result};
use crate::volume::{ChannelSemantics, Dims, Grid, Samples, SourceFacts, Volume};
use read::{DatasetInfo, Hdf5Error, Hdf5File};
use serde_json::json;
use std::path::Path;

/// Reader for HDF5 files.
pub struct Hdf5Loader;

impl From<Hdf5Error> for FormatError {
    fn from(e: Hdf5Error) -> Self {
        match e {
            Hdf5Error::Io(e) => FormatError::Io(e),
            Hdf5Error::Unsupported(s) => FormatError::Unsupported(s),
            Hdf5Error::TooLarge { what, needed, cap } => {
                FormatError::TooLarge { what, needed, cap }
            }
            other => FormatError::Invalid(other.to_string()),
        }
    }
}

impl Loader for Hdf5Loader {
    fn name(&self) -> &'static str {
        "hdf5"
    }
    fn sniff(&self, head: &[u8]) -> bool {
        read::sniff(head)
    }
    fn claims_name(&self, path: &Path) -> bool {
        path.extension().and_then(|e| e.to_str()).is_some_and(|e| {
            ["h5", "hdf5", "he5", "hdf"]
                .iter()
                .any(|x| e.eq_ignore_ascii_case(x))
        })
    }
    fn load(&self, path: &Path, opts: &LoadOptions) -> Result<Volume> {
        let head = super::io::read_head(path, 4096)?;
        if !read::sniff(&head) {
            return Err(FormatError::Incompatible("HDF5"));
        }
        let file = Hdf5File::open(path)?;
        let list = file.list()?;
        let index = pick(&list, opts.dataset.as_deref())?;
        load_dataset(&file, &list, index, opts)
    }
}

fn numeric(d: &DatasetInfo) -> bool {
    d.unreadable.is_none() && !d.shape.is_empty() && dtype_elem(&d.dtype).is_some()
}

/// The element type of a numpy dtype name ("uint16", ">i2", "float64").
fn dtype_elem(dtype: &str) -> Option<Elem> {
    let t = dtype.trim_start_matches(['<', '>', '=', '|']);
    Some(match t {
        "int8" | "i1" => Elem::I8,
        "uint8" | "u1" => Elem::U8,
        "int16" | "i2" => Elem::I16,
        "uint16" | "u2" => Elem::U16,
        "int32" | "i4" => Elem::I32,
        "uint32" | "u4" => Elem::U32,
        "int64" | "i8" => Elem::I64,
        "uint64" | "u8" => Elem::U64,
        "float32" | "f4" => Elem::F32,
        "float64" | "f8" => Elem::F64,
        _ => return None,
    })
}

fn elements(d: &DatasetInfo) -> u64 {
    d.shape.iter().fold(1u64, |a, &n| a.saturating_mul(n))
}

/// `--dataset PATH`, else the finest BigDataViewer level, else the largest
/// dataset of three or more dimensions, else the largest.
fn pick(list: &[DatasetInfo], want: Option<&str>) -> Result<usize> {
    if let Some(w) = want {
        let w = w.trim_matches('/');
        return list.iter().position(|d| d.path == w).ok_or_else(|| {
            FormatError::invalid(format!(
                "--dataset {w}: no such dataset (the file has {})",
                list.iter()
                    .map(|d| d.path.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        });
    }
    if let Some(first) = read::bdv_levels(list).and_then(|l| l.into_iter().next()) {
        if let Some(i) = list.iter().position(|d| d.path == first && numeric(d)) {
            return Ok(i);
        }
    }
    let best = |min_rank: usize| {
        list.iter()
            .enumerate()
            .filter(|(_, d)| numeric(d) && d.shape.len() >= min_rank)
            .max_by_key(|(i, d)| (elements(d), std::cmp::Reverse(*i)))
            .map(|(i, _)| i)
    };
    best(3).or_else(|| best(1)).ok_or_else(|| {
        FormatError::invalid(format!(
            "the file holds no numeric dataset volscope can show ({} datasets: {})",
            list.len(),
            list.iter()
                .map(|d| format!("{} {}", d.path, d.dtype))
                .collect::<Vec<_>>()
                .join(", ")
        ))
    })
}

fn load_dataset(
    file: &Hdf5File,
    list: &[DatasetInfo],
    index: usize,
    opts: &LoadOptions,
) -> Result<Volume> {
    let d = &list[index];
    if let Some(why) = &d.unreadable {
        return Err(FormatError::invalid(format!("dataset {}: {why}", d.path)));
    }
    let elem = dtype_elem(&d.dtype).ok_or_else(|| {
        FormatError::Unsupported(format!("dataset {} of type {}", d.path, d.dtype))
    })?;
    let roles = axes::roles(&d.shape, d.axis_labels.as_deref())?;
    let plan = Plan::new(&d.shape, &roles)?;
    let mut warnings = Vec::new();
    let frame = pick_frame(d.shape.len(), plan.frames as u64, opts.frame, &mut warnings)? as usize;
    if plan.components > 4 {
        if opts.component >= plan.components {
            return Err(FormatError::invalid(format!(
                "--component {} is out of range: dataset {} has {} components",
                opts.component, d.path, plan.components
            )));
        }
        warnings.push(format!(
            "dataset {} has {} components; showing component {} (choose with --component)",
            d.path, plan.components, opts.component
        ));
    }
    let (_, values) = file.read(&d.path, opts.max_bytes)?;
    let (level0, widened) = values.to_samples(&FramePick {
        plan: &plan,
        t: frame,
        one: opts.component,
    });
    drop(values);
    let dims = Dims::new(plan.dims[0], plan.dims[1], plan.dims[2]);
    let (spacing, unit) = spacing_of(d);
    let grid = Grid::axis_aligned(dims, spacing, [0.0; 3]);
    let mut levels = vec![level0];
    levels.extend(bdv_mips(
        file,
        list,
        d,
        dims,
        plan.channels,
        opts,
        &mut warnings,
    ));
    let mut v = Volume::with_levels(grid, plan.channels as u8, levels)?;
    v.normalized = plan.channels > 1 && elem == Elem::U8;
    v.semantics = if plan.channels == 1 {
        ChannelSemantics::Scalar
    } else {
        ChannelSemantics::default_for(plan.channels as u8)
    };
    v.format = "hdf5".into();
    warnings.extend(widened);
    v.warnings = warnings;
    v.metadata.push(("dataset".into(), d.path.clone()));
    v.metadata.push(("type".into(), d.dtype.clone()));
    if let Some(l) = &d.axis_labels {
        v.metadata.push(("axes".into(), l.join(", ")));
    }
    if let Some(c) = &d.chunks {
        v.metadata.push(("chunks".into(), format!("{c:?}")));
    }
    if !d.filters.is_empty() {
        v.metadata.push(("filters".into(), d.filters.join(", ")));
    }
    if let Some(u) = unit {
        v.metadata.push(("space units".into(), u.into()));
    }
    v.metadata.extend(d.attrs.iter().take(16).cloned());
    v.source = SourceFacts {
        chosen: Some((index, d.path.clone())),
        contents_kind: "datasets",
        contents: list
            .iter()
            .map(|d| {
                json!({
                    "path": d.path, "shape": d.shape, "dtype": d.dtype,
                    "chunks": d.chunks, "compression": d.compression,
                    "axes": d.axis_labels, "unreadable": d.unreadable,
                })
            })
            .collect(),
        ..SourceFacts::default()
    };
    Ok(v)
}

/// `element_size_um` (z, y, x, as ilastik and Fiji write it), in µm.
fn spacing_of(d: &DatasetInfo) -> ([f64; 3], Option<&'static str>) {
    let Some((_, text)) = d.attrs.iter().find(|(k, _)| k == "element_size_um") else {
        return ([1.0; 3], None);
    };
    let nums: Vec<f64> = text
        .split(|c: char| {
            !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e' || c == 'E' || c == '+')
        })
        .filter_map(|s| s.parse().ok())
        .collect();
    match nums[..] {
        [z, y, x] if [x, y, z].iter().all(|v| v.is_finite() && *v > 0.0) => ([x, y, z], Some("µm")),
        _ => ([1.0; 3], None),
    }
}

/// A BigDataViewer file's coarser levels of the chosen one, as mips, while
/// each halves every axis as volscope's chain does (rounding down).
fn bdv_mips(
    file: &Hdf5File,
    list: &[DatasetInfo],
    d: &DatasetInfo,
    dims: Dims,
    channels: usize,
    opts: &LoadOptions,
    warnings: &mut Vec<String>,
) -> Vec<Samples> {
    let Some(levels) = read::bdv_levels(list) else {
        return Vec::new();
    };
    if levels.first() != Some(&d.path) || channels != 1 {
        return Vec::new();
    }
    let mut out = Vec::new();
    for (n, path) in levels.iter().enumerate().skip(1) {
        let Some(info) = list.iter().find(|x| &x.path == path) else {
            break;
        };
        let Ok(roles) = axes::roles(&info.shape, info.axis_labels.as_deref()) else {
            break;
        };
        let Ok(plan) = Plan::new(&info.shape, &roles) else {
            break;
        };
        if plan.dims != dims.mip(n as u32).to_array() || plan.channels != 1 {
            warnings.push(format!(
                "BigDataViewer level {n} ({path}) is {:?}, not half of the level above: levels from it on are not used",
                plan.dims
            ));
            break;
        }
        match file.read(path, opts.max_bytes) {
            Ok((_, values)) => out.push(
                values
                    .to_samples(&FramePick {
                        plan: &plan,
                        t: 0,
                        one: 0,
                    })
                    .0,
            ),
            Err(e) => {
                warnings.push(format!(
                    "BigDataViewer level {n} ({path}) was not read: {e}"
                ));
                break;
            }
        }
    }
    out
}
