//! VTK image data as plain values: XML `.vti` ImageData and legacy `.vtk`
//! STRUCTURED_POINTS, read from bytes into arrays, extent and geometry.
//!
//! Written by hand rather than wrapping vtkio 0.7.0-rc2, because on the real
//! files vtkio falls short: it refuses raw appended data (`encoding="raw"`),
//! returns *empty* arrays without an error for inline base64+zlib and for
//! appended base64+zlib, and has no field for the ImageData `Direction`
//! matrix. Both formats are small; owning the parser also lets every size
//! that comes from the file be checked before anything is allocated.
//!
//! Everything here is pure: no files, no GPU. [`read`] sniffs the bytes and
//! hands them to `super::xml` or `super::legacy`; this file holds the public
//! types and the geometry helpers, `super::elements` what the readers share.
//!
//! Hostile input: every count from the file is checked against `max_bytes`
//! (the total of decoded array bytes) and against the bytes actually present
//! before any buffer is sized from it; arithmetic on file sizes is checked.

use super::elements::{find, Budget};
use thiserror::Error;

/// Whether an array has one value per point or per cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Association {
    Point,
    Cell,
}

/// Decoded values, tuples × components with the component fastest.
pub use crate::formats::scalar::Scalar;

/// One data array of the image.
#[derive(Clone, Debug, PartialEq)]
pub struct Array {
    pub name: String,
    pub association: Association,
    pub components: u32,
    /// Role in the file: "scalars", "color_scalars", "vectors", "normals",
    /// "tensors", "texture_coordinates", "global_ids", "pedigree_ids",
    /// "edge_flags" or "field" (an array with no attribute role).
    pub kind: String,
    /// The type as VTK names it ("unsigned char", "float", "long long"...).
    pub vtk_type: String,
    pub data: Scalar,
    /// Legacy SCALARS only: the `LOOKUP_TABLE` name given with it ("default").
    pub lookup_table: Option<String>,
}

impl Array {
    /// Number of tuples (points or cells).
    pub fn tuples(&self) -> usize {
        self.data.len() / self.components.max(1) as usize
    }
}

/// A legacy `LOOKUP_TABLE name size` block, as RGBA bytes. ASCII tables
/// (floats 0-1) are quantised the way VTK stores them: `(255·v + 0.5)` cut.
#[derive(Clone, Debug, PartialEq)]
pub struct LookupTable {
    pub name: String,
    pub association: Association,
    pub rgba: Vec<[u8; 4]>,
}

/// A VTK image: a box of points on a regular, possibly rotated, grid.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageData {
    /// Inclusive point extent x0, x1, y0, y1, z0, z1.
    pub extent: [i64; 6],
    pub point_dims: [u32; 3],
    pub origin: [f64; 3],
    pub spacing: [f64; 3],
    /// Row-major; identity unless the file gives one.
    pub direction: [[f64; 3]; 3],
    pub arrays: Vec<Array>,
    pub lookup_tables: Vec<LookupTable>,
    /// XML `version` attribute ("0.1", "1.0") or the legacy "3.0".
    pub version: String,
    /// Legacy title line; empty for XML.
    pub header: String,
    /// How the values were stored, for display ("appended raw, zlib, ...").
    pub storage: String,
    /// What the file held that is not returned (field data, string arrays).
    pub skipped: Vec<String>,
}

#[derive(Debug, Error)]
pub enum VtkError {
    #[error("invalid VTK file: {0}")]
    Invalid(String),
    #[error("unsupported VTK content: {0}")]
    Unsupported(String),
    #[error("VTK file is cut short: {0}")]
    Truncated(String),
    #[error("{what} needs {needed} bytes, over the limit of {cap}")]
    TooLarge { what: String, needed: u64, cap: u64 },
}

pub type Result<T> = std::result::Result<T, VtkError>;

/// Which VTK flavour the first bytes are: "vtk" (legacy) or "vti" (VTK XML
/// of any dataset type; [`read`] then names a type it does not read).
pub fn sniff(head: &[u8]) -> Option<&'static str> {
    let head = head.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(head);
    let start = head.iter().position(|b| !b.is_ascii_whitespace())?;
    let head = &head[start..];
    if head.len() >= 14 && head[..14].eq_ignore_ascii_case(b"# vtk DataFile") {
        return Some("vtk");
    }
    if head.starts_with(b"<") && find(head, b"<VTKFile").is_some() {
        return Some("vti");
    }
    None
}

/// Read a `.vti` or legacy `.vtk` image. `max_bytes` caps the total size of
/// the decoded arrays.
pub fn read(bytes: &[u8], max_bytes: u64) -> Result<ImageData> {
    let mut budget = Budget::new(max_bytes);
    let head = &bytes[..bytes.len().min(4096)];
    match sniff(head) {
        Some("vtk") => super::legacy::read(bytes, &mut budget),
        Some(_) => super::xml::read(bytes, &mut budget),
        None => Err(VtkError::Invalid(
            "neither a legacy VTK file (\"# vtk DataFile Version\") nor VTK XML (<VTKFile>)".into(),
        )),
    }
}

/// World from 0-based point index, row-major 4×4:
/// `world = origin + direction · diag(spacing) · (ijk + extent_min)`.
pub fn world_from_point_index(img: &ImageData) -> [[f64; 4]; 4] {
    let emin = [img.extent[0], img.extent[2], img.extent[4]].map(|v| v as f64);
    affine(img, emin)
}

/// The cell grid for cell arrays: dims are points − 1 along axes with more
/// than one point (else 1), and cell centres sit half a spacing in along
/// those axes. Returns the dims and world from 0-based cell index.
pub fn cell_dims_and_world(img: &ImageData) -> ([u32; 3], [[f64; 4]; 4]) {
    let mut dims = [1u32; 3];
    let mut shift = [img.extent[0], img.extent[2], img.extent[4]].map(|v| v as f64);
    for a in 0..3 {
        if img.point_dims[a] > 1 {
            dims[a] = img.point_dims[a] - 1;
            shift[a] += 0.5;
        }
    }
    (dims, affine(img, shift))
}

fn affine(img: &ImageData, index_offset: [f64; 3]) -> [[f64; 4]; 4] {
    let mut m = [[0.0; 4]; 4];
    for (r, row) in m.iter_mut().take(3).enumerate() {
        let mut t = img.origin[r];
        for (c, cell) in row.iter_mut().take(3).enumerate() {
            *cell = img.direction[r][c] * img.spacing[c];
            t += *cell * index_offset[c];
        }
        row[3] = t;
    }
    m[3][3] = 1.0;
    m
}
