//! Zarr v2 and v3 stores and OME-NGFF images in them, from a folder (and,
//! through the same store interface, from a URL).
//!
//! Arrays are read through zarrs: every codec it ships (blosc, gzip, zlib,
//! zstd, bz2, crc32c, sharding, transpose) and numcodecs' lz4 ([`lz4`]).
//! Voxel axes are the array's axes reversed, fastest first; named axes (v3
//! `dimension_names`, NGFF `axes`) are used by name, `c` becoming channels
//! (at most 4) or components and `t` frames, as for HDF5 ([`super::axes`]).
//! A 1-D array opens as w×1×1 and a 2-D one as w×h×1.

pub mod lz4;
pub mod ngff;
mod node;
mod read;
#[cfg(test)]
mod tests;

use super::axes::{self, Plan, Role};
use super::nrrd::elements::pick_frame;
use super::scalar::{Pick, Scalar};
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
            ZarrError::TooLarge { what, needed, cap } => FormatError::TooLarge { what, needed, cap },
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

/// Load the node at the root of `store`.
pub fn load_store(store: &ReadableStorage, opts: &LoadOptions) -> Result<Volume> {
    let Some(root) = node::at(store, "")? else {
        return Err(FormatError::invalid(
            "no zarr.json, .zarray or .zgroup at the root of the store",
        ));
    };
    match root.kind {
        Kind::Array => load_array(store, "/", &root, opts),
        Kind::Group => Err(FormatError::Unsupported(
            "a Zarr group that is not an OME-NGFF image (open one of its arrays)".into(),
        )),
    }
}

/// Frame `t` (component `one`) of an array, channels interleaved, x fastest.
struct Frame<'a> {
    plan: &'a Plan,
    t: usize,
    one: usize,
}

impl Pick for Frame<'_> {
    fn pick<T: Copy>(&self, v: &[T]) -> Vec<T> {
        self.plan.gather(v, self.t, self.one)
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

fn load_array(store: &ReadableStorage, path: &str, n: &Node, opts: &LoadOptions) -> Result<Volume> {
    let array = Array::open(store.clone(), path)
        .map_err(|e| FormatError::invalid(format!("the Zarr array: {e}")))?;
    let shape = array.shape().to_vec();
    let names: Option<Vec<String>> = array.dimension_names().as_ref().map(|v| {
        v.iter()
            .map(|d| d.as_deref().unwrap_or("").to_lowercase())
            .collect()
    });
    let roles = roles_of(&shape, names.as_deref())?;
    let plan = Plan::new(&shape, &roles)?;
    let mut warnings = Vec::new();
    let frame = pick_frame(shape.len(), plan.frames as u64, opts.frame, &mut warnings)? as usize;
    let values = read::read(&array, None, opts.max_bytes, "the Zarr array")?;
    let mut v = to_volume(&values, &plan, frame, opts, &mut warnings)?;
    v.format = "zarr".into();
    v.warnings.extend(warnings);
    describe_array(&mut v, &array, n);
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
    let (samples, widened) = values.to_samples(&Frame {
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
    v.metadata.push(("zarr format".into(), n.format.to_string()));
    v.metadata.push(("type".into(), array.data_type().to_string()));
    v.metadata.push(("shape".into(), format!("{:?}", array.shape())));
    for k in ["chunks", "chunk_grid", "compressor", "filters", "codecs", "order", "fill_value", "dimension_separator"] {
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
        contents: vec![json!({"path": "/", "shape": array.shape(), "dtype": array.data_type().to_string()})],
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
