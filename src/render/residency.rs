//! Which bricks of a streamed volume ([`super::paging`]) live in the GPU's
//! brick pool: a CPU decision made each frame from what the view needs,
//! independent of the GPU so it can be tested on its own.
//!
//! The bricks form an octree over the mip levels: brick b of level l + 1
//! is the parent of the bricks 2b and 2b + 1 (per axis) of level l. Every
//! brick of the coarsest kept level (the *pinned* level) is always
//! resident, so any sample can be answered, coarsely at worst.
//!
//! Each frame:
//! - every level-0 brick gets the level the view wants for it: none when it
//!   is outside the view, the clip box or empty under the transfer
//!   function, else the level whose texels cover about a pixel (or level 0
//!   when a full-resolution image is asked for);
//! - the *target* set grows from the pinned level by splitting, first, the
//!   brick whose texels cover the most pixels, while the pool has room
//!   (a screen-space error order, so the coarse image refines where it
//!   shows most);
//! - missing target bricks are loaded, parents first, into free slots or
//!   slots of the least recently wanted bricks outside the target, so the
//!   pool never holds more than its capacity.

use std::collections::BinaryHeap;

/// One level's brick grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Level {
    /// The level's size in texels.
    pub dims: [u32; 3],
    /// Bricks along x, y, z.
    pub grid: [u32; 3],
    /// Index of the level's first brick among all bricks.
    pub first: u32,
}

/// Bricks of `brick`³ texels over levels 0 ..= pinned.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BrickTree {
    /// Texels a brick owns per axis.
    pub brick: u32,
    /// Level 0 first; the last is the pinned level.
    pub levels: Vec<Level>,
}

impl BrickTree {
    /// The tree for levels of `dims` (level l is `dims[l]`), pinned at the
    /// finest level whose bricks take at most `pinned_max` slots (0: keep
    /// every level given, the last pinned).
    pub fn new(dims: &[[u32; 3]], brick: u32, pinned_max: usize) -> Self {
        let brick = brick.max(2);
        let mut levels = Vec::new();
        let mut first = 0u32;
        for d in dims {
            let grid = d.map(|n| n.max(1).div_ceil(brick));
            levels.push(Level {
                dims: *d,
                grid,
                first,
            });
            first += grid.iter().product::<u32>();
            if pinned_max > 0 && grid.iter().map(|&g| g as usize).product::<usize>() <= pinned_max {
                break;
            }
        }
        Self { brick, levels }
    }

    /// Bricks over all levels.
    pub fn count(&self) -> usize {
        self.levels
            .last()
            .map_or(0, |l| (l.first + l.grid.iter().product::<u32>()) as usize)
    }

    /// The pinned level.
    pub fn pinned(&self) -> usize {
        self.levels.len() - 1
    }

    /// Bricks of the pinned level.
    pub fn pinned_count(&self) -> usize {
        self.levels
            .last()
            .map_or(0, |l| l.grid.iter().product::<u32>() as usize)
    }

    /// Node index of brick `c` of level `l`.
    pub fn node(&self, l: usize, c: [u32; 3]) -> usize {
        let lv = &self.levels[l];
        (lv.first + c[0] + lv.grid[0] * (c[1] + lv.grid[1] * c[2])) as usize
    }

    /// Level and brick of node `n`.
    pub fn locate(&self, n: usize) -> (usize, [u32; 3]) {
        let l = self
            .levels
            .iter()
            .rposition(|lv| lv.first as usize <= n)
            .unwrap_or(0);
        let lv = &self.levels[l];
        let i = n as u32 - lv.first;
        let (gx, gy) = (lv.grid[0], lv.grid[1]);
        (l, [i % gx, (i / gx) % gy, i / (gx * gy)])
    }

    /// The parent of node `n` (None at the pinned level).
    pub fn parent(&self, n: usize) -> Option<usize> {
        let (l, c) = self.locate(n);
        let up = self.levels.get(l + 1)?;
        let down = self.levels[l];
        let p = [0, 1, 2].map(|a| self.parent_index(down, *up, a, c[a]));
        Some(self.node(l + 1, p))
    }

