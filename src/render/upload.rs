//! Volume upload: choose a texture format for each sample type and channel
//! count, convert on the CPU where the device lacks a format, build mips,
//! shrink volumes over the 3D texture limit, and upload.
//!
//! [`PreparedVolume`] is the CPU side: the exact texel bytes the GPU gets.
//! The CPU reference renderer reads them back through
//! [`PreparedVolume::texels_f32`], so both sides see identical values.
//!
//! | samples            | texture (1, 2, 3→4 padded, 4 channels)            |
//! |--------------------|---------------------------------------------------|
//! | u8 unorm           | R8Unorm / Rg8Unorm / Rgba8Unorm                   |
//! | i8 snorm           | R8Snorm / …                                       |
//! | u16 unorm          | R16Unorm with TEXTURE_FORMAT_16BIT_NORM, else float |
//! | i16 snorm          | R16Snorm with the feature, else float             |
//! | integers, not normalized (CT) | float of the value                     |
//! | f16                | R16Float / …                                      |
//! | f32                | R32Float with FLOAT32_FILTERABLE, else R16Float    |
//! | RGBA colour mode   | premultiplied on the CPU, Rgba16Float (Rgba32Float for f32) |
//! | BC1-7 (kept blocks)| the BC format, with TEXTURE_COMPRESSION_BC(_SLICED_3D) |
//!
//! "float" is R32Float where filterable, else R16Float. Padding a third
//! channel to four sets alpha to 1.

use super::bricks::BrickGrid;
use super::texels::{Enc, TexelEncoder};
use super::{Caps, GpuContext, RenderError};
use crate::volume::{BcFormat, Dims, Samples, Volume};
use rayon::prelude::*;

/// What the upload should provide.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct UploadOptions {
    /// A mip chain is needed (quadrilinear filtering): the file's, or one
    /// built on the CPU when the file has none.
    pub mips: bool,
    /// Premultiply RGB by A before upload (colour+opacity mode), decoding
    /// sRGB first when the volume is sRGB.
    pub premultiply: bool,
    /// Upload kept BC blocks directly when the device can sample 3D BC.
    pub use_bc: bool,
}

/// The CPU side of a volume texture: format and the bytes of every level.
#[derive(Debug, Clone)]
pub struct PreparedVolume {
    /// Texture format.
    pub format: wgpu::TextureFormat,
    /// Level-0 texture size (smaller than the volume when shrunk to fit).
    pub dims: Dims,
    /// The volume's own level-0 size.
    pub source_dims: Dims,
    /// Channels in the texture (1, 2 or 4).
    pub channels: u8,
    /// Channels in the volume.
    pub source_channels: u8,
    /// Texel bytes of each level, level 0 first.
    pub levels: Vec<Vec<u8>>,
    /// RGB was premultiplied by A before upload.
    pub premultiplied: bool,
    /// Set when the levels are BC blocks.
    pub bc: Option<BcFormat>,
    /// Conversions made and why (shown as warnings).
    pub notes: Vec<String>,
    /// A volume past the 3D limit or the GPU budget at full resolution:
    /// its levels, cut into chunks ([`super::chunks`]) or streamed through
    /// a brick pool ([`super::paging`]); `levels` then holds a copy
    /// downsampled to fit for the passes that read one texture.
    pub full: Option<FullRes>,
    /// How samples become texels (None for BC data).
    pub texels: Option<TexelEncoder>,
    /// Level 0 is the volume's own sample bytes, left there: `levels[0]`
    /// is empty and [`Self::upload_from`] reads the volume (a 1 GiB volume
    /// is then 1 GiB in memory, not 2).
    pub level0_in_source: bool,
}

/// The full-resolution levels of a volume that one texture cannot hold.
#[derive(Debug, Clone)]
pub struct FullRes {
    /// How they reach the GPU.
    pub layout: FullLayout,
    /// Level 0 first, in the texture format, x fastest.
    pub levels: Arc<Vec<Vec<u8>>>,
    /// `levels[0]` is empty: chunks are uploaded from the volume's own
    /// bytes, and the pool encodes level-0 bricks from the volume it
    /// shares ([`VolumeTexture::new_shared`]) when it streams them.
    pub level0_in_source: bool,
}

