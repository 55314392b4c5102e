//! HDF5 datasets as plain data: a listing of every dataset in a file (shape,
//! dtype, chunking, filters, attributes, axis labels) and whole-dataset reads
//! into typed vectors.
//!
//! The decoding is done by the pure-Rust `rust-hdf5` crate, so volscope needs
//! no HDF5 C library. This module only turns that crate's view into
//! [`DatasetInfo`] and [`Scalar`], names what it cannot read, and checks sizes
//! before anything large is allocated, because files come from anywhere.
//! Axis labels and the BigDataViewer layout are read in [`super::layout`].

use std::path::Path;

use ::rust_hdf5::format::FormatError as CrateFormatError;
use ::rust_hdf5::{FileLocking, H5Dataset, H5File, H5Group, Hdf5Error as CrateError, LinkClass};

use super::attrs;
use super::layout;
use super::types::{dtype_text, filter_name, is_compressor, kind_of, Kind};

/// Groups nested deeper than this are not listed: real files stay far below,
/// and a damaged or cyclic file must not recurse without end.
const MAX_DEPTH: usize = 32;
/// At most this many groups and datasets are visited by [`Hdf5File::list`],
/// which bounds the work for files whose hard links form cycles.
const MAX_OBJECTS: usize = 20_000;

/// Why a file or dataset could not be listed or read.
#[derive(Debug, thiserror::Error)]
pub enum Hdf5Error {
    /// The file could not be opened or read.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The file is damaged or is not HDF5; the text says where.
    #[error("invalid HDF5: {0}")]
    Invalid(String),
    /// Valid HDF5 that volscope does not read: a compound, string or vlen
    /// dataset, or a filter this build does not decode (named in the text).
    #[error("{0} is not supported")]
    Unsupported(String),
    /// No dataset at this path.
    #[error("no dataset {0:?} in the file")]
    NotFound(String),
    /// Reading would need more memory than the caller allows.
    #[error("{what} needs {needed} bytes but the cap is {cap}")]
    TooLarge {
        /// The dataset and its shape and type.
        what: String,
        /// Bytes the values would take.
        needed: u64,
        /// The cap in force.
        cap: u64,
    },
}

impl From<CrateError> for Hdf5Error {
    fn from(e: CrateError) -> Self {
        match e {
            CrateError::Io(e) => Hdf5Error::Io(e),
            CrateError::NotFound(s) => Hdf5Error::NotFound(s),
            CrateError::Unsupported(s) | CrateError::TypeMismatch(s) => Hdf5Error::Unsupported(s),
            CrateError::Format(CrateFormatError::UnsupportedFeature(s)) => {
                Hdf5Error::Unsupported(s)
            }
            other => Hdf5Error::Invalid(other.to_string()),
        }
    }
}

/// The values of one dataset in C order (slowest axis first), native-endian.
pub use crate::formats::scalar::Scalar;

/// What the listing knows about one dataset, without reading its values.
#[derive(Debug, Clone, PartialEq)]
pub struct DatasetInfo {
    /// Path inside the file without a leading slash ("exchange/data").
    pub path: String,
    /// Extent as h5py reports it, slowest axis first; empty for a scalar.
    pub shape: Vec<u64>,
    /// numpy's name: "int8", "uint16", "float32"; ">i2" style for big-endian
    /// multi-byte types; "compound", "string", "vlen", "enum", ... otherwise.
    pub dtype: String,
    /// Chunk extent for a chunked dataset.
    pub chunks: Option<Vec<u64>>,
    /// The compressing filter ("gzip", "lzf", "szip", "blosc", ...), if any.
    /// Unlike h5py, which calls every other compressor "unknown", this names
    /// it.
    pub compression: Option<String>,
    /// The whole filter pipeline in order ("shuffle", "gzip", "fletcher32").
    pub filters: Vec<String>,
    /// Axis names from DIMENSION_LABELS or a vigra `axistags` attribute,
    /// lower-case, slowest first; None unless every axis is named.
    pub axis_labels: Option<Vec<String>>,
    /// Attributes rendered as text, in the file's order. Arrays longer than
    /// a few dozen values and types without a text form are summarised.
    pub attrs: Vec<(String, String)>,
    /// Why the values cannot be read, when that is known from the listing
    /// (an unsupported datatype); such datasets are still listed.
    pub unreadable: Option<String>,
}

/// An open HDF5 file. Opened by path: the crate reads through the file handle
/// rather than from a byte buffer, so large files are not loaded whole.
pub struct Hdf5File {
    file: H5File,
}

impl Hdf5File {
    /// Open `path` for reading. No file lock is taken, so a writer holding
    /// one does not block the inspector, and the inspector blocks no writer.
    pub fn open(path: &Path) -> Result<Self, Hdf5Error> {
        let file = guard(|| {
            H5File::options()
                .locking(FileLocking::Disabled)
                .open(path)
                .map_err(Hdf5Error::from)
        })?;
        Ok(Self { file })
    }

