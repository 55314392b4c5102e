//! What `volscope render` draws on the GPU: one orthogonal plane, or the
//! volume (a streamed one until every brick it wants is in), and the timed
//! frames of `--frames N`.

use super::render::RenderArgs;
use super::render_options::parse_pair;
use crate::render::renderer::Scene;
use crate::render::timing::GpuTimer;
use crate::render::{
    Camera, GpuContext, PlaneRenderer, PlaneSettings, PlaneView, RenderPath, RenderSettings,
    Target, TfTextures, VolumeRenderer, VolumeTexture,
};
use anyhow::{anyhow, bail, Result};
use std::io::Write;
use std::time::Instant;

/// What a GPU render draws with.
pub(super) struct Gpu<'a> {
    pub(super) ctx: &'a GpuContext,
    pub(super) vt: &'a VolumeTexture,
    pub(super) out: &'a Target,
}

/// `--plane`: one orthogonal plane. Returns what was drawn, for the line
/// printed.
pub(super) fn draw_plane(
    a: &RenderArgs,
    g: &Gpu<'_>,
    tables: &TfTextures,
    p: &str,
    settings: &RenderSettings,
    summary: &mut serde_json::Value,
) -> Result<String> {
    let plane = PlaneView::parse(p)
        .ok_or_else(|| anyhow!("--plane {p}: expected x=INDEX, y=INDEX or z=INDEX"))?;
    let window = match &a.window {
        Some(w) => {
            let [level, width] = parse_pair(w, "--window")?;
            if width <= 0.0 {
                bail!("--window {w}: WIDTH must be positive");
            }
            Some([level - 0.5 * width, level + 0.5 * width])
        }
        None => None,
    };
    let pr = PlaneRenderer::new(g.ctx)?;
    pr.render(
        g.ctx,
        g.vt,
        tables,
        plane,
        &PlaneSettings {
            filter: settings.filter,
            address: settings.address,
            tile: a.tile,
            channel: settings.channel,
            window,
            mix: settings.mix,
        },
        g.out,
    )?;
    summary["plane"] = serde_json::json!(p);
    Ok(format!("plane {p}"))
}

/// The volume: a streamed one until every brick the view wants is
/// resident, so the image written is the full-resolution one. Returns what
/// was drawn, for the line printed.
pub(super) fn draw_volume(
    a: &RenderArgs,
    g: &Gpu<'_>,
    tables: &mut TfTextures,
    camera: &Camera,
    settings: &RenderSettings,
    (load_ms, upload_ms): (f64, f64),
    summary: &mut serde_json::Value,
) -> Result<String> {
    let (ctx, vt, out) = (g.ctx, g.vt, g.out);
    let r = VolumeRenderer::new(ctx)?;
    let scene = Scene {
        volume: vt,
        camera,
        settings,
    };
    let t_frames = Instant::now();
    let first_ms = match (a.progressive, &vt.paged) {
        (Some(n), Some(p)) => {
            first_image(&r, ctx, scene, tables, out, p, n)?;
            Some(t_frames.elapsed().as_secs_f64() * 1e3)
        }
        _ => None,
    };
    let (info, frames) = r.render_complete(ctx, scene, tables, out, None)?;
    ctx.wait()?;
    let full_ms = t_frames.elapsed().as_secs_f64() * 1e3;
    if vt.paged.is_some() {
        let first = first_ms.unwrap_or(full_ms);
        eprintln!(
            "volscope: read {load_ms:.0} ms, prepare and upload {upload_ms:.0} ms, first image {:.0} ms after that ({:.0} ms from the start), full resolution {full_ms:.0} ms ({:.0} ms from the start)",
            first,
            load_ms + upload_ms + first,
            load_ms + upload_ms + full_ms
        );
        summary["timing"] = serde_json::json!({
            "read_ms": load_ms, "upload_ms": upload_ms,
            "first_image_ms": first, "full_resolution_ms": full_ms,
        });
    }
    if let Some(st) = &info.stream {
        eprintln!("volscope: {} after {frames} frame(s)", st.describe());
        summary["stream"] = serde_json::json!({
            "resident": st.resident,
            "capacity": st.capacity,
            "pool_bytes": st.pool_bytes,
            "frames": frames,
            "coarser_than_wanted": st.coarser_than_wanted,
            "bricks_fetched": st.source.arrived,
            "bytes_fetched": st.source.bytes,
        });
    }
    if let Some((e, n)) = info.empty_bricks {
        log::info!("{e} of {n} bricks empty");
    }
    if let Some(n) = &info.note {
        eprintln!("volscope: {n}");
    }
    let drawn_on = if settings.mode.needs_compute() || vt.chunks.is_some() || vt.paged.is_some() {
        RenderPath::Compute
    } else {
        settings.path
    };
    summary["slices"] = serde_json::json!(info.plan.count);
    summary["delta"] = serde_json::json!(info.plan.delta);
    if a.frames > 0 {
        bench(ctx, &r, scene, tables, out, a.frames)?;
    }
    Ok(format!(
        "{}, {} slices, Δ = {:.3} voxels, {drawn_on:?}",
        settings.mode.name(),
        info.plan.count,
        info.plan.delta,
    ))
}

