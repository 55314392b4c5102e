//! How a volume's samples become texture texels: the storage encoding, the
//! reader that turns samples into the values a shader sees (padding,
//! premultiplication, sRGB decode) and [`TexelEncoder`], which converts any
//! run of voxels on demand. The streamed pool encodes level-0 bricks from
//! the volume it shares this way, instead of keeping an encoded copy of
//! the whole level beside the samples.

use crate::volume::Samples;
use half::f16;

/// How texels are stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Enc {
    Unorm8,
    Snorm8,
    Unorm16,
    Snorm16,
    F16,
    F32,
}

impl Enc {
    pub(crate) fn bytes(self) -> usize {
        match self {
            Enc::Unorm8 | Enc::Snorm8 => 1,
            Enc::Unorm16 | Enc::Snorm16 | Enc::F16 => 2,
            Enc::F32 => 4,
        }
    }

    pub(crate) fn format(self, ch: u8) -> wgpu::TextureFormat {
        use wgpu::TextureFormat as F;
        let i = match ch {
            1 => 0,
            2 => 1,
            _ => 2,
        };
        let t = match self {
            Enc::Unorm8 => [F::R8Unorm, F::Rg8Unorm, F::Rgba8Unorm],
            Enc::Snorm8 => [F::R8Snorm, F::Rg8Snorm, F::Rgba8Snorm],
            Enc::Unorm16 => [F::R16Unorm, F::Rg16Unorm, F::Rgba16Unorm],
            Enc::Snorm16 => [F::R16Snorm, F::Rg16Snorm, F::Rgba16Snorm],
            Enc::F16 => [F::R16Float, F::Rg16Float, F::Rgba16Float],
            Enc::F32 => [F::R32Float, F::Rg32Float, F::Rgba32Float],
        };
        t[i]
    }

    pub(crate) fn put(self, out: &mut Vec<u8>, x: f32) {
        let mut b = [0u8; 4];
        let n = self.bytes();
        self.put_into(&mut b[..n], x);
        out.extend_from_slice(&b[..n]);
    }

    /// `x` into `o`, which is [`Self::bytes`] long.
    fn put_into(self, o: &mut [u8], x: f32) {
        match self {
            Enc::Unorm8 => o[0] = (x.clamp(0.0, 1.0) * 255.0).round() as u8,
            Enc::Snorm8 => o[0] = (x.clamp(-1.0, 1.0) * 127.0).round() as i8 as u8,
            Enc::Unorm16 => {
                o.copy_from_slice(&((x.clamp(0.0, 1.0) * 65535.0).round() as u16).to_le_bytes())
            }
            Enc::Snorm16 => {
                o.copy_from_slice(&((x.clamp(-1.0, 1.0) * 32767.0).round() as i16).to_le_bytes())
            }
            Enc::F16 => o.copy_from_slice(&f16::from_f32(x).to_bits().to_le_bytes()),
            Enc::F32 => o.copy_from_slice(&x.to_le_bytes()),
        }
    }

    /// `x` encoded into `out` ([`Self::bytes`] per value), in this thread:
    /// for callers that already split the work.
    pub(crate) fn encode_into(self, x: &[f32], out: &mut [u8]) {
        for (o, &y) in out.chunks_exact_mut(self.bytes()).zip(x) {
            self.put_into(o, y);
        }
    }

    /// `x` encoded, in parallel (a mip chain's levels are tens of
    /// millions of values).
    pub(crate) fn encode(self, x: &[f32]) -> Vec<u8> {
        use rayon::prelude::*;
        const RUN: usize = 1 << 16;
        let b = self.bytes();
        let mut out = vec![0u8; x.len() * b];
        out.par_chunks_mut(RUN * b)
            .zip(x.par_chunks(RUN))
            .for_each(|(o, run)| {
                let mut v = Vec::with_capacity(run.len() * b);
                for &y in run {
                    self.put(&mut v, y);
                }
                o.copy_from_slice(&v);
            });
        out
    }

    /// Values of `b` into `out` (one per value), as [`Self::get`] reads
    /// them, with one dispatch on the encoding for the run.
    pub(crate) fn decode(self, b: &[u8], out: &mut [f32]) {
        let n = self.bytes();
        match self {
            Enc::Unorm8 => {
                for (o, &x) in out.iter_mut().zip(b) {
                    *o = x as f32 / 255.0;
                }
            }
            Enc::Unorm16 => {
                for (o, x) in out.iter_mut().zip(b.chunks_exact(2)) {
                    *o = u16::from_le_bytes([x[0], x[1]]) as f32 / 65535.0;
                }
            }
            _ => {
                for (o, x) in out.iter_mut().zip(b.chunks_exact(n)) {
                    *o = self.get(x);
                }
            }
        }
    }

    pub(crate) fn get(self, b: &[u8]) -> f32 {
        match self {
            Enc::Unorm8 => b[0] as f32 / 255.0,
            Enc::Snorm8 => (b[0] as i8 as f32 / 127.0).max(-1.0),
            Enc::Unorm16 => u16::from_le_bytes([b[0], b[1]]) as f32 / 65535.0,
            Enc::Snorm16 => (i16::from_le_bytes([b[0], b[1]]) as f32 / 32767.0).max(-1.0),
            Enc::F16 => f16::from_bits(u16::from_le_bytes([b[0], b[1]])).to_f32(),
            Enc::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        }
    }
}

