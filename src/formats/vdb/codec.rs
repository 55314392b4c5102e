//! Node value arrays as OpenVDB stores them: value types, half-float storage, the per-node
//! metadata byte with its inactive values and selection mask, and the zip / Blosc chunks.
//!
//! This mirrors `io::readCompressedValues` and `io::readData` in OpenVDB's
//! `io/Compression.h`, so that inactive voxels come back with the values the writer kept
//! (background, minus background, or one or two stored inactive values) and not just zero.

use super::bytes::{bit, count_ones, Reader};
use super::parse::VdbError;

/// Grid-wide compression flag: node values are zlib-compressed.
pub(super) const COMPRESS_ZIP: u32 = 0x1;
/// Grid-wide compression flag: only active values are stored.
pub(super) const COMPRESS_ACTIVE_MASK: u32 = 0x2;
/// Grid-wide compression flag: node values are Blosc-compressed.
pub(super) const COMPRESS_BLOSC: u32 = 0x4;

/// The largest value array one node can hold (an upper internal node of `vec3d`), so every
/// decompressed size is bounded before anything is allocated.
const MAX_NODE_BYTES: usize = 32768 * 24;

/// The scalar element of a value type, as held in memory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Elem {
    F16,
    F32,
    F64,
    I32,
    I64,
    U32,
    U64,
    Bool,
}

impl Elem {
    fn size(self) -> usize {
        match self {
            Elem::Bool => 1,
            Elem::F16 => 2,
            Elem::F32 | Elem::I32 | Elem::U32 => 4,
            Elem::F64 | Elem::I64 | Elem::U64 => 8,
        }
    }

    /// Floating-point types are the ones OpenVDB may save as half floats.
    fn is_real(self) -> bool {
        matches!(self, Elem::F16 | Elem::F32 | Elem::F64)
    }

    fn decode(self, b: &[u8]) -> f64 {
        let mut a = [0u8; 8];
        a[..b.len()].copy_from_slice(b);
        match self {
            Elem::Bool => f64::from(u8::from(a[0] != 0)),
            Elem::F16 => f64::from(half::f16::from_le_bytes([a[0], a[1]]).to_f32()),
            Elem::F32 => f64::from(f32::from_le_bytes([a[0], a[1], a[2], a[3]])),
            Elem::I32 => f64::from(i32::from_le_bytes([a[0], a[1], a[2], a[3]])),
            Elem::U32 => f64::from(u32::from_le_bytes([a[0], a[1], a[2], a[3]])),
            Elem::F64 => f64::from_le_bytes(a),
            Elem::I64 => i64::from_le_bytes(a) as f64,
            Elem::U64 => u64::from_le_bytes(a) as f64,
        }
    }

    /// `math::negative`: arithmetic negation, logical not for bool.
    fn negate(self, v: f64) -> f64 {
        match self {
            Elem::Bool => f64::from(u8::from(v == 0.0)),
            Elem::U32 | Elem::U64 => v,
            _ => -v,
        }
    }
}

/// A grid's value type: a scalar element repeated `channels` times (1, or 3 for vectors).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct ValueKind {
    pub elem: Elem,
    pub channels: usize,
}

impl ValueKind {
    /// Bytes of one value in memory, which is also how root tiles, the background and the
    /// stored inactive values are written, even in grids saved as half floats.
    pub(super) fn size(self) -> usize {
        self.elem.size() * self.channels
    }

    /// Decodes one in-memory value into `channels` doubles.
    pub(super) fn decode(self, b: &[u8]) -> [f64; 3] {
        let s = self.elem.size();
        let mut out = [0.0; 3];
        for (c, v) in out.iter_mut().enumerate().take(self.channels) {
            *v = self.elem.decode(&b[c * s..(c + 1) * s]);
        }
        out
    }

    /// Reads one in-memory value.
    pub(super) fn read(self, r: &mut Reader, what: &str) -> Result<[f64; 3], VdbError> {
        Ok(self.decode(r.take(self.size(), what)?))
    }
}

/// How one grid's node values are laid out in the file.
#[derive(Clone, Copy, Debug)]
pub(super) struct Codec {
    pub kind: ValueKind,
    /// The grid compression flags (`COMPRESS_*`).
    pub compression: u32,
    /// The grid type carried the `_HalfFloat` suffix.
    pub half: bool,
}

