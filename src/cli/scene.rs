//! `volscope scene FILE`: a baked volume applied to geometry as the
//! chapter's shaders apply it, headless, with the analytic version of the
//! same effect and the error between them on the lit surface.

use crate::render::scene_pass::ScenePass;
use crate::render::{Camera, ContextOptions, GpuContext, UploadOptions, VolumeTexture};
use crate::scene::compare::{heat_map, shade_all, surface_error, surfaces};
use crate::scene::geometry::Shape;
use crate::scene::shade::{from_analytic, from_texture};
use crate::scene::{Analytic, Effect, Placement, Use};
use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `volscope scene`.
#[derive(Args, Debug)]
pub struct SceneArgs {
    /// The baked volume (not needed with --sweep).
    #[arg(required_unless_present = "sweep")]
    file: Option<PathBuf>,
    /// Bake the tube light and the point light at 16³ … 256³ in every
    /// format that holds them, with and without mirror-once, and write
    /// error against bytes and time into the folder -o names.
    #[arg(long)]
    sweep: bool,
    /// With --sweep: stop at 64³.
    #[arg(long)]
    quick: bool,
    /// How the shader uses the volume: attenuation, light-vector, solid,
    /// specular or fog (default: from the bake recorded in the file).
    #[arg(long = "use")]
    usage: Option<String>,
    /// Geometry: wall, floor, sphere, box, vase, or a mesh file (.glb,
    /// .gltf, .obj; fitted into [-1,1]^3). Default: the use's classic
    /// receiver.
    #[arg(long)]
    geometry: Option<String>,
    /// Placement of the volume's [-1,1]^3 in the scene:
    /// TX,TY,TZ,RX,RY,RZ,S (or SX,SY,SZ), rotations in degrees.
    #[arg(long, allow_hyphen_values = true)]
    place: Option<String>,
    /// The chapter function to compare with: point-light, tube-light,
    /// noise, turbulence, marble or specular-lut, with the bake's default
    /// parameters (default: the bake recorded in the file's metadata).
    #[arg(long)]
    analytic: Option<String>,
    /// Write baked | analytic | |difference| side by side.
    #[arg(long)]
    compare: bool,
    /// Output image: .png (8-bit sRGB) or .exr (linear f32).
    #[arg(short, long)]
    output: PathBuf,
    /// Print the error figures as JSON.
    #[arg(long)]
    json: bool,
    /// Image size WIDTHxHEIGHT (of each panel with --compare).
    #[arg(long, default_value = "384x384")]
    size: String,
    /// Address mode: clamp, repeat, mirror, mirror-once (one, or three
    /// separated by commas).
    #[arg(long, default_value = "clamp")]
    address: String,
    /// Bump strength of the procedural normal map (0: flat).
    #[arg(long)]
    bump: Option<f64>,
    /// Light position X,Y,Z (attenuation and specular; default: the
    /// volume's centre).
    #[arg(long, allow_hyphen_values = true)]
    light: Option<String>,
    /// Specular: the exponent looked up.
    #[arg(long, default_value_t = 16.0)]
    k: f64,
    /// Camera azimuth in degrees.
    #[arg(long, allow_hyphen_values = true)]
    azimuth: Option<f64>,
    /// Camera elevation in degrees.
    #[arg(long, allow_hyphen_values = true)]
    elevation: Option<f64>,
    /// Camera distance in bounding radii of the scene.
    #[arg(long)]
    distance: Option<f64>,
    /// Fog: transfer function, a preset name or a JSON file (default: a
    /// pale fog, clear below 0.35 of the range).
    #[arg(long)]
    tf: Option<String>,
    /// Fog: value range LO,HI the transfer function spans (default: the
    /// data's range).
    #[arg(long, allow_hyphen_values = true)]
    range: Option<String>,
    /// Fog: slab spacing along the view axis, in voxels.
    #[arg(long, default_value_t = 1.0)]
    spacing: f64,
    /// GPU adapter name (substring).
    #[arg(long)]
    adapter: Option<String>,
}

/// The stage a use is seen on (`Use::stage`) and its camera.
fn defaults(u: Use) -> (Shape, &'static str, Camera, f64) {
    let cam = Camera::default();
    let camera = match u {
        Use::LightVector => Camera {
            azimuth_deg: 0.0,
            elevation_deg: 10.0,
            ..cam
        },
        Use::Attenuation => cam,
        Use::Solid | Use::Specular => Camera {
            distance: 1.8,
            ..cam
        },
        Use::Fog => Camera {
            distance: 2.2,
            ..cam
        },
    };
    let stage = u.stage();
    (stage.shape, stage.placement, camera, stage.bump)
}

