//! `volscope bench`'s rows for the non-composite modes: MIP, MinIP,
//! average, iso-surface and shaded composite, each on the compute path
//! over the slice counts of the sweep, timed as the composite rows are and
//! measured against the f64 reference of the same mode, densely sampled
//! ([`crate::reference::modes`]), so each row is the sampling error of
//! that slice count.

use super::bench::{time_frames, Row};
use crate::reference::compare;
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

/// [`compare`] over the pixels both images cover or both leave clear: a
/// ray that grazes the box's edge (or an iso-surface's silhouette) can hold
/// no sample on the planes while the dense reference finds one. Those
/// pixels are a sampling matter of their own, counted in `nan`'s place
/// would mislead, so they are left out of projections and iso rows.
fn compare_covered(got: &[[f32; 4]], want: &[[f32; 4]]) -> crate::reference::Metrics {
    let (g, w): (Vec<[f32; 4]>, Vec<[f32; 4]>) = got
        .iter()
        .zip(want)
        .filter(|(g, w)| (g[3] > 0.5) == (w[3] > 0.5))
        .map(|(g, w)| (*g, *w))
        .unzip();
    compare(&g, &w)
}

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
    let size = (b.size, b.size);
    // Projections show the value through the colour map: a ramp over the
    // case's domain, since a case's own table may have one colour (spike).
    let grey = crate::tf::preset("grey")?.with_domain(tf.domain[0], tf.domain[1]);
    let mut grey_tables = TfTextures::new(b.ctx, &grey)?;
    let mut rows = Vec::new();
    for mode in [
        RenderMode::Mip,
        RenderMode::Minip,
        RenderMode::Average,
        RenderMode::Iso,
        RenderMode::Shaded,
    ] {
        let projection = matches!(
            mode,
            RenderMode::Mip | RenderMode::Minip | RenderMode::Average
        );
        // The dense reference of the mode, as `render --reference` draws it.
        let want = super::render_reference::image_of(
            &rv,
            if projection { &grey } else { tf },
            camera,
            &RenderSettings {
                mode,
                params,
                ..RenderSettings::default()
            },
            size,
        )?;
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
            let t = if projection {
                &mut grey_tables
            } else {
                &mut *tables
            };
            let (ms, timing) = time_frames(b.ctx, b.renderer, scene, t, &out, b.timer, b.frames)?;
            let got = read_target(b.ctx, &out)?;
            let m = if mode == RenderMode::Shaded {
                compare(&got, &want)
            } else {
                compare_covered(&got, &want)
            };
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
