//! A volume past the 3D texture limit or the GPU budget: kept at full
//! resolution in chunk textures or a brick pool where one holds it, beside
//! a single texture downsampled to fit.

use super::encoding::LevelEncoder;
use super::*;
use crate::volume::Dims;

/// What a volume is prepared into: the single texture's levels and size,
/// and the full-resolution levels that one texture cannot hold.
pub(super) struct Placed {
    pub levels: Vec<Vec<u8>>,
    pub dims: Dims,
    pub full: Option<FullRes>,
    /// `levels[0]` is empty: it is uploaded from the volume's own bytes.
    pub level0_in_source: bool,
}

/// The limits a volume is past, and what may hold it at full resolution.
pub(super) struct OverLimit {
    pub max_3d: u32,
    pub max_chunks: usize,
    pub stream: StreamConfig,
    /// Within the 3D limit (so past the budget only).
    pub fits: bool,
    /// Past the budget, or streaming asked for.
    pub over_budget: bool,
    /// Bytes of the whole volume on the GPU, mips included.
    pub whole_bytes: u64,
    pub mips: bool,
    /// Chunks are uploaded from level 0 left in the volume (its bytes are
    /// the texels').
    pub chunks_from_source: bool,
    /// The pool encodes level-0 bricks from the shared volume.
    pub shared: bool,
}

impl OverLimit {
    /// Places the volume: a pool that holds every brick when there is one
    /// within the budget, else chunks, else a pool that streams, and a
    /// single texture downsampled to fit. On an H200, 512³ at 512 slices:
    /// 1.19 ms from the pool, 4.65 ms from 8 chunks, 0.68 ms in one
    /// texture (bench/results/h200-run7).
    pub fn place(&self, enc: &LevelEncoder, notes: &mut Vec<String>) -> Placed {
        let (d, max_3d, stream) = (enc.d, self.max_3d, self.stream);
        let texel_bytes = enc.texels.texel_bytes();
        let tex_dims = Dims::new(d.w.min(max_3d), d.h.min(max_3d), d.d.min(max_3d));
        let n_levels = if self.mips { d.full_mip_count() } else { 1 };
        let whole_pool = if self.over_budget {
            None
        } else {
            PageLayout::plan(d, texel_bytes, stream, max_3d, self.mips)
                .ok()
                .filter(PageLayout::holds_all)
        };
        let plan = ChunkLayout::plan(d, n_levels, max_3d).filter(|p| {
            p.count() <= self.max_chunks
                && self.max_chunks > 0
                && !self.over_budget
                && whole_pool.is_none()
        });
        let pages = match whole_pool {
            Some(p) => Some(Ok(p)),
            None if plan.is_none() => {
                Some(PageLayout::plan(d, texel_bytes, stream, max_3d, self.mips))
            }
            None => None,
        };
        let why = self.why(d);
        let mut placed = if let Some(plan) = plan {
            self.chunks(enc, plan, &why, tex_dims, notes)
        } else if let Some(Ok(pages)) = pages {
            self.pages(enc, pages, &why, notes)
        } else {
            if let Some(Err(e)) = &pages {
                notes.push(format!("{why}, but not streamed: {e}"));
            }
            if !self.fits {
                note_downsampled(d, max_3d, tex_dims, notes);
            }
            Placed {
                levels: Vec::new(),
                dims: tex_dims,
                full: None,
                level0_in_source: false,
            }
        };
        if placed.levels.is_empty() {
            placed.levels = enc.downsampled(placed.dims, self.mips);
        }
        placed
    }

    /// Why a volume of `d` is not one texture.
    fn why(&self, d: Dims) -> String {
        if self.over_budget && self.whole_bytes <= self.stream.budget {
            format!("{d}: streaming asked for (--stream)")
        } else if self.over_budget {
            format!(
                "{d} ({}) is over the GPU budget of {}",
                crate::render::paging::human(self.whole_bytes),
                crate::render::paging::human(self.stream.budget)
            )
        } else {
            format!("{d} is over this GPU's 3D texture limit of {}", self.max_3d)
        }
    }

