//! `volscope render --reference`: the f64 ground truth of the same scene
//! instead of a GPU frame, written the same way (PNG or EXR). The
//! composite goes through the adaptive emission-absorption integral, the
//! other modes through their dense references (src/reference/modes.rs).
//! Peers and users compare any renderer's image with it.

use crate::reference::modes::{render_lit, render_projection, Lighting, Lit, Projection, Sampling};
use crate::reference::{self, RefOptions, RefVolume};
use crate::render::{Camera, ChannelMode, Light, RenderMode, RenderSettings};
use crate::tf::TransferFunction;
use crate::volume::Volume;
use anyhow::{bail, Result};
use glam::DVec3;

/// Dense sampling of the projection and shaded references: a 32nd of a
/// voxel, where the renderers' sampling error is far below an 8-bit step.
const DENSE: Sampling = Sampling::Dense { step: 1.0 / 32.0 };

/// The reference image (premultiplied linear RGBA, row 0 at the top).
pub fn image(
    v: &Volume,
    tf: &TransferFunction,
    camera: &Camera,
    s: &RenderSettings,
    size: (u32, u32),
) -> Result<Vec<[f32; 4]>> {
    image_of(&RefVolume::from_volume(v), tf, camera, s, size)
}

/// [`image`] of a volume already in the reference's form (the bench draws
/// several modes of one).
pub fn image_of(
    rv: &RefVolume,
    tf: &TransferFunction,
    camera: &Camera,
    s: &RenderSettings,
    (w, h): (u32, u32),
) -> Result<Vec<[f32; 4]>> {
    if s.channel != ChannelMode::R {
        bail!("--reference models channel r through the transfer function only");
    }
    if s.clip.is_some() || s.tile != 0 {
        bail!("--reference draws the whole box once: drop --clip and --tile");
    }
    let p = &s.params;
    // A fixed light is given in the world; the reference works in the box's
    // frame, as the shaders do.
    let light = match p.light {
        Light::Headlight => None,
        Light::Fixed(d) => Some(DVec3::from(crate::view::to_box_frame(rv.box_axes, d))),
    };
    let lighting = Lighting {
        light,
        ambient: p.ambient as f64,
        diffuse: p.diffuse as f64,
        specular: p.specular as f64,
        shininess: p.shininess as f64,
    };
    if s.mode == RenderMode::Shaded && p.gradient_opacity.is_some() {
        bail!("--reference does not model --gradient-opacity");
    }
    let proj = |pr| render_projection(rv, tf, camera, (w, h), pr, DENSE);
    let img = match s.mode {
        RenderMode::Composite => reference::render(rv, tf, camera, w, h, &RefOptions::default()),
        RenderMode::Mip if p.depth_cue > 0.0 => proj(Projection::CuedMax(p.depth_cue)),
        RenderMode::Mip => proj(Projection::Max),
        RenderMode::Minip => proj(Projection::Min),
        RenderMode::Average => proj(Projection::Mean),
        RenderMode::Iso => {
            let colour = match p.surface {
                Some(c) => c.map(f64::from),
                None => tf.colour_at(tf.normalize(p.iso).clamp(0.0, 1.0)),
            };
            render_lit(
                rv,
                tf,
                camera,
                (w, h),
                &lighting,
                Lit::Iso {
                    iso: p.iso,
                    colour,
                    step: 1.0 / 64.0,
                },
            )
        }
        RenderMode::Shaded => render_lit(rv, tf, camera, (w, h), &lighting, Lit::Shaded(DENSE)),
    };
    Ok(img.iter().map(|p| p.map(|c| c as f32)).collect())
}
