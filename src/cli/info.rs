//! `volscope info`: what a volume is, in words or as stable JSON.

use super::InputArgs;
use crate::formats::human_bytes;
use crate::volume::Volume;
use crate::volume::{sig6, sig6_triple};
use anyhow::Result;
use clap::Args;
use serde_json::json;

/// Arguments of `volscope info`.
#[derive(Args, Debug)]
pub struct InfoArgs {
    #[command(flatten)]
    input: InputArgs,
    /// Print JSON with the stable field names documented in the README.
    #[arg(long)]
    json: bool,
    /// Print how long the load and the statistics took.
    #[arg(long)]
    timing: bool,
    /// Print the values at voxel I,J,K (repeatable): the CLI's probe.
    #[arg(long = "probe", value_name = "I,J,K")]
    probes: Vec<String>,
}

/// One `--probe` voxel, checked against the dimensions.
fn parse_probe(text: &str, v: &Volume) -> Result<[u32; 3]> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [i, j, k] = parts.as_slice() else {
        anyhow::bail!("--probe {text}: expected I,J,K");
    };
    let d = v.dims().to_array();
    let mut ijk = [0u32; 3];
    for (a, t) in [i, j, k].into_iter().enumerate() {
        let n: u32 = t
            .parse()
            .map_err(|_| anyhow::anyhow!("--probe {text}: '{t}' is not a voxel index"))?;
        if n >= d[a] {
            anyhow::bail!(
                "--probe {text}: index {n} is outside the volume ({} voxels along {})",
                d[a],
                ["i", "j", "k"][a]
            );
        }
        ijk[a] = n;
    }
    Ok(ijk)
}

/// A number for JSON, with NaN and infinities as the strings "nan", "inf"
/// and "-inf" (JSON has no such numbers).
fn number(x: f32) -> serde_json::Value {
    if x.is_nan() {
        json!("nan")
    } else if x.is_infinite() {
        json!(if x > 0.0 { "inf" } else { "-inf" })
    } else {
        json!(x as f64)
    }
}

/// The probe's JSON: the value a shader reads, the value as stored (the
/// integer for integer data) and the world position in the file's frame.
fn probe_json(v: &Volume, ijk: [u32; 3]) -> serde_json::Value {
    let [i, j, k] = ijk;
    let value: Vec<_> = (0..v.channels)
        .map(|c| number(v.value(i, j, k, c)))
        .collect();
    let stored: Vec<_> = (0..v.channels)
        .map(|c| number(v.data().get(v.index(i, j, k, c), false)))
        .collect();
    let world = v.grid.world_from_voxel(ijk.map(f64::from));
    json!({"ijk": ijk, "value": value, "stored": stored, "world": world})
}

/// Run `info`.
pub fn run(a: InfoArgs) -> Result<()> {
    let t0 = std::time::Instant::now();
    let v = a.input.load()?;
    let load_secs = t0.elapsed().as_secs_f64();
    let t1 = std::time::Instant::now();
    v.stats();
    let stats_secs = t1.elapsed().as_secs_f64();
    let probes = a
        .probes
        .iter()
        .map(|p| parse_probe(p, &v))
        .collect::<Result<Vec<_>>>()?;
    if a.json {
        let mut j = to_json(&v);
        if !probes.is_empty() {
            j["probes"] = probes.iter().map(|&p| probe_json(&v, p)).collect();
        }
        if a.timing {
            j["timing"] = json!({"load_secs": load_secs, "stats_secs": stats_secs,
                "load_gb_per_sec": (v.bytes_in_memory() + v.bytes_mapped()) as f64 / load_secs / 1e9});
        }
        println!("{}", serde_json::to_string_pretty(&j)?);
    } else {
        print!("{}", describe(&v));
        for &p in &probes {
            let j = probe_json(&v, p);
            let w = v.grid.world_from_voxel(p.map(f64::from));
            let names = v.grid.frame.axis_names();
            println!(
                "probe {},{},{}: {} (stored {}) at {} {}, {} {}, {} {}",
                p[0],
                p[1],
                p[2],
                readable(&j["value"]),
                readable(&j["stored"]),
                names[0],
                sig6(w[0]),
                names[1],
                sig6(w[1]),
                names[2],
                sig6(w[2])
            );
        }
        if a.timing {
            // A mapped level 0 is read by the statistics, not the load.
            let rate = if v.bytes_mapped() > 0 {
                "level 0 mapped".to_string()
            } else {
                format!("{:.2} GB/s", v.bytes_in_memory() as f64 / load_secs / 1e9)
            };
            println!(
                "load:      {:.3} ms ({rate})\nstats:     {:.3} ms",
                load_secs * 1e3,
                stats_secs * 1e3
            );
        }
    }
    Ok(())
}

