//! Scalar element types of the medical formats (NRRD, MetaImage, NIfTI) and
//! the pieces of payload handling they share: decoding bytes of any of those
//! types into [`Samples`], ASCII and hex payloads, picking one volume of a
//! time series, and finding a detached data file.
//!
//! It sits in the NRRD module because NRRD names the widest set of types; the
//! MetaImage and NIfTI loaders use it from here. The volume model has no
//! 32- or 64-bit integers and no doubles, so those are held as f32, with a
//! warning saying what precision that keeps.

use super::super::{FormatError, Result};
use crate::volume::{SampleType, Samples};
use std::path::{Path, PathBuf};

/// One stored scalar type, as a file names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Elem {
    /// Signed 8-bit.
    I8,
    /// Unsigned 8-bit.
    U8,
    /// Signed 16-bit.
    I16,
    /// Unsigned 16-bit.
    U16,
    /// Signed 32-bit.
    I32,
    /// Unsigned 32-bit.
    U32,
    /// Signed 64-bit.
    I64,
    /// Unsigned 64-bit.
    U64,
    /// IEEE single.
    F32,
    /// IEEE double.
    F64,
}

impl Elem {
    /// Bytes per element in the file.
    pub const fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::I64 | Self::U64 | Self::F64 => 8,
        }
    }

    /// A short name for messages ("int16", "float64").
    pub const fn name(self) -> &'static str {
        match self {
            Self::I8 => "int8",
            Self::U8 => "uint8",
            Self::I16 => "int16",
            Self::U16 => "uint16",
            Self::I32 => "int32",
            Self::U32 => "uint32",
            Self::I64 => "int64",
            Self::U64 => "uint64",
            Self::F32 => "float32",
            Self::F64 => "float64",
        }
    }

    /// True for the two float types.
    pub const fn is_float(self) -> bool {
        matches!(self, Self::F32 | Self::F64)
    }

    /// The sample type the volume holds this element as.
    pub const fn stored_as(self) -> SampleType {
        match self {
            Self::I8 => SampleType::I8,
            Self::U8 => SampleType::U8,
            Self::I16 => SampleType::I16,
            Self::U16 => SampleType::U16,
            _ => SampleType::F32,
        }
    }

    /// What is lost by holding this element as [`Elem::stored_as`], if
    /// anything.
    pub fn widening_warning(self) -> Option<String> {
        match self {
            Self::I32 | Self::U32 | Self::I64 | Self::U64 => Some(format!(
                "{} samples are held as f32, which is exact only up to 16777216 (2^24) in magnitude",
                self.name()
            )),
            Self::F64 => Some(
                "float64 samples are held as f32 (about 7 significant digits, range ±3.4e38)"
                    .into(),
            ),
            _ => None,
        }
    }

    /// Element `c` (exactly [`Elem::size`] bytes) as f64.
    #[inline]
    fn value(self, c: &[u8], be: bool) -> f64 {
        macro_rules! rd {
            ($t:ty) => {{
                let mut a = [0u8; std::mem::size_of::<$t>()];
                a.copy_from_slice(c);
                if be {
                    <$t>::from_be_bytes(a) as f64
                } else {
                    <$t>::from_le_bytes(a) as f64
                }
            }};
        }
        match self {
            Self::I8 => c[0] as i8 as f64,
            Self::U8 => c[0] as f64,
            Self::I16 => rd!(i16),
            Self::U16 => rd!(u16),
            Self::I32 => rd!(i32),
            Self::U32 => rd!(u32),
            Self::I64 => rd!(i64),
            Self::U64 => rd!(u64),
            Self::F32 => rd!(f32),
            Self::F64 => rd!(f64),
        }
    }

    /// Decode whole elements of `bytes` (a trailing partial element is
    /// ignored; callers have checked the length) as [`Elem::stored_as`].
    pub fn decode(self, bytes: &[u8], big_endian: bool) -> Samples {
        let n = self.size();
        let whole = &bytes[..bytes.len() / n * n];
        match self {
            Self::I8 | Self::U8 | Self::I16 | Self::U16 | Self::F32 => {
                Samples::from_bytes(self.stored_as(), whole, big_endian)
            }
            _ => Samples::F32(
                whole
                    .chunks_exact(n)
                    .map(|c| self.value(c, big_endian) as f32)
                    .collect(),
            ),
        }
    }

    /// The sample type whose in-memory bytes are this element's stored
    /// little-endian bytes (so samples can view a mapped file), if any.
    pub fn mappable(self) -> Option<SampleType> {
        match self {
            Self::I8 | Self::U8 | Self::I16 | Self::U16 | Self::F32 => Some(self.stored_as()),
            _ => None,
        }
    }

    /// Decode as f32 physical values `slope · x + inter`.
    pub fn decode_scaled(self, bytes: &[u8], big_endian: bool, slope: f64, inter: f64) -> Samples {
        let n = self.size();
        Samples::F32(
            bytes
                .chunks_exact(n)
                .map(|c| (self.value(c, big_endian) * slope + inter) as f32)
                .collect(),
        )
    }

    /// Append `tok`, a decimal number, to `out` as little-endian bytes.
    fn push_text(self, tok: &str, out: &mut Vec<u8>) -> Result<()> {
        let bad = || {
            FormatError::invalid(format!(
                "text data: '{}' is not a {} value",
                tok.chars().take(40).collect::<String>(),
                self.name()
            ))
        };
        if self.is_float() {
            let x: f64 = parse_float(tok).ok_or_else(bad)?;
            match self {
                Self::F32 => out.extend_from_slice(&(x as f32).to_le_bytes()),
                _ => out.extend_from_slice(&x.to_le_bytes()),
            }
            return Ok(());
        }
        let x: i128 = match tok.parse::<i128>() {
            Ok(x) => x,
            Err(_) => {
                let f: f64 = tok.parse().map_err(|_| bad())?;
                if f.fract() != 0.0 || !f.is_finite() || f.abs() > 1.9e19 {
                    return Err(bad());
                }
                f as i128
            }
        };
        macro_rules! put {
            ($t:ty) => {
                out.extend_from_slice(&<$t>::try_from(x).map_err(|_| bad())?.to_le_bytes())
            };
        }
        match self {
            Self::I8 => put!(i8),
            Self::U8 => put!(u8),
            Self::I16 => put!(i16),
            Self::U16 => put!(u16),
            Self::I32 => put!(i32),
            Self::U32 => put!(u32),
            Self::I64 => put!(i64),
            _ => put!(u64),
        }
        Ok(())
    }
}

