//! Filling a dense box from the tree: root tiles, upper and lower internal nodes, leaves.
//!
//! The walk goes top-down and visits only the table entries whose region meets the
//! box, so its cost is bounded by the box and the root table, whatever the offsets in
//! the file say. A node's region comes from its parent's entry (as NanoVDB's accessor
//! finds it), never from the node's own header. Each voxel gets the value the tree
//! stores (leaf values whether active or not, else the value of the tile that covers
//! it); voxels that no root entry covers keep the background. Root entries with the
//! same key are looked up first-match, as `RootNode::probeTile` does.

use std::collections::HashSet;

use super::layout::{
    i64_at, root, u32_at, u64_at, Layout, NodeLayout, LOWER_CHILD_DIM, ROOT_TILE_DIM,
    UPPER_CHILD_DIM,
};
use super::leaf::Leaf;
use super::parse::NanoVdbError;

/// Min, max and sum over active voxels, tiles counted once per voxel they cover.
#[derive(Clone, Copy, Debug)]
pub struct Stats {
    pub count: u64,
    pub sum: f64,
    pub min: f64,
    pub max: f64,
}

impl Stats {
    fn new() -> Self {
        Stats {
            count: 0,
            sum: 0.0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }

    fn add(&mut self, v: f64, n: u64) {
        self.count += n;
        self.sum += v * n as f64;
        if v < self.min {
            self.min = v;
        }
        if v > self.max {
            self.max = v;
        }
    }
}

/// An inclusive box of voxel coordinates.
#[derive(Clone, Copy, Debug)]
struct Box3 {
    lo: [i64; 3],
    hi: [i64; 3],
}

impl Box3 {
    /// The part of the cube at `origin` with side `dim` that lies inside `self`.
    fn clip(&self, origin: [i64; 3], dim: i64) -> Option<Box3> {
        let lo = [0, 1, 2].map(|a| self.lo[a].max(origin[a]));
        let hi = [0, 1, 2].map(|a| self.hi[a].min(origin[a] + dim - 1));
        (0..3).all(|a| lo[a] <= hi[a]).then_some(Box3 { lo, hi })
    }

    fn voxels(&self) -> u64 {
        (0..3)
            .map(|a| (self.hi[a] - self.lo[a] + 1) as u64)
            .product()
    }
}

/// The dense output: `channels` f32 per voxel of the box, x fastest.
pub struct Dense<'o> {
    pub min: [i32; 3],
    pub dims: [usize; 3],
    pub channels: usize,
    pub values: &'o mut [f32],
}

struct Walk<'b, 'o> {
    buf: &'b [u8],
    lay: &'b Layout,
    out: Dense<'o>,
    bounds: Box3,
    stats: Stats,
}

/// The origin of the 4096³ region a root key stands for; `None` for keys that no
/// coordinate maps to (each field holds `coord >> 12` in 20 of its 21 bits).
fn key_origin(key: u64) -> Option<[i64; 3]> {
    const FIELD: u64 = (1 << 21) - 1;
    let fields = [(key >> 42) & FIELD, (key >> 21) & FIELD, key & FIELD];
    if key >> 63 != 0 || fields.iter().any(|&f| f >= 1 << 20) {
        return None;
    }
    Some(fields.map(|f| i64::from((f << 12) as u32 as i32)))
}

/// The byte position `base + offset` of a node of `size` bytes, if it lies in `buf`.
fn child_pos(
    buf: &[u8],
    base: usize,
    offset: i64,
    size: usize,
    what: &str,
) -> Result<usize, NanoVdbError> {
    i64::try_from(base)
        .ok()
        .and_then(|b| b.checked_add(offset))
        .and_then(|p| usize::try_from(p).ok())
        .filter(|&p| p.checked_add(size).is_some_and(|end| end <= buf.len()))
        .ok_or_else(|| {
            NanoVdbError::Invalid(format!(
                "{what} at offset {offset} from byte {base} lies outside the {}-byte grid",
                buf.len()
            ))
        })
}

impl Walk<'_, '_> {
    fn fill_box(&mut self, b: Box3, value: [f32; 3], stat: f64, active: bool) {
        let ch = self.out.channels;
        let [nx, ny, _] = self.out.dims;
        let min = self.out.min.map(i64::from);
        for z in b.lo[2]..=b.hi[2] {
            for y in b.lo[1]..=b.hi[1] {
                let row = ((z - min[2]) as usize * ny + (y - min[1]) as usize) * nx;
                let start = (row + (b.lo[0] - min[0]) as usize) * ch;
                let end = (row + (b.hi[0] - min[0]) as usize + 1) * ch;
                for voxel in self.out.values[start..end].chunks_exact_mut(ch) {
                    voxel.copy_from_slice(&value[..ch]);
                }
            }
        }
        if active {
            self.stats.add(stat, b.voxels());
        }
    }