    /// Along axis `a`, the brick of level `up` that holds brick `c` of the
    /// finer level `down`: `c / 2` where `up` halves `down` (volscope's
    /// chain, and the odd last child goes to the last parent), else the one
    /// that holds the brick's first texel, for a pyramid of other factors
    /// (xy-only, or 10 → 5 → 2). The page table only needs the parent to be
    /// *a* coarser brick: the shader reads each level's own entry for the
    /// sample ([`super::paging`]).
    fn parent_index(&self, down: Level, up: Level, a: usize, c: u32) -> u32 {
        let last = up.grid[a] - 1;
        if halves(down.dims[a], up.dims[a]) {
            return (c / 2).min(last);
        }
        let texel = c as u64 * self.brick as u64 * up.dims[a] as u64 / down.dims[a].max(1) as u64;
        ((texel / self.brick as u64) as u32).min(last)
    }

    /// The children of node `n` (none at level 0).
    pub fn children(&self, n: usize) -> Vec<usize> {
        let (l, c) = self.locate(n);
        if l == 0 {
            return Vec::new();
        }
        let down = self.levels[l - 1];
        let up = self.levels[l];
        let range = |a: usize| {
            if !halves(down.dims[a], up.dims[a]) {
                // The children are a run, since the parent index grows with
                // the child's: find its ends from the rule itself.
                let from = (c[a] as u64 * down.dims[a] as u64 / up.dims[a].max(1) as u64)
                    .saturating_sub(1) as u32;
                let start = (from..down.grid[a])
                    .find(|&k| self.parent_index(down, up, a, k) >= c[a])
                    .unwrap_or(down.grid[a]);
                let end = (start..down.grid[a])
                    .find(|&k| self.parent_index(down, up, a, k) > c[a])
                    .unwrap_or(down.grid[a]);
                return start..end;
            }
            let lo = 2 * c[a];
            // The last parent also takes any odd child past 2·grid.
            let hi = if c[a] + 1 == up.grid[a] {
                down.grid[a]
            } else {
                (2 * c[a] + 2).min(down.grid[a])
            };
            lo..hi
        };
        let mut out = Vec::new();
        for z in range(2) {
            for y in range(1) {
                for x in range(0) {
                    out.push(self.node(l - 1, [x, y, z]));
                }
            }
        }
        out
    }

    /// How many level-0 texels one texel of level `l` spans, along the
    /// axis it spans most: 2^l for a halving chain. The view's level
    /// choice and the refinement order use it, so a pyramid of other
    /// factors (xy-only) picks the level whose texels cover about a pixel.
    pub fn scale(&self, l: usize) -> f32 {
        let (d0, dl) = (self.levels[0].dims, self.levels[l].dims);
        if (1..=l)
            .all(|k| (0..3).all(|a| halves(self.levels[k - 1].dims[a], self.levels[k].dims[a])))
        {
            return (1u64 << l.min(63)) as f32;
        }
        (0..3)
            .map(|a| d0[a].max(1) as f32 / dl[a].max(1) as f32)
            .fold(1.0, f32::max)
    }

    /// The level-0 texel range [lo, hi) brick `c` of level 0 owns.
    pub fn texels0(&self, c: [u32; 3]) -> ([u32; 3], [u32; 3]) {
        let d = self.levels[0].dims;
        let lo = [0, 1, 2].map(|a| c[a] * self.brick);
        let hi = [0, 1, 2].map(|a| ((c[a] + 1) * self.brick).min(d[a]));
        (lo, hi)
    }
}

/// Whether a level of `up` texels halves one of `down` as volscope's mip
/// chain does (n / 2, at least 1).
fn halves(down: u32, up: u32) -> bool {
    up == (down / 2).max(1)
}

/// What the view wants of one level-0 brick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Want {
    /// The coarsest level that is fine enough.
    pub level: u8,
    /// Pixels a level-0 texel covers there (the refinement priority).
    pub pixels: f32,
}

/// No slot / no brick.
pub const NONE: u32 = u32::MAX;

