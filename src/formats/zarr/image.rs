//! An OME-NGFF image as a volume: level 0 of its first multiscale, the
//! coarser levels as mips where each halves every axis as volscope's chain
//! does, `world_from_voxel` from the level's scale and translation (and a
//! 0.6 affine after them), units in `metadata`, and the `omero` window of
//! the first shown channel as the default display.

use super::ngff::{self, AxisKind, Image, Multiscale};
use super::node::{self, Node};
use super::open;
use super::{load_levels, ZarrError};
use crate::formats::{FormatError, LoadOptions, Result};
use crate::volume::{Frame, Grid, Volume};
use serde_json::json;
use zarrs::storage::ReadableStorage;

/// The path of `child` under group `path`.
pub fn join(path: &str, child: &str) -> String {
    let p = path.trim_end_matches('/');
    format!("{p}/{}", child.trim_matches('/'))
}

/// The names volscope's axis roles read: `c` for a channel axis, `t` for
/// time, the space axes by their own names.
pub(super) fn role_names(ms: &Multiscale) -> std::result::Result<Vec<String>, ZarrError> {
    ms.axes
        .iter()
        .map(|a| match &a.kind {
            AxisKind::Channel => Ok("c".to_string()),
            AxisKind::Time => Ok("t".to_string()),
            AxisKind::Space if matches!(a.name.as_str(), "x" | "y" | "z") => Ok(a.name.clone()),
            AxisKind::Space => Err(ZarrError::Unsupported(format!(
                "a space axis named {:?} (volscope places x, y and z)",
                a.name
            ))),
            AxisKind::Other(k) => Err(ZarrError::Unsupported(format!(
                "an axis {:?} of type {k:?} (volscope reads space, channel and time axes)",
                a.name
            ))),
        })
        .collect()
}

/// Load image `img` of the group at `path`.
pub fn load(
    store: &ReadableStorage,
    path: &str,
    group: &Node,
    img: Image,
    opts: &LoadOptions,
    mut notes: Vec<String>,
) -> Result<Volume> {
    let mut ms = img
        .multiscales
        .into_iter()
        .next()
        .ok_or_else(|| FormatError::invalid("the image's multiscales list is empty"))?;
    let all_paths: Vec<String> = ms.levels.iter().map(|l| join(path, &l.path)).collect();
    let level = opts.level.min(all_paths.len().saturating_sub(1));
    let level_paths = &all_paths[level..];
    let first = level_paths
        .first()
        .ok_or_else(|| FormatError::invalid("the multiscale lists no datasets"))?;
    let array = open::array(store, first, &mut notes)?;
    ms.resolve_ndim(array.shape().len())
        .map_err(|e| FormatError::invalid(e.to_string()))?;
    let names = role_names(&ms)?;
    let mut shapes = vec![array.shape().to_vec()];
    for p in &level_paths[1..] {
        let a = open::array(store, p, &mut Vec::new())?;
        if a.shape().len() != shapes[0].len() {
            return Err(FormatError::invalid(format!(
                "level {p} has {} axes, level 0 {}",
                a.shape().len(),
                shapes[0].len()
            )));
        }
        shapes.push(a.shape().to_vec());
    }
    let mut v = load_levels(store, level_paths, &shapes, &names, opts, &mut notes)?;
    v.format = "ome-zarr".into();
    v.grid = grid_of(&ms, level, v.grid.dims, &names, &mut notes);
    let mut all_shapes = Vec::with_capacity(all_paths.len());
    for p in &all_paths[..level] {
        all_shapes.push(open::array(store, p, &mut Vec::new())?.shape().to_vec());
    }
    all_shapes.extend(shapes);
    describe(&mut v, &ms, &all_paths, &all_shapes, level, group);
    if level > 0 {
        v.metadata.push((
            "level".into(),
            format!("{level} of {} (0 is full resolution)", all_paths.len()),
        ));
    }
    if let Some(o) = &img.omero {
        omero(&mut v, o);
    }
    if !img.labels.is_empty() {
        v.metadata.push(("labels".into(), img.labels.join(", ")));
    }
    notes.extend(ms.warnings.iter().cloned());
    v.warnings.extend(notes);
    Ok(v)
}

/// Level `level`'s placement. The multiscale's own map is used where its space
/// axes are stored z, y, x (or y, x), the order it assumes; otherwise each
/// named axis gets its scale and translation.
pub(super) fn grid_of(
    ms: &Multiscale,
    level: usize,
    dims: crate::volume::Dims,
    names: &[String],
    notes: &mut Vec<String>,
) -> Grid {
    let space: Vec<&str> = names
        .iter()
        .map(String::as_str)
        .filter(|n| matches!(*n, "x" | "y" | "z"))
        .collect();
    let ordered = space == ["z", "y", "x"] || space == ["y", "x"];
    if ordered {
        if let Some(m) = ms.world_affine(level) {
            let columns = [0, 1, 2].map(|a| [m[0][a], m[1][a], m[2][a]]);
            return Grid::from_columns(dims, columns, [m[0][3], m[1][3], m[2][3]], Frame::None);
        }
    }
    if ms.affine.is_some() {
        notes.push(
            "the image's affine is not applied: its space axes are not stored z, y, x".into(),
        );
    }
    let lv = &ms.levels[level];
    let mut spacing = [1.0; 3];
    let mut origin = [0.0; 3];
    for (a, n) in names.iter().enumerate() {
        if let Some(x) = ["x", "y", "z"].iter().position(|s| s == n) {
            spacing[x] = lv.scale.get(a).copied().unwrap_or(1.0);
            origin[x] = lv.translation.get(a).copied().unwrap_or(0.0);
        }
    }
    let columns = [0, 1, 2].map(|a| {
        let mut c = [0.0; 3];
        c[a] = spacing[a];
        c
    });
    Grid::from_columns(dims, columns, origin, Frame::None)
}

