//! How the viewer's command line asks the first volume to be shown
//! (`volscope FILE --mode mip --tf ct-angio`): applied once, over the
//! defaults the data chose, when that volume arrives.

use crate::render::RenderMode;
use crate::session::state::ViewState;
use crate::session::tf_model;

/// Overrides for the first volume shown.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StartView {
    /// The 3D view's mode.
    pub mode: Option<RenderMode>,
    /// Iso-value (data units).
    pub iso: Option<f64>,
    /// Transfer-function preset name.
    pub tf: Option<String>,
    /// Transfer-function range (data units).
    pub range: Option<[f32; 2]>,
    /// Clip box, fractions of the box per axis.
    pub clip: Option<[[f64; 3]; 2]>,
    /// The analytic function the scene preview compares with, for a file
    /// with no recipe (one of `scene::named::NAMES`).
    pub analytic: Option<String>,
}

impl StartView {
    /// Apply to the view of a volume shown for the first time.
    pub fn apply(&self, view: &mut ViewState) {
        if let Some(m) = self.mode {
            view.render.mode = m;
        }
        if let Some(i) = self.iso {
            view.render.mode_params.iso = i;
        }
        if let Some(t) = self
            .tf
            .as_deref()
            .and_then(|n| tf_model::preset_over(n, view.tf.range))
        {
            view.tf = t;
        }
        if let Some([lo, hi]) = self.range {
            view.tf.fit_range(lo, hi);
        }
        if self.clip.is_some() {
            view.render.clip = self.clip;
        }
        if let Some(n) = &self.analytic {
            if let Ok(a) = crate::scene::Analytic::named(n) {
                view.scene.analytic = Some(n.clone());
                view.scene.start_on(a.usage());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_replace_only_what_they_name() {
        let mut v = ViewState::default();
        let before = v.clone();
        StartView::default().apply(&mut v);
        assert_eq!(v, before);
        StartView {
            mode: Some(RenderMode::Iso),
            iso: Some(1150.0),
            tf: Some("ct-bone".into()),
            range: Some([0.0, 4095.0]),
            clip: None,
            analytic: Some("tube-light".into()),
        }
        .apply(&mut v);
        assert_eq!(v.render.mode, RenderMode::Iso);
        assert_eq!(v.render.mode_params.iso, 1150.0);
        assert_eq!(v.tf.range, [0.0, 4095.0]);
        assert_eq!(v.tf.colour, tf_model::preset("ct-bone").unwrap().colour);
        assert_eq!(v.scene.analytic.as_deref(), Some("tube-light"));
        assert_eq!(v.scene.usage(), crate::scene::Use::LightVector);
        assert_eq!(v.scene.geometry, "wall");
    }
}
