//! Choosing a volume's texel encoding (the texture format for its sample
//! type and channels on this device) and encoding its levels with it.

use super::UploadOptions;
use crate::render::texels::{Enc, TexelEncoder};
use crate::render::{Caps, RenderError};
use crate::volume::{Dims, SampleType as T, Samples, Volume};
use rayon::prelude::*;

/// The encoder for `v`'s texels on a device with `caps`, where
/// `filterable(format)` tells which formats may be filtered; every
/// conversion the device forces is said in `notes`.
pub(super) fn texel_encoder(
    v: &Volume,
    caps: Caps,
    filterable: &dyn Fn(wgpu::TextureFormat) -> bool,
    opts: UploadOptions,
    notes: &mut Vec<String>,
) -> Result<TexelEncoder, RenderError> {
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
    let enc = choose_enc(v, caps, premultiply, tex_ch, filterable, notes);
    let ty = v.sample_type();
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
    Ok(TexelEncoder {
        enc,
        tex_ch,
        src_ch,
        premultiply,
        normalized: v.normalized,
        srgb: v.srgb,
        identity,
    })
}

/// The encoding of `v`'s samples in `tex_ch` channels: the sample type's
/// own where the device has and filters it, else a float one.
fn choose_enc(
    v: &Volume,
    caps: Caps,
    premultiply: bool,
    tex_ch: u8,
    filterable: &dyn Fn(wgpu::TextureFormat) -> bool,
    notes: &mut Vec<String>,
) -> Enc {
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
    note_conversions(ty, v.normalized, enc, notes);
    enc
}

/// Says in `notes` what storing samples of type `ty` as `enc` loses or
/// converts for want of a device feature.
fn note_conversions(ty: T, normalized: bool, enc: Enc, notes: &mut Vec<String>) {
    if enc == Enc::F16 && ty == T::F32 {
        notes.push("f32 volume stored as f16: this device cannot filter R32Float".into());
    }
    if enc == Enc::F16 && !normalized && matches!(ty, T::U16 | T::I16) {
        notes.push(
            "integer values stored as f16 (exact to ±2048 only): this device cannot filter R32Float"
                .into(),
        );
    }
    if matches!(
        (ty, normalized, enc),
        (T::U16 | T::I16, true, Enc::F32 | Enc::F16)
    ) {
        notes.push(
            "16-bit normalized samples converted to float: TEXTURE_FORMAT_16BIT_NORM is missing"
                .into(),
        );
    }
}

/// Texels converted by one parallel task.
const PER_TASK: usize = 1 << 16;

/// Turns the levels of one volume into texels: as they are, converted,
/// as a mip chain built from the samples, or resampled to a smaller size.
pub(super) struct LevelEncoder<'a> {
    pub v: &'a Volume,
    pub texels: TexelEncoder,
    /// The volume's size.
    pub d: Dims,
    /// Voxels of level 0.
    pub n0: usize,
}

impl LevelEncoder<'_> {
    /// The texels of `n` voxels of `s`: its bytes as they are when they
    /// already are the texels, else converted in parallel.
    pub fn encode(&self, s: &Samples, n: usize) -> Vec<u8> {
        let texels = &self.texels;
        let tb = texels.texel_bytes();
        if texels.identity && s.byte_len() == n * tb {
            return s.as_bytes().to_vec();
        }
        let mut out = vec![0u8; n * tb];
        out.par_chunks_mut(tb * PER_TASK)
            .enumerate()
            .for_each(|(ci, chunk)| {
                texels.encode_run(s, ci * PER_TASK, chunk.len() / tb, chunk);
            });
        out
    }

    /// Level 0's texels.
    pub fn level0(&self) -> Vec<u8> {
        self.encode(&self.v.levels[0], self.n0)
    }

    /// Levels 1..=count of level 0's mip chain as texels, level 1
    /// straight from the samples (no f32 copy of level 0, four times its
    /// bytes, nor of level 1) and each next one from the one above: one
    /// builder for the single texture, chunks and the pool, so that they
    /// hold the same texels.
    pub fn chain_from_samples(&self, count: usize) -> Vec<Vec<u8>> {
        let enc = self.texels.enc;
        let r = self.texels.reader(&self.v.levels[0]);
        crate::render::resample::encoded_chain(
            |f, n, o| r.read_run(f, n, o),
            self.d,
            self.texels.tex_ch as usize,
            count,
            enc.bytes(),
            |x, o| enc.encode_into(x, o),
            |b, o| enc.decode(b, o),
        )
    }

    /// Level 0 resampled to `dims` as texels, followed by its mip chain
    /// when `mips`. Straight from the samples: an f32 copy of level 0
    /// would be four times its bytes (8.5 GB peak for 4096×512×512 u8).
    pub fn downsampled(&self, dims: Dims, mips: bool) -> Vec<Vec<u8>> {
        let ch = self.texels.tex_ch as usize;
        let enc = self.texels.enc;
        let r = self.texels.reader(&self.v.levels[0]);
        let l0 =
            crate::render::resample::resample_with(|f, n, o| r.read_run(f, n, o), self.d, ch, dims);
        if mips {
            let chain = crate::render::resample::mip_chain(&l0, dims, ch);
            let mut levels = vec![enc.encode(&l0)];
            levels.extend(chain.iter().map(|l| enc.encode(l)));
            levels
        } else {
            vec![enc.encode(&l0)]
        }
    }
}
