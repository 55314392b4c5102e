//! Byte layout of NanoVDB 32.x grid buffers, and bounds-checked little-endian reads.
//!
//! A NanoVDB grid is a C++ struct tree laid flat in memory (`nanovdb/NanoVDB.h`), so
//! every offset and size here is what `offsetof`/`sizeof` give for those structs with
//! their 32-byte alignment on a little-endian 64-bit host. Sizes depend on the value
//! type, hence one [`Layout`] per grid type. Nothing here trusts the buffer: every
//! read goes through [`field`], which fails instead of indexing past the end.

use super::parse::NanoVdbError;

/// "NanoVDB0" read as a little-endian u64: the first word of a file segment and of a grid.
pub const MAGIC: u64 = 0x3042_4456_6f6e_614e;
/// The ABI (and so file-format) version this layout describes.
pub const MAJOR_VERSION: u32 = 32;

/// `GridData`: 672 bytes at the start of every grid buffer.
pub const GRID_DATA_SIZE: usize = 672;
/// `TreeData`: 64 bytes right after `GridData`.
pub const TREE_DATA_SIZE: usize = 64;

/// Field offsets inside `GridData`.
pub mod grid {
    pub const MAGIC: usize = 0;
    pub const CHECKSUM: usize = 8;
    pub const VERSION: usize = 16;
    pub const FLAGS: usize = 20;
    pub const INDEX: usize = 24;
    pub const COUNT: usize = 28;
    pub const SIZE: usize = 32;
    pub const NAME: usize = 40;
    pub const NAME_LEN: usize = 256;
    /// `Map::mMatD`: 3×3 doubles, row-major for world = M·ijk + t.
    pub const MAT_D: usize = 296 + 88;
    /// `Map::mVecD`: the translation t.
    pub const VEC_D: usize = 296 + 232;
    /// `Map::mTaperD`: a placeholder that writers set to 1.
    pub const TAPER_D: usize = 296 + 256;
    pub const WORLD_BBOX: usize = 560;
    pub const VOXEL_SIZE: usize = 608;
    pub const CLASS: usize = 632;
    pub const TYPE: usize = 636;
    pub const BLIND_COUNT: usize = 648;
}

/// Field offsets inside `TreeData` (relative to the tree, which sits at [`GRID_DATA_SIZE`]).
pub mod tree {
    /// Byte offset from the tree to the root node (`mNodeOffset[3]`).
    pub const ROOT_OFFSET: usize = 24;
    /// Leaf, lower and upper node counts (3 × u32).
    pub const NODE_COUNT: usize = 32;
    /// Active tiles in lower, upper and root nodes (3 × u32).
    pub const TILE_COUNT: usize = 44;
    pub const VOXEL_COUNT: usize = 56;
}

/// `RootData` fields shared by every value type.
pub mod root {
    pub const BBOX: usize = 0;
    pub const TABLE_SIZE: usize = 24;
    /// Size of the part of `RootData` that does not depend on the value type.
    pub const FIXED: usize = 28;
}

/// `GridClass` codes of point grids, which hold points rather than a volume.
pub const CLASS_POINT_INDEX: u32 = 4;
pub const CLASS_POINT_DATA: u32 = 5;

/// Root-level tiles cover 4096³ voxels, upper-node entries 128³, lower-node entries 8³.
pub const ROOT_TILE_DIM: i64 = 4096;
pub const UPPER_CHILD_DIM: i64 = 128;
pub const LOWER_CHILD_DIM: i64 = 8;

/// Leaf fields shared by every leaf type.
pub mod leaf {
    pub const FLAGS: usize = 15;
    pub const VALUE_MASK: usize = 16;
    /// `LeafFnBase::mMinimum` and `mQuantum` of quantised leaves.
    pub const QUANT_MIN: usize = 80;
    pub const QUANTUM: usize = 84;
    /// Codes of quantised leaves start after the 96-byte `LeafFnBase`.
    pub const CODES: usize = 96;
}

/// How one stored value is encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Value {
    F32,
    F64,
    I16,
    I32,
    I64,
    U32,
    Vec3F32,
    Vec3F64,
}

impl Value {
    pub fn size(self) -> usize {
        match self {
            Value::I16 => 2,
            Value::F32 | Value::I32 | Value::U32 => 4,
            Value::F64 | Value::I64 => 8,
            Value::Vec3F32 => 12,
            Value::Vec3F64 => 24,
        }
    }

    pub fn channels(self) -> u8 {
        match self {
            Value::Vec3F32 | Value::Vec3F64 => 3,
            _ => 1,
        }
    }

