//! Zarr v2 and v3 stores and OME-NGFF images in them, from a folder (and,
//! through the same store interface, from a URL).
//!
//! Arrays are read through zarrs: every codec it ships (blosc, gzip, zlib,
//! zstd, bz2, crc32c, sharding, transpose) and numcodecs' lz4 ([`lz4`]).
//! Voxel axes are the array's axes reversed, fastest first; named axes (v3
//! `dimension_names`, NGFF `axes`) are used by name, `c` becoming channels
//! (at most 4) or components and `t` frames, as for HDF5 ([`super::axes`]).
//! A 1-D array opens as w×1×1 and a 2-D one as w×h×1.

pub mod http;
mod image;
pub mod lz4;
pub mod ngff;
mod node;
mod open;
mod read;
pub mod regions;
#[cfg(test)]
mod tests;
pub mod write;

use super::axes::{self, FramePick, Plan, Role};
use super::nrrd::elements::pick_frame;
use super::scalar::Scalar;
use super::{FormatError, LoadOptions, Result};
use crate::volume::{ChannelSemantics, Dims, Grid, SourceFacts, Volume};
use node::{Kind, Node};
use serde_json::{json, Value};
use std::path::Path;
use std::sync::Arc;
use zarrs::array::Array;
use zarrs::storage::ReadableStorage;

/// What can go wrong reading a store.
#[derive(Debug, thiserror::Error)]
pub enum ZarrError {
    /// The store could not be read (I/O, network).
    #[error("{0}")]
    Store(String),
    /// Metadata that is not what Zarr or NGFF say.
    #[error("{0}")]
    Invalid(String),
    /// Something volscope does not read.
    #[error("{0}")]
    Unsupported(String),
    /// A chunk that could not be fetched or decoded.
    #[error("{0}")]
    Read(String),
    /// More than the memory cap.
    #[error("{what} needs {needed} bytes, over the cap of {cap}")]
    TooLarge {
        /// What would be read.
        what: String,
        /// Bytes it needs.
        needed: u64,
        /// The cap.
        cap: u64,
    },
}

impl From<ZarrError> for FormatError {
    fn from(e: ZarrError) -> Self {
        match e {
            ZarrError::Unsupported(s) => FormatError::Unsupported(s),
            ZarrError::TooLarge { what, needed, cap } => {
                FormatError::TooLarge { what, needed, cap }
            }
            ZarrError::Store(s) => FormatError::Io(std::io::Error::other(s)),
            other => FormatError::Invalid(other.to_string()),
        }
    }
}

/// True when `dir` is a Zarr node: it holds `zarr.json`, `.zarray` or
/// `.zgroup`. Checked before any other folder reader.
pub fn is_store_dir(dir: &Path) -> bool {
    ["zarr.json", ".zarray", ".zgroup"]
        .iter()
        .any(|n| dir.join(n).is_file())
}

/// The store folder a path names: the folder itself, or the folder of a
/// `zarr.json` / `.zarray` / `.zgroup` / `.zattrs` given directly.
pub fn store_dir_of(path: &Path) -> Option<&Path> {
    if path.is_dir() && is_store_dir(path) {
        return Some(path);
    }
    let name = path.file_name()?.to_str()?;
    if matches!(name, "zarr.json" | ".zarray" | ".zgroup" | ".zattrs") {
        return path.parent().filter(|d| is_store_dir(d));
    }
    None
}

/// Load the Zarr node in folder `dir`.
pub fn load_dir(dir: &Path, opts: &LoadOptions) -> Result<Volume> {
    let fs = zarrs::filesystem::FilesystemStore::new(dir)
        .map_err(|e| FormatError::Io(std::io::Error::other(e.to_string())))?;
    let store: ReadableStorage = Arc::new(fs);
    load_store(&store, opts)
}

/// Whether `name` is a URL volscope opens as a Zarr store.
pub fn is_url(name: &str) -> bool {
    ["http://", "https://", "file://"]
        .iter()
        .any(|p| name.len() > p.len() && name[..p.len()].eq_ignore_ascii_case(p))
}

