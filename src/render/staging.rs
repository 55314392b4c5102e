//! Texture uploads in slabs of a few MiB, with the staging memory bounded.
//!
//! `Queue::write_texture` copies its bytes into a staging buffer that lives
//! until the submission after it completes, so a volume written in one go,
//! or in many writes without a submission between them, is held a second
//! time while it uploads. On a CPU device (lavapipe) the staging buffers
//! and the texture are both process memory: a 256 MiB level written in
//! 32 MiB pieces flushed every 128 MiB cost 128 MiB more at its peak, and
//! the allocator kept the block they came from afterwards. Writing in slabs
//! of [`SLAB_BYTES`] and waiting for them every [`FLUSH_BYTES`] bounds that
//! to a few MiB whatever the volume's size.
//!
//! [`slabs`] is the plan (pure, so it is tested without a device);
//! [`write_box`] follows it and [`StagingBudget`] decides when to flush.

use super::GpuContext;

/// Texel bytes of one write at most (a single block row may be more).
pub const SLAB_BYTES: usize = 4 << 20;

/// Staging bytes queued before the uploads are submitted and waited for.
pub const FLUSH_BYTES: usize = 16 << 20;

/// One write of a box: `depth` whole slices from slice `z` on, or, where
/// one slice is past the slab size, `rows` block rows of slice `z` from
/// block row `row` on (`depth` is then 1). Coordinates are in blocks,
/// relative to the box.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Slab {
    /// First slice.
    pub z: u32,
    /// Slices.
    pub depth: u32,
    /// First block row within the slice.
    pub row: u32,
    /// Block rows per slice.
    pub rows: u32,
}

/// The slabs that cover a box of `depth` slices of `rows` block rows of
/// `row_bytes` each, in source order, each at most `budget` bytes where
/// one block row allows: whole slices together while a slice fits, else
/// runs of rows within a slice.
pub fn slabs(row_bytes: usize, rows: u32, depth: u32, budget: usize) -> Vec<Slab> {
    if row_bytes == 0 || rows == 0 || depth == 0 {
        return Vec::new();
    }
    let slice = row_bytes.saturating_mul(rows as usize);
    let mut out = Vec::new();
    if slice <= budget {
        let per = (budget / slice).clamp(1, depth as usize) as u32;
        let mut z = 0;
        while z < depth {
            let n = per.min(depth - z);
            out.push(Slab {
                z,
                depth: n,
                row: 0,
                rows,
            });
            z += n;
        }
        return out;
    }
    let per = (budget / row_bytes).clamp(1, rows as usize) as u32;
    for z in 0..depth {
        let mut row = 0;
        while row < rows {
            let n = per.min(rows - row);
            out.push(Slab {
                z,
                depth: 1,
                row,
                rows: n,
            });
            row += n;
        }
    }
    out
}

/// Counts the bytes written since the last flush and submits and waits
/// for them once they pass the limit, so that their staging buffers are
/// freed (see [`GpuContext::flush_uploads`]).
pub struct StagingBudget<'a> {
    ctx: &'a GpuContext,
    queued: usize,
    limit: usize,
}

impl<'a> StagingBudget<'a> {
    /// A budget of [`FLUSH_BYTES`].
    pub fn new(ctx: &'a GpuContext) -> Self {
        Self::with_limit(ctx, FLUSH_BYTES)
    }

    /// A budget of `limit` bytes (tests use small ones to force flushes).
    pub fn with_limit(ctx: &'a GpuContext, limit: usize) -> Self {
        Self {
            ctx,
            queued: 0,
            limit: limit.max(1),
        }
    }

    /// `bytes` were just queued for upload: flush once past the limit.
    pub fn queued(&mut self, bytes: usize) {
        self.queued += bytes;
        if self.queued >= self.limit {
            self.flush();
        }
    }

    /// Flush what is still queued, so that no staging copy outlives the
    /// upload (the next submission may be a frame away).
    pub fn finish(mut self) {
        if self.queued > 0 {
            self.flush();
        }
    }

    fn flush(&mut self) {
        self.ctx.flush_uploads();
        self.queued = 0;
    }
}

/// Where a box's bytes come from: `bytes` starts at its first block, rows
/// are `row_stride` bytes apart and slices `rows_per_image` rows apart (the
/// source level's width and height in blocks, which may be larger than the
/// box's).
#[derive(Debug, Clone, Copy)]
pub struct BoxSource<'a> {
    /// The bytes, from the box's first block to at least its last.
    pub bytes: &'a [u8],
    /// Bytes from one block row of the source to the next.
    pub row_stride: usize,
    /// Block rows from one slice of the source to the next.
    pub rows_per_image: u32,
}