fn describe(
    v: &mut Volume,
    ms: &Multiscale,
    paths: &[String],
    shapes: &[Vec<u64>],
    level: usize,
    g: &Node,
) {
    v.metadata
        .push(("zarr format".into(), g.format.to_string()));
    v.metadata
        .push(("ngff version".into(), ms.version_text.clone()));
    if let Some(n) = &ms.name {
        v.metadata.push(("name".into(), n.clone()));
    }
    let axes: Vec<String> = ms
        .axes
        .iter()
        .map(|a| match &a.unit {
            Some(u) => format!("{} ({u})", a.name),
            None => a.name.clone(),
        })
        .collect();
    v.metadata.push(("axes".into(), axes.join(", ")));
    let unit_of = |k: AxisKind| -> Option<String> {
        let mut us = ms
            .axes
            .iter()
            .filter(|a| a.kind == k)
            .filter_map(|a| a.unit.clone());
        let u = us.next()?;
        us.all(|x| x == u)
            .then(|| ngff::unit_symbol(&u).to_string())
    };
    if let Some(u) = unit_of(AxisKind::Space) {
        v.metadata.push(("space units".into(), u));
    }
    if let Some(u) = unit_of(AxisKind::Time) {
        v.metadata.push(("time units".into(), u));
    }
    let factors = ngff::level_factors(shapes);
    v.source.contents_kind = "levels";
    v.source.chosen = Some((level, paths[level].clone()));
    let mips = level..level + v.levels.len();
    v.source.contents = paths
        .iter()
        .zip(shapes)
        .enumerate()
        .map(|(i, (p, s))| {
            let lv = &ms.levels[i];
            json!({"path": p, "shape": s, "scale": lv.scale, "translation": lv.translation,
                   "downsampling": factors.get(i), "loaded": mips.contains(&i)})
        })
        .collect();
}

/// Channel names and colours in `metadata`; the window of the first active
/// channel becomes the default display ("window", as DICOM's is read).
fn omero(v: &mut Volume, o: &ngff::Omero) {
    let names: Vec<String> = o
        .channels
        .iter()
        .enumerate()
        .map(|(i, c)| c.label.clone().unwrap_or_else(|| format!("channel {i}")))
        .collect();
    if !names.is_empty() {
        v.metadata.push(("channel names".into(), names.join(", ")));
    }
    let colours: Vec<String> = o
        .channels
        .iter()
        .filter_map(|c| c.color.map(|[r, g, b]| format!("#{r:02X}{g:02X}{b:02X}")))
        .collect();
    if colours.len() == o.channels.len() && !colours.is_empty() {
        v.metadata
            .push(("channel colours".into(), colours.join(", ")));
    }
    // Colours and windows go to the display where each omero channel is one
    // of the volume's channels (a c axis of at most 4, de-interleaved).
    if o.channels.len() == v.channels as usize {
        v.channel_display = o
            .channels
            .iter()
            .map(|c| crate::volume::ChannelDisplay {
                name: c.label.clone(),
                colour: c.color.map(|rgb| rgb.map(|x| x as f32 / 255.0)),
                window: c
                    .window
                    .as_ref()
                    .filter(|w| w.end > w.start && w.start.is_finite() && w.end.is_finite())
                    .map(|w| [w.start, w.end]),
            })
            .collect();
        // Stains are independent measures, not colour and opacity.
        if v.channel_display.iter().any(|d| d.colour.is_some()) {
            v.semantics = crate::volume::ChannelSemantics::Scalar;
        }
    }
    let shown = o
        .channels
        .iter()
        .find(|c| c.active != Some(false) && c.window.is_some())
        .and_then(|c| c.window.as_ref());
    if let Some(w) = shown {
        if w.end > w.start && w.start.is_finite() && w.end.is_finite() {
            let centre = (w.start + w.end) / 2.0;
            v.metadata.push((
                "window".into(),
                format!("center {centre} width {}", w.end - w.start),
            ));
        }
    }
}

/// The series of a bioformats2raw group: those it lists, else "0", "1", …
/// while they exist (at most 256 are looked for).
pub fn series(store: &ReadableStorage, path: &str, listed: Vec<String>) -> Result<Vec<String>> {
    if !listed.is_empty() {
        return Ok(listed);
    }
    if let Some(ome) = node::at(store, &join(path, "OME"))? {
        let s = ngff::parse_series(&ome.attrs);
        if !s.is_empty() {
            return Ok(s);
        }
    }
    let mut out = Vec::new();
    for i in 0..256 {
        if node::at(store, &join(path, &i.to_string()))?.is_none() {
            break;
        }
        out.push(i.to_string());
    }
    Ok(out)
}
