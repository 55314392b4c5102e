//! `volscope perf`: speed at the sizes users render, on whatever adapter is
//! here. Sweeps volume size, slice count, classification and path at one
//! image size, reports ms per frame and useful samples per second, divides
//! that by the device's trilinear texel rate (the probe in
//! [`crate::render::probe`]) and says what bounds each row. Error against
//! the f64 reference is measured on a smaller image of the same scene
//! (`--error-size`), because the reference at 1024² of a 512³ volume would
//! take longer than the whole sweep.
//!
//! `--save-volumes DIR` writes the baked volumes as raw files named by the
//! raw convention, so the peer scripts in bench/peers/ render the very same
//! data.

use crate::bake::{self, BakeOptions, Kind};
use crate::reference::compare;
use crate::render::probe::{self, ProbeResult};
use crate::render::renderer::Scene;
use crate::render::timing::GpuTimer;
use crate::render::{
    read_target, Camera, Classify, GpuContext, RenderPath, RenderSettings, Target, TargetFormat,
    TfTextures, UploadOptions, VolumeRenderer, VolumeTexture,
};
use crate::tf;
use crate::volume::Volume;
use anyhow::{Context, Result};
use clap::Args;
use glam::DVec3;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::perf_report::{write_outputs, Peak};

/// Arguments of `volscope perf`.
#[derive(Args, Debug)]
pub struct PerfArgs {
    /// Image side in pixels.
    #[arg(long, default_value_t = 1024)]
    pub size: u32,
    /// Volume edge lengths (turbulence baked at each), comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = [256u32, 512])]
    pub dims: Vec<u32>,
    /// Slice counts over the box's depth, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = [256u32, 512, 1024])]
    pub slices: Vec<u32>,
    /// Timed frames per configuration (after one warm-up frame).
    #[arg(long, default_value_t = 10)]
    pub frames: u32,
    /// Transfer-function preset.
    #[arg(long, default_value = "hot")]
    pub tf: String,
    /// Image side for the error measurement (0: skip it).
    #[arg(long, default_value_t = 128)]
    pub error_size: u32,
    /// Folder for perf.csv, perf.json and perf.md.
    #[arg(long, default_value = "perf")]
    pub out: PathBuf,
    /// Write each baked volume here as turbulence_NxNxN_u8.raw for peers.
    #[arg(long)]
    pub save_volumes: Option<PathBuf>,
    /// Compute workgroup shapes to compare, e.g. 8x8,16x16 (the first is
    /// used for the main sweep; the others add rows at the middle slice
    /// count). Default: the device's own (8x16 on NVIDIA, else 8x8).
    #[arg(long, value_delimiter = ',')]
    pub workgroups: Vec<String>,
    /// GPU adapter name (substring); default: the first one found.
    #[arg(long)]
    pub adapter: Option<String>,
    #[command(flatten)]
    pub limits: super::gpu_limits::GpuLimits,
    /// Add rows for the compute path (post, no termination, middle slice
    /// count) with pieces of the march removed: no-tf,
    /// no-opacity-correction, no-compositing, sample-only. Their images are
    /// not the product; their times show what each piece costs.
    #[arg(long)]
    pub ablate: bool,
}

/// One measured configuration.
#[derive(Debug, Clone, Serialize)]
pub struct PerfRow {
    /// Volume edge length.
    pub dims: u32,
    /// raster or compute.
    pub path: String,
    /// post or preint.
    pub classify: String,
    /// Slices over the box's depth.
    pub slices: u32,
    /// Early-termination threshold (1: off).
    pub termination: f32,
    /// Compute path: empty bricks skipped.
    pub skip_empty: bool,
    /// Compute path: workgroup shape.
    pub workgroup: String,
    /// Median frame time in ms.
    pub ms: f64,
    /// "timestamp" or "wall" (see `render::timing::pick_ms`).
    pub timing: String,
    /// Median wall clock per frame, CPU work (planning, brick flags) and
    /// submission included.
    pub wall_ms: f64,
    /// Plane spacing in voxels (what a ray caster's step would be).
    pub delta: f64,
    /// Useful samples per frame: every slice plane crossing a ray inside
    /// the box, whether or not the compute path skipped it.
    pub samples: u64,
    /// Useful samples per second.
    pub samples_per_s: f64,
    /// samples_per_s divided by the probe's trilinear rate.
    pub fraction_of_texel_rate: f64,
    /// What limits this row, from the measured fraction and the path.
    pub bound: String,
    /// RMSE of premultiplied RGB against the reference at error_size.
    pub rmse: f64,
    /// Largest error in 8-bit steps at error_size.
    pub max_lsb: f64,
    /// Chunk textures the volume was drawn from (0: one texture).
    pub chunks: usize,
    /// Brick-pool slots when the volume streamed (0: it did not).
    pub pool: usize,
    /// The ablation of the march (empty: the product).
    pub ablation: String,
}

