//! Writer selection and atomic output. Every single-file writer produces
//! bytes; this module puts them in place with temp-file-then-rename, so an
//! interrupted write never leaves a half file under the target name.

use super::{
    atlas, dds, ktx2, metaimage, nrrd, raw, stack, AtlasLayout, FileError, FormatError, Result,
};
use crate::volume::{BcFormat, Volume};
use std::io::Write;
use std::path::Path;

/// How to write a volume.
#[derive(Debug, Clone, Default)]
pub struct SaveOptions {
    /// Writer name (see [`writer_names`]); None picks by extension.
    pub format: Option<String>,
    /// Compress where the format can (NRRD gzip, KTX2 zstd, MetaImage zlib).
    pub compress: bool,
    /// Block-compress DDS output with this format (BC1-BC5).
    pub bc: Option<BcFormat>,
    /// Write PNG/EXR as a slice atlas with this layout, not as a stack.
    pub atlas: Option<AtlasLayout>,
}

/// Writer names accepted by `--format`.
pub fn writer_names() -> &'static [&'static str] {
    &[
        "raw",
        "nrrd",
        "mha",
        "dds",
        "ktx2",
        "png",
        "exr",
        "atlas-png",
        "atlas-exr",
    ]
}

/// Write `v` to `path`.
pub fn save(v: &Volume, path: &Path, o: &SaveOptions) -> std::result::Result<(), FileError> {
    save_inner(v, path, o).map_err(|e| e.at(path))
}

fn pick(path: &Path, o: &SaveOptions) -> Result<String> {
    if let Some(f) = &o.format {
        return Ok(f.to_ascii_lowercase());
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    Ok(match ext.as_str() {
        "raw" | "nrrd" | "dds" | "ktx2" | "mha" => ext,
        "png" | "exr" if o.atlas.is_some() => format!("atlas-{ext}"),
        "png" | "exr" => ext,
        "" => {
            return Err(FormatError::invalid(
                "no extension to pick a writer by: give --format (raw, nrrd, mha, dds, ktx2, png, exr, atlas-png, atlas-exr)",
            ))
        }
        _ => return Err(FormatError::Unsupported(format!("writing .{ext} files"))),
    })
}

fn save_inner(v: &Volume, path: &Path, o: &SaveOptions) -> Result<()> {
    let fmt = pick(path, o)?;
    let bytes = match fmt.as_str() {
        "raw" => raw::encode(v),
        "nrrd" => nrrd::encode(v, o.compress)?,
        "mha" => metaimage::encode(v, o.compress)?,
        "dds" => dds::encode(v, o.bc)?,
        "ktx2" => ktx2::encode(v, o.compress)?,
        "atlas-png" | "atlas-exr" => {
            let layout = o.atlas.unwrap_or_else(|| atlas::square_layout(v.dims().d));
            atlas::encode(v, &layout, fmt == "atlas-exr")?
        }
        "png" | "exr" => return stack::write_stack(v, path, fmt == "exr"),
        other => return Err(FormatError::Unsupported(format!("the writer '{other}'"))),
    };
    write_atomic(path, &bytes)
}

/// Write bytes to `path` through a temporary file in the same folder and a
/// rename, so readers see either the old file or the whole new one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".volscope-")
        .suffix(".part")
        .tempfile_in(dir)?;
    tmp.write_all(bytes)?;
    // A temp file is created 0600; give the result the mode a plain write
    // would (the old file's, or 0644).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(path).map_or(0o644, |m| m.permissions().mode() & 0o7777);
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(mode))?;
    }
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| FormatError::Io(e.error))?;
    Ok(())
}