    /// The value at `at`: its channels as f32 (as the dense volume stores them) and
    /// the number statistics use (the exact value, or the magnitude of a vector).
    pub fn read(self, b: &[u8], at: usize) -> Option<([f32; 3], f64)> {
        let bytes = b.get(at..at.checked_add(self.size())?)?;
        let f4 =
            |i: usize| f32::from_le_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
        let f8 = |i: usize| {
            let mut w = [0u8; 8];
            w.copy_from_slice(&bytes[i..i + 8]);
            f64::from_le_bytes(w)
        };
        let scalar = |s: f64, f: f32| ([f, 0.0, 0.0], s);
        Some(match self {
            Value::F32 => scalar(f64::from(f4(0)), f4(0)),
            Value::F64 => scalar(f8(0), f8(0) as f32),
            Value::I16 => {
                let v = i16::from_le_bytes([bytes[0], bytes[1]]);
                scalar(f64::from(v), f32::from(v))
            }
            Value::I32 => {
                let v = i32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
                scalar(f64::from(v), v as f32)
            }
            Value::U32 => {
                let v = u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]);
                scalar(f64::from(v), v as f32)
            }
            Value::I64 => {
                let mut w = [0u8; 8];
                w.copy_from_slice(&bytes[..8]);
                let v = i64::from_le_bytes(w);
                scalar(v as f64, v as f32)
            }
            Value::Vec3F32 => {
                let v = [f4(0), f4(4), f4(8)];
                let m = v.iter().map(|&c| f64::from(c) * f64::from(c)).sum::<f64>();
                (v, m.sqrt())
            }
            Value::Vec3F64 => {
                let v = [f8(0), f8(8), f8(16)];
                let m = v.iter().map(|c| c * c).sum::<f64>();
                (v.map(|c| c as f32), m.sqrt())
            }
        })
    }
}

/// How leaf nodes store their 512 values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LeafKind {
    /// `mValues[512]` of the grid's value type at `values`; the node is `size` bytes.
    Plain {
        values: usize,
        size: usize,
    },
    /// 4-bit codes, two per byte, low nibble first.
    Fp4,
    Fp8,
    Fp16,
    /// 1, 2, 4, 8 or 16-bit codes; the width is `1 << (flags >> 5)`.
    FpN,
}

impl LeafKind {
    /// Node size in bytes; `None` for FpN, whose size depends on each leaf's width.
    pub fn fixed_size(self) -> Option<usize> {
        match self {
            LeafKind::Plain { size, .. } => Some(size),
            LeafKind::Fp4 => Some(leaf::CODES + 256),
            LeafKind::Fp8 => Some(leaf::CODES + 512),
            LeafKind::Fp16 => Some(leaf::CODES + 1024),
            LeafKind::FpN => None,
        }
    }
}

/// An upper (32³ entries) or lower (16³ entries) internal node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NodeLayout {
    /// log2 of the entries per axis: 5 or 4.
    pub log2: u32,
    pub size: usize,
    /// Start of the tile table (`mTable`), one union of value or child offset per entry.
    pub table: usize,
    pub stride: usize,
}

impl NodeLayout {
    pub const VALUE_MASK: usize = 32;

    pub fn child_mask(self) -> usize {
        Self::VALUE_MASK + (1usize << (3 * self.log2)) / 8
    }
}

/// Everything about a grid type's node layout that the dense walk needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// The type of tile values and background (f32 for quantised grids).
    pub value: Value,
    pub root_size: usize,
    pub background: usize,
    pub tile_size: usize,
    pub tile_value: usize,
    pub upper: NodeLayout,
    pub lower: NodeLayout,
    pub leaf: LeafKind,
}

/// The node layout of grid type code `grid_type`, for the types a dense reader can use.
pub fn layout(grid_type: u32) -> Option<Layout> {
    // (upper size, upper table, lower size, lower table, stride) by tile width.
    const NODES_8: (usize, usize, usize, usize, usize) = (270_400, 8256, 33_856, 1088, 8);
    const NODES_16: (usize, usize, usize, usize, usize) = (532_544, 8256, 66_624, 1088, 16);
    const NODES_24: (usize, usize, usize, usize, usize) = (794_720, 8288, 99_424, 1120, 24);
    let plain = |values, size| LeafKind::Plain { values, size };
    // (value, root size, background offset, tile size, tile value offset, nodes, leaf)
    let (value, root_size, background, tile_size, tile_value, nodes, leaf) = match grid_type {
        1 => (Value::F32, 64, 28, 32, 20, NODES_8, plain(96, 2144)),
        2 => (Value::F64, 96, 32, 32, 24, NODES_8, plain(128, 4224)),
        3 => (Value::I16, 64, 28, 32, 20, NODES_8, plain(96, 1120)),
        4 => (Value::I32, 64, 28, 32, 20, NODES_8, plain(96, 2144)),
        5 => (Value::I64, 96, 32, 32, 24, NODES_8, plain(128, 4224)),
        6 => (Value::Vec3F32, 96, 28, 32, 20, NODES_16, plain(128, 6272)),
        7 => (
            Value::Vec3F64,
            128,
            32,
            64,
            24,
            NODES_24,
            plain(160, 12_448),
        ),
        10 => (Value::U32, 64, 28, 32, 20, NODES_8, plain(96, 2144)),
        13 => (Value::F32, 64, 28, 32, 20, NODES_8, LeafKind::Fp4),
        14 => (Value::F32, 64, 28, 32, 20, NODES_8, LeafKind::Fp8),
        15 => (Value::F32, 64, 28, 32, 20, NODES_8, LeafKind::Fp16),
        16 => (Value::F32, 64, 28, 32, 20, NODES_8, LeafKind::FpN),
        _ => return None,
    };
    let (upper_size, upper_table, lower_size, lower_table, stride) = nodes;
    Some(Layout {
        value,
        root_size,
        background,
        tile_size,
        tile_value,
        upper: NodeLayout {
            log2: 5,
            size: upper_size,
            table: upper_table,
            stride,
        },
        lower: NodeLayout {
            log2: 4,
            size: lower_size,
            table: lower_table,
            stride,
        },
        leaf,
    })
}

