//! Coordinate transformations as homogeneous matrices over the array's
//! axes: scale, translation, affine, rotation, identity and sequences of them
//! compose by multiplication, so 0.4's lists and 0.6's chains are one rule.

use super::json::{bad, get, list, member, numbers, obj, unsupported};
use super::{Mat, Result, MAX_DEPTH};
use serde_json::Value;

pub(super) fn identity(n: usize) -> Mat {
    let row = |r: usize| (0..=n).map(|c| f64::from(u8::from(r == c))).collect();
    (0..=n).map(row).collect()
}

pub(super) fn mul(a: &Mat, b: &Mat) -> Mat {
    let n = a.len();
    let cell = |r: usize, c: usize| (0..n).map(|k| a[r][k] * b[k][c]).sum();
    (0..n)
        .map(|r| (0..n).map(|c| cell(r, c)).collect())
        .collect()
}

pub(super) fn is_diagonal(m: &Mat) -> bool {
    let n = m.len() - 1;
    (0..n).all(|r| (0..n).all(|c| r == c || m[r][c] == 0.0))
}

pub(super) fn check_finite(m: Mat, field: &str) -> Result<Mat> {
    if !m.iter().flatten().all(|x| x.is_finite()) {
        bail!(field, "composes to a non-finite value");
    }
    Ok(m)
}

/// One transform of an `n`-axis space; `rotation` and `affine` are nested rows as JSON.
pub(super) fn transform(t: &Value, n: usize, field: &str, depth: usize) -> Result<Mat> {
    if depth > MAX_DEPTH {
        bail!(field, "sequences nested deeper than {MAX_DEPTH}");
    }
    let o = obj(t, field)?;
    let ty = member(o, "type", field)?;
    if let Some(p) = o.get("path") {
        let what = format!("'{ty}' with parameters in an array (path {p})");
        return Err(unsupported(field, what));
    }
    let (f, mut m) = (format!("{field}.{ty}"), identity(n));
    match ty {
        "identity" => {}
        "scale" | "translation" => {
            let values = numbers(get(o, ty, field)?, &f, n)?;
            for (i, x) in values.into_iter().enumerate() {
                if ty == "translation" {
                    m[i][n] = x;
                } else if x == 0.0 {
                    bail!(format!("{f}[{i}]"), "is zero");
                } else {
                    m[i][i] = x;
                }
            }
        }
        "affine" | "rotation" => {
            let rows = list(get(o, ty, field)?, &f)?;
            let (found, cols) = (rows.len(), n + usize::from(ty == "affine"));
            if found != n {
                bail!(f, "has {found} rows, expected {n} of {cols}");
            }
            for (r, row) in rows.iter().enumerate() {
                let row = numbers(row, &format!("{f}[{r}]"), cols)?;
                m[r][..cols].copy_from_slice(&row);
            }
        }
        "sequence" => {
            let tf = format!("{field}.transformations");
            let items = list(get(o, "transformations", field)?, &tf)?;
            if items.is_empty() {
                bail!(tf, "is empty");
            }
            for (i, item) in items.iter().enumerate() {
                let step = transform(item, n, &format!("{tf}[{i}]"), depth + 1)?;
                m = mul(&step, &m);
            }
        }
        other => return Err(unsupported(field, format!("transformation type '{other}'"))),
    }
    check_finite(m, field)
}

/// Composes a list applied in order, the rule of 0.4 and of a 0.6 dataset.
pub(super) fn chain(items: &[&Value], n: usize, field: &str) -> Result<Mat> {
    let mut m = identity(n);
    for (i, t) in items.iter().enumerate() {
        m = mul(&transform(t, n, &format!("{field}[{i}]"), 0)?, &m);
    }
    check_finite(m, field)
}
