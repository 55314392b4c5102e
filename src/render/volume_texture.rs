//! A volume on the GPU: its texture, what it was made from, and the chunks
//! or the brick pool of a volume one texture cannot hold.

use super::*;
use crate::render::bricks::BrickGrid;
use crate::render::{GpuContext, RenderError};
use crate::volume::{Dims, Samples, Volume};

/// A volume on the GPU, with what the renderer needs to draw it.
#[derive(Debug)]
pub struct VolumeTexture {
    /// The 3D texture.
    pub texture: wgpu::Texture,
    /// A view of all its levels.
    pub view: wgpu::TextureView,
    /// Texture format.
    pub format: wgpu::TextureFormat,
    /// Level-0 texture size.
    pub dims: Dims,
    /// The volume's own level-0 size (larger when shrunk to fit).
    pub source_dims: Dims,
    /// Mip levels uploaded.
    pub mip_levels: u32,
    /// Channels in the texture (1, 2, 4) and in the volume.
    pub channels: u8,
    /// Channels in the source volume (the shader pads to the texture's).
    pub source_channels: u8,
    /// RGB holds colour × A.
    pub premultiplied: bool,
    /// Half extent of the box in world units (reference voxels).
    pub half_extent: [f64; 3],
    /// World directions of the box axes ([`crate::view::box_axes`]).
    pub box_axes: [[f64; 3]; 3],
    /// Per-brick value ranges for empty-space skipping (None for BC data).
    pub bricks: Option<BrickGrid>,
    /// Conversions made during upload.
    pub notes: Vec<String>,
    /// The volume at full resolution in chunks, when it is past the 3D
    /// limit ([`super::chunks`]); the compute path marches these, and
    /// `texture` is then the downsampled copy the other passes read.
    pub chunks: Option<ChunkTextures>,
    /// The volume streamed through a brick pool, when it is past the GPU
    /// budget ([`super::paging`]); `texture` is then a small copy.
    pub paged: Option<PagedVolume>,
}

impl VolumeTexture {
    /// Prepare and upload `v`.
    pub fn new(ctx: &GpuContext, v: &Volume, opts: UploadOptions) -> Result<Self, RenderError> {
        let p = PreparedVolume::for_context_borrowing(v, ctx, opts)?;
        let mut t = Self::from_prepared_with(ctx, &p, world_half_extent(v), Some(v))?;
        t.box_axes = crate::view::box_axes(v);
        Ok(t)
    }

    /// [`Self::new`] for a volume the texture may keep: a streamed pool
    /// reads its level-0 bricks from `v` when it loads them, instead of
    /// from an encoded copy of the whole level (the viewer and the CLI
    /// render this way; a 16 GiB volume then needs 16 GiB, not 32).
    pub fn new_shared(
        ctx: &GpuContext,
        v: &Arc<Volume>,
        opts: UploadOptions,
    ) -> Result<Self, RenderError> {
        let p = PreparedVolume::for_context_sharing(v, ctx, opts)?;
        let mut t = Self::from_prepared_shared(ctx, &p, world_half_extent(v), v)?;
        t.box_axes = crate::view::box_axes(v);
        Ok(t)
    }

    /// Upload `p`, prepared from `v` with level 0 left there
    /// ([`PreparedVolume::for_context_sharing`]); a streamed pool keeps `v`.
    pub fn from_prepared_shared(
        ctx: &GpuContext,
        p: &PreparedVolume,
        half_extent: [f64; 3],
        v: &Arc<Volume>,
    ) -> Result<Self, RenderError> {
        Self::upload_prepared(ctx, p, half_extent, Some(v), Some(v))
    }

    /// Upload a prepared volume whose box has `half_extent` (world units).
    pub fn from_prepared(
        ctx: &GpuContext,
        p: &PreparedVolume,
        half_extent: [f64; 3],
    ) -> Result<Self, RenderError> {
        Self::from_prepared_with(ctx, p, half_extent, None)
    }

    /// [`Self::from_prepared`] of a volume prepared with
    /// [`PreparedVolume::for_context_borrowing`] from `source`.
    pub fn from_prepared_with(
        ctx: &GpuContext,
        p: &PreparedVolume,
        half_extent: [f64; 3],
        source: Option<&Volume>,
    ) -> Result<Self, RenderError> {
        Self::upload_prepared(ctx, p, half_extent, source, None)
    }

