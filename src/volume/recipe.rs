//! The bake recipe a volume carries: the kind, size and parameters of the
//! bake and the volscope version that made it, so that a baked file says
//! what it is wherever its format has room for text (KTX2 key/value data,
//! EXR header attributes, a NIfTI extension, MetaImage and NRRD fields, PNG
//! text). `info` shows it, `check` picks its expectation from it, and the
//! scene preview its analytic function and use.
//!
//! On disk it is one compact JSON object of strings under [`KEY`], in the
//! bake's order, so any JSON reader (Python's `json.loads`) can read it.

use serde_json::{Map, Value};

/// The name the recipe is stored under: a KTX2 key, an EXR attribute, a
/// NRRD key, a PNG text keyword (at most 79 Latin-1 bytes).
pub const KEY: &str = "volscope-recipe";

/// The MetaImage field name: MetaIO keys are single words.
pub const METAIMAGE_KEY: &str = "VolscopeRecipe";

/// The NIfTI extension code of the recipe: 6, `NIFTI_ECODE_COMMENT`, the
/// registered code for free text, with the text starting with [`KEY`].
pub const NIFTI_ECODE: i32 = 6;

/// A bake's recipe, key then value, in the bake's order.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Recipe {
    /// The pairs; `kind` is always among them.
    pub pairs: Vec<(String, String)>,
}

impl Recipe {
    /// A recipe of `pairs`; None without a `kind`.
    pub fn new(pairs: Vec<(String, String)>) -> Option<Self> {
        pairs
            .iter()
            .any(|(k, v)| k == "kind" && !v.is_empty())
            .then_some(Self { pairs })
    }

    /// The value of `key`.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.pairs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// The bake kind ("marble", "tube-light", ...).
    pub fn kind(&self) -> &str {
        self.get("kind").unwrap_or_default()
    }

    /// The recipe as one line of JSON, keys in order, in ASCII (other
    /// characters as `\uXXXX`): PNG text is Latin-1, and NRRD and MetaImage
    /// readers expect plain header lines.
    pub fn to_json(&self) -> String {
        let mut m = Map::new();
        for (k, v) in &self.pairs {
            m.insert(k.clone(), Value::String(v.clone()));
        }
        ascii(&Value::Object(m).to_string())
    }

    /// Read a recipe back from its JSON; None when the text is not a JSON
    /// object with a `kind` (a foreign value under the same name). Numbers
    /// and booleans are kept as their JSON text.
    pub fn parse(text: &str) -> Option<Self> {
        let Value::Object(m) = serde_json::from_str::<Value>(text.trim()).ok()? else {
            return None;
        };
        let pairs = m
            .into_iter()
            .filter_map(|(k, v)| match v {
                Value::String(s) => Some((k, s)),
                Value::Number(_) | Value::Bool(_) => Some((k, v.to_string())),
                _ => None,
            })
            .collect();
        Self::new(pairs)
    }

    /// Read a recipe from bytes that may end in NULs (a KTX2 value, a NIfTI
    /// extension's padding).
    pub fn parse_bytes(bytes: &[u8]) -> Option<Self> {
        let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
        Self::parse(std::str::from_utf8(&bytes[..end]).ok()?)
    }
}

impl super::Volume {
    /// Keep `r` as this volume's recipe, and show its pairs with the
    /// metadata (those the file did not already list).
    pub fn set_recipe(&mut self, r: Recipe) {
        for (k, v) in &r.pairs {
            if !self.metadata.iter().any(|(a, _)| a == k) {
                self.metadata.push((k.clone(), v.clone()));
            }
        }
        self.recipe = Some(r);
    }

    /// The pairs an analytic function is looked up in: the recipe, else
    /// the metadata (files baked before recipes were recorded keep theirs
    /// as plain NRRD fields).
    pub fn recipe_pairs(&self) -> &[(String, String)] {
        self.recipe.as_ref().map_or(&self.metadata, |r| &r.pairs)
    }
}

/// ASCII-only text (non-ASCII as JSON `\uXXXX` escapes): PNG tEXt chunks
/// are Latin-1, EXR text attributes are bytes, NRRD and MetaImage readers
/// expect plain header lines, and JSON reads the escapes back as the
/// original characters.
pub fn ascii(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if c.is_ascii() {
            out.push(c);
        } else {
            let mut b = [0u16; 2];
            for u in c.encode_utf16(&mut b) {
                out.push_str(&format!("\\u{u:04x}"));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn marble() -> Recipe {
        Recipe::new(vec![
            ("kind".into(), "marble".into()),
            ("size".into(), "16".into()),
            ("domain".into(), "[-1,1]^3".into()),
            ("frequency".into(), "4".into()),
            ("values".into(), "N·H in [0,1], k ≤ 64 𝑥".into()),
        ])
        .unwrap()
    }

    #[test]
    fn json_round_trips_in_order() {
        let r = marble();
        let text = r.to_json();
        assert!(!text.contains('\n') && text.is_ascii(), "{text}");
        assert!(
            text.starts_with(r#"{"kind":"marble","size":"16""#),
            "{text}"
        );
        assert_eq!(Recipe::parse(&text), Some(r.clone()));
        let mut padded = text.into_bytes();
        padded.extend_from_slice(&[0, 0, 0]);
        assert_eq!(Recipe::parse_bytes(&padded), Some(r));
    }

    #[test]
    fn foreign_values_are_not_recipes() {
        assert_eq!(Recipe::parse("marble"), None);
        assert_eq!(Recipe::parse(r#"{"size":"16"}"#), None);
        assert_eq!(Recipe::parse(r#"["kind","marble"]"#), None);
        assert_eq!(Recipe::parse_bytes(&[0xff, 0xfe]), None);
        let r = Recipe::parse(r#"{"kind":"noise","octaves":1,"abs":false}"#).unwrap();
        assert_eq!((r.get("octaves"), r.get("abs")), (Some("1"), Some("false")));
    }
}