/// The pool's contents and their history.
#[derive(Debug, Clone)]
pub struct Residency {
    /// The bricks.
    pub tree: BrickTree,
    /// Slots in the pool.
    pub capacity: usize,
    slot: Vec<u32>,
    owner: Vec<u32>,
    stamp: Vec<u64>,
    free: Vec<u32>,
    frame: u64,
}

/// What one [`Residency::update`] decided.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Plan {
    /// Bricks to upload now, each with its slot, parents first.
    pub loads: Vec<(usize, u32)>,
    /// Target bricks still missing after these loads.
    pub pending: usize,
    /// The missing target bricks whose texels the source has not given
    /// yet, most wanted first (parents before children): what to ask it
    /// for next.
    pub missing: Vec<usize>,
    /// Bricks in the target.
    pub target: usize,
    /// Level-0 bricks wanted at a finer level than the target holds (the
    /// pool cannot hold all the view wants).
    pub coarser_than_wanted: usize,
    /// Bricks evicted to make room.
    pub evicted: usize,
}

/// A heap entry: footprint, then node (a total order on floats).
struct Prio(f32, usize);
impl PartialEq for Prio {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == std::cmp::Ordering::Equal
    }
}
impl Eq for Prio {}
impl PartialOrd for Prio {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Prio {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0).then(self.1.cmp(&o.1))
    }
}

impl Residency {
    /// An empty pool of `capacity` slots for `tree`.
    pub fn new(tree: BrickTree, capacity: usize) -> Self {
        let n = tree.count();
        Self {
            tree,
            capacity,
            slot: vec![NONE; n],
            owner: vec![NONE; capacity],
            stamp: vec![0; n],
            free: (0..capacity as u32).rev().collect(),
            frame: 0,
        }
    }

    /// The slot of node `n`, if resident.
    pub fn slot(&self, n: usize) -> Option<u32> {
        self.slot.get(n).copied().filter(|&s| s != NONE)
    }

    /// Bricks resident.
    pub fn resident(&self) -> usize {
        self.capacity - self.free.len()
    }

    /// The target for `wants` (one per level-0 brick, None: not needed).
    fn target(&self, wants: &[Option<Want>]) -> (Vec<usize>, usize) {
        let t = &self.tree;
        let n = t.count();
        // Finest wanted level and largest footprint under every node,
        // filled bottom-up.
        let mut level = vec![u8::MAX; n];
        let mut pixels = vec![0.0f32; n];
        for (i, w) in wants.iter().enumerate() {
            if let (Some(w), true) = (w, i < n) {
                level[i] = w.level;
                pixels[i] = w.pixels;
            }
        }
        for i in 0..n {
            if let Some(p) = t.parent(i) {
                level[p] = level[p].min(level[i]);
                pixels[p] = pixels[p].max(pixels[i]);
            }
        }
        let pinned = t.pinned();
        let first = t.levels[pinned].first as usize;
        let mut out: Vec<usize> = (first..first + t.pinned_count()).collect();
        let mut heap = BinaryHeap::new();
        let split = |i: usize, l: usize, heap: &mut BinaryHeap<Prio>| {
            if (level[i] as usize) < l {
                heap.push(Prio(pixels[i] * t.scale(l), i));
            }
        };
        for &i in &out {
            split(i, pinned, &mut heap);
        }
        while let Some(Prio(_, i)) = heap.pop() {
            let kids: Vec<usize> = t
                .children(i)
                .into_iter()
                .filter(|&k| level[k] != u8::MAX)
                .collect();
            if out.len() + kids.len() > self.capacity {
                continue;
            }
            let l = t.locate(i).0 - 1;
            for k in kids {
                out.push(k);
                split(k, l, &mut heap);
            }
        }
        // Level-0 bricks whose finest target ancestor is coarser than wanted.
        let mut held = vec![false; n];
        for &i in &out {
            held[i] = true;
        }
        let mut coarse = 0;
        for (i, w) in wants.iter().enumerate().take(n) {
            let Some(w) = w else { continue };
            let mut node = i;
            let mut l = 0usize;
            while !held[node] {
                match t.parent(node) {
                    Some(p) => {
                        node = p;
                        l += 1;
                    }
                    None => break,
                }
            }
            if l > w.level as usize {
                coarse += 1;
            }
        }
        (out, coarse)
    }