fn triple(s: &str, what: &str) -> Result<[f64; 3]> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| anyhow!("{what} {s}: expected X,Y,Z"))?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok([x, y, z]),
        _ => bail!("{what} {s}: expected three finite numbers X,Y,Z"),
    }
}

/// Run `scene`.
pub fn run(a: SceneArgs) -> Result<()> {
    if a.sweep {
        return sweep(&a);
    }
    let file = a.file.clone().context("a volume file is needed")?;
    let [w, h] = crate::session::compose::parse_size(&a.size).context("--size")?;
    let ext = a
        .output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    if ext != "png" && ext != "exr" {
        bail!("-o {}: the image must be .png or .exr", a.output.display());
    }
    let v = crate::formats::load(&file, &crate::formats::LoadOptions::default())
        .map_err(anyhow::Error::from)
        .with_context(|| file.display().to_string())?;
    let (usage, analytic) = resolve_use(&a, &file, &v)?;
    if usage == Use::LightVector && v.channels < 4 {
        bail!(
            "--use light-vector needs RGB + A (a tube light); {} has {} channel(s)",
            file.display(),
            v.channels
        );
    }
    // The fog's analytic image is the reference integral of the volume
    // itself, so only the other uses need a function to compare with.
    if a.compare && usage != Use::Fog && analytic.is_none() {
        bail!(
            "--compare needs the analytic function: name it with --analytic KIND ({})",
            crate::scene::named::NAMES_TEXT
        );
    }
    let (shape0, place0, mut camera, bump0) = defaults(usage);
    let (mesh, geometry_name) = receiver(a.geometry.as_deref(), shape0)?;
    let placement = Placement::parse(a.place.as_deref().unwrap_or(place0)).ok_or_else(|| {
        anyhow!("--place: expected TX,TY,TZ,RX,RY,RZ,S or ...,SX,SY,SZ with non-zero scales")
    })?;
    if let Some(x) = a.azimuth {
        camera.azimuth_deg = x;
    }
    if let Some(x) = a.elevation {
        camera.elevation_deg = x;
    }
    if let Some(x) = a.distance {
        camera.distance = x;
    }
    let effect = effect_for(&a, usage, placement, bump0, &v, analytic.as_ref())?;
    let ctx = GpuContext::new(&ContextOptions {
        adapter: a.adapter.clone(),
        prefer_cpu: false,
    })?;
    let vt = VolumeTexture::new(
        &ctx,
        &v,
        UploadOptions {
            mips: false,
            premultiply: false,
            use_bc: true,
        },
    )?;
    let pass = ScenePass::new(&ctx)?;
    let t0 = Instant::now();
    let img = pass.render(&ctx, &vt, &mesh, &effect, &camera, w, h)?;
    let baked_ms = t0.elapsed().as_secs_f64() * 1e3;
    if usage == Use::Fog {
        let out = super::scene_fog::Output {
            path: &a.output,
            png: ext == "png",
            compare: a.compare,
            json: a.json,
            geometry: &geometry_name,
            input: &file,
        };
        return super::scene_fog::finish(&ctx, &vt, &v, img, &camera, &effect, baked_ms, &out);
    }
    let shot = Shot {
        img: &img,
        effect: &effect,
        geometry: &geometry_name,
        input: &file,
        baked_ms,
        size: [w, h],
        png: ext == "png",
    };
    match &analytic {
        Some(an) => compare_and_write(&a, &shot, &v, an),
        None => write_uncompared(&a, &shot, &v),
    }
}

/// `--sweep`: the bakes at every size and format, and their table.
fn sweep(a: &SceneArgs) -> Result<()> {
    let ctx = GpuContext::new(&ContextOptions {
        adapter: a.adapter.clone(),
        prefer_cpu: false,
    })?;
    let rows = super::scene_sweep::run(&ctx, &a.output, a.quick)?;
    let mut o = std::io::stdout();
    let _ = writeln!(
        o,
        "| use | size | format | mirror-once | bytes | ms | max LSB | RMS LSB |"
    );
    let _ = writeln!(o, "|---|---|---|---|---|---|---|---|");
    for r in &rows {
        let _ = writeln!(
            o,
            "| {} | {}³ | {} | {} | {} | {:.1} | {:.2} | {:.3} |",
            r.usage,
            r.size,
            r.format,
            if r.mirror_once { "yes" } else { "no" },
            r.bytes,
            r.ms,
            r.max_lsb,
            r.rms_lsb
        );
    }
    let _ = writeln!(
        o,
        "wrote {} rows to {} on {}",
        rows.len(),
        a.output.display(),
        ctx.describe()
    );
    Ok(())
}

