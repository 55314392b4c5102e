//! What a frame needs of its bricks: the flags of the bricks worth
//! drawing (empty-space skipping) or the value bounds MIP and MinIP skip
//! by, their buffer, and for a streamed volume
//! the bricks the view wants loaded; and the still that waits for a
//! streamed volume's every brick before it is written out.

use super::bricks::BRICK;
use super::camera::View;
use super::renderer::{BrickFlags, FrameInfo, Scene, VolumeRenderer, BRICK_WAIT};
use super::slicer::SlicePlan;
use super::timing::GpuTimer;
use super::{
    Address, Classify, Filter, GpuContext, RenderError, RenderMode, RenderPath, RenderSettings,
    Target, TfTextures, VolumeTexture,
};
use wgpu::util::DeviceExt;

impl VolumeRenderer {
    /// [`Self::render`] for a still that is written out: a streamed volume
    /// is drawn again until every brick the view needs is resident at full
    /// resolution (at most 256 frames), whatever the viewer's level of
    /// detail and bricks per frame were. Returns the last frame and how
    /// many were drawn.
    pub fn render_complete(
        &self,
        ctx: &GpuContext,
        scene: Scene<'_>,
        tables: &mut TfTextures,
        target: &Target,
        timer: Option<&GpuTimer>,
    ) -> Result<(FrameInfo, u32), RenderError> {
        let paged = scene.volume.paged.as_ref();
        let was = paged.map(|p| (p.full_resolution(), p.max_loads()));
        if let Some(p) = paged {
            p.set_full_resolution(true);
            p.set_max_loads(usize::MAX);
        }
        let mut out = self.render(ctx, scene, tables, target, timer);
        let mut frames = 1;
        let mut idle = 0;
        while let (Ok(info), Some(p)) = (&out, paged) {
            let Some(st) = info.stream.filter(|st| !st.complete()) else {
                break;
            };
            log::info!("{}", st.describe());
            if let Some(e) = p.failure() {
                out = Err(RenderError::Invalid(format!(
                    "a brick could not be read: {e}"
                )));
                break;
            }
            // A still needs only its last frame: wait for every brick
            // asked for (a frame on a software GPU costs more CPU than
            // decoding them), then draw once to load them all.
            if st.source.in_flight > 0 {
                p.wait_for_all_bricks(BRICK_WAIT);
            }
            // Nothing new to draw: wait for a brick of an asynchronous
            // source instead of drawing the same frame again.
            if st.uploaded == 0 && !p.wait_for_bricks(BRICK_WAIT) {
                idle += 1;
                if idle >= 2 {
                    if st.source.in_flight > 0 {
                        out = Err(RenderError::Invalid(format!(
                            "no brick arrived in {} s ({})",
                            BRICK_WAIT.as_secs(),
                            st.describe()
                        )));
                    }
                    break;
                }
            }
            out = self.render(ctx, scene, tables, target, timer);
            frames += 1;
        }
        if let (Some(p), Some((full, loads))) = (paged, was) {
            p.set_full_resolution(full);
            p.set_max_loads(loads);
        }
        out.map(|i| (i, frames))
    }