/// Chunks (all on the GPU) or pages (streamed within a budget).
#[derive(Debug, Clone)]
pub enum FullLayout {
    /// Several textures of the limit's size.
    Chunks(ChunkLayout),
    /// A brick pool and a page table.
    Pages(PageLayout),
}

use super::chunks::{ChunkLayout, ChunkTextures};
use super::paging::{PageLayout, PagedVolume, StreamConfig};
pub use crate::view::world_half_extent;
use std::sync::Arc;

/// Bricks of the level a store's pool pins: the first image waits for
/// all of them, so it is a coarse level (64 bricks of 32³ are 128³) even
/// when the budget could hold level 0 whole, and the view refines from
/// there as finer bricks arrive.
const STREAMED_PIN: usize = 64;

fn bc_wgpu(f: BcFormat) -> wgpu::TextureFormat {
    use wgpu::TextureFormat as F;
    match f {
        BcFormat::Bc1 { .. } => F::Bc1RgbaUnorm,
        BcFormat::Bc2 { .. } => F::Bc2RgbaUnorm,
        BcFormat::Bc3 { .. } => F::Bc3RgbaUnorm,
        BcFormat::Bc4 { signed: false } => F::Bc4RUnorm,
        BcFormat::Bc4 { signed: true } => F::Bc4RSnorm,
        BcFormat::Bc5 { signed: false } => F::Bc5RgUnorm,
        BcFormat::Bc5 { signed: true } => F::Bc5RgSnorm,
        BcFormat::Bc6h { signed: false } => F::Bc6hRgbUfloat,
        BcFormat::Bc6h { signed: true } => F::Bc6hRgbFloat,
        BcFormat::Bc7 { .. } => F::Bc7RgbaUnorm,
    }
}

impl PreparedVolume {
    /// Prepare `v` for a device with `caps`, a 3D size limit of `max_3d` and
    /// `filterable(format)` telling which formats may be filtered; a volume
    /// past the limit is downsampled.
    pub fn new(
        v: &Volume,
        caps: Caps,
        max_3d: u32,
        filterable: &dyn Fn(wgpu::TextureFormat) -> bool,
        opts: UploadOptions,
    ) -> Result<Self, RenderError> {
        Self::new_chunked(
            v,
            caps,
            max_3d,
            0,
            StreamConfig::UNLIMITED,
            filterable,
            opts,
        )
    }

    /// As [`Self::new`], but a volume past the limit is also kept at full
    /// resolution in up to `max_chunks` chunk textures when that many hold
    /// it (the device's sampled-texture limit bounds them), and a volume
    /// past `stream.budget` (or past the limit in more chunks than that) is
    /// streamed through a brick pool of that budget.
    pub fn new_chunked(
        v: &Volume,
        caps: Caps,
        max_3d: u32,
        max_chunks: usize,
        stream: StreamConfig,
        filterable: &dyn Fn(wgpu::TextureFormat) -> bool,
        opts: UploadOptions,
    ) -> Result<Self, RenderError> {
        Self::build(
            v,
            (caps, max_3d, max_chunks, stream),
            filterable,
            opts,
            (false, false),
        )
    }

    /// [`Self::new_chunked`] for [`VolumeTexture::from_prepared_shared`]:
    /// level 0 is left in `v` (see [`Self::for_context_sharing`]).
    pub fn new_chunked_sharing(
        v: &Volume,
        caps: Caps,
        max_3d: u32,
        max_chunks: usize,
        stream: StreamConfig,
        filterable: &dyn Fn(wgpu::TextureFormat) -> bool,
        opts: UploadOptions,
    ) -> Result<Self, RenderError> {
        Self::build(
            v,
            (caps, max_3d, max_chunks, stream),
            filterable,
            opts,
            (true, true),
        )
    }

