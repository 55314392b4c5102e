//! NanoVDB (.nvdb) files as plain data: grid descriptions and dense voxel boxes.
//!
//! NanoVDB has no Rust crate; a file is a container of flat grid buffers whose layout
//! is fixed by the C++ headers (`nanovdb/NanoVDB.h`, `nanovdb/util/IO.h`, ABI 32).
//! [`read_info`] describes every grid from its headers alone (ZIP grids are only
//! inflated as far as the root node). [`read_dense`] turns one grid's index bounding
//! box into a dense array, reading the tree the way NanoVDB's accessor does.
//!
//! Input is treated as hostile: every offset and size is bounds-checked, sizes are
//! checked before memory is reserved, and a malformed file yields an error, never a
//! panic.

use std::borrow::Cow;

use super::codec;
use super::container::{self, FileGrid};
use super::layout::{
    self, class_name, f64_at, flag_names, grid, i32_at, root, tree, type_name, u32_at, u64_at,
    version_string, Layout, CLASS_POINT_DATA, CLASS_POINT_INDEX, GRID_DATA_SIZE, MAGIC,
    MAJOR_VERSION, TREE_DATA_SIZE,
};
use super::tree as walk;

/// What a NanoVDB file says about one grid.
#[derive(Clone, Debug, PartialEq)]
pub struct GridInfo {
    pub name: String,
    /// "Float", "Double", "Int16", "Int32", "Int64", "Vec3f", "Vec3d", "Mask", "Half",
    /// "UInt32", "Boolean", "RGBA8", "Fp4", "Fp8", "Fp16", "FpN", "Vec4f", "Vec4d", "Index".
    pub grid_type: String,
    /// "UNKNOWN", "LEVEL_SET", "FOG", "STAGGERED", "POINT_INDEX", "POINT_DATA",
    /// "TOPOLOGY", "VOXEL_VOLUME", "INDEX_GRID".
    pub class: String,
    /// The grid's NanoVDB version, "major.minor.patch".
    pub version: String,
    pub active_voxels: u64,
    /// The root's bounding box of active values, inclusive; `None` when empty.
    pub index_bbox: Option<([i32; 3], [i32; 3])>,
    /// One value per channel; empty for value types this reader cannot decode.
    pub background: Vec<f32>,
    pub voxel_size: [f64; 3],
    /// Row-major; world = M · [i, j, k, 1].
    pub world_from_index: [[f64; 4]; 4],
    /// Further facts, for display: codec, sizes, checksum, flags, node and tile counts.
    pub metadata: Vec<(String, String)>,
}

/// One grid's index bounding box as a dense array.
#[derive(Clone, Debug, PartialEq)]
pub struct Dense {
    pub info: GridInfo,
    pub min: [i32; 3],
    pub dims: [u32; 3],
    /// 1, or 3 for vector grids.
    pub channels: u8,
    /// x fastest, then y, then z; channels interleaved. Int32 values are cast to f32.
    pub values: Vec<f32>,
    /// Min, max and mean over the active voxels in the box (tiles weighted by their
    /// voxel count; the magnitude for vectors); `None` when none is active.
    pub active_stats: Option<(f64, f64, f64)>,
}

#[derive(Debug, thiserror::Error)]
pub enum NanoVdbError {
    #[error("invalid NanoVDB data: {0}")]
    Invalid(String),
    #[error("unsupported NanoVDB content: {0}")]
    Unsupported(String),
    #[error("empty NanoVDB grid: {0}")]
    Empty(String),
    #[error("a dense {dims:?} box needs {needed} bytes, over the limit of {cap}")]
    TooLarge {
        dims: [u64; 3],
        needed: u64,
        cap: u64,
    },
    #[error("grid {index} asked for, the file holds {count}")]
    NoSuchGrid { index: usize, count: usize },
}