/// A packed `Version` (11 bits major, 11 minor, 10 patch) as "major.minor.patch".
pub fn version_string(v: u32) -> String {
    format!("{}.{}.{}", v >> 21, (v >> 10) & 0x7ff, v & 0x3ff)
}

/// The name of a `GridType` code.
pub fn type_name(code: u32) -> String {
    const NAMES: [&str; 20] = [
        "Unknown", "Float", "Double", "Int16", "Int32", "Int64", "Vec3f", "Vec3d", "Mask", "Half",
        "UInt32", "Boolean", "RGBA8", "Fp4", "Fp8", "Fp16", "FpN", "Vec4f", "Vec4d", "Index",
    ];
    NAMES
        .get(code as usize)
        .map_or_else(|| format!("Unknown({code})"), |s| (*s).to_string())
}

/// The name of a `GridClass` code.
pub fn class_name(code: u32) -> String {
    const NAMES: [&str; 9] = [
        "UNKNOWN",
        "LEVEL_SET",
        "FOG",
        "STAGGERED",
        "POINT_INDEX",
        "POINT_DATA",
        "TOPOLOGY",
        "VOXEL_VOLUME",
        "INDEX_GRID",
    ];
    NAMES
        .get(code as usize)
        .map_or_else(|| format!("UNKNOWN({code})"), |s| (*s).to_string())
}

/// Names of the set `GridFlags` bits.
pub fn flag_names(flags: u32) -> String {
    const NAMES: [&str; 6] = [
        "long grid name",
        "bbox",
        "min/max",
        "average",
        "standard deviation",
        "breadth-first",
    ];
    let mut out: Vec<String> = NAMES
        .iter()
        .enumerate()
        .filter(|(i, _)| flags & (1 << i) != 0)
        .map(|(_, n)| (*n).to_string())
        .collect();
    if flags >> NAMES.len() != 0 {
        out.push(format!(
            "unknown bits {:#x}",
            flags >> NAMES.len() << NAMES.len()
        ));
    }
    out.join(", ")
}

/// `N` bytes at `off`, or an error naming `what` when the buffer is too short.
pub fn field<const N: usize>(buf: &[u8], off: usize, what: &str) -> Result<[u8; N], NanoVdbError> {
    off.checked_add(N)
        .and_then(|end| buf.get(off..end))
        .and_then(|s| s.try_into().ok())
        .ok_or_else(|| {
            NanoVdbError::Invalid(format!(
                "{what} at byte {off} lies past the end ({} bytes)",
                buf.len()
            ))
        })
}

pub fn u16_at(buf: &[u8], off: usize, what: &str) -> Result<u16, NanoVdbError> {
    field(buf, off, what).map(u16::from_le_bytes)
}

pub fn u32_at(buf: &[u8], off: usize, what: &str) -> Result<u32, NanoVdbError> {
    field(buf, off, what).map(u32::from_le_bytes)
}

pub fn i32_at(buf: &[u8], off: usize, what: &str) -> Result<i32, NanoVdbError> {
    field(buf, off, what).map(i32::from_le_bytes)
}

pub fn u64_at(buf: &[u8], off: usize, what: &str) -> Result<u64, NanoVdbError> {
    field(buf, off, what).map(u64::from_le_bytes)
}

pub fn i64_at(buf: &[u8], off: usize, what: &str) -> Result<i64, NanoVdbError> {
    field(buf, off, what).map(i64::from_le_bytes)
}

pub fn f32_at(buf: &[u8], off: usize, what: &str) -> Result<f32, NanoVdbError> {
    field(buf, off, what).map(f32::from_le_bytes)
}

pub fn f64_at(buf: &[u8], off: usize, what: &str) -> Result<f64, NanoVdbError> {
    field(buf, off, what).map(f64::from_le_bytes)
}

/// A C string of at most `len` bytes at `off` (up to its first NUL), read lossily as UTF-8.
pub fn c_string(buf: &[u8], off: usize, len: usize) -> String {
    let bytes = buf
        .get(off..off.saturating_add(len).min(buf.len()))
        .unwrap_or(&[]);
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    String::from_utf8_lossy(&bytes[..end]).into_owned()
}
