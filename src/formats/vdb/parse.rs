//! Reading OpenVDB (`.vdb`) files: the public entry points and result types, and for each
//! grid its own header, value type and tree, gathered into a [`GridInfo`].
//!
//! [`read_info`] lists every grid with its type, class, transform and active extent;
//! [`read_dense`] resamples one grid's active bounding box into a dense `f32` array. Both
//! treat the input as hostile: every size and offset is checked before it is used, so a
//! corrupt or cut file gives a [`VdbError`], never a panic or an outsized allocation.
//! File format versions 222 (2013) to 224 are read, with zip, Blosc, active-mask and
//! half-float storage.

use super::bytes::Reader;
use super::codec::{Codec, Elem, ValueKind};
use super::dense::{self, LeafLayout};
use super::header::{read_header, Descriptor, Header};
use super::meta::{get, read_meta};
use super::transform::{read_transform, Transform};
use super::tree::{read_topology, Tree};

/// Why a file or grid could not be read.
#[derive(Debug, thiserror::Error)]
pub enum VdbError {
    /// The bytes are not a well-formed OpenVDB file (bad magic, cut, corrupt).
    #[error("invalid OpenVDB file: {0}")]
    Invalid(String),
    /// Well-formed, but uses a feature this reader does not handle.
    #[error("unsupported OpenVDB content: {0}")]
    Unsupported(String),
    /// The grid has no active voxels, so it has no bounding box to resample.
    #[error("{0}")]
    Empty(String),
    /// The grid holds points, not voxel values.
    #[error("{0}")]
    PointsGrid(String),
    /// The dense box would need more memory than the caller allows.
    #[error("dense box of {dims:?} voxels needs {needed} bytes, over the {cap}-byte limit")]
    TooLarge {
        dims: [u64; 3],
        needed: u64,
        cap: u64,
    },
    /// The requested grid index is not in the file.
    #[error("grid {index} requested, but the file has {count} grids")]
    NoGrid { index: usize, count: usize },
}

/// What a file says about one grid, without its voxel values.
#[derive(Clone, Debug, PartialEq)]
pub struct GridInfo {
    /// The grid's name; several grids of one file may share it.
    pub name: String,
    /// Value type from the tree type: "float", "double", "half", "int32", "int64", "bool",
    /// "mask", "vec3s", "vec3d", "vec3i", "ptdataidx32", ... (half storage is `saved_as_half`).
    pub value_type: String,
    /// The tree type, e.g. `Tree_float_5_4_3`.
    pub tree_type: String,
    /// "fog volume", "level set", "staggered" or "unknown".
    pub class: String,
    /// Active voxels, counting each active tile by its voxel count.
    pub active_voxels: u64,
    /// Inclusive index bounding box of the active voxels.
    pub active_bbox: Option<([i32; 3], [i32; 3])>,
    /// The background value (1 or 3 channels).
    pub background: Vec<f32>,
    /// The transform map's name, e.g. `ScaleTranslateMap`.
    pub map_type: String,
    /// False for frustum maps, which no matrix describes; `world_from_index` is then the
    /// identity and `voxel_size` that of the frustum's affine part.
    pub is_linear: bool,
    pub voxel_size: [f64; 3],
    /// Row-major; world = M · [i, j, k, 1] for the grid's own integer ijk.
    pub world_from_index: [[f64; 4]; 4],
    /// Floating-point values are stored as 16-bit halves.
    pub saved_as_half: bool,
    /// A point data (or point index) grid, whose voxels index points.
    pub is_points: bool,
    /// The grid's metadata as text, in file order.
    pub metadata: Vec<(String, String)>,
}

/// What a file says about itself and its grids.
#[derive(Clone, Debug, PartialEq)]
pub struct FileInfo {
    /// Library and file format version, e.g. "11.0/224".
    pub version: String,
    pub metadata: Vec<(String, String)>,
    pub grids: Vec<GridInfo>,
}