/// Useful samples of a frame: for each pixel, the depth the ray spends in
/// the box divided by the plane spacing.
fn useful_samples(view: &crate::render::camera::View, half: [f64; 3], delta: f64) -> u64 {
    let h = DVec3::from(half);
    let mut total = 0.0f64;
    for y in 0..view.height {
        for x in 0..view.width {
            let (o, d) = view.pixel_ray(x, y);
            let inv = DVec3::ONE / d;
            let t0 = (-h - o) * inv;
            let t1 = (h - o) * inv;
            let tn = t0.min(t1).max_element().max(0.0);
            let tf = t0.max(t1).min_element();
            if tf > tn {
                let depth = (tf - tn) * d.dot(view.forward);
                total += (depth / delta).max(0.0);
            }
        }
    }
    total as u64
}

/// What limits a row. `frac` counts every plane a ray crosses inside the
/// box; with early termination (`term` < 1) rays stop before many of them,
/// so a high fraction there says little about the texture units.
fn bound(path: RenderPath, frac: f64, term: f32) -> String {
    match (path, frac) {
        (_, f) if f >= 0.6 && term < 1.0 => {
            "early termination: rays stop before many of the samples counted".into()
        }
        (_, f) if f >= 0.6 => "texture units (≥ 60% of the probe)".into(),
        (RenderPath::Raster, _) => "raster front end and blending (ROP)".into(),
        (RenderPath::Compute, _) => "shader work per sample (TF lookup, compositing)".into(),
    }
}

fn parse_wg(s: &str) -> Result<[u32; 2]> {
    let (x, y) = s
        .split_once(['x', 'X'])
        .with_context(|| format!("workgroup '{s}' is not WxH, e.g. 8x8"))?;
    Ok([
        x.trim()
            .parse()
            .with_context(|| format!("workgroup '{s}': bad width"))?,
        y.trim()
            .parse()
            .with_context(|| format!("workgroup '{s}': bad height"))?,
    ])
}

fn time_frames(
    ctx: &GpuContext,
    renderer: &VolumeRenderer,
    scene: Scene<'_>,
    tables: &mut TfTextures,
    out: &Target,
    timer: Option<&GpuTimer>,
    frames: u32,
) -> Result<(f64, &'static str, f64, crate::render::renderer::FrameInfo)> {
    // Frames back to back for at least WARM_UP before any is timed: a row
    // that follows a long CPU phase (a 1024³ volume's f64 reference image)
    // otherwise finds the GPU's clocks down. On an H200 the 1024³ rows
    // after such a phase took 5.16 ms and the same frame without that
    // phase 0.97 ms (bench/results/h200-run11).
    let info = renderer.render(ctx, scene, tables, out, timer)?;
    ctx.wait()?;
    let warm = Instant::now();
    while warm.elapsed() < crate::render::probe::WARM_UP {
        renderer.render(ctx, scene, tables, out, timer)?;
        ctx.wait()?;
    }
    let mut times = Vec::new();
    let mut walls = Vec::new();
    let mut kind = "timestamp";
    for _ in 0..frames.max(1) {
        let t = Instant::now();
        renderer.render(ctx, scene, tables, out, timer)?;
        ctx.wait()?;
        let wall = t.elapsed().as_secs_f64() * 1e3;
        let ts = match timer {
            Some(t) => Some(t.read_ms(ctx)?),
            None => None,
        };
        walls.push(wall);
        let (ms, k) =
            crate::render::timing::pick_ms(ts, wall, crate::render::timing::is_software(ctx));
        if k == "wall" {
            kind = "wall";
        }
        times.push(ms);
    }
    Ok((
        super::bench::median(&mut times),
        kind,
        super::bench::median(&mut walls),
        info,
    ))
}

