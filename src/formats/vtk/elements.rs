//! What the two readers share: the decoded-bytes budget, element types and
//! their decoding from bytes or text, and checked extent and size arithmetic.
//! Kept apart from `parse` so that file holds only the public model.

use super::parse::{Result, Scalar, VtkError};

/// The running total of decoded bytes against the caller's cap.
pub(super) struct Budget {
    cap: u64,
    used: u64,
}

impl Budget {
    pub(super) fn new(cap: u64) -> Self {
        Budget { cap, used: 0 }
    }

    pub(super) fn take(&mut self, what: &str, n: u64) -> Result<()> {
        let needed = self.used.saturating_add(n);
        if needed > self.cap {
            return Err(VtkError::TooLarge {
                what: what.to_string(),
                needed,
                cap: self.cap,
            });
        }
        self.used = needed;
        Ok(())
    }
}

/// A stored element type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Elem {
    U8,
    I8,
    U16,
    I16,
    U32,
    I32,
    U64,
    I64,
    F32,
    F64,
}

impl Elem {
    pub(super) fn size(self) -> u64 {
        match self {
            Elem::U8 | Elem::I8 => 1,
            Elem::U16 | Elem::I16 => 2,
            Elem::U32 | Elem::I32 | Elem::F32 => 4,
            Elem::U64 | Elem::I64 | Elem::F64 => 8,
        }
    }
}

/// Decode packed values. `bytes.len()` must be a multiple of the size.
pub(super) fn decode(elem: Elem, bytes: &[u8], big_endian: bool) -> Scalar {
    macro_rules! conv {
        ($t:ty, $n:expr, $var:ident) => {
            Scalar::$var(
                bytes
                    .chunks_exact($n)
                    .map(|c| {
                        let mut a = [0u8; $n];
                        a.copy_from_slice(c);
                        if big_endian {
                            <$t>::from_be_bytes(a)
                        } else {
                            <$t>::from_le_bytes(a)
                        }
                    })
                    .collect(),
            )
        };
    }
    match elem {
        Elem::U8 => Scalar::U8(bytes.to_vec()),
        Elem::I8 => Scalar::I8(bytes.iter().map(|&b| b as i8).collect()),
        Elem::U16 => conv!(u16, 2, U16),
        Elem::I16 => conv!(i16, 2, I16),
        Elem::U32 => conv!(u32, 4, U32),
        Elem::I32 => conv!(i32, 4, I32),
        Elem::U64 => conv!(u64, 8, U64),
        Elem::I64 => conv!(i64, 8, I64),
        Elem::F32 => conv!(f32, 4, F32),
        Elem::F64 => conv!(f64, 8, F64),
    }
}

/// Parse `count` text numbers from `next`. 8-bit integers wrap as VTK's
/// `int` → `char` cast does; wider ones must fit. `what` names the array.
pub(super) fn parse_numbers<'t>(
    elem: Elem,
    count: usize,
    what: &str,
    mut next: impl FnMut() -> Option<&'t [u8]>,
) -> Result<Scalar> {
    macro_rules! fill {
        ($var:ident, $conv:expr) => {{
            // Grown as values arrive, so a count that lies costs nothing.
            let mut v = Vec::with_capacity(count.min(4096));
            for i in 0..count {
                let tok = next().ok_or_else(|| {
                    VtkError::Truncated(format!("{what}: {i} of {count} values present"))
                })?;
                let s = std::str::from_utf8(tok).ok();
                let parsed = s.and_then($conv).ok_or_else(|| {
                    VtkError::Invalid(format!(
                        "{what}: value {i} `{}` is not a valid number for its type",
                        String::from_utf8_lossy(&tok[..tok.len().min(40)])
                    ))
                })?;
                v.push(parsed);
            }
            Scalar::$var(v)
        }};
    }
    Ok(match elem {
        Elem::U8 => fill!(U8, |s: &str| int(s).map(|x| x as u8)),
        Elem::I8 => fill!(I8, |s: &str| int(s).map(|x| x as i8)),
        Elem::U16 => fill!(U16, |s: &str| int(s).and_then(|x| u16::try_from(x).ok())),
        Elem::I16 => fill!(I16, |s: &str| int(s).and_then(|x| i16::try_from(x).ok())),
        Elem::U32 => fill!(U32, |s: &str| int(s).and_then(|x| u32::try_from(x).ok())),
        Elem::I32 => fill!(I32, |s: &str| int(s).and_then(|x| i32::try_from(x).ok())),
        Elem::U64 => fill!(U64, |s: &str| int(s).and_then(|x| u64::try_from(x).ok())),
        Elem::I64 => fill!(I64, |s: &str| int(s).and_then(|x| i64::try_from(x).ok())),
        Elem::F32 => fill!(F32, |s: &str| s.parse::<f32>().ok()),
        Elem::F64 => fill!(F64, |s: &str| s.parse::<f64>().ok()),
    })
}

