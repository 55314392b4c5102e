//! Volumes past the GPU memory budget: a brick pool (one 3D texture of
//! fixed slots) and a page table, filled from the CPU copy's mip levels on
//! demand ([`super::residency`] decides which bricks), so any volume the
//! machine can hold in RAM renders within a fixed GPU budget.
//!
//! A slot holds one brick of B³ texels of some level plus a one-texel
//! apron on its high side (the texels a trilinear sample at the brick's far
//! face also reads, clamped at the volume's edge), exactly as a chunk does
//! ([`super::chunks`]): every sample a resident brick answers reads the
//! texels the whole level's texture would, so faces are seamless.
//!
//! The page table has one entry per brick of every level: the finest
//! resident brick at or above it, as level and slot. The shader reads the
//! entry of the brick that owns the sample at the level it wants; when that
//! entry names a coarser level it moves there and reads that level's own
//! entry for the sample (the owning brick can differ by the half-texel
//! shift between levels), until it reaches a resident brick. The pinned
//! level is always resident, so this ends, on its first or second read in
//! practice.
//!
//! Why a pool and not the chunk textures: the chunks must all be on the GPU
//! at once, and their count is bounded by the sampled-texture bindings; the
//! pool is one binding of any number of slots, which is what a budget
//! needs. The cost is the page-table read per sample, which only the paged
//! pipelines carry.

use super::brick_source::{BrickSource, MemoryBricks, SourceProgress};
use super::residency::{BrickTree, Plan, Residency, Want};
use super::texels::TexelEncoder;
use super::{GpuContext, RenderError};
use crate::view::camera::View;
use crate::volume::Volume;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use wgpu::util::DeviceExt;

pub use super::page_layout::*;

/// Bricks of an asynchronous source a frame loads at least, when they
/// have arrived (about 140 MiB of f32 bricks of 32³).
const ASYNC_LOADS_PER_FRAME: usize = 1024;

/// What the view wants of every level-0 brick. `clip` is the clip box in
/// fractions of the volume, `occupied(lo, hi)` says whether a level-0
/// texel range may be visible under the transfer function, and `full`
/// asks level 0 for everything visible (a headless still), where the
/// viewer picks the level whose texels cover about one pixel.
///
/// It runs every frame of a streamed volume, over every level-0 brick
/// (32768 for 1024³ in bricks of 32³), so the slabs of bricks run in
/// parallel and a brick's test allocates nothing.
pub fn wants(
    tree: &BrickTree,
    view: &View,
    half: [f64; 3],
    clip: [[f64; 3]; 2],
    occupied: &(dyn Fn([u32; 3], [u32; 3]) -> bool + Sync),
    full: bool,
) -> Vec<Option<Want>> {
    use rayon::prelude::*;
    let l0 = tree.levels[0];
    let n = l0.dims.map(|v| v.max(1) as f64);
    let voxel = (0..3)
        .map(|a| 2.0 * half[a] / n[a])
        .fold(f64::INFINITY, f64::min);
    let scales: Vec<f32> = (0..tree.levels.len()).map(|l| tree.scale(l)).collect();
    let [gx, gy, gz] = l0.grid.map(|g| g as usize);
    let mut out = vec![None; gx * gy * gz];
    out.par_chunks_mut(gx.max(1))
        .enumerate()
        .for_each(|(row, wants)| {
            let (y, z) = ((row % gy) as u32, (row / gy) as u32);
            for (x, w) in wants.iter_mut().enumerate() {
                let (lo, hi) = tree.texels0([x as u32, y, z]);
                *w = want_of(view, half, n, voxel, &scales, clip, lo, hi, occupied, full);
            }
        });
    out
}

