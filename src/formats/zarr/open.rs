//! Opening an array the way zarr-python would: zarrs reads the metadata as
//! the specs write it, while real writers leave out what zarr-python fills
//! in. Each repair here is one zarr-python makes, and is reported.
//!
//! - v3 `zstd` without `checksum` (older zarrita and tensorstore writers):
//!   read as `false`.
//! - v2 `fill_value` written as a string of a number ("0", as bioformats2raw
//!   writes it) for an integer or float dtype: read as that number.

use super::node::{json, key};
use super::ZarrError;
use serde_json::Value;
use zarrs::array::{Array, ArrayMetadata};
use zarrs::storage::{ReadableStorage, ReadableStorageTraits};

/// The array at `path`, its metadata repaired where zarr-python would, with
/// a note per repair.
pub fn array(
    store: &ReadableStorage,
    path: &str,
    notes: &mut Vec<String>,
) -> Result<Array<dyn ReadableStorageTraits>, ZarrError> {
    let bad = |e: &dyn std::fmt::Display| ZarrError::Invalid(format!("the array {path}: {e}"));
    let meta = if let Some(mut doc) = json(store, &key(path, "zarr.json")?)? {
        repair_v3(&mut doc, path, notes);
        ArrayMetadata::V3(serde_json::from_value(doc).map_err(|e| bad(&e))?)
    } else if let Some(mut doc) = json(store, &key(path, ".zarray")?)? {
        repair_v2(&mut doc, path, notes);
        ArrayMetadata::V2(serde_json::from_value(doc).map_err(|e| bad(&e))?)
    } else {
        return Err(ZarrError::Invalid(format!(
            "no array at {path} (no zarr.json or .zarray)"
        )));
    };
    Array::new_with_metadata(store.clone(), &format!("/{}", path.trim_matches('/')), meta)
        .map_err(|e| bad(&e))
}

fn repair_v3(doc: &mut Value, path: &str, notes: &mut Vec<String>) {
    if let Some(codecs) = doc.get_mut("codecs") {
        repair_codecs(codecs, path, notes);
    }
}

fn repair_codecs(codecs: &mut Value, path: &str, notes: &mut Vec<String>) {
    let Some(list) = codecs.as_array_mut() else {
        return;
    };
    for c in list {
        let name = c
            .get("name")
            .and_then(Value::as_str)
            .unwrap_or("")
            .to_string();
        let Some(cfg) = c.get_mut("configuration").and_then(Value::as_object_mut) else {
            continue;
        };
        if name == "zstd" && !cfg.contains_key("checksum") {
            cfg.insert("checksum".into(), Value::Bool(false));
            notes.push(format!(
                "{path}: the zstd codec names no checksum; read as false, as zarr-python does"
            ));
        }
        for inner in ["codecs", "index_codecs"] {
            if let Some(x) = cfg.get_mut(inner) {
                repair_codecs(x, path, notes);
            }
        }
    }
}

fn repair_v2(doc: &mut Value, path: &str, notes: &mut Vec<String>) {
    let numeric = doc
        .get("dtype")
        .and_then(Value::as_str)
        .is_some_and(|d| d.contains(['i', 'u', 'f']) && !d.contains('U'));
    let Some(fill) = doc.get_mut("fill_value") else {
        return;
    };
    let Some(s) = fill.as_str().filter(|_| numeric) else {
        return;
    };
    if matches!(s, "NaN" | "Infinity" | "-Infinity") {
        return;
    }
    let n = s
        .parse::<i64>()
        .map(Value::from)
        .or_else(|_| s.parse::<f64>().map(Value::from));
    if let Ok(n) = n {
        notes.push(format!(
            "{path}: fill_value is the string {s:?}; read as the number, as zarr-python does"
        ));
        *fill = n;
    }
}
