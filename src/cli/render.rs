//! `volscope render FILE -o OUT.png|OUT.exr`: draw a volume (or one
//! orthogonal plane) offscreen and write the image. PNG is 8-bit sRGB over a
//! background; EXR is linear premultiplied f32 RGBA. Both carry the render
//! settings (a PNG tEXt chunk / an EXR header attribute, key
//! `volscope-render`).

use super::InputArgs;
use crate::render::renderer::Scene;
use crate::render::timing::GpuTimer;
use crate::render::{
    self, Camera, ChannelMode, Classify, ContextOptions, Filter, GpuContext, PlaneRenderer,
    PlaneSettings, PlaneView, RenderPath, RenderSettings, Target, TargetFormat, TfTextures,
    UploadOptions, VolumeRenderer, VolumeTexture,
};
use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub use super::render_options::ModeArgs;
use super::render_options::{
    load_tf, parse_address, parse_background, parse_channel, parse_clip, parse_pair,
};

/// Arguments of `volscope render`.
#[derive(Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    input: InputArgs,
    /// Output image: .png (8-bit sRGB) or .exr (linear f32).
    #[arg(short, long)]
    output: PathBuf,
    /// FILE is a `.volscope.ron` session (implied by that extension): render
    /// it as the viewer shows it (its volume, transfer function, camera,
    /// classification, slice count, channel, filter and address modes).
    /// Only -o, --size/--width/--height, --views and --adapter then apply.
    #[arg(long)]
    session: bool,
    /// Image size as WIDTHxHEIGHT (overrides --width and --height).
    #[arg(long)]
    size: Option<String>,
    /// With a session: 3d (the 3D view) or all (the four views arranged by
    /// the session's layout, slices fitted to their cells).
    #[arg(long, default_value = "3d")]
    views: String,
    /// Image width in pixels.
    #[arg(long, default_value_t = 512)]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 512)]
    height: u32,
    /// Number of slices over the box's depth (overrides --spacing).
    #[arg(long = "slices", alias = "slice-count")]
    slice_count: Option<u32>,
    /// Slice spacing along the view direction, in voxels.
    #[arg(long, default_value_t = 0.5)]
    spacing: f64,
    /// Classification: post (1D table) or preint (pre-integrated slabs).
    #[arg(long, default_value = "post")]
    classify: String,
    /// Implementation: raster (slice polygons) or compute (per-pixel march).
    #[arg(long, default_value = "raster")]
    path: String,
    /// Offscreen target: rgba8, rgba16f, rgba32f, or auto (rgba32f where the
    /// GPU can blend it, else rgba16f: half-float blending drifts by up to
    /// ~1e-2 over hundreds of thin slices on drivers that round toward zero).
    #[arg(long, default_value = "auto")]
    target: String,
    /// Transfer function: a preset (grey, marble, hot, spike, ct, ct-bone,
    /// ct-soft-tissue, ct-lung, ct-angio, ct-skin, mr-default, mr-angio,
    /// density) or a JSON file. The ct presets are in HU. Default: density
    /// for a fog volume, else grey.
    #[arg(long, default_value = "auto")]
    tf: String,
    /// Transfer-function value domain LO,HI (default: the channel's range;
    /// the ct preset's is -1024,3071).
    #[arg(long, allow_hyphen_values = true)]
    range: Option<String>,
    /// Write the transfer function used (with its domain) to this JSON file.
    #[arg(long)]
    save_tf: Option<PathBuf>,
    /// Channel: r, g, b, a, luminance, rgba (colour+opacity), bx2, vector.
    #[arg(long)]
    channel: Option<String>,
    /// Filtering: nearest, trilinear or quadrilinear.
    #[arg(long, default_value = "trilinear")]
    filter: String,
    /// Address mode: clamp, repeat, mirror, mirror-once; one for all axes
    /// or three separated by commas.
    #[arg(long, default_value = "clamp")]
    address: String,
    /// Show texture space over [-N, N] (0: the texture once).
    #[arg(long, default_value_t = 0)]
    tile: u32,
    /// Camera azimuth in degrees (about +y; 0 looks down -z).
    #[arg(long, default_value_t = 30.0, allow_hyphen_values = true)]
    azimuth: f64,
    /// Camera elevation in degrees.
    #[arg(long, default_value_t = 20.0, allow_hyphen_values = true)]
    elevation: f64,
    /// Camera distance in bounding-sphere radii (below 1 can be inside the volume).
    #[arg(long, default_value_t = 3.0)]
    distance: f64,
    /// Orthographic projection.
    #[arg(long)]
    ortho: bool,
    /// Vertical field of view in degrees (perspective).
    #[arg(long, default_value_t = 40.0)]
    fov: f64,
    /// Draw one orthogonal plane instead: x=INDEX, y=INDEX or z=INDEX.
    #[arg(long)]
    plane: Option<String>,
    /// Planes: window/level as LEVEL,WIDTH (grey ramp instead of the TF).
    #[arg(long, allow_hyphen_values = true)]
    window: Option<String>,
    /// Compute path: stop rays at this opacity (1 = never; error ≤ (1 - t) × max emission).
    #[arg(long, default_value_t = 1.0)]
    termination: f32,
    /// Compute path: do not skip empty bricks.
    #[arg(long)]
    no_skip: bool,
    /// Background colour R,G,B (linear, 0-1) for PNG output.
    #[arg(long, default_value = "0,0,0")]
    background: String,
    /// Use the GPU adapter whose name contains this (else $VOLSCOPE_ADAPTER).
    #[arg(long)]
    adapter: Option<String>,
    #[command(flatten)]
    limits: super::gpu_limits::GpuLimits,
    /// A streamed volume: upload at most N bricks per frame, as the viewer
    /// does, and report the time to the first image and to full
    /// resolution (the image written is the full-resolution one).
    #[arg(long)]
    progressive: Option<usize>,
    /// Render this many timed frames after a warm-up one and print ms/frame.
    #[arg(long, default_value_t = 0)]
    frames: u32,
    #[command(flatten)]
    modes: ModeArgs,
    /// Write the f64 reference image of the same scene (the exact
    /// integral, or the mode's dense reference) instead of a GPU frame.
    #[arg(long)]
    reference: bool,
    /// Draw only part of the box: X0,Y0,Z0,X1,Y1,Z1 as fractions of it
    /// (0-1) per axis, e.g. a slab for MinIP of the airways.
    #[arg(long)]
    clip: Option<String>,
}

