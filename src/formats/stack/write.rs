//! Writing a volume as one PNG or EXR image per slice.
//!
//! Where the slices go:
//! - a path ending in `.png` or `.exr` names the files: `out/vol.png` writes
//!   `out/vol_0000.png`, `out/vol_0001.png`, … beside each other in `out/`;
//! - any other path is a folder to create, holding `slice_0000.png`, ….
//!
//! Numbers have at least four digits (more when the volume is deeper), so
//! the files sort the same by name and by number, and loading any one of
//! them (or the folder) loads the whole stack.
//!
//! Writing is atomic: every slice is first written into a temporary folder
//! beside the target, and only when all are written is the folder renamed
//! into place, so a failure midway leaves nothing under the target name.
//! With the `vol.png` form the finished files are then moved next to it one
//! by one (a failure while encoding leaves that folder as it was). An existing target folder
//! is replaced only when it is empty or holds nothing but an earlier stack
//! (`slice_NNNN.png/.exr` files); otherwise writing stops with an error, so
//! a mistyped path never deletes unrelated files. With the `vol.png` form,
//! numbered files `vol_NNNN.png` left from an earlier, deeper stack are
//! removed, since they would otherwise load as part of the new one.

use super::{exr, png, sequence, Shape};
use crate::formats::{FormatError, Result};
use crate::volume::Volume;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Write `v` (level 0) as a stack of PNG images, or EXR images when `exr`.
/// PNG takes u8 and u16 samples (8- and 16-bit; 1–4 channels as grey,
/// grey+alpha, RGB, RGBA); other types fail with
/// [`FormatError::Unsupported`]. EXR keeps f16 and f32 and writes integers as
/// f32 of their normalized value. See the module docs for file naming and
/// atomicity.
pub fn write_stack(v: &Volume, path: &Path, exr: bool) -> Result<()> {
    let d = v.dims();
    let shape = Shape {
        w: d.w,
        h: d.h,
        channels: v.channels,
        ty: v.sample_type(),
    };
    if !exr {
        png::check_encodable(&shape)?;
    }
    let ext = if exr { "exr" } else { "png" };
    match target(path, d.d)? {
        Target::Beside {
            dir,
            prefix,
            digits,
        } => {
            std::fs::create_dir_all(&dir)?;
            write_beside(v, &shape, &dir, &prefix, ext, digits, exr)
        }
        Target::Folder { digits } => write_folder(v, &shape, path, ext, digits, exr),
    }
}

/// Where a stack asked for at `path` goes (see the module docs).
enum Target {
    /// Numbered files `{prefix}{NNNN}.{ext}` in `dir`.
    Beside {
        dir: PathBuf,
        prefix: String,
        digits: usize,
    },
    /// `slice_NNNN.{ext}` in the folder `path`.
    Folder { digits: usize },
}

/// The numbering a stack at `path` of `depth` slices uses: a `%0Nd` (or
/// `%d`) in the file name says where the number goes and its least width;
/// `vol.png` numbers `vol_NNNN.png`; another path is a folder.
fn target(path: &Path, depth: u32) -> Result<Target> {
    let need = depth.saturating_sub(1).to_string().len().max(4);
    let has_image_ext = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png") || e.eq_ignore_ascii_case("exr"));
    if !has_image_ext {
        return Ok(Target::Folder { digits: need });
    }
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .filter(|s| !s.is_empty())
        .ok_or_else(|| FormatError::invalid("the output file name has no stem to number"))?;
    let (prefix, digits) = match number_pattern(stem) {
        Some((prefix, width)) => (prefix.to_string(), width.max(need)),
        None => (format!("{stem}_"), need),
    };
    Ok(Target::Beside {
        dir: parent_of(path),
        prefix,
        digits,
    })
}

/// Whether `path` asks for numbered slices by a `%0Nd` or `%d` in its name.
pub fn is_numbered(path: &Path) -> bool {
    path.file_stem()
        .and_then(|s| s.to_str())
        .is_some_and(|s| number_pattern(s).is_some())
}

/// `m_%04d` → (`m_`, 4); the pattern must end the stem.
fn number_pattern(stem: &str) -> Option<(&str, usize)> {
    let (prefix, rest) = stem.rsplit_once('%')?;
    let width = rest.strip_suffix('d')?;
    let width = if width.is_empty() {
        0
    } else {
        width.trim_start_matches('0').parse().ok()?
    };
    Some((prefix, width))
}

/// The file slice `k` of a `depth`-slice stack asked for at `path` is
/// written to, so a command can say exactly what it wrote.
pub fn slice_path(path: &Path, depth: u32, k: u32, exr: bool) -> Result<PathBuf> {
    let ext = if exr { "exr" } else { "png" };
    Ok(match target(path, depth)? {
        Target::Beside { prefix, digits, .. } => {
            path.with_file_name(slice_name(&prefix, k, digits, ext))
        }
        Target::Folder { digits } => path.join(slice_name("slice_", k, digits, ext)),
    })
}

