//! What the viewer's Scene preview shows (saved in the session): plain
//! data, so that sessions load and are checked without the GPU side
//! (`scene_preview`).

use crate::scene::{Placement, Use};
use serde::{Deserialize, Serialize};

/// Which image the preview shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Show {
    /// The shader reading the baked volume.
    #[default]
    Baked,
    /// The chapter's function evaluated exactly.
    Analytic,
    /// |baked − analytic|, red at the largest error.
    Difference,
}

/// What the preview shows, saved with the view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SceneState {
    /// The 3D view shows the scene instead of the volume.
    pub enabled: bool,
    /// The use (None: the file's, [`SceneState::file_use`]).
    pub usage: Option<Use>,
    /// The use the file starts with (`scene::defaults::default_use`), set
    /// when it is first shown.
    pub file_use: Use,
    /// The analytic function the user named for a file with no recipe
    /// (`--analytic`, the Scene panel); None: the recipe's.
    pub analytic: Option<String>,
    /// A built-in shape's name, or "mesh" for the last mesh dropped.
    pub geometry: String,
    /// The volume's placement.
    pub placement: Placement,
    /// Which image.
    pub show: Show,
    /// Bump strength of the wall's normal map.
    pub bump: f64,
    /// Fog: slab spacing along the view axis, in voxels.
    pub fog_spacing: f64,
}

impl Default for SceneState {
    fn default() -> Self {
        Self {
            enabled: false,
            usage: None,
            // Solid works for any channel count, as a session from before
            // the file's use was kept finds it.
            file_use: Use::Solid,
            analytic: None,
            geometry: "vase".into(),
            placement: Placement::parse(Use::Solid.stage().placement).unwrap_or_default(),
            show: Show::Baked,
            bump: 0.3,
            fog_spacing: 1.0,
        }
    }
}

impl SceneState {
    /// The use shown: the chosen one, or the file's.
    pub fn usage(&self) -> Use {
        self.usage.unwrap_or(self.file_use)
    }

    /// Show `u` on its stage: its receiver, placement and bump.
    pub fn set_stage(&mut self, u: Use) {
        let stage = u.stage();
        self.geometry = stage.shape.name().into();
        self.placement = Placement::parse(stage.placement).unwrap_or_default();
        self.bump = if stage.bump > 0.0 {
            stage.bump
        } else {
            self.bump
        };
    }

    /// Start a newly shown file on `file_use`, on its stage.
    pub fn start_on(&mut self, file_use: Use) {
        self.file_use = file_use;
        self.usage = None;
        self.set_stage(file_use);
    }
}