    fn build(
        v: &Volume,
        (caps, max_3d, max_chunks, stream): (Caps, u32, usize, StreamConfig),
        filterable: &dyn Fn(wgpu::TextureFormat) -> bool,
        opts: UploadOptions,
        (borrow, shared): (bool, bool),
    ) -> Result<Self, RenderError> {
        let d = v.dims();
        let max_3d = max_3d.max(1);
        let fits = d.w <= max_3d && d.h <= max_3d && d.d <= max_3d;
        let mut notes = Vec::new();
        if let Some(c) = &v.compressed {
            if opts.use_bc {
                match Self::try_bc(v, c, caps, fits, opts) {
                    Ok(p) => return Ok(p),
                    Err(why) => notes.push(format!(
                        "BC blocks not uploaded ({why}); using the CPU-decoded samples"
                    )),
                }
            }
        }
        let src_ch = v.channels as usize;
        if src_ch == 0 || src_ch > 4 || v.levels.is_empty() {
            return Err(RenderError::Invalid(format!(
                "a volume with {} channels and {} levels cannot be drawn",
                v.channels,
                v.levels.len()
            )));
        }
        let tex_ch: u8 = match src_ch {
            1 => 1,
            2 => 2,
            _ => 4,
        };
        let premultiply = opts.premultiply && src_ch == 4;
        use crate::volume::SampleType as T;
        let ty = v.sample_type();
        let float_enc = if caps.f32_filterable {
            Enc::F32
        } else {
            Enc::F16
        };
        let mut enc = if premultiply {
            if ty == T::F32 && caps.f32_filterable {
                Enc::F32
            } else {
                Enc::F16
            }
        } else {
            match (ty, v.normalized) {
                (T::U8, true) => Enc::Unorm8,
                (T::I8, true) => Enc::Snorm8,
                (T::U16, true) if caps.norm16 => Enc::Unorm16,
                (T::I16, true) if caps.norm16 => Enc::Snorm16,
                (T::F16, _) => Enc::F16,
                _ => float_enc,
            }
        };
        if !filterable(enc.format(tex_ch)) {
            let fallback = if filterable(Enc::F32.format(tex_ch)) {
                Enc::F32
            } else {
                Enc::F16
            };
            notes.push(format!(
                "{:?} cannot be filtered on this device; using {:?}",
                enc.format(tex_ch),
                fallback.format(tex_ch)
            ));
            enc = fallback;
        }
        if enc == Enc::F16 && ty == T::F32 {
            notes.push("f32 volume stored as f16: this device cannot filter R32Float".into());
        }
        if enc == Enc::F16 && !v.normalized && matches!(ty, T::U16 | T::I16) {
            notes.push(
                "integer values stored as f16 (exact to ±2048 only): this device cannot filter R32Float"
                    .into(),
            );
        }
        if matches!(
            (ty, v.normalized, enc),
            (T::U16 | T::I16, true, Enc::F32 | Enc::F16)
        ) {
            notes.push("16-bit normalized samples converted to float: TEXTURE_FORMAT_16BIT_NORM is missing".into());
        }
        // Samples whose bytes already are the texture's (8/16-bit
        // normalized to unorm/snorm, f16, f32, as many channels) are copied
        // as they are; the rest are converted in parallel.
        let identity = !premultiply
            && !v.srgb
            && src_ch == tex_ch as usize
            && matches!(
                (ty, v.normalized, enc),
                (T::U8, true, Enc::Unorm8)
                    | (T::I8, true, Enc::Snorm8)
                    | (T::U16, true, Enc::Unorm16)
                    | (T::I16, true, Enc::Snorm16)
                    | (T::F16, _, Enc::F16)
                    | (T::F32, _, Enc::F32)
            );
        let texels = TexelEncoder {
            enc,
            tex_ch,
            src_ch,
            premultiply,
            normalized: v.normalized,
            srgb: v.srgb,
            identity,
        };
        const PER_TASK: usize = 1 << 16;
        let encode_level = |s: &Samples, n: usize| -> Vec<u8> {
            let tb = texels.texel_bytes();
            if identity && s.byte_len() == n * tb {
                return s.as_bytes().to_vec();
            }
            let mut out = vec![0u8; n * tb];
            out.par_chunks_mut(tb * PER_TASK)
                .enumerate()
                .for_each(|(ci, chunk)| {
                    texels.encode_run(s, ci * PER_TASK, chunk.len() / tb, chunk);
                });
            out
        };
        // Levels 1..=count of level 0's mip chain as texels, level 1
        // straight from the samples (no f32 copy of level 0, four times its
        // bytes, nor of level 1) and each next one from the one above: one
        // builder for the single texture, chunks and the pool, so that they
        // hold the same texels.
        let chain_from_samples = |count: usize| -> Vec<Vec<u8>> {
            let ch = tex_ch as usize;
            let r = texels.reader(&v.levels[0]);
            super::resample::encoded_chain(
                |f, n, o| r.read_run(f, n, o),
                d,
                ch,
                count,
                enc.bytes(),
                |x, o| enc.encode_into(x, o),
                |b, o| enc.decode(b, o),
            )
        };
        let encode_f32 = |x: &[f32]| -> Vec<u8> { enc.encode(x) };
        let n0 = d.voxel_count().ok_or_else(|| {
            RenderError::Invalid(format!("{d} voxels overflow this machine's address space"))
        })?;
        let mut levels = Vec::new();
        let mut level0_in_source = false;
        let mut tex_dims;
        let mut full = None;
        let texel_bytes = tex_ch as usize * enc.bytes();
        let level0_bytes = n0 as u64 * texel_bytes as u64;
        // Level 0's samples are its texels, byte for byte: it can be left
        // in the volume (`level0_in_source`, `FullRes::level0_in_source`).
        let l0_is_texels = identity && v.levels[0].byte_len() == n0 * texel_bytes;
        let whole_bytes = if opts.mips {
            level0_bytes / 7 * 8
        } else {
            level0_bytes
        };
        let over_budget = whole_bytes > stream.budget || stream.force;
        if !fits || over_budget {
            tex_dims = Dims::new(d.w.min(max_3d), d.h.min(max_3d), d.d.min(max_3d));
            let f = [
                d.w as f64 / tex_dims.w as f64,
                d.h as f64 / tex_dims.h as f64,
                d.d as f64 / tex_dims.d as f64,
            ];
            let n_levels = if opts.mips { d.full_mip_count() } else { 1 };
            // Past the 3D limit within the budget: a pool that holds every
            // brick when there is one (on an H200, 512³ at 512 slices: 1.19 ms
            // from the pool, 4.65 ms from 8 chunks, 0.68 ms in one texture;
            // bench/results/h200-run7), else chunks, else a pool that
            // streams.
            let whole_pool = if over_budget {
                None
            } else {
                PageLayout::plan(d, texel_bytes, stream, max_3d, opts.mips)
                    .ok()
                    .filter(PageLayout::holds_all)
            };
            let plan = ChunkLayout::plan(d, n_levels, max_3d).filter(|p| {
                p.count() <= max_chunks && max_chunks > 0 && !over_budget && whole_pool.is_none()
            });
            let pages = match whole_pool {
                Some(p) => Some(Ok(p)),
                None if plan.is_none() => {
                    Some(PageLayout::plan(d, texel_bytes, stream, max_3d, opts.mips))
                }
                None => None,
            };
            let why = if over_budget && whole_bytes <= stream.budget {
                format!("{d}: streaming asked for (--stream)")
            } else if over_budget {
                format!(
                    "{d} ({}) is over the GPU budget of {}",
                    super::paging::human(whole_bytes),
                    super::paging::human(stream.budget)
                )
            } else {
                format!("{d} is over this GPU's 3D texture limit of {max_3d}")
            };
            // Level 0 left in the volume: chunks are uploaded from it right
            // away when its bytes are the texels', and the pool encodes
            // bricks from the shared volume.
            if let Some(plan) = plan {
                let from_source = borrow && l0_is_texels;
                let mut fl = vec![if from_source {
                    Vec::new()
                } else {
                    encode_level(&v.levels[0], n0)
                }];
                if opts.mips {
                    fl.extend(chain_from_samples(usize::MAX));
                }
                let msg = format!(
                    "{why}: bricked into {} chunks of up to {}^3 at full resolution ({} level(s)); the GPU plane pass (render --plane) and the scene preview read a copy downsampled to {tex_dims}",
                    plan.count(),
                    plan.edge(),
                    fl.len()
                );
                log::info!("{msg}");
                notes.push(msg);
                full = Some(FullRes {
                    layout: FullLayout::Chunks(plan),
                    levels: Arc::new(fl),
                    level0_in_source: from_source,
                });
            } else if let Some(Ok(pages)) = pages {
                let mut fl = vec![if shared {
                    Vec::new()
                } else {
                    encode_level(&v.levels[0], n0)
                }];
                let want = pages.level_count().max(2) as u32;
                // The single-texture copy: the first level within an
                // eighth of the budget and the 3D limit (levels past the
                // pinned one are kept only for it).
                let level_bytes = |l: u32| {
                    d.mip(l).voxel_count().unwrap_or(usize::MAX) as u64 * texel_bytes as u64
                };
                let fits_copy = |l: u32| {
                    let m = d.mip(l);
                    level_bytes(l) <= stream.budget / 8 && m.w.max(m.h).max(m.d) <= max_3d
                };
                let copy_level = (1..d.full_mip_count())
                    .find(|&l| fits_copy(l))
                    .unwrap_or(d.full_mip_count() - 1)
                    .max(1);
                let t = std::time::Instant::now();
                fl.extend(chain_from_samples((want - 1).max(copy_level) as usize));
                log::debug!("mip chain from the samples: {:?}", t.elapsed());
                tex_dims = d.mip(copy_level);
                levels.push(fl[copy_level as usize].clone());
                fl.truncate(pages.level_count());
                let pool_bytes = super::paging::human(pages.pool_bytes(texel_bytes));
                let msg = if pages.holds_all() && !over_budget {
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
                };
                log::info!("{msg}");
                notes.push(msg);
                full = Some(FullRes {
                    layout: FullLayout::Pages(pages),
                    levels: Arc::new(fl),
                    level0_in_source: shared,
                });
            } else {
                if let Some(Err(e)) = &pages {
                    notes.push(format!("{why}, but not streamed: {e}"));
                }
                if !fits {
                    let msg = format!(
                        "{d} is over this GPU's 3D texture limit of {max_3d}: downsampled on the CPU to {tex_dims} (by {:.2}x, {:.2}x, {:.2}x)",
                        f[0], f[1], f[2]
                    );
                    log::warn!("{msg}");
                    notes.push(msg);
                }
            }
            if levels.is_empty() {
                // Straight from the samples: an f32 copy of level 0 would be
                // four times its bytes (8.5 GB peak for 4096×512×512 u8).
                let r = texels.reader(&v.levels[0]);
                let l0 = super::resample::resample_with(
                    |f, n, o| r.read_run(f, n, o),
                    d,
                    tex_ch as usize,
                    tex_dims,
                );
                if opts.mips {
                    let chain = super::resample::mip_chain(&l0, tex_dims, tex_ch as usize);
                    levels.push(encode_f32(&l0));
                    levels.extend(chain.iter().map(|l| encode_f32(l)));
                } else {
                    levels.push(encode_f32(&l0));
                }
            }
        } else {
            tex_dims = d;
            if borrow && l0_is_texels {
                // Uploaded from the volume's own bytes (see
                // `level0_in_source`): no copy of level 0 at all.
                level0_in_source = true;
                levels.push(Vec::new());
            } else {
                levels.push(encode_level(&v.levels[0], n0));
            }
            if opts.mips {
                if v.levels.len() > 1 {
                    for (l, s) in v.levels.iter().enumerate().skip(1) {
                        let n = d.mip(l as u32).voxel_count().unwrap_or(0);
                        if s.len() != n * src_ch {
                            break;
                        }
                        levels.push(encode_level(s, n));
                    }
                } else {
                    let chain = chain_from_samples(usize::MAX);
                    if !chain.is_empty() {
                        notes.push(format!(
                            "built {} mip levels on the CPU (the file has none)",
                            chain.len()
                        ));
                    }
                    levels.extend(chain);
                }
            }
        }
        Ok(Self {
            format: enc.format(tex_ch),
            dims: tex_dims,
            source_dims: d,
            channels: tex_ch,
            source_channels: v.channels,
            levels,
            premultiplied: premultiply,
            bc: None,
            notes,
            full,
            texels: Some(texels),
            level0_in_source,
        })
    }