fn parent_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

fn slice_name(prefix: &str, k: u32, digits: usize, ext: &str) -> String {
    format!("{prefix}{k:0digits$}.{ext}")
}

/// Encode every slice into `dir`, in parallel.
fn write_slices(
    v: &Volume,
    shape: &Shape,
    dir: &Path,
    prefix: &str,
    ext: &str,
    digits: usize,
    exr: bool,
) -> Result<Vec<String>> {
    let n = shape
        .samples()
        .ok_or_else(|| FormatError::invalid("slice size overflows"))?;
    let size = shape.ty.size();
    let data = v.data();
    let bytes = data.as_bytes();
    let recipe = v.recipe.as_ref().map(|r| r.to_json());
    let texts: Vec<(&str, &str)> = recipe
        .as_deref()
        .map(|r| (crate::volume::recipe::KEY, r))
        .into_iter()
        .collect();
    (0..v.dims().d)
        .into_par_iter()
        .map(|k| {
            let start = k as usize * n;
            let encoded = if exr {
                exr::encode(shape, data, start, v.normalized, &texts)?
            } else {
                let b = bytes
                    .get(start * size..(start + n) * size)
                    .ok_or_else(|| FormatError::invalid("volume data shorter than its size"))?;
                png::encode_with_text(shape, b, &texts)?
            };
            let name = slice_name(prefix, k, digits, ext);
            std::fs::write(dir.join(&name), encoded)?;
            Ok(name)
        })
        .collect()
}

fn temp_dir_in(dir: &Path) -> Result<tempfile::TempDir> {
    Ok(tempfile::Builder::new()
        .prefix(".volscope-")
        .tempdir_in(dir)?)
}

/// `out/vol.png` → `out/vol_0000.png` … written to a temporary folder in
/// `out`, then moved beside it.
fn write_beside(
    v: &Volume,
    shape: &Shape,
    dir: &Path,
    prefix: &str,
    ext: &str,
    digits: usize,
    exr: bool,
) -> Result<()> {
    let tmp = temp_dir_in(dir)?;
    let names = write_slices(v, shape, tmp.path(), prefix, ext, digits, exr)?;
    for n in &names {
        std::fs::rename(tmp.path().join(n), dir.join(n))?;
    }
    // Numbered leftovers of an earlier, deeper stack of the same name.
    let suffix = format!(".{ext}");
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let Some(name) = entry.file_name().to_str().map(str::to_owned) else {
            continue;
        };
        let stale = sequence::split_number(&name)
            .is_some_and(|s| s.prefix == prefix && s.suffix == suffix && !names.contains(&name));
        if stale && entry.file_type()?.is_file() {
            std::fs::remove_file(entry.path())?;
        }
    }
    Ok(())
}

/// True when `dir` holds nothing, or only an earlier stack written here.
fn replaceable(dir: &Path) -> Result<bool> {
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let name = entry.file_name();
        let ours = name
            .to_str()
            .and_then(sequence::split_number)
            .is_some_and(|s| s.prefix == "slice_" && (s.suffix == ".png" || s.suffix == ".exr"));
        if !ours || !entry.file_type()?.is_file() {
            return Ok(false);
        }
    }
    Ok(true)
}

fn write_folder(
    v: &Volume,
    shape: &Shape,
    target: &Path,
    ext: &str,
    digits: usize,
    exr: bool,
) -> Result<()> {
    let parent = parent_of(target);
    let exists = match std::fs::symlink_metadata(target) {
        Ok(m) if m.is_dir() => {
            if !replaceable(target)? {
                return Err(FormatError::invalid(format!(
                    "the folder {} already exists and holds other files; remove it or choose a new folder for the slices",
                    target.display()
                )));
            }
            true
        }
        Ok(_) => {
            return Err(FormatError::invalid(format!(
                "{} exists and is not a folder; slices are written into a folder (or name a .png/.exr file to number)",
                target.display()
            )))
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => false,
        Err(e) => return Err(e.into()),
    };
    std::fs::create_dir_all(&parent)?;
    // The temporary folder becomes the output folder: give it the usual
    // permissions of a new folder (the umask applies), not tempfile's 0700.
    let mut b = tempfile::Builder::new();
    b.prefix(".volscope-");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o777));
    }
    let tmp = b.tempdir_in(&parent)?;
    write_slices(v, shape, tmp.path(), "slice_", ext, digits, exr)?;
    if exists {
        // Move the old stack aside, put the new one in place, then drop the old.
        let aside = temp_dir_in(&parent)?;
        let old = aside.path().join("old");
        std::fs::rename(target, &old)?;
        if let Err(e) = std::fs::rename(tmp.path(), target) {
            let _ = std::fs::rename(&old, target);
            return Err(e.into());
        }
    } else {
        std::fs::rename(tmp.path(), target)?;
    }
    // The temporary folder now lives on under the target name.
    let _ = tmp.keep();
    Ok(())
}