/// What the grid buffer's headers say, beyond [`GridInfo`].
struct Head {
    root: usize,
    layout: Option<Layout>,
    grid_class: u32,
    taper: f64,
    background: [f32; 3],
}

/// Describes every grid of the file.
pub fn read_info(bytes: &[u8]) -> Result<Vec<GridInfo>, NanoVdbError> {
    container::grids(bytes)?
        .iter()
        .map(|g| grid_head(g).map(|(_, info, _)| info))
        .collect()
}

/// Grid `grid` (counting from 0 in file order) as a dense box, refused with
/// [`NanoVdbError::TooLarge`] before anything is reserved when the box would need
/// more than `max_bytes`.
pub fn read_dense(bytes: &[u8], grid: usize, max_bytes: u64) -> Result<Dense, NanoVdbError> {
    let grids = container::grids(bytes)?;
    let file = grids.get(grid).ok_or(NanoVdbError::NoSuchGrid {
        index: grid,
        count: grids.len(),
    })?;
    let (mut buf, info, head) = grid_head(file)?;
    let name = &info.name;
    if head.grid_class == CLASS_POINT_INDEX || head.grid_class == CLASS_POINT_DATA {
        return Err(NanoVdbError::Unsupported(format!(
            "grid '{name}' is a point grid ({}), not a volume",
            info.class
        )));
    }
    let Some(lay) = head.layout else {
        return Err(NanoVdbError::Unsupported(format!(
            "grid '{name}' has values of type {}",
            info.grid_type
        )));
    };
    if head.taper != 1.0 {
        return Err(NanoVdbError::Unsupported(format!(
            "grid '{name}' has a tapered (frustum) map, taper {}",
            head.taper
        )));
    }
    let Some((min, max)) = info.index_bbox else {
        return Err(NanoVdbError::Empty(format!(
            "grid '{name}' has no active voxels"
        )));
    };
    let channels = lay.value.channels();
    let dims = [0, 1, 2].map(|a| (i64::from(max[a]) - i64::from(min[a]) + 1) as u64);
    let voxels = dims.iter().try_fold(1u64, |acc, &d| acc.checked_mul(d));
    let needed = voxels
        .and_then(|v| v.checked_mul(4 * u64::from(channels)))
        .unwrap_or(u64::MAX);
    if needed > max_bytes
        || usize::try_from(needed).is_err()
        || dims.iter().any(|&d| d > u64::from(u32::MAX))
    {
        return Err(NanoVdbError::TooLarge {
            dims,
            needed,
            cap: max_bytes,
        });
    }
    let count = (needed / 4) as usize;
    if (buf.len() as u64) < file.grid_size {
        buf = codec::decode(file, None)?;
    }
    let mut values = Vec::new();
    values
        .try_reserve_exact(count)
        .map_err(|_| NanoVdbError::TooLarge {
            dims,
            needed,
            cap: max_bytes,
        })?;
    for _ in 0..count / usize::from(channels) {
        values.extend_from_slice(&head.background[..usize::from(channels)]);
    }
    let out = walk::Dense {
        min,
        dims: dims.map(|d| d as usize),
        channels: usize::from(channels),
        values: &mut values,
    };
    let stats = walk::fill(&buf, &lay, head.root, out)?;
    let active_stats =
        (stats.count > 0).then(|| (stats.min, stats.max, stats.sum / stats.count as f64));
    Ok(Dense {
        info,
        min,
        dims: dims.map(|d| d as u32),
        channels,
        values,
        active_stats,
    })
}

