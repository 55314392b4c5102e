//! Use 5, volumetric fog through the scene: the volume's view-aligned slabs
//! composited over the lit scene and clipped by its depth, as the chapter's
//! atmospherics section draws fog slices into a scene with the depth test
//! on. The slabs stop at the first surface a pixel sees, so fog in front of
//! an object is thinner than fog beside it.
//!
//! The maths, in f64, for both twins of the GPU pass
//! (shaders/fog.wgsl): each pixel's ray goes into the volume's box frame
//! (voxel units, the frame the transfer function's extinction is per), is
//! cut to the box, the near plane and the surface, and is sampled where it
//! crosses the planes k·Δ along the view axis, each sample one slab of
//! opacity 1 − e^(−τ·ℓ), ℓ = Δ/cos θ (less for the two end slabs, which
//! count only their part of the segment). [`slabs`] is that sum exactly as the shader
//! does it (the golden twin); [`exact`] is the reference integrator over
//! the same segment, no slabs (the analytic image).

use super::Effect;
use crate::reference::{integrate_ray, RefOptions, RefVolume};
use crate::tf::{lookup_1d, ColourPoint, OpacityPoint, TransferFunction};
use crate::view::View;
use glam::{DMat4, DVec3};

/// The fog's classification and slab spacing.
#[derive(Debug, Clone, PartialEq)]
pub struct FogParams {
    /// Value to emission and extinction per voxel.
    pub tf: TransferFunction,
    /// Slab spacing along the view axis, in voxels.
    pub spacing: f64,
}

impl Default for FogParams {
    fn default() -> Self {
        Self {
            tf: default_tf(),
            spacing: 1.0,
        }
    }
}

/// The colour of objects in the fog: terracotta, so that the pale fog in
/// front of them shows.
pub const FOG_ALBEDO: [f64; 3] = [0.75, 0.38, 0.25];

/// The default fog over a volume's channel-0 range (shader units).
pub fn default_params(v: &crate::volume::Volume) -> FogParams {
    let st = v.stats();
    let domain = st
        .first()
        .filter(|s| s.min.is_finite() && s.max.is_finite() && s.max > s.min)
        .map_or([0.0, 1.0], |s| [s.min as f32, s.max as f32]);
    FogParams {
        tf: default_tf().with_domain(domain[0], domain[1]),
        spacing: 1.0,
    }
}

/// A pale blue-grey fog: clear below 0.4 of the domain, thickening to
/// τ = 0.03 per voxel at the top, so about half the light is left after
/// 23 voxels of the densest fog and a box of noise reads as wisps with the
/// scene showing through.
pub fn default_tf() -> TransferFunction {
    TransferFunction {
        name: "fog".into(),
        domain: [0.0, 1.0],
        colour: vec![
            ColourPoint {
                x: 0.0,
                rgb: [0.6, 0.66, 0.75],
            },
            ColourPoint {
                x: 1.0,
                rgb: [0.85, 0.88, 0.95],
            },
        ],
        opacity: vec![
            OpacityPoint { x: 0.0, tau: 0.0 },
            OpacityPoint { x: 0.4, tau: 0.0 },
            OpacityPoint { x: 1.0, tau: 0.03 },
        ],
    }
}

/// The volume's box in the scene and the view-aligned planes in it.
#[derive(Debug, Clone)]
pub struct FogFrame {
    /// Box frame (voxel units, centred) from world.
    pub box_from_world: DMat4,
    /// Box half extent in voxels.
    pub half: [f64; 3],
    /// Unit normal of the view-aligned planes, in the box frame.
    pub plane: DVec3,
    /// The eye in the box frame (planes are at depth k·Δ from it).
    pub eye: DVec3,
}

/// One pixel's ray in the box frame: origin, unit direction, and the
/// parameter interval the fog covers.
#[derive(Debug, Clone, Copy)]
pub struct FogRay {
    /// Origin.
    pub origin: DVec3,
    /// Unit direction.
    pub dir: DVec3,
    /// Entry.
    pub t0: f64,
    /// Exit: the box's far side or the surface, whichever is nearer.
    pub t1: f64,
}

impl FogFrame {
    /// The frame for `e`'s placement of a box of half extent `half`
    /// (voxels) seen through `view`; None when the placement cannot be
    /// inverted.
    pub fn new(e: &Effect, half: [f64; 3], view: &View) -> Option<Self> {
        let vol_from_world = e.placement.volume_from_world()?;
        let box_from_world = DMat4::from_scale(DVec3::from(half)) * vol_from_world;
        let world_from_box = box_from_world.inverse();
        // Depth along the view axis is linear in the box frame too: its
        // gradient there is the world forward through the transpose.
        let plane = world_from_box
            .transpose()
            .transform_vector3(view.forward)
            .normalize_or_zero();
        Some(Self {
            box_from_world,
            half,
            plane,
            eye: box_from_world.transform_point3(view.eye),
        })
    }