fn write_png(path: &Path, rgb: &[u8], w: u32, h: u32, text: &str) -> Result<()> {
    Ok(crate::formats::image_out::write_png(path, rgb, w, h, text)?)
}

fn write_exr(path: &Path, px: &[[f32; 4]], w: u32, h: u32, text: &str) -> Result<()> {
    Ok(crate::formats::image_out::write_exr(path, px, w, h, text)?)
}

/// Images are for sharing: give them the usual rw-r--r-- rather than the
/// temporary file's private mode.
fn publish(path: &Path) {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o644));
    }
    #[cfg(not(unix))]
    let _ = path;
}

/// Render a session as the viewer's export would: same volume, view and
/// renderer code path ([`crate::gui::scene`], [`crate::gui::export`]).
fn run_session(a: &RenderArgs, size: [u32; 2]) -> Result<()> {
    use crate::gui::export::{self, ExportFormat, ExportViews};
    use crate::gui::session::{self, Session};
    let format = ExportFormat::of_path(&a.output)
        .ok_or_else(|| anyhow!("-o {}: the image must be .png or .exr", a.output.display()))?;
    let views = match a.views.to_ascii_lowercase().as_str() {
        "3d" | "volume" => ExportViews::Volume3d,
        "all" => ExportViews::All,
        o => bail!("--views {o}: expected 3d or all"),
    };
    let spath = &a.input.file;
    let s = Session::load(spath)?;
    let vol = match &s.file {
        Some(f) => {
            let f = session::resolve_file(f, spath);
            let mut opts = a.input.load_options()?;
            opts.raw = s.raw.map(Into::into).or(opts.raw);
            crate::formats::load(&f, &opts)
                .map_err(anyhow::Error::from)
                .with_context(|| format!("session {}", spath.display()))?
        }
        None => crate::gui::default_volume::default_volume(),
    };
    let mut view = s.view.clone();
    let n = vol.dims().to_array();
    view.crosshair = [0, 1, 2].map(|i| view.crosshair[i].min(n[i] - 1));
    let mut ctx = GpuContext::new(&ContextOptions {
        adapter: a.adapter.clone(),
        prefer_cpu: false,
    })?;
    a.limits.apply(&mut ctx);
    log::info!("rendering on {}", ctx.describe());
    let mut hr = crate::gui::scene::Headless::new(ctx, &vol, &view)?;
    for n in hr.notes() {
        eprintln!("volscope: {n}");
    }
    let pic = export::compose(&vol, &view, views, size, &mut |sz| {
        Ok(hr.render(&vol, &view, sz)?)
    })?;
    let text = export::settings_text(&pic, &s, &vol, &hr.ctx.describe(), views);
    export::write(&a.output, format, &pic, &text)?;
    let what = pic.render.as_ref().map_or_else(String::new, |r| {
        format!(
            ", {} slices, {:?}, {:?}",
            r.slices, r.settings.classify, r.settings.path
        )
    });
    let _ = writeln!(
        std::io::stdout(),
        "wrote {} ({}x{}, session {}, {} view{what})",
        a.output.display(),
        pic.width,
        pic.height,
        spath.display(),
        views.name()
    );
    Ok(())
}

