//! What a newly opened volume starts with, from what its file says it is:
//! an angiogram opens in MIP over a vessel window, a CT in Hounsfield units
//! composites through the CT bone table, anything else composites through
//! the transfer function fitted to its range. The iso-value starts at bone
//! for CT, at the surface (0) for a level set, and mid-range otherwise. A
//! fog volume composites through the density table. The scene preview
//! starts on the use the file's recipe or data suggests, on its stage.

use crate::render::RenderMode;
use crate::session::state::ViewState;
use crate::session::tf_model;
use crate::volume::{kind, Volume};

/// The HU window an angiogram's MIP opens with: contrast-filled vessels
/// (150 to 500 HU) bright, soft tissue dark.
pub const ANGIO_WINDOW_HU: [f32; 2] = [-100.0, 700.0];

/// Cancellous bone's lower edge, the iso-value a CT opens with.
pub const BONE_ISO_HU: f64 = 300.0;

/// Set the mode, transfer function and iso-value for a volume shown for the
/// first time (`range`: its channel's value range).
pub fn apply(view: &mut ViewState, v: &Volume, name: &str, range: (f32, f32)) {
    view.scene.analytic = None;
    view.scene
        .start_on(crate::scene::defaults::default_use(v, name, None));
    let ct = kind::is_ct_hu(v);
    view.render.mode = RenderMode::default_for(v, Some(name));
    view.render.mode_params.iso = if ct {
        BONE_ISO_HU
    } else if kind::is_level_set(v) {
        0.0
    } else {
        0.5 * (range.0 as f64 + range.1 as f64)
    };
    if view.render.mode == RenderMode::Mip {
        view.tf = tf_model::TransferFunction::grey();
        if ct {
            view.tf.range = ANGIO_WINDOW_HU;
        } else {
            view.tf.fit_range(range.0, range.1);
        }
    } else if ct {
        if let Some(t) = tf_model::preset_over("ct-bone", view.tf.range) {
            view.tf = t;
        }
    } else if kind::is_fog(v) {
        if let Some(t) = tf_model::preset_over("density", [range.0.min(0.0), range.1]) {
            view.tf = t;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Dims, Samples};

    fn vol(meta: &[(&str, &str)]) -> Volume {
        let mut v = Volume::new(Dims::new(2, 2, 2), 1, Samples::F32(vec![0.0; 8].into())).unwrap();
        v.metadata = meta
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect();
        v
    }

    #[test]
    fn angiograms_open_in_mip_ct_in_bone_textures_composite() {
        let mut view = ViewState::default();
        apply(
            &mut view,
            &vol(&[("modality", "CT")]),
            "CT_AVM.nii.gz",
            (-1024.0, 3071.0),
        );
        assert_eq!(view.render.mode, RenderMode::Mip);
        assert_eq!(view.tf.range, ANGIO_WINDOW_HU);
        let mut view = ViewState::default();
        apply(
            &mut view,
            &vol(&[("modality", "CT")]),
            "head.dcm",
            (-1024.0, 3071.0),
        );
        assert_eq!(view.render.mode, RenderMode::Composite);
        assert_eq!(view.render.mode_params.iso, BONE_ISO_HU);
        assert_eq!(view.tf.range, crate::tf::medical::HU_DOMAIN);
        let mut view = ViewState::default();
        let before = view.tf.clone();
        apply(&mut view, &vol(&[]), "noise.dds", (0.0, 1.0));
        assert_eq!(view.render.mode, RenderMode::Composite);
        assert_eq!(view.tf, before);
        assert_eq!(view.render.mode_params.iso, 0.5);
    }
}
