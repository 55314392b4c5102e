//! Leaf nodes: 8³ voxels with an active mask and values, plain or quantised.
//!
//! Quantised leaves (Fp4, Fp8, Fp16, FpN) store a per-leaf minimum and quantum and
//! one unsigned code per voxel; the value is `code as f32 * quantum + minimum`, in
//! f32 and in that order, exactly as `LeafData<Fp*>::getValue` computes it, so the
//! decoded values equal what NanoVDB's own accessor returns bit for bit.

use super::layout::{f32_at, leaf, Layout, LeafKind, Value};
use super::parse::NanoVdbError;

/// Bytes of the 512-bit active mask.
const MASK_BYTES: usize = 64;

enum Codes<'a> {
    Plain(Value, &'a [u8]),
    Fp4(&'a [u8]),
    Fp8(&'a [u8]),
    Fp16(&'a [u8]),
    /// log2 of the bit width (0..=4) and the code words.
    FpN(u32, &'a [u8]),
}

/// One leaf node, bounds-checked once so that reading its voxels cannot fail.
pub struct Leaf<'a> {
    mask: &'a [u8],
    minimum: f32,
    quantum: f32,
    codes: Codes<'a>,
}

fn slice<'a>(
    buf: &'a [u8],
    start: usize,
    len: usize,
    what: &str,
) -> Result<&'a [u8], NanoVdbError> {
    start
        .checked_add(len)
        .and_then(|end| buf.get(start..end))
        .ok_or_else(|| {
            NanoVdbError::Invalid(format!(
                "{what} at byte {start} ({len} bytes) lies past the end ({})",
                buf.len()
            ))
        })
}

/// Bytes taken by the leaf at `pos`, checking that it fits in `buf`.
fn leaf_size(buf: &[u8], pos: usize, lay: &Layout) -> Result<usize, NanoVdbError> {
    let size = match lay.leaf.fixed_size() {
        Some(size) => size,
        None => leaf::CODES + 64 * (1usize << fpn_log2_width(buf, pos)?),
    };
    slice(buf, pos, size, "leaf node")?;
    Ok(size)
}

fn fpn_log2_width(buf: &[u8], pos: usize) -> Result<u32, NanoVdbError> {
    let flags = *slice(buf, pos, leaf::CODES, "FpN leaf header")?
        .get(leaf::FLAGS)
        .ok_or_else(|| NanoVdbError::Invalid("FpN leaf header".into()))?;
    let b = u32::from(flags >> 5);
    if b > 4 {
        return Err(NanoVdbError::Invalid(format!(
            "FpN leaf at byte {pos} claims a {}-bit code width",
            1u64 << b
        )));
    }
    Ok(b)
}

impl<'a> Leaf<'a> {
    /// The leaf node at byte `pos` of `buf`.
    pub fn at(buf: &'a [u8], pos: usize, lay: &Layout) -> Result<Self, NanoVdbError> {
        let size = leaf_size(buf, pos, lay)?;
        let node = slice(buf, pos, size, "leaf node")?;
        let mask = slice(node, leaf::VALUE_MASK, MASK_BYTES, "leaf mask")?;
        let quantised = !matches!(lay.leaf, LeafKind::Plain { .. });
        let (minimum, quantum) = if quantised {
            (
                f32_at(node, leaf::QUANT_MIN, "leaf minimum")?,
                f32_at(node, leaf::QUANTUM, "leaf quantum")?,
            )
        } else {
            (0.0, 0.0)
        };
        let codes = &node[leaf::CODES.min(node.len())..];
        let codes = match lay.leaf {
            LeafKind::Plain { values, .. } => Codes::Plain(
                lay.value,
                slice(node, values, 512 * lay.value.size(), "leaf values")?,
            ),
            LeafKind::Fp4 => Codes::Fp4(slice(codes, 0, 256, "Fp4 codes")?),
            LeafKind::Fp8 => Codes::Fp8(slice(codes, 0, 512, "Fp8 codes")?),
            LeafKind::Fp16 => Codes::Fp16(slice(codes, 0, 1024, "Fp16 codes")?),
            LeafKind::FpN => {
                let b = fpn_log2_width(buf, pos)?;
                Codes::FpN(b, slice(codes, 0, 64 << b, "FpN codes")?)
            }
        };
        Ok(Leaf {
            mask,
            minimum,
            quantum,
            codes,
        })
    }

    /// Whether voxel `n` (`x << 6 | y << 3 | z`, below 512) is active.
    pub fn active(&self, n: usize) -> bool {
        self.mask[n >> 3] >> (n & 7) & 1 != 0
    }

    /// Voxel `n`'s channels and statistic, as [`Value::read`] gives them.
    pub fn value(&self, n: usize) -> ([f32; 3], f64) {
        let code = match self.codes {
            Codes::Plain(value, values) => {
                return value
                    .read(values, n * value.size())
                    .unwrap_or(([0.0; 3], 0.0))
            }
            Codes::Fp4(c) => u32::from(c[n >> 1] >> ((n & 1) << 2) & 15),
            Codes::Fp8(c) => u32::from(c[n]),
            Codes::Fp16(c) => u32::from(u16::from_le_bytes([c[2 * n], c[2 * n + 1]])),
            Codes::FpN(b, words) => {
                let w = 4 * (n >> (5 - b));
                let word = u32::from_le_bytes([words[w], words[w + 1], words[w + 2], words[w + 3]]);
                word >> ((n & ((32 >> b) - 1)) << b) & ((1u32 << (1u32 << b)) - 1)
            }
        };
        let v = code as f32 * self.quantum + self.minimum;
        ([v, 0.0, 0.0], f64::from(v))
    }
}