fn finite(x: f64) -> serde_json::Value {
    if x.is_finite() {
        json!(x)
    } else {
        serde_json::Value::Null
    }
}

/// The `--json` document. Field names are stable (see README).
pub fn to_json(v: &Volume) -> serde_json::Value {
    let d = v.dims();
    let mut doc = json!({
        "format": v.format,
        "dims": [d.w, d.h, d.d],
        "channels": v.channels,
        "sample_type": v.sample_type().name(),
        "normalized": v.normalized,
        "srgb": v.srgb,
        "semantics": v.semantics,
        "compressed": v.compressed.as_ref().map(|c| c.format.name()),
        "spacing": v.grid.spacing,
        "origin": v.grid.origin,
        "space_unit": v.length_unit(),
        "world_from_voxel": v.grid.world_from_voxel_matrix(),
        "frame": v.grid.frame.name(),
        "axis_codes": v.grid.axis_codes().map(|c| c.map(|c| c.to_string())),
        "oblique_degrees": v.grid.oblique_degrees(),
        "mip_levels": v.mip_levels(),
        "bytes": v.bytes_in_memory(),
        "bytes_mapped": v.bytes_mapped(),
        "channels_stats": v.stats().iter().map(|s| json!({
            "min": finite(s.min), "max": finite(s.max), "mean": finite(s.mean),
            "nan": s.nan, "inf": s.inf,
        })).collect::<Vec<_>>(),
        "index_origin": v.source.index_origin,
        "active_voxels": v.source.active_voxels,
        "active_stats": v.source.active_stats.map(|a| json!({
            "min": finite(a.min), "max": finite(a.max), "mean": finite(a.mean),
        })),
        "metadata": v.metadata.iter().map(|(k, val)| (k.clone(), json!(val))).collect::<serde_json::Map<_, _>>(),
        "recipe": v.recipe.as_ref().map(|r| r.pairs.iter().map(|(k, val)| (k.clone(), json!(val))).collect::<serde_json::Map<_, _>>()),
        "warnings": v.warnings,
    });
    let s = &v.source;
    if !s.contents.is_empty() {
        doc[s.contents_kind] = json!(s.contents);
    }
    if let Some((i, name)) = &s.chosen {
        let (index_key, name_key) = match s.contents_kind {
            "grids" => ("grid_index", "grid"),
            "datasets" => ("dataset_index", "dataset"),
            "levels" => ("level_index", "level"),
            _ => ("array_index", "array"),
        };
        doc[index_key] = json!(i);
        doc[name_key] = json!(name);
    }
    doc
}

/// The human-readable description.
pub fn describe(v: &Volume) -> String {
    use std::fmt::Write;
    let d = v.dims();
    let mut s = String::new();
    let ty = type_name(v);
    let _ = writeln!(s, "format:    {}", v.format);
    if let Some(c) = &v.compressed {
        let _ = writeln!(
            s,
            "blocks:    {} (kept for GPU upload; decoded to {ty})",
            c.format.name()
        );
    }
    let _ = writeln!(
        s,
        "dims:      {d} ({} voxels)",
        d.voxel_count().unwrap_or(0)
    );
    let _ = writeln!(s, "channels:  {} ({:?})", v.channels, v.semantics);
    let _ = writeln!(s, "type:      {ty}");
    describe_grid(v, &mut s);
    describe_source(v, &mut s);
    let _ = writeln!(s, "mips:      {}", v.mip_levels());
    let _ = writeln!(
        s,
        "memory:    {} ({} bytes)",
        human_bytes(v.bytes_in_memory()),
        v.bytes_in_memory()
    );
    if v.bytes_mapped() > 0 {
        let _ = writeln!(
            s,
            "mapped:    {} of level 0, read from the file on demand",
            human_bytes(v.bytes_mapped())
        );
    }
    if let Some(r) = &v.recipe {
        let _ = writeln!(s, "recipe:    {} (the bake that made it)", r.kind());
        for (k, val) in r.pairs.iter().filter(|(k, _)| k != "kind") {
            let _ = writeln!(s, "  {k}: {val}");
        }
    }
    let in_recipe = |k: &str, val: &str| v.recipe.as_ref().is_some_and(|r| r.get(k) == Some(val));
    let shown: Vec<_> = v
        .metadata
        .iter()
        .filter(|(k, val)| !in_recipe(k, val))
        .collect();
    if !shown.is_empty() {
        let _ = writeln!(s, "metadata:");
        for (k, val) in shown {
            let _ = writeln!(s, "  {k}: {val}");
        }
    }
    const NAMES: [&str; 4] = ["R", "G", "B", "A"];
    for (c, st) in v.stats().iter().enumerate() {
        let _ = writeln!(
            s,
            "channel {}: min {} max {} mean {} nan {} inf {}",
            NAMES[c],
            sig6(st.min),
            sig6(st.max),
            sig6(st.mean),
            st.nan,
            st.inf
        );
    }
    for w in &v.warnings {
        let _ = writeln!(s, "warning:   {w}");
    }
    s
}

