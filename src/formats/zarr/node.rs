//! What sits at a path of a Zarr store: an array or a group, its Zarr
//! format and its attributes, read from `zarr.json` (v3) or `.zarray` /
//! `.zgroup` and `.zattrs` (v2). Read through the store interface alone, so
//! that a folder and a URL are asked the same questions.

use super::ZarrError;
use serde_json::Value;
use zarrs::storage::{ReadableStorage, StoreKey};

/// An array or a group.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// An array.
    Array,
    /// A group.
    Group,
}

/// The node at one path of a store.
#[derive(Debug, Clone)]
pub struct Node {
    /// Array or group.
    pub kind: Kind,
    /// 2 or 3.
    pub format: u8,
    /// Its user attributes (v2 `.zattrs`, v3 `attributes`).
    pub attrs: Value,
}

/// The key of `name` under `path` ("" is the root).
pub fn key(path: &str, name: &str) -> Result<StoreKey, ZarrError> {
    let p = path.trim_matches('/');
    let k = if p.is_empty() {
        name.to_string()
    } else {
        format!("{p}/{name}")
    };
    StoreKey::new(k.clone()).map_err(|e| ZarrError::Invalid(format!("the key {k:?}: {e}")))
}

/// The JSON document at `key`, or None when the store has no such key.
pub fn json(store: &ReadableStorage, key: &StoreKey) -> Result<Option<Value>, ZarrError> {
    let Some(bytes) = store
        .get(key)
        .map_err(|e| ZarrError::Store(format!("{key}: {e}")))?
    else {
        return Ok(None);
    };
    if bytes.len() > MAX_JSON {
        return Err(ZarrError::Invalid(format!(
            "{key} is {} bytes, past the {MAX_JSON} a metadata document may have",
            bytes.len()
        )));
    }
    serde_json::from_slice(&bytes)
        .map(Some)
        .map_err(|e| ZarrError::Invalid(format!("{key} is not valid JSON: {e}")))
}

/// Metadata documents past this size are refused: real ones are kilobytes,
/// consolidated ones of big hierarchies a few megabytes.
const MAX_JSON: usize = 64 << 20;

/// The node at `path`, or None when nothing Zarr is there.
pub fn at(store: &ReadableStorage, path: &str) -> Result<Option<Node>, ZarrError> {
    if let Some(doc) = json(store, &key(path, "zarr.json")?)? {
        let kind = match doc.get("node_type").and_then(Value::as_str) {
            Some("array") => Kind::Array,
            Some("group") => Kind::Group,
            other => {
                return Err(ZarrError::Invalid(format!(
                    "{}: node_type is {other:?}, not \"array\" or \"group\"",
                    key(path, "zarr.json")?
                )))
            }
        };
        let attrs = doc.get("attributes").cloned().unwrap_or(Value::Null);
        return Ok(Some(Node {
            kind,
            format: 3,
            attrs,
        }));
    }
    let kind = if json(store, &key(path, ".zarray")?)?.is_some() {
        Kind::Array
    } else if json(store, &key(path, ".zgroup")?)?.is_some() {
        Kind::Group
    } else {
        return Ok(None);
    };
    let attrs = json(store, &key(path, ".zattrs")?)?.unwrap_or(Value::Null);
    Ok(Some(Node {
        kind,
        format: 2,
        attrs,
    }))
}
