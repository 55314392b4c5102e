//! The geometry both the renderer and its f64 reference stand on: the
//! camera and its pixel rays ([`camera`]) and the volume's box in world
//! space ([`world_half_extent`]).
//!
//! It lives below both so that the reference shares no code with what it
//! checks beyond this contract: `reference/` imports nothing from
//! `render/`. No GPU and no UI here.

pub mod camera;

use crate::volume::Volume;

pub use camera::{Camera, View};

fn sanitize_spacing(s: [f64; 3]) -> [f64; 3] {
    s.map(|x| if x.is_finite() && x > 0.0 { x } else { 1.0 })
}

/// Half extent of the volume's box in world units (reference voxels: the
/// smallest voxel spacing is one unit), centred on the origin.
pub fn world_half_extent(v: &Volume) -> [f64; 3] {
    let s = sanitize_spacing(v.grid.spacing);
    let min = s[0].min(s[1]).min(s[2]);
    let d = v.dims().to_array();
    [0, 1, 2].map(|a| 0.5 * d[a] as f64 * s[a] / min)
}