    /// Every dataset in the file, depth first with names sorted as h5py's
    /// `visititems` visits them. Soft and external links are not followed;
    /// a subgroup that cannot be read is left out, so a damaged file still
    /// lists what can be reached.
    pub fn list(&self) -> Result<Vec<DatasetInfo>, Hdf5Error> {
        guard(|| {
            let mut paths = Vec::new();
            let mut budget = MAX_OBJECTS;
            walk(&self.file.root_group(), "", 0, &mut budget, &mut paths)?;
            Ok(paths.iter().map(|p| self.info_or_note(p)).collect())
        })
    }

    /// What the listing says about one dataset.
    pub fn info(&self, path_in_file: &str) -> Result<DatasetInfo, Hdf5Error> {
        guard(|| {
            let path = path_in_file.trim_matches('/');
            let ds = self.open_dataset(path)?;
            describe(path, &ds)
        })
    }

    /// Read one whole dataset. Fails with [`Hdf5Error::TooLarge`] before
    /// reading when its values, or one of its chunks decoded, would exceed
    /// `max_bytes`.
    pub fn read(
        &self,
        path_in_file: &str,
        max_bytes: u64,
    ) -> Result<(DatasetInfo, Scalar), Hdf5Error> {
        guard(|| {
            let path = path_in_file.trim_matches('/');
            let ds = self.open_dataset(path)?;
            let info = describe(path, &ds)?;
            let dt = ds.datatype()?;
            let (kind, _) = kind_of(&dt)
                .map_err(|what| Hdf5Error::Unsupported(format!("{what} dataset {path:?}")))?;
            let elements = if ds.is_null() {
                0
            } else {
                info.shape
                    .iter()
                    .try_fold(1u64, |a, &n| a.checked_mul(n))
                    .unwrap_or(u64::MAX)
            };
            let needed = elements.saturating_mul(kind.size());
            if needed > max_bytes {
                return Err(Hdf5Error::TooLarge {
                    what: format!("dataset {path} {:?} {}", info.shape, info.dtype),
                    needed,
                    cap: max_bytes,
                });
            }
            // The decoder allocates each chunk's decoded image at the size
            // the layout gives, so a damaged chunk extent is caught here.
            let chunk = info.chunks.as_ref().map(|c| {
                c.iter()
                    .try_fold(kind.size(), |a, &n| a.checked_mul(n))
                    .unwrap_or(u64::MAX)
            });
            if let Some(chunk) = chunk.filter(|&c| c > max_bytes) {
                return Err(Hdf5Error::TooLarge {
                    what: format!(
                        "one {:?} chunk of dataset {path}",
                        info.chunks.unwrap_or_default()
                    ),
                    needed: chunk,
                    cap: max_bytes,
                });
            }
            let values = read_values(&ds, kind).map_err(|e| name_filters(e, &info))?;
            if values.len() as u64 != elements {
                return Err(Hdf5Error::Invalid(format!(
                    "dataset {path} gave {} values for shape {:?}",
                    values.len(),
                    info.shape
                )));
            }
            Ok((info, values))
        })
    }

    fn open_dataset(&self, path: &str) -> Result<H5Dataset, Hdf5Error> {
        self.file.dataset(path).map_err(|e| match e {
            CrateError::NotFound(_) => Hdf5Error::NotFound(path.to_string()),
            other => Hdf5Error::from(other),
        })
    }

    /// [`describe`], or an entry saying why the dataset could not be opened.
    fn info_or_note(&self, path: &str) -> DatasetInfo {
        match self.open_dataset(path).and_then(|ds| describe(path, &ds)) {
            Ok(info) => info,
            Err(e) => DatasetInfo {
                path: path.to_string(),
                shape: Vec::new(),
                dtype: "unknown".into(),
                chunks: None,
                compression: None,
                filters: Vec::new(),
                axis_labels: None,
                attrs: Vec::new(),
                unreadable: Some(e.to_string()),
            },
        }
    }
}

/// The HDF5 signature, found at offset 0 or, after a user block, at 512,
/// 1024, 2048, ... bytes.
pub const SIGNATURE: [u8; 8] = *b"\x89HDF\r\n\x1a\n";

/// Whether the first bytes of a file carry the HDF5 signature at any of the
/// offsets a user block allows that `head` reaches.
pub fn sniff(head: &[u8]) -> bool {
    std::iter::once(0)
        .chain((9..=30).map(|p| 1usize << p))
        .take_while(|&at| at + SIGNATURE.len() <= head.len())
        .any(|at| head[at..at + SIGNATURE.len()] == SIGNATURE)
}