impl Codec {
    /// The element as stored in value arrays, after the half-float substitution.
    fn stored_elem(&self) -> Elem {
        if self.half && self.kind.elem.is_real() {
            Elem::F16
        } else {
            self.kind.elem
        }
    }

    /// Reads one node's value array of `count` values (`count` = the node's size, a multiple
    /// of 64) into `channels * count` doubles, restoring inactive values as OpenVDB does.
    pub(super) fn read_values(
        &self,
        r: &mut Reader,
        count: usize,
        value_mask: &[u64],
        background: [f64; 3],
    ) -> Result<Vec<f64>, VdbError> {
        let kind = self.kind;
        let meta = r.u8("node value metadata")?;
        if meta > 6 {
            return Err(VdbError::Invalid(format!(
                "node value metadata byte {meta} at offset {} is not one of 0..=6",
                r.pos() - 1
            )));
        }
        let neg_bg = background.map(|v| kind.elem.negate(v));
        let mut inactive1 = background;
        let mut inactive0 = if meta == 0 { background } else { neg_bg };
        if matches!(meta, 2 | 4 | 5) {
            inactive0 = kind.read(r, "inactive value")?;
            if meta == 5 {
                inactive1 = kind.read(r, "second inactive value")?;
            }
        }
        let selection = if matches!(meta, 3..=5) {
            r.mask(count / 64, "selection mask")?
        } else {
            Vec::new()
        };
        let mask_compressed = self.compression & COMPRESS_ACTIVE_MASK != 0 && meta != 6;
        let stored = if mask_compressed {
            count_ones(value_mask).min(count)
        } else {
            count
        };
        let elem = self.stored_elem();
        let values = if self.half && kind.elem.is_real() && stored == 0 {
            Vec::new() // OpenVDB's half writer emits nothing at all for an empty array.
        } else {
            let nbytes = stored * kind.channels * elem.size();
            let raw = self.read_chunk(r, nbytes)?;
            raw.chunks_exact(elem.size())
                .map(|b| elem.decode(b))
                .collect()
        };
        let c = kind.channels;
        if stored == count {
            return Ok(values);
        }
        let mut out = Vec::with_capacity(count * c);
        let mut next = values.chunks_exact(c);
        for i in 0..count {
            if bit(value_mask, i) {
                let v = next.next().ok_or_else(|| {
                    VdbError::Invalid("node has fewer stored values than active voxels".into())
                })?;
                out.extend_from_slice(v);
            } else {
                let v = if bit(&selection, i) {
                    &inactive1
                } else {
                    &inactive0
                };
                out.extend_from_slice(&v[..c]);
            }
        }
        Ok(out)
    }

    /// One value chunk of exactly `nbytes` bytes once decoded: raw, or an `i64` size then
    /// zlib or Blosc data (a size of zero or less means `-size` raw bytes follow).
    fn read_chunk<'a>(
        &self,
        r: &mut Reader<'a>,
        nbytes: usize,
    ) -> Result<std::borrow::Cow<'a, [u8]>, VdbError> {
        if nbytes > MAX_NODE_BYTES {
            return Err(VdbError::Invalid(format!(
                "node value array of {nbytes} bytes exceeds the largest node"
            )));
        }
        if self.compression & (COMPRESS_BLOSC | COMPRESS_ZIP) == 0 {
            return Ok(r.take(nbytes, "node values")?.into());
        }
        let size = r.i64("compressed chunk size")?;
        if size <= 0 {
            let raw_len = size.checked_neg().and_then(|n| usize::try_from(n).ok());
            if raw_len != Some(nbytes) {
                return Err(VdbError::Invalid(format!(
                    "uncompressed chunk of {} bytes where {nbytes} were expected",
                    size.unsigned_abs()
                )));
            }
            return Ok(r.take(nbytes, "node values")?.into());
        }
        let len = usize::try_from(size).unwrap_or(usize::MAX);
        let data = r.take(len, "compressed node values")?;
        let out = if self.compression & COMPRESS_BLOSC != 0 {
            blosc(data, nbytes)?
        } else {
            unzip(data, nbytes)?
        };
        Ok(out.into())
    }
}

