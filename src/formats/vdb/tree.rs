//! The topology of an OpenVDB 5-4-3 tree: root tiles, upper (32³) and lower (16³) internal
//! nodes with their child and value masks and tile values, and the leaf (8³) value masks.
//!
//! This is what `RootNode::readTopology` and `InternalNode::readTopology` read. Leaf values
//! live in a later section of the grid (the buffers) and are streamed by `super::dense`,
//! so the topology alone answers how many voxels are active and where.

use super::bytes::{bit, count_ones, Reader};
use super::codec::Codec;
use super::parse::VdbError;

/// log2 of the upper internal node's width in children, and of its width in voxels.
pub(super) const UPPER_LOG2: u32 = 5;
pub(super) const UPPER_TOTAL: u32 = 12;
/// log2 of the lower internal node's width in children, and of its width in voxels.
pub(super) const LOWER_LOG2: u32 = 4;
pub(super) const LOWER_TOTAL: u32 = 7;
/// log2 of the leaf's width in voxels.
pub(super) const LEAF_LOG2: u32 = 3;

/// Upper bound on tile values held at once, so a file of many empty internal nodes cannot
/// make the reader allocate far more than the file suggests (real trees hold a few million).
const MAX_TABLE_VALUES: usize = 1 << 26;

/// A root-level tile: one value for a whole 4096³ region.
#[derive(Debug)]
pub(super) struct RootTile {
    pub origin: [i32; 3],
    pub value: [f64; 3],
    pub active: bool,
}

/// An internal node: which entries are children, which tiles are active, and every entry's
/// tile value (`channels` doubles per entry; child entries hold unused values).
#[derive(Debug)]
pub(super) struct Internal {
    pub origin: [i32; 3],
    pub child_mask: Vec<u64>,
    pub value_mask: Vec<u64>,
    pub values: Vec<f64>,
}

/// A leaf's origin and active-voxel mask (for mask grids the mask is also the value).
#[derive(Debug)]
pub(super) struct Leaf {
    pub origin: [i32; 3],
    pub mask: Vec<u64>,
}

#[derive(Debug)]
pub(super) struct Lower {
    pub node: Internal,
    pub leaves: Vec<Leaf>,
}

#[derive(Debug)]
pub(super) struct Upper {
    pub node: Internal,
    pub lowers: Vec<Lower>,
}

/// A grid's tree without leaf values. `uppers` are sorted by origin, the order in which
/// OpenVDB reads their buffers.
#[derive(Debug)]
pub(super) struct Tree {
    pub background: [f64; 3],
    pub tiles: Vec<RootTile>,
    pub uppers: Vec<Upper>,
}

/// Active voxel count and inclusive bounding box of a tree.
#[derive(Debug, Default)]
pub(super) struct Extent {
    pub voxels: u64,
    pub bbox: Option<([i32; 3], [i32; 3])>,
}

impl Extent {
    fn add_box(&mut self, lo: [i32; 3], hi: [i32; 3], voxels: u64) {
        self.voxels = self.voxels.saturating_add(voxels);
        self.bbox = Some(match self.bbox {
            None => (lo, hi),
            Some((a, b)) => (
                [0, 1, 2].map(|i| a[i].min(lo[i])),
                [0, 1, 2].map(|i| b[i].max(hi[i])),
            ),
        });
    }
}

/// The origin of entry `i` of a node at `origin` with `2^log2` entries a side, each
/// `2^child_total` voxels wide. Node origins are aligned, so this cannot overflow.
pub(super) fn child_origin(origin: [i32; 3], i: usize, log2: u32, child_total: u32) -> [i32; 3] {
    let side = (1usize << log2) - 1;
    let local = [i >> (2 * log2), (i >> log2) & side, i & side];
    [0, 1, 2].map(|a| origin[a].wrapping_add((local[a] as i32) << child_total))
}

/// Reads `Tree::readTopology`: buffer count, background, root tiles and the child nodes.
pub(super) fn read_topology(r: &mut Reader, codec: &Codec) -> Result<Tree, VdbError> {
    let kind = codec.kind;
    let _buffer_count = r.i32("tree buffer count")?;
    let background = kind.read(r, "background")?;
    let num_tiles = r.u32("root tile count")?;
    let num_children = r.u32("root child count")?;
    let mut tiles = Vec::new();
    for _ in 0..num_tiles {
        let origin = aligned(r.coord("root tile origin")?, UPPER_TOTAL)?;
        let value = kind.read(r, "root tile value")?;
        let active = r.u8("root tile state")? != 0;
        tiles.push(RootTile {
            origin,
            value,
            active,
        });
    }
    let mut budget = MAX_TABLE_VALUES;
    let mut uppers = Vec::new();
    for _ in 0..num_children {
        let origin = aligned(r.coord("root child origin")?, UPPER_TOTAL)?;
        let node = read_internal(r, codec, origin, UPPER_LOG2, background, &mut budget)?;
        let mut lowers = Vec::new();
        for i in set_bits(&node.child_mask) {
            let o = child_origin(origin, i, UPPER_LOG2, LOWER_TOTAL);
            let lower = read_internal(r, codec, o, LOWER_LOG2, background, &mut budget)?;
            let mut leaves = Vec::new();
            for j in set_bits(&lower.child_mask) {
                leaves.push(Leaf {
                    origin: child_origin(o, j, LOWER_LOG2, LEAF_LOG2),
                    mask: r.mask(8, "leaf value mask")?,
                });
            }
            lowers.push(Lower {
                node: lower,
                leaves,
            });
        }
        uppers.push(Upper { node, lowers });
    }
    uppers.sort_by_key(|u| u.node.origin);
    tiles.sort_by_key(|t| t.origin);
    let dup_child = uppers
        .windows(2)
        .any(|w| w[0].node.origin == w[1].node.origin);
    let dup_tile = tiles.windows(2).any(|w| w[0].origin == w[1].origin)
        || tiles.iter().any(|t| {
            uppers
                .binary_search_by_key(&t.origin, |u| u.node.origin)
                .is_ok()
        });
    if dup_child || dup_tile {
        return Err(VdbError::Invalid(
            "two root entries share one origin".into(),
        ));
    }
    Ok(Tree {
        background,
        tiles,
        uppers,
    })
}

