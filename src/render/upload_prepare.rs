//! Preparing a volume's texels: the texture format for its samples and
//! channels, CPU conversions where the device lacks a format, mips, and
//! downsampling past the 3D limit or the budget.

use super::encoding::{texel_encoder, LevelEncoder};
use super::over_limit::{OverLimit, Placed};
use super::*;
use crate::render::{Caps, RenderError};
use crate::volume::Volume;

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
        let texels = texel_encoder(v, caps, filterable, opts, &mut notes)?;
        let n0 = d.voxel_count().ok_or_else(|| {
            RenderError::Invalid(format!("{d} voxels overflow this machine's address space"))
        })?;
        let enc = LevelEncoder { v, texels, d, n0 };
        let texel_bytes = texels.texel_bytes();
        let level0_bytes = n0 as u64 * texel_bytes as u64;
        // Level 0's samples are its texels, byte for byte: it can be left
        // in the volume (`level0_in_source`, `FullRes::level0_in_source`).
        let l0_is_texels = texels.identity && v.levels[0].byte_len() == n0 * texel_bytes;
        let whole_bytes = if opts.mips {
            level0_bytes / 7 * 8
        } else {
            level0_bytes
        };
        let over_budget = whole_bytes > stream.budget || stream.force;
        let placed = if !fits || over_budget {
            let over = OverLimit {
                max_3d,
                max_chunks,
                stream,
                fits,
                over_budget,
                whole_bytes,
                mips: opts.mips,
                chunks_from_source: borrow && l0_is_texels,
                shared,
            };
            over.place(&enc, &mut notes)
        } else {
            Self::one_texture(&enc, borrow && l0_is_texels, opts.mips, &mut notes)
        };
        Ok(Self {
            format: texels.enc.format(texels.tex_ch),
            dims: placed.dims,
            source_dims: d,
            channels: texels.tex_ch,
            source_channels: v.channels,
            levels: placed.levels,
            premultiplied: texels.premultiply,
            bc: None,
            notes,
            full: placed.full,
            texels: Some(texels),
            level0_in_source: placed.level0_in_source,
        })
    }

    /// A volume within the 3D limit and the budget in one texture at full
    /// size: level 0 (left in the volume when `from_source`, no copy at
    /// all), and with `mips` the file's levels or a chain built from the
    /// samples.
    fn one_texture(
        enc: &LevelEncoder,
        from_source: bool,
        mips: bool,
        notes: &mut Vec<String>,
    ) -> Placed {
        let (v, d) = (enc.v, enc.d);
        let mut levels = vec![if from_source {
            Vec::new()
        } else {
            enc.level0()
        }];
        if mips {
            if v.levels.len() > 1 {
                for (l, s) in v.levels.iter().enumerate().skip(1) {
                    let n = d.mip(l as u32).voxel_count().unwrap_or(0);
                    if s.len() != n * enc.texels.src_ch {
                        break;
                    }
                    levels.push(enc.encode(s, n));
                }
            } else {
                let chain = enc.chain_from_samples(usize::MAX);
                if !chain.is_empty() {
                    notes.push(format!(
                        "built {} mip levels on the CPU (the file has none)",
                        chain.len()
                    ));
                }
                levels.extend(chain);
            }
        }
        Placed {
            levels,
            dims: d,
            full: None,
            level0_in_source: from_source,
        }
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
