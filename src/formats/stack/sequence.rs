//! Which files make up a slice stack, and in what order: natural numeric
//! sorting (`slice2` before `slice10`), numbered sibling discovery
//! (`ct0007.png` finds `ct0001.png` … `ct0120.png`), and folder listing.

use super::Kind;
use crate::formats::{FormatError, Result};
use std::cmp::Ordering;
use std::path::{Path, PathBuf};

/// Compare two names the way a person counts: runs of ASCII digits compare
/// by numeric value (so `s2` < `s10`), everything else byte by byte (code
/// point order). Equal values with different zero padding (`s7`, `s007`)
/// fall back to a plain comparison, so the order is total and stable.
pub(super) fn natural_cmp(a: &str, b: &str) -> Ordering {
    let (x, y) = (a.as_bytes(), b.as_bytes());
    let (mut i, mut j) = (0, 0);
    while i < x.len() && j < y.len() {
        if x[i].is_ascii_digit() && y[j].is_ascii_digit() {
            let (ri, rj) = (digit_run(x, i), digit_run(y, j));
            let (na, nb) = (strip_zeros(&x[i..ri]), strip_zeros(&y[j..rj]));
            let ord = na.len().cmp(&nb.len()).then_with(|| na.cmp(nb));
            if ord != Ordering::Equal {
                return ord;
            }
            i = ri;
            j = rj;
        } else {
            let ord = x[i].cmp(&y[j]);
            if ord != Ordering::Equal {
                return ord;
            }
            i += 1;
            j += 1;
        }
    }
    (x.len() - i).cmp(&(y.len() - j)).then_with(|| a.cmp(b))
}

fn digit_run(s: &[u8], start: usize) -> usize {
    start + s[start..].iter().take_while(|c| c.is_ascii_digit()).count()
}

fn strip_zeros(d: &[u8]) -> &[u8] {
    let n = d.iter().take_while(|&&c| c == b'0').count();
    &d[n.min(d.len().saturating_sub(1))..]
}

/// Hidden files (`.DS_Store`, `._slice1.png`, editor temporaries) are never slices.
pub(super) fn is_hidden(name: &str) -> bool {
    name.starts_with('.')
}

/// A file name split around its last run of digits in the stem:
/// `slice_0007.png` → (`slice_`, `0007`, `.png`).
#[derive(Debug, PartialEq, Eq)]
pub(super) struct Numbered<'a> {
    /// Everything before the number.
    pub prefix: &'a str,
    /// The digits.
    pub digits: &'a str,
    /// Everything after the number, extension included.
    pub suffix: &'a str,
}

/// Split `name` around the last digit run of its stem, if it has one.
pub(super) fn split_number(name: &str) -> Option<Numbered<'_>> {
    let stem_end = match name.rfind('.') {
        Some(0) | None => name.len(),
        Some(p) => p,
    };
    let stem = &name[..stem_end];
    let end = stem.rfind(|c: char| c.is_ascii_digit())? + 1;
    let start = stem[..end]
        .rfind(|c: char| !c.is_ascii_digit())
        .map_or(0, |p| p + 1);
    Some(Numbered {
        prefix: &name[..start],
        digits: &name[start..end],
        suffix: &name[end..],
    })
}

/// The numbered sequence `path` belongs to: every regular, non-hidden file
/// in its folder named prefix + digits + suffix with the same prefix and
/// suffix, in natural order. None when the name holds no number or no other
/// file shares the pattern.
pub(super) fn numbered_siblings(path: &Path) -> Result<Option<Vec<PathBuf>>> {
    let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
        return Ok(None);
    };
    let Some(me) = split_number(name) else {
        return Ok(None);
    };
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut found: Vec<String> = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let Some(n) = entry.file_name().to_str().map(str::to_owned) else {
            continue;
        };
        if is_hidden(&n) || !is_file(&entry.path()) {
            continue;
        }
        if let Some(o) = split_number(&n) {
            if o.prefix == me.prefix && o.suffix == me.suffix {
                found.push(n);
            }
        }
    }
    if found.len() < 2 {
        return Ok(None);
    }
    found.sort_by(|a, b| natural_cmp(a, b));
    Ok(Some(found.into_iter().map(|n| dir.join(n)).collect()))
}

fn is_file(p: &Path) -> bool {
    std::fs::metadata(p).is_ok_and(|m| m.is_file())
}