/// Decodes one Blosc1 chunk that must expand to exactly `nbytes` bytes.
fn blosc(data: &[u8], nbytes: usize) -> Result<Vec<u8>, VdbError> {
    if data.len() < 16 {
        return Err(VdbError::Invalid(
            "Blosc chunk shorter than its header".into(),
        ));
    }
    let field = |i: usize| u32::from_le_bytes([data[i], data[i + 1], data[i + 2], data[i + 3]]);
    let (declared, cbytes) = (field(4) as usize, field(12) as usize);
    if declared != nbytes || cbytes > data.len() {
        return Err(VdbError::Invalid(format!(
            "Blosc chunk declares {declared} bytes ({cbytes} compressed, {} present) \
             where {nbytes} were expected",
            data.len()
        )));
    }
    if !streams_sane(data, nbytes) {
        return Err(VdbError::Invalid(
            "Blosc chunk has a malformed stream size".into(),
        ));
    }
    let mut out = vec![0u8; nbytes];
    crate::formats::blosc::decode_into(data, &mut out).map_err(VdbError::Invalid)?;
    Ok(out)
}

/// Walks a Blosc chunk's blocks and streams as the decoder will, rejecting a stream size of
/// `i32::MIN`: a negative size marks a run, and the decoder negates it as a C `int`, which
/// overflows for that one value. Other malformations are left to the decoder, which
/// reports them as errors.
fn streams_sane(data: &[u8], nbytes: usize) -> bool {
    let word = |i: usize| -> Option<u32> {
        let b = data.get(i..i.checked_add(4)?)?;
        Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let (flags, typesize) = (data[2], usize::from(data[3]));
    let header_len = if matches!(data[0], 3..=5) { 32 } else { 16 };
    let blocksize = word(8).unwrap_or(0) as usize;
    if flags & 0x2 != 0 || blocksize == 0 || nbytes == 0 {
        return true; // stored raw, or rejected by the decoder before any stream is read
    }
    let nblocks = nbytes.div_ceil(blocksize);
    for b in 0..nblocks {
        let Some(mut pos) = word(header_len + 4 * b).map(|v| v as usize) else {
            return true;
        };
        let leftover = b + 1 == nblocks && !nbytes.is_multiple_of(blocksize);
        let streams = if flags & 0x10 == 0 && !leftover {
            typesize
        } else {
            1
        };
        for _ in 0..streams {
            let Some(size) = word(pos).map(|v| v as i32) else {
                return true;
            };
            if size == i32::MIN {
                return false;
            }
            pos = pos.saturating_add(4 + if size < 0 { 1 } else { size as usize });
        }
    }
    true
}

/// Inflates one zlib chunk that must expand to exactly `nbytes` bytes.
fn unzip(data: &[u8], nbytes: usize) -> Result<Vec<u8>, VdbError> {
    let mut out = vec![0u8; nbytes];
    let mut z = flate2::Decompress::new(true);
    let status = z.decompress(data, &mut out, flate2::FlushDecompress::Finish);
    match status {
        Ok(flate2::Status::StreamEnd) if z.total_out() as usize == nbytes => Ok(out),
        _ => Err(VdbError::Invalid(format!(
            "zip chunk does not inflate to the expected {nbytes} bytes"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A one-block Blosc chunk whose first stream size is `size`.
    fn chunk(size: i32) -> Vec<u8> {
        let mut c = vec![2u8, 1, 0x1, 4];
        for v in [2048u32, 2048, 30, 20] {
            c.extend(v.to_le_bytes()); // nbytes, blocksize, cbytes, first block start
        }
        c.extend(size.to_le_bytes());
        c.extend([1u8, 0, 0, 0, 0, 0]);
        c
    }

    #[test]
    fn blosc_stream_size_of_i32_min_is_an_error() {
        assert!(matches!(
            blosc(&chunk(i32::MIN), 2048),
            Err(VdbError::Invalid(_))
        ));
        assert!(blosc(&chunk(-1), 2048).is_err());
    }

    #[test]
    fn blosc_size_mismatch_is_an_error() {
        assert!(blosc(&chunk(0), 1024).is_err());
        assert!(blosc(&[0u8; 8], 2048).is_err());
    }
}
