//! Volumes past the GPU's 3D texture limit, at full resolution: each mip
//! level is cut into a grid of chunks that each fit the limit, every chunk
//! its own 3D texture, and the compute path's `sample_coord` picks the
//! chunk that owns a sample and reads it there (the rest of the march, every
//! mode and classification, is unchanged).
//!
//! Ownership: along an axis a chunk owns the continuous texel coordinates
//! [c·O, (c + 1)·O) of its level (O = limit − 1), and its texture holds the
//! texels c·O … (c + 1)·O, one more than it owns: a trilinear sample at x
//! reads texels ⌊x⌋ and ⌊x⌋ + 1, and a nearest one ⌊x + ½⌋, so that one-texel
//! apron on the high side makes every sample inside the chunk read exactly
//! the texels the whole texture would, and brick faces are seamless. The
//! volume's edges clamp as a clamp-to-edge sampler does (the continuous
//! coordinate is clamped to [0, n − 1] first); repeat and mirror addressing
//! are not wrapped across the volume's edge when it is chunked.
//!
//! Several textures, not one atlas with a page table: an atlas is itself a
//! 3D texture under the same limit, so it cannot hold a volume larger than
//! the limit at all, while textures of the limit's size each can. The cost
//! is one binding per chunk (the device's sampled-texture limit bounds the
//! count; past it the volume is downsampled as before) and a switch over
//! them in the shader, which only the chunked pipelines carry.
//!
//! Mip levels (quadrilinear filtering) are cut separately, since a chunk's
//! own mip chain would not line up with the whole level's texels; the
//! shader blends two levels itself.

use super::staging::{write_box, BoxSource, BoxTarget, StagingBudget, SLAB_BYTES};
use super::{GpuContext, RenderError};
use crate::volume::Dims;
use wgpu::util::DeviceExt;

/// One level's chunk grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevelChunks {
    /// The level's size in texels.
    pub dims: Dims,
    /// Chunks along x, y, z.
    pub grid: [u32; 3],
    /// Texels each chunk owns per axis (the last may own fewer).
    pub owned: u32,
    /// Index of the level's first chunk among all chunks.
    pub first: u32,
}

/// The chunk grids of every level.
#[derive(Debug, Clone, PartialEq)]
pub struct ChunkLayout {
    /// Level 0 first.
    pub levels: Vec<LevelChunks>,
}

impl ChunkLayout {
    /// Cut `levels` levels of a `dims` volume into chunks no larger than
    /// `max_3d` a side (None when the limit is under 2).
    pub fn plan(dims: Dims, levels: u32, max_3d: u32) -> Option<Self> {
        if max_3d < 2 {
            return None;
        }
        let owned = max_3d - 1;
        let mut first = 0u32;
        let levels = (0..levels.max(1))
            .map(|l| {
                let d = dims.mip(l);
                let grid = [d.w, d.h, d.d].map(|n| if n <= max_3d { 1 } else { n.div_ceil(owned) });
                let c = LevelChunks {
                    dims: d,
                    grid,
                    owned: if grid == [1, 1, 1] { max_3d } else { owned },
                    first,
                };
                first += grid[0] * grid[1] * grid[2];
                c
            })
            .collect();
        Some(Self { levels })
    }

    /// Chunks over all levels.
    pub fn count(&self) -> usize {
        self.levels
            .iter()
            .map(|l| (l.grid[0] * l.grid[1] * l.grid[2]) as usize)
            .sum()
    }

    /// The table the shader reads: per level, (grid, first chunk) and
    /// (level size, owned texels).
    pub fn table(&self) -> Vec<[u32; 4]> {
        self.levels
            .iter()
            .flat_map(|l| {
                [
                    [l.grid[0], l.grid[1], l.grid[2], l.first],
                    [l.dims.w, l.dims.h, l.dims.d, l.owned],
                ]
            })
            .collect()
    }

    /// [`Self::table`] as the shader's uniform block: the level count,
    /// then 32 entries (16 levels, more than a 16384³ volume has).
    pub fn uniform_table(&self) -> Vec<[u32; 4]> {
        let mut t = vec![[self.levels.len().min(16) as u32, 0, 0, 0]];
        let mut e = self.table();
        e.resize(32, [0; 4]);
        t.extend(e);
        t
    }