/// Bytes the disk cache of `--cache` may hold.
const DISK_CACHE_BYTES: u64 = 2 << 30;

/// Load the store at `url`: a `file://` URL as its folder, `http(s)://`
/// through [`http::HttpStore`], which fetches only the keys the load asks
/// for. What was fetched goes in `metadata`.
pub fn load_url(url: &str, opts: &LoadOptions) -> Result<Volume> {
    if url[..7].eq_ignore_ascii_case("file://") {
        let path = std::path::PathBuf::from(&url[7..]);
        return match store_dir_of(&path) {
            Some(dir) => load_dir(dir, opts),
            None => Err(FormatError::invalid(format!(
                "{} holds no zarr.json, .zarray or .zgroup",
                path.display()
            ))),
        };
    }
    let store = http_store(url.trim_end_matches('/'), opts)?;
    let before = store.stats();
    let dyn_store: ReadableStorage = store.clone();
    let mut v = load_store(&dyn_store, opts)?;
    let s = store.stats();
    v.metadata.push((
        "fetched".into(),
        format!(
            "{} requests, {} bytes, {} retries, {} cache hits",
            s.requests - before.requests,
            s.bytes_fetched - before.bytes_fetched,
            s.retries - before.retries,
            (s.memory_hits + s.disk_hits) - (before.memory_hits + before.disk_hits)
        ),
    ));
    Ok(v)
}

/// The store of `url`: the one the last load of the same URL (and cache
/// folder) used, so that a viewer refining level by level reads what it
/// already has from the store's memory cache instead of the network.
fn http_store(url: &str, opts: &LoadOptions) -> Result<Arc<http::HttpStore>> {
    type Last = Option<(String, Option<std::path::PathBuf>, Arc<http::HttpStore>)>;
    static LAST: std::sync::Mutex<Last> = std::sync::Mutex::new(None);
    let mut last = LAST
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some((u, c, s)) = last.as_ref() {
        if u == url && c == &opts.cache {
            return Ok(s.clone());
        }
    }
    let mut store = http::HttpStore::new(url).map_err(|e| FormatError::invalid(e.to_string()))?;
    if let Some(dir) = &opts.cache {
        store = store
            .with_disk_cache(dir, DISK_CACHE_BYTES)
            .map_err(|e| FormatError::Io(std::io::Error::other(e.to_string())))?;
    }
    let store = Arc::new(store);
    *last = Some((url.to_string(), opts.cache.clone(), store.clone()));
    Ok(store)
}

/// Load the node at the root of `store`: an array, an OME-NGFF image, or
/// the first image of a bioformats2raw layout.
pub fn load_store(store: &ReadableStorage, opts: &LoadOptions) -> Result<Volume> {
    let Some(root) = node::at(store, "")? else {
        return Err(FormatError::invalid(
            "no zarr.json, .zarray or .zgroup at the root of the store",
        ));
    };
    if root.kind == Kind::Array {
        return load_array(store, "/", &root, opts);
    }
    load_group(store, "", &root, opts, Vec::new(), 0)
}

