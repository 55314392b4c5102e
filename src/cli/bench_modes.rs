//! `volscope bench`'s rows for the non-composite modes: MIP, MinIP,
//! average, iso-surface and shaded composite, each on the compute path
//! over the slice counts of the sweep, timed as the composite rows are and
//! measured against the f64 reference of the same mode, densely sampled
//! ([`crate::reference::modes`]), so each row is the sampling error of
//! that slice count.

use super::bench::{time_frames, Row};
use crate::reference::compare;
use crate::reference::modes::{render_lit, render_projection, Lighting, Lit, Projection, Sampling};
use crate::reference::RefVolume;
use crate::render::renderer::Scene;
use crate::render::timing::GpuTimer;
use crate::render::{
    read_target, Camera, GpuContext, ModeParams, RenderMode, RenderPath, RenderSettings, Target,
    TargetFormat, TfTextures, VolumeRenderer, VolumeTexture,
};
use crate::tf::TransferFunction;
use crate::volume::Volume;
use anyhow::Result;

/// What every mode row shares.
pub struct ModeBench<'a> {
    /// The device.
    pub ctx: &'a GpuContext,
    /// Its pipelines.
    pub renderer: &'a VolumeRenderer,
    /// GPU timestamps, where the device has them.
    pub timer: Option<&'a GpuTimer>,
    /// Image side.
    pub size: u32,
    /// Timed frames per row.
    pub frames: u32,
    /// Slice counts of the sweep.
    pub slices: &'a [u32],
}

/// Dense reference sampling: a 32nd of a voxel along each ray.
const DENSE: Sampling = Sampling::Dense { step: 1.0 / 32.0 };

/// The rows of one case.
#[allow(clippy::too_many_arguments)]
pub fn mode_rows(
    b: &ModeBench<'_>,
    case: &str,
    v: &Volume,
    tf: &TransferFunction,
    camera: &Camera,
    vt: &VolumeTexture,
    tables: &mut TfTextures,
) -> Result<Vec<Row>> {
    let rv = RefVolume::from_volume(v);
    let params = ModeParams {
        iso: 0.5 * (tf.domain[0] as f64 + tf.domain[1] as f64),
        ..ModeParams::default()
    };
    let light = Lighting {
        light: None,
        ambient: params.ambient as f64,
        diffuse: params.diffuse as f64,
        specular: params.specular as f64,
        shininess: params.shininess as f64,
    };
    let size = (b.size, b.size);
    let mut rows = Vec::new();
    for mode in [
        RenderMode::Mip,
        RenderMode::Minip,
        RenderMode::Average,
        RenderMode::Iso,
        RenderMode::Shaded,
    ] {
        let want = match mode {
            RenderMode::Mip => render_projection(&rv, tf, camera, size, Projection::Max, DENSE),
            RenderMode::Minip => render_projection(&rv, tf, camera, size, Projection::Min, DENSE),
            RenderMode::Average => {
                render_projection(&rv, tf, camera, size, Projection::Mean, DENSE)
            }
            RenderMode::Iso => render_lit(
                &rv,
                tf,
                camera,
                size,
                &light,
                Lit::Iso {
                    iso: params.iso,
                    colour: tf.colour_at(tf.normalize(params.iso).clamp(0.0, 1.0)),
                    step: 1.0 / 64.0,
                },
            ),
            _ => render_lit(&rv, tf, camera, size, &light, Lit::Shaded(DENSE)),
        };
        for &n in b.slices {
            let s = RenderSettings {
                path: RenderPath::Compute,
                slices: Some(n),
                mode,
                params,
                ..RenderSettings::default()
            };
            let out = Target::new(b.ctx, b.size, b.size, TargetFormat::Rgba32f)?;
            let scene = Scene {
                volume: vt,
                camera,
                settings: &s,
            };
            let (ms, timing) =
                time_frames(b.ctx, b.renderer, scene, tables, &out, b.timer, b.frames)?;
            let m = compare(&read_target(b.ctx, &out)?, &want);
            rows.push(Row {
                case: case.to_string(),
                path: "compute".into(),
                classify: "post".into(),
                target: "rgba32f".into(),
                slices: n,
                termination: 1.0,
                mode: mode.name().into(),
                gpu_ms: ms,
                timing: timing.into(),
                rmse: m.rmse,
                max_lsb: m.max_lsb,
                alpha_max: m.alpha_max_abs,
                nan: m.nan,
            });
        }
    }
    Ok(rows)
}
