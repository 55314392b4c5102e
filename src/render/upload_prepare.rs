//! Preparing a volume's texels: the texture format for its samples and
//! channels, CPU conversions where the device lacks a format, mips, and
//! downsampling past the 3D limit or the budget.

use super::*;
use crate::render::texels::{Enc, TexelEncoder};
use crate::render::{Caps, RenderError};
use crate::volume::{Dims, Samples, Volume};
use rayon::prelude::*;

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

    pub(super) fn build(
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
            crate::render::resample::encoded_chain(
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
                    crate::render::paging::human(whole_bytes),
                    crate::render::paging::human(stream.budget)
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
                let pool_bytes = crate::render::paging::human(pages.pool_bytes(texel_bytes));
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
                let l0 = crate::render::resample::resample_with(
                    |f, n, o| r.read_run(f, n, o),
                    d,
                    tex_ch as usize,
                    tex_dims,
                );
                if opts.mips {
                    let chain = crate::render::resample::mip_chain(&l0, tex_dims, tex_ch as usize);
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
}
