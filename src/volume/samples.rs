//! Typed sample storage. Each variant holds a properly aligned buffer (owned,
//! or a view of a mapped file: [`Buf`]), so the GPU upload and the writers
//! can view it as bytes without copying.

use super::Buf;
use half::f16;
use serde::{Deserialize, Serialize};

/// The scalar type of one stored sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SampleType {
    /// Unsigned 8-bit (unorm when normalized).
    U8,
    /// Signed 8-bit (snorm when normalized).
    I8,
    /// Unsigned 16-bit.
    U16,
    /// Signed 16-bit.
    I16,
    /// IEEE half float.
    F16,
    /// IEEE single float.
    F32,
}

impl SampleType {
    /// Bytes per sample.
    pub const fn size(self) -> usize {
        match self {
            Self::U8 | Self::I8 => 1,
            Self::U16 | Self::I16 | Self::F16 => 2,
            Self::F32 => 4,
        }
    }

    /// True for f16 and f32.
    pub const fn is_float(self) -> bool {
        matches!(self, Self::F16 | Self::F32)
    }

    /// The lowercase name used by the CLI and `info --json`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::U8 => "u8",
            Self::I8 => "i8",
            Self::U16 => "u16",
            Self::I16 => "i16",
            Self::F16 => "f16",
            Self::F32 => "f32",
        }
    }

    /// Parse a CLI or file-name type: `u8`/`uint8`, `i16`/`int16`, `f32`/`float32`/`float`...
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s.to_ascii_lowercase().as_str() {
            "u8" | "uint8" | "uchar" | "ubyte" => Self::U8,
            "i8" | "int8" | "char" | "byte" => Self::I8,
            "u16" | "uint16" | "ushort" => Self::U16,
            "i16" | "int16" | "short" => Self::I16,
            "f16" | "float16" | "half" => Self::F16,
            "f32" | "float32" | "float" => Self::F32,
            _ => return None,
        })
    }
}

impl std::fmt::Display for SampleType {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Interleaved samples of one mip level.
#[derive(Debug, Clone, PartialEq)]
pub enum Samples {
    /// u8 samples.
    U8(Buf<u8>),
    /// i8 samples.
    I8(Buf<i8>),
    /// u16 samples.
    U16(Buf<u16>),
    /// i16 samples.
    I16(Buf<i16>),
    /// f16 samples.
    F16(Buf<f16>),
    /// f32 samples.
    F32(Buf<f32>),
}

macro_rules! each {
    ($s:expr, $v:ident => $e:expr) => {
        match $s {
            Samples::U8($v) => $e,
            Samples::I8($v) => $e,
            Samples::U16($v) => $e,
            Samples::I16($v) => $e,
            Samples::F16($v) => $e,
            Samples::F32($v) => $e,
        }
    };
}

impl Samples {
    /// A zero-filled buffer of `len` samples.
    pub fn zeros(ty: SampleType, len: usize) -> Self {
        match ty {
            SampleType::U8 => Self::U8(vec![0; len].into()),
            SampleType::I8 => Self::I8(vec![0; len].into()),
            SampleType::U16 => Self::U16(vec![0; len].into()),
            SampleType::I16 => Self::I16(vec![0; len].into()),
            SampleType::F16 => Self::F16(vec![f16::ZERO; len].into()),
            SampleType::F32 => Self::F32(vec![0.0; len].into()),
        }
    }

    /// `len` little-endian samples of a mapped file from byte `offset`,
    /// read on demand (see [`Buf`]). None where they do not lie inside the
    /// backing or are not aligned for the type; the caller reads them then.
    pub fn mapped(
        ty: SampleType,
        backing: std::sync::Arc<dyn super::Backing>,
        offset: usize,
        len: usize,
    ) -> Option<Self> {
        Some(match ty {
            SampleType::U8 => Self::U8(Buf::mapped(backing, offset, len)?),
            SampleType::I8 => Self::I8(Buf::mapped(backing, offset, len)?),
            SampleType::U16 => Self::U16(Buf::mapped(backing, offset, len)?),
            SampleType::I16 => Self::I16(Buf::mapped(backing, offset, len)?),
            SampleType::F16 => Self::F16(Buf::mapped(backing, offset, len)?),
            SampleType::F32 => Self::F32(Buf::mapped(backing, offset, len)?),
        })
    }

    /// True when the samples are a view of a mapped file, not a copy in
    /// memory: they do not count against the memory cap.
    pub fn is_mapped(&self) -> bool {
        each!(self, v => v.is_mapped())
    }

    /// `len` samples read straight from `r` into the buffer (no mapped or
    /// staged copy of the file beside it, so a large raw load holds the
    /// volume once).
    pub fn read_from(
        ty: SampleType,
        len: usize,
        r: &mut impl std::io::Read,
        big_endian: bool,
    ) -> std::io::Result<Self> {
        let mut out = Samples::zeros(ty, len);
        let size = ty.size();
        let dst = out.bytes_mut();
        r.read_exact(dst)?;
        if big_endian && size > 1 {
            use rayon::prelude::*;
            dst.par_chunks_mut(size << 20).for_each(|d| {
                for sample in d.chunks_exact_mut(size) {
                    sample.reverse();
                }
            });
        }
        Ok(out)
    }