fn reference_image(
    v: &Volume,
    tf: &tf::TransferFunction,
    cam: &Camera,
    size: u32,
    dir: &Path,
    key: &str,
) -> Result<Vec<[f64; 4]>> {
    super::bench::cached_reference(
        v,
        tf,
        cam,
        size,
        &dir.join(format!("{key}-{size}.ref.json")),
    )
}

/// The pieces of the post-classified march `--ablate` replaces by
/// something almost free, as the bits of ABLATE in volume_common.wgsl: the
/// table lookup, the opacity correction, the "over" compositing, and all
/// classification (the loop only samples and sums).
const ABLATIONS: [(&str, u32); 4] = [
    ("no-tf", 1),
    ("no-opacity-correction", 2),
    ("no-compositing", 4),
    ("sample-only", 12),
];

/// Run the sweep.
pub fn run(a: PerfArgs) -> Result<()> {
    let mut ctx = super::bench::open_for_bench(&a.out, &a.adapter)?;
    a.limits.apply(&mut ctx);
    let (renderers, n_shapes, ablated) = renderers_for(&a, &ctx)?;
    let adapter = format!(
        "{}; table read {}",
        ctx.describe(),
        renderers[0].1.table_read().name()
    );
    let timer = GpuTimer::new(&ctx);
    let timing = if timer.is_some() { "timestamp" } else { "wall" };
    let tf = tf::preset(&a.tf)?;
    // The TF as used, for the peer scripts (domain in normalized units).
    std::fs::write(a.out.join("tf.json"), serde_json::to_string_pretty(&tf)?)?;
    let mut o = std::io::stdout();
    let _ = writeln!(o, "adapter: {adapter}; timing: {timing}");
    let mut rows = Vec::new();
    let mut probes: Vec<(u32, ProbeResult)> = Vec::new();
    let mut peaks: Vec<Peak> = Vec::new();
    let t_start = Instant::now();
    for &n in &a.dims {
        let (v, vt) = baked(&a, &ctx, n, &mut o)?;
        let pr = probe::texel_rate(&ctx, &vt, a.size, a.size, 512, a.frames)?;
        let _ = writeln!(
            o,
            "texel probe {n}³ ({:?}): {:.2} G trilinear samples/s ({:.3} ms {} for {}×{} rays × {})",
            vt.format,
            pr.samples_per_s * 1e-9,
            pr.ms,
            if pr.timestamp { "timestamp" } else { "wall" },
            a.size,
            a.size,
            pr.steps
        );
        // Peak resident set so far, after this volume's bake, preparation
        // and upload, so that memory is reported beside the speed.
        peaks.push((n, crate::formats::options::status_bytes("VmHWM")));
        let sweep = Sweep::new(&a, &ctx, &v, &vt, &tf, n, pr.samples_per_s)?;
        let mut tables = TfTextures::new(&ctx, &tf)?;
        for c in configs(&a, &sweep, n_shapes, renderers.len()) {
            let (wg_name, renderer) = &renderers[c.shape];
            let ablation = c.shape.checked_sub(n_shapes).map_or("", |i| ablated[i]);
            let row = sweep.measure(renderer, wg_name, ablation, &mut tables, timer.as_ref(), c)?;
            let _ = writeln!(
                o,
                "{n}³ {:7} {:6} N={:4} term={:.2} skip={} wg={} chunks={} pool={}{}: {:9.2} ms  {:7.2} G samples/s  {:5.1}% of probe  rmse {:.2e}  max {:.1} LSB",
                row.path, row.classify, row.slices, row.termination, row.skip_empty, row.workgroup,
                row.chunks, row.pool,
                if row.ablation.is_empty() { String::new() } else { format!(" ablation={}", row.ablation) },
                row.ms, row.samples_per_s * 1e-9, row.fraction_of_texel_rate * 100.0, row.rmse, row.max_lsb
            );
            rows.push(row);
        }
        probes.push((n, pr));
    }
    let secs = t_start.elapsed().as_secs_f64();
    write_outputs(&a, &rows, (&probes, &peaks), &adapter, timing, secs)?;
    let _ = writeln!(
        o,
        "wrote {} rows to {} in {secs:.0} s",
        rows.len(),
        a.out.display()
    );
    Ok(())
}

/// Renderers with the name of their workgroup shape.
type Renderers = Vec<(String, VolumeRenderer)>;