    /// Every chunk in index order: (level, first texel, size in texels).
    pub fn chunks(&self) -> Vec<(usize, [u32; 3], [u32; 3])> {
        let mut out = Vec::with_capacity(self.count());
        for (li, l) in self.levels.iter().enumerate() {
            let n = [l.dims.w, l.dims.h, l.dims.d];
            for cz in 0..l.grid[2] {
                for cy in 0..l.grid[1] {
                    for cx in 0..l.grid[0] {
                        let c = [cx, cy, cz];
                        let start = [0, 1, 2].map(|a| c[a] * l.owned);
                        let size = [0, 1, 2].map(|a| (l.owned + 1).min(n[a] - start[a]));
                        out.push((li, start, size));
                    }
                }
            }
        }
        out
    }

    /// Largest chunk edge.
    pub fn edge(&self) -> u32 {
        self.levels
            .iter()
            .map(|l| {
                let n = [l.dims.w, l.dims.h, l.dims.d];
                (0..3).map(|a| (l.owned + 1).min(n[a])).max().unwrap_or(1)
            })
            .max()
            .unwrap_or(1)
    }
}

/// The chunks on the GPU.
#[derive(Debug)]
pub struct ChunkTextures {
    /// Their layout.
    pub layout: ChunkLayout,
    /// One view per chunk, in index order.
    pub views: Vec<wgpu::TextureView>,
    /// [`ChunkLayout::uniform_table`] as a uniform buffer (the constant
    /// cache: every sample reads it).
    pub table: wgpu::Buffer,
    /// Bytes on the GPU.
    pub bytes: u64,
}

impl ChunkTextures {
    /// Create the chunk textures of `format` (`texel_bytes` per texel) and
    /// copy each out of its level's texels (`levels[l]`, x fastest).
    pub fn upload(
        ctx: &GpuContext,
        layout: ChunkLayout,
        levels: &[Vec<u8>],
        level0: Option<&[u8]>,
        format: wgpu::TextureFormat,
        texel_bytes: usize,
    ) -> Result<Self, RenderError> {
        let chunks = layout.chunks();
        let mut bytes = 0u64;
        let views = ctx.scoped("uploading the volume's chunks", || {
            let mut budget = StagingBudget::new(ctx);
            let mut views = Vec::with_capacity(chunks.len());
            for (li, start, size) in &chunks {
                let l = &layout.levels[*li];
                // Level 0 from the volume's own bytes when it was left there.
                let data = match (*li, level0) {
                    (0, Some(b)) => b,
                    _ => levels[*li].as_slice(),
                };
                let tex = ctx.device.create_texture(&wgpu::TextureDescriptor {
                    label: Some("volume chunk"),
                    size: wgpu::Extent3d {
                        width: size[0],
                        height: size[1],
                        depth_or_array_layers: size[2],
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D3,
                    format,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                    view_formats: &[],
                });
                let row = l.dims.w as usize * texel_bytes;
                let slice = row * l.dims.h as usize;
                let first = start[2] as usize * slice
                    + start[1] as usize * row
                    + start[0] as usize * texel_bytes;
                // The chunk's box of its level, written in slabs whose
                // staging copies are freed as the budget fills (a chunk
                // can be as large as the 3D limit allows).
                let src = BoxSource {
                    bytes: data.get(first..).unwrap_or(&[]),
                    row_stride: row,
                    rows_per_image: l.dims.h,
                };
                let dst = BoxTarget {
                    texture: &tex,
                    mip: 0,
                    origin: [0; 3],
                    blocks: *size,
                    block_dims: (1, 1),
                    block_bytes: texel_bytes,
                };
                write_box(ctx, &mut budget, src, dst, SLAB_BYTES);
                bytes += size.iter().map(|&s| s as u64).product::<u64>() * texel_bytes as u64;
                views.push(tex.create_view(&Default::default()));
            }
            budget.finish();
            views
        })?;
        let table = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("volume chunk table"),
                contents: bytemuck::cast_slice(&layout.uniform_table()),
                usage: wgpu::BufferUsages::UNIFORM,
            });
        Ok(Self {
            layout,
            views,
            table,
            bytes,
        })
    }
}

/// A uniform buffer at `binding` of a compute-only group.
pub fn compute_uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A filterable float 3D texture at `binding` of a compute-only group.
pub fn compute_texture_3d_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: true },
            view_dimension: wgpu::TextureViewDimension::D3,
            multisampled: false,
        },
        count: None,
    }
}

/// The compute module and layouts for one target format and chunk count.
#[derive(Debug)]
pub struct ChunkKit {
    /// Group 2: the table and the chunk textures.
    pub chunk_layout: wgpu::BindGroupLayout,
    /// The chunked compute module.
    pub module: wgpu::ShaderModule,
    /// Groups 0 (frame), 1 (output) and 2.
    pub layout: wgpu::PipelineLayout,
}

