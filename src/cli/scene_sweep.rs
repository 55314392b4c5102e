//! `volscope scene --sweep OUT`: the storage advisor's question answered on
//! the lit surface. The tube light on the bumped wall and the point light
//! on the floor, baked at 16³ … 256³ in the formats that hold them
//! (RGBA8, RGBA16F, BC1, BC3 for the light vectors; R8, R16F, BC4 for the
//! attenuation, and an octant mirrored once), each measured against the
//! analytic effect over the lit pixels. Writes sweep.csv, sweep.json and
//! sweep.svg (error against bytes).

use crate::bake::{bake, BakeOptions, Kind, TexelFormat};
use crate::render::scene_pass::ScenePass;
use crate::render::{Address, Camera, GpuContext, UploadOptions, VolumeTexture};
use crate::scene::compare::{shade_all, surface_error, surfaces};
use crate::scene::geometry::Shape;
use crate::scene::shade::from_analytic;
use crate::scene::{Analytic, Effect, Placement, Use};
use crate::volume::{BcFormat, Volume};
use anyhow::{Context, Result};
use serde::Serialize;
use std::path::Path;

/// One baked variant measured.
#[derive(Debug, Clone, Serialize)]
pub struct SweepRow {
    /// The use.
    pub usage: String,
    /// Edge length.
    pub size: u32,
    /// Storage format.
    pub format: String,
    /// An octant, mirrored once.
    pub mirror_once: bool,
    /// Bytes of the texture.
    pub bytes: u64,
    /// Median time of the scene pass's draw, ms (GPU timestamps where
    /// the adapter has them, else submit to finished).
    pub ms: f64,
    /// Largest error over the lit surface, 8-bit steps.
    pub max_lsb: f64,
    /// RMS error, 8-bit steps.
    pub rms_lsb: f64,
}

/// How a variant is stored.
#[derive(Debug, Clone, Copy)]
enum Store {
    Plain(TexelFormat),
    Bc(BcFormat, TexelFormat),
}

impl Store {
    fn name(self) -> String {
        match self {
            Self::Plain(f) => f.name().to_string(),
            Self::Bc(b, _) => b.name().to_ascii_lowercase(),
        }
    }
}

fn variant(kind: Kind, n: u32, store: Store) -> Result<(Volume, u64)> {
    let base = match store {
        Store::Plain(f) | Store::Bc(_, f) => f,
    };
    let v = bake(
        kind,
        &BakeOptions {
            size: Some(n),
            format: Some(base),
            ..BakeOptions::default()
        },
        None,
    )?;
    match store {
        Store::Plain(_) => {
            let bytes = v.levels[0].byte_len() as u64;
            Ok((v, bytes))
        }
        Store::Bc(bc, _) => {
            let dds = crate::formats::dds::encode(&v, Some(bc))?;
            let back = crate::formats::dds::load_bytes(&dds, &Default::default())?;
            let blocks = (n.div_ceil(4) as u64).pow(2) * n as u64;
            let per = match bc {
                BcFormat::Bc1 { .. } | BcFormat::Bc4 { .. } => 8,
                _ => 16,
            };
            Ok((back, blocks * per))
        }
    }
}

/// The analytic functions, cameras and effects the sweep's cases share.
struct Setups {
    tube: Analytic,
    point: Analytic,
    wall_cam: Camera,
    floor_cam: Camera,
    tube_effect: Effect,
    floor_effect: Effect,
    octant_effect: Effect,
}

/// The tube light on the bumped wall, the point light on the floor, and
/// the floor lit by an octant mirrored once, as `scene`'s defaults set them.
fn setups() -> Setups {
    let o = BakeOptions::default();
    let floor_effect = Effect {
        usage: Use::Attenuation,
        placement: Placement::parse("0,-0.6,0,0,0,0,1.2").unwrap_or_default(),
        ..Effect::default()
    };
    Setups {
        tube: Analytic::TubeLight {
            a: o.a,
            b: o.b,
            radius: 0.5,
        },
        point: Analytic::PointLight {
            curve: o.curve,
            radius: 1.0,
            k: o.falloff_k,
        },
        wall_cam: Camera {
            azimuth_deg: 0.0,
            elevation_deg: 10.0,
            distance: 1.6,
            ..Camera::default()
        },
        floor_cam: Camera::default(),
        tube_effect: Effect {
            usage: Use::LightVector,
            placement: Placement::parse("0,0,-0.3,0,0,0,1.5").unwrap_or_default(),
            bump: 0.3,
            ..Effect::default()
        },
        octant_effect: Effect {
            octant: true,
            address: [Address::MirrorOnce; 3],
            ..floor_effect.clone()
        },
        floor_effect,
    }
}

