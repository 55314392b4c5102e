//! The .nvdb file container: segments of grids, each with its codec.
//!
//! `nanovdb/util/IO.h` writes a file as one or more segments. A segment is a 16-byte
//! header (magic, version, grid count, codec), then a 176-byte `MetaData` record plus
//! the NUL-terminated name for every grid, then every grid's payload in the same
//! order, each `fileSize` bytes long. This module splits a file into those payloads
//! without decompressing anything; sizes are checked against the bytes that remain.

use super::layout::{c_string, u16_at, u32_at, u64_at, version_string, MAGIC, MAJOR_VERSION};
use super::parse::NanoVdbError;

const HEADER_SIZE: usize = 16;
const META_SIZE: usize = 176;

/// How a grid's payload is compressed (`io::Codec`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Codec {
    None,
    Zip,
    Blosc,
}

impl Codec {
    pub fn name(self) -> &'static str {
        match self {
            Codec::None => "NONE",
            Codec::Zip => "ZIP",
            Codec::Blosc => "BLOSC",
        }
    }
}

/// One grid as the file lists it: its `MetaData` record and its (still encoded) payload.
#[derive(Clone, Debug)]
pub struct FileGrid<'a> {
    pub name: String,
    pub codec: Codec,
    /// Bytes of the grid buffer once decoded.
    pub grid_size: u64,
    pub grid_type: u32,
    pub grid_class: u32,
    pub payload: &'a [u8],
}

fn invalid(msg: String) -> NanoVdbError {
    NanoVdbError::Invalid(msg)
}

/// Fails unless `bytes` at `pos` start a segment header this reader understands.
fn check_magic(bytes: &[u8], pos: usize) -> Result<(), NanoVdbError> {
    let magic = u64_at(bytes, pos, "segment magic")?;
    if magic == MAGIC {
        return Ok(());
    }
    if magic.swap_bytes() == MAGIC {
        return Err(NanoVdbError::Unsupported(
            "a big-endian NanoVDB file".into(),
        ));
    }
    let head = &bytes[pos..pos + 8];
    if head.starts_with(b"NanoVDB") {
        return Err(NanoVdbError::Unsupported(format!(
            "NanoVDB magic \"NanoVDB{}\" from another format generation; this reader reads \"NanoVDB0\"",
            char::from(head[7]).escape_default()
        )));
    }
    Err(invalid(format!("no NanoVDB segment magic at byte {pos}")))
}

/// Every grid of every segment, in file order.
pub fn grids(bytes: &[u8]) -> Result<Vec<FileGrid<'_>>, NanoVdbError> {
    if bytes.is_empty() {
        return Err(invalid("the file is empty".into()));
    }
    let mut out = Vec::new();
    let mut pos = 0usize;
    while pos < bytes.len() {
        let left = bytes.len() - pos;
        if left < HEADER_SIZE {
            return Err(invalid(format!(
                "{left} stray bytes after the last segment, at byte {pos}"
            )));
        }
        check_magic(bytes, pos)?;
        let version = u32_at(bytes, pos + 8, "segment version")?;
        if version >> 21 != MAJOR_VERSION {
            return Err(NanoVdbError::Unsupported(format!(
                "NanoVDB file format {}; this reader reads {MAJOR_VERSION}.x",
                version_string(version)
            )));
        }
        let count = usize::from(u16_at(bytes, pos + 12, "segment grid count")?);
        let codec = match u16_at(bytes, pos + 14, "segment codec")? {
            0 => Codec::None,
            1 => Codec::Zip,
            2 => Codec::Blosc,
            c => {
                return Err(NanoVdbError::Unsupported(format!(
                    "codec {c} (known: 0 NONE, 1 ZIP, 2 BLOSC)"
                )))
            }
        };
        pos += HEADER_SIZE;
        if count * META_SIZE > bytes.len().saturating_sub(pos) {
            return Err(invalid(format!(
                "segment lists {count} grids but only {} bytes follow",
                bytes.len().saturating_sub(pos)
            )));
        }
        let mut metas = Vec::with_capacity(count);
        for _ in 0..count {
            let grid_size = u64_at(bytes, pos, "grid size")?;
            let file_size = u64_at(bytes, pos + 8, "grid file size")?;
            let grid_type = u32_at(bytes, pos + 32, "grid type")?;
            let grid_class = u32_at(bytes, pos + 36, "grid class")?;
            let name_size = u32_at(bytes, pos + 136, "grid name size")? as usize;
            pos += META_SIZE;
            // The names between the records can use up the bytes the
            // record count was checked against, so `pos` may be past the end.
            if name_size > bytes.len().saturating_sub(pos) {
                return Err(invalid(format!(
                    "grid name of {name_size} bytes runs past the end at byte {pos}"
                )));
            }
            let name = c_string(bytes, pos, name_size);
            pos += name_size;
            metas.push((name, grid_size, file_size, grid_type, grid_class));
        }
        for (name, grid_size, file_size, grid_type, grid_class) in metas {
            let end = usize::try_from(file_size)
                .ok()
                .and_then(|n| pos.checked_add(n))
                .filter(|&end| end <= bytes.len())
                .ok_or_else(|| {
                    invalid(format!(
                        "grid '{name}' claims {file_size} bytes at byte {pos}, past the end ({})",
                        bytes.len()
                    ))
                })?;
            out.push(FileGrid {
                name,
                codec,
                grid_size,
                grid_type,
                grid_class,
                payload: &bytes[pos..end],
            });
            pos = end;
        }
    }
    if out.is_empty() {
        return Err(NanoVdbError::Empty("the file holds no grids".into()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A segment of two grid records whose first name uses up bytes the
    /// record count was checked against: the second record's fields up to
    /// its name size are there, its end is past the file's.
    #[test]
    fn names_that_use_up_the_records_bytes_are_refused() {
        let mut b = Vec::new();
        b.extend_from_slice(b"NanoVDB0");
        b.extend_from_slice(&((MAJOR_VERSION << 21) | (1 << 10)).to_le_bytes());
        b.extend_from_slice(&2u16.to_le_bytes()); // grids
        b.extend_from_slice(&0u16.to_le_bytes()); // codec none
        let mut meta = vec![0u8; META_SIZE];
        meta[136..140].copy_from_slice(&100u32.to_le_bytes());
        b.extend_from_slice(&meta);
        b.extend_from_slice(&[b'a'; 100]);
        let mut second = vec![0u8; 148];
        second[136..140].copy_from_slice(&4u32.to_le_bytes());
        b.extend_from_slice(&second);
        assert!(b.len() >= HEADER_SIZE + 2 * META_SIZE);
        let e = grids(&b).expect_err("a refusal").to_string();
        assert!(e.contains("runs past the end"), "{e}");
    }
}