/// Rejects a root entry whose origin is not a multiple of the upper node's width.
fn aligned(origin: [i32; 3], total: u32) -> Result<[i32; 3], VdbError> {
    if origin.iter().any(|v| v & ((1 << total) - 1) != 0) {
        return Err(VdbError::Invalid(format!(
            "root entry origin {origin:?} is not aligned to {} voxels",
            1 << total
        )));
    }
    Ok(origin)
}

/// `InternalNode::readTopology` without its children: two masks and the value table.
fn read_internal(
    r: &mut Reader,
    codec: &Codec,
    origin: [i32; 3],
    log2: u32,
    background: [f64; 3],
    budget: &mut usize,
) -> Result<Internal, VdbError> {
    let count = 1usize << (3 * log2);
    let want = count * codec.kind.channels;
    *budget = budget.checked_sub(want).ok_or_else(|| {
        VdbError::Unsupported("tree has more internal nodes than this reader holds".into())
    })?;
    let child_mask = r.mask(count / 64, "internal child mask")?;
    let value_mask = r.mask(count / 64, "internal value mask")?;
    let values = codec.read_values(r, count, &value_mask, background)?;
    Ok(Internal {
        origin,
        child_mask,
        value_mask,
        values,
    })
}

/// Indices of the set bits of a mask, in increasing order.
pub(super) fn set_bits(mask: &[u64]) -> impl Iterator<Item = usize> + '_ {
    mask.iter().enumerate().flat_map(|(w, &word)| {
        let mut bits = word;
        std::iter::from_fn(move || {
            if bits == 0 {
                return None;
            }
            let b = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            Some(w * 64 + b)
        })
    })
}

impl Internal {
    /// Tile entries (not children) with their index, origin and active state.
    pub(super) fn tiles(
        &self,
        log2: u32,
        child_total: u32,
    ) -> impl Iterator<Item = (usize, [i32; 3], bool)> + '_ {
        let count = 1usize << (3 * log2);
        (0..count)
            .filter(|&i| !bit(&self.child_mask, i))
            .map(move |i| {
                let o = child_origin(self.origin, i, log2, child_total);
                (i, o, bit(&self.value_mask, i))
            })
    }

    /// The tile value of entry `i`.
    pub(super) fn value(&self, i: usize, channels: usize) -> [f64; 3] {
        let mut v = [0.0; 3];
        v[..channels].copy_from_slice(&self.values[i * channels..(i + 1) * channels]);
        v
    }
}

impl Tree {
    /// Counts active voxels (tiles by their voxel count) and their bounding box.
    pub(super) fn extent(&self) -> Extent {
        let mut e = Extent::default();
        let mut add_tile = |o: [i32; 3], total: u32| {
            let hi = o.map(|v| v.saturating_add((1 << total) - 1));
            e.add_box(o, hi, 1u64 << (3 * total));
        };
        for t in self.tiles.iter().filter(|t| t.active) {
            add_tile(t.origin, UPPER_TOTAL);
        }
        for u in &self.uppers {
            for (_, o, active) in u.node.tiles(UPPER_LOG2, LOWER_TOTAL) {
                if active {
                    add_tile(o, LOWER_TOTAL);
                }
            }
            for l in &u.lowers {
                for (_, o, active) in l.node.tiles(LOWER_LOG2, LEAF_LOG2) {
                    if active {
                        add_tile(o, LEAF_LOG2);
                    }
                }
            }
        }
        for leaf in self.leaves() {
            if let Some((lo, hi)) = leaf_bbox(leaf) {
                e.add_box(lo, hi, count_ones(&leaf.mask) as u64);
            }
        }
        e
    }

    /// Every leaf in buffer order.
    pub(super) fn leaves(&self) -> impl Iterator<Item = &Leaf> {
        self.uppers
            .iter()
            .flat_map(|u| u.lowers.iter().flat_map(|l| l.leaves.iter()))
    }
}

/// Bounding box of a leaf's active voxels (leaf offsets are x-major: x·64 + y·8 + z).
fn leaf_bbox(leaf: &Leaf) -> Option<([i32; 3], [i32; 3])> {
    let mut lo = [i32::MAX; 3];
    let mut hi = [i32::MIN; 3];
    let mut any = false;
    for i in set_bits(&leaf.mask) {
        any = true;
        let local = [(i >> 6) as i32, ((i >> 3) & 7) as i32, (i & 7) as i32];
        for a in 0..3 {
            let v = leaf.origin[a].saturating_add(local[a]);
            lo[a] = lo[a].min(v);
            hi[a] = hi[a].max(v);
        }
    }
    any.then_some((lo, hi))
}