    /// The ray of pixel (x, y), cut to the box, the near plane and the
    /// surface at world point `surface` (if any).
    pub fn ray(&self, view: &View, x: u32, y: u32, surface: Option<DVec3>) -> Option<FogRay> {
        let (o, d) = view.pixel_ray(x, y);
        let start = if view.ortho {
            0.0
        } else {
            view.near / d.dot(view.forward).max(1e-4)
        };
        let end = surface.map_or(f64::INFINITY, |p| (p - o).dot(d));
        let ob = self.box_from_world.transform_point3(o);
        let db = self.box_from_world.transform_vector3(d);
        let s = db.length();
        if s < 1e-300 {
            return None;
        }
        let dir = db / s;
        let h = DVec3::from(self.half);
        let inv = dir.map(|c| 1.0 / if c.abs() < 1e-20 { 1e-20 } else { c });
        let a = (-h - ob) * inv;
        let b = (h - ob) * inv;
        let t0 = a.min(b).max_element().max(start * s);
        let t1 = a.max(b).min_element().min(end * s);
        (t1 > t0).then_some(FogRay {
            origin: ob,
            dir,
            t0,
            t1,
        })
    }
}

/// Premultiplied fog (RGB, α) along `r` by the slabs, as the shader sums
/// them: value by trilinear interpolation, classification through the
/// baked table (`table` over the transfer function's domain).
pub fn slabs(
    f: &FogFrame,
    vol: &RefVolume,
    table: &[[f32; 4]],
    tf: &TransferFunction,
    spacing: f64,
    r: &FogRay,
) -> [f64; 4] {
    let c = r.dir.dot(f.plane);
    if c < 1e-6 || spacing <= 0.0 {
        return [0.0; 4];
    }
    let z_origin = (r.origin - f.eye).dot(f.plane);
    let (z0, z1) = (z_origin + r.t0 * c, z_origin + r.t1 * c);
    // Plane k stands for the slab [k − ½, k + ½]·Δ; the end slabs count
    // only the part inside [z0, z1], so the sum is continuous in where the
    // ray enters, leaves or meets the surface.
    let k0 = (z0 / spacing - 0.5).ceil();
    let k1 = (z1 / spacing + 0.5)
        .floor()
        .min(k0 + MAX_SLABS as f64 - 1.0);
    let mut acc = [0.0f64; 4];
    let mut k = k0;
    while k <= k1 {
        let lo = ((k - 0.5) * spacing).max(z0);
        let hi = ((k + 0.5) * spacing).min(z1);
        let len = (hi - lo).max(0.0) / c;
        let t = (k * spacing - z_origin) / c;
        k += 1.0;
        let v = vol.sample(r.origin + t * r.dir);
        let e = lookup_1d(table, tf.normalize(v));
        let a = -(-e[3] * len).exp_m1();
        let w = (1.0 - acc[3]) * a;
        for i in 0..3 {
            acc[i] += w * e[i];
        }
        acc[3] += w;
    }
    acc
}

/// Most slabs one ray takes (the shader's loop bound).
pub const MAX_SLABS: u32 = 16384;

/// Premultiplied fog along `r` by the reference integrator: the exact
/// emission-absorption integral over the same segment.
pub fn exact(vol: &RefVolume, tf: &TransferFunction, r: &FogRay, opts: &RefOptions) -> [f64; 4] {
    integrate_ray(vol, tf, r.origin, r.dir, r.t0, r.t1, opts)
}

/// Fog over a surface colour (transparent black where nothing was drawn).
pub fn over(fog: [f64; 4], surface: [f64; 4]) -> [f64; 4] {
    let t = 1.0 - fog[3];
    [0, 1, 2, 3].map(|i| fog[i] + t * surface[i])
}

/// Which twin to evaluate.
#[derive(Debug, Clone, Copy)]
pub enum Twin<'a> {
    /// The shader's slab sum in f64, through this baked table.
    Slabs(&'a [[f32; 4]]),
    /// The reference integral.
    Exact(RefOptions),
}

/// Every pixel: fog by `twin` along its ray, clipped by the surface point
/// in `position` (w ≠ 0 where drawn), over `surface` colour.
pub fn render(
    f: &FogFrame,
    view: &View,
    vol: &RefVolume,
    fog: &FogParams,
    position: &[[f32; 4]],
    surface: &[[f64; 4]],
    twin: Twin<'_>,
) -> Vec<[f64; 4]> {
    use rayon::prelude::*;
    let w = view.width.max(1);
    (0..position.len())
        .into_par_iter()
        .map(|i| {
            let (x, y) = (i as u32 % w, i as u32 / w);
            let p = position[i];
            let hit = (p[3] != 0.0).then(|| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64));
            let fogged = f.ray(view, x, y, hit).map_or([0.0; 4], |r| match twin {
                Twin::Slabs(table) => slabs(f, vol, table, &fog.tf, fog.spacing, &r),
                Twin::Exact(o) => exact(vol, &fog.tf, &r, &o),
            });
            over(fogged, surface[i])
        })
        .collect()
}

/// The reference's view of a volume for the fog: channel 0 in the shader's
/// units, on the renderer's box, with the box axes left as stored (the
/// placement turns it instead).
pub fn ref_volume(v: &crate::volume::Volume) -> RefVolume {
    let mut r = RefVolume::from_volume(v);
    r.box_axes = crate::view::IDENTITY_AXES;
    r
}

/// Pixels the fog's box or a surface covers: where its error is counted.
pub fn mask(f: &FogFrame, view: &View, position: &[[f32; 4]]) -> Vec<bool> {
    let w = view.width.max(1);
    position
        .iter()
        .enumerate()
        .map(|(i, p)| p[3] != 0.0 || f.ray(view, i as u32 % w, i as u32 / w, None).is_some())
        .collect()
}