#[allow(clippy::too_many_arguments)]
fn want_of(
    view: &View,
    half: [f64; 3],
    n: [f64; 3],
    voxel: f64,
    scales: &[f32],
    clip: [[f64; 3]; 2],
    lo: [u32; 3],
    hi: [u32; 3],
    occupied: &(dyn Fn([u32; 3], [u32; 3]) -> bool + Sync),
    full: bool,
) -> Option<Want> {
    // The texture coordinates whose samples the brick answers: it owns the
    // continuous texel coordinates [lo, hi), which are t·n − ½, and the
    // bricks at the volume's faces also answer the clamped half texel.
    let t_lo = [0, 1, 2].map(|a| {
        if lo[a] == 0 {
            0.0
        } else {
            (lo[a] as f64 + 0.5) / n[a]
        }
    });
    let t_hi = [0, 1, 2].map(|a| {
        if hi[a] as f64 >= n[a] {
            1.0
        } else {
            (hi[a] as f64 + 0.5) / n[a]
        }
    });
    if (0..3).any(|a| t_hi[a] < clip[0][a] || t_lo[a] > clip[1][a]) {
        return None;
    }
    if !occupied(lo, hi) {
        return None;
    }
    let box_at = |a: usize, t: f64| (t - 0.5) * 2.0 * half[a];
    let mut clip_pts = [glam::DVec4::ZERO; 8];
    let mut depth_min = f64::INFINITY;
    for (c, cp) in clip_pts.iter_mut().enumerate() {
        let pick = |a: usize| box_at(a, if c & (1 << a) == 0 { t_lo[a] } else { t_hi[a] });
        let p = glam::DVec3::new(pick(0), pick(1), pick(2));
        *cp = view.clip_from_world * p.extend(1.0);
        depth_min = depth_min.min((p - view.eye).dot(view.forward));
    }
    let outside = |t: &dyn Fn(&glam::DVec4) -> bool| clip_pts.iter().all(t);
    if outside(&|c| c.x > c.w)
        || outside(&|c| c.x < -c.w)
        || outside(&|c| c.y > c.w)
        || outside(&|c| c.y < -c.w)
        || outside(&|c| c.w <= 0.0)
    {
        return None;
    }
    let pixel = if view.ortho {
        view.pixel_footprint
    } else {
        view.pixel_footprint * depth_min.max(view.near).max(1e-9)
    };
    let pixels = (voxel / pixel.max(1e-12)) as f32;
    // The coarsest level whose texels span at most a pixel (2^l level-0
    // texels for a halving chain: floor(log2(1 / pixels))).
    let level = if full || pixels >= 1.0 {
        0
    } else {
        let span = 1.0 / pixels;
        scales.iter().rposition(|&s| s <= span).unwrap_or(0) as u8
    };
    Some(Want { level, pixels })
}

/// Where a streamed volume stands after a frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StreamStatus {
    /// Bricks resident / slots.
    pub resident: usize,
    /// Pool slots.
    pub capacity: usize,
    /// Bricks the view wants that are not loaded yet.
    pub pending: usize,
    /// Bricks uploaded for this frame.
    pub uploaded: usize,
    /// Level-0 bricks shown coarser than wanted because the pool is full.
    pub coarser_than_wanted: usize,
    /// Pool bytes on the GPU.
    pub pool_bytes: u64,
    /// What the brick source has fetched.
    pub source: SourceProgress,
    /// Every brick of the pinned level is resident: the whole volume is
    /// drawn, coarsely at worst (a store's first image).
    pub coarse_ready: bool,
    /// Bricks resident and in all of the first 8 levels (level 0 first);
    /// levels past `levels` are (0, 0).
    pub per_level: [(u32, u32); 8],
    /// Levels the pool streams.
    pub levels: u8,
}

impl StreamStatus {
    /// Everything the view wants is drawn.
    pub fn complete(&self) -> bool {
        self.pending == 0
    }

    /// One line for logs and the status bar.
    pub fn describe(&self) -> String {
        let mut s = format!(
            "streaming: {} of {} bricks resident ({})",
            self.resident,
            self.capacity,
            human(self.pool_bytes)
        );
        if self.pending > 0 {
            s += &format!(", {} loading", self.pending);
        }
        if self.source.bytes > 0 {
            s += &format!(", {} fetched", human(self.source.bytes));
        }
        if self.levels > 1 {
            let per: Vec<String> = (0..(self.levels as usize).min(8))
                .map(|l| format!("{l}: {}/{}", self.per_level[l].0, self.per_level[l].1))
                .collect();
            s += &format!("; by level {}", per.join(", "));
        }
        if self.source.failed > 0 {
            s += &format!(", {} could not be read", self.source.failed);
        }
        if self.coarser_than_wanted > 0 {
            s += &format!(
                ", {} shown coarser than wanted (budget full)",
                self.coarser_than_wanted
            );
        }
        s
    }
}

