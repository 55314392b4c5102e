//! A prepared volume's levels: for an open device (whole, chunked or
//! streamed), read back as the shader sees them, as brick ranges, and
//! uploaded.

use super::*;
use crate::render::bricks::BrickGrid;
use crate::render::staging::{write_box, BoxSource, BoxTarget, StagingBudget, SLAB_BYTES};
use crate::render::{GpuContext, RenderError};
use crate::volume::{Dims, Volume};

impl PreparedVolume {
    /// Prepare for an open device.
    pub fn for_context(
        v: &Volume,
        ctx: &GpuContext,
        opts: UploadOptions,
    ) -> Result<Self, RenderError> {
        Self::for_device(v, ctx, opts, (false, false))
    }

    /// [`Self::for_context`] for an upload right away from `v`
    /// ([`Self::upload_from`]): level 0 stays in `v` when its bytes are the
    /// texture's.
    pub fn for_context_borrowing(
        v: &Volume,
        ctx: &GpuContext,
        opts: UploadOptions,
    ) -> Result<Self, RenderError> {
        Self::for_device(v, ctx, opts, (true, false))
    }

    /// [`Self::for_context_borrowing`] for a volume the texture keeps
    /// ([`VolumeTexture::new_shared`]): a streamed pool then encodes its
    /// level-0 bricks from the volume when it loads them, with no encoded
    /// copy of level 0 (as large as the volume) beside the samples.
    pub fn for_context_sharing(
        v: &Volume,
        ctx: &GpuContext,
        opts: UploadOptions,
    ) -> Result<Self, RenderError> {
        Self::for_device(v, ctx, opts, (true, true))
    }

    fn for_device(
        v: &Volume,
        ctx: &GpuContext,
        opts: UploadOptions,
        borrow: (bool, bool),
    ) -> Result<Self, RenderError> {
        Self::for_device_streaming(v, ctx, opts, borrow, ctx.stream)
    }

    pub(super) fn for_device_streaming(
        v: &Volume,
        ctx: &GpuContext,
        opts: UploadOptions,
        borrow: (bool, bool),
        stream: StreamConfig,
    ) -> Result<Self, RenderError> {
        let features = ctx.device.features();
        let filterable = |f: wgpu::TextureFormat| {
            f.guaranteed_format_features(features)
                .flags
                .contains(wgpu::TextureFormatFeatureFlags::FILTERABLE)
        };
        let limits = (
            ctx.caps,
            ctx.limits.max_texture_dimension_3d,
            max_chunks(&ctx.limits),
            stream,
        );
        Self::build(v, limits, &filterable, opts, borrow)
    }

    /// Level `l`'s bytes, from `source` for a level 0 left there.
    fn level_bytes<'a>(&'a self, l: usize, source: Option<&'a Volume>) -> Option<&'a [u8]> {
        if l == 0 && self.level0_in_source {
            return source.and_then(|v| v.levels.first()).map(|s| s.as_bytes());
        }
        self.levels.get(l).map(Vec::as_slice)
    }

    /// Size of mip level `l`.
    pub fn level_dims(&self, l: usize) -> Dims {
        self.dims.mip(l as u32)
    }

    /// The values a shader reads from level `l`, `channels` per texel
    /// (None for BC data, which only the GPU decodes here).
    pub fn texels_f32(&self, l: usize) -> Option<Vec<f32>> {
        let enc = self.texels?.enc;
        let b = self.levels.get(l)?;
        Some(b.chunks_exact(enc.bytes()).map(|x| enc.get(x)).collect())
    }

    /// Per-brick value ranges of level 0 at the size the renderer marches
    /// (the chunked copy's when there is one), read from the encoded
    /// texels in place (None for BC data).
    pub fn brick_grid(&self) -> Option<BrickGrid> {
        self.brick_grid_from(None)
    }

    /// [`Self::brick_grid`] reading a level 0 left in `source`.
    pub fn brick_grid_from(&self, source: Option<&Volume>) -> Option<BrickGrid> {
        let enc = self.texels?.enc;
        let (b, dims): (&[u8], Dims) = match &self.full {
            Some(f) if f.level0_in_source => {
                // Level 0 is the volume's samples: read in place when they
                // are the texels, else encoded as the bricks will be.
                let (v, te) = (source?, self.texels?);
                let s = v.levels.first()?;
                if !te.is_identity() {
                    return Some(BrickGrid::build_with(
                        self.source_dims,
                        self.channels,
                        |f, n, out| te.texel_run(s, f, n, out),
                    ));
                }
                (s.as_bytes(), self.source_dims)
            }
            Some(f) => (f.levels.first()?, self.source_dims),
            None => (self.level_bytes(0, source)?, self.dims),
        };
        let ch = self.channels as usize;
        let eb = enc.bytes();
        Some(BrickGrid::build_with(
            dims,
            self.channels,
            |f, n, out| match b.get(f * ch * eb..(f + n) * ch * eb) {
                Some(x) => {
                    enc.decode(x, out);
                    true
                }
                None => false,
            },
        ))
    }

    /// Create the texture and upload every level.
    pub fn upload(&self, ctx: &GpuContext) -> Result<wgpu::Texture, RenderError> {
        self.upload_from(ctx, None)
    }

    /// [`Self::upload`] reading a level 0 left in `source`.
    pub fn upload_from(
        &self,
        ctx: &GpuContext,
        source: Option<&Volume>,
    ) -> Result<wgpu::Texture, RenderError> {
        if self.level0_in_source && source.is_none() {
            return Err(level0_missing());
        }
        let d = self.dims;
        let tex = ctx.scoped("creating the volume texture", || {
            ctx.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("volume"),
                size: wgpu::Extent3d {
                    width: d.w,
                    height: d.h,
                    depth_or_array_layers: d.d,
                },
                mip_level_count: self.levels.len() as u32,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D3,
                format: self.format,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            })
        })?;
        self.write_levels(ctx, &tex, source)?;
        Ok(tex)
    }

    /// Write every level into `tex`, a texture of this format, size and
    /// level count (made by the caller when it needs other usages, as a
    /// test that reads the texels back does), reading a level 0 left in
    /// `source`. Each level goes in slabs of a few MiB whose staging copies
    /// are freed as they fill a small budget ([`crate::render::staging`]).
    pub fn write_levels(
        &self,
        ctx: &GpuContext,
        tex: &wgpu::Texture,
        source: Option<&Volume>,
    ) -> Result<(), RenderError> {
        if self.level0_in_source && source.is_none() {
            return Err(level0_missing());
        }
        let block_dims = self.format.block_dimensions();
        let block_bytes = self.format.block_copy_size(None).unwrap_or(4) as usize;
        ctx.scoped("uploading the volume", || {
            let mut budget = StagingBudget::new(ctx);
            for l in 0..self.levels.len() {
                let ld = self.level_dims(l);
                let blocks = [
                    ld.w.div_ceil(block_dims.0),
                    ld.h.div_ceil(block_dims.1),
                    ld.d,
                ];
                let src = BoxSource {
                    bytes: self.level_bytes(l, source).unwrap_or(&[]),
                    row_stride: blocks[0] as usize * block_bytes,
                    rows_per_image: blocks[1],
                };
                let dst = BoxTarget {
                    texture: tex,
                    mip: l as u32,
                    origin: [0; 3],
                    blocks,
                    block_dims,
                    block_bytes,
                };
                write_box(ctx, &mut budget, src, dst, SLAB_BYTES);
            }
            budget.finish();
        })
    }
}
