//! The per-frame uniform block shared by the raster and compute pipelines.

use super::camera::View;
use super::slicer::SlicePlan;
use super::{Address, Classify, Filter, RenderSettings, VolumeTexture};
use bytemuck::{Pod, Zeroable};
use glam::DMat4;

/// Frame constants. Keep in sync with `struct Frame` in
/// shaders/volume_common.wgsl (field order, types and the 496-byte size).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct FrameUniforms {
    /// Clip from world.
    pub clip_from_world: [[f32; 4]; 4],
    /// World from clip (ray generation in the compute path).
    pub world_from_clip: [[f32; 4]; 4],
    /// Eye position; w = 1 perspective, 0 orthographic.
    pub eye: [f32; 4],
    /// Unit view direction; w = near clip depth.
    pub forward: [f32; 4],
    /// Half extent of the box (world); w unused.
    pub box_half: [f32; 4],
    /// Texture coordinate = (p / (2·half) + 0.5) · scale + offset.
    pub tex_scale: [f32; 4],
    /// See `tex_scale`.
    pub tex_offset: [f32; 4],
    /// x = depth of the nearest plane, y = Δ, z = plane count, w = Δ the
    /// pre-integration table was built for.
    pub slices: [f32; 4],
    /// x = lo, y = hi of the transfer-function domain, z = 1D table size,
    /// w = pre-integration table size.
    pub tf: [f32; 4],
    /// x = width, y = height, z = texels per pixel at depth 1 (or anywhere,
    /// ortho) for the mip level, w = early-termination opacity.
    pub view: [f32; 4],
    /// x = channel mode, y = classify (0 post, 1 pre-integrated), z = filter
    /// (0 nearest, 1 trilinear, 2 quadrilinear), w = flags (bit 0 texture is
    /// premultiplied, bits 1-3 mirror-once on x/y/z, bit 4 skip empty bricks,
    /// bits 8-10 texture channels).
    pub modes: [u32; 4],
    /// xyz = bricks per axis, w = brick edge in texels.
    pub bricks: [u32; 4],
    /// x = render mode, y = light (0 headlight, 1 fixed), z = bit 0 fixed
    /// surface colour, bit 1 gradient-modulated opacity, bit 2 iso writes its
    /// depth; w = the volume's own channels (the texture may pad them).
    pub mode: [u32; 4],
    /// x = iso-value, y = depth-cue k, z = gradient magnitude of full
    /// opacity (Levoy), w = box diagonal (world).
    pub mode_params: [f32; 4],
    /// xyz = unit direction towards a fixed light in the box's frame,
    /// w = specular exponent.
    pub light: [f32; 4],
    /// x = ambient, y = diffuse, z = specular weight; w unused.
    pub material: [f32; 4],
    /// rgb = fixed iso-surface colour; w unused.
    pub surface: [f32; 4],
    /// Low corner of the drawn part of the box (world); w unused.
    pub clip_lo: [f32; 4],
    /// High corner of the drawn part of the box (world); w unused.
    pub clip_hi: [f32; 4],
    /// Column i = linear RGB of channel i in [`super::ChannelMode::Mix`].
    pub mix_colour: [[f32; 4]; 4],
    /// Per channel: the low end of its window.
    pub mix_lo: [f32; 4],
    /// Per channel: 1 / the window's width.
    pub mix_inv: [f32; 4],
}

const _: () = assert!(std::mem::size_of::<FrameUniforms>() == 496);

fn mat(m: &DMat4) -> [[f32; 4]; 4] {
    m.to_cols_array_2d().map(|c| c.map(|x| x as f32))
}

/// The texture-coordinate transform of `--tile N`: [0, 1] or [−N, N].
pub fn tex_transform(tile: u32) -> (f64, f64) {
    if tile == 0 {
        (1.0, 0.0)
    } else {
        (2.0 * tile as f64, -(tile as f64))
    }
}

/// The drawn part of a box of half extent `h` in world units: the whole
/// box, or the clip's fractions (sorted, clamped to [0, 1]).
pub fn clip_world(clip: Option<[[f64; 3]; 2]>, h: [f64; 3]) -> [[f64; 3]; 2] {
    let [lo, hi] = clip.unwrap_or([[0.0; 3], [1.0; 3]]);
    let mut out = [[0.0; 3]; 2];
    for a in 0..3 {
        let f = |x: f64| if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
        let (l, u) = (f(lo[a]).min(f(hi[a])), f(lo[a]).max(f(hi[a])));
        out[0][a] = (l - 0.5) * 2.0 * h[a];
        out[1][a] = (u - 0.5) * 2.0 * h[a];
    }
    out
}

/// Everything the shaders need to know about the frame.
pub struct FrameInputs<'a> {
    /// Camera placed for the box and image.
    pub view: &'a View,
    /// Slice planes.
    pub plan: &'a SlicePlan,
    /// Settings.
    pub settings: &'a RenderSettings,
    /// The volume.
    pub volume: &'a VolumeTexture,
    /// Transfer-function domain.
    pub domain: [f32; 2],
    /// 1D table entries.
    pub table_size: u32,
    /// Pre-integration table side and slab length.
    pub preint: (u32, f64),
    /// Bricks per axis, when skipping is on (empty bricks, or MIP and
    /// MinIP bounds).
    pub bricks: Option<[u32; 3]>,
}