    fn root(&mut self, pos: usize) -> Result<(), NanoVdbError> {
        let lay = self.lay;
        let table = u32_at(self.buf, pos + root::TABLE_SIZE, "root table size")? as usize;
        let tiles = pos + lay.root_size;
        if table
            .checked_mul(lay.tile_size)
            .is_none_or(|n| n > self.buf.len().saturating_sub(tiles))
        {
            return Err(NanoVdbError::Invalid(format!(
                "root table of {table} tiles runs past the end of the grid"
            )));
        }
        let mut seen = HashSet::new();
        for t in 0..table {
            let tile = tiles + t * lay.tile_size;
            let key = u64_at(self.buf, tile, "root tile key")?;
            let Some(origin) = key_origin(key) else {
                continue;
            };
            let Some(clip) = self.bounds.clip(origin, ROOT_TILE_DIM) else {
                continue;
            };
            if !seen.insert(key) {
                continue;
            }
            let child = i64_at(self.buf, tile + 8, "root tile child")?;
            if child == 0 {
                let state = u32_at(self.buf, tile + 16, "root tile state")? != 0;
                let (v, s) = self.value_at(tile + lay.tile_value, "root tile value")?;
                self.fill_box(clip, v, s, state);
            } else {
                let upper = child_pos(self.buf, pos, child, lay.upper.size, "upper node")?;
                self.internal(upper, lay.upper, origin, clip)?;
            }
        }
        Ok(())
    }

    fn value_at(&self, at: usize, what: &str) -> Result<([f32; 3], f64), NanoVdbError> {
        self.lay
            .value
            .read(self.buf, at)
            .ok_or_else(|| NanoVdbError::Invalid(format!("{what} at byte {at} lies past the end")))
    }

    /// An upper or lower node at `pos` covering the cube at `origin`; `clip` is the part in the box.
    fn internal(
        &mut self,
        pos: usize,
        node: NodeLayout,
        origin: [i64; 3],
        clip: Box3,
    ) -> Result<(), NanoVdbError> {
        let lay = self.lay;
        let upper = node.log2 == 5;
        let child_dim = if upper {
            UPPER_CHILD_DIM
        } else {
            LOWER_CHILD_DIM
        };
        let bytes = self
            .buf
            .get(pos..pos + node.size)
            .ok_or_else(|| NanoVdbError::Invalid("internal node".into()))?;
        let bit = |mask: usize, n: usize| bytes[mask + (n >> 3)] >> (n & 7) & 1 != 0;
        let range =
            |a: usize| (clip.lo[a] - origin[a]) / child_dim..=(clip.hi[a] - origin[a]) / child_dim;
        for ix in range(0) {
            for iy in range(1) {
                for iz in range(2) {
                    let n = ((ix << (2 * node.log2)) | (iy << node.log2) | iz) as usize;
                    let at = [ix, iy, iz];
                    let sub_origin = [0, 1, 2].map(|a| origin[a] + at[a] * child_dim);
                    let Some(sub) = clip.clip(sub_origin, child_dim) else {
                        continue;
                    };
                    let entry = pos + node.table + n * node.stride;
                    if bit(node.child_mask(), n) {
                        let offset = i64_at(self.buf, entry, "child offset")?;
                        if upper {
                            let lower =
                                child_pos(self.buf, pos, offset, lay.lower.size, "lower node")?;
                            self.internal(lower, lay.lower, sub_origin, sub)?;
                        } else {
                            let leaf = child_pos(self.buf, pos, offset, 0, "leaf node")?;
                            self.leaf(leaf, sub_origin, sub)?;
                        }
                    } else {
                        let (v, s) = self.value_at(entry, "tile value")?;
                        self.fill_box(sub, v, s, bit(NodeLayout::VALUE_MASK, n));
                    }
                }
            }
        }
        Ok(())
    }

    fn leaf(&mut self, pos: usize, origin: [i64; 3], clip: Box3) -> Result<(), NanoVdbError> {
        let leaf = Leaf::at(self.buf, pos, self.lay)?;
        let ch = self.out.channels;
        let [nx, ny, _] = self.out.dims;
        let min = self.out.min.map(i64::from);
        for z in clip.lo[2]..=clip.hi[2] {
            for y in clip.lo[1]..=clip.hi[1] {
                let row = ((z - min[2]) as usize * ny + (y - min[1]) as usize) * nx;
                for x in clip.lo[0]..=clip.hi[0] {
                    let n = (((x - origin[0]) << 6) | ((y - origin[1]) << 3) | (z - origin[2]))
                        as usize;
                    let (v, s) = leaf.value(n);
                    let at = (row + (x - min[0]) as usize) * ch;
                    self.out.values[at..at + ch].copy_from_slice(&v[..ch]);
                    if leaf.active(n) {
                        self.stats.add(s, 1);
                    }
                }
            }
        }
        Ok(())
    }
}

/// Writes every voxel of `out`'s box from the tree whose root node is at byte `root_pos`.
/// `out.values` must already hold the background.
pub fn fill(
    buf: &[u8],
    lay: &Layout,
    root_pos: usize,
    out: Dense<'_>,
) -> Result<Stats, NanoVdbError> {
    let lo = out.min.map(i64::from);
    let hi = [0, 1, 2].map(|a| lo[a] + out.dims[a] as i64 - 1);
    let mut walk = Walk {
        buf,
        lay,
        out,
        bounds: Box3 { lo, hi },
        stats: Stats::new(),
    };
    walk.root(root_pos)?;
    Ok(walk.stats)
}