/// One bake and storage, the scene it lights and the function it is
/// measured against.
struct Case<'a> {
    kind: Kind,
    store: Store,
    effect: &'a Effect,
    analytic: &'a Analytic,
    shape: Shape,
    cam: &'a Camera,
    /// An octant, mirrored once.
    mirror: bool,
}

/// The tube light stored as `store`, on the wall.
fn tube_case(s: &Setups, store: Store) -> Case<'_> {
    Case {
        kind: Kind::TubeLight,
        store,
        effect: &s.tube_effect,
        analytic: &s.tube,
        shape: Shape::Wall,
        cam: &s.wall_cam,
        mirror: false,
    }
}

/// The point light stored as `store`, on the floor.
fn point_case(s: &Setups, store: Store) -> Case<'_> {
    Case {
        kind: Kind::PointLight,
        store,
        effect: &s.floor_effect,
        analytic: &s.point,
        shape: Shape::Floor,
        cam: &s.floor_cam,
        mirror: false,
    }
}

/// Every case the sweep measures: the light vectors in RGBA8, RGBA16F,
/// BC1 and BC3, the attenuation in R8, R16F and BC4, and its octant.
fn cases(s: &Setups) -> Vec<Case<'_>> {
    vec![
        tube_case(s, Store::Plain(TexelFormat::Rgba8)),
        tube_case(s, Store::Plain(TexelFormat::Rgba16f)),
        tube_case(
            s,
            Store::Bc(BcFormat::Bc1 { srgb: false }, TexelFormat::Rgba8),
        ),
        tube_case(
            s,
            Store::Bc(BcFormat::Bc3 { srgb: false }, TexelFormat::Rgba8),
        ),
        point_case(s, Store::Plain(TexelFormat::R8)),
        point_case(s, Store::Plain(TexelFormat::R16f)),
        point_case(
            s,
            Store::Bc(BcFormat::Bc4 { signed: false }, TexelFormat::R8),
        ),
        Case {
            kind: Kind::SphereOctant,
            effect: &s.octant_effect,
            mirror: true,
            ..point_case(s, Store::Plain(TexelFormat::R8))
        },
    ]
}

/// Run the sweep into `out`; `quick` stops at 64³.
pub fn run(ctx: &GpuContext, out: &Path, quick: bool) -> Result<Vec<SweepRow>> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let pass = ScenePass::new(ctx)?;
    let sizes: &[u32] = if quick {
        &[16, 32, 64]
    } else {
        &[16, 32, 64, 128, 256]
    };
    let s = setups();
    let mut rows = Vec::new();
    let mut timing = "wall";
    for case in cases(&s) {
        let mesh = case.shape.mesh();
        for &n in sizes {
            let (row, t) = measure(ctx, &pass, &case, &mesh, n)?;
            rows.push(row);
            timing = t;
        }
    }
    write_tables(ctx, out, &rows, timing)?;
    plot(&out.join("sweep.svg"), &rows)?;
    Ok(rows)
}

