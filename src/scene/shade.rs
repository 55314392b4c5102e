//! The f64 twin of shaders/scene.wgsl: the same lighting of the same
//! surface point, fed either by the texture (sampled as the GPU samples it,
//! [`super::sample`]) for the golden tests, or by the chapter's function
//! evaluated exactly for the analytic image. Keep the formulas in step with
//! the shader; each is written out once here.

use super::{Analytic, Effect, Use};
use crate::volume::Volume;
use glam::DVec3;

/// What the G-buffer holds for one covered pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// World position.
    pub p: DVec3,
    /// Interpolated normal (not yet normalized).
    pub n: DVec3,
    /// Interpolated tangent.
    pub t: DVec3,
    /// Handedness of the bitangent.
    pub w: f64,
    /// Normal-map coordinates.
    pub uv: [f64; 2],
}

/// Bumps per unit of UV in the procedural normal map.
pub const BUMP_FREQUENCY: f64 = 8.0;

/// The procedural normal map in tangent space: a height field of
/// sin(2π·8u)·sin(2π·8v) bumps, its slopes scaled by `g` (0: flat).
pub fn bump_normal(uv: [f64; 2], g: f64) -> DVec3 {
    let a = std::f64::consts::TAU * BUMP_FREQUENCY * uv[0];
    let b = std::f64::consts::TAU * BUMP_FREQUENCY * uv[1];
    DVec3::new(-g * a.cos() * b.sin(), -g * a.sin() * b.cos(), 1.0).normalize()
}

/// The orthonormal frame (T, B, N) of a surface point.
pub fn frame(s: &Surface) -> (DVec3, DVec3, DVec3) {
    let n = s.n.normalize_or(DVec3::Z);
    let t = (s.t - n * n.dot(s.t)).normalize_or(n.any_orthonormal_vector());
    let b = n.cross(t) * if s.w < 0.0 { -1.0 } else { 1.0 };
    (t, b, n)
}

/// Texture coordinates of volume-space point v: (v + 1)/2, or v itself
/// for an octant bake (mirror-once does the rest).
pub fn texcoord(e: &Effect, v: DVec3) -> [f64; 3] {
    if e.octant {
        v.to_array()
    } else {
        ((v + DVec3::ONE) * 0.5).to_array()
    }
}

/// What a use reads from its source (texture or analytic function).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fetched {
    /// An attenuation.
    Attenuation(f64),
    /// A light vector (volume space) and its attenuation.
    Vector(DVec3, f64),
    /// A surface colour.
    Colour([f64; 3]),
    /// A specular term.
    Specular(f64),
}

/// Where a use reads: a volume-space point (and its texture coordinate),
/// or the specular LUT's (N·H, |H|, k).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Query {
    /// At a point.
    At {
        /// Volume space.
        v: DVec3,
        /// Texture coordinate (before addressing).
        u: [f64; 3],
    },
    /// A LUT entry.
    Lut {
        /// N·H (≥ 0).
        n_dot_h: f64,
        /// |H|.
        h_len: f64,
        /// The exponent.
        k: f64,
    },
}

/// The lit colour of a surface point seen from `eye`, its source read
/// through `fetch`.
pub fn shade(e: &Effect, s: &Surface, eye: DVec3, fetch: impl Fn(Query) -> Fetched) -> [f64; 3] {
    let (t, b, n) = frame(s);
    let nts = if e.bump > 0.0 {
        bump_normal(s.uv, e.bump)
    } else {
        DVec3::Z
    };
    let ns = (t * nts.x + b * nts.y + n * nts.z).normalize();
    let vol_from_world = e
        .placement
        .volume_from_world()
        .unwrap_or(glam::DMat4::IDENTITY);
    let v = vol_from_world.transform_point3(s.p);
    let at = Query::At {
        v,
        u: texcoord(e, v),
    };
    let albedo = DVec3::from(e.albedo);
    let to_light = (e.light_position() - s.p).normalize_or(n);
    let to_eye = (eye - s.p).normalize_or(n);
    let c = match e.usage {
        Use::Attenuation => {
            let att = match fetch(at) {
                Fetched::Attenuation(a) => a,
                _ => 0.0,
            };
            albedo * (e.ambient + e.diffuse * att * ns.dot(to_light).max(0.0))
        }
        Use::LightVector => {
            let (l, att) = match fetch(at) {
                Fetched::Vector(l, a) => (l, a),
                _ => (DVec3::ZERO, 0.0),
            };
            let lw = e.placement.rotation() * l;
            // The chapter's three dot products into tangent space.
            let lts = DVec3::new(t.dot(lw), b.dot(lw), n.dot(lw));
            albedo * (e.ambient + e.diffuse * att * nts.dot(lts).max(0.0))
        }
        Use::Solid => {
            let base = match fetch(at) {
                Fetched::Colour(c) => DVec3::from(c),
                _ => DVec3::ZERO,
            };
            base * (e.ambient + e.diffuse * ns.dot(to_eye).max(0.0))
        }
        Use::Specular => {
            let h = (to_light + to_eye) * 0.5;
            let f = match fetch(Query::Lut {
                n_dot_h: ns.dot(h).max(0.0),
                h_len: h.length(),
                k: e.k,
            }) {
                Fetched::Specular(f) => f,
                _ => 0.0,
            };
            albedo * (e.ambient + e.diffuse * ns.dot(to_light).max(0.0)) + DVec3::splat(f)
        }
        // The fog pass reads the volume; the surface under it is lit by a
        // headlight.
        Use::Fog => albedo * (e.ambient + e.diffuse * ns.dot(to_eye).max(0.0)),
    };
    c.to_array()
}

