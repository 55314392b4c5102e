//! How a streamed volume's pool is laid out: the budget and brick size
//! (from the adapter, the environment or the command line), and the plan of
//! slots and levels that fits them ([`super::paging`]).

use super::residency::BrickTree;
use crate::volume::Dims;

/// Budget and brick size for streaming.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StreamConfig {
    /// GPU bytes the volume may take; past it, it streams.
    pub budget: u64,
    /// Texels a brick owns per axis.
    pub brick: u32,
    /// Stream even a volume within the budget (the pool is then the
    /// budget's size): measures what the pool costs.
    pub force: bool,
}

/// The default brick edge, 32, by measurement (`volscope perf --stream
/// --brick B`, 512³ at 1024², 512 slices, on an H200): 1.20 ms at 32 against
/// 6.7 ms at 64 and 128 with empty-space skipping, 1.19, 1.19 and 3.88 ms
/// without it (one texture: 0.98 ms). Smaller bricks also waste less of
/// the budget on parts of the volume the view does not need; their cost is
/// the apron, (33/32)³ = 1.10 of the texels.
pub const DEFAULT_BRICK: u32 = 32;

impl StreamConfig {
    /// No budget: nothing streams.
    pub const UNLIMITED: Self = Self {
        budget: u64::MAX,
        brick: DEFAULT_BRICK,
        force: false,
    };

    /// `$VOLSCOPE_GPU_BUDGET` and `$VOLSCOPE_BRICK`, else the defaults.
    pub fn for_adapter(info: &wgpu::AdapterInfo) -> Self {
        Self {
            budget: budget_override().unwrap_or_else(|| default_budget(info)),
            brick: brick_override().unwrap_or(DEFAULT_BRICK),
            force: false,
        }
    }

    /// Bytes of one slot of `texel_bytes` texels.
    pub fn slot_bytes(&self, texel_bytes: usize) -> u64 {
        slot_bytes(self.brick, texel_bytes)
    }
}

/// Bytes of one slot: a brick of `brick`³ texels and its apron.
pub fn slot_bytes(brick: u32, texel_bytes: usize) -> u64 {
    (brick as u64 + 1).pow(3) * texel_bytes as u64
}

/// `$VOLSCOPE_GPU_BUDGET` (bytes, with K/M/G).
pub fn budget_override() -> Option<u64> {
    std::env::var("VOLSCOPE_GPU_BUDGET")
        .ok()
        .and_then(|v| parse_bytes(&v))
}

/// `$VOLSCOPE_BRICK`: the streamed brick edge.
pub fn brick_override() -> Option<u32> {
    std::env::var("VOLSCOPE_BRICK")
        .ok()
        .and_then(|v| v.trim().parse::<u32>().ok())
        .filter(|&b| (4..=512).contains(&b))
}

/// "512M", "2G", "1500000", "64K", "1.5M" (powers of 1024; unlike
/// [`crate::formats::options::parse_size`], a fraction is allowed).
pub fn parse_bytes(s: &str) -> Option<u64> {
    let (num, mul) = crate::formats::options::split_size_suffix(s)?;
    let v: f64 = num.trim().parse().ok()?;
    (v.is_finite() && v > 0.0).then_some((v * mul as f64) as u64)
}

/// The default budget for a device: wgpu cannot report GPU memory
/// (gfx-rs/wgpu#2447), so a CPU device gets half the machine's available
/// memory (its textures live there) and any other 8 GiB, which every
/// desktop GPU of the last years holds beside a window.
pub fn default_budget(info: &wgpu::AdapterInfo) -> u64 {
    if info.device_type == wgpu::DeviceType::Cpu {
        if let Some(b) = crate::formats::options::meminfo_bytes("MemAvailable") {
            return b / 2;
        }
    }
    8 << 30
}

/// How the pool is laid out and what it streams.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PageLayout {
    /// The bricks of every kept level.
    pub tree: BrickTree,
    /// Slots along x, y, z of the pool texture.
    pub slots: [u32; 3],
}

impl PageLayout {
    /// The layout for a `dims` volume of `texel_bytes` texels under
    /// `cfg`, in a pool no larger than `max_3d` a side; with `mips` every
    /// level down to 1×1×1 is kept (quadrilinear filtering reads them all,
    /// as the one texture's mip chain would give them). Errors when the
    /// budget cannot hold even the coarse level and a few bricks.
    pub fn plan(
        dims: Dims,
        texel_bytes: usize,
        cfg: StreamConfig,
        max_3d: u32,
        mips: bool,
    ) -> Result<Self, String> {
        let levels: Vec<[u32; 3]> = (0..dims.full_mip_count())
            .map(|l| dims.mip(l).to_array())
            .collect();
        Self::plan_levels(&levels, texel_bytes, cfg, max_3d, mips, usize::MAX)
    }

