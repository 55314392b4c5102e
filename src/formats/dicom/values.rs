//! Stored pixel values, and the modality rescale that turns them into
//! physical values (HU for CT, Gy for RT dose) in the volume's sample type.
//!
//! The stored type is kept where it can hold the rescaled values exactly:
//! CT int16 with slope 1 and intercept -1024 stays i16 (in HU); anything
//! with a fractional slope, a per-frame rescale or 32-bit samples becomes f32.

use crate::volume::Samples;

/// Stored pixel values after bit masking and sign extension, one buffer for
/// all frames (x fastest, then y, then frame).
#[derive(Debug, Clone, PartialEq)]
pub enum Raw {
    /// 8-bit unsigned.
    U8(Vec<u8>),
    /// 8- or 16-bit signed.
    I16(Vec<i16>),
    /// 16-bit unsigned.
    U16(Vec<u16>),
    /// 32-bit signed.
    I32(Vec<i32>),
    /// 32-bit unsigned.
    U32(Vec<u32>),
}

macro_rules! each_raw {
    ($s:expr, $v:ident => $e:expr) => {
        match $s {
            Raw::U8($v) => $e,
            Raw::I16($v) => $e,
            Raw::U16($v) => $e,
            Raw::I32($v) => $e,
            Raw::U32($v) => $e,
        }
    };
}

/// How stored samples are laid out in the pixel data bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// BitsAllocated: 8, 16 or 32.
    pub bits_allocated: u16,
    /// BitsStored.
    pub bits_stored: u16,
    /// HighBit.
    pub high_bit: u16,
    /// Two's complement samples.
    pub signed: bool,
    /// Big-endian bytes.
    pub big_endian: bool,
}

impl Raw {
    /// Number of samples.
    pub fn len(&self) -> usize {
        each_raw!(self, v => v.len())
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Sample `i` as an integer.
    #[inline]
    pub fn get(&self, i: usize) -> i64 {
        each_raw!(self, v => v[i] as i64)
    }

    /// Smallest and largest stored value.
    pub fn min_max(&self) -> Option<(i64, i64)> {
        fn mm<T: Copy + Ord + Into<i64>>(v: &[T]) -> Option<(i64, i64)> {
            let lo = v.iter().copied().min()?;
            let hi = v.iter().copied().max()?;
            Some((lo.into(), hi.into()))
        }
        each_raw!(self, v => mm(v))
    }

    /// Decode `n` samples from pixel data bytes (which the caller checked
    /// hold at least `n · bits_allocated / 8`). Unused high and low bits are
    /// masked off and signed values sign-extended from BitsStored.
    pub fn from_bytes(bytes: &[u8], n: usize, l: Layout) -> Raw {
        let bps = (l.bits_allocated / 8).max(1) as usize;
        let alloc = (bps * 8) as u16;
        let bits = if l.bits_stored == 0 || l.bits_stored > alloc {
            alloc
        } else {
            l.bits_stored
        };
        let high = if l.high_bit >= alloc || l.high_bit + 1 < bits {
            bits - 1
        } else {
            l.high_bit
        };
        let shift = (high + 1 - bits) as u32;
        let mask: u64 = (1u64 << bits) - 1;
        let word = |c: &[u8]| -> u64 {
            let mut w = 0u64;
            if l.big_endian {
                for &b in c {
                    w = (w << 8) | b as u64;
                }
            } else {
                for &b in c.iter().rev() {
                    w = (w << 8) | b as u64;
                }
            }
            w
        };
        let value = |c: &[u8]| -> i64 {
            let v = (word(c) >> shift) & mask;
            if l.signed && ((v >> (bits - 1)) & 1) == 1 {
                v as i64 - (1i64 << bits)
            } else {
                v as i64
            }
        };
        let it = bytes.chunks_exact(bps).take(n);
        match (bps, l.signed) {
            (1, false) => Raw::U8(it.map(|c| value(c) as u8).collect()),
            (1, true) | (2, true) => Raw::I16(it.map(|c| value(c) as i16).collect()),
            (2, false) => Raw::U16(it.map(|c| value(c) as u16).collect()),
            (_, true) => Raw::I32(it.map(|c| value(c) as i32).collect()),
            (_, false) => Raw::U32(it.map(|c| value(c) as u32).collect()),
        }
    }

    /// Append another buffer of the same kind; false when the kinds differ.
    pub fn append(&mut self, other: Raw) -> bool {
        match (self, other) {
            (Raw::U8(a), Raw::U8(b)) => a.extend(b),
            (Raw::I16(a), Raw::I16(b)) => a.extend(b),
            (Raw::U16(a), Raw::U16(b)) => a.extend(b),
            (Raw::I32(a), Raw::I32(b)) => a.extend(b),
            (Raw::U32(a), Raw::U32(b)) => a.extend(b),
            _ => return false,
        }
        true
    }

    /// Frames reordered: output frame k is input frame `order[k]`.
    pub fn permute(&self, order: &[usize], frame_len: usize) -> Raw {
        fn p<T: Copy>(v: &[T], order: &[usize], n: usize) -> Vec<T> {
            let mut out = Vec::with_capacity(order.len() * n);
            for &f in order {
                out.extend_from_slice(&v[f * n..(f + 1) * n]);
            }
            out
        }
        match self {
            Raw::U8(v) => Raw::U8(p(v, order, frame_len)),
            Raw::I16(v) => Raw::I16(p(v, order, frame_len)),
            Raw::U16(v) => Raw::U16(p(v, order, frame_len)),
            Raw::I32(v) => Raw::I32(p(v, order, frame_len)),
            Raw::U32(v) => Raw::U32(p(v, order, frame_len)),
        }
    }
}

/// A modality rescale, value = stored · slope + intercept.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rescale {
    /// RescaleSlope, or DoseGridScaling for RT dose.
    pub slope: f64,
    /// RescaleIntercept.
    pub intercept: f64,
}