/// Where a box goes: mip level `mip` of `texture` at `origin` (texels),
/// `blocks` wide, high and deep, in blocks of `block_dims` texels of
/// `block_bytes` each (1×1 texels for uncompressed formats).
#[derive(Debug, Clone, Copy)]
pub struct BoxTarget<'a> {
    /// The texture.
    pub texture: &'a wgpu::Texture,
    /// Its mip level.
    pub mip: u32,
    /// The box's corner in the level, in texels.
    pub origin: [u32; 3],
    /// The box's size in blocks.
    pub blocks: [u32; 3],
    /// Texels per block, across and down.
    pub block_dims: (u32, u32),
    /// Bytes per block.
    pub block_bytes: usize,
}

/// Write a box of texels from `src` into `dst` in slabs of at most
/// `slab_bytes`, counting each in `budget`. A slab past the end of the
/// source is skipped, leaving its texels zero, where one write of the
/// whole short box would have been refused.
pub fn write_box(
    ctx: &GpuContext,
    budget: &mut StagingBudget,
    src: BoxSource,
    dst: BoxTarget,
    slab_bytes: usize,
) {
    let [w, h, d] = dst.blocks;
    let (bw, bh) = dst.block_dims;
    let row_bytes = w as usize * dst.block_bytes;
    let slice_stride = src.row_stride * src.rows_per_image as usize;
    for s in slabs(row_bytes, h, d, slab_bytes) {
        let start = s.z as usize * slice_stride + s.row as usize * src.row_stride;
        let len = (s.depth as usize - 1) * slice_stride
            + (s.rows as usize - 1) * src.row_stride
            + row_bytes;
        let Some(bytes) = src.bytes.get(start..start + len) else {
            continue;
        };
        ctx.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: dst.texture,
                mip_level: dst.mip,
                origin: wgpu::Origin3d {
                    x: dst.origin[0],
                    y: dst.origin[1] + s.row * bh,
                    z: dst.origin[2] + s.z,
                },
                aspect: wgpu::TextureAspect::All,
            },
            bytes,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(src.row_stride as u32),
                rows_per_image: Some(src.rows_per_image),
            },
            wgpu::Extent3d {
                width: w * bw,
                height: s.rows * bh,
                depth_or_array_layers: s.depth,
            },
        );
        budget.queued(row_bytes * s.rows as usize * s.depth as usize);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every block row of every slice, once and in source order, and no
    /// slab past the budget where a row fits in it.
    fn covers(row_bytes: usize, rows: u32, depth: u32, budget: usize) {
        let plan = slabs(row_bytes, rows, depth, budget);
        let mut seen = Vec::new();
        for s in &plan {
            assert!(s.depth == 1 || (s.row == 0 && s.rows == rows), "{s:?}");
            let bytes = row_bytes * s.rows as usize * s.depth as usize;
            assert!(bytes <= budget.max(row_bytes), "{s:?} is {bytes} bytes");
            for z in s.z..s.z + s.depth {
                for r in s.row..s.row + s.rows {
                    seen.push((z, r));
                }
            }
        }
        let want: Vec<_> = (0..depth)
            .flat_map(|z| (0..rows).map(move |r| (z, r)))
            .collect();
        assert_eq!(seen, want, "{row_bytes} x {rows} x {depth} in {budget}");
    }

    #[test]
    fn slabs_cover_the_box_within_the_budget() {
        // Whole slices, a remainder slab, rows within a slice, a row past
        // the budget, and a budget that one slice fills exactly.
        for (row_bytes, rows, depth, budget) in [
            (1024, 512, 512, SLAB_BYTES),
            (1024, 512, 7, 3 * 1024 * 512),
            (4096, 100, 3, 4096 * 30),
            (4096, 10, 2, 1000),
            (16, 4, 4, 64),
            (10, 1, 1, 10),
        ] {
            covers(row_bytes, rows, depth, budget);
        }
    }

    #[test]
    fn a_256_mib_level_is_64_slabs_of_4_mib() {
        // 512³ u16: eight slices of 512 KiB per slab.
        let plan = slabs(1024, 512, 512, SLAB_BYTES);
        assert_eq!(plan.len(), 64);
        assert!(plan.iter().all(|s| s.depth == 8 && s.rows == 512));
        // A 2048² slice of RGBA32F (64 MiB) is split into rows.
        let plan = slabs(2048 * 16, 2048, 1, SLAB_BYTES);
        assert_eq!(plan.len(), 16);
        assert!(plan.iter().all(|s| s.rows == 128 && s.depth == 1));
    }

    #[test]
    fn an_empty_box_has_no_slabs() {
        assert!(slabs(0, 4, 4, 64).is_empty());
        assert!(slabs(16, 0, 4, 64).is_empty());
        assert!(slabs(16, 4, 0, 64).is_empty());
    }
}