    /// [`Self::plan`] for levels of these sizes, level 0 first, with any
    /// factors between them (a store's multiscale), pinning the finest
    /// level of at most `pin` bricks (and of at most a quarter of the
    /// pool). Errors when the coarsest level given needs more slots than
    /// the pool has, since the pinned level is always resident.
    pub fn plan_levels(
        levels: &[[u32; 3]],
        texel_bytes: usize,
        cfg: StreamConfig,
        max_3d: u32,
        mips: bool,
        pin: usize,
    ) -> Result<Self, String> {
        let b = cfg.brick.max(4);
        let slot = cfg.slot_bytes(texel_bytes);
        // At most 511 slots an axis: the shader's page entries hold a
        // slot's grid position in 9 bits an axis ([`gpu_page_table`]).
        let per_axis = (max_3d / (b + 1)).clamp(1, SLOT_AXIS_MAX) as u64;
        let cap = (cfg.budget / slot).min(per_axis.pow(3)) as usize;
        if cap < 16 {
            return Err(format!(
                "a GPU budget of {} holds {cap} bricks of {b}^3; streaming needs at least 16 ({})",
                human(cfg.budget),
                human(16 * slot)
            ));
        }
        let pinned_max = |c: usize| {
            if mips {
                0
            } else {
                (c / 4).clamp(1, pin.max(1))
            }
        };
        let tree = BrickTree::new(levels, b, pinned_max(cap));
        // No more slots than the tree has bricks: a volume the budget holds
        // whole gets a pool of its own size, not of the budget's.
        let want = cap.min(tree.count().max(16));
        // Close to a cube, so rounding the last axis loses few slots; up
        // when that stays within the budget, so a whole tree fits.
        let c = want as f64;
        let sx = (c.cbrt().ceil() as u64).min(per_axis).max(1);
        let sy = ((c / sx as f64).sqrt().ceil() as u64).min(per_axis).max(1);
        let up = (want as u64).div_ceil(sx * sy).min(per_axis).max(1);
        let sz = if (sx * sy * up) as usize <= cap {
            up
        } else {
            (want as u64 / (sx * sy)).min(per_axis).max(1)
        };
        let slots = [sx as u32, sy as u32, sz as u32];
        let capacity = (sx * sy * sz) as usize;
        let tree = if mips || capacity >= cap / 4 * 4 || capacity >= tree.count() {
            tree
        } else {
            BrickTree::new(levels, b, pinned_max(capacity))
        };
        if tree.pinned_count() > capacity {
            return Err(format!(
                "the coarsest level ({:?}) is {} bricks of {b}^3, more than the {capacity} a GPU budget of {} holds",
                tree.levels[tree.pinned()].dims,
                tree.pinned_count(),
                human(cfg.budget)
            ));
        }
        Ok(Self { tree, slots })
    }

    /// Whether the pool holds every brick of every kept level at once, so
    /// that nothing is ever drawn coarser than the view wants.
    pub fn holds_all(&self) -> bool {
        self.capacity() >= self.tree.count()
    }

    /// Slots in the pool.
    pub fn capacity(&self) -> usize {
        self.slots.iter().map(|&s| s as usize).product()
    }

    /// Bytes of the pool texture for `texel_bytes` texels.
    pub fn pool_bytes(&self, texel_bytes: usize) -> u64 {
        self.capacity() as u64 * slot_bytes(self.tree.brick, texel_bytes)
    }

    /// Levels the pool streams from (0 ..= pinned).
    pub fn level_count(&self) -> usize {
        self.tree.levels.len()
    }

    /// The pool texture's size in texels.
    pub fn pool_texels(&self) -> [u32; 3] {
        self.slots.map(|s| s * (self.tree.brick + 1))
    }

    /// The uniform block the shader reads (see [`PAGED_SAMPLE`]).
    pub fn uniform(&self) -> Vec<[u32; 4]> {
        let t = &self.tree;
        let mut u = vec![
            [t.levels.len().min(16) as u32, t.brick, 0, 0],
            [self.slots[0], self.slots[1], self.slots[2], 0],
        ];
        for l in t.levels.iter().take(16) {
            u.push([l.grid[0], l.grid[1], l.grid[2], l.first]);
            u.push([l.dims[0], l.dims[1], l.dims[2], 0]);
        }
        u.resize(2 + 32, [0; 4]);
        u
    }
}

/// Bytes, readably.
pub fn human(b: u64) -> String {
    match b {
        b if b >= 1 << 30 => format!("{:.2} GiB", b as f64 / (1u64 << 30) as f64),
        b if b >= 1 << 20 => format!("{:.1} MiB", b as f64 / (1u64 << 20) as f64),
        b => format!("{:.0} KiB", b as f64 / 1024.0),
    }
}

/// Most slots along one axis of the pool (9 bits of a page entry).
pub const SLOT_AXIS_MAX: u32 = 511;

/// The page table as the shader reads it: each entry (level << 27 | slot)
/// becomes level << 27 | z << 18 | y << 9 | x, the slot's position in the
/// pool's grid, so that a sample finds its slot with shifts and masks
/// instead of three integer divisions. Entries with nothing resident stay
/// [`super::residency::NONE`].
pub fn gpu_page_table(entries: &[u32], slots: [u32; 3]) -> Vec<u32> {
    entries
        .iter()
        .map(|&e| {
            if e == super::residency::NONE {
                return e;
            }
            let s = e & 0x7ff_ffff;
            let [x, y, z] = [
                s % slots[0],
                (s / slots[0]) % slots[1],
                s / (slots[0] * slots[1]),
            ];
            debug_assert!(x.max(y).max(z) <= SLOT_AXIS_MAX);
            (e & !0x7ff_ffff) | z << 18 | y << 9 | x
        })
        .collect()
}