/// The decoded start of a grid buffer (at least through the root node) and what it says.
fn grid_head<'a>(file: &FileGrid<'a>) -> Result<(Cow<'a, [u8]>, GridInfo, Head), NanoVdbError> {
    let first = codec::decode(file, Some(GRID_DATA_SIZE + TREE_DATA_SIZE))?;
    let root_offset = u64_at(&first, GRID_DATA_SIZE + tree::ROOT_OFFSET, "root offset")?;
    let grid_type = u32_at(&first, grid::TYPE, "grid type")?;
    let root_size = layout::layout(grid_type).map_or(root::FIXED, |l| l.root_size);
    let root_pos = usize::try_from(root_offset)
        .ok()
        .and_then(|o| o.checked_add(GRID_DATA_SIZE))
        .filter(|p| {
            p.checked_add(root_size)
                .is_some_and(|end| end as u64 <= file.grid_size)
        })
        .ok_or_else(|| {
            NanoVdbError::Invalid(format!(
                "root node offset {root_offset} lies outside the grid"
            ))
        })?;
    let buf = if first.len() >= root_pos + root_size {
        first
    } else {
        codec::decode(file, Some(root_pos + root_size))?
    };
    let (info, head) = describe(file, &buf, root_pos)?;
    Ok((buf, info, head))
}

fn describe(
    file: &FileGrid<'_>,
    buf: &[u8],
    root_pos: usize,
) -> Result<(GridInfo, Head), NanoVdbError> {
    let (version, grid_type, grid_class) = check_grid(file, buf)?;
    let lay = layout::layout(grid_type);
    let mut background = [0.0f32; 3];
    if let Some(lay) = &lay {
        let at = root_pos + lay.background;
        background = lay
            .value
            .read(buf, at)
            .ok_or_else(|| {
                NanoVdbError::Invalid(format!("background at byte {at} lies past the end"))
            })?
            .0;
    }
    let channels = lay.map_or(0, |l| usize::from(l.value.channels()));

    let mut bbox = [[0i32; 3]; 2];
    for (i, c) in bbox.iter_mut().flatten().enumerate() {
        *c = i32_at(buf, root_pos + root::BBOX + 4 * i, "root bbox")?;
    }
    let index_bbox = (0..3)
        .all(|a| bbox[0][a] <= bbox[1][a])
        .then_some((bbox[0], bbox[1]));

    let f64s = |at: usize, what: &str| f64s_at(buf, at, what);
    let mut world_from_index = [
        [0.0, 0.0, 0.0, 0.0],
        [0.0; 4],
        [0.0; 4],
        [0.0, 0.0, 0.0, 1.0],
    ];
    let t = f64s(grid::VEC_D, "map translation")?;
    for (r, row) in world_from_index.iter_mut().take(3).enumerate() {
        let m = f64s(grid::MAT_D + 24 * r, "map matrix")?;
        *row = [m[0], m[1], m[2], t[r]];
    }
    let taper = f64_at(buf, grid::TAPER_D, "map taper")?;

    let name = if file.name.is_empty() {
        layout::c_string(buf, grid::NAME, grid::NAME_LEN)
    } else {
        file.name.clone()
    };
    let info = GridInfo {
        name,
        grid_type: type_name(grid_type),
        class: class_name(grid_class),
        version: version_string(version),
        active_voxels: u64_at(
            buf,
            GRID_DATA_SIZE + tree::VOXEL_COUNT,
            "active voxel count",
        )?,
        index_bbox,
        background: background[..channels].to_vec(),
        voxel_size: f64s(grid::VOXEL_SIZE, "voxel size")?,
        world_from_index,
        metadata: metadata(file, buf, root_pos, taper)?,
    };
    Ok((
        info,
        Head {
            root: root_pos,
            layout: lay,
            grid_class,
            taper,
            background,
        },
    ))
}