/// Every dataset in the file at `path`; see [`Hdf5File::list`].
pub fn list(path: &Path) -> Result<Vec<DatasetInfo>, Hdf5Error> {
    Hdf5File::open(path)?.list()
}

/// One dataset of the file at `path`; see [`Hdf5File::read`].
pub fn read(
    path: &Path,
    path_in_file: &str,
    max_bytes: u64,
) -> Result<(DatasetInfo, Scalar), Hdf5Error> {
    Hdf5File::open(path)?.read(path_in_file, max_bytes)
}

/// BigDataViewer pyramid levels; see [`layout::bdv_levels`].
pub fn bdv_levels(list: &[DatasetInfo]) -> Option<Vec<String>> {
    layout::bdv_levels(list)
}

/// Run `f`, turning a panic inside the decoding crate into an error. The
/// crate panics on a few damaged files (a global heap size it trusts, behind
/// string attributes, which [`attrs`] contains per attribute); this is the
/// last line for anything else.
fn guard<T>(f: impl FnOnce() -> Result<T, Hdf5Error>) -> Result<T, Hdf5Error> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|_| {
        Err(Hdf5Error::Invalid(
            "the HDF5 decoder failed on this file".into(),
        ))
    })
}

/// Collect dataset paths below `group`, depth first, names sorted.
fn walk(
    group: &H5Group,
    prefix: &str,
    depth: usize,
    budget: &mut usize,
    out: &mut Vec<String>,
) -> Result<(), Hdf5Error> {
    if depth > MAX_DEPTH {
        return Ok(());
    }
    let datasets = group.dataset_names()?;
    let groups = group.group_names()?;
    let mut names: Vec<(&String, bool)> = datasets
        .iter()
        .map(|n| (n, true))
        .chain(groups.iter().map(|n| (n, false)))
        .collect();
    names.sort();
    names.dedup_by(|a, b| a.0 == b.0);
    for (name, is_dataset) in names {
        if *budget == 0 {
            return Ok(());
        }
        *budget -= 1;
        if !matches!(group.link_class(name), Ok(LinkClass::Hard)) {
            continue;
        }
        let path = if prefix.is_empty() {
            name.clone()
        } else {
            format!("{prefix}/{name}")
        };
        if is_dataset {
            out.push(path);
        } else if let Ok(sub) = group.group(name) {
            // A damaged subgroup hides only its own members.
            let _ = walk(&sub, &path, depth + 1, budget, out);
        }
    }
    Ok(())
}

/// The listing entry for an open dataset.
fn describe(path: &str, ds: &H5Dataset) -> Result<DatasetInfo, Hdf5Error> {
    let shape = ds.shape()?;
    let dt = ds.datatype()?;
    let pipeline = ds.filters().unwrap_or_default();
    let compression = pipeline
        .iter()
        .find(|f| is_compressor(f.id))
        .map(filter_name);
    let attrs = attrs::render_all(ds);
    let axis_labels = layout::axis_labels(ds, shape.len());
    Ok(DatasetInfo {
        path: path.to_string(),
        chunks: ds.chunk_dims(),
        compression,
        filters: pipeline.iter().map(filter_name).collect(),
        unreadable: kind_of(&dt).err(),
        dtype: dtype_text(&dt),
        shape,
        axis_labels,
        attrs,
    })
}

/// The values, converted by the crate from the file's byte order.
fn read_values(ds: &H5Dataset, kind: Kind) -> Result<Scalar, Hdf5Error> {
    Ok(match kind {
        Kind::U8 => Scalar::U8(ds.read_numeric_as()?),
        Kind::I8 => Scalar::I8(ds.read_numeric_as()?),
        Kind::U16 => Scalar::U16(ds.read_numeric_as()?),
        Kind::I16 => Scalar::I16(ds.read_numeric_as()?),
        Kind::U32 => Scalar::U32(ds.read_numeric_as()?),
        Kind::I32 => Scalar::I32(ds.read_numeric_as()?),
        Kind::U64 => Scalar::U64(ds.read_numeric_as()?),
        Kind::I64 => Scalar::I64(ds.read_numeric_as()?),
        Kind::F32 => Scalar::F32(ds.read_numeric_as()?),
        Kind::F64 => Scalar::F64(ds.read_numeric_as()?),
    })
}

/// Put the dataset's filter pipeline into an "unsupported" error, so the
/// message names the filter ("blosc") rather than only its number.
fn name_filters(e: Hdf5Error, info: &DatasetInfo) -> Hdf5Error {
    match e {
        Hdf5Error::Unsupported(msg) if !info.filters.is_empty() => Hdf5Error::Unsupported(format!(
            "dataset {:?} with filters [{}] ({msg})",
            info.path,
            info.filters.join(", ")
        )),
        other => other,
    }
}