/// The use (from --use, else the file's: its recipe, the function named,
/// or what its data looks made for, `scene::defaults`) and the analytic
/// function (from --analytic, else the recipe's, else none).
fn resolve_use(
    a: &SceneArgs,
    file: &std::path::Path,
    v: &crate::volume::Volume,
) -> Result<(Use, Option<Analytic>)> {
    let asked = a
        .usage
        .as_deref()
        .map(|u| {
            Use::parse(u).ok_or_else(|| {
                anyhow!("--use {u}: expected attenuation, light-vector, solid, specular or fog")
            })
        })
        .transpose()?;
    let named = match &a.analytic {
        Some(n) => Some(Analytic::named(n).map_err(|e| anyhow!("--analytic {e}"))?),
        None => None,
    };
    let analytic = named
        .clone()
        .or_else(|| crate::scene::named::analytic_for(v, None));
    let name = file
        .file_name()
        .map(|n| n.to_string_lossy())
        .unwrap_or_default();
    let usage =
        asked.unwrap_or_else(|| crate::scene::defaults::default_use(v, &name, named.as_ref()));
    Ok((usage, analytic))
}

/// The mesh `--geometry` names (a built-in shape or a mesh file) and its
/// name for the summary, or the use's classic receiver.
fn receiver(geometry: Option<&str>, default: Shape) -> Result<(crate::mesh::Mesh, String)> {
    let Some(g) = geometry else {
        return Ok((default.mesh(), default.name().to_string()));
    };
    match Shape::parse(g) {
        Some(s) => Ok((s.mesh(), s.name().to_string())),
        None if [".glb", ".gltf", ".obj"]
            .iter()
            .any(|e| g.to_ascii_lowercase().ends_with(e)) =>
        {
            let m = crate::mesh::io::load(std::path::Path::new(g))
                .with_context(|| format!("--geometry {g}"))?;
            Ok((m, g.to_string()))
        }
        None => bail!(
            "--geometry {g}: expected wall, floor, sphere, box, vase or a .glb/.gltf/.obj mesh"
        ),
    }
}

/// The effect the command line asks for; the specular table's range comes
/// from the analytic function where there is one.
fn effect_for(
    a: &SceneArgs,
    usage: Use,
    placement: Placement,
    bump0: f64,
    v: &crate::volume::Volume,
    analytic: Option<&Analytic>,
) -> Result<Effect> {
    Ok(Effect {
        usage,
        placement,
        address: super::render_options::parse_address(&a.address)?,
        octant: crate::scene::octant_bake(&v.metadata),
        bump: a.bump.unwrap_or(bump0),
        k: a.k,
        kmax: analytic.map_or(64.0, Analytic::kmax),
        light: a
            .light
            .as_deref()
            .map(|s| triple(s, "--light"))
            .transpose()?,
        albedo: if usage == Use::Fog {
            crate::scene::fog::FOG_ALBEDO
        } else {
            Effect::default().albedo
        },
        fog: if usage == Use::Fog {
            super::scene_fog::params(&a.tf, &a.range, a.spacing, v)?
        } else {
            Default::default()
        },
        ..Effect::default()
    })
}

/// A rendered surface scene and what its summary names.
struct Shot<'a> {
    img: &'a crate::render::scene_pass::SceneImage,
    effect: &'a Effect,
    geometry: &'a str,
    input: &'a std::path::Path,
    baked_ms: f64,
    size: [u32; 2],
    png: bool,
}