    /// Decode little- or big-endian bytes into samples. `bytes` must hold a
    /// whole number of samples; the caller checked the length against dims.
    pub fn from_bytes(ty: SampleType, bytes: &[u8], big_endian: bool) -> Self {
        let n = bytes.len() / ty.size();
        let mut out = Samples::zeros(ty, n);
        out.fill_from_bytes(&bytes[..n * ty.size()], big_endian);
        out
    }

    /// Overwrite the samples with `bytes` (exactly `byte_len()` long), in
    /// parallel over 1 MiB chunks: large raw loads are copy-bound.
    fn fill_from_bytes(&mut self, bytes: &[u8], big_endian: bool) {
        use rayon::prelude::*;
        const CHUNK: usize = 1 << 20;
        let size = self.sample_type().size();
        let dst = self.bytes_mut();
        // The in-memory layout is little-endian on every target volscope
        // builds for; big-endian files swap each sample's bytes.
        let swap = big_endian && size > 1;
        dst.par_chunks_mut(CHUNK)
            .zip(bytes.par_chunks(CHUNK))
            .for_each(|(d, s)| {
                d.copy_from_slice(s);
                if swap {
                    for sample in d.chunks_exact_mut(size) {
                        sample.reverse();
                    }
                }
            });
    }

    /// The samples' memory as bytes (little-endian on every target).
    fn bytes_mut(&mut self) -> &mut [u8] {
        match self {
            Samples::U8(v) => v.as_mut_slice(),
            Samples::I8(v) => bytemuck::cast_slice_mut(v.as_mut_slice()),
            Samples::U16(v) => bytemuck::cast_slice_mut(v.as_mut_slice()),
            Samples::I16(v) => bytemuck::cast_slice_mut(v.as_mut_slice()),
            Samples::F16(v) => bytemuck::cast_slice_mut(v.as_mut_slice()),
            Samples::F32(v) => bytemuck::cast_slice_mut(v.as_mut_slice()),
        }
    }

