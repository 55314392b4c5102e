//! The geometry both the renderer and its f64 reference stand on: the
//! camera and its pixel rays ([`camera`]) and the volume's box in world
//! space ([`world_half_extent`]).
//!
//! It lives below both so that the reference shares no code with what it
//! checks beyond this contract: `reference/` imports nothing from
//! `render/`. No GPU and no UI here.

pub mod address;
pub mod camera;

use crate::volume::Volume;

pub use camera::{Camera, View, IDENTITY_AXES};

fn sanitize_spacing(s: [f64; 3]) -> [f64; 3] {
    s.map(|x| if x.is_finite() && x > 0.0 { x } else { 1.0 })
}

/// Half extent of the volume's box in world units (reference voxels: the
/// smallest voxel spacing is one unit), centred on the origin.
pub fn world_half_extent(v: &Volume) -> [f64; 3] {
    grid_half_extent(&v.grid)
}

/// [`world_half_extent`] of a volume placed by `g` (one streamed from a
/// store, whose level 0 is never loaded whole).
pub fn grid_half_extent(g: &crate::volume::Grid) -> [f64; 3] {
    let s = sanitize_spacing(g.spacing);
    let min = s[0].min(s[1]).min(s[2]);
    let d = g.dims.to_array();
    [0, 1, 2].map(|a| 0.5 * d[a] as f64 * s[a] / min)
}

/// The world directions of the volume's box axes, as the renderers show
/// the box: the nearest rotation (or reflection) of the affine's unit
/// columns, shear dropped, then turned so that an anatomical volume is seen
/// as a person stands before the patient (superior up, anterior toward the
/// default camera, the patient's left on the right). Textures (frame
/// `none`) keep the box axes as they are.
pub fn box_axes(v: &Volume) -> [[f64; 3]; 3] {
    let g = &v.grid;
    let Some(s) = g.frame.ras_signs() else {
        return IDENTITY_AXES;
    };
    let r = crate::volume::nearest_rotation(g.directions);
    // RAS (x R, y A, z S) to display (x L, y S, z A).
    r.map(|c| {
        let ras = [c[0] * s[0], c[1] * s[1], c[2] * s[2]];
        [-ras[0], ras[2], ras[1]]
    })
}

/// A world direction in the frame of a box whose axes are `axes` in the
/// world (`axes[a]` the unit world direction of box axis a, orthonormal):
/// the frame the renderer and the reference shade in.
pub fn to_box_frame(axes: [[f64; 3]; 3], d: [f64; 3]) -> [f64; 3] {
    axes.map(|a| a[0] * d[0] + a[1] * d[1] + a[2] * d[2])
}
