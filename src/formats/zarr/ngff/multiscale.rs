//! One multiscale: its axes (named, or implied for 0.1–0.3), its
//! datasets' transforms composed per level, and 0.6's coordinate systems
//! and the chain that maps the levels' one to the output.

use super::*;

pub(super) fn parse_axes(v: &Value, field: &str, w: &mut Vec<String>) -> Result<Vec<Axis>> {
    let items = list(v, field)?;
    let count = items.len();
    if !(2..=5).contains(&count) {
        bail!(field, "has {count} axes, expected 2 to 5");
    }
    let mut axes = Vec::with_capacity(count);
    for (i, item) in items.iter().enumerate() {
        let f = format!("{field}[{i}]");
        if let Value::String(name) = item {
            axes.push(named_axis(name)); // 0.3 lists bare names
            continue;
        }
        let o = obj(item, &f)?;
        let mut axis = named_axis(member(o, "name", &f)?);
        match opt_str(o, "type", &f)?.map(|t| t.to_ascii_lowercase()) {
            Some(t) if t == "space" => axis.kind = AxisKind::Space,
            Some(t) if t == "time" => axis.kind = AxisKind::Time,
            Some(t) if t == "channel" => axis.kind = AxisKind::Channel,
            Some(t) => axis.kind = AxisKind::Other(t),
            None => warn!(w, "{f}: no type; inferred from the name"),
        }
        axis.unit = opt_str(o, "unit", &f)?;
        axes.push(axis);
    }
    Ok(axes)
}

pub(super) fn check_axes(axes: &[Axis], field: &str, w: &mut Vec<String>) -> Result<()> {
    let count = |k: AxisKind| axes.iter().filter(|a| a.kind == k).count();
    let space = count(AxisKind::Space);
    if !(2..=3).contains(&space) {
        bail!(field, "has {space} space axes, expected 2 or 3");
    }
    for (k, what) in [(AxisKind::Time, "time"), (AxisKind::Channel, "channel")] {
        if count(k) > 1 {
            bail!(field, "has more than one {what} axis");
        }
    }
    for (i, a) in axes.iter().enumerate() {
        if axes[..i].iter().any(|b| b.name == a.name) {
            bail!(field, "axis name '{}' repeats", a.name);
        }
    }
    let rank = |a: &Axis| match a.kind {
        AxisKind::Time => 0,
        AxisKind::Space => 2,
        _ => 1,
    };
    if axes.windows(2).any(|p| rank(&p[0]) > rank(&p[1])) {
        warn!(w, "{field}: not ordered time, channel/custom, space");
    }
    Ok(())
}

pub(super) fn parse_systems(v: &Value, field: &str, w: &mut Vec<String>) -> Result<Vec<System>> {
    let mut systems = Vec::new();
    for (i, s) in list(v, field)?.iter().enumerate() {
        let f = format!("{field}[{i}]");
        let so = obj(s, &f)?;
        let axes = parse_axes(get(so, "axes", &f)?, &format!("{f}.axes"), w)?;
        systems.push((member(so, "name", &f)?.to_string(), axes));
    }
    Ok(systems)
}

/// The first transform listed by a dataset.
pub(super) fn first_transform(d: &Value) -> Option<&Value> {
    d.get("coordinateTransformations")?.as_array()?.first()
}

pub(super) fn parse_multiscale(
    v: &Value,
    field: &str,
    root_version: Option<&str>,
) -> Result<Multiscale> {
    let (o, mut w) = (obj(v, field)?, Vec::new());
    let rfc5 = o.contains_key("coordinateSystems");
    let own = opt_str(o, "version", field)?;
    let version_text = root_version.map(str::to_string).or(own).unwrap_or_default();
    let (version, note) = Version::parse(&version_text);
    w.extend(note);
    let df = format!("{field}.datasets");
    let datasets = list(get(o, "datasets", field)?, &df)?;
    if datasets.is_empty() {
        bail!(df, "is empty");
    }
    let sys = Systems::of(o, field, datasets, &df, &mut w)?;
    let post_03 = !matches!(version, Version::V0_1 | Version::V0_2 | Version::V0_3);
    if !sys.axes.is_empty() {
        check_axes(&sys.axes, &format!("{field}.axes"), &mut w)?;
    } else if post_03 {
        warn!(
            w,
            "{field}: no axes although version '{version_text}' needs them"
        );
    }
    // Without axes (0.1/0.2) the count comes from a transform, if any, else the caller.
    let hint = first_transform(&datasets[0]).and_then(|t| {
        let v = t.get("scale").or(t.get("translation"))?;
        v.as_array().map(Vec::len)
    });
    let n = if sys.axes.is_empty() {
        hint.unwrap_or(0)
    } else {
        sys.axes.len()
    };
    if n > 5 {
        bail!(format!("{df}[0]"), "gives {n} values; at most 5 axes");
    }
    let mut levels = parse_levels(datasets, &df, n, post_03, &mut w)?;
    let mut affine = None;
    if let Some(g) = o.get("coordinateTransformations") {
        let gf = format!("{field}.coordinateTransformations");
        affine = global_transform(g, &gf, rfc5, &sys, n, &mut levels, &mut w)?;
    }
    let Systems {
        axes,
        coordinate_system,
        ..
    } = sys;
    let name = opt_str(o, "name", field)?;
    Ok(Multiscale {
        version,
        version_text,
        name,
        axes,
        coordinate_system,
        levels,
        affine,
        warnings: w,
    })
}

/// The axes the datasets are in: those of the coordinate system their
/// transforms name as output (RFC 5, else the last system), or the
/// multiscale's own axes before it.
struct Systems {
    axes: Vec<Axis>,
    coordinate_system: Option<String>,
    systems: Vec<System>,
}