/// The baked image measured against the analytic function (and its f64
/// twin), written alone or with --compare beside the analytic image and
/// the heat map of their difference, and the figures printed.
fn compare_and_write(
    a: &SceneArgs,
    shot: &Shot,
    v: &crate::volume::Volume,
    an: &Analytic,
) -> Result<()> {
    let (img, effect) = (shot.img, shot.effect);
    let [w, h] = shot.size;
    let s = surfaces(&img.position, &img.normal, &img.tangent);
    let t1 = Instant::now();
    let exact = shade_all(effect, &s, img.eye, from_analytic(effect, an));
    let analytic_ms = t1.elapsed().as_secs_f64() * 1e3;
    let twin = shade_all(effect, &s, img.eye, from_texture(effect, v));
    let err = surface_error(&img.colour, &exact, &s, w);
    let golden = surface_error(&img.colour, &twin, &s, w);
    let (pixels, width) = if a.compare {
        let heat = heat_map(&img.colour, &exact, &s, (err.max_lsb).max(1.0));
        side_by_side(&img.colour, &exact, &heat, w, h)
    } else {
        (img.colour.clone(), w)
    };
    let summary = serde_json::json!({
        "use": effect.usage.name(),
        "geometry": shot.geometry,
        "max_lsb": err.max_lsb,
        "rms_lsb": err.rms_lsb,
        "worst_pixel": err.worst_pixel,
        "baked_ms": shot.baked_ms,
        "analytic_ms": analytic_ms,
        "pixels": err.pixels,
        "gpu_vs_f64_twin_max_lsb": golden.max_lsb,
        "placement": effect.placement,
        "input": shot.input.display().to_string(),
    });
    write_image(&a.output, shot.png, &pixels, width, h, &summary.to_string())?;
    let mut o = std::io::stdout();
    if a.json {
        let _ = writeln!(o, "{}", serde_json::to_string_pretty(&summary)?);
    } else {
        let _ = writeln!(
            o,
            "wrote {} ({}x{h}, {} on the {}): baked vs analytic max {:.2} LSB, rms {:.3} LSB at pixel {:?} over {} lit pixels",
            a.output.display(),
            width,
            effect.usage.name(),
            shot.geometry,
            err.max_lsb,
            err.rms_lsb,
            err.worst_pixel,
            err.pixels
        );
    }
    Ok(())
}

/// The baked image written with no analytic function to measure it by:
/// the summary keeps the same fields, the errors against the analytic
/// image null; the GPU is still checked against its f64 twin.
fn write_uncompared(a: &SceneArgs, shot: &Shot, v: &crate::volume::Volume) -> Result<()> {
    let (img, effect) = (shot.img, shot.effect);
    let [w, h] = shot.size;
    let s = surfaces(&img.position, &img.normal, &img.tangent);
    let twin = shade_all(effect, &s, img.eye, from_texture(effect, v));
    let golden = surface_error(&img.colour, &twin, &s, w);
    let summary = serde_json::json!({
        "use": effect.usage.name(),
        "geometry": shot.geometry,
        "max_lsb": null,
        "rms_lsb": null,
        "worst_pixel": null,
        "baked_ms": shot.baked_ms,
        "analytic_ms": null,
        "pixels": golden.pixels,
        "gpu_vs_f64_twin_max_lsb": golden.max_lsb,
        "placement": effect.placement,
        "input": shot.input.display().to_string(),
    });
    write_image(&a.output, shot.png, &img.colour, w, h, &summary.to_string())?;
    let mut o = std::io::stdout();
    if a.json {
        let _ = writeln!(o, "{}", serde_json::to_string_pretty(&summary)?);
    } else {
        let _ = writeln!(
            o,
            "wrote {} ({w}x{h}, {} on the {}) in {:.1} ms; no analytic function to compare with (name one with --analytic)",
            a.output.display(),
            effect.usage.name(),
            shot.geometry,
            shot.baked_ms
        );
    }
    Ok(())
}

/// Baked | analytic | heat map, row by row, and the width of the three.
pub(super) fn side_by_side(
    baked: &[[f32; 4]],
    exact: &[[f64; 4]],
    heat: &[[f32; 4]],
    w: u32,
    h: u32,
) -> (Vec<[f32; 4]>, u32) {
    let exact32: Vec<[f32; 4]> = exact.iter().map(|p| p.map(|c| c as f32)).collect();
    let mut out = Vec::with_capacity((3 * w * h) as usize);
    for y in 0..h as usize {
        for panel in [baked, &exact32, heat] {
            out.extend_from_slice(&panel[y * w as usize..(y + 1) * w as usize]);
        }
    }
    (out, 3 * w)
}

/// The image as 8-bit sRGB PNG or linear EXR, with `text` (the figures) in it.
pub(super) fn write_image(
    path: &std::path::Path,
    png: bool,
    pixels: &[[f32; 4]],
    width: u32,
    h: u32,
    text: &str,
) -> Result<()> {
    if png {
        let rgb = crate::render::readback::to_srgb8(pixels, [0.0; 3]);
        crate::formats::image_out::write_png(path, &rgb, width, h, text)?;
    } else {
        crate::formats::image_out::write_exr(path, pixels, width, h, text)?;
    }
    Ok(())
}