/// sRGB transfer function decode.
pub(crate) fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Read one level's voxel as up to four shader-visible values.
pub(crate) struct VoxelReader<'a> {
    s: &'a Samples,
    normalized: bool,
    src_ch: usize,
    premultiply: bool,
    srgb: bool,
}

impl VoxelReader<'_> {
    #[inline]
    pub(crate) fn read(&self, voxel: usize, out: &mut [f32; 4]) {
        let base = voxel * self.src_ch;
        *out = [0.0, 0.0, 0.0, 1.0];
        for (c, o) in out.iter_mut().enumerate().take(self.src_ch) {
            *o = self.s.get(base + c, self.normalized);
        }
        if self.premultiply {
            let a = out[3];
            for c in out.iter_mut().take(3) {
                let lin = if self.srgb { srgb_to_linear(*c) } else { *c };
                *c = lin * a;
            }
        }
    }

    /// Voxels `first..first + n` into `out` as `out.len() / n` channels
    /// each (the texture's, at most 4), as [`Self::read`] gives them. Where
    /// the samples are the channels as they are, the run is converted by
    /// [`Samples::read_run`], without a dispatch per sample.
    pub(crate) fn read_run(&self, first: usize, n: usize, out: &mut [f32]) {
        let ch = out.len() / n.max(1);
        if !self.premultiply && self.src_ch == ch {
            self.s.read_run(first * ch, self.normalized, out);
            return;
        }
        let mut t = [0.0f32; 4];
        for (v, o) in out.chunks_exact_mut(ch).enumerate() {
            self.read(first + v, &mut t);
            o.copy_from_slice(&t[..ch]);
        }
    }
}

/// Everything needed to turn voxels of one volume into texels of its
/// texture, kept so that bricks can be encoded when they are streamed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TexelEncoder {
    pub(crate) enc: Enc,
    pub(crate) tex_ch: u8,
    pub(crate) src_ch: usize,
    pub(crate) premultiply: bool,
    pub(crate) normalized: bool,
    pub(crate) srgb: bool,
    /// The samples' bytes already are the texels' (copied as they are).
    pub(crate) identity: bool,
}

impl TexelEncoder {
    /// Bytes of one texel.
    pub fn texel_bytes(&self) -> usize {
        self.tex_ch as usize * self.enc.bytes()
    }

    /// Whether the samples' bytes are the texels' bytes.
    pub fn is_identity(&self) -> bool {
        self.identity
    }

    pub(crate) fn reader<'a>(&self, s: &'a Samples) -> VoxelReader<'a> {
        VoxelReader {
            s,
            normalized: self.normalized,
            src_ch: self.src_ch,
            premultiply: self.premultiply,
            srgb: self.srgb,
        }
    }

    /// Encode voxels `first..first + n` of `s` into `out` (`n` texels);
    /// false when the range is outside `s` or `out` has another length.
    pub fn encode_run(&self, s: &Samples, first: usize, n: usize, out: &mut [u8]) -> bool {
        let tb = self.texel_bytes();
        if out.len() != n * tb || (first + n) * self.src_ch > s.len() {
            return false;
        }
        if self.identity && s.byte_len() == s.len() / self.src_ch * tb {
            if let Some(src) = s.as_bytes().get(first * tb..(first + n) * tb) {
                out.copy_from_slice(src);
                return true;
            }
            return false;
        }
        let r = self.reader(s);
        let mut t = [0.0f32; 4];
        let mut one = Vec::with_capacity(tb);
        for (j, dst) in out.chunks_exact_mut(tb).enumerate() {
            r.read(first + j, &mut t);
            one.clear();
            for &x in t.iter().take(self.tex_ch as usize) {
                self.enc.put(&mut one, x);
            }
            dst.copy_from_slice(&one);
        }
        true
    }

    /// The texel values a shader reads at voxel `i` of `s` (encoded, then
    /// decoded), channels past the texture's left as they are.
    pub fn texel(&self, s: &Samples, i: usize, out: &mut [f32; 4]) -> bool {
        let tb = self.texel_bytes();
        let mut b = [0u8; 16];
        if !self.encode_run(s, i, 1, &mut b[..tb]) {
            return false;
        }
        let eb = self.enc.bytes();
        for c in 0..self.tex_ch as usize {
            out[c] = self.enc.get(&b[c * eb..(c + 1) * eb]);
        }
        true
    }

    /// [`Self::texel`] for voxels `first..first + n` into `out` (the
    /// texture's channels each): the run is encoded, then decoded.
    pub fn texel_run(&self, s: &Samples, first: usize, n: usize, out: &mut [f32]) -> bool {
        let mut b = vec![0u8; n * self.texel_bytes()];
        if out.len() != n * self.tex_ch as usize || !self.encode_run(s, first, n, &mut b) {
            return false;
        }
        self.enc.decode(&b, out);
        true
    }
}