/// `--progressive N`: N bricks a frame until the first image, the first
/// frame with the whole pinned level in (an asynchronous source's first
/// frames show only the coarse copy).
fn first_image(
    r: &VolumeRenderer,
    ctx: &GpuContext,
    scene: Scene<'_>,
    tables: &mut TfTextures,
    out: &Target,
    p: &crate::render::paging::PagedVolume,
    n: usize,
) -> Result<()> {
    p.set_max_loads(n);
    let mut info = r.render(ctx, scene, tables, out, None)?;
    while info.stream.is_some_and(|s| !s.coarse_ready) {
        if !p.wait_for_bricks(crate::render::renderer::BRICK_WAIT) {
            break;
        }
        info = r.render(ctx, scene, tables, out, None)?;
    }
    ctx.wait()?;
    Ok(())
}

/// Time `frames` frames after a warm-up one: GPU timestamps when the device
/// has them, and wall time (submit to finish) always.
fn bench(
    ctx: &GpuContext,
    r: &VolumeRenderer,
    scene: Scene<'_>,
    tables: &mut TfTextures,
    out: &Target,
    frames: u32,
) -> Result<()> {
    let s = scene.settings;
    let timer = GpuTimer::new(ctx);
    r.render(ctx, scene, tables, out, timer.as_ref())?;
    ctx.wait()?;
    let (mut wall, mut gpu) = (Vec::new(), Vec::new());
    for _ in 0..frames {
        let t = Instant::now();
        r.render(ctx, scene, tables, out, timer.as_ref())?;
        ctx.wait()?;
        wall.push(t.elapsed().as_secs_f64() * 1e3);
        if let Some(t) = &timer {
            gpu.push(t.read_ms(ctx)?);
        }
    }
    let stat = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        (v[v.len() / 2], v.iter().sum::<f64>() / v.len() as f64)
    };
    let (wm, wa) = stat(&mut wall);
    // The path that ran: modes that need whole rays, chunked and streamed
    // volumes are drawn by the compute path whatever was asked.
    let v = scene.volume;
    let ran = if s.mode.needs_compute() || v.chunks.is_some() || v.paged.is_some() {
        RenderPath::Compute
    } else {
        s.path
    };
    let mut line = format!(
        "{ran:?} {}x{}: wall {wm:.2} ms/frame median, {wa:.2} mean over {frames} frames",
        out.width, out.height
    );
    if !gpu.is_empty() {
        let (gm, ga) = stat(&mut gpu);
        line += &format!("; GPU timestamps {gm:.2} ms median, {ga:.2} mean");
    }
    let _ = writeln!(std::io::stdout(), "{line} on {}", ctx.describe());
    Ok(())
}