    fn try_bc(
        v: &Volume,
        c: &crate::volume::Compressed,
        caps: Caps,
        fits: bool,
        opts: UploadOptions,
    ) -> Result<Self, String> {
        let d = v.dims();
        if !caps.bc_3d {
            return Err("the device has no 3D BC textures".into());
        }
        if !fits {
            return Err("the volume is over the 3D texture limit".into());
        }
        if !d.w.is_multiple_of(4) || !d.h.is_multiple_of(4) {
            return Err(format!("{d} is not a multiple of the 4x4 block"));
        }
        if opts.premultiply {
            return Err("colour mode premultiplies before filtering".into());
        }
        if opts.mips && c.levels.len() < 2 {
            return Err("quadrilinear filtering needs mips the file does not have".into());
        }
        let n = if opts.mips { c.levels.len() } else { 1 };
        for (l, data) in c.levels.iter().take(n).enumerate() {
            let ld = d.mip(l as u32);
            let want = c
                .format
                .slice_bytes(ld.w, ld.h)
                .and_then(|s| s.checked_mul(ld.d as usize));
            if want != Some(data.len()) {
                return Err(format!(
                    "level {l} holds {} bytes, {ld} {} needs {want:?}",
                    data.len(),
                    c.format.name()
                ));
            }
        }
        Ok(Self {
            format: bc_wgpu(c.format),
            dims: d,
            source_dims: d,
            channels: match c.format.channels() {
                1 => 1,
                2 => 2,
                _ => 4,
            },
            source_channels: v.channels,
            levels: c.levels[..n].to_vec(),
            premultiplied: false,
            bc: Some(c.format),
            notes: vec![format!("{} blocks uploaded as they are", c.format.name())],
            full: None,
            texels: None,
            level0_in_source: false,
        })
    }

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