/// The grid buffer's magic, major version, type, class and size, which
/// must match the file header's; returns the version, type and class.
fn check_grid(file: &FileGrid<'_>, buf: &[u8]) -> Result<(u32, u32, u32), NanoVdbError> {
    if u64_at(buf, grid::MAGIC, "grid magic")? != MAGIC {
        return Err(NanoVdbError::Invalid(format!(
            "grid '{}' does not start with the NanoVDB magic",
            file.name
        )));
    }
    let version = u32_at(buf, grid::VERSION, "grid version")?;
    if version >> 21 != MAJOR_VERSION {
        return Err(NanoVdbError::Unsupported(format!(
            "grid '{}' has NanoVDB version {}; this reader reads {MAJOR_VERSION}.x",
            file.name,
            version_string(version)
        )));
    }
    let grid_type = u32_at(buf, grid::TYPE, "grid type")?;
    let grid_class = u32_at(buf, grid::CLASS, "grid class")?;
    if grid_type != file.grid_type || grid_class != file.grid_class {
        return Err(NanoVdbError::Invalid(format!(
            "grid '{}' is {} {} in the file header but {} {} in its buffer",
            file.name,
            class_name(file.grid_class),
            type_name(file.grid_type),
            class_name(grid_class),
            type_name(grid_type)
        )));
    }
    let grid_size = u64_at(buf, grid::SIZE, "grid size")?;
    if grid_size != file.grid_size {
        return Err(NanoVdbError::Invalid(format!(
            "grid '{}' is {grid_size} bytes by its buffer but {} by the file header",
            file.name, file.grid_size
        )));
    }
    Ok((version, grid_type, grid_class))
}

/// Three f64 at `at`.
fn f64s_at(buf: &[u8], at: usize, what: &str) -> Result<[f64; 3], NanoVdbError> {
    Ok([
        f64_at(buf, at, what)?,
        f64_at(buf, at + 8, what)?,
        f64_at(buf, at + 16, what)?,
    ])
}

fn metadata(
    file: &FileGrid<'_>,
    buf: &[u8],
    root_pos: usize,
    taper: f64,
) -> Result<Vec<(String, String)>, NanoVdbError> {
    let u32s = |at: usize, what: &str| -> Result<[u32; 3], NanoVdbError> {
        Ok([
            u32_at(buf, at, what)?,
            u32_at(buf, at + 4, what)?,
            u32_at(buf, at + 8, what)?,
        ])
    };
    let nodes = u32s(GRID_DATA_SIZE + tree::NODE_COUNT, "node counts")?;
    let tiles = u32s(GRID_DATA_SIZE + tree::TILE_COUNT, "tile counts")?;
    let mut wb = [0.0f64; 6];
    for (i, w) in wb.iter_mut().enumerate() {
        *w = f64_at(buf, grid::WORLD_BBOX + 8 * i, "world bbox")?;
    }
    let mut out = vec![
        ("codec", file.codec.name().to_string()),
        ("grid bytes", file.grid_size.to_string()),
        ("file bytes", file.payload.len().to_string()),
        (
            "checksum",
            format!("{:#018x}", u64_at(buf, grid::CHECKSUM, "checksum")?),
        ),
        ("flags", flag_names(u32_at(buf, grid::FLAGS, "grid flags")?)),
        (
            "grid index",
            format!(
                "{} of {}",
                u32_at(buf, grid::INDEX, "grid index")?,
                u32_at(buf, grid::COUNT, "grid count")?
            ),
        ),
        (
            "nodes (upper, lower, leaf)",
            format!("{}, {}, {}", nodes[2], nodes[1], nodes[0]),
        ),
        (
            "active tiles (root, upper, lower)",
            format!("{}, {}, {}", tiles[2], tiles[1], tiles[0]),
        ),
        (
            "root table size",
            u32_at(buf, root_pos + root::TABLE_SIZE, "root table size")?.to_string(),
        ),
        (
            "world bbox",
            format!(
                "[{}, {}, {}] to [{}, {}, {}]",
                wb[0], wb[1], wb[2], wb[3], wb[4], wb[5]
            ),
        ),
    ];
    let blind = u32_at(buf, grid::BLIND_COUNT, "blind data count")?;
    if blind > 0 {
        out.push(("blind data entries", blind.to_string()));
    }
    if taper != 1.0 {
        out.push(("map taper", taper.to_string()));
    }
    Ok(out.into_iter().map(|(k, v)| (k.to_string(), v)).collect())
}
