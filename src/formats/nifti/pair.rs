//! Header/image pairs: Analyze 7.5 and NIfTI-1/NIfTI-2 `.hdr` + `.img`,
//! each file plain or gzipped (`.hdr.gz`, `.img.gz`), opened from either
//! file. The header is read from the `.hdr` and the samples from the `.img`,
//! at `vox_offset` (0 for nearly every pair), by the single-file reader's
//! rules; a missing partner is an error that names the file looked for.

use super::header::{self, Kind};
use super::{gunzip_head, load_with, GZIP_MAGIC};
use crate::formats::{io, FormatError, LoadOptions, Loader, Result};
use crate::volume::Volume;
use std::path::{Path, PathBuf};

/// Reader for `.hdr`/`.img` pairs.
pub struct PairLoader;

/// The stem and whether the name is a header or an image, by extension
/// (`.hdr`, `.img`, either with `.gz`, any case).
fn split(path: &Path) -> Option<(String, bool, bool)> {
    let name = path.file_name()?.to_str()?;
    let lower = name.to_ascii_lowercase();
    let (base, gz) = match lower.strip_suffix(".gz") {
        Some(b) => (b, true),
        None => (lower.as_str(), false),
    };
    let header = base.ends_with(".hdr");
    if !header && !base.ends_with(".img") {
        return None;
    }
    Some((name[..base.len() - 4].to_string(), header, gz))
}

/// True when the name is a pair's (`.hdr`, `.img`, either with `.gz`).
pub fn is_pair_name(path: &Path) -> bool {
    split(path).is_some()
}

/// The partner files to look for, most likely first: the same case and
/// compression as `path`, then the others.
fn partners(path: &Path, want_header: bool) -> Vec<PathBuf> {
    let Some((stem, _, gz)) = split(path) else {
        return Vec::new();
    };
    let upper = path.file_name().and_then(|n| n.to_str()).is_some_and(|n| {
        n[stem.len()..].starts_with(".HDR") || n[stem.len()..].starts_with(".IMG")
    });
    let ext = if want_header { "hdr" } else { "img" };
    let (ext, other) = if upper {
        (ext.to_ascii_uppercase(), ext.to_string())
    } else {
        (ext.to_string(), ext.to_ascii_uppercase())
    };
    let gzs = if gz { [".gz", ""] } else { ["", ".gz"] };
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut out = Vec::new();
    for e in [&ext, &other] {
        for z in gzs {
            out.push(dir.join(format!("{stem}.{e}{z}")));
        }
    }
    out
}

fn find_partner(path: &Path, want_header: bool) -> Result<PathBuf> {
    let all = partners(path, want_header);
    all.iter().find(|p| p.is_file()).cloned().ok_or_else(|| {
        FormatError::invalid(format!(
            "its {} file {} is missing (a .hdr/.img pair needs both)",
            if want_header { "header" } else { "image" },
            all.first()
                .map_or_else(String::new, |p| p.display().to_string())
        ))
    })
}

/// The first bytes of a (possibly gzipped) header file.
fn header_bytes(path: &Path) -> Result<Vec<u8>> {
    let bytes = io::map_file(path)?;
    let n = header::N2_LEN + 4;
    if bytes.starts_with(&GZIP_MAGIC) {
        gunzip_head(&bytes, n)
    } else {
        Ok(bytes[..bytes.len().min(n)].to_vec())
    }
}

impl Loader for PairLoader {
    fn name(&self) -> &'static str {
        "nifti-pair"
    }
    fn sniff(&self, head: &[u8]) -> bool {
        match header::detect(head) {
            Some((1, _)) => head.get(344..348) == Some(b"ni1\0"),
            Some((2, _)) => head.get(4..8) == Some(b"ni2\0"),
            _ => false,
        }
    }
    fn claims_name(&self, path: &Path) -> bool {
        split(path).is_some()
    }
    fn load(&self, path: &Path, opts: &LoadOptions) -> Result<Volume> {
        let Some((_, is_header, _)) = split(path) else {
            // Sniffed by its magic, but named neither .hdr nor .img.
            return Err(FormatError::invalid(
                "this is the header of a NIfTI .hdr/.img pair (magic \"ni1\" or \"ni2\"): name it .hdr, beside its .img",
            ));
        };
        let (hdr, img) = if is_header {
            let head = header_bytes(path)?;
            if header::detect(&head).is_none() {
                // Another format's .hdr (ENVI, Interfile...).
                return Err(FormatError::Incompatible("Analyze/NIfTI pair"));
            }
            (path.to_path_buf(), find_partner(path, false)?)
        } else {
            (find_partner(path, true)?, path.to_path_buf())
        };
        let head = header_bytes(&hdr)?;
        let Some((version, be)) = header::detect(&head) else {
            return Err(FormatError::invalid(format!(
                "{}: not an Analyze or NIfTI header (sizeof_hdr is not 348 or 540)",
                hdr.display()
            )));
        };
        let h = header::parse_kind(&head, version, be, Kind::Pair)
            .map_err(|e| FormatError::invalid(format!("{}: {e}", hdr.display())))?;
        let bytes = io::map_named_lazy(&img, opts.map_min)?;
        let gz = bytes.starts_with(&GZIP_MAGIC);
        let mut v = load_with(&h, &bytes, bytes.backing().filter(|_| !gz), gz, opts)?;
        v.format = match (h.analyze, version) {
            (true, _) => "analyze",
            (false, 1) => "nifti1-pair",
            _ => "nifti2-pair",
        }
        .into();
        v.metadata.push(("header file".into(), file_name(&hdr)));
        v.metadata.push(("image file".into(), file_name(&img)));
        Ok(v)
    }
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
}