    /// The storage buffer of brick flags for a frame: the cached one while
    /// the flags are the same memoised Arc, else a fresh upload (one flag
    /// when skipping is off; the shader then never reads it).
    pub(super) fn brick_buffer(
        &self,
        dev: &wgpu::Device,
        occupancy: Option<&BrickFlags>,
    ) -> wgpu::Buffer {
        let mut cache = self.brick_buffer.lock().unwrap_or_else(|p| p.into_inner());
        if let Some((f, b)) = cache.as_ref() {
            let same = match occupancy {
                Some(o) => std::sync::Arc::ptr_eq(f, o),
                None => f.as_slice() == [1],
            };
            if same {
                return b.clone();
            }
        }
        let flags = occupancy
            .cloned()
            .unwrap_or_else(|| std::sync::Arc::new(vec![1u32]));
        let b = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("bricks"),
            contents: bytemuck::cast_slice(flags.as_slice()),
            usage: wgpu::BufferUsages::STORAGE,
        });
        *cache = Some((flags, b.clone()));
        b
    }

    /// The view of the bricks' value bounds for a frame: `bounds` (f32 bit
    /// pairs, low and high) of a grid of `dims` bricks as one Rg32Float
    /// texel a brick, cached while they are the same memoised Arc; a
    /// single texel when the frame reads none (the binding must hold
    /// something).
    pub(super) fn bounds_view(
        &self,
        ctx: &GpuContext,
        bounds: Option<(&BrickFlags, [u32; 3])>,
    ) -> wgpu::TextureView {
        let mut cache = self
            .bounds_texture
            .lock()
            .unwrap_or_else(|p| p.into_inner());
        if let Some((b, view)) = cache.as_ref() {
            let same = match (b, bounds) {
                (Some(b), Some((o, _))) => std::sync::Arc::ptr_eq(b, o),
                (None, None) => true,
                _ => false,
            };
            if same {
                return view.clone();
            }
        }
        let (data, dims): (&[u32], [u32; 3]) = match bounds {
            Some((b, dims)) => (b.as_slice(), dims),
            None => (&[0, 0], [1; 3]),
        };
        let size = wgpu::Extent3d {
            width: dims[0],
            height: dims[1],
            depth_or_array_layers: dims[2],
        };
        let tex = ctx.device.create_texture_with_data(
            &ctx.queue,
            &wgpu::TextureDescriptor {
                label: Some("brick bounds"),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D3,
                format: wgpu::TextureFormat::Rg32Float,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            bytemuck::cast_slice(data),
        );
        let view = tex.create_view(&wgpu::TextureViewDescriptor::default());
        *cache = Some((bounds.map(|(b, _)| b.clone()), view.clone()));
        view
    }

    /// Load what a streamed volume's frame needs: level 0 of every
    /// visible brick, or (the viewer) the level of about a pixel.
    pub(super) fn stream(
        ctx: &GpuContext,
        p: &super::paging::PagedVolume,
        volume: &VolumeTexture,
        s: &RenderSettings,
        view: &View,
        occupancy: Option<&BrickFlags>,
    ) -> Result<super::paging::StreamStatus, RenderError> {
        let [lo, hi] = s.clip.unwrap_or([[0.0; 3], [1.0; 3]]);
        let clip = [
            [0, 1, 2].map(|a| lo[a].min(hi[a]).clamp(0.0, 1.0)),
            [0, 1, 2].map(|a| lo[a].max(hi[a]).clamp(0.0, 1.0)),
        ];
        let grid = volume.bricks.as_ref().map(|b| b.dims);
        let occupied = |l: [u32; 3], h: [u32; 3]| -> bool {
            let (Some(flags), Some(g)) = (occupancy, grid) else {
                return true;
            };
            let a = l.map(|v| v / BRICK);
            let b = [0, 1, 2].map(|i| h[i].div_ceil(BRICK).min(g[i]));
            (a[2]..b[2]).any(|z| {
                (a[1]..b[1])
                    .any(|y| (a[0]..b[0]).any(|x| flags[((z * g[1] + y) * g[0] + x) as usize] != 0))
            })
        };
        let wants = super::paging::wants(
            &p.layout.tree,
            view,
            volume.half_extent,
            clip,
            &occupied,
            p.full_resolution(),
        );
        p.update(ctx, &wants)
    }

    /// Per-brick value bounds for MIP and MinIP, when skipping applies to
    /// this frame: the march then steps over a brick whose maximum (MinIP:
    /// minimum) cannot change the ray's running one. Bounds of level 0
    /// with a one-texel apron hold for the trilinear and nearest samples
    /// of one level, so a mip-mapped filter, tiling or a wrapping address
    /// leave skipping off, as does a streamed volume that may still draw
    /// coarser levels (a viewer's level of detail), whose samples reach
    /// past the apron.
    pub(super) fn projection_bounds(
        ctx: &GpuContext,
        volume: &VolumeTexture,
        s: &RenderSettings,
    ) -> Option<BrickFlags> {
        let bricks = volume.bricks.as_ref()?;
        // One texel a brick: a grid past the device's 3D limit (a volume
        // of more than eight times that in chunks) is drawn unskipped.
        let max_3d = ctx.device.limits().max_texture_dimension_3d;
        if bricks.dims.iter().any(|&n| n > max_3d) {
            return None;
        }
        let applies = s.skip_empty
            && s.path == RenderPath::Compute
            && matches!(s.mode, RenderMode::Mip | RenderMode::Minip)
            && s.channel.is_scalar()
            && s.filter != Filter::Quadrilinear
            && s.tile == 0
            && s.address.iter().all(|a| *a == Address::Clamp)
            && volume.paged.as_ref().is_none_or(|p| p.full_resolution());
        applies.then(|| bricks.value_bounds(s.channel))
    }

    /// Brick flags for empty-space skipping, when it applies to this frame.
    pub(super) fn occupancy(
        &self,
        volume: &VolumeTexture,
        tables: &TfTextures,
        s: &RenderSettings,
        view: &View,
        plan: &SlicePlan,
    ) -> (Option<BrickFlags>, Option<(usize, usize)>) {
        let Some(bricks) = volume.bricks.as_ref() else {
            return (None, None);
        };
        // A projection or an iso-surface sees values the transfer function
        // makes transparent, so only the composites may skip.
        let applies = s.skip_empty
            && s.path == RenderPath::Compute
            && matches!(s.mode, RenderMode::Composite | RenderMode::Shaded)
            && s.filter != Filter::Quadrilinear
            && s.tile == 0
            && s.address.iter().all(|a| *a == Address::Clamp);
        if !applies || plan.count == 0 {
            return (None, None);
        }
        // Longest slab (corner rays of a perspective view are oblique) in
        // texels, for how far a pre-integrated slab reaches.
        let cos_min = if view.ortho {
            1.0
        } else {
            let (_, d) = view.pixel_ray(0, 0);
            d.dot(view.forward).max(1e-3)
        };
        let reach = plan.delta / cos_min / volume.texel_world().max(1e-12);
        let ring = if s.classify == Classify::Preint && s.channel.is_scalar() {
            1 + (reach / BRICK as f64).ceil() as u32
        } else {
            1
        };
        let occ = bricks.occupancy(&tables.tf, s.channel, &s.mix, ring);
        let empty = occ.iter().filter(|b| **b == 0).count();
        let total = occ.len();
        // With nothing to skip the per-brick test is pure cost (measured on
        // an H100: 35 ms against 5 ms for a 512³ frame), so leave it out.
        if empty == 0 {
            return (None, Some((0, total)));
        }
        (Some(occ), Some((empty, total)))
    }
}