impl FrameUniforms {
    /// Fill the block for one frame.
    pub fn new(f: &FrameInputs<'_>) -> Self {
        let v = f.view;
        let s = f.settings;
        let (scale, offset) = tex_transform(s.tile);
        let texel = f.volume.texel_world().max(1e-12);
        let lod_scale = v.pixel_footprint * scale / texel;
        let h = f.volume.half_extent;
        let b = f.bricks.unwrap_or([0; 3]);
        let p = &s.params;
        // A fixed light is given in the scene's world; the shaders work in
        // the box's frame, whose axes are `box_axes` in the world.
        let (light_kind, light_dir) = match p.light {
            super::Light::Headlight => (0, [0.0; 3]),
            super::Light::Fixed(d) => (1, crate::view::to_box_frame(f.volume.box_axes, d)),
        };
        let surface = p.surface.unwrap_or([1.0; 3]);
        let diag = 2.0 * (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        let [clo, chi] = clip_world(s.clip, h);
        let (mix_colour, mix_lo, mix_inv) = s.mix.uniform_rows();
        Self {
            clip_from_world: mat(&v.clip_from_world),
            world_from_clip: mat(&v.world_from_clip),
            eye: [
                v.eye.x as f32,
                v.eye.y as f32,
                v.eye.z as f32,
                if v.ortho { 0.0 } else { 1.0 },
            ],
            forward: [
                v.forward.x as f32,
                v.forward.y as f32,
                v.forward.z as f32,
                v.near as f32,
            ],
            box_half: [h[0] as f32, h[1] as f32, h[2] as f32, 0.0],
            tex_scale: [scale as f32, scale as f32, scale as f32, 0.0],
            tex_offset: [offset as f32, offset as f32, offset as f32, 0.0],
            slices: [
                f.plan.first as f32,
                f.plan.delta as f32,
                f.plan.count as f32,
                f.preint.1 as f32,
            ],
            tf: [
                f.domain[0],
                f.domain[1],
                f.table_size as f32,
                f.preint.0 as f32,
            ],
            view: [
                v.width as f32,
                v.height as f32,
                lod_scale as f32,
                s.termination,
            ],
            modes: modes(s, texture_flags(f)),
            bricks: [b[0], b[1], b[2], super::bricks::BRICK],
            mode: [
                s.mode.code(),
                light_kind,
                mode_flags(p),
                f.volume.source_channels as u32,
            ],
            mode_params: [
                p.iso as f32,
                p.depth_cue as f32,
                p.gradient_opacity.unwrap_or(1.0).max(1e-12),
                diag as f32,
            ],
            light: [
                light_dir[0] as f32,
                light_dir[1] as f32,
                light_dir[2] as f32,
                p.shininess,
            ],
            material: [p.ambient, p.diffuse, p.specular, 0.0],
            surface: [surface[0], surface[1], surface[2], 0.0],
            clip_lo: [clo[0] as f32, clo[1] as f32, clo[2] as f32, 0.0],
            clip_hi: [chi[0] as f32, chi[1] as f32, chi[2] as f32, 0.0],
            mix_colour,
            mix_lo,
            mix_inv,
        }
    }
}

/// `modes`: channel mode, classification, filter and the texture's
/// `flags`.
fn modes(s: &RenderSettings, flags: u32) -> [u32; 4] {
    [
        s.channel.code(),
        match s.classify {
            Classify::Post => 0,
            Classify::Preint => 1,
        },
        match s.filter {
            Filter::Nearest => 0,
            Filter::Trilinear => 1,
            Filter::Quadrilinear => 2,
        },
        flags,
    ]
}

/// `modes.w`: bit 0 the texture is premultiplied, bits 1-3 mirror-once
/// on x/y/z, bit 4 skip bricks (by the busy flags or, in MIP and MinIP,
/// the value bounds the brick buffer holds), bits 8-10 texture channels.
fn texture_flags(f: &FrameInputs<'_>) -> u32 {
    let mut flags = 0u32;
    if f.volume.premultiplied {
        flags |= 1;
    }
    flags |= Address::mirror_once_bits(&f.settings.address) << 1;
    if f.bricks.is_some() {
        flags |= 16;
    }
    flags |= (f.volume.channels as u32 & 7) << 8;
    flags
}

/// `mode.z`: bit 0 fixed surface colour, bit 1 gradient-modulated
/// opacity, bit 2 iso writes its depth.
fn mode_flags(p: &super::ModeParams) -> u32 {
    let mut mode_flags = 0u32;
    if p.surface.is_some() {
        mode_flags |= 1;
    }
    if p.gradient_opacity.is_some() {
        mode_flags |= 2;
    }
    if p.depth_out {
        mode_flags |= 4;
    }
    mode_flags
}
