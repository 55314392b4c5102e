//! Resampling a tree into a dense box: tiles from the topology, leaf values streamed from
//! the grid's buffer section, and statistics over the active voxels on the way.
//!
//! The box starts as the background, which is thus what remains only where no node exists;
//! tiles (active or not) and every leaf voxel then overwrite it with the value the tree
//! stores, as OpenVDB's accessor would return it.

use super::bytes::{bit, Reader};
use super::codec::Codec;
use super::parse::VdbError;
use super::tree::{Leaf, Tree, LEAF_LOG2, LOWER_LOG2, LOWER_TOTAL, UPPER_LOG2, UPPER_TOTAL};

/// How a grid's leaves store their values in the buffer section.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum LeafLayout {
    /// Value mask, then a compressed value array (`LeafNode<T>`).
    Values,
    /// Value mask, origin, then a bit mask of values (`LeafNode<bool>`).
    Bool,
    /// The value mask is the value, followed by the origin (`LeafNode<ValueMask>`).
    Mask,
}

/// Running min, max and count-weighted sum of active values.
#[derive(Default)]
struct Stats {
    n: u64,
    min: f64,
    max: f64,
    sum: f64,
}

impl Stats {
    fn add(&mut self, v: f64, count: u64) {
        if self.n == 0 {
            (self.min, self.max) = (v, v);
        } else {
            self.min = self.min.min(v);
            self.max = self.max.max(v);
        }
        self.n = self.n.saturating_add(count);
        self.sum += v * count as f64;
    }
}

/// The dense output being filled.
pub(super) struct Grid {
    pub min: [i32; 3],
    pub dims: [usize; 3],
    pub channels: usize,
    pub values: Vec<f32>,
    stats: Stats,
}

impl Grid {
    /// A box of `dims` voxels from `min`, every voxel set to `background`. The caller has
    /// checked the size against its memory cap.
    pub(super) fn new(min: [i32; 3], dims: [usize; 3], channels: usize, bg: [f64; 3]) -> Self {
        let n = dims[0] * dims[1] * dims[2];
        let one: Vec<f32> = bg[..channels].iter().map(|&v| v as f32).collect();
        let values = one.repeat(n);
        Self {
            min,
            dims,
            channels,
            values,
            stats: Stats::default(),
        }
    }

    /// Min, max and mean of the active values (magnitudes for vectors), if any.
    pub(super) fn stats(&self) -> Option<(f64, f64, f64)> {
        let s = &self.stats;
        (s.n > 0).then(|| (s.min, s.max, s.sum / s.n as f64))
    }

    fn scalar(&self, v: &[f64]) -> f64 {
        if self.channels == 1 {
            v[0]
        } else {
            v.iter().map(|x| x * x).sum::<f64>().sqrt()
        }
    }

    /// The part of `[lo, lo + 2^log2)` per axis inside the box, in box coordinates.
    fn clip(&self, lo: [i32; 3], log2: u32) -> Option<[(usize, usize); 3]> {
        let mut out = [(0, 0); 3];
        for a in 0..3 {
            let start = i64::from(lo[a]) - i64::from(self.min[a]);
            let end = (start + (1i64 << log2)).min(self.dims[a] as i64);
            let start = start.max(0);
            if start >= end {
                return None;
            }
            out[a] = (start as usize, end as usize);
        }
        Some(out)
    }

    fn index(&self, x: usize, y: usize, z: usize) -> usize {
        ((z * self.dims[1] + y) * self.dims[0] + x) * self.channels
    }

    /// Sets a cube tile of side `2^log2` at `lo` and counts it in the stats if active.
    fn tile(&mut self, lo: [i32; 3], log2: u32, value: [f64; 3], active: bool) {
        let c = self.channels;
        if active {
            let s = self.scalar(&value[..c]);
            self.stats.add(s, 1u64 << (3 * log2));
        }
        let Some([(x0, x1), (y0, y1), (z0, z1)]) = self.clip(lo, log2) else {
            return;
        };
        let v: Vec<f32> = value[..c].iter().map(|&x| x as f32).collect();
        for z in z0..z1 {
            for y in y0..y1 {
                let (a, b) = (self.index(x0, y, z), self.index(x1, y, z));
                for px in self.values[a..b].chunks_exact_mut(c) {
                    px.copy_from_slice(&v);
                }
            }
        }
    }

    /// Writes one leaf's 512 values (`channels` each, x-major order) and counts its active ones.
    fn leaf(&mut self, leaf: &Leaf, values: &[f64]) {
        let c = self.channels;
        for i in super::tree::set_bits(&leaf.mask) {
            let s = self.scalar(&values[i * c..(i + 1) * c]);
            self.stats.add(s, 1);
        }
        let Some([(x0, x1), (y0, y1), (z0, z1)]) = self.clip(leaf.origin, LEAF_LOG2) else {
            return;
        };
        let off = [0, 1, 2].map(|a| i64::from(leaf.origin[a]) - i64::from(self.min[a]));
        for z in z0..z1 {
            for y in y0..y1 {
                for x in x0..x1 {
                    let lx = (x as i64 - off[0]) as usize;
                    let ly = (y as i64 - off[1]) as usize;
                    let lz = (z as i64 - off[2]) as usize;
                    let i = (lx << 6) | (ly << 3) | lz;
                    let d = self.index(x, y, z);
                    for ch in 0..c {
                        self.values[d + ch] = values[i * c + ch] as f32;
                    }
                }
            }
        }
    }
}

/// Fills `grid` from the tree's tiles and from the leaf buffers that `r` points at.
pub(super) fn fill(
    grid: &mut Grid,
    tree: &Tree,
    codec: &Codec,
    layout: LeafLayout,
    r: &mut Reader,
) -> Result<(), VdbError> {
    let c = grid.channels;
    for t in &tree.tiles {
        grid.tile(t.origin, UPPER_TOTAL, t.value, t.active);
    }
    for u in &tree.uppers {
        for (i, o, active) in u.node.tiles(UPPER_LOG2, LOWER_TOTAL) {
            grid.tile(o, LOWER_TOTAL, u.node.value(i, c), active);
        }
        for l in &u.lowers {
            for (i, o, active) in l.node.tiles(LOWER_LOG2, LEAF_LOG2) {
                grid.tile(o, LEAF_LOG2, l.node.value(i, c), active);
            }
        }
    }
    for leaf in tree.leaves() {
        let values = read_leaf(r, leaf, codec, layout, tree.background)?;
        grid.leaf(leaf, &values);
    }
    Ok(())
}

/// Reads one leaf's buffer (`LeafNode::readBuffers` for file versions 222 and later).
fn read_leaf(
    r: &mut Reader,
    leaf: &Leaf,
    codec: &Codec,
    layout: LeafLayout,
    background: [f64; 3],
) -> Result<Vec<f64>, VdbError> {
    let bits = |m: &[u64]| (0..512).map(|i| f64::from(u8::from(bit(m, i)))).collect();
    match layout {
        // The topology's copy of the value mask is the one OpenVDB keeps when it can seek.
        LeafLayout::Values => {
            r.skip(64, "leaf value mask")?;
            codec.read_values(r, 512, &leaf.mask, background)
        }
        LeafLayout::Bool => {
            r.skip(64 + 12, "bool leaf mask and origin")?;
            Ok(bits(&r.mask(8, "bool leaf values")?))
        }
        LeafLayout::Mask => {
            let m = r.mask(8, "mask leaf values")?;
            r.skip(12, "mask leaf origin")?;
            Ok(bits(&m))
        }
    }
}