    fn for_device_streaming(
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
        let (bw, bh) = self.format.block_dimensions();
        let block_bytes = self.format.block_copy_size(None).unwrap_or(4) as usize;
        ctx.scoped("uploading the volume", || {
            let mut flushed = 0usize;
            for l in 0..self.levels.len() {
                let data = self.level_bytes(l, source).unwrap_or(&[]);
                let ld = self.level_dims(l);
                let (blocks_w, blocks_h) = (ld.w.div_ceil(bw), ld.h.div_ceil(bh));
                let row = blocks_w as usize * block_bytes;
                let slice = row * blocks_h as usize;
                // Upload in chunks of slices so the staging buffer stays small.
                let per_chunk = ((32usize << 20) / slice.max(1)).clamp(1, ld.d as usize);
                let mut z = 0u32;
                while z < ld.d {
                    let n = (per_chunk as u32).min(ld.d - z);
                    let start = z as usize * slice;
                    let end = start + n as usize * slice;
                    if let Some(bytes) = data.get(start..end) {
                        ctx.queue.write_texture(
                            wgpu::TexelCopyTextureInfo {
                                texture: &tex,
                                mip_level: l as u32,
                                origin: wgpu::Origin3d { x: 0, y: 0, z },
                                aspect: wgpu::TextureAspect::All,
                            },
                            bytes,
                            wgpu::TexelCopyBufferLayout {
                                offset: 0,
                                bytes_per_row: Some(row as u32),
                                rows_per_image: Some(blocks_h),
                            },
                            wgpu::Extent3d {
                                width: blocks_w * bw,
                                height: blocks_h * bh,
                                depth_or_array_layers: n,
                            },
                        );
                    }
                    z += n;
                    flushed += n as usize * slice;
                    if flushed >= 128 << 20 {
                        ctx.flush_uploads();
                        flushed = 0;
                    }
                }
            }
        })?;
        Ok(tex)
    }
}

/// A prepared volume whose level 0 was left in the volume, used without it.
fn level0_missing() -> RenderError {
    RenderError::Invalid(
        "level 0 was left in the volume, and no volume was given to read it from".into(),
    )
}

/// Chunk textures a device can bind beside the volume pass's own three
/// sampled textures (volume, table, pre-integration table), at most 64 so
/// the chunked shader's switch stays small.
pub fn max_chunks(limits: &wgpu::Limits) -> usize {
    (limits.max_sampled_textures_per_shader_stage as usize)
        .saturating_sub(3)
        .min(64)
}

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
            super::paging::human(layout.pool_bytes(tb))
        );
        let brick = layout.tree.brick;
        let source = Arc::new(super::brick_source::RegionBricks::new(reader, te, brick));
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

#[cfg(test)]
#[path = "upload_tests.rs"]
mod tests;