/// A streamed volume on the GPU: the pool, the page table and the source
/// its bricks come from ([`super::brick_source`]).
#[derive(Debug)]
pub struct PagedVolume {
    /// The layout.
    pub layout: PageLayout,
    source: Arc<dyn BrickSource>,
    /// Bricks that arrived from an asynchronous source and wait for a
    /// frame to load them (at most what the view still misses).
    staged: Mutex<HashMap<usize, Vec<u8>>>,
    /// Why the last brick that could not be read failed (the count is in
    /// the source's progress).
    failure: Mutex<Option<String>>,
    texel_bytes: usize,
    pool: wgpu::Texture,
    /// A view of the pool.
    pub pool_view: wgpu::TextureView,
    /// The page table (storage buffer of u32).
    pub table: wgpu::Buffer,
    /// [`PageLayout::uniform`] as a uniform buffer.
    pub params: wgpu::Buffer,
    state: Mutex<Residency>,
    max_loads: std::sync::atomic::AtomicUsize,
    full: std::sync::atomic::AtomicBool,
    last: Mutex<StreamStatus>,
}

impl PagedVolume {
    /// Create the pool for `layout` of `format` and keep `levels` (level
    /// 0 first, x fastest) to stream from; with `level0`, level 0 comes
    /// from that volume's samples through its encoder.
    pub fn new(
        ctx: &GpuContext,
        layout: PageLayout,
        levels: Arc<Vec<Vec<u8>>>,
        level0: Option<(Arc<Volume>, TexelEncoder)>,
        format: wgpu::TextureFormat,
        texel_bytes: usize,
    ) -> Result<Self, RenderError> {
        if levels.len() < layout.level_count() {
            return Err(RenderError::Invalid(format!(
                "streaming needs {} levels, {} were built",
                layout.level_count(),
                levels.len()
            )));
        }
        if let Some((v, te)) = &level0 {
            let n = layout.tree.levels[0]
                .dims
                .iter()
                .map(|&x| x as usize)
                .product::<usize>();
            if v.levels.first().map(|s| s.len()) != Some(n * te.src_ch) {
                return Err(RenderError::Invalid(
                    "the shared volume's level 0 is not the size the pool was planned for".into(),
                ));
            }
        }
        let source = Arc::new(MemoryBricks::new(levels, level0, texel_bytes));
        Self::with_source(ctx, layout, source, format, texel_bytes)
    }