/// One case baked at `n`³ (half that for the octant), drawn once to warm
/// up and three times to time, and measured over the lit pixels; with the
/// timing the frames used.
fn measure(
    ctx: &GpuContext,
    pass: &ScenePass,
    case: &Case,
    mesh: &crate::scene::geometry::Mesh,
    n: u32,
) -> Result<(SweepRow, &'static str)> {
    let (effect, cam) = (case.effect, case.cam);
    // The octant holds one eighth of the texels for the same detail.
    let n_eff = if case.mirror { (n / 2).max(2) } else { n };
    let (v, bytes) = variant(case.kind, n_eff, case.store)?;
    let vt = VolumeTexture::new(
        ctx,
        &v,
        UploadOptions {
            mips: false,
            premultiply: false,
            use_bc: true,
        },
    )?;
    let mut times = Vec::new();
    let mut img = None;
    let mut timing = "wall";
    // One frame to warm up, then the median of three.
    pass.render(ctx, &vt, mesh, effect, cam, 256, 256)?;
    for _ in 0..3 {
        let f = pass.render(ctx, &vt, mesh, effect, cam, 256, 256)?;
        times.push(f.ms);
        timing = f.timing;
        img = Some(f);
    }
    let img = img.context("no frame")?;
    let s = surfaces(&img.position, &img.normal, &img.tangent);
    let exact = shade_all(effect, &s, img.eye, from_analytic(effect, case.analytic));
    let e = surface_error(&img.colour, &exact, &s, 256);
    let row = SweepRow {
        usage: effect.usage.name().into(),
        size: n_eff,
        format: case.store.name(),
        mirror_once: case.mirror,
        bytes,
        ms: super::bench::median(&mut times),
        max_lsb: e.max_lsb,
        rms_lsb: e.rms_lsb,
    };
    Ok((row, timing))
}

/// sweep.csv and sweep.json (with the adapter and how the frames were timed).
fn write_tables(ctx: &GpuContext, out: &Path, rows: &[SweepRow], timing: &str) -> Result<()> {
    let mut csv = String::from("use,size,format,mirror_once,bytes,ms,max_lsb,rms_lsb\n");
    for r in rows {
        csv += &format!(
            "{},{},{},{},{},{:.3},{:.3},{:.4}\n",
            r.usage, r.size, r.format, r.mirror_once, r.bytes, r.ms, r.max_lsb, r.rms_lsb
        );
    }
    std::fs::write(out.join("sweep.csv"), csv)?;
    std::fs::write(
        out.join("sweep.json"),
        serde_json::to_string_pretty(&serde_json::json!({
            "adapter": ctx.describe(),
            "image": [256, 256],
            "timing": format!("{timing}: the scene pass's draw, median of 3 after one warm-up (timestamp = GPU timestamps around the pass; wall = submit to finished)"),
            "rows": rows,
        }))?,
    )?;
    Ok(())
}

/// RMS error against bytes, log-log, one line per use and format.
fn plot(path: &Path, rows: &[SweepRow]) -> Result<()> {
    use plotters::prelude::*;
    let err = |e: String| anyhow::anyhow!("drawing {}: {e}", path.display());
    let fin: Vec<&SweepRow> = rows.iter().filter(|r| r.rms_lsb > 0.0).collect();
    let (b0, b1) = fin.iter().fold((f64::INFINITY, 0.0f64), |(a, b), r| {
        (a.min(r.bytes as f64), b.max(r.bytes as f64))
    });
    let (e0, e1) = fin.iter().fold((f64::INFINITY, 0.0f64), |(a, b), r| {
        (a.min(r.rms_lsb), b.max(r.rms_lsb))
    });
    let (b0, b1, e0, e1) = if fin.is_empty() {
        (1.0, 10.0, 0.1, 10.0)
    } else {
        (b0, b1, e0, e1)
    };
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "baking error on the lit surface vs texture bytes",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (b0 * 0.8..b1 * 1.25).log_scale(),
            (e0 * 0.8..e1 * 1.25).log_scale(),
        )
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("bytes")
        .y_desc("RMS error (8-bit steps)")
        .draw()
        .map_err(|e| err(e.to_string()))?;
    let mut keys: Vec<(String, String, bool)> = fin
        .iter()
        .map(|r| (r.usage.clone(), r.format.clone(), r.mirror_once))
        .collect();
    keys.dedup();
    for (i, (u, f, m)) in keys.iter().enumerate() {
        let colour = Palette99::pick(i);
        let pts: Vec<(f64, f64)> = fin
            .iter()
            .filter(|r| &r.usage == u && &r.format == f && r.mirror_once == *m)
            .map(|r| (r.bytes as f64, r.rms_lsb))
            .collect();
        chart
            .draw_series(LineSeries::new(pts, colour.stroke_width(2)))
            .map_err(|e| err(e.to_string()))?
            .label(format!("{u} {f}{}", if *m { " mirror-once" } else { "" }))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(e.to_string()))?;
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}
