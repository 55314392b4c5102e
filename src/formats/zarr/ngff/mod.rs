//! OME-NGFF ("OME-Zarr") image metadata, versions 0.1 to 0.5 and 0.6-dev (RFC-5).
//!
//! Input is a group's attribute object: the `.zattrs` JSON for Zarr v2 or the
//! `"attributes"` member of `zarr.json` for Zarr v3. Nothing here touches storage, so the
//! caller reads files, array shapes and subgroups, then completes what the metadata leaves
//! implicit: [`Multiscale::resolve_ndim`] for 0.1/0.2 files (which name no axes) and
//! [`parse_labels`] / [`parse_series`] for the `labels` and bioformats2raw `OME` groups.
//!
//! Transform model: every level maps array index `p` (per array axis, slowest first, voxel
//! centres at integers) to `scale ⊙ p + translation`. Dataset and multiscale-level
//! transforms that are pure scale/translation are folded into [`Level`]; a multiscale-level
//! chain that rotates or shears (0.6 `rotation`, `affine`) stays in
//! [`Multiscale::affine`] and is applied after the level's scale/translation.

use serde_json::{Map, Value};

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Version {
    V0_1,
    V0_2,
    V0_3,
    V0_4,
    V0_5,
    /// Any "0.6…" string ("0.6.dev1", "0.6"): the RFC-5 coordinate-system layout.
    V0_6Dev,
    Other(String),
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum AxisKind {
    Space,
    Time,
    Channel,
    /// Custom or 0.6 types ("array", "coordinate"…); empty when neither type nor name says.
    Other(String),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub name: String,
    pub kind: AxisKind,
    /// As written (UDUNITS names such as "micrometer"); see [`unit_symbol`] for display.
    pub unit: Option<String>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Level {
    pub path: String,
    /// Per array axis in `axes` order; empty only while the axis count is unknown (0.1/0.2
    /// before [`Multiscale::resolve_ndim`]). 0.1–0.3 carry no transforms, so these stay 1
    /// and 0: compare array shapes ([`level_factors`]) to find the downsampling.
    pub scale: Vec<f64>,
    pub translation: Vec<f64>,
}

/// A rotating/shearing map applied after the levels' scale and translation (0.6 only).
#[derive(Debug, Clone, PartialEq)]
pub struct Affine {
    /// Name of the coordinate system it lands in (e.g. "world").
    pub output: String,
    /// That system's axes, which give the meaning of the matrix rows.
    pub output_axes: Vec<Axis>,
    /// `n` rows × `n + 1` columns, row-major; columns follow [`Multiscale::axes`], rows follow
    /// `output_axes`; `out = M[.., ..n] · p + M[.., n]`. It never couples space with
    /// non-space axes (such files are refused).
    pub matrix: Vec<Vec<f64>>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Multiscale {
    pub version: Version,
    pub version_text: String,
    pub name: Option<String>,
    /// Array axes, slowest first. Empty when the file names none (0.1/0.2).
    pub axes: Vec<Axis>,
    /// 0.6: the system the datasets map into, which supplies `axes`. A scale/translation-only
    /// multiscale transform is folded into the levels, whose values then land in its output.
    pub coordinate_system: Option<String>,
    pub levels: Vec<Level>,
    /// Replaces a single 3×3 rotation: 0.6 allows any chain of scale, translation,
    /// rotation and affine after the levels, and the corpus example is a rounded affine.
    pub affine: Option<Affine>,
    /// Deviations from the specification that were tolerated.
    pub warnings: Vec<String>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Window {
    pub start: f64,
    pub end: f64,
    pub min: f64,
    pub max: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    pub label: Option<String>,
    pub color: Option<[u8; 3]>,
    pub window: Option<Window>,
    pub active: Option<bool>,
}

/// Display hints only, so a malformed entry reads as `None` rather than failing the image.
/// Channel order matches the array's.
#[derive(Debug, Clone, PartialEq)]
pub struct Omero {
    pub channels: Vec<Channel>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    pub multiscales: Vec<Multiscale>,
    pub omero: Option<Omero>,
    /// Left empty here; fill it from the `labels` subgroup with [`parse_labels`].
    pub labels: Vec<String>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Node {
    Image(Image),
    /// `layout` is kept because writers differ (3 in the spec, 1 from old bioformats2raw).
    /// `series` comes from a "series" list in the same attributes when present; otherwise
    /// read the `OME` subgroup with [`parse_series`] or probe "0", "1", ….
    Bioformats2Raw {
        layout: u64,
        series: Vec<String>,
    },
    Labels(Vec<String>),
    Plate,
    Well,
    NotNgff,
}

/// Every message names the JSON field (as a path) and what is wrong with it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NgffError {
    #[error("{field}: {message}")]
    Invalid { field: String, message: String },
    #[error("{field}: {what} is not supported")]
    Unsupported { field: String, what: String },
}

type Result<T> = std::result::Result<T, NgffError>;
type Obj = Map<String, Value>;
/// Homogeneous `(n+1)²` matrix acting on column vectors in axis order.
type Mat = Vec<Vec<f64>>;
/// A 0.6 coordinate system: name and axes.
type System = (String, Vec<Axis>);

/// Bounds recursion through nested `sequence`s on hostile input.
const MAX_DEPTH: usize = 16;

/// `return Err(NgffError::Invalid)` for a field, the message formatted as by `format!`.
macro_rules! bail {
    ($field:expr, $($msg:tt)+) => {
        return Err(bad(&$field, format!($($msg)+)))
    };
}

macro_rules! warn {
    ($w:expr, $($msg:tt)+) => {
        $w.push(format!($($msg)+))
    };
}

mod json;
mod multiscale;
mod transform;
use json::*;
use multiscale::*;
use transform::*;

impl Version {
    /// A known version followed by a vendor or pre-release suffix ("0.4-dev-spatialdata")
    /// reads as that version with a warning: real writers emit such strings for files laid
    /// out as the named version.
    pub fn parse(text: &str) -> (Version, Option<String>) {
        use Version::*;
        let digit_next = |r: &str| r.starts_with(|c: char| c.is_ascii_digit());
        if text.strip_prefix("0.6").is_some_and(|r| !digit_next(r)) {
            return (V0_6Dev, None);
        }
        let known = [V0_1, V0_2, V0_3, V0_4, V0_5].into_iter();
        for (k, v) in ["0.1", "0.2", "0.3", "0.4", "0.5"].into_iter().zip(known) {
            match text.strip_prefix(k) {
                Some("") => return (v, None),
                Some(r) if !digit_next(r) => return (v, Some(format!("'{text}' read as {k}"))),
                _ => {}
            }
        }
        let w = format!("unknown version '{text}'; layout inferred from the fields present");
        (Other(text.to_string()), Some(w))
    }
}

/// Maps UDUNITS unit names to their symbols for display; anything else is returned as is.
pub fn unit_symbol(unit: &str) -> &str {
    match unit {
        "angstrom" => "Å",
        "picometer" => "pm",
        "nanometer" => "nm",
        "micrometer" => "µm",
        "millimeter" => "mm",
        "centimeter" => "cm",
        "meter" => "m",
        "nanosecond" => "ns",
        "microsecond" => "µs",
        "millisecond" => "ms",
        "second" => "s",
        "minute" => "min",
        "hour" => "h",
        other => other,
    }
}

/// An axis known only by name (0.3 lists, implied 0.1/0.2 axes): x/y/z space, t time, c
/// channel.
fn named_axis(name: &str) -> Axis {
    let kind = match name {
        "x" | "y" | "z" => AxisKind::Space,
        "t" => AxisKind::Time,
        "c" => AxisKind::Channel,
        _ => AxisKind::Other(String::new()),
    };
    Axis {
        name: name.to_string(),
        kind,
        unit: None,
    }
}

/// The implied axes of 0.1/0.2 files: the last `n` of t, c, z, y, x (at most five).
pub fn default_axes(n: usize) -> Vec<Axis> {
    let names = ["t", "c", "z", "y", "x"];
    let skip = names.len().saturating_sub(n);
    names[skip..].iter().map(|n| named_axis(n)).collect()
}

/// Per-axis downsampling of each level relative to level 0 (`shape0 / shapeN`), since
/// levels may halve only some axes or round odd sizes (10 → 5 → 2). Axes missing from level
/// 0 or of zero extent give 1.
pub fn level_factors(shapes: &[Vec<u64>]) -> Vec<Vec<f64>> {
    let first = shapes.first().map(Vec::as_slice).unwrap_or_default();
    let factor = |(i, &s): (usize, &u64)| match first.get(i) {
        Some(&s0) if s0 > 0 && s > 0 => s0 as f64 / s as f64,
        _ => 1.0,
    };
    let level = |s: &Vec<u64>| s.iter().enumerate().map(factor).collect();
    shapes.iter().map(level).collect()
}

impl Multiscale {
    /// Completes metadata that leaves the axis count implicit, given the arrays' rank:
    /// 0.1/0.2 get [`default_axes`] and unit scales; otherwise the counts must agree.
    pub fn resolve_ndim(&mut self, ndim: usize) -> Result<()> {
        let named = self.axes.len();
        if named == 0 && !(2..=5).contains(&ndim) {
            bail!("axes", "implied for {ndim}-D arrays; expected 2 to 5");
        } else if named == 0 {
            self.axes = default_axes(ndim);
        } else if named != ndim {
            bail!("axes", "names {named} axes but the arrays have {ndim}");
        }
        for lv in &mut self.levels {
            if lv.scale.is_empty() {
                (lv.scale, lv.translation) = (vec![1.0; ndim], vec![0.0; ndim]);
            } else if lv.scale.len() != ndim {
                bail!(lv.path, "has {} scales for {ndim} axes", lv.scale.len());
            }
        }
        Ok(())
    }

    /// Positions of the space axes within `axes`.
    pub fn spatial_axes(&self) -> Vec<usize> {
        let space = |i: &usize| self.axes[*i].kind == AxisKind::Space;
        (0..self.axes.len()).filter(space).collect()
    }

    /// The voxel→world map of a level in x, y, z order: `world = M · [i, j, k, 1]` where `i`
    /// indexes the fastest space axis (x) and rows are the output's space axes reversed
    /// likewise; voxel centres sit at integer indices. A 2-D image gets an identity third
    /// row and column. `None` for a missing level or while the axes are unknown.
    pub fn world_affine(&self, level: usize) -> Option<[[f64; 4]; 4]> {
        let (lv, n, cols) = (
            self.levels.get(level)?,
            self.axes.len(),
            self.spatial_axes(),
        );
        let sized = lv.scale.len() == n && lv.translation.len() == n;
        if !sized || !(2..=3).contains(&cols.len()) {
            return None;
        }
        let mut m = identity(n);
        for (a, row) in m.iter_mut().enumerate().take(n) {
            (row[a], row[n]) = (lv.scale[a], lv.translation[a]);
        }
        let mut rows = cols.clone();
        if let Some(af) = &self.affine {
            let mut h = identity(n);
            for (dst, src) in h.iter_mut().zip(&af.matrix) {
                dst.iter_mut().zip(src).for_each(|(d, s)| *d = *s);
            }
            m = mul(&h, &m);
            let space = |r: &usize| af.output_axes.get(*r).map(|a| &a.kind);
            rows = (0..n)
                .filter(|r| space(r) == Some(&AxisKind::Space))
                .collect();
        }
        let k = cols.len();
        let mut w = [[0.0; 4]; 4];
        (0..4).for_each(|d| w[d][d] = 1.0);
        for (ri, &r) in rows.iter().enumerate().take(k) {
            for (ci, &c) in cols.iter().enumerate() {
                w[k - 1 - ri][k - 1 - ci] = m[r][c];
            }
            w[k - 1 - ri][3] = m[r][n];
        }
        Some(w)
    }
}

/// Hex "RRGGBB", with or without '#'.
fn parse_color(v: &Value) -> Option<[u8; 3]> {
    let h = v.as_str()?.trim_start_matches('#');
    let hex = h.len() == 6 && h.bytes().all(|b| b.is_ascii_hexdigit());
    let byte = |k: usize| u8::from_str_radix(h.get(k..k + 2)?, 16).ok();
    hex.then(|| Some([byte(0)?, byte(2)?, byte(4)?])).flatten()
}

fn parse_channel(c: &Value) -> Channel {
    let label = match c.get("label") {
        Some(Value::String(s)) => Some(s.clone()),
        // SpatialData writes numbers.
        Some(x @ (Value::Number(_) | Value::Bool(_))) => Some(x.to_string()),
        _ => None,
    };
    let num = |k: &str| c.get("window")?.get(k)?.as_f64();
    let window = num("start").zip(num("end")).map(|(start, end)| {
        let (min, max) = (num("min").unwrap_or(start), num("max").unwrap_or(end));
        Window {
            start,
            end,
            min,
            max,
        }
    });
    let color = c.get("color").and_then(parse_color);
    let active = c.get("active").and_then(Value::as_bool);
    Channel {
        label,
        color,
        window,
        active,
    }
}

/// Classifies a group from its attributes and reads image metadata. Pass the `.zattrs`
/// object (v2) or the `attributes` of `zarr.json` (v3) with that store's `zarr_format`.
/// NGFF keys are read under "ome" (0.5+) or at the top (≤0.4) whatever the format, with a
/// warning on a mismatch, since early writers mixed them.
pub fn parse_attributes(attrs: &Value, zarr_format: u8) -> Result<Node> {
    if !(2..=3).contains(&zarr_format) {
        bail!("zarr_format", "is {zarr_format}, expected 2 or 3");
    }
    let top = obj(attrs, "attributes")?;
    let (root, version) = match top.get("ome") {
        Some(ome) => {
            let o = obj(ome, "ome")?;
            (
                o,
                o.get("version")
                    .map(|v| string(v, "ome.version"))
                    .transpose()?,
            )
        }
        None => (top, None),
    };
    if let Some(ms) = root.get("multiscales") {
        let items = list(ms, "multiscales")?;
        if items.is_empty() {
            bail!("multiscales", "is empty");
        }
        let misplaced = top.contains_key("ome") != (zarr_format == 3);
        let mut multiscales = Vec::with_capacity(items.len());
        for (i, m) in items.iter().enumerate() {
            let mut m = parse_multiscale(m, &format!("multiscales[{i}]"), version)?;
            if misplaced {
                warn!(
                    m.warnings,
                    "NGFF keys placed unlike a Zarr v{zarr_format} group's"
                );
            }
            multiscales.push(m);
        }
        let channels = root
            .get("omero")
            .and_then(|o| o.get("channels")?.as_array());
        let omero = channels.map(|c| Omero {
            channels: c.iter().map(parse_channel).collect(),
        });
        let labels = Vec::new();
        return Ok(Node::Image(Image {
            multiscales,
            omero,
            labels,
        }));
    }
    if let Some(l) = root.get("bioformats2raw.layout") {
        let layout = l.as_u64();
        let layout = layout.ok_or_else(|| type_err("bioformats2raw.layout", "an integer", l))?;
        return Ok(Node::Bioformats2Raw {
            layout,
            series: parse_series(attrs),
        });
    }
    Ok(match () {
        _ if root.contains_key("plate") => Node::Plate,
        _ if root.contains_key("well") => Node::Well,
        _ if root.contains_key("labels") => Node::Labels(parse_labels(attrs)),
        _ => Node::NotNgff,
    })
}

/// Strings of a list under `key`, at the top or under "ome"; non-strings are skipped.
fn string_list(attrs: &Value, key: &str) -> Vec<String> {
    let v = attrs.get(key).or_else(|| attrs.get("ome")?.get(key));
    let items = v
        .and_then(Value::as_array)
        .map(Vec::as_slice)
        .unwrap_or_default();
    items
        .iter()
        .filter_map(Value::as_str)
        .map(str::to_string)
        .collect()
}

/// Label image names from a `labels` group's attributes (`{"labels": [...]}`).
pub fn parse_labels(attrs: &Value) -> Vec<String> {
    string_list(attrs, "labels")
}

/// Series paths from a bioformats2raw `OME` group's attributes (`{"series": ["0", …]}`).
pub fn parse_series(attrs: &Value) -> Vec<String> {
    string_list(attrs, "series")
}

#[cfg(test)]
mod error_tests;
#[cfg(test)]
mod tests;
