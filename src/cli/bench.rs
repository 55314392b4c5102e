//! `volscope bench`: speed against accuracy. Sweeps slice count,
//! classification, target format, path and early termination over a few
//! volumes, times each frame on the GPU and measures its error against the
//! reference integrator ([`crate::reference`]), then writes bench.csv,
//! bench.json, a Pareto plot (pareto.svg) and a markdown summary.

use crate::bake::{self, BakeOptions, Kind};
use crate::reference::{self, compare, RefOptions, RefVolume};
use crate::render::renderer::Scene;
use crate::render::timing::{pick_ms, GpuTimer};
use crate::render::{
    read_target, Camera, Classify, ContextOptions, GpuContext, RenderPath, RenderSettings, Target,
    TargetFormat, TfTextures, UploadOptions, VolumeRenderer, VolumeTexture,
};
use crate::tf::{self, TransferFunction};
use crate::volume::Volume;
use anyhow::{Context, Result};
use clap::Args;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `volscope bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// A short sweep (64 and 256 slices) that finishes in about a minute.
    #[arg(long)]
    pub quick: bool,
    /// A middle sweep (32, 128 and 512 slices): the full one takes the
    /// better part of an hour on a busy 2-core lavapipe machine.
    #[arg(long, conflicts_with = "quick")]
    pub medium: bool,
    /// Benchmark this volume (through the spike preset) instead of the
    /// built-in cases.
    #[arg(long)]
    pub volume: Option<PathBuf>,
    /// Folder for bench.csv, bench.json, pareto.svg and summary.md.
    #[arg(long, default_value = "bench")]
    pub out: PathBuf,
    /// Image side in pixels.
    #[arg(long, default_value_t = 128)]
    pub size: u32,
    /// Timed frames per configuration (after one warm-up frame).
    #[arg(long, default_value_t = 10)]
    pub frames: u32,
    /// GPU adapter name (substring); default: the first one found.
    #[arg(long)]
    pub adapter: Option<String>,
}

/// One measured configuration.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Volume and transfer function.
    pub case: String,
    /// raster or compute.
    pub path: String,
    /// post or preint.
    pub classify: String,
    /// rgba8, rgba16f or rgba32f.
    pub target: String,
    /// Slices over the box's depth.
    pub slices: u32,
    /// Early-termination threshold (1: off).
    pub termination: f32,
    /// composite, or the mode (mip, minip, average, iso, shaded).
    pub mode: String,
    /// Median frame time in ms.
    pub gpu_ms: f64,
    /// "timestamp" (GPU timestamp queries) or "wall" (submit to finish;
    /// also when a timestamp was not plausible for some frame).
    pub timing: String,
    /// RMSE of premultiplied RGB against the reference.
    pub rmse: f64,
    /// Largest error in 8-bit steps.
    pub max_lsb: f64,
    /// Largest α error.
    pub alpha_max: f64,
    /// Pixels with NaN.
    pub nan: usize,
}

struct Case {
    name: String,
    volume: Volume,
    tf: TransferFunction,
    camera: Camera,
}

fn baked(kind: Kind) -> Result<Volume> {
    bake::bake(kind, &BakeOptions::default(), None).with_context(|| format!("baking {kind:?}"))
}

fn cases(a: &BenchArgs) -> Result<Vec<Case>> {
    let spike = tf::preset("spike")?;
    let camera = Camera::default();
    if let Some(p) = &a.volume {
        let v = crate::formats::load(p, &crate::formats::LoadOptions::default())
            .with_context(|| format!("reading {}", p.display()))?;
        return Ok(vec![Case {
            name: p
                .file_name()
                .map_or("volume".into(), |n| n.to_string_lossy().into()),
            volume: v,
            tf: spike,
            camera,
        }]);
    }
    Ok(vec![
        Case {
            name: "spike-turbulence".into(),
            volume: bake::default_volume(),
            tf: spike.clone(),
            camera,
        },
        Case {
            name: "sphere".into(),
            volume: baked(Kind::Sphere)?,
            tf: tf::preset("hot")?,
            camera,
        },
        Case {
            name: "marschner-lobb".into(),
            volume: baked(Kind::MarschnerLobb)?,
            tf: spike,
            camera,
        },
    ])
}

/// The reference image of a case, cached in `dir` by case, camera and size.
fn reference_image(c: &Case, size: u32, dir: &Path) -> Result<Vec<[f64; 4]>> {
    let key = format!(
        "{}-{:.3}-{:.3}-{:.3}-{}.ref.json",
        c.name, c.camera.azimuth_deg, c.camera.elevation_deg, c.camera.distance, size
    );
    cached_reference(&c.volume, &c.tf, &c.camera, size, &dir.join(key))
}

/// The f64 reference image of a scene at size², read from `path` when a
/// previous run left it there, else rendered and written there.
pub(super) fn cached_reference(
    v: &Volume,
    tf: &TransferFunction,
    cam: &Camera,
    size: u32,
    path: &Path,
) -> Result<Vec<[f64; 4]>> {
    if let Ok(text) = std::fs::read_to_string(path) {
        if let Ok(img) = serde_json::from_str::<Vec<[f64; 4]>>(&text) {
            if img.len() == (size * size) as usize {
                return Ok(img);
            }
        }
    }
    let img = reference::render(
        &RefVolume::from_volume(v),
        tf,
        cam,
        size,
        size,
        &RefOptions::default(),
    );
    std::fs::write(path, serde_json::to_string(&img)?)?;
    Ok(img)
}

/// Render one warm-up frame, then `frames` timed ones; the median time
/// and how it was measured ("timestamp", or "wall" when any frame's
/// timestamp was not believed, see [`pick_ms`]).
pub(super) fn time_frames(
    ctx: &GpuContext,
    renderer: &VolumeRenderer,
    scene: Scene<'_>,
    tables: &mut TfTextures,
    out: &Target,
    timer: Option<&GpuTimer>,
    frames: u32,
) -> Result<(f64, &'static str)> {
    renderer.render_blending_in_target(ctx, scene, tables, out, timer)?;
    ctx.wait()?;
    let mut times = Vec::new();
    let mut row_timing = if timer.is_some() { "timestamp" } else { "wall" };
    for _ in 0..frames.max(1) {
        let t = Instant::now();
        renderer.render_blending_in_target(ctx, scene, tables, out, timer)?;
        ctx.wait()?;
        let wall = t.elapsed().as_secs_f64() * 1e3;
        let stamp = timer.map(|t| t.read_ms(ctx)).transpose()?;
        let (ms, kind) = pick_ms(stamp, wall, crate::render::timing::is_software(ctx));
        if kind == "wall" {
            row_timing = "wall";
        }
        times.push(ms);
    }
    Ok((median(&mut times), row_timing))
}

/// The median (NaN for none), for frame times.
pub(super) fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// The output folder made and the GPU opened, for the benchmark commands.
/// Vulkan loaders warn without XDG_RUNTIME_DIR, so one is provided.
pub(super) fn open_for_bench(out: &Path, adapter: &Option<String>) -> Result<GpuContext> {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        let d = std::env::temp_dir().join("volscope-xdg");
        let _ = std::fs::create_dir_all(&d);
        std::env::set_var("XDG_RUNTIME_DIR", d);
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    Ok(GpuContext::new(&ContextOptions {
        adapter: adapter.clone(),
        prefer_cpu: false,
    })?)
}

/// Run the sweep.
pub fn run(a: BenchArgs) -> Result<()> {
    let ctx = open_for_bench(&a.out, &a.adapter)?;
    let adapter = ctx.describe();
    let renderer = VolumeRenderer::new(&ctx)?;
    let timer = GpuTimer::new(&ctx);
    let timing = if timer.is_some() { "timestamp" } else { "wall" };
    let slices: Vec<u32> = if a.quick {
        vec![64, 256]
    } else if a.medium {
        vec![32, 128, 512]
    } else {
        vec![32, 64, 128, 256, 384, 512, 1024, 2048]
    };
    let cases = cases(&a)?;
    let mut configs = Vec::new();
    for path in [RenderPath::Raster, RenderPath::Compute] {
        for classify in [Classify::Post, Classify::Preint] {
            for target in TargetFormat::ALL {
                if path == RenderPath::Raster
                    && target == TargetFormat::Rgba32f
                    && !ctx.caps.f32_blendable
                {
                    continue;
                }
                let terms: &[f32] =
                    if path == RenderPath::Compute && target == TargetFormat::Rgba16f {
                        &[1.0, 0.99]
                    } else {
                        &[1.0]
                    };
                for &term in terms {
                    for &n in &slices {
                        configs.push((path, classify, target, term, n));
                    }
                }
            }
        }
    }
    let bar = indicatif::ProgressBar::new((configs.len() * cases.len()) as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} {msg} ({elapsed})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let t_start = Instant::now();
    let mut rows = Vec::new();
    for c in &cases {
        bar.set_message(format!("{}: reference", c.name));
        let want = reference_image(c, a.size, &a.out)?;
        let vt = VolumeTexture::new(
            &ctx,
            &c.volume,
            UploadOptions {
                mips: false,
                premultiply: false,
                use_bc: true,
            },
        )?;
        let mut tables = TfTextures::new(&ctx, &c.tf)?;
        for &(path, classify, target, term, n) in &configs {
            bar.set_message(format!("{} {path:?} {classify:?} {target:?} {n}", c.name));
            let s = RenderSettings {
                path,
                classify,
                slices: Some(n),
                termination: term,
                ..RenderSettings::default()
            };
            let out = Target::new(&ctx, a.size, a.size, target)?;
            let scene = Scene {
                volume: &vt,
                camera: &c.camera,
                settings: &s,
            };
            let (ms, row_timing) = time_frames(
                &ctx,
                &renderer,
                scene,
                &mut tables,
                &out,
                timer.as_ref(),
                a.frames,
            )?;
            let px = read_target(&ctx, &out)?;
            let m = compare(&px, &want);
            rows.push(Row {
                case: c.name.clone(),
                path: format!("{path:?}").to_lowercase(),
                classify: format!("{classify:?}").to_lowercase(),
                target: format!("{target:?}").to_lowercase(),
                slices: n,
                termination: term,
                mode: "composite".into(),
                gpu_ms: ms,
                timing: row_timing.into(),
                rmse: m.rmse,
                max_lsb: m.max_lsb,
                alpha_max: m.alpha_max_abs,
                nan: m.nan,
            });
            bar.inc(1);
        }
        bar.set_message(format!("{}: modes", c.name));
        rows.extend(super::bench_modes::mode_rows(
            &super::bench_modes::ModeBench {
                ctx: &ctx,
                renderer: &renderer,
                timer: timer.as_ref(),
                size: a.size,
                frames: a.frames,
                slices: &slices,
            },
            &c.name,
            &c.volume,
            &c.tf,
            &c.camera,
            &vt,
            &mut tables,
        )?);
    }
    bar.finish_and_clear();
    let secs = t_start.elapsed().as_secs_f64();
    write_csv(&a.out.join("bench.csv"), &rows)?;
    std::fs::write(
        a.out.join("bench.json"),
        serde_json::to_string_pretty(&serde_json::json!({
            "adapter": adapter, "timing": timing, "size": a.size, "rows": rows,
        }))?,
    )?;
    pareto(&a.out.join("pareto.svg"), &rows)?;
    let findings = findings(&rows);
    let md = summary(&rows, &adapter, timing, a.size, secs, &findings);
    std::fs::write(a.out.join("summary.md"), &md)?;
    let mut o = std::io::stdout();
    for f in &findings {
        let _ = writeln!(o, "{f}");
    }
    let _ = writeln!(
        o,
        "wrote {} rows to {} on {adapter} in {secs:.0} s",
        rows.len(),
        a.out.display()
    );
    Ok(())
}

fn write_csv(path: &Path, rows: &[Row]) -> Result<()> {
    let mut s = String::from(
        "case,mode,path,classify,target,slices,termination,gpu_ms,timing,rmse,max_lsb,alpha_max,nan\n",
    );
    for r in rows {
        s += &format!(
            "{},{},{},{},{},{},{},{:.4},{},{:.6e},{:.3},{:.6e},{}\n",
            r.case,
            r.mode,
            r.path,
            r.classify,
            r.target,
            r.slices,
            r.termination,
            r.gpu_ms,
            r.timing,
            r.rmse,
            r.max_lsb,
            r.alpha_max,
            r.nan
        );
    }
    std::fs::write(path, s)?;
    Ok(())
}

fn find<'a>(rows: &'a [Row], case: &str, path: &str, classify: &str, target: &str) -> Vec<&'a Row> {
    let mut v: Vec<&Row> = rows
        .iter()
        .filter(|r| {
            r.case == case
                && r.path == path
                && r.classify == classify
                && r.target == target
                && r.termination >= 1.0
                && r.mode == "composite"
        })
        .collect();
    v.sort_by_key(|r| r.slices);
    v
}

/// Headline findings, one line each.
pub fn findings(rows: &[Row]) -> Vec<String> {
    let mut out = Vec::new();
    let mut names: Vec<&str> = rows.iter().map(|r| r.case.as_str()).collect();
    names.dedup();
    for case in names {
        let post = find(rows, case, "compute", "post", "rgba32f");
        let pre = find(rows, case, "compute", "preint", "rgba32f");
        // Pre-integrated at N against the post-classified slice count with
        // the same error or worse.
        for p in &pre {
            let eq = post.iter().find(|q| q.rmse <= p.rmse);
            out.push(match eq {
                Some(q) if q.slices <= p.slices => format!(
                    "{case}: post-classified at {} slices (rmse {:.2e}) already matches pre-integrated at {} (rmse {:.2e}): pre-integration does not pay here",
                    q.slices, q.rmse, p.slices, p.rmse
                ),
                Some(q) => format!(
                    "{case}: pre-integrated at {} slices (rmse {:.2e}) ≈ post-classified at {} (rmse {:.2e})",
                    p.slices, p.rmse, q.slices, q.rmse
                ),
                None => format!(
                    "{case}: pre-integrated at {} slices (rmse {:.2e}) beats post-classified at every measured count (best {:.2e})",
                    p.slices,
                    p.rmse,
                    post.iter().map(|q| q.rmse).fold(f64::INFINITY, f64::min)
                ),
            });
        }
        let r8 = find(rows, case, "raster", "post", "rgba8");
        let r16 = find(rows, case, "raster", "post", "rgba16f");
        if let Some(bad) = r8
            .iter()
            .zip(&r16)
            .find(|(a, b)| a.max_lsb > b.max_lsb + 1.0)
        {
            out.push(format!(
                "{case}: RGBA8 raster collapses from {} slices on (max {:.1} LSB vs {:.1} for RGBA16F)",
                bad.0.slices, bad.0.max_lsb, bad.1.max_lsb
            ));
        }
        let nan: usize = rows.iter().filter(|r| r.case == case).map(|r| r.nan).sum();
        if nan > 0 {
            out.push(format!("{case}: {nan} NaN pixels in total"));
        }
    }
    out
}

fn summary(
    rows: &[Row],
    adapter: &str,
    timing: &str,
    size: u32,
    secs: f64,
    findings: &[String],
) -> String {
    let mut s = format!(
        "# volscope bench\n\nAdapter: {adapter}. Images {size}×{size}; times are medians of the timed frames ({timing}{}). {} configurations in {secs:.0} s.\n\n",
        if timing == "wall" {
            " clock: this adapter has no timestamp queries"
        } else {
            " queries; the wall clock where a timestamp was not plausible, see the timing column of bench.csv"
        },
        rows.len()
    );
    s += "Raster rows blend straight into the named target, to show what each format holds; \
          the renderer itself composites in RGBA32F past a format's capacity \
          (src/render/promote.rs), which the raster rgba32f rows measure.\n\n";
    s += "## Findings\n\n";
    for f in findings {
        s += &format!("- {f}\n");
    }
    s += "\nMode rows (mip, minip, average, iso, shaded) are measured against the f64 reference of the same mode \
          (src/reference/modes.rs), densely sampled; projections go through a grey ramp over the case's domain, \
          and projection and iso rows leave out the pixels only one of the two images covers (rays grazing the \
          box's edges or the surface's silhouette).\n";
    s += "\n| case | mode | path | classify | target | slices | term | ms | rmse | max LSB | NaN |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
    for r in rows {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {:.2} | {:.2e} | {:.2} | {} |\n",
            r.case,
            r.mode,
            r.path,
            r.classify,
            r.target,
            r.slices,
            r.termination,
            r.gpu_ms,
            r.rmse,
            r.max_lsb,
            r.nan
        );
    }
    s
}

/// Error against time on log-log axes: one line per case and
/// classification (compute path, RGBA32F, no termination) over the slice
/// counts, every configuration as a dot, and the Pareto front of each case
/// (the configurations no other one beats in both time and error).
fn pareto(path: &Path, rows: &[Row]) -> Result<()> {
    use plotters::prelude::*;
    let fin: Vec<&Row> = rows
        .iter()
        .filter(|r| r.gpu_ms > 0.0 && r.rmse > 0.0 && r.gpu_ms.is_finite() && r.rmse.is_finite())
        .collect();
    let (mut t0, mut t1, mut e0, mut e1) = (f64::INFINITY, 0.0f64, f64::INFINITY, 0.0f64);
    for r in &fin {
        t0 = t0.min(r.gpu_ms);
        t1 = t1.max(r.gpu_ms);
        e0 = e0.min(r.rmse);
        e1 = e1.max(r.rmse);
    }
    if fin.is_empty() {
        (t0, t1, e0, e1) = (0.1, 10.0, 1e-4, 1e-1);
    }
    let err = |e: String| anyhow::anyhow!("drawing {}: {e}", path.display());
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let mut chart = ChartBuilder::on(&root)
        .caption("error vs GPU time", ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (t0 * 0.8..t1 * 1.25).log_scale(),
            (e0 * 0.8..e1 * 1.25).log_scale(),
        )
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("GPU ms per frame")
        .y_desc("RMSE vs reference")
        .draw()
        .map_err(|e| err(e.to_string()))?;
    let mut names: Vec<&str> = fin.iter().map(|r| r.case.as_str()).collect();
    names.dedup();
    for (ci, case) in names.iter().enumerate() {
        let colour = Palette99::pick(ci);
        let mine: Vec<&&Row> = fin.iter().filter(|r| r.case == *case).collect();
        chart
            .draw_series(
                mine.iter()
                    .map(|r| Circle::new((r.gpu_ms, r.rmse), 2, colour.mix(0.5).filled())),
            )
            .map_err(|e| err(e.to_string()))?;
        for classify in ["post", "preint"] {
            let mut line: Vec<(f64, f64)> = mine
                .iter()
                .filter(|r| {
                    r.classify == classify
                        && r.mode == "composite"
                        && r.path == "compute"
                        && r.target == "rgba32f"
                        && r.termination >= 1.0
                })
                .map(|r| (r.gpu_ms, r.rmse))
                .collect();
            line.sort_by(|a, b| a.0.total_cmp(&b.0));
            let style = if classify == "post" {
                colour.stroke_width(1)
            } else {
                colour.stroke_width(3)
            };
            chart
                .draw_series(LineSeries::new(line, style))
                .map_err(|e| err(e.to_string()))?
                .label(format!("{case} {classify}"))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        // Pareto front: sorted by time, keep each point with a new lowest error.
        let mut pts: Vec<(f64, f64)> = mine.iter().map(|r| (r.gpu_ms, r.rmse)).collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut front = Vec::new();
        let mut best = f64::INFINITY;
        for p in pts {
            if p.1 < best {
                best = p.1;
                front.push(p);
            }
        }
        chart
            .draw_series(
                front
                    .iter()
                    .map(|&p| Cross::new(p, 5, colour.stroke_width(2))),
            )
            .map_err(|e| err(e.to_string()))?;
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

#[cfg(test)]
mod tests {
    use super::*;

    fn row(classify: &str, slices: u32, rmse: f64) -> Row {
        Row {
            case: "c".into(),
            path: "compute".into(),
            classify: classify.into(),
            target: "rgba32f".into(),
            slices,
            termination: 1.0,
            mode: "composite".into(),
            gpu_ms: 1.0,
            timing: "wall".into(),
            rmse,
            max_lsb: 0.0,
            alpha_max: 0.0,
            nan: 0,
        }
    }

    #[test]
    fn findings_say_when_pre_integration_pays_and_when_not() {
        let pays = [
            row("post", 64, 0.1),
            row("post", 256, 0.03),
            row("preint", 64, 0.04),
        ];
        let f = findings(&pays);
        assert!(
            f[0].contains("pre-integrated at 64 slices")
                && f[0].contains("≈ post-classified at 256"),
            "{f:?}"
        );
        let not = [row("post", 64, 0.01), row("preint", 64, 0.02)];
        let f = findings(&not);
        assert!(f[0].contains("does not pay here"), "{f:?}");
        let beats = [row("post", 64, 0.1), row("preint", 64, 0.01)];
        assert!(findings(&beats)[0].contains("beats post-classified at every measured count"));
    }
}
