//! Dataset attributes as text, for the listing, and string attributes read
//! whole, for the axis-label conventions. An attribute that cannot be read
//! is shown with a placeholder rather than failing the listing: metadata is
//! informative, and one odd attribute must not hide a readable volume.

use std::panic::AssertUnwindSafe;

use ::rust_hdf5::format::messages::datatype::DatatypeMessage;
use ::rust_hdf5::{H5Attribute, H5Dataset};

use super::types::{class_name, dtype_text};

/// Arrays with more values than this are summarised instead of printed.
const MAX_VALUES: u64 = 64;
/// Rendered text is cut at this many characters.
const MAX_CHARS: usize = 4096;
/// At most this many attributes of one dataset are rendered.
const MAX_ATTRS: usize = 256;

/// Every attribute of `ds` as (name, text).
pub(super) fn render_all(ds: &H5Dataset) -> Vec<(String, String)> {
    let Ok(names) = ds.attr_names() else {
        return Vec::new();
    };
    names
        .into_iter()
        .take(MAX_ATTRS)
        .map(|name| {
            // The decoder has been seen to panic on a damaged global heap
            // behind a string attribute; that costs the attribute only.
            let text = std::panic::catch_unwind(AssertUnwindSafe(|| match ds.attr(&name) {
                Ok(a) => render(&a),
                Err(e) => format!("<unreadable: {e}>"),
            }))
            .unwrap_or_else(|_| "<unreadable: damaged>".into());
            (name, clip(text))
        })
        .collect()
}

/// The strings of a string attribute (scalar or array), if `ds` has one.
pub(super) fn strings(ds: &H5Dataset, name: &str) -> Option<Vec<String>> {
    std::panic::catch_unwind(AssertUnwindSafe(|| {
        let a = ds.attr(name).ok()?;
        if !is_string(&a.datatype().ok()?) || count(&a)? > MAX_VALUES {
            return None;
        }
        a.read_strings_lossy().ok()
    }))
    .ok()
    .flatten()
}

fn is_string(dt: &DatatypeMessage) -> bool {
    matches!(
        dt,
        DatatypeMessage::FixedString { .. } | DatatypeMessage::VarLenString { .. }
    )
}

/// Number of values, or None when the extent overflows.
fn count(a: &H5Attribute) -> Option<u64> {
    a.shape()
        .ok()?
        .iter()
        .try_fold(1u64, |acc, &n| acc.checked_mul(n))
}

/// One attribute as text: a string as itself, a number as Rust prints it,
/// an array as "[a, b, c]" (strings quoted), anything else as `<kind>`.
fn render(a: &H5Attribute) -> String {
    let Ok(dt) = a.datatype() else {
        return "<unreadable datatype>".into();
    };
    let Ok(shape) = a.shape() else {
        return "<unreadable dataspace>".into();
    };
    let scalar = shape.is_empty();
    let n = count(a).unwrap_or(u64::MAX);
    if n > MAX_VALUES {
        return format!("<{} array {:?}>", dtype_text(&dt), shape);
    }
    if is_string(&dt) {
        return match a.read_strings_lossy() {
            Ok(v) if scalar && v.len() == 1 => v.into_iter().next().unwrap_or_default(),
            Ok(v) => format!("{v:?}"),
            Err(e) => format!("<unreadable string: {e}>"),
        };
    }
    let values = match &dt {
        DatatypeMessage::FixedPoint { signed: true, .. } => numbers::<i64>(a),
        DatatypeMessage::FixedPoint { signed: false, .. } => numbers::<u64>(a),
        DatatypeMessage::FloatingPoint { size: 4, .. } => numbers::<f32>(a),
        DatatypeMessage::FloatingPoint { .. } => numbers::<f64>(a),
        other => return format!("<{}>", class_name(other)),
    };
    match values {
        Some(v) if scalar && v.len() == 1 => v.into_iter().next().unwrap_or_default(),
        Some(v) => format!("[{}]", v.join(", ")),
        None => format!("<unreadable {}>", dtype_text(&dt)),
    }
}

/// The values of a numeric attribute, each printed.
fn numbers<T>(a: &H5Attribute) -> Option<Vec<String>>
where
    T: ::rust_hdf5::dataset::ReadNumeric + ToString,
{
    a.read_numeric_as::<T>()
        .ok()
        .map(|v| v.iter().map(T::to_string).collect())
}

fn clip(mut s: String) -> String {
    if s.chars().count() > MAX_CHARS {
        s = s.chars().take(MAX_CHARS).collect();
        s.push('…');
    }
    s
}
