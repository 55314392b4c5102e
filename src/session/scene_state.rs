//! What the viewer's Scene preview shows (saved in the session): plain
//! data, so that sessions load and are checked without the GPU side
//! (`scene_preview`).

use crate::scene::{analytic_from_metadata, Placement, Use};
use crate::volume::Volume;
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
    /// The use (None: the one the bake recorded in the file suggests).
    pub usage: Option<Use>,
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
            geometry: "wall".into(),
            placement: Placement::parse("0,0,-0.3,0,0,0,1.5").unwrap_or_default(),
            show: Show::Baked,
            bump: 0.3,
            fog_spacing: 1.0,
        }
    }
}

impl SceneState {
    /// The use for a volume: the chosen one, or the bake's.
    pub fn usage_for(&self, v: &Volume) -> Use {
        self.usage.unwrap_or_else(
            || match analytic_from_metadata(&v.metadata).map(|a| a.usage()) {
                Some(u) if u != Use::LightVector => u,
                _ if v.channels >= 4 => Use::LightVector,
                _ => Use::Solid,
            },
        )
    }
}