/// Parse a float as written by C, Python and Rust, with `nan`, `inf`.
pub fn parse_float(s: &str) -> Option<f64> {
    let t = s.trim();
    match t.to_ascii_lowercase().as_str() {
        "nan" | "-nan" | "+nan" => Some(f64::NAN),
        "inf" | "+inf" | "infinity" => Some(f64::INFINITY),
        "-inf" | "-infinity" => Some(f64::NEG_INFINITY),
        _ => t.parse().ok(),
    }
}

/// Parse `count` numbers of type `elem` from text (separated by white space
/// or commas) into little-endian bytes. Extra text after them is ignored.
pub fn parse_text(elem: Elem, text: &[u8], count: u64) -> Result<Vec<u8>> {
    let bytes = count
        .checked_mul(elem.size() as u64)
        .ok_or_else(|| FormatError::invalid("text data: value count overflows"))?;
    let mut out = Vec::with_capacity(bytes.min(1 << 28) as usize);
    let mut n = 0u64;
    for tok in text
        .split(|b| b.is_ascii_whitespace() || *b == b',')
        .filter(|t| !t.is_empty())
    {
        if n == count {
            break;
        }
        let tok = std::str::from_utf8(tok)
            .map_err(|_| FormatError::invalid("text data holds bytes that are not text"))?;
        elem.push_text(tok, &mut out)?;
        n += 1;
    }
    if n < count {
        return Err(FormatError::invalid(format!(
            "text data holds {n} values; the header says {count}"
        )));
    }
    Ok(out)
}

/// Parse hex digit pairs (white space ignored) into exactly `len` bytes.
pub fn parse_hex(text: &[u8], len: u64) -> Result<Vec<u8>> {
    let mut out = Vec::with_capacity(len.min(1 << 28) as usize);
    let mut hi: Option<u8> = None;
    for &b in text {
        if out.len() as u64 == len {
            break;
        }
        if b.is_ascii_whitespace() {
            continue;
        }
        let d = (b as char).to_digit(16).ok_or_else(|| {
            FormatError::invalid(format!("hex data: byte 0x{b:02x} is not a hex digit"))
        })? as u8;
        match hi.take() {
            None => hi = Some(d),
            Some(h) => out.push(h << 4 | d),
        }
    }
    if (out.len() as u64) < len {
        return Err(FormatError::Truncated {
            what: "hex data".into(),
            expected: len,
            actual: out.len() as u64,
        });
    }
    Ok(out)
}