    /// The sample type held.
    pub fn sample_type(&self) -> SampleType {
        match self {
            Self::U8(_) => SampleType::U8,
            Self::I8(_) => SampleType::I8,
            Self::U16(_) => SampleType::U16,
            Self::I16(_) => SampleType::I16,
            Self::F16(_) => SampleType::F16,
            Self::F32(_) => SampleType::F32,
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        each!(self, v => v.len())
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Bytes held.
    pub fn byte_len(&self) -> usize {
        self.len() * self.sample_type().size()
    }

    /// The samples as little-endian bytes (the in-memory layout on every
    /// platform volscope targets), for upload and writing.
    pub fn as_bytes(&self) -> &[u8] {
        each!(self, v => bytemuck::cast_slice(v.as_slice()))
    }

    /// Sample `i` as the shader would see it: normalized integers map to
    /// [0,1] (unsigned) or [-1,1] (signed, clamping -128 and -32768 to -1 as
    /// Direct3D and Vulkan do); otherwise the stored value.
    #[inline]
    pub fn get(&self, i: usize, normalized: bool) -> f32 {
        match self {
            Self::U8(v) => {
                let x = v[i] as f32;
                if normalized {
                    x / 255.0
                } else {
                    x
                }
            }
            Self::I8(v) => {
                let x = v[i] as f32;
                if normalized {
                    (x / 127.0).max(-1.0)
                } else {
                    x
                }
            }
            Self::U16(v) => {
                let x = v[i] as f32;
                if normalized {
                    x / 65535.0
                } else {
                    x
                }
            }
            Self::I16(v) => {
                let x = v[i] as f32;
                if normalized {
                    (x / 32767.0).max(-1.0)
                } else {
                    x
                }
            }
            Self::F16(v) => v[i].to_f32(),
            Self::F32(v) => v[i],
        }
    }

    /// Samples `first..first + out.len()` as f32, as [`Samples::get`]
    /// gives them: one dispatch on the type for the run, not one a sample.
    pub fn read_run(&self, first: usize, normalized: bool, out: &mut [f32]) {
        fn conv<T: Copy>(src: &[T], out: &mut [f32], f: impl Fn(T) -> f32) {
            for (o, &x) in out.iter_mut().zip(src) {
                *o = f(x);
            }
        }
        let r = first..first + out.len();
        match (self, normalized) {
            (Self::U8(v), true) => conv(&v[r], out, |x| x as f32 / 255.0),
            (Self::U8(v), false) => conv(&v[r], out, |x| x as f32),
            (Self::I8(v), true) => conv(&v[r], out, |x| (x as f32 / 127.0).max(-1.0)),
            (Self::I8(v), false) => conv(&v[r], out, |x| x as f32),
            (Self::U16(v), true) => conv(&v[r], out, |x| x as f32 / 65535.0),
            (Self::U16(v), false) => conv(&v[r], out, |x| x as f32),
            (Self::I16(v), true) => conv(&v[r], out, |x| (x as f32 / 32767.0).max(-1.0)),
            (Self::I16(v), false) => conv(&v[r], out, |x| x as f32),
            (Self::F16(v), _) => conv(&v[r], out, |x| x.to_f32()),
            (Self::F32(v), _) => out.copy_from_slice(&v[r]),
        }
    }

    /// All samples as f32 (see [`Samples::get`]).
    pub fn to_f32(&self, normalized: bool) -> Vec<f32> {
        (0..self.len()).map(|i| self.get(i, normalized)).collect()
    }

    /// Convert to another sample type. Normalized integers are rescaled and
    /// rounded to nearest; floats going to normalized integers are clamped.
    pub fn convert(&self, to: SampleType, normalized: bool) -> Samples {
        if to == self.sample_type() {
            return self.clone();
        }
        let n = self.len();
        let f = |i: usize| self.get(i, normalized);
        let q = |x: f32, scale: f32, lo: f32, hi: f32| {
            let y = if normalized { x * scale } else { x };
            y.round().clamp(lo, hi)
        };
        match to {
            SampleType::U8 => {
                Samples::U8((0..n).map(|i| q(f(i), 255.0, 0.0, 255.0) as u8).collect())
            }
            SampleType::I8 => Samples::I8(
                (0..n)
                    .map(|i| q(f(i), 127.0, -127.0, 127.0) as i8)
                    .collect(),
            ),
            SampleType::U16 => Samples::U16(
                (0..n)
                    .map(|i| q(f(i), 65535.0, 0.0, 65535.0) as u16)
                    .collect(),
            ),
            SampleType::I16 => Samples::I16(
                (0..n)
                    .map(|i| q(f(i), 32767.0, -32768.0, 32767.0) as i16)
                    .collect(),
            ),
            SampleType::F16 => Samples::F16((0..n).map(|i| f16::from_f32(f(i))).collect()),
            SampleType::F32 => Samples::F32((0..n).map(f).collect()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_round_trip_both_endians() {
        let le = [0x01u8, 0x02, 0x03, 0x04];
        let s = Samples::from_bytes(SampleType::U16, &le, false);
        assert_eq!(s, Samples::U16(vec![0x0201, 0x0403].into()));
        assert_eq!(s.as_bytes(), &le);
        let b = Samples::from_bytes(SampleType::U16, &le, true);
        assert_eq!(b, Samples::U16(vec![0x0102, 0x0304].into()));
        let f = Samples::from_bytes(SampleType::F32, &1.5f32.to_be_bytes(), true);
        assert_eq!(f, Samples::F32(vec![1.5].into()));
    }

    #[test]
    fn runs_read_what_single_reads_give() {
        let all = [
            Samples::U8(vec![0, 1, 128, 255, 7].into()),
            Samples::I8(vec![-128, -127, 0, 127, 5].into()),
            Samples::U16(vec![0, 1, 40000, 65535, 9].into()),
            Samples::I16(vec![-32768, -32767, 0, 32767, 3].into()),
            Samples::F16(
                ([0.5f32, -2.0, 1e-3, 65504.0, 0.0]
                    .map(f16::from_f32)
                    .to_vec())
                .into(),
            ),
            Samples::F32(vec![0.25, -1.0, 3.5, f32::NAN, 1e30].into()),
        ];
        for s in &all {
            for norm in [false, true] {
                let mut out = [0.0f32; 3];
                s.read_run(1, norm, &mut out);
                for (k, o) in out.iter().enumerate() {
                    let want = s.get(1 + k, norm);
                    assert!(
                        o.to_bits() == want.to_bits(),
                        "{:?} {k}: {o} vs {want}",
                        s.sample_type()
                    );
                }
            }
        }
    }

    #[test]
    fn normalized_reads() {
        let s = Samples::I8(vec![-128, -127, 0, 127].into());
        assert_eq!(s.to_f32(true), vec![-1.0, -1.0, 0.0, 1.0]);
        assert_eq!(s.to_f32(false), vec![-128.0, -127.0, 0.0, 127.0]);
        let u = Samples::U8(vec![0, 255].into());
        assert_eq!(
            u.convert(SampleType::U16, true),
            Samples::U16(vec![0, 65535].into())
        );
    }

    #[test]
    fn parse_names() {
        assert_eq!(SampleType::parse("uint8"), Some(SampleType::U8));
        assert_eq!(SampleType::parse("float32"), Some(SampleType::F32));
        assert_eq!(SampleType::parse("int16"), Some(SampleType::I16));
        assert_eq!(SampleType::parse("complex"), None);
    }
}