/// An integer token; a float token is accepted when it is a whole number.
fn int(s: &str) -> Option<i128> {
    if let Ok(v) = s.parse::<i128>() {
        return Some(v);
    }
    let f = s.parse::<f64>().ok()?;
    (f.is_finite() && f.fract() == 0.0 && f.abs() < 1.9e19).then_some(f as i128)
}

/// Points and cells of an inclusive extent; checks each axis is non-empty
/// and the counts do not overflow.
pub(super) fn grid_counts(extent: &[i64; 6]) -> Result<([u32; 3], u64, u64)> {
    let mut dims = [0u32; 3];
    for a in 0..3 {
        let (lo, hi) = (extent[2 * a], extent[2 * a + 1]);
        let d = i128::from(hi) - i128::from(lo) + 1;
        if d < 1 {
            return Err(VtkError::Invalid(format!(
                "empty extent {lo}..{hi} on axis {a}"
            )));
        }
        dims[a] = u32::try_from(d)
            .map_err(|_| VtkError::Invalid(format!("extent {lo}..{hi} on axis {a} is too long")))?;
    }
    let big = |what: &str| VtkError::TooLarge {
        what: what.into(),
        needed: u64::MAX,
        cap: u64::MAX,
    };
    let mut points = 1u64;
    let mut cells = 1u64;
    for d in dims {
        points = points
            .checked_mul(u64::from(d))
            .ok_or_else(|| big("point count"))?;
        cells = cells
            .checked_mul(u64::from(d.saturating_sub(1).max(1)))
            .ok_or_else(|| big("cell count"))?;
    }
    Ok((dims, points, cells))
}

/// Bytes for `tuples × comps` elements of `size`, checked.
pub(super) fn array_bytes(tuples: u64, comps: u32, size: u64, what: &str) -> Result<u64> {
    tuples
        .checked_mul(u64::from(comps))
        .and_then(|n| n.checked_mul(size))
        .ok_or_else(|| VtkError::TooLarge {
            what: what.into(),
            needed: u64::MAX,
            cap: u64::MAX,
        })
}

/// An f64 triple or matrix from text numbers; all must be finite.
pub(super) fn finite_floats<const N: usize>(tokens: &[&[u8]], what: &str) -> Result<[f64; N]> {
    let bad = || VtkError::Invalid(format!("{what} needs {N} finite numbers"));
    if tokens.len() != N {
        return Err(bad());
    }
    let mut out = [0.0; N];
    for (o, t) in out.iter_mut().zip(tokens) {
        let v: f64 = std::str::from_utf8(t)
            .ok()
            .and_then(|s| s.parse().ok())
            .ok_or_else(bad)?;
        if !v.is_finite() {
            return Err(bad());
        }
        *o = v;
    }
    Ok(out)
}

/// Legacy colour bytes from floats: VTK's `(unsigned char)(255·v + 0.5)`,
/// clamped where that cast would be undefined.
pub(super) fn unit_to_u8(v: f32) -> u8 {
    let x = 255.0 * f64::from(v) + 0.5;
    if x.is_nan() {
        0
    } else {
        x.clamp(0.0, 255.0) as u8
    }
}

pub(super) const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

pub(super) fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

pub(super) fn invalid(m: impl Into<String>) -> VtkError {
    VtkError::Invalid(m.into())
}

pub(super) fn truncated(m: impl Into<String>) -> VtkError {
    VtkError::Truncated(m.into())
}

/// A size that does not fit in 64 bits or in memory at all.
pub(super) fn too_big(what: &str) -> VtkError {
    VtkError::TooLarge {
        what: what.to_string(),
        needed: u64::MAX,
        cap: u64::MAX,
    }
}
