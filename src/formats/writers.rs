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
    /// Write PNG/EXR as a slice atlas with this layout (default: a
    /// near-square one, see [`atlas::square_layout`]).
    pub atlas: Option<AtlasLayout>,
    /// Write PNG/EXR as numbered slices, one image each, instead of one
    /// atlas image at the path (also asked by a `%04d` in the path).
    pub stack: bool,
}

/// Whether a PNG/EXR write of `path` makes numbered slices rather than one
/// atlas image at `path` itself.
pub fn writes_stack(path: &Path, o: &SaveOptions) -> bool {
    o.atlas.is_none() && (o.stack || stack::is_numbered(path))
}

/// The error of a writer that has no format for the volume's samples.
pub(crate) fn no_format_for(v: &Volume, writer: &str) -> FormatError {
    FormatError::Unsupported(format!(
        "writing {} channels of {} to {writer}",
        v.channels,
        v.sample_type()
    ))
}

/// Writer names accepted by `--format`.
pub fn writer_names() -> &'static [&'static str] {
    &[
        "raw",
        "nrrd",
        "mha",
        "nifti",
        "nifti-gz",
        "dds",
        "ktx2",
        "png",
        "exr",
        "atlas-png",
        "atlas-exr",
    ]
}

/// Write `v` to `path`; what the format could not keep is logged.
pub fn save(v: &Volume, path: &Path, o: &SaveOptions) -> std::result::Result<(), FileError> {
    for w in save_with_warnings(v, path, o)? {
        log::warn!("{}: {w}", path.display());
    }
    Ok(())
}

/// Write `v` to `path`, returning what the format could not keep (a
/// rotation, a frame, the spacing): never lost in silence.
pub fn save_with_warnings(
    v: &Volume,
    path: &Path,
    o: &SaveOptions,
) -> std::result::Result<Vec<String>, FileError> {
    let mut warnings = Vec::new();
    save_inner(v, path, o, &mut warnings).map_err(|e| e.at(path))?;
    Ok(warnings)
}

/// What a writer of no geometry at all drops, said once.
fn geometry_loss(v: &Volume, fmt: &str, warnings: &mut Vec<String>) {
    let g = &v.grid;
    let unit = g.spacing == [1.0; 3] && g.origin == [0.0; 3] && g.is_axis_aligned_positive();
    if !unit || g.frame != crate::volume::Frame::None {
        warnings.push(format!(
            "{fmt} keeps no geometry: the spacing, origin{} and frame {} are not written",
            if g.is_axis_aligned_positive() {
                ""
            } else {
                ", rotation"
            },
            g.frame.name()
        ));
    }
}

/// The writer [`save`] uses for `path` with `o`: `--format` or the
/// extension, a PNG/EXR as `atlas-png`/`atlas-exr` unless
/// [`writes_stack`].
pub fn writer_for(path: &Path, o: &SaveOptions) -> Result<String> {
    if let Some(f) = &o.format {
        let f = f.to_ascii_lowercase();
        // `--format png` follows the same rule as a `.png` name.
        if (f == "png" || f == "exr") && !writes_stack(path, o) {
            return Ok(format!("atlas-{f}"));
        }
        return Ok(f);
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    Ok(match ext.as_str() {
        "raw" | "nrrd" | "dds" | "ktx2" | "mha" => ext,
        "nii" => "nifti".into(),
        "gz" if path
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| n.to_ascii_lowercase().ends_with(".nii.gz")) =>
        {
            "nifti-gz".into()
        }
        "png" | "exr" if writes_stack(path, o) => ext,
        "png" | "exr" => format!("atlas-{ext}"),
        "" => {
            return Err(FormatError::invalid(
                "no extension to pick a writer by: give --format (raw, nrrd, mha, nifti, nifti-gz, dds, ktx2, png, exr, atlas-png, atlas-exr)",
            ))
        }
        _ => return Err(FormatError::Unsupported(format!("writing .{ext} files"))),
    })
}

fn save_inner(v: &Volume, path: &Path, o: &SaveOptions, warnings: &mut Vec<String>) -> Result<()> {
    let fmt = writer_for(path, o)?;
    if matches!(
        fmt.as_str(),
        "raw" | "dds" | "ktx2" | "png" | "exr" | "atlas-png" | "atlas-exr"
    ) {
        geometry_loss(v, &fmt, warnings);
    }
    let bytes = match fmt.as_str() {
        "nifti" | "nii" => super::nifti::encode(v, warnings)?,
        "nifti-gz" | "nii.gz" => {
            let raw = super::nifti::encode(v, warnings)?;
            let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
            gz.write_all(&raw)?;
            gz.finish()?
        }
        "raw" => raw::encode(v),
        "nrrd" => nrrd::encode(v, o.compress)?,
        "mha" => metaimage::encode_with(v, o.compress, warnings)?,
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