/// The sample type as `info` names it: the scalar type, then snorm, unorm
/// or integer for non-float types, then sRGB where it applies.
fn type_name(v: &Volume) -> String {
    format!(
        "{}{}{}",
        v.sample_type(),
        match (v.sample_type().is_float(), v.normalized) {
            (true, _) => "",
            (false, true) =>
                if matches!(
                    v.sample_type(),
                    crate::volume::SampleType::I8 | crate::volume::SampleType::I16
                ) {
                    " snorm"
                } else {
                    " unorm"
                },
            (false, false) => " integer",
        },
        if v.srgb { " sRGB" } else { "" }
    )
}

/// Spacing, origin, frame and the world-from-voxel affine's three rows.
fn describe_grid(v: &Volume, s: &mut String) {
    use std::fmt::Write;
    let sp = v.grid.spacing;
    let o = v.grid.origin;
    let unit = v.length_unit().map(|u| format!(" {u}")).unwrap_or_default();
    let _ = writeln!(s, "spacing:   {}{unit}", sig6_triple(sp, " x "));
    let _ = writeln!(s, "origin:    {}{unit}", sig6_triple(o, ", "));
    let g = &v.grid;
    let codes = g
        .axis_codes()
        .map_or("none".to_string(), |c| c.iter().collect::<String>());
    let _ = writeln!(
        s,
        "frame:     {} (axis codes {codes}, oblique {:.2}°)",
        g.frame.name(),
        g.oblique_degrees()
    );
    for (r, row) in g.world_from_voxel_matrix().iter().enumerate().take(3) {
        let _ = writeln!(
            s,
            "{}[{:>10.4} {:>10.4} {:>10.4} {:>10.4}]",
            if r == 0 { "affine:    " } else { "           " },
            row[0],
            row[1],
            row[2],
            row[3]
        );
    }
}

/// Index origin, active voxels, and the file's other grids, datasets or
/// arrays, one line each with the chosen one marked.
fn describe_source(v: &Volume, s: &mut String) {
    use std::fmt::Write;
    let src = &v.source;
    if let Some(o) = src.index_origin {
        let _ = writeln!(
            s,
            "index:     voxel 0 is the file's ({}, {}, {})",
            o[0], o[1], o[2]
        );
    }
    if let Some(n) = src.active_voxels {
        let _ = write!(s, "active:    {n} voxels");
        if let Some(a) = src.active_stats {
            let _ = write!(
                s,
                ", min {} max {} mean {}",
                sig6(a.min),
                sig6(a.max),
                sig6(a.mean)
            );
        }
        let _ = writeln!(s);
    }
    if src.contents.is_empty() {
        return;
    }
    let _ = writeln!(s, "{}:", src.contents_kind);
    for (i, item) in src.contents.iter().enumerate() {
        let mark = if src.chosen.as_ref().is_some_and(|c| c.0 == i) {
            '*'
        } else {
            ' '
        };
        let fields = item
            .as_object()
            .map(|o| {
                o.iter()
                    .filter(|(_, val)| !val.is_null())
                    .map(|(k, val)| match val {
                        serde_json::Value::String(t) => format!("{k} {t}"),
                        other => format!("{k} {other}"),
                    })
                    .collect::<Vec<_>>()
                    .join(", ")
            })
            .unwrap_or_default();
        let _ = writeln!(s, " {mark}{i:>3}  {fields}");
    }
}

/// A probe's JSON value for reading: numbers to six significant digits,
/// lists of them in brackets (the JSON keeps full precision).
fn readable(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Number(n) => n.as_f64().map_or_else(|| n.to_string(), sig6),
        serde_json::Value::Array(a) => {
            let items: Vec<String> = a.iter().map(readable).collect();
            format!("[{}]", items.join(", "))
        }
        other => other.to_string(),
    }
}
