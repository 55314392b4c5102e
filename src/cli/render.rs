//! `volscope render FILE -o OUT.png|OUT.exr`: draw a volume (or one
//! orthogonal plane) offscreen and write the image. PNG is 8-bit sRGB over a
//! background; EXR is linear premultiplied f32 RGBA. Both carry the render
//! settings (a PNG tEXt chunk / an EXR header attribute, key
//! `volscope-render`).

use super::InputArgs;
use crate::render::{
    self, Camera, ChannelMode, Classify, ContextOptions, Filter, GpuContext, RenderPath,
    RenderSettings, Target, TargetFormat, TfTextures, UploadOptions, VolumeTexture,
};
use crate::volume::Volume;
use anyhow::{bail, Context, Result};
use clap::Args;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::render_draw::{draw_plane, draw_volume, Gpu};
use super::render_session::run_session;

pub use super::render_options::ModeArgs;
use super::render_options::{load_tf, parse_address, parse_background, parse_channel, parse_clip};

/// Arguments of `volscope render`.
#[derive(Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub(super) input: InputArgs,
    /// Output image: .png (8-bit sRGB) or .exr (linear f32).
    #[arg(short, long)]
    pub(super) output: PathBuf,
    /// FILE is a `.volscope.ron` session (implied by that extension): render
    /// it as the viewer shows it (its volume, transfer function, camera,
    /// classification, slice count, channel, filter and address modes).
    /// Only -o, --size/--width/--height, --views and --adapter then apply.
    #[arg(long)]
    pub(super) session: bool,
    /// Image size as WIDTHxHEIGHT (overrides --width and --height).
    #[arg(long)]
    pub(super) size: Option<String>,
    /// With a session: 3d (the 3D view) or all (the four views arranged by
    /// the session's layout, slices fitted to their cells).
    #[arg(long, default_value = "3d")]
    pub(super) views: String,
    /// Image width in pixels.
    #[arg(long, default_value_t = 512)]
    pub(super) width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 512)]
    pub(super) height: u32,
    /// Number of slices over the box's depth (overrides --spacing).
    #[arg(long = "slices", alias = "slice-count")]
    pub(super) slice_count: Option<u32>,
    /// Slice spacing along the view direction, in voxels.
    #[arg(long, default_value_t = 0.5)]
    pub(super) spacing: f64,
    /// Classification: post (1D table) or preint (pre-integrated slabs).
    #[arg(long, default_value = "post")]
    pub(super) classify: String,
    /// Implementation: raster (slice polygons) or compute (per-pixel march).
    #[arg(long, default_value = "raster")]
    pub(super) path: String,
    /// Offscreen target: rgba8, rgba16f, rgba32f, or auto (rgba32f where the
    /// GPU can blend it, else rgba16f: half-float blending drifts by up to
    /// ~1e-2 over hundreds of thin slices on drivers that round toward zero).
    #[arg(long, default_value = "auto")]
    pub(super) target: String,
    /// Transfer function: a preset (grey, marble, hot, spike, ct, ct-bone,
    /// ct-soft-tissue, ct-lung, ct-angio, ct-skin, mr-default, mr-angio,
    /// density) or a JSON file. The ct presets are in HU. Default: density
    /// for a fog volume, else grey.
    #[arg(long, default_value = "auto")]
    pub(super) tf: String,
    /// Transfer-function value domain LO,HI (default: the channel's range;
    /// the ct preset's is -1024,3071).
    #[arg(long, allow_hyphen_values = true)]
    pub(super) range: Option<String>,
    /// Write the transfer function used (with its domain) to this JSON file.
    #[arg(long)]
    pub(super) save_tf: Option<PathBuf>,
    /// Channel: r, g, b, a, luminance, rgba (colour+opacity), bx2, vector.
    #[arg(long)]
    pub(super) channel: Option<String>,
    /// Filtering: nearest, trilinear or quadrilinear.
    #[arg(long, default_value = "trilinear")]
    pub(super) filter: String,
    /// Address mode: clamp, repeat, mirror, mirror-once; one for all axes
    /// or three separated by commas.
    #[arg(long, default_value = "clamp")]
    pub(super) address: String,
    /// Show texture space over [-N, N] (0: the texture once).
    #[arg(long, default_value_t = 0)]
    pub(super) tile: u32,
    /// Camera azimuth in degrees (about +y; 0 looks down -z).
    #[arg(long, default_value_t = 30.0, allow_hyphen_values = true)]
    pub(super) azimuth: f64,
    /// Camera elevation in degrees.
    #[arg(long, default_value_t = 20.0, allow_hyphen_values = true)]
    pub(super) elevation: f64,
    /// Camera distance in bounding-sphere radii (below 1 can be inside the volume).
    #[arg(long, default_value_t = 3.0)]
    pub(super) distance: f64,
    /// Orthographic projection.
    #[arg(long)]
    pub(super) ortho: bool,
    /// Vertical field of view in degrees (perspective).
    #[arg(long, default_value_t = 40.0)]
    pub(super) fov: f64,
    /// Draw one orthogonal plane instead: x=INDEX, y=INDEX or z=INDEX.
    #[arg(long)]
    pub(super) plane: Option<String>,
    /// Planes: window/level as LEVEL,WIDTH (grey ramp instead of the TF).
    #[arg(long, allow_hyphen_values = true)]
    pub(super) window: Option<String>,
    /// Compute path: stop rays at this opacity (1 = never; error ≤ (1 - t) × max emission).
    #[arg(long, default_value_t = 1.0)]
    pub(super) termination: f32,
    /// Compute path: do not skip bricks (empty ones, or in MIP and MinIP
    /// those that cannot change a ray), to measure what skipping saves.
    #[arg(long)]
    pub(super) no_skip: bool,
    /// Background colour R,G,B (linear, 0-1) for PNG output.
    #[arg(long, default_value = "0,0,0")]
    pub(super) background: String,
    /// Use the GPU adapter whose name contains this (else $VOLSCOPE_ADAPTER).
    #[arg(long)]
    pub(super) adapter: Option<String>,
    #[command(flatten)]
    pub(super) limits: super::gpu_limits::GpuLimits,
    /// A streamed volume: upload at most N bricks per frame, as the viewer
    /// does, and report the time to the first image and to full
    /// resolution (the image written is the full-resolution one).
    #[arg(long)]
    pub(super) progressive: Option<usize>,
    /// Render this many timed frames after a warm-up one and print ms/frame.
    #[arg(long, default_value_t = 0)]
    pub(super) frames: u32,
    #[command(flatten)]
    pub(super) modes: ModeArgs,
    /// Write the f64 reference image of the same scene (the exact
    /// integral, or the mode's dense reference) instead of a GPU frame.
    #[arg(long)]
    pub(super) reference: bool,
    /// Draw only part of the box: X0,Y0,Z0,X1,Y1,Z1 as fractions of it
    /// (0-1) per axis, e.g. a slab for MinIP of the airways.
    #[arg(long)]
    pub(super) clip: Option<String>,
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