/// The PNG, EXR and TIFF files of a folder in natural order, by extension;
/// hidden files, subfolders and other files are skipped. An empty folder or
/// one without any image is an error that says what was found instead.
pub(super) fn list_dir(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut images = Vec::new();
    let mut others = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let n = entry.file_name().to_string_lossy().into_owned();
        if is_hidden(&n) || !is_file(&entry.path()) {
            continue;
        }
        if Kind::from_name(Path::new(&n)).is_some() {
            images.push(n);
        } else {
            others.push(n);
        }
    }
    if images.is_empty() {
        return Err(if others.is_empty() {
            FormatError::invalid(
                "the folder is empty: a slice folder holds PNG, EXR or TIFF images, one per slice",
            )
        } else {
            others.sort_by(|a, b| natural_cmp(a, b));
            FormatError::invalid(format!(
                "no PNG, EXR or TIFF images in the folder ({} other file{} ignored, such as {})",
                others.len(),
                if others.len() == 1 { "" } else { "s" },
                others[0]
            ))
        });
    }
    images.sort_by(|a, b| natural_cmp(a, b));
    Ok(images.into_iter().map(|n| dir.join(n)).collect())
}

/// A warning when the numbers of a sequence skip values (a slice may be
/// missing): "slice numbers jump from 12 to 14".
pub(super) fn gap_warning(files: &[PathBuf]) -> Option<String> {
    let nums: Vec<u128> = files
        .iter()
        .map(|p| {
            let n = p.file_name()?.to_str()?;
            split_number(n)?.digits.parse::<u128>().ok()
        })
        .collect::<Option<_>>()?;
    let gaps: Vec<String> = nums
        .windows(2)
        .filter(|w| w[1] > w[0].saturating_add(1))
        .map(|w| format!("{} to {}", w[0], w[1]))
        .collect();
    match gaps.len() {
        0 => None,
        n => Some(format!(
            "slice numbers jump from {}{}: a slice may be missing",
            gaps[..n.min(3)].join(", from "),
            if n > 3 { " and more" } else { "" }
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn natural_order_counts_numbers() {
        let mut v = vec!["s10", "s2", "s1", "s010", "a", "s1b", "s"];
        v.sort_by(|a, b| natural_cmp(a, b));
        assert_eq!(v, vec!["a", "s", "s1", "s1b", "s2", "s010", "s10"]);
        assert_eq!(natural_cmp("slice2.png", "slice10.png"), Ordering::Less);
        assert_eq!(natural_cmp("x0", "x00"), Ordering::Less);
        assert_eq!(
            natural_cmp(
                "big99999999999999999999999999",
                "big100000000000000000000000000"
            ),
            Ordering::Less
        );
    }

    #[test]
    fn numbers_split_from_the_stem() {
        let n = split_number("slice_0007.png").unwrap();
        assert_eq!((n.prefix, n.digits, n.suffix), ("slice_", "0007", ".png"));
        let n = split_number("ct12.png").unwrap();
        assert_eq!((n.prefix, n.digits, n.suffix), ("ct", "12", ".png"));
        let n = split_number("scan2_07b.tif").unwrap();
        assert_eq!((n.prefix, n.digits, n.suffix), ("scan2_", "07", "b.tif"));
        assert_eq!(split_number("plain.png"), None);
        assert_eq!(split_number(".png"), None);
    }

    #[test]
    fn siblings_share_prefix_and_suffix() {
        let dir = tempfile::tempdir().unwrap();
        for n in [
            "ct1.png", "ct2.png", "ct10.png", "ct3.exr", "act4.png", ".ct5.png", "ct6a.png",
        ] {
            std::fs::write(dir.path().join(n), b"x").unwrap();
        }
        let got = numbered_siblings(&dir.path().join("ct2.png"))
            .unwrap()
            .unwrap();
        let names: Vec<_> = got
            .iter()
            .map(|p| p.file_name().unwrap().to_str().unwrap())
            .collect();
        assert_eq!(names, vec!["ct1.png", "ct2.png", "ct10.png"]);
        assert_eq!(
            numbered_siblings(&dir.path().join("ct3.exr")).unwrap(),
            None
        );
        assert_eq!(
            gap_warning(&got).unwrap(),
            "slice numbers jump from 2 to 10: a slice may be missing"
        );
    }
}