/// Check `frame` against the number of volumes of a time series, and say
/// which one is shown when there is more than one.
pub fn pick_frame(
    ndim: usize,
    frames: u64,
    frame: usize,
    warnings: &mut Vec<String>,
) -> Result<u64> {
    let f = frame as u64;
    if f >= frames {
        return Err(FormatError::invalid(format!(
            "--frame {frame} is out of range: the file has {frames} volume{} (0 to {})",
            if frames == 1 { "" } else { "s" },
            frames.saturating_sub(1)
        )));
    }
    if frames > 1 {
        warnings.push(format!(
            "{ndim}D file with {frames} volumes; showing volume {f} (choose with --frame)"
        ));
    }
    Ok(f)
}

/// The file a header names for its data: absolute names as they are,
/// relative ones beside the header.
pub fn data_path(header: &Path, name: &str) -> PathBuf {
    let p = Path::new(name);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        header.parent().unwrap_or(Path::new(".")).join(p)
    }
}

/// The detached data file `name` a header at `header` names, with I/O
/// errors naming it: mapped without being read from `map_min` bytes on
/// when its bytes can be the samples (`mappable`), else read (NRRD and
/// MetaImage both).
pub fn open_data_file(
    header: &Path,
    name: &str,
    mappable: bool,
    map_min: u64,
) -> Result<super::super::io::FileBytes> {
    let min = if mappable { map_min } else { u64::MAX };
    super::super::io::map_named_lazy(&data_path(header, name), min)
}

/// Skip `lines` newline-terminated lines at the start of `data`.
pub fn skip_lines(data: &[u8], lines: u64) -> Result<&[u8]> {
    let mut rest = data;
    for n in 0..lines {
        match rest.iter().position(|&b| b == b'\n') {
            Some(p) => rest = &rest[p + 1..],
            None => {
                return Err(FormatError::invalid(format!(
                    "line skip {lines}: the data holds only {n} lines"
                )))
            }
        }
    }
    Ok(rest)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wide_types_become_f32() {
        let b = [1i32.to_be_bytes(), (-70000i32).to_be_bytes()].concat();
        assert_eq!(
            Elem::I32.decode(&b, true),
            Samples::F32(vec![1.0, -70000.0].into())
        );
        let d = [0.5f64.to_le_bytes(), 1e300f64.to_le_bytes()].concat();
        let Samples::F32(v) = Elem::F64.decode(&d, false) else {
            panic!("not f32")
        };
        assert_eq!(v[0], 0.5);
        assert!(v[1].is_infinite());
        assert!(Elem::U64.widening_warning().is_some());
        assert!(Elem::U16.widening_warning().is_none());
    }

    #[test]
    fn text_and_hex_payloads() {
        let b = parse_text(Elem::I16, b" 1, -2\n300 9", 3).unwrap();
        assert_eq!(
            Elem::I16.decode(&b, false),
            Samples::I16(vec![1, -2, 300].into())
        );
        assert!(parse_text(Elem::U8, b"1 256", 2).is_err());
        assert!(parse_text(Elem::U8, b"1 2", 3).is_err());
        assert!(parse_text(Elem::U8, b"1 x", 2).is_err());
        let f = parse_text(Elem::F32, b"nan 2.5", 2).unwrap();
        assert!(f32::from_le_bytes(f[..4].try_into().unwrap()).is_nan());
        assert_eq!(parse_hex(b"0a ff\n10", 3).unwrap(), vec![10, 255, 16]);
        assert!(matches!(
            parse_hex(b"0a f", 2),
            Err(FormatError::Truncated { .. })
        ));
        assert!(parse_hex(b"zz", 1).is_err());
    }

    #[test]
    fn frames_are_checked() {
        let mut w = Vec::new();
        assert_eq!(pick_frame(4, 3, 2, &mut w).unwrap(), 2);
        assert_eq!(
            w,
            ["4D file with 3 volumes; showing volume 2 (choose with --frame)"]
        );
        assert!(pick_frame(4, 3, 3, &mut w).is_err());
        let mut w = Vec::new();
        pick_frame(3, 1, 0, &mut w).unwrap();
        assert!(w.is_empty());
    }
}