impl Rescale {
    /// slope 1, intercept 0.
    pub const IDENTITY: Rescale = Rescale {
        slope: 1.0,
        intercept: 0.0,
    };
}

/// Buffers of one kind (the caller checked that they are), one after the
/// other.
pub fn join(slabs: Vec<Raw>) -> Raw {
    let mut slabs = slabs.into_iter();
    let mut raw = slabs.next().unwrap_or(Raw::U8(Vec::new()));
    for r in slabs {
        let same_kind = raw.append(r);
        debug_assert!(same_kind, "buffers of different kinds joined");
    }
    raw
}

/// The volume's samples: rescaled per frame (`rescale[k]` for frame k of
/// `frame_len` samples). Integers are kept as integers where the rescale
/// is an integer shift and the results fit; otherwise f32.
pub fn finish(raw: Raw, rescale: &[Rescale], frame_len: usize) -> Samples {
    let first = rescale.first().copied().unwrap_or(Rescale::IDENTITY);
    let uniform = rescale.iter().all(|r| *r == first);
    let integral =
        first.slope == 1.0 && first.intercept.fract() == 0.0 && first.intercept.abs() < 1e9;
    if uniform && integral {
        let b = first.intercept as i64;
        if let Some((lo, hi)) = raw.min_max() {
            let (lo, hi) = (lo + b, hi + b);
            if b == 0 {
                match raw {
                    Raw::U8(v) => return Samples::U8(v.into()),
                    Raw::I16(v) => return Samples::I16(v.into()),
                    Raw::U16(v) => return Samples::U16(v.into()),
                    _ => {}
                }
            }
            let n = raw.len();
            if lo >= i16::MIN as i64 && hi <= i16::MAX as i64 {
                return Samples::I16((0..n).map(|i| (raw.get(i) + b) as i16).collect());
            }
            if lo >= 0 && hi <= u16::MAX as i64 {
                return Samples::U16((0..n).map(|i| (raw.get(i) + b) as u16).collect());
            }
        }
    }
    let n = raw.len();
    let frame_len = frame_len.max(1);
    Samples::F32(
        (0..n)
            .map(|i| {
                let r = rescale.get(i / frame_len).copied().unwrap_or(first);
                (raw.get(i) as f64 * r.slope + r.intercept) as f32
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout(bits: u16, stored: u16, high: u16, signed: bool, big: bool) -> Layout {
        Layout {
            bits_allocated: bits,
            bits_stored: stored,
            high_bit: high,
            signed,
            big_endian: big,
        }
    }

    #[test]
    fn twelve_bit_signed_is_sign_extended() {
        // 0x0FFF in 12 stored bits is -1; the top nibble is overlay junk.
        let b = [0xFF, 0xFF, 0x00, 0x08, 0xFF, 0x07];
        let r = Raw::from_bytes(&b, 3, layout(16, 12, 11, true, false));
        assert_eq!(r, Raw::I16(vec![-1, -2048, 2047]));
        let u = Raw::from_bytes(&b, 3, layout(16, 12, 11, false, false));
        assert_eq!(u, Raw::U16(vec![4095, 2048, 2047]));
    }

    #[test]
    fn thirty_two_bit_both_endians() {
        let le = 795000u32.to_le_bytes();
        let be = 795000u32.to_be_bytes();
        let a = Raw::from_bytes(&le, 1, layout(32, 32, 31, false, false));
        let b = Raw::from_bytes(&be, 1, layout(32, 32, 31, false, true));
        assert_eq!(a, Raw::U32(vec![795000]));
        assert_eq!(a, b);
        let s = Raw::from_bytes(&(-5i32).to_le_bytes(), 1, layout(32, 32, 31, true, false));
        assert_eq!(s, Raw::I32(vec![-5]));
    }

    #[test]
    fn ct_rescale_stays_i16_in_hu() {
        let raw = Raw::I16(vec![0, 1024, 2000]);
        let r = [Rescale {
            slope: 1.0,
            intercept: -1024.0,
        }];
        assert_eq!(finish(raw, &r, 3), Samples::I16(vec![-1024, 0, 976].into()));
        // Out of i16 range after the shift: f32, not wrapped.
        let raw = Raw::I16(vec![-32768, 0]);
        assert_eq!(
            finish(raw, &r, 2),
            Samples::F32(vec![-33792.0, -1024.0].into())
        );
        // uint16 MR without rescale keeps its type.
        let raw = Raw::U16(vec![0, 65535]);
        assert_eq!(finish(raw, &[], 2), Samples::U16(vec![0, 65535].into()));
    }

    #[test]
    fn dose_scaling_and_per_frame_rescale_give_f32() {
        let raw = Raw::U32(vec![1_000_000, 2_000_000]);
        let r = [Rescale {
            slope: 1e-6,
            intercept: 0.0,
        }];
        assert_eq!(finish(raw, &r, 2), Samples::F32(vec![1.0, 2.0].into()));
        let raw = Raw::I16(vec![1, 1, 1, 1]);
        let r = [
            Rescale::IDENTITY,
            Rescale {
                slope: 2.0,
                intercept: 0.5,
            },
        ];
        assert_eq!(
            finish(raw, &r, 2),
            Samples::F32(vec![1.0, 1.0, 2.5, 2.5].into())
        );
    }

    #[test]
    fn permute_and_append() {
        let mut a = Raw::U8(vec![1, 2, 3, 4]);
        assert_eq!(a.permute(&[1, 0], 2), Raw::U8(vec![3, 4, 1, 2]));
        assert!(a.append(Raw::U8(vec![5])));
        assert!(!a.append(Raw::I16(vec![5])));
        assert_eq!(a.len(), 5);
    }
}