/// Run `render`.
pub fn run(mut a: RenderArgs) -> Result<()> {
    if let Some(s) = &a.size {
        [a.width, a.height] = crate::gui::export::parse_size(s).context("--size")?;
    }
    if a.session || crate::gui::session::is_session_file(&a.input.file) {
        return run_session(&a, [a.width, a.height]);
    }
    let ext = a
        .output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    if ext != "png" && ext != "exr" {
        bail!("-o {}: the image must be .png or .exr", a.output.display());
    }
    let t_load = Instant::now();
    let v = match super::stream::open(&a.input, a.limits.stream)? {
        Some(v) => v,
        None => a.input.load()?,
    };
    let load_ms = t_load.elapsed().as_secs_f64() * 1e3;
    let mode = match &a.channel {
        Some(c) => parse_channel(c)?,
        None => ChannelMode::default_for(&v),
    };
    if mode.code() > 0
        && mode.code() <= 3
        && mode.code() as u8 >= v.channels
        && mode != ChannelMode::A
    {
        bail!(
            "--channel {:?}: the volume has {} channel(s)",
            mode,
            v.channels
        );
    }
    if matches!(mode, ChannelMode::Rgba) && v.channels != 4 {
        bail!(
            "--channel rgba needs 4 channels; the volume has {}",
            v.channels
        );
    }
    let tf = load_tf(&a.tf, a.range.as_deref(), &v, mode)?;
    let (render_mode, mode_params) = a.modes.resolve(&v, &a.input.file, &tf)?;
    if let Some(p) = &a.save_tf {
        tf.save(p).with_context(|| p.display().to_string())?;
    }
    let filter = match a.filter.to_ascii_lowercase().as_str() {
        "nearest" | "point" => Filter::Nearest,
        "trilinear" | "linear" => Filter::Trilinear,
        "quadrilinear" | "mip" => Filter::Quadrilinear,
        o => bail!("--filter {o}: expected nearest, trilinear or quadrilinear"),
    };
    let classify = match a.classify.to_ascii_lowercase().as_str() {
        "post" => Classify::Post,
        "preint" | "pre" => Classify::Preint,
        o => bail!("--classify {o}: expected post or preint"),
    };
    let path = match a.path.to_ascii_lowercase().as_str() {
        "raster" => RenderPath::Raster,
        "compute" => RenderPath::Compute,
        o => bail!("--path {o}: expected raster or compute"),
    };
    let mut target = match a.target.to_ascii_lowercase().as_str() {
        "auto" => TargetFormat::Rgba32f,
        "rgba8" => TargetFormat::Rgba8,
        "rgba16f" => TargetFormat::Rgba16f,
        "rgba32f" => TargetFormat::Rgba32f,
        o => bail!("--target {o}: expected auto, rgba8, rgba16f or rgba32f"),
    };
    let bg = parse_background(&a.background)?;
    let settings = RenderSettings {
        path,
        classify,
        filter,
        address: parse_address(&a.address)?,
        tile: a.tile,
        channel: mode,
        spacing: a.spacing,
        slices: a.slice_count,
        termination: a.termination,
        skip_empty: !a.no_skip,
        mode: render_mode,
        params: mode_params,
        clip: a.clip.as_deref().map(parse_clip).transpose()?,
        mix: render::ChannelMix::for_volume(&v),
    };
    if let Some(why) = settings.mode.unavailable_for(settings.channel) {
        bail!(
            "--mode {} with --channel {:?}: {why}",
            settings.mode.name(),
            mode
        );
    }
    let camera = Camera {
        azimuth_deg: a.azimuth,
        elevation_deg: a.elevation,
        distance: a.distance,
        ortho: a.ortho,
        fov_y_deg: a.fov,
        ..Camera::default()
    };
    if a.reference {
        let t = Instant::now();
        let px = super::render_reference::image(&v, &tf, &camera, &settings, (a.width, a.height))?;
        let text = serde_json::json!({
            "input": a.input.file.display().to_string(),
            "reference": true,
            "tf": { "name": tf.name, "domain": tf.domain },
            "settings": settings,
            "camera": camera,
        })
        .to_string();
        if ext == "png" {
            let bg = parse_background(&a.background)?;
            write_png(
                &a.output,
                &render::readback::to_srgb8(&px, bg),
                a.width,
                a.height,
                &text,
            )?;
        } else {
            write_exr(&a.output, &px, a.width, a.height, &text)?;
        }
        publish(&a.output);
        let _ = writeln!(
            std::io::stdout(),
            "wrote {} ({}x{}, f64 reference, {}; {:.0} ms)",
            a.output.display(),
            a.width,
            a.height,
            settings.mode.name(),
            t.elapsed().as_secs_f64() * 1e3
        );
        return Ok(());
    }
    let mut ctx = GpuContext::new(&ContextOptions {
        adapter: a.adapter.clone(),
        prefer_cpu: false,
    })?;
    a.limits.apply(&mut ctx);
    log::info!("rendering on {}", ctx.describe());
    if target == TargetFormat::Rgba32f && path == RenderPath::Raster && !ctx.caps.f32_blendable {
        if a.target != "auto" {
            eprintln!("volscope: this GPU cannot blend into RGBA32F; rendering into RGBA16F");
        }
        target = TargetFormat::Rgba16f;
    }
    let t0 = Instant::now();
    let v = std::sync::Arc::new(v);
    let upload = UploadOptions {
        mips: filter == Filter::Quadrilinear,
        premultiply: mode == ChannelMode::Rgba,
        use_bc: true,
    };
    let vt = match v.streamed {
        Some(_) => VolumeTexture::streamed(&ctx, &v, upload)?,
        None => VolumeTexture::new_shared(&ctx, &v, upload)?,
    };
    for n in &vt.notes {
        eprintln!("volscope: {n}");
    }
    let upload_ms = t0.elapsed().as_secs_f64() * 1e3;
    let mut tables = TfTextures::new(&ctx, &tf)?;
    let out = Target::new(&ctx, a.width, a.height, target)?;
    let mut summary = serde_json::json!({
        "input": a.input.file.display().to_string(),
        "dims": vt.dims.to_string(),
        "adapter": ctx.describe(),
        "tf": { "name": tf.name, "domain": tf.domain },
        "settings": settings,
        "camera": camera,
        "target": format!("{target:?}"),
        "width": a.width,
        "height": a.height,
    });
    let what;
    if let Some(p) = &a.plane {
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
        let pr = PlaneRenderer::new(&ctx)?;
        pr.render(
            &ctx,
            &vt,
            &tables,
            plane,
            &PlaneSettings {
                filter,
                address: settings.address,
                tile: a.tile,
                channel: mode,
                window,
                mix: settings.mix,
            },
            &out,
        )?;
        summary["plane"] = serde_json::json!(p);
        what = format!("plane {p}");
    } else {
        let r = VolumeRenderer::new(&ctx)?;
        let scene = Scene {
            volume: &vt,
            camera: &camera,
            settings: &settings,
        };
        // A streamed volume is drawn until every brick the view wants is
        // resident, so the image written is the full-resolution one.
        let t_frames = Instant::now();
        let mut first_ms = None;
        if let (Some(n), Some(p)) = (a.progressive, &vt.paged) {
            p.set_max_loads(n);
            let mut info = r.render(&ctx, scene, &mut tables, &out, None)?;
            // An asynchronous source's first frames show only the coarse
            // copy: the first image is the first frame with the whole
            // pinned level in.
            while info.stream.is_some_and(|s| !s.coarse_ready) {
                if !p.wait_for_bricks(crate::render::renderer::BRICK_WAIT) {
                    break;
                }
                info = r.render(&ctx, scene, &mut tables, &out, None)?;
            }
            ctx.wait()?;
            first_ms = Some(t_frames.elapsed().as_secs_f64() * 1e3);
        }
        let (info, frames) = r.render_complete(&ctx, scene, &mut tables, &out, None)?;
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
        what = format!(
            "{}, {} slices, Δ = {:.3} voxels, {:?}",
            settings.mode.name(),
            info.plan.count,
            info.plan.delta,
            if settings.mode.needs_compute() || vt.chunks.is_some() || vt.paged.is_some() {
                RenderPath::Compute
            } else {
                path
            }
        );
        summary["slices"] = serde_json::json!(info.plan.count);
        summary["delta"] = serde_json::json!(info.plan.delta);
        if a.frames > 0 {
            bench(&ctx, &r, scene, &mut tables, &out, a.frames)?;
        }
    }
    let px = render::read_target(&ctx, &out)?;
    let text = summary.to_string();
    if ext == "png" {
        let rgb = render::readback::to_srgb8(&px, bg);
        write_png(&a.output, &rgb, a.width, a.height, &text)?;
    } else {
        write_exr(&a.output, &px, a.width, a.height, &text)?;
    }
    publish(&a.output);
    // A closed stdout (`| head`) is not an error worth a panic.
    let _ = writeln!(
        std::io::stdout(),
        "wrote {} ({}x{}, {what}; upload {upload_ms:.0} ms)",
        a.output.display(),
        a.width,
        a.height
    );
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