fn load_group(
    store: &ReadableStorage,
    path: &str,
    g: &Node,
    opts: &LoadOptions,
    mut notes: Vec<String>,
    depth: usize,
) -> Result<Volume> {
    let parsed = ngff::parse_attributes(&g.attrs, g.format)
        .map_err(|e| FormatError::invalid(format!("OME-NGFF metadata: {e}")))?;
    match parsed {
        ngff::Node::Image(mut img) => {
            if let Some(l) = node::at(store, &image::join(path, "labels"))? {
                img.labels = ngff::parse_labels(&l.attrs);
            }
            image::load(
                store,
                &format!("/{}", path.trim_matches('/')),
                g,
                img,
                opts,
                notes,
            )
        }
        ngff::Node::Bioformats2Raw { series, .. } if depth == 0 => {
            let series = image::series(store, path, series)?;
            let Some(first) = series.first() else {
                return Err(FormatError::invalid(
                    "a bioformats2raw layout with no images (no series 0)",
                ));
            };
            if series.len() > 1 {
                notes.push(format!(
                    "a bioformats2raw layout of {} images ({}); showing {first}: open the store's folder {first}, {}, … for the others",
                    series.len(),
                    series.join(", "),
                    series[1]
                ));
            }
            let child = image::join(path, first);
            let n = node::at(store, &child)?.ok_or_else(|| {
                FormatError::invalid(format!("series {first} is not in the store"))
            })?;
            load_group(
                store,
                child.trim_start_matches('/'),
                &n,
                opts,
                notes,
                depth + 1,
            )
        }
        ngff::Node::Labels(names) => Err(FormatError::Unsupported(format!(
            "an OME-NGFF labels group ({}): open one of its label images",
            names.join(", ")
        ))),
        ngff::Node::Plate | ngff::Node::Well => Err(FormatError::Unsupported(
            "an OME-NGFF plate or well (open one of its field images)".into(),
        )),
        _ => Err(FormatError::Unsupported(
            "a Zarr group that is not an OME-NGFF image (open one of its arrays)".into(),
        )),
    }
}

/// Axis roles from names when every name is one volscope knows, else by
/// position (the last three axes z, y, x).
fn roles_of(shape: &[u64], names: Option<&[String]>) -> Result<Vec<Role>> {
    let known = |n: &str| {
        matches!(
            n,
            "x" | "y" | "z" | "c" | "channel" | "channels" | "t" | "time"
        )
    };
    let names = names.filter(|l| l.len() == shape.len() && l.iter().all(|n| known(n)));
    axes::roles(shape, names)
}

/// The array's dimension names, lower case ("" for an unnamed one; none
/// when it names none).
fn dimension_names<S: ?Sized + zarrs::storage::ReadableStorageTraits + 'static>(
    array: &Array<S>,
) -> Vec<String> {
    array
        .dimension_names()
        .as_ref()
        .map(|v| {
            v.iter()
                .map(|d| d.as_deref().unwrap_or("").to_lowercase())
                .collect()
        })
        .unwrap_or_default()
}

fn load_array(store: &ReadableStorage, path: &str, n: &Node, opts: &LoadOptions) -> Result<Volume> {
    let mut notes = Vec::new();
    let array = open::array(store, path, &mut notes)?;
    let shape = array.shape().to_vec();
    let names = dimension_names(&array);
    let mut v = load_levels(
        store,
        &[path.to_string()],
        &[shape],
        &names,
        opts,
        &mut notes,
    )?;
    v.format = "zarr".into();
    v.warnings.extend(notes);
    describe_array(&mut v, &array, n);
    Ok(v)
}

/// Level 0 of `paths` (whose shapes are `shapes`, axes named `names` or
/// placed by position), and each coarser level as a mip while it halves
/// every axis as volscope's chain does; the rest are listed, not read.
///
/// The mips are read first, coarsest first, and level 0 last: a viewer
/// refining level by level has just read them, and over HTTP they are
/// still in the store's memory cache, which level 0 (the largest by far)
/// would otherwise push out before they are asked for again.
fn load_levels(
    store: &ReadableStorage,
    paths: &[String],
    shapes: &[Vec<u64>],
    names: &[String],
    opts: &LoadOptions,
    notes: &mut Vec<String>,
) -> Result<Volume> {
    let roles = roles_of(&shapes[0], Some(names).filter(|n| !n.is_empty()))?;
    let plan = Plan::new(&shapes[0], &roles)?;
    let frame = pick_frame(shapes[0].len(), plan.frames as u64, opts.frame, notes)? as usize;
    let a0 = open::array(store, &paths[0], &mut Vec::new())?;
    let dims = Dims::new(plan.dims[0], plan.dims[1], plan.dims[2]);
    let mut mips = 0;
    for (n, p) in paths.iter().enumerate().skip(1) {
        let plan_n = Plan::new(&shapes[n], &roles)?;
        if plan_n.dims != dims.mip(n as u32).to_array() {
            notes.push(format!(
                "level {n} ({p}) is {:?}, not half of the level above: it and the levels after it are listed, not used as mips",
                plan_n.dims
            ));
            break;
        }
        mips = n;
    }
    let level0_bytes = read::elements(&shapes[0]).saturating_mul(read::elem_of(&a0)?.size());
    let mut budget = opts.max_bytes.saturating_sub(level0_bytes);
    let mut coarse = Vec::with_capacity(mips);
    for n in (1..=mips).rev() {
        let p = &paths[n];
        let values = read::read(
            &open::array(store, p, &mut Vec::new())?,
            None,
            budget,
            &format!("level {n} ({p})"),
        )?;
        let plan_n = Plan::new(&shapes[n], &roles)?;
        let lv = to_volume(&values, &plan_n, frame, opts, &mut Vec::new())?;
        budget = budget.saturating_sub(lv.levels[0].byte_len() as u64);
        coarse.extend(lv.levels);
    }
    let values = read::read(
        &a0,
        None,
        opts.max_bytes,
        &format!("the Zarr array {}", paths[0]),
    )?;
    let mut v = to_volume(&values, &plan, frame, opts, notes)?;
    drop(values);
    v.levels.extend(coarse.into_iter().rev());
    Ok(v)
}