/// Run `render`.
pub fn run(mut a: RenderArgs) -> Result<()> {
    if let Some(s) = &a.size {
        [a.width, a.height] = crate::session::compose::parse_size(s).context("--size")?;
    }
    if a.session || crate::session::is_session_file(&a.input.file) {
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
    let mode = channel_for(&a, &v)?;
    let tf = load_tf(&a.tf, a.range.as_deref(), &v, mode)?;
    let (render_mode, mode_params) = a.modes.resolve(&v, &a.input.file, &tf)?;
    if let Some(p) = &a.save_tf {
        tf.save(p).with_context(|| p.display().to_string())?;
    }
    let (filter, classify, path, target) = frame_options(&a)?;
    let bg = parse_background(&a.background)?;
    let settings = settings_for(
        &a,
        &v,
        mode,
        (render_mode, mode_params),
        (filter, classify, path),
    )?;
    let camera = camera_for(&a);
    if a.reference {
        return write_reference(&a, &v, &tf, &camera, &settings, bg);
    }
    let (ctx, target) = gpu_for(&a, path, target)?;
    let t0 = Instant::now();
    let v = std::sync::Arc::new(v);
    let vt = upload_volume(&ctx, &v, filter, mode)?;
    let upload_ms = t0.elapsed().as_secs_f64() * 1e3;
    // The draw reads the texture only (a streamed pool keeps its own
    // share of the volume): on a CPU device the texture is host memory
    // too, so holding the samples through the draw would keep the volume
    // in memory twice while the shaders compile and the frame renders.
    drop(v);
    let mut tables = TfTextures::new(&ctx, &tf)?;
    let out = Target::new(&ctx, a.width, a.height, target)?;
    let mut summary = summary_for(&a, &ctx, &vt, &tf, &settings, &camera, target);
    let gpu = Gpu {
        ctx: &ctx,
        vt: &vt,
        out: &out,
    };
    let what = match &a.plane {
        Some(p) => draw_plane(&a, &gpu, &tables, p, &settings, &mut summary)?,
        None => {
            let times = (load_ms, upload_ms);
            draw_volume(
                &a,
                &gpu,
                &mut tables,
                &camera,
                &settings,
                times,
                &mut summary,
            )?
        }
    };
    let px = render::read_target(&ctx, &out)?;
    write_image(&a, &px, bg, &summary.to_string())?;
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

/// What the image's summary starts with: the input, the adapter, the
/// transfer function, the settings, the camera and the target; the draw
/// adds its own figures.
fn summary_for(
    a: &RenderArgs,
    ctx: &GpuContext,
    vt: &VolumeTexture,
    tf: &crate::tf::TransferFunction,
    settings: &RenderSettings,
    camera: &Camera,
    target: TargetFormat,
) -> serde_json::Value {
    serde_json::json!({
        "input": a.input.file.display().to_string(),
        "dims": vt.dims.to_string(),
        "adapter": ctx.describe(),
        "tf": { "name": tf.name, "domain": tf.domain },
        "settings": settings,
        "camera": camera,
        "target": format!("{target:?}"),
        "width": a.width,
        "height": a.height,
    })
}

/// The device `render` draws on: the adapter asked for, with the limits
/// asked for (`--max-texture` and the like), said in the log. A session's
/// render opens it the same way.
pub(super) fn open_gpu(a: &RenderArgs) -> Result<GpuContext> {
    let mut ctx = GpuContext::new(&ContextOptions {
        adapter: a.adapter.clone(),
        prefer_cpu: false,
    })?;
    a.limits.apply(&mut ctx);
    log::info!("rendering on {}", ctx.describe());
    Ok(ctx)
}

/// The GPU the options name, with their limits, and the target format it
/// can draw into: RGBA16F where the raster path asks for RGBA32F and the
/// GPU cannot blend it.
fn gpu_for(
    a: &RenderArgs,
    path: RenderPath,
    mut target: TargetFormat,
) -> Result<(GpuContext, TargetFormat)> {
    let ctx = open_gpu(a)?;
    if target == TargetFormat::Rgba32f && path == RenderPath::Raster && !ctx.caps.f32_blendable {
        if a.target != "auto" {
            eprintln!("volscope: this GPU cannot blend into RGBA32F; rendering into RGBA16F");
        }
        target = TargetFormat::Rgba16f;
    }
    Ok((ctx, target))
}

/// The render settings the options name for `v`, refused where the mode
/// cannot show the channel.
fn settings_for(
    a: &RenderArgs,
    v: &Volume,
    mode: ChannelMode,
    (render_mode, mode_params): (render::RenderMode, render::ModeParams),
    (filter, classify, path): (Filter, Classify, RenderPath),
) -> Result<RenderSettings> {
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
        mix: render::ChannelMix::for_volume(v),
    };
    if let Some(why) = settings.mode.unavailable_for(settings.channel) {
        bail!(
            "--mode {} with --channel {:?}: {why}",
            settings.mode.name(),
            mode
        );
    }
    Ok(settings)
}

/// The camera the options place.
fn camera_for(a: &RenderArgs) -> Camera {
    Camera {
        azimuth_deg: a.azimuth,
        elevation_deg: a.elevation,
        distance: a.distance,
        ortho: a.ortho,
        fov_y_deg: a.fov,
        ..Camera::default()
    }
}

/// `v` uploaded (streamed where it is too large to hold), with mips for
/// quadrilinear filtering and premultiplied for RGBA; the upload's notes
/// go to stderr.
fn upload_volume(
    ctx: &GpuContext,
    v: &std::sync::Arc<Volume>,
    filter: Filter,
    mode: ChannelMode,
) -> Result<VolumeTexture> {
    let upload = UploadOptions {
        mips: filter == Filter::Quadrilinear,
        premultiply: mode == ChannelMode::Rgba,
        use_bc: true,
    };
    let vt = match v.streamed {
        Some(_) => VolumeTexture::streamed(ctx, v, upload)?,
        None => VolumeTexture::new_shared(ctx, v, upload)?,
    };
    for n in &vt.notes {
        eprintln!("volscope: {n}");
    }
    Ok(vt)
}

/// The channel `--channel` names, or the volume's default, if the volume
/// has it.
fn channel_for(a: &RenderArgs, v: &Volume) -> Result<ChannelMode> {
    let mode = match &a.channel {
        Some(c) => parse_channel(c)?,
        None => ChannelMode::default_for(v),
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
    Ok(mode)
}

/// `--filter`, `--classify`, `--path` and `--target`.
fn frame_options(a: &RenderArgs) -> Result<(Filter, Classify, RenderPath, TargetFormat)> {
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
    let target = match a.target.to_ascii_lowercase().as_str() {
        "auto" => TargetFormat::Rgba32f,
        "rgba8" => TargetFormat::Rgba8,
        "rgba16f" => TargetFormat::Rgba16f,
        "rgba32f" => TargetFormat::Rgba32f,
        o => bail!("--target {o}: expected auto, rgba8, rgba16f or rgba32f"),
    };
    Ok((filter, classify, path, target))
}

/// The image `-o` names: PNG (sRGB over `bg`) or EXR, with `text`.
fn write_image(a: &RenderArgs, px: &[[f32; 4]], bg: [f32; 3], text: &str) -> Result<()> {
    let png = a
        .output
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if png {
        let rgb = render::readback::to_srgb8(px, bg);
        write_png(&a.output, &rgb, a.width, a.height, text)?;
    } else {
        write_exr(&a.output, px, a.width, a.height, text)?;
    }
    publish(&a.output);
    Ok(())
}

/// `--reference`: the f64 integrator's image instead of the GPU's.
fn write_reference(
    a: &RenderArgs,
    v: &Volume,
    tf: &crate::tf::TransferFunction,
    camera: &Camera,
    settings: &RenderSettings,
    bg: [f32; 3],
) -> Result<()> {
    let t = Instant::now();
    let px = super::render_reference::image(v, tf, camera, settings, (a.width, a.height))?;
    let text = serde_json::json!({
        "input": a.input.file.display().to_string(),
        "reference": true,
        "tf": { "name": tf.name, "domain": tf.domain },
        "settings": settings,
        "camera": camera,
    })
    .to_string();
    write_image(a, &px, bg, &text)?;
    let _ = writeln!(
        std::io::stdout(),
        "wrote {} ({}x{}, f64 reference, {}; {:.0} ms)",
        a.output.display(),
        a.width,
        a.height,
        settings.mode.name(),
        t.elapsed().as_secs_f64() * 1e3
    );
    Ok(())
}
