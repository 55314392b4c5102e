//! Small readers of JSON members that name the field they were asked for,
//! so every NGFF error says where in the document it is.

use super::{NgffError, Obj, Result};
use serde_json::Value;

pub(super) fn bad(field: &str, message: String) -> NgffError {
    NgffError::Invalid {
        field: field.to_string(),
        message,
    }
}

pub(super) fn unsupported(field: &str, what: String) -> NgffError {
    NgffError::Unsupported {
        field: field.to_string(),
        what,
    }
}

pub(super) fn type_err(field: &str, expected: &str, v: &Value) -> NgffError {
    let found = match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "a list",
        Value::Object(_) => "an object",
    };
    bad(field, format!("expected {expected}, found {found}"))
}

pub(super) fn get<'a>(o: &'a Obj, key: &str, field: &str) -> Result<&'a Value> {
    let missing = || bad(&format!("{field}.{key}"), "missing".into());
    o.get(key).ok_or_else(missing)
}

pub(super) fn obj<'a>(v: &'a Value, field: &str) -> Result<&'a Obj> {
    v.as_object().ok_or_else(|| type_err(field, "an object", v))
}

pub(super) fn list<'a>(v: &'a Value, field: &str) -> Result<&'a [Value]> {
    let items = v.as_array().map(Vec::as_slice);
    items.ok_or_else(|| type_err(field, "a list", v))
}

pub(super) fn string<'a>(v: &'a Value, field: &str) -> Result<&'a str> {
    v.as_str().ok_or_else(|| type_err(field, "a string", v))
}

/// A required string member.
pub(super) fn member<'a>(o: &'a Obj, key: &str, field: &str) -> Result<&'a str> {
    string(get(o, key, field)?, &format!("{field}.{key}"))
}

/// An optional string member; `null` counts as absent.
pub(super) fn opt_str(o: &Obj, key: &str, field: &str) -> Result<Option<String>> {
    match o.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(_) => Ok(Some(member(o, key, field)?.to_string())),
    }
}

pub(super) fn numbers(v: &Value, field: &str, len: usize) -> Result<Vec<f64>> {
    let items = list(v, field)?;
    let found = items.len();
    if found != len {
        bail!(field, "has {found} values, expected {len}");
    }
    let num = |(i, x): (usize, &Value)| {
        let f = format!("{field}[{i}]");
        x.as_f64().ok_or_else(|| type_err(&f, "a number", x))
    };
    items.iter().enumerate().map(num).collect()
}

/// The name in a transform's `input`/`output`: a string or, as some writers and the 0.6
/// examples do, an object carrying `name`.
pub(super) fn system_ref(t: &Value, key: &str) -> Option<String> {
    let v = t.get(key)?;
    let name = v.get("name").unwrap_or(v).as_str();
    name.map(str::to_string)
}