/// One grid resampled over its active bounding box.
#[derive(Clone, Debug)]
pub struct Dense {
    pub info: GridInfo,
    /// ijk of voxel 0.
    pub min: [i32; 3],
    pub dims: [u32; 3],
    /// 1, or 3 for vector grids.
    pub channels: u8,
    /// x fastest, then y, then z; channels interleaved.
    pub values: Vec<f32>,
    /// Min, max and mean over the active voxels, tiles weighted by voxel count (vector
    /// grids: of the magnitude).
    pub active_stats: Option<(f64, f64, f64)>,
}

/// Lists the file's grids and their properties.
pub fn read_info(bytes: &[u8]) -> Result<FileInfo, VdbError> {
    let header = read_header(bytes)?;
    let grids = (0..header.grids.len())
        .map(|i| load(bytes, &header, i).map(|g| g.info))
        .collect::<Result<_, _>>()?;
    Ok(FileInfo {
        version: header.version_text(),
        metadata: header.metadata,
        grids,
    })
}

/// Reads grid `grid` as a dense box over its active bounding box, refusing boxes that
/// would take more than `max_bytes` (4 bytes per channel per voxel).
pub fn read_dense(bytes: &[u8], grid: usize, max_bytes: u64) -> Result<Dense, VdbError> {
    let header = read_header(bytes)?;
    let count = header.grids.len();
    if grid >= count {
        return Err(VdbError::NoGrid { index: grid, count });
    }
    let loaded = load(bytes, &header, grid)?;
    let info = loaded.info;
    let body = loaded.body?;
    let Some((lo, hi)) = info.active_bbox.filter(|_| info.active_voxels > 0) else {
        return Err(VdbError::Empty(format!(
            "grid {:?} has no active voxels",
            info.name
        )));
    };
    if !info.is_linear {
        return Err(VdbError::Unsupported(format!(
            "grid {:?} uses a {} transform, which is not linear",
            info.name, info.map_type
        )));
    }
    let channels = body.codec.kind.channels;
    let dims64 = [0, 1, 2].map(|a| (i64::from(hi[a]) - i64::from(lo[a]) + 1) as u64);
    let needed = dims64
        .iter()
        .try_fold(4u64 * channels as u64, |acc, &d| acc.checked_mul(d))
        .unwrap_or(u64::MAX);
    if needed > max_bytes || usize::try_from(needed).is_err() {
        return Err(VdbError::TooLarge {
            dims: dims64,
            needed,
            cap: max_bytes,
        });
    }
    let dims = dims64.map(|d| d as usize);
    let mut out = dense::Grid::new(lo, dims, channels, body.tree.background);
    let mut r = Reader::at(bytes, body.block_pos, "grid buffers")?;
    dense::fill(&mut out, &body.tree, &body.codec, body.layout, &mut r)?;
    Ok(Dense {
        min: lo,
        dims: dims64.map(|d| d as u32),
        channels: channels as u8,
        active_stats: out.stats(),
        values: out.values,
        info,
    })
}

/// A grid's value type and leaf layout as far as this reader handles them.
enum ValueType {
    Voxels(ValueKind, LeafLayout),
    Points(ValueKind),
    Other(String),
}

