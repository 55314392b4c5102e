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

use super::bench_report::{findings, pareto, summary, write_csv};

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
    let configs = configs(&ctx, &slices);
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
        for &cfg in &configs {
            let (path, classify, target, _, n) = cfg;
            bar.set_message(format!("{} {path:?} {classify:?} {target:?} {n}", c.name));
            let frame = Frame {
                ctx: &ctx,
                renderer: &renderer,
                timer: timer.as_ref(),
                size: a.size,
                frames: a.frames,
            };
            rows.push(frame.row(c, &vt, &mut tables, &want, cfg)?);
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
    write_outputs(&a, &rows, &adapter, timing, secs)
}

/// A row's path, classification, target, early termination and slices.
type Config = (RenderPath, Classify, TargetFormat, f32, u32);

/// Every path, classification and target at every slice count; the
/// compute path into RGBA16F also with early termination.
fn configs(ctx: &GpuContext, slices: &[u32]) -> Vec<Config> {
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
                    for &n in slices {
                        configs.push((path, classify, target, term, n));
                    }
                }
            }
        }
    }
    configs
}

/// What every composite row is drawn and timed with.
struct Frame<'a> {
    ctx: &'a GpuContext,
    renderer: &'a VolumeRenderer,
    timer: Option<&'a GpuTimer>,
    size: u32,
    frames: u32,
}

impl Frame<'_> {
    /// Case `c` drawn as `cfg` says, timed and held to `want`.
    fn row(
        &self,
        c: &Case,
        vt: &VolumeTexture,
        tables: &mut TfTextures,
        want: &[[f64; 4]],
        (path, classify, target, term, n): Config,
    ) -> Result<Row> {
        let ctx = self.ctx;
        let s = RenderSettings {
            path,
            classify,
            slices: Some(n),
            termination: term,
            ..RenderSettings::default()
        };
        let out = Target::new(ctx, self.size, self.size, target)?;
        let scene = Scene {
            volume: vt,
            camera: &c.camera,
            settings: &s,
        };
        let (ms, row_timing) = time_frames(
            ctx,
            self.renderer,
            scene,
            tables,
            &out,
            self.timer,
            self.frames,
        )?;
        let px = read_target(ctx, &out)?;
        let m = compare(&px, want);
        Ok(Row {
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
        })
    }
}

/// bench.csv, bench.json, pareto.svg and summary.md, and the findings
/// printed.
fn write_outputs(
    a: &BenchArgs,
    rows: &[Row],
    adapter: &str,
    timing: &str,
    secs: f64,
) -> Result<()> {
    write_csv(&a.out.join("bench.csv"), rows)?;
    std::fs::write(
        a.out.join("bench.json"),
        serde_json::to_string_pretty(&serde_json::json!({
            "adapter": adapter, "timing": timing, "size": a.size, "rows": rows,
        }))?,
    )?;
    pareto(&a.out.join("pareto.svg"), rows)?;
    let findings = findings(rows);
    let md = summary(rows, adapter, timing, a.size, secs, &findings);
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

#[cfg(test)]
#[path = "bench_tests.rs"]
mod tests;