    /// Full resolution in the chunks of `plan`; the single texture
    /// (`tex_dims`) is left to be downsampled.
    fn chunks(
        &self,
        enc: &LevelEncoder,
        plan: ChunkLayout,
        why: &str,
        tex_dims: Dims,
        notes: &mut Vec<String>,
    ) -> Placed {
        let from_source = self.chunks_from_source;
        let mut fl = vec![if from_source {
            Vec::new()
        } else {
            enc.level0()
        }];
        if self.mips {
            fl.extend(enc.chain_from_samples(usize::MAX));
        }
        let msg = format!(
            "{why}: bricked into {} chunks of up to {}^3 at full resolution ({} level(s)); the GPU plane pass (render --plane) and the scene preview read a copy downsampled to {tex_dims}",
            plan.count(),
            plan.edge(),
            fl.len()
        );
        log::info!("{msg}");
        notes.push(msg);
        Placed {
            levels: Vec::new(),
            dims: tex_dims,
            full: Some(FullRes {
                layout: FullLayout::Chunks(plan),
                levels: Arc::new(fl),
                level0_in_source: from_source,
            }),
            level0_in_source: false,
        }
    }

    /// Full resolution in the brick pool of `pages`, the single texture a
    /// level of the same mip chain.
    fn pages(
        &self,
        enc: &LevelEncoder,
        pages: PageLayout,
        why: &str,
        notes: &mut Vec<String>,
    ) -> Placed {
        let d = enc.d;
        let mut fl = vec![if self.shared {
            Vec::new()
        } else {
            enc.level0()
        }];
        let want = pages.level_count().max(2) as u32;
        let copy_level = self.copy_level(d, enc.texels.texel_bytes());
        let t = std::time::Instant::now();
        fl.extend(enc.chain_from_samples((want - 1).max(copy_level) as usize));
        log::debug!("mip chain from the samples: {:?}", t.elapsed());
        let tex_dims = d.mip(copy_level);
        let levels = vec![fl[copy_level as usize].clone()];
        fl.truncate(pages.level_count());
        let msg = self.pages_message(&pages, why, enc.texels.texel_bytes(), tex_dims);
        log::info!("{msg}");
        notes.push(msg);
        Placed {
            levels,
            dims: tex_dims,
            full: Some(FullRes {
                layout: FullLayout::Pages(pages),
                levels: Arc::new(fl),
                level0_in_source: self.shared,
            }),
            level0_in_source: false,
        }
    }

    /// The level of the single-texture copy beside a pool: the first
    /// within an eighth of the budget and the 3D limit (levels past the
    /// pinned one are kept only for it).
    fn copy_level(&self, d: Dims, texel_bytes: usize) -> u32 {
        let level_bytes =
            |l: u32| d.mip(l).voxel_count().unwrap_or(usize::MAX) as u64 * texel_bytes as u64;
        let fits_copy = |l: u32| {
            let m = d.mip(l);
            level_bytes(l) <= self.stream.budget / 8 && m.w.max(m.h).max(m.d) <= self.max_3d
        };
        (1..d.full_mip_count())
            .find(|&l| fits_copy(l))
            .unwrap_or(d.full_mip_count() - 1)
            .max(1)
    }

    /// What the pool of `pages` holds and how, for the notes and the log.
    fn pages_message(
        &self,
        pages: &PageLayout,
        why: &str,
        texel_bytes: usize,
        tex_dims: Dims,
    ) -> String {
        let pool_bytes = crate::render::paging::human(pages.pool_bytes(texel_bytes));
        if pages.holds_all() && !self.over_budget {
            format!(
                "{why}: bricked into {} bricks of {b}^3 at full resolution (levels 0 to {}), all resident in a brick pool ({pool_bytes}); the GPU plane pass and the scene preview read a copy downsampled to {tex_dims}",
                pages.tree.count(),
                pages.level_count() - 1,
                b = pages.tree.brick,
            )
        } else {
            format!(
                "{why}: streamed at full resolution in bricks of {b}^3 through a pool of {} bricks ({pool_bytes}), levels 0 to {}, refined where the view needs them; the GPU plane pass and the scene preview read a copy downsampled to {tex_dims}",
                pages.capacity(),
                pages.level_count() - 1,
                b = pages.tree.brick,
            )
        }
    }
}

/// Says in `notes` (and the log) that a volume of `d` past the 3D limit is
/// downsampled to `tex_dims`, and by how much.
fn note_downsampled(d: Dims, max_3d: u32, tex_dims: Dims, notes: &mut Vec<String>) {
    let f = [
        d.w as f64 / tex_dims.w as f64,
        d.h as f64 / tex_dims.h as f64,
        d.d as f64 / tex_dims.d as f64,
    ];
    let msg = format!(
        "{d} is over this GPU's 3D texture limit of {max_3d}: downsampled on the CPU to {tex_dims} (by {:.2}x, {:.2}x, {:.2}x)",
        f[0], f[1], f[2]
    );
    log::warn!("{msg}");
    notes.push(msg);
}
