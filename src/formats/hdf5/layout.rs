//! Conventions layered on HDF5 by imaging tools: axis names (the HDF5
//! dimension-scale DIMENSION_LABELS attribute, as h5py's `dims[i].label`
//! writes it, and the vigra/ilastik `axistags` JSON attribute) and the
//! BigDataViewer pyramid layout (`t00000/s00/0/cells`, `.../1/cells`, ...).
//! HDF5 itself knows none of these; they are read from names and attributes.

use ::rust_hdf5::H5Dataset;

use super::attrs;
use super::read::DatasetInfo;

/// Axis names of `ds`, slowest first and lower-case: DIMENSION_LABELS when
/// every axis has a label, else vigra `axistags` when it names every axis.
///
/// ilastik writes `axistags` in the dataset's own axis order (the keys of a
/// z,y,x,c dataset read "z","y","x","c"), so the list is taken as it stands.
pub(super) fn axis_labels(ds: &H5Dataset, ndim: usize) -> Option<Vec<String>> {
    if ndim == 0 {
        return None;
    }
    if let Some(labels) = attrs::strings(ds, "DIMENSION_LABELS") {
        let labels: Vec<String> = labels.iter().map(|s| s.trim().to_lowercase()).collect();
        if labels.len() == ndim && labels.iter().all(|s| !s.is_empty()) {
            return Some(labels);
        }
    }
    let json = attrs::strings(ds, "axistags")?.into_iter().next()?;
    axistags_keys(&json).filter(|keys| keys.len() == ndim)
}

/// The axis keys of a vigra `axistags` JSON text ({"axes": [{"key": "z"}, ...]}).
pub fn axistags_keys(json: &str) -> Option<Vec<String>> {
    let value: serde_json::Value = serde_json::from_str(json).ok()?;
    value
        .get("axes")?
        .as_array()?
        .iter()
        .map(|axis| {
            let key = axis.get("key")?.as_str()?.trim().to_lowercase();
            (!key.is_empty()).then_some(key)
        })
        .collect()
}

/// One `t<digits>/s<digits>/<level>/cells` path, split into its numbers.
fn bdv_parts(path: &str) -> Option<(u64, u64, u64)> {
    let mut parts = path.split('/');
    let t = number_after(parts.next()?, 't')?;
    let s = number_after(parts.next()?, 's')?;
    let level = parts.next()?;
    if parts.next()? != "cells" || parts.next().is_some() {
        return None;
    }
    if level.is_empty() || !level.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    Some((t, s, level.parse().ok()?))
}

fn number_after(part: &str, prefix: char) -> Option<u64> {
    let digits = part.strip_prefix(prefix)?;
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}

/// The BigDataViewer pyramid of the first timepoint and first setup: the
/// `cells` dataset paths, finest (level 0) first. None when the listing has
/// no `t*/s*/N/cells` datasets.
pub fn bdv_levels(list: &[DatasetInfo]) -> Option<Vec<String>> {
    let found: Vec<((u64, u64, u64), &str)> = list
        .iter()
        .filter_map(|d| Some((bdv_parts(&d.path)?, d.path.as_str())))
        .collect();
    let (t0, s0) = found.iter().map(|((t, s, _), _)| (*t, *s)).min()?;
    let mut levels: Vec<(u64, &str)> = found
        .iter()
        .filter(|((t, s, _), _)| (*t, *s) == (t0, s0))
        .map(|((_, _, level), path)| (*level, *path))
        .collect();
    levels.sort();
    Some(levels.into_iter().map(|(_, p)| p.to_string()).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bdv_paths_parse() {
        assert_eq!(bdv_parts("t00000/s00/0/cells"), Some((0, 0, 0)));
        assert_eq!(bdv_parts("t00012/s03/10/cells"), Some((12, 3, 10)));
        assert_eq!(bdv_parts("t00000/s00/0/cells/x"), None);
        assert_eq!(bdv_parts("t00000/s00/a/cells"), None);
        assert_eq!(bdv_parts("s00/resolutions"), None);
    }

    #[test]
    fn axistags_in_order() {
        let json = r#"{"axes":[{"key":"Z","typeFlags":2},{"key":"y"},{"key":"x"},{"key":"c"}]}"#;
        assert_eq!(
            axistags_keys(json),
            Some(vec!["z".into(), "y".into(), "x".into(), "c".into()])
        );
        assert_eq!(axistags_keys("not json"), None);
        assert_eq!(axistags_keys(r#"{"axes":[{"key":""}]}"#), None);
    }
}