/// The renderers of the sweep: one per workgroup shape asked for (else the
/// device's own), then one per ablation of `--ablate`; with the number of
/// shapes and the ablations' names.
fn renderers_for(a: &PerfArgs, ctx: &GpuContext) -> Result<(Renderers, usize, Vec<&'static str>)> {
    let mut renderers = Vec::new();
    for w in &a.workgroups {
        let wg = parse_wg(w)?;
        renderers.push((w.clone(), VolumeRenderer::with_workgroup(ctx, wg)?));
    }
    if renderers.is_empty() {
        let r = VolumeRenderer::new(ctx)?;
        let [x, y] = r.workgroup();
        renderers.push((format!("{x}x{y}"), r));
    }
    let n_shapes = renderers.len();
    let mut ablated = Vec::new();
    if a.ablate {
        let (wg, table) = (renderers[0].1.workgroup(), renderers[0].1.table_read());
        for (name, bits) in ABLATIONS {
            let r = VolumeRenderer::with_constants(ctx, wg, table, vec![("ABLATE", bits.into())])?;
            ablated.push(name);
            renderers.push((renderers[0].0.clone(), r));
        }
    }
    Ok((renderers, n_shapes, ablated))
}

/// Turbulence baked at `n`³ (and saved for the peers with
/// `--save-volumes`), uploaded, with what the upload did said.
fn baked(
    a: &PerfArgs,
    ctx: &GpuContext,
    n: u32,
    o: &mut impl Write,
) -> Result<(std::sync::Arc<Volume>, VolumeTexture)> {
    let t = Instant::now();
    let v = bake::bake(
        Kind::Turbulence,
        &BakeOptions {
            size: Some(n),
            ..BakeOptions::default()
        },
        None,
    )
    .with_context(|| format!("baking turbulence at {n}³"))?;
    let _ = writeln!(
        o,
        "baked turbulence {n}³ in {:.1} s",
        t.elapsed().as_secs_f64()
    );
    if let Some(dir) = &a.save_volumes {
        std::fs::create_dir_all(dir)?;
        let p = dir.join(format!("turbulence_{n}x{n}x{n}_u8.raw"));
        crate::formats::writers::save(&v, &p, &crate::formats::writers::SaveOptions::default())
            .with_context(|| format!("writing {}", p.display()))?;
    }
    let v = std::sync::Arc::new(v);
    let upload = UploadOptions {
        mips: false,
        premultiply: false,
        use_bc: true,
    };
    let vt = VolumeTexture::new_shared(ctx, &v, upload)?;
    if let Some(p) = &vt.paged {
        let pool = p.layout.capacity();
        let _ = writeln!(
            o,
            "note: {n}³ streams through a pool of {pool} bricks ({})",
            vt.notes.join("; ")
        );
    }
    if let Some(c) = &vt.chunks {
        let chunks = c.views.len();
        let _ = writeln!(
            o,
            "note: {n}³ is drawn from {chunks} chunks at full resolution"
        );
    }
    if vt.dims != v.dims() {
        let _ = writeln!(
            o,
            "note: {n}³ was shrunk to {:?} to fit this device",
            vt.dims
        );
    }
    Ok((v, vt))
}

/// One row's configuration; `shape` indexes the renderers.
#[derive(Clone, Copy)]
struct Config {
    path: RenderPath,
    classify: Classify,
    slices: u32,
    termination: f32,
    skip: bool,
    shape: usize,
}

/// Every path and classification at every slice count (the compute path
/// also with early termination), then, at the middle slice count, the
/// other workgroup shapes, the ablations and skipping off.
fn configs(a: &PerfArgs, s: &Sweep<'_>, n_shapes: usize, n_renderers: usize) -> Vec<Config> {
    let c = |path, classify, slices, termination, skip, shape| Config {
        path,
        classify,
        slices,
        termination,
        skip,
        shape,
    };
    let mut out = Vec::new();
    let paths: &[RenderPath] = if s.chunks > 0 || s.pool > 0 {
        &[RenderPath::Compute]
    } else {
        &[RenderPath::Raster, RenderPath::Compute]
    };
    for &path in paths {
        for classify in [Classify::Post, Classify::Preint] {
            for &n in &a.slices {
                out.push(c(path, classify, n, 1.0f32, true, 0usize));
                if path == RenderPath::Compute {
                    out.push(c(path, classify, n, 0.99, true, 0));
                }
            }
        }
    }
    let mid = a.slices.get(a.slices.len() / 2).copied().unwrap_or(512);
    for wi in n_shapes..n_renderers {
        out.push(c(RenderPath::Compute, Classify::Post, mid, 1.0, true, wi));
    }
    for wi in 0..n_shapes {
        if wi > 0 {
            out.push(c(RenderPath::Compute, Classify::Post, mid, 1.0, true, wi));
            out.push(c(RenderPath::Compute, Classify::Preint, mid, 1.0, true, wi));
        }
        out.push(c(RenderPath::Compute, Classify::Post, mid, 1.0, false, wi));
    }
    out
}