/// The volume of frame `t` of `values` laid out by `plan`, unit spacing.
fn to_volume(
    values: &Scalar,
    plan: &Plan,
    t: usize,
    opts: &LoadOptions,
    warnings: &mut Vec<String>,
) -> Result<Volume> {
    if plan.components > 4 {
        if opts.component >= plan.components {
            return Err(FormatError::invalid(format!(
                "--component {} is out of range: the array has {} components",
                opts.component, plan.components
            )));
        }
        warnings.push(format!(
            "the array has {} components; showing component {} (choose with --component)",
            plan.components, opts.component
        ));
    }
    let (samples, widened) = values.to_samples(&FramePick {
        plan,
        t,
        one: opts.component,
    });
    let dims = Dims::new(plan.dims[0], plan.dims[1], plan.dims[2]);
    let mut v = Volume::with_levels(Grid::unit(dims), plan.channels as u8, vec![samples])?;
    v.normalized = plan.channels > 1 && matches!(values, Scalar::U8(_));
    v.semantics = if plan.channels == 1 {
        ChannelSemantics::Scalar
    } else {
        ChannelSemantics::default_for(plan.channels as u8)
    };
    warnings.extend(widened);
    Ok(v)
}

/// The array's storage facts, as `info` lists them.
fn describe_array<S: ?Sized + zarrs::storage::ReadableStorageTraits + 'static>(
    v: &mut Volume,
    array: &Array<S>,
    n: &Node,
) {
    let meta = serde_json::to_value(array.metadata()).unwrap_or(Value::Null);
    v.metadata
        .push(("zarr format".into(), n.format.to_string()));
    v.metadata
        .push(("type".into(), array.data_type().to_string()));
    v.metadata
        .push(("shape".into(), format!("{:?}", array.shape())));
    for k in [
        "chunks",
        "chunk_grid",
        "compressor",
        "filters",
        "codecs",
        "order",
        "fill_value",
        "dimension_separator",
    ] {
        if let Some(x) = meta.get(k).filter(|x| !x.is_null()) {
            v.metadata.push((k.replace('_', " "), compact(x)));
        }
    }
    if let Some(names) = array.dimension_names() {
        let s: Vec<&str> = names.iter().map(|d| d.as_deref().unwrap_or("-")).collect();
        v.metadata.push(("dimension names".into(), s.join(", ")));
    }
    v.source = SourceFacts {
        contents_kind: "arrays",
        chosen: Some((0, "/".into())),
        contents: vec![
            json!({"path": "/", "shape": array.shape(), "dtype": array.data_type().to_string()}),
        ],
        ..SourceFacts::default()
    };
}

/// A JSON value on one line, cut to a length a metadata table can show.
fn compact(x: &Value) -> String {
    let s = x.to_string();
    if s.len() > 300 {
        format!("{}…", &s[..s.floor_char_boundary(300)])
    } else {
        s
    }
}