impl Systems {
    fn of(
        o: &Obj,
        field: &str,
        datasets: &[Value],
        df: &str,
        w: &mut Vec<String>,
    ) -> Result<Systems> {
        let mut s = Systems {
            axes: Vec::new(),
            coordinate_system: None,
            systems: Vec::new(),
        };
        if let Some(cs) = o.get("coordinateSystems") {
            // Datasets map into the system their transforms name as output (the spec: the last).
            let csf = format!("{field}.coordinateSystems");
            s.systems = parse_systems(cs, &csf, w)?;
            let wanted = datasets.iter().find_map(first_transform);
            let wanted = wanted.and_then(|t| system_ref(t, "output"));
            let by_name = s.systems.iter().find(|s| Some(&s.0) == wanted.as_ref());
            let Some((name, a)) = by_name.or(s.systems.last()) else {
                bail!(csf, "is empty");
            };
            if wanted.is_some_and(|x| &x != name) {
                warn!(w, "{df}: output names no declared system; '{name}' used");
            }
            (s.axes, s.coordinate_system) = (a.clone(), Some(name.clone()));
        } else if let Some(a) = o.get("axes") {
            s.axes = parse_axes(a, &format!("{field}.axes"), w)?;
        }
        Ok(s)
    }
}

/// Each dataset's path and the scale and translation of its transforms
/// (`n` axes; a rotation or shear of one level is refused).
fn parse_levels(
    datasets: &[Value],
    df: &str,
    n: usize,
    post_03: bool,
    w: &mut Vec<String>,
) -> Result<Vec<Level>> {
    let mut levels = Vec::with_capacity(datasets.len());
    for (i, d) in datasets.iter().enumerate() {
        let f = format!("{df}[{i}]");
        let path = member(obj(d, &f)?, "path", &f)?.to_string();
        let tf = format!("{f}.coordinateTransformations");
        let items: Vec<&Value> = match d.get("coordinateTransformations") {
            Some(t) => list(t, &tf)?.iter().collect(),
            None => Vec::new(),
        };
        if items.is_empty() && post_03 {
            warn!(w, "{tf}: missing; scale 1 assumed");
        }
        let m = chain(&items, n, &tf)?;
        if !is_diagonal(&m) {
            return Err(unsupported(&tf, "rotation or shear of one level".into()));
        }
        let (scale, translation) = m
            .iter()
            .take(n)
            .enumerate()
            .map(|(k, r)| (r[k], r[n]))
            .unzip();
        levels.push(Level {
            path,
            scale,
            translation,
        });
    }
    Ok(levels)
}

/// The multiscale's own transforms (`g`, at `gf`): a scale and
/// translation folded into every level, or the affine to the output
/// system where they are not diagonal.
fn global_transform(
    g: &Value,
    gf: &str,
    rfc5: bool,
    sys: &Systems,
    n: usize,
    levels: &mut [Level],
    w: &mut Vec<String>,
) -> Result<Option<Affine>> {
    let items = list(g, gf)?;
    // 0.6 lists input→output transforms: follow the chain leaving the datasets' system,
    // skipping alternatives. Before 0.6 the list is steps applied in order.
    let (mut picked, mut current) = (Vec::new(), sys.coordinate_system.clone());
    for t in items {
        let input = system_ref(t, "input");
        if !rfc5 || input.is_none() || input == current {
            picked.push(t);
            current = system_ref(t, "output").or(current);
        }
    }
    let skipped = items.len() - picked.len();
    if skipped > 0 {
        warn!(w, "{gf}: {skipped} transform(s) off the chain ignored");
    }
    let m = chain(&picked, n, gf)?;
    if !is_diagonal(&m) {
        let out = current.filter(|c| rfc5 && Some(c) != sys.coordinate_system.as_ref());
        return affine_to(m, out, sys, n, gf, w).map(Some);
    }
    for lv in levels {
        for (a, row) in m.iter().enumerate().take(n) {
            lv.scale[a] *= row[a];
            lv.translation[a] = row[a] * lv.translation[a] + row[n];
        }
        let mut all = lv.scale.iter().chain(&lv.translation);
        if !all.all(|x| x.is_finite()) {
            bail!(gf, "overflows when applied to '{}'", lv.path);
        }
    }
    Ok(None)
}

/// The affine `m` to the output system `out` (the datasets' axes where it
/// is not declared), refused where it mixes space with other axes.
fn affine_to(
    m: Mat,
    out: Option<String>,
    sys: &Systems,
    n: usize,
    gf: &str,
    w: &mut Vec<String>,
) -> Result<Affine> {
    let axes = &sys.axes;
    let declared = sys.systems.iter().find(|s| Some(&s.0) == out.as_ref());
    let declared = declared.filter(|s| s.1.len() == n);
    if declared.is_none() {
        warn!(w, "{gf}: output system undeclared; the datasets' axes used");
    }
    let output_axes = declared.map_or_else(|| axes.clone(), |s| s.1.clone());
    check_axes(&output_axes, gf, w)?;
    let space = |a: &Axis| a.kind == AxisKind::Space;
    let mixed =
        |(r, c): (usize, usize)| space(&axes[c]) != space(&output_axes[r]) && m[r][c] != 0.0;
    let spaces = |a: &[Axis]| a.iter().filter(|a| space(a)).count();
    let pairs = (0..n).flat_map(|r| (0..n).map(move |c| (r, c)));
    if spaces(axes) != spaces(&output_axes) || pairs.into_iter().any(mixed) {
        let what = "a transform mixing space with other axes".into();
        return Err(unsupported(gf, what));
    }
    let (output, matrix) = (out.unwrap_or_default(), m[..n].to_vec());
    Ok(Affine {
        output,
        output_axes,
        matrix,
    })
}