/// One volume's rows: its texture, the targets, the reference image for
/// the error and the probe's rate.
struct Sweep<'a> {
    ctx: &'a GpuContext,
    vt: &'a VolumeTexture,
    camera: Camera,
    big: Target,
    small: Option<(Target, Vec<[f64; 4]>)>,
    frames: u32,
    dims: u32,
    probe_rate: f64,
    chunks: usize,
    pool: usize,
}

impl<'a> Sweep<'a> {
    fn new(
        a: &PerfArgs,
        ctx: &'a GpuContext,
        v: &Volume,
        vt: &'a VolumeTexture,
        tf: &crate::tf::TransferFunction,
        n: u32,
        probe_rate: f64,
    ) -> Result<Self> {
        // What `volscope render --target auto` picks: f32 where it can blend.
        let format = if ctx.caps.f32_blendable {
            TargetFormat::Rgba32f
        } else {
            TargetFormat::Rgba16f
        };
        let camera = Camera::default();
        let small = if a.error_size > 0 {
            let name = format!("turbulence{n}-{}", a.tf);
            let want = reference_image(v, tf, &camera, a.error_size, &a.out, &name)?;
            let t = Target::new(ctx, a.error_size, a.error_size, format)?;
            Some((t, want))
        } else {
            None
        };
        Ok(Self {
            ctx,
            vt,
            camera,
            big: Target::new(ctx, a.size, a.size, format)?,
            small,
            frames: a.frames,
            dims: n,
            probe_rate,
            chunks: vt.chunks.as_ref().map_or(0, |c| c.views.len()),
            pool: vt.paged.as_ref().map_or(0, |p| p.layout.capacity()),
        })
    }

    /// Time configuration `c` and measure its error.
    fn measure(
        &self,
        renderer: &VolumeRenderer,
        wg_name: &str,
        ablation: &str,
        tables: &mut TfTextures,
        timer: Option<&GpuTimer>,
        c: Config,
    ) -> Result<PerfRow> {
        let ctx = self.ctx;
        let settings = RenderSettings {
            path: c.path,
            classify: c.classify,
            slices: Some(c.slices),
            termination: c.termination,
            skip_empty: c.skip,
            ..RenderSettings::default()
        };
        let scene = Scene {
            volume: self.vt,
            camera: &self.camera,
            settings: &settings,
        };
        let (ms, timing_kind, wall_ms, info) =
            time_frames(ctx, renderer, scene, tables, &self.big, timer, self.frames)?;
        let samples = useful_samples(&info.view, self.vt.half_extent, info.plan.delta);
        let sps = samples as f64 / (ms * 1e-3).max(1e-12);
        let frac = sps / self.probe_rate;
        let (rmse, max_lsb) = match &self.small {
            Some((t, w)) => {
                renderer.render(ctx, scene, tables, t, None)?;
                ctx.wait()?;
                let m = compare(&read_target(ctx, t)?, w);
                (m.rmse, m.max_lsb)
            }
            None => (f64::NAN, f64::NAN),
        };
        let compute = c.path == RenderPath::Compute;
        Ok(PerfRow {
            dims: self.dims,
            path: format!("{:?}", c.path).to_lowercase(),
            classify: format!("{:?}", c.classify).to_lowercase(),
            slices: c.slices,
            termination: c.termination,
            skip_empty: c.skip && compute,
            workgroup: if compute { wg_name.into() } else { "-".into() },
            ms,
            timing: timing_kind.into(),
            wall_ms,
            delta: info.plan.delta,
            samples,
            samples_per_s: sps,
            fraction_of_texel_rate: frac,
            bound: bound(c.path, frac, c.termination),
            rmse,
            max_lsb,
            chunks: self.chunks,
            pool: self.pool,
            ablation: ablation.to_string(),
        })
    }
}

#[cfg(test)]
#[path = "perf_tests.rs"]
mod tests;