    /// Create the pool for `layout` of `format`, its bricks asked of
    /// `source`.
    pub fn with_source(
        ctx: &GpuContext,
        layout: PageLayout,
        source: Arc<dyn BrickSource>,
        format: wgpu::TextureFormat,
        texel_bytes: usize,
    ) -> Result<Self, RenderError> {
        let p = layout.pool_texels();
        let pool = ctx.scoped("creating the brick pool", || {
            ctx.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("brick pool"),
                size: wgpu::Extent3d {
                    width: p[0],
                    height: p[1],
                    depth_or_array_layers: p[2],
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D3,
                format,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            })
        })?;
        let pool_view = pool.create_view(&Default::default());
        let count = layout.tree.count();
        // Every entry starts as "nothing resident": the shader then reads
        // the single texture's copy until the pinned level arrives.
        let table = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("page table"),
                contents: bytemuck::cast_slice(&vec![super::residency::NONE; count.max(1)]),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            });
        let params = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("paging"),
                contents: bytemuck::cast_slice(&layout.uniform()),
                usage: wgpu::BufferUsages::UNIFORM,
            });
        let state = Mutex::new(Residency::new(layout.tree.clone(), layout.capacity()));
        Ok(Self {
            layout,
            source,
            staged: Mutex::new(HashMap::new()),
            failure: Mutex::new(None),
            texel_bytes,
            pool,
            pool_view,
            table,
            params,
            state,
            max_loads: std::sync::atomic::AtomicUsize::new(usize::MAX),
            full: std::sync::atomic::AtomicBool::new(true),
            last: Mutex::new(StreamStatus::default()),
        })
    }

    /// Bricks uploaded per frame at most (the pinned level always comes
    /// whole): the viewer keeps frames short with a small number and
    /// refines over the next frames; a headless still uploads all at once.
    pub fn set_max_loads(&self, n: usize) {
        self.max_loads
            .store(n.max(1), std::sync::atomic::Ordering::Relaxed);
    }

    /// See [`Self::set_max_loads`].
    pub fn max_loads(&self) -> usize {
        self.max_loads.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Whether every visible brick is wanted at level 0 (a still; the
    /// default) or at the level of about a pixel (the viewer).
    pub fn set_full_resolution(&self, full: bool) {
        self.full.store(full, std::sync::atomic::Ordering::Relaxed);
    }

    /// See [`Self::set_full_resolution`].
    pub fn full_resolution(&self) -> bool {
        self.full.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Bytes of the pool texture.
    pub fn pool_bytes(&self) -> u64 {
        self.layout.pool_bytes(self.texel_bytes)
    }

    /// The status after the last frame.
    pub fn status(&self) -> StreamStatus {
        *self.last.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The last brick that could not be read, if any.
    pub fn failure(&self) -> Option<String> {
        self.failure
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .clone()
    }

    /// Wait up to `timeout` for a brick of an asynchronous source to
    /// arrive (a headless still waiting for full resolution); false when
    /// none came or none is on its way.
    pub fn wait_for_bricks(&self, timeout: std::time::Duration) -> bool {
        self.source.wait(timeout)
    }

    /// Wait up to `timeout` until every brick asked of the source has
    /// arrived (true), so that one frame loads them all.
    pub fn wait_for_all_bricks(&self, timeout: std::time::Duration) -> bool {
        self.source.wait_idle(timeout)
    }

    /// Decide and upload the bricks for a frame that `wants` these: the
    /// ones at hand now; the others are asked of the source, and a later
    /// frame loads them when they have arrived.
    pub fn update(
        &self,
        ctx: &GpuContext,
        wants: &[Option<Want>],
    ) -> Result<StreamStatus, RenderError> {
        let max = self.max_loads.load(std::sync::atomic::Ordering::Relaxed);
        let mut st = self.state.lock().unwrap_or_else(|p| p.into_inner());
        let mut staged = self.staged.lock().unwrap_or_else(|p| p.into_inner());
        let now = self.source.immediate();
        // Bricks from a store arrive at the network's pace, not the
        // frame's: a frame loads all that came, up to a bound, so that a
        // slow frame (a large view on a software GPU) does not hold them
        // back. In the viewer, 128 a frame made a 512³ store take 37
        // frames, 30 s, on lavapipe.
        let max = if now {
            max
        } else {
            max.max(ASYNC_LOADS_PER_FRAME)
        };
        self.stage_arrived(&mut staged);
        let plan: Plan = if now {
            st.update(wants, max)
        } else {
            st.update_ready(wants, max, &|n| staged.contains_key(&n))
        };
        if !plan.loads.is_empty() {
            ctx.scoped("streaming bricks", || {
                self.load(ctx, &st, &mut staged, &plan.loads)
            })?;
        }
        if !now {
            // Keep only what the view still misses; ask for the rest.
            let missing: std::collections::HashSet<usize> = plan.missing.iter().copied().collect();
            staged.retain(|n, _| missing.contains(n));
            let ask: Vec<usize> = plan
                .missing
                .iter()
                .copied()
                .filter(|n| !staged.contains_key(n))
                .collect();
            self.source.want(&st.tree, &ask);
        }
        let per_level = st.resident_per_level();
        let s = StreamStatus {
            resident: st.resident(),
            capacity: st.capacity,
            pending: plan.pending,
            uploaded: plan.loads.len(),
            coarser_than_wanted: plan.coarser_than_wanted,
            pool_bytes: self.pool_bytes(),
            source: self.source.progress(),
            per_level: {
                let mut out = [(0, 0); 8];
                for (o, &(held, n)) in out.iter_mut().zip(&per_level) {
                    *o = (held as u32, n as u32);
                }
                out
            },
            levels: st.tree.levels.len().min(255) as u8,
            // The pinned level is the last: all of its bricks are in.
            coarse_ready: per_level.last().is_some_and(|&(held, n)| held == n),
        };
        *self.last.lock().unwrap_or_else(|p| p.into_inner()) = s;
        Ok(s)
    }

    /// Moves the bricks the source has delivered into `staged`; a failed
    /// one is logged and kept as the failure.
    fn stage_arrived(&self, staged: &mut HashMap<usize, Vec<u8>>) {
        for (node, got) in self.source.take() {
            match got {
                Ok(t) => {
                    staged.insert(node, t);
                }
                Err(e) => {
                    log::warn!("{e}");
                    *self.failure.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
                }
            }
        }
    }

    /// Writes each (node, slot) of `loads` from `staged`, or read from the
    /// source now, and then the page table of `st`.
    fn load(
        &self,
        ctx: &GpuContext,
        st: &Residency,
        staged: &mut HashMap<usize, Vec<u8>>,
        loads: &[(usize, u32)],
    ) {
        let mut texels = Vec::new();
        let per = slot_bytes(self.layout.tree.brick, self.texel_bytes);
        for (k, &(node, slot)) in loads.iter().enumerate() {
            let t = match staged.remove(&node) {
                Some(t) => t,
                None => {
                    self.source.read_now(&st.tree, node, &mut texels);
                    std::mem::take(&mut texels)
                }
            };
            self.write_slot(ctx, slot, &t);
            texels = t;
            // Free the staging copies every 128 MiB of bricks.
            if (k as u64 + 1).is_multiple_of((128u64 << 20).div_ceil(per)) {
                ctx.flush_uploads();
            }
        }
        let table = gpu_page_table(&st.page_table(), self.layout.slots);
        ctx.queue
            .write_buffer(&self.table, 0, bytemuck::cast_slice(&table));
    }

    /// Copy a brick's texels (with its apron) into `slot`.
    fn write_slot(&self, ctx: &GpuContext, slot: u32, texels: &[u8]) {
        let b = self.layout.tree.brick;
        let e = b + 1;
        let tb = self.texel_bytes as u32;
        if texels.len() != (e * e * e * tb) as usize {
            log::warn!("a brick of {} bytes, not {}", texels.len(), e * e * e * tb);
            return;
        }
        let sg = self.layout.slots;
        let s = [slot % sg[0], (slot / sg[0]) % sg[1], slot / (sg[0] * sg[1])];
        ctx.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &self.pool,
                mip_level: 0,
                origin: wgpu::Origin3d {
                    x: s[0] * e,
                    y: s[1] * e,
                    z: s[2] * e,
                },
                aspect: wgpu::TextureAspect::All,
            },
            texels,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(e * tb),
                rows_per_image: Some(e),
            },
            wgpu::Extent3d {
                width: e,
                height: e,
                depth_or_array_layers: e,
            },
        );
    }

    /// The group-2 bind group for `layout` (see [`paged_layout_entries`]).
    pub fn bind(&self, dev: &wgpu::Device, layout: &wgpu::BindGroupLayout) -> wgpu::BindGroup {
        dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("brick pool"),
            layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.params.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&self.pool_view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: self.table.as_entire_binding(),
                },
            ],
        })
    }
}

/// Group 2 of the paged pipelines: the paging block, the pool, the table.
pub fn paged_layout_entries() -> Vec<wgpu::BindGroupLayoutEntry> {
    use super::chunks::{compute_texture_3d_entry, compute_uniform_entry};
    vec![
        compute_uniform_entry(0),
        compute_texture_3d_entry(1),
        wgpu::BindGroupLayoutEntry {
            binding: 2,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        },
    ]
}

#[cfg(test)]
#[path = "paging_tests.rs"]
mod tests;