    fn upload_prepared(
        ctx: &GpuContext,
        p: &PreparedVolume,
        half_extent: [f64; 3],
        source: Option<&Volume>,
        shared: Option<&Arc<Volume>>,
    ) -> Result<Self, RenderError> {
        let texture = p.upload_from(ctx, source)?;
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let t = std::time::Instant::now();
        let bricks = p.brick_grid_from(source);
        log::debug!("brick value ranges: {:?}", t.elapsed());
        let tb = p.format.block_copy_size(None).unwrap_or(4) as usize;
        let (mut chunks, mut paged) = (None, None);
        let missing = level0_missing;
        match p.full.as_ref() {
            Some(
                f @ FullRes {
                    layout: FullLayout::Chunks(layout),
                    ..
                },
            ) => {
                let l0 = match f.level0_in_source {
                    true => Some(
                        source
                            .and_then(|v| v.levels.first())
                            .map(Samples::as_bytes)
                            .ok_or_else(missing)?,
                    ),
                    false => None,
                };
                chunks = Some(ChunkTextures::upload(
                    ctx,
                    layout.clone(),
                    &f.levels,
                    l0,
                    p.format,
                    tb,
                )?)
            }
            Some(
                f @ FullRes {
                    layout: FullLayout::Pages(layout),
                    ..
                },
            ) => {
                let l0 = match (f.level0_in_source, p.texels) {
                    (true, Some(te)) => Some((Arc::clone(shared.ok_or_else(missing)?), te)),
                    (true, None) => return Err(missing()),
                    (false, _) => None,
                };
                paged = Some(PagedVolume::new(
                    ctx,
                    layout.clone(),
                    Arc::clone(&f.levels),
                    l0,
                    p.format,
                    tb,
                )?)
            }
            None => {}
        }
        Ok(Self {
            texture,
            view,
            format: p.format,
            // The marched size: the full one when chunked.
            dims: if chunks.is_some() || paged.is_some() {
                p.source_dims
            } else {
                p.dims
            },
            source_dims: p.source_dims,
            mip_levels: p.levels.len() as u32,
            channels: p.channels,
            source_channels: p.source_channels,
            premultiplied: p.premultiplied,
            half_extent,
            box_axes: crate::view::IDENTITY_AXES,
            bricks,
            notes: p.notes.clone(),
            chunks,
            paged,
        })
    }

    /// A volume read region by region from the store `coarse` stands in
    /// for ([`Volume::streamed`]) and drawn through a brick pool whose
    /// bricks arrive asynchronously: `coarse`, its coarsest level loaded
    /// whole, is the single texture the plane and scene passes read and
    /// gives the texel encoding every brick shares; the box is level 0's.
    /// Nothing of level 0 is read until a frame asks for its bricks.
    pub fn streamed(
        ctx: &GpuContext,
        coarse: &Volume,
        opts: UploadOptions,
    ) -> Result<Self, RenderError> {
        let Some(from) = coarse.streamed.as_ref() else {
            return Err(RenderError::Invalid(
                "the volume is not streamed from a store".into(),
            ));
        };
        let reader = Arc::clone(&from.reader);
        let half_extent = crate::view::grid_half_extent(&from.level0);
        // The coarse level is one texture: `--stream` streams the levels
        // below it, not the coarse copy itself.
        let whole = StreamConfig {
            force: false,
            ..ctx.stream
        };
        let p = PreparedVolume::for_device_streaming(coarse, ctx, opts, (false, false), whole)?;
        let te = p.texels.ok_or_else(|| {
            RenderError::Invalid("a block-compressed volume cannot be streamed".into())
        })?;
        if p.full.is_some() {
            return Err(RenderError::Invalid(format!(
                "the coarsest level of {} ({}) is itself past this GPU's limits",
                reader.name(),
                coarse.grid.dims
            )));
        }
        let levels = reader.levels().to_vec();
        let d0 = levels
            .first()
            .copied()
            .ok_or_else(|| RenderError::Invalid(format!("{} has no levels", reader.name())))?;
        let tb = te.texel_bytes();
        let layout = PageLayout::plan_levels(
            &levels,
            tb,
            ctx.stream,
            ctx.limits.max_texture_dimension_3d,
            false,
            STREAMED_PIN,
        )
        .map_err(RenderError::Invalid)?;
        let note = format!(
            "{}: streamed from {} levels ({} to {}) through a pool of {} bricks of {}^3 ({})",
            reader.name(),
            layout.level_count(),
            Dims::new(d0[0], d0[1], d0[2]),
            {
                let p = layout.tree.levels[layout.tree.pinned()].dims;
                Dims::new(p[0], p[1], p[2])
            },
            layout.capacity(),
            layout.tree.brick,
            crate::render::paging::human(layout.pool_bytes(tb))
        );
        let brick = layout.tree.brick;
        let source = Arc::new(crate::render::brick_source::RegionBricks::new(
            reader, te, brick,
        ));
        let paged = PagedVolume::with_source(ctx, layout, source, p.format, tb)?;
        let texture = p.upload(ctx)?;
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let mut notes = p.notes.clone();
        notes.push(note);
        let d0 = Dims::new(d0[0], d0[1], d0[2]);
        Ok(Self {
            texture,
            view,
            format: p.format,
            dims: d0,
            source_dims: d0,
            mip_levels: p.levels.len() as u32,
            channels: p.channels,
            source_channels: p.source_channels,
            premultiplied: p.premultiplied,
            half_extent,
            box_axes: crate::view::box_axes(coarse),
            bricks: None,
            notes,
            chunks: None,
            paged: Some(paged),
        })
    }

    /// Smallest world size of one level-0 texel.
    pub fn texel_world(&self) -> f64 {
        let d = self.dims.to_array();
        (0..3)
            .map(|a| 2.0 * self.half_extent[a] / d[a] as f64)
            .fold(f64::INFINITY, f64::min)
    }
}