    /// Choose the target for `wants` and up to `max_loads` uploads (the
    /// pinned bricks are always loaded at once, so the first image has the
    /// whole volume), every brick's texels being at hand.
    pub fn update(&mut self, wants: &[Option<Want>], max_loads: usize) -> Plan {
        self.update_ready(wants, max_loads, &|_| true)
    }

    /// [`Self::update`] where only the bricks for which `ready` holds can
    /// be loaded now (a source that fetches them asynchronously): the
    /// others stay out of the pool, listed in [`Plan::missing`], and the
    /// page table keeps pointing at their coarser ancestors until they
    /// arrive.
    pub fn update_ready(
        &mut self,
        wants: &[Option<Want>],
        max_loads: usize,
        ready: &dyn Fn(usize) -> bool,
    ) -> Plan {
        self.frame += 1;
        let (target, coarser_than_wanted) = self.target(wants);
        let mut in_target = vec![false; self.tree.count()];
        for &i in &target {
            in_target[i] = true;
            self.stamp[i] = self.frame;
        }
        let pinned_first = self.tree.levels[self.tree.pinned()].first as usize;
        let mut plan = Plan {
            target: target.len(),
            coarser_than_wanted,
            ..Default::default()
        };
        let mut victims: Option<(Vec<u32>, usize)> = None;
        for &i in &target {
            if self.slot[i] != NONE {
                continue;
            }
            if !ready(i) {
                plan.pending += 1;
                plan.missing.push(i);
                continue;
            }
            if plan.loads.len() >= max_loads && i < pinned_first {
                plan.pending += 1;
                continue;
            }
            let s = match self.free.pop() {
                Some(s) => s,
                None => {
                    // The least recently wanted brick outside the target:
                    // one exists, since the target fits the pool. The
                    // candidates are sorted once per update, oldest first
                    // (ties by slot, as a scan would pick), instead of a
                    // scan of every slot per eviction. Their stamps do not
                    // change during the update, and a slot taken is owned
                    // by a target brick from then on.
                    let (owner, stamp) = (&self.owner, &self.stamp);
                    let (list, next) = victims.get_or_insert_with(|| {
                        let mut v: Vec<u32> = (0..self.capacity as u32)
                            .filter(|&s| !in_target[owner[s as usize] as usize])
                            .collect();
                        v.sort_by_key(|&s| stamp[owner[s as usize] as usize]);
                        (v, 0)
                    });
                    let Some(&slot) = list.get(*next) else {
                        plan.pending += 1;
                        continue;
                    };
                    *next += 1;
                    let v = self.owner[slot as usize] as usize;
                    self.slot[v] = NONE;
                    plan.evicted += 1;
                    slot
                }
            };
            self.slot[i] = s;
            self.owner[s as usize] = i as u32;
            plan.loads.push((i, s));
        }
        plan
    }

    /// Bricks resident and bricks in all, per level (level 0 first): what
    /// the viewer shows of a volume still refining.
    pub fn resident_per_level(&self) -> Vec<(usize, usize)> {
        self.tree
            .levels
            .iter()
            .map(|lv| {
                let first = lv.first as usize;
                let n = lv.grid.iter().map(|&g| g as usize).product::<usize>();
                let held = self.slot[first..first + n]
                    .iter()
                    .filter(|&&s| s != NONE)
                    .count();
                (held, n)
            })
            .collect()
    }

    /// The page table: per node, the finest resident brick at or above it
    /// as (level << 27 | slot), or [`NONE`] when nothing above it is
    /// resident yet.
    pub fn page_table(&self) -> Vec<u32> {
        let t = &self.tree;
        let mut out = vec![NONE; t.count()];
        for l in (0..t.levels.len()).rev() {
            let lv = t.levels[l];
            let end = lv.first as usize + lv.grid.iter().product::<u32>() as usize;
            for i in lv.first as usize..end {
                out[i] = match self.slot[i] {
                    NONE => t.parent(i).map_or(NONE, |p| out[p]),
                    s => ((l as u32) << 27) | s,
                };
            }
        }
        out
    }
}

#[cfg(test)]
#[path = "residency_tests.rs"]
mod tests;
