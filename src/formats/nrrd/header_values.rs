//! The value syntax of NRRD header fields: type names, space names and
//! vectors such as `(1,0,0)`.

use super::super::elements::{parse_float, Elem};
use super::clip;
use crate::formats::{FormatError, Result};

/// The element type of a NRRD `type` name (every spelling the format
/// defines).
pub fn parse_type(v: &str) -> Result<Elem> {
    let t = v.split_whitespace().collect::<Vec<_>>().join(" ");
    Ok(match t.as_str() {
        "signed char" | "int8" | "int8_t" => Elem::I8,
        "uchar" | "unsigned char" | "uint8" | "uint8_t" => Elem::U8,
        "short" | "short int" | "signed short" | "signed short int" | "int16" | "int16_t" => {
            Elem::I16
        }
        "ushort" | "unsigned short" | "unsigned short int" | "uint16" | "uint16_t" => Elem::U16,
        "int" | "signed int" | "int32" | "int32_t" => Elem::I32,
        "uint" | "unsigned int" | "uint32" | "uint32_t" => Elem::U32,
        "longlong"
        | "long long"
        | "long long int"
        | "signed long long"
        | "signed long long int"
        | "int64"
        | "int64_t" => Elem::I64,
        "ulonglong" | "unsigned long long" | "unsigned long long int" | "uint64" | "uint64_t" => {
            Elem::U64
        }
        "float" => Elem::F32,
        "double" => Elem::F64,
        "block" => return Err(FormatError::Unsupported("the NRRD 'block' type".into())),
        _ => {
            return Err(FormatError::Unsupported(format!(
                "the NRRD type '{}'",
                clip(v)
            )))
        }
    })
}

/// World-space dimension of a named NRRD space.
pub(super) fn space_dimension(name: &str) -> Option<usize> {
    Some(match name.to_ascii_lowercase().as_str() {
        "right-anterior-superior"
        | "ras"
        | "left-anterior-superior"
        | "las"
        | "left-posterior-superior"
        | "lps"
        | "scanner-xyz"
        | "3d-right-handed"
        | "3d-left-handed" => 3,
        "right-anterior-superior-time"
        | "rast"
        | "left-anterior-superior-time"
        | "last"
        | "left-posterior-superior-time"
        | "lpst"
        | "scanner-xyz-time"
        | "3d-right-handed-time"
        | "3d-left-handed-time" => 4,
        _ => return None,
    })
}

/// Split `(1,0,0) none (0, 1, 0)` into `(1,0,0)`, `none`, `(0, 1, 0)`.
pub(super) fn vector_tokens(v: &str) -> std::result::Result<Vec<&str>, String> {
    let mut out = Vec::new();
    let b = v.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_whitespace() {
            i += 1;
        } else if b[i] == b'(' {
            let end = v[i..]
                .find(')')
                .ok_or_else(|| "a '(' has no ')'".to_string())?;
            out.push(&v[i..i + end + 1]);
            i += end + 1;
        } else {
            let end = v[i..]
                .find(|c: char| c.is_ascii_whitespace())
                .map_or(v.len(), |e| i + e);
            out.push(&v[i..end]);
            i = end;
        }
    }
    Ok(out)
}

/// Parse `(1.5,0,-2)`.
pub(super) fn parse_vector(t: &str) -> std::result::Result<Vec<f64>, String> {
    let inner = t
        .strip_prefix('(')
        .and_then(|s| s.strip_suffix(')'))
        .ok_or_else(|| format!("'{}' is not a vector like (1,0,0)", clip(t)))?;
    inner
        .split(',')
        .map(|c| parse_float(c).filter(|x| x.is_finite()))
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| {
            format!(
                "'{}' holds a component that is not a finite number",
                clip(t)
            )
        })
}