/// The texture as the shader reads it for `e`'s use.
pub fn from_texture<'a>(e: &'a Effect, vol: &'a Volume) -> impl Fn(Query) -> Fetched + 'a {
    move |q| match q {
        Query::At { u, .. } => {
            let c = super::sample::sample(vol, u, e.address);
            match e.usage {
                Use::Attenuation => Fetched::Attenuation(c[0]),
                Use::LightVector => Fetched::Vector(
                    DVec3::new(2.0 * c[0] - 1.0, 2.0 * c[1] - 1.0, 2.0 * c[2] - 1.0),
                    c[3],
                ),
                Use::Solid if vol.channels >= 3 => Fetched::Colour([c[0], c[1], c[2]]),
                Use::Solid => {
                    let [lo, hi] = e.domain;
                    Fetched::Colour([((c[0] - lo) / (hi - lo)).clamp(0.0, 1.0); 3])
                }
                Use::Specular | Use::Fog => Fetched::Specular(c[0]),
            }
        }
        Query::Lut { n_dot_h, h_len, k } => {
            let r = (k - 1.0) / (e.kmax - 1.0).max(1e-12);
            let c = super::sample::sample(vol, [n_dot_h, h_len, r], e.address);
            Fetched::Specular(c[0])
        }
    }
}

/// The chapter's function itself.
pub fn from_analytic<'a>(e: &'a Effect, a: &'a Analytic) -> impl Fn(Query) -> Fetched + 'a {
    move |q| match (q, a) {
        (Query::At { v, .. }, Analytic::PointLight { curve, radius, k }) => {
            Fetched::Attenuation(crate::bake::point_light(v.length() / radius, *curve, *k))
        }
        (Query::At { v, .. }, Analytic::TubeLight { a, b, radius }) => {
            let (l, att) = crate::bake::tube_light(v.to_array(), *a, *b, *radius);
            Fetched::Vector(DVec3::from(l), att)
        }
        (
            Query::At { u, .. },
            Analytic::Turbulence {
                noise,
                params,
                marble,
            },
        ) => {
            let t = crate::bake::turbulence(noise, u, params);
            if *marble {
                Fetched::Colour(crate::bake::marble_colour_for_texel(t))
            } else {
                let [lo, hi] = e.domain;
                Fetched::Colour([((t - lo) / (hi - lo)).clamp(0.0, 1.0); 3])
            }
        }
        (Query::Lut { n_dot_h, h_len, k }, Analytic::SpecularLut { .. }) => {
            Fetched::Specular(crate::bake::specular(n_dot_h, h_len, k))
        }
        _ => Fetched::Attenuation(0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flat_wall_facing_the_light_gets_full_diffuse() {
        let e = Effect {
            usage: Use::Attenuation,
            ambient: 0.0,
            diffuse: 1.0,
            albedo: [1.0; 3],
            light: Some([0.0, 0.0, 1.0]),
            ..Effect::default()
        };
        let s = Surface {
            p: DVec3::ZERO,
            n: DVec3::Z,
            t: DVec3::X,
            w: 1.0,
            uv: [0.0; 2],
        };
        let c = shade(&e, &s, DVec3::Z * 3.0, |_| Fetched::Attenuation(0.5));
        assert!((c[0] - 0.5).abs() < 1e-12);
        // The bump map tilts the normal; flat UV points (sin = 0) do not.
        assert!((bump_normal([0.0, 0.0], 0.5) - DVec3::Z).length() < 1e-12);
        assert!(bump_normal([1.0 / 64.0, 1.0 / 64.0], 0.5).z < 0.99);
    }
}