/// Splits `Tree_<type>_5_4_3` into the value type name and how to read it.
fn value_type(tree_type: &str) -> (String, ValueType) {
    let Some(rest) = tree_type.strip_prefix("Tree_") else {
        return (tree_type.to_string(), ValueType::Other("tree type".into()));
    };
    let Some(name) = rest.strip_suffix("_5_4_3") else {
        let name = rest.split('_').next().unwrap_or(rest).to_string();
        return (
            name,
            ValueType::Other("tree configuration (only 5_4_3 is read)".into()),
        );
    };
    let k = |elem, channels| ValueKind { elem, channels };
    let v = |elem, channels| ValueType::Voxels(k(elem, channels), LeafLayout::Values);
    let t = match name {
        "float" => v(Elem::F32, 1),
        "double" => v(Elem::F64, 1),
        "half" => v(Elem::F16, 1),
        "int32" => v(Elem::I32, 1),
        "int64" => v(Elem::I64, 1),
        "uint32" => v(Elem::U32, 1),
        "vec3s" => v(Elem::F32, 3),
        "vec3d" => v(Elem::F64, 3),
        "vec3i" => v(Elem::I32, 3),
        "bool" => ValueType::Voxels(k(Elem::Bool, 1), LeafLayout::Bool),
        "mask" => ValueType::Voxels(k(Elem::Bool, 1), LeafLayout::Mask),
        "ptdataidx32" | "ptidx32" => ValueType::Points(k(Elem::U32, 1)),
        "ptdataidx64" | "ptidx64" => ValueType::Points(k(Elem::U64, 1)),
        _ => ValueType::Other(format!("value type {name:?}")),
    };
    (name.to_string(), t)
}

/// A grid's tree and how to read its leaf buffers.
struct Body {
    tree: Tree,
    codec: Codec,
    layout: LeafLayout,
    block_pos: u64,
}

/// A grid's description, and either its tree or why its voxels cannot be read.
struct Loaded {
    info: GridInfo,
    body: Result<Body, VdbError>,
}

/// The start of a grid: its compression flags, metadata and transform, and a reader left
/// at its topology.
struct GridHead<'a> {
    compression: u32,
    metadata: Vec<(String, String)>,
    transform: Result<Transform, VdbError>,
    /// The map's name, kept even when the map itself is not one this reader knows.
    map_name: String,
    topology: Reader<'a>,
}

fn grid_header<'a>(bytes: &'a [u8], gd: &Descriptor) -> Result<GridHead<'a>, VdbError> {
    let mut r = Reader::at(bytes, gd.grid_pos, "grid")?;
    let compression = r.u32("grid compression")?;
    let metadata = read_meta(&mut r)?;
    let map_name = r.clone().string("map type").unwrap_or_default();
    let transform = read_transform(&mut r);
    Ok(GridHead {
        compression,
        metadata,
        transform,
        map_name,
        topology: r,
    })
}

/// Describes grid `index` and reads its topology where the reader handles its type.
/// Grids of other types, or with unknown maps, still get a description (from their
/// metadata where the tree cannot be reached) and carry the reason in `body`.
fn load(bytes: &[u8], header: &Header, index: usize) -> Result<Loaded, VdbError> {
    let gd = &header.grids[index];
    let name = gd
        .unique_name
        .split('\x1e')
        .next()
        .unwrap_or("")
        .to_string();
    let GridHead {
        compression,
        metadata,
        transform,
        map_name,
        topology: r,
    } = grid_header(bytes, gd)?;
    let (value_name, vt) = value_type(&gd.tree_type);
    let mut info = GridInfo {
        name: name.clone(),
        value_type: value_name,
        tree_type: gd.tree_type.clone(),
        class: String::new(),
        active_voxels: 0,
        active_bbox: None,
        background: Vec::new(),
        map_type: map_name,
        is_linear: false,
        voxel_size: [0.0; 3],
        world_from_index: identity(),
        saved_as_half: gd.half,
        is_points: matches!(vt, ValueType::Points(_)),
        metadata: Vec::new(),
    };
    describe_from_metadata(&mut info, metadata, &transform);
    let (kind, layout) = match vt {
        ValueType::Voxels(k, l) => (k, Some(l)),
        ValueType::Points(k) => (k, None),
        ValueType::Other(what) => {
            let why = format!("grid {name:?} has an unsupported {what}");
            return Ok(Loaded {
                info,
                body: Err(VdbError::Unsupported(why)),
            });
        }
    };
    let (compression, source_transform, mut r, source) =
        tree_source(bytes, header, gd, (compression, transform.map(|_| ()), r))?;
    if let Err(e) = source_transform {
        // Without the map's size the topology cannot be found.
        let why = format!("grid {name:?}: {e}");
        return Ok(Loaded {
            info,
            body: Err(VdbError::Unsupported(why)),
        });
    }
    let codec = Codec {
        kind,
        compression,
        half: source.half,
    };
    let tree = read_topology(&mut r, &codec)?;
    let extent = tree.extent();
    info.active_voxels = extent.voxels;
    info.active_bbox = extent.bbox;
    info.background = tree.background[..kind.channels]
        .iter()
        .map(|&v| v as f32)
        .collect();
    let body = match layout {
        Some(layout) => Ok(Body {
            tree,
            codec,
            layout,
            block_pos: source.block_pos,
        }),
        None => Err(VdbError::PointsGrid(format!(
            "grid {name:?} holds points, not voxels ({} active voxels index its points)",
            extent.voxels
        ))),
    };
    Ok(Loaded { info, body })
}