impl ChunkKit {
    /// The kit of target format `f` reading `source`: chunk textures, or
    /// the brick pool ([`super::paging`]: the paging block, the pool and
    /// the page table).
    pub fn new(
        dev: &wgpu::Device,
        frame: &wgpu::BindGroupLayout,
        output: &wgpu::BindGroupLayout,
        f: super::TargetFormat,
        source: super::wgsl::VolumeSource,
    ) -> Self {
        use super::wgsl::VolumeSource as S;
        let (entries, labels) = match source {
            S::Chunks(n) => {
                let mut e = vec![compute_uniform_entry(0)];
                e.extend((0..n).map(|i| compute_texture_3d_entry(i as u32 + 1)));
                (
                    e,
                    [
                        "volume chunks",
                        "slice_compute.wgsl (chunked)",
                        "compute (chunked)",
                    ],
                )
            }
            S::Paged | S::Texture => (
                super::paging::paged_layout_entries(),
                [
                    "brick pool",
                    "slice_compute.wgsl (paged)",
                    "compute (paged)",
                ],
            ),
        };
        Self::assemble(
            dev,
            [frame, output],
            &entries,
            labels,
            super::wgsl::compute(f, source),
        )
    }

    /// Group 2 from `entries`, the module of `source` and the layout of
    /// groups 0, 1 and 2; `labels`: group 2, module, layout.
    fn assemble(
        dev: &wgpu::Device,
        [frame, output]: [&wgpu::BindGroupLayout; 2],
        entries: &[wgpu::BindGroupLayoutEntry],
        labels: [&str; 3],
        source: String,
    ) -> Self {
        let chunk_layout = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(labels[0]),
            entries,
        });
        let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(labels[1]),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let layout = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(labels[2]),
            bind_group_layouts: &[Some(frame), Some(output), Some(&chunk_layout)],
            immediate_size: 0,
        });
        Self {
            chunk_layout,
            module,
            layout,
        }
    }

    /// The group-2 bind group of `c`.
    pub fn bind(&self, dev: &wgpu::Device, c: &ChunkTextures) -> wgpu::BindGroup {
        let mut entries = vec![wgpu::BindGroupEntry {
            binding: 0,
            resource: c.table.as_entire_binding(),
        }];
        entries.extend(
            c.views
                .iter()
                .enumerate()
                .map(|(i, v)| wgpu::BindGroupEntry {
                    binding: i as u32 + 1,
                    resource: wgpu::BindingResource::TextureView(v),
                }),
        );
        dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("volume chunks"),
            layout: &self.chunk_layout,
            entries: &entries,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every texel of every level belongs to exactly one chunk's owned
    /// range, each chunk fits the limit, and its texture holds the apron
    /// texel past what it owns (except at the volume's far edge).
    #[test]
    fn chunks_partition_every_level_and_fit_the_limit() {
        let dims = Dims::new(300, 80, 70);
        let l = ChunkLayout::plan(dims, dims.full_mip_count(), 64).unwrap();
        assert_eq!(l.levels[0].grid, [5, 2, 2]);
        assert!(l.edge() <= 64);
        for (li, lv) in l.levels.iter().enumerate() {
            let n = [lv.dims.w, lv.dims.h, lv.dims.d];
            let chunks: Vec<_> = l.chunks().into_iter().filter(|c| c.0 == li).collect();
            assert_eq!(chunks.len() as u32, lv.grid.iter().product::<u32>());
            for a in 0..3 {
                let mut covered = vec![0u32; n[a] as usize];
                for (_, start, size) in &chunks {
                    assert!(size[a] <= 64);
                    let own_end = (start[a] + lv.owned).min(n[a]);
                    // Held: the owned texels and one more where there is one.
                    assert_eq!(start[a] + size[a], (own_end + 1).min(n[a]));
                    for x in start[a]..own_end {
                        covered[x as usize] += 1;
                    }
                }
                let per = chunks.len() as u32 / lv.grid[a];
                assert!(covered.iter().all(|&c| c == per), "level {li} axis {a}");
            }
        }
        assert!(ChunkLayout::plan(dims, 1, 1).is_none());
        // A volume within the limit is one chunk per level.
        let small = ChunkLayout::plan(Dims::new(40, 30, 20), 1, 64).unwrap();
        assert_eq!(small.count(), 1);
    }
}
