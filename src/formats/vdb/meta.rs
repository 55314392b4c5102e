//! OpenVDB metadata maps (`MetaMap::readMeta`): the file's and each grid's key/value pairs.
//!
//! Every entry carries its own byte size, so entries of unknown type (such as the
//! `__delayedload` table newer writers add) are skipped safely; known types are rendered as
//! text for display, in the style OpenVDB's own `str()` uses for strings, numbers and vectors.

use super::bytes::Reader;
use super::parse::VdbError;

/// Reads a metadata map: a `u32` count, then name, type name, byte size and value per entry.
pub(super) fn read_meta(r: &mut Reader) -> Result<Vec<(String, String)>, VdbError> {
    let count = r.u32("metadata count")?;
    let mut out = Vec::new();
    for _ in 0..count {
        let name = r.string("metadata name")?;
        let type_name = r.string("metadata type")?;
        let size = r.u32("metadata size")? as usize;
        let raw = r.take(size, "metadata value")?;
        out.push((name, render(&type_name, raw)));
    }
    Ok(out)
}

/// Looks up a metadata value by name.
pub(super) fn get<'m>(meta: &'m [(String, String)], key: &str) -> Option<&'m str> {
    meta.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
}

/// Text for one value of the named type; unknown or malformed values are described instead.
fn render(type_name: &str, raw: &[u8]) -> String {
    let scalars = |size: usize, n: usize| -> Option<Vec<String>> {
        if raw.len() != size * n {
            return None;
        }
        Some(
            raw.chunks_exact(size)
                .map(|b| scalar(type_name, b))
                .collect(),
        )
    };
    let parts = match type_name {
        "string" => return String::from_utf8_lossy(raw).into_owned(),
        "bool" => return (raw.first().copied().unwrap_or(0) != 0).to_string(),
        "int32" | "float" => scalars(4, 1),
        "int64" | "double" => scalars(8, 1),
        "vec2i" | "vec2s" => scalars(4, 2),
        "vec2d" => scalars(8, 2),
        "vec3i" | "vec3s" => scalars(4, 3),
        "vec3d" => scalars(8, 3),
        "vec4i" | "vec4s" => scalars(4, 4),
        "vec4d" => scalars(8, 4),
        "mat4s" => scalars(4, 16),
        "mat4d" => scalars(8, 16),
        _ => None,
    };
    match parts {
        Some(p) if p.len() == 1 => p[0].clone(),
        Some(p) if p.len() == 16 => {
            let rows: Vec<String> = p.chunks(4).map(|r| format!("[{}]", r.join(", "))).collect();
            format!("[{}]", rows.join(", "))
        }
        Some(p) => format!("[{}]", p.join(", ")),
        None => format!("<{type_name}, {} bytes>", raw.len()),
    }
}

/// One scalar of a vector or matrix type, chosen by the type name's element letter.
fn scalar(type_name: &str, b: &[u8]) -> String {
    let int = type_name.ends_with('i') || type_name.starts_with("int");
    match (b.len(), int) {
        (4, true) => i32::from_le_bytes([b[0], b[1], b[2], b[3]]).to_string(),
        (4, false) => f32::from_le_bytes([b[0], b[1], b[2], b[3]]).to_string(),
        (8, true) => i64::from_le_bytes(b.try_into().unwrap_or([0; 8])).to_string(),
        (8, false) => f64::from_le_bytes(b.try_into().unwrap_or([0; 8])).to_string(),
        _ => String::new(),
    }
}