/// The class, voxel count and bounds the grid's metadata gives (until
/// the tree is read), and the linear map's voxel size and matrix.
fn describe_from_metadata(
    info: &mut GridInfo,
    metadata: Vec<(String, String)>,
    transform: &Result<Transform, VdbError>,
) {
    info.class = match get(&metadata, "class") {
        Some(c @ ("fog volume" | "level set" | "staggered")) => c.to_string(),
        _ => "unknown".to_string(),
    };
    info.active_voxels = get(&metadata, "file_voxel_count")
        .and_then(|v| v.parse().ok())
        .unwrap_or(0);
    info.active_bbox = meta_bbox(&metadata);
    info.metadata = metadata;
    if let Ok(t) = transform {
        info.is_linear = t.linear;
        info.voxel_size = t.voxel_size;
        if t.linear {
            info.world_from_index = t.matrix;
        }
    }
}

/// The compression, whether the map was read, the reader at the topology,
/// and the grid that holds the tree.
type TreeSource<'a, 'h> = (u32, Result<(), VdbError>, Reader<'a>, &'h Descriptor);

/// Where grid `gd`'s tree is read from: its own header (`own`: the
/// compression, whether the map was read, the reader at the topology), or,
/// for an instance, its parent's, which holds the shared topology and
/// buffers.
fn tree_source<'a, 'h>(
    bytes: &'a [u8],
    header: &'h Header,
    gd: &'h Descriptor,
    own: (u32, Result<(), VdbError>, Reader<'a>),
) -> Result<TreeSource<'a, 'h>, VdbError> {
    if gd.instance_parent.is_empty() {
        return Ok((own.0, own.1, own.2, gd));
    }
    let parent = header
        .grids
        .iter()
        .find(|p| p.unique_name == gd.instance_parent && p.instance_parent.is_empty())
        .ok_or_else(|| {
            VdbError::Invalid(format!(
                "instance parent {:?} not found",
                gd.instance_parent
            ))
        })?;
    let head = grid_header(bytes, parent)?;
    Ok((
        head.compression,
        head.transform.map(|_| ()),
        head.topology,
        parent,
    ))
}

/// `file_bbox_min` / `file_bbox_max` metadata, for grids whose tree is not read.
fn meta_bbox(meta: &[(String, String)]) -> Option<([i32; 3], [i32; 3])> {
    let parse = |key| -> Option<[i32; 3]> {
        let v: Vec<i32> = get(meta, key)?
            .trim_matches(|c| c == '[' || c == ']')
            .split(',')
            .map(|s| s.trim().parse().ok())
            .collect::<Option<_>>()?;
        v.try_into().ok()
    };
    let (lo, hi) = (parse("file_bbox_min")?, parse("file_bbox_max")?);
    (0..3).all(|a| lo[a] <= hi[a]).then_some((lo, hi))
}

fn identity() -> [[f64; 4]; 4] {
    let mut m = [[0.0; 4]; 4];
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    m
}
