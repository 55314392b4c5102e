//! Which files a DICOM load reads: a file that looks like DICOM, and the
//! folder walk (bounded in depth and count) that finds them.

use super::super::{FormatError, Result};
use std::path::{Path, PathBuf};

/// Folders deeper than this below the one given are not searched.
const MAX_DEPTH: usize = 4;
/// More files than this in one folder tree is refused, not scanned.
const MAX_FILES: usize = 100_000;

/// True when a file looks like DICOM: a .dcm/.dicom name, or "DICM" at
/// byte 128 (files named for another format are not opened). DICOMDIR
/// index files are not images and are left out.
pub fn is_dicom_file(path: &Path) -> bool {
    if path
        .file_name()
        .is_some_and(|n| n.eq_ignore_ascii_case("DICOMDIR"))
    {
        return false;
    }
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("dcm") || e.eq_ignore_ascii_case("dicom"))
    {
        return true;
    }
    // Files of the other formats a volume folder holds are not opened.
    const OTHERS: [&str; 16] = [
        "png", "exr", "tif", "tiff", "jpg", "jpeg", "bmp", "raw", "nrrd", "nhdr", "nii", "gz",
        "mha", "mhd", "dds", "ktx2",
    ];
    if path
        .extension()
        .is_some_and(|e| OTHERS.iter().any(|o| e.eq_ignore_ascii_case(o)))
    {
        return false;
    }
    super::super::io::read_head(path, 4096)
        .map(|h| h.get(128..132) == Some(b"DICM") || super::bare::sniff(&h))
        .unwrap_or(false)
}

/// The DICOM files in a folder and its subfolders (a few levels down, as
/// exported from a CD or PACS), sorted by path. Hidden entries and links to
/// folders are skipped.
pub fn collect_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let mut seen = 0usize;
    walk(dir, 0, &mut out, &mut seen)?;
    out.sort();
    Ok(out)
}

fn walk(dir: &Path, depth: usize, out: &mut Vec<PathBuf>, seen: &mut usize) -> Result<()> {
    let mut entries: Vec<_> = std::fs::read_dir(dir)?.filter_map(|e| e.ok()).collect();
    entries.sort_by_key(|e| e.file_name());
    for e in entries {
        if e.file_name().to_string_lossy().starts_with('.') {
            continue;
        }
        let Ok(ft) = e.file_type() else { continue };
        let p = e.path();
        if ft.is_dir() {
            if depth < MAX_DEPTH {
                walk(&p, depth + 1, out, seen)?;
            }
        } else if p.is_file() {
            *seen += 1;
            if *seen > MAX_FILES {
                return Err(FormatError::invalid(format!(
                    "more than {MAX_FILES} files below {}: pick the series folder itself",
                    dir.display()
                )));
            }
            if is_dicom_file(&p) {
                out.push(p);
            }
        }
    }
    Ok(())
}

/// True when a folder (or a subfolder, a few levels down) holds a DICOM file.
pub fn dir_has_dicom(dir: &Path) -> bool {
    fn any(dir: &Path, depth: usize, budget: &mut usize) -> bool {
        let Ok(rd) = std::fs::read_dir(dir) else {
            return false;
        };
        let mut subdirs = Vec::new();
        for e in rd.filter_map(|e| e.ok()) {
            if *budget == 0 {
                return false;
            }
            *budget -= 1;
            if e.file_name().to_string_lossy().starts_with('.') {
                continue;
            }
            let Ok(ft) = e.file_type() else { continue };
            let p = e.path();
            if ft.is_dir() {
                subdirs.push(p);
            } else if p.is_file() && is_dicom_file(&p) {
                return true;
            }
        }
        depth < MAX_DEPTH && subdirs.iter().any(|d| any(d, depth + 1, budget))
    }
    let mut budget = 10_000;
    any(dir, 0, &mut budget)
}

/// Files given, with folders among them replaced by the DICOM files in them.
pub(super) fn expand(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            out.extend(collect_files(p)?);
        } else {
            out.push(p.clone());
        }
    }
    out.sort();
    out.dedup();
    Ok(out)
}
