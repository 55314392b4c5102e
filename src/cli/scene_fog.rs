//! `volscope scene FILE --use fog`: the volume as fog through the scene,
//! the GPU's slabs (A) beside the reference integral stopped at the
//! surface (B), and the error between them over every pixel the fog's box
//! or a surface covers.

use crate::reference::RefOptions;
use crate::render::fog_pass::{FogPass, FOG_TABLE_SIZE};
use crate::render::scene_pass::{SceneImage, SCENE_HALF};
use crate::render::{Camera, GpuContext, VolumeTexture};
use crate::scene::compare::{error_over, heat_over, shade_all, surfaces};
use crate::scene::fog::{self, FogFrame, FogParams, Twin};
use crate::scene::shade::from_texture;
use crate::scene::Effect;
use crate::tf::{self, TransferFunction};
use crate::volume::Volume;
use anyhow::{anyhow, bail, Context, Result};
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// Tolerance of the reference integral per pixel: far below one 8-bit
/// step (1/255 ≈ 3.9e-3), so what the comparison shows is the slabs' error.
const REFERENCE_TOL: f64 = 1e-5;

/// The fog's transfer function and spacing from the command line.
pub fn params(
    tf_arg: &Option<String>,
    range: &Option<String>,
    spacing: f64,
    v: &Volume,
) -> Result<FogParams> {
    if !(spacing.is_finite() && spacing > 0.0) {
        bail!("--spacing {spacing}: expected a positive number of voxels");
    }
    let mut tf = match tf_arg {
        None => fog::default_tf(),
        Some(t) if t.ends_with(".json") || Path::new(t).is_file() => {
            TransferFunction::load(Path::new(t)).with_context(|| t.clone())?
        }
        Some(t) => tf::preset(t)?,
    };
    tf.domain = match range {
        Some(r) => {
            let v: Vec<f32> = r
                .split(',')
                .map(|x| x.trim().parse::<f32>())
                .collect::<std::result::Result<_, _>>()
                .map_err(|_| anyhow!("--range {r}: expected LO,HI"))?;
            match v[..] {
                [lo, hi] if lo < hi && lo.is_finite() && hi.is_finite() => [lo, hi],
                _ => bail!("--range {r}: expected two finite numbers LO,HI with LO < HI"),
            }
        }
        None => fog::default_params(v).tf.domain,
    };
    Ok(FogParams { tf, spacing })
}

/// Where and how to write the result.
pub struct Output<'a> {
    pub path: &'a Path,
    pub png: bool,
    pub compare: bool,
    pub json: bool,
    pub geometry: &'a str,
    pub input: &'a Path,
}

/// Fog the scene pass's image, measure it against the reference and write
/// the image and figures.
#[allow(clippy::too_many_arguments)]
pub fn finish(
    ctx: &GpuContext,
    vt: &VolumeTexture,
    v: &Volume,
    img: SceneImage,
    camera: &Camera,
    effect: &Effect,
    scene_ms: f64,
    out: &Output<'_>,
) -> Result<()> {
    let half = crate::view::world_half_extent(v);
    let pass = FogPass::new(ctx)?;
    let t0 = Instant::now();
    let baked = pass.apply(ctx, vt, half, &img, camera, effect)?;
    let baked_ms = scene_ms + t0.elapsed().as_secs_f64() * 1e3;
    let (w, h) = (img.width, img.height);
    let view = camera.view(SCENE_HALF, w, h);
    let frame = FogFrame::new(effect, half, &view).context("the placement cannot be inverted")?;
    let s = surfaces(&img.position, &img.normal, &img.tangent);
    let under = shade_all(effect, &s, img.eye, from_texture(effect, v));
    let rv = fog::ref_volume(v);
    let twin_image =
        |t: Twin<'_>| fog::render(&frame, &view, &rv, &effect.fog, &img.position, &under, t);
    let t1 = Instant::now();
    let exact = twin_image(Twin::Exact(RefOptions {
        tol: REFERENCE_TOL,
        ..Default::default()
    }));
    let analytic_ms = t1.elapsed().as_secs_f64() * 1e3;
    let table = tf::bake_1d(&effect.fog.tf, FOG_TABLE_SIZE);
    let twin = twin_image(Twin::Slabs(&table));
    let mask = fog::mask(&frame, &view, &img.position);
    let err = error_over(&baked.colour, &exact, &mask, w);
    let golden = error_over(&baked.colour, &twin, &mask, w);
    let (pixels, width) = if out.compare {
        let heat = heat_over(&baked.colour, &exact, &mask, err.max_lsb.max(1.0));
        super::scene::side_by_side(&baked.colour, &exact, &heat, w, h)
    } else {
        (baked.colour.clone(), w)
    };
    let summary = serde_json::json!({
        "use": "fog",
        "geometry": out.geometry,
        "max_lsb": err.max_lsb,
        "rms_lsb": err.rms_lsb,
        "worst_pixel": err.worst_pixel,
        "baked_ms": baked_ms,
        "analytic_ms": analytic_ms,
        "fog_gpu_ms": baked.ms,
        "fog_timing": baked.timing,
        "pixels": err.pixels,
        "gpu_vs_f64_twin_max_lsb": golden.max_lsb,
        "spacing_voxels": effect.fog.spacing,
        "tf_domain": effect.fog.tf.domain,
        "placement": effect.placement,
        "input": out.input.display().to_string(),
    });
    super::scene::write_image(out.path, out.png, &pixels, width, h, &summary.to_string())?;
    let mut o = std::io::stdout();
    if out.json {
        let _ = writeln!(o, "{}", serde_json::to_string_pretty(&summary)?);
    } else {
        let _ = writeln!(
            o,
            "wrote {} ({width}x{h}, fog over the {}, slabs every {} voxel): slabs vs reference max {:.2} LSB, rms {:.3} LSB at pixel {:?} over {} pixels; fog pass {:.2} ms ({})",
            out.path.display(),
            out.geometry,
            effect.fog.spacing,
            err.max_lsb,
            err.rms_lsb,
            err.worst_pixel,
            err.pixels,
            baked.ms,
            baked.timing
        );
    }
    Ok(())
}
