//! The scene preview: a baked volume applied to simple geometry the way
//! the chapter's pixel shaders apply it, beside the analytic version of the
//! same effect, so the error that baking introduced is seen and measured on
//! the lit surface.
//!
//! CPU only (no GPU, no UI): the geometry ([`geometry`]), the placement of
//! the volume's texture space in the scene ([`Placement`]), the uses and
//! their parameters ([`Use`], [`Effect`]), and the f64 twin of every use
//! ([`shade`]), which evaluates the same maths as shaders/scene.wgsl from
//! the texture (for the golden tests) and from the chapter's functions
//! exactly (the analytic image). The GPU pass is `render::scene_pass`.

#[cfg(feature = "app")]
pub mod compare;
pub mod defaults;
#[cfg(feature = "app")]
pub mod fog;
pub use crate::mesh::geometry;
pub mod named;
#[cfg(feature = "app")]
pub mod sample;
#[cfg(feature = "app")]
pub mod shade;

use glam::{DMat3, DMat4, DQuat, DVec3, EulerRot};
use serde::{Deserialize, Serialize};

/// How a pixel shader uses the volume.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Use {
    /// Diffuse × the volume's attenuation at the surface point ("ball of
    /// light"), plus ambient.
    Attenuation,
    /// RGB a bx2 light vector, A its attenuation (tube light), lit against
    /// the normal map in tangent space.
    LightVector,
    /// Colour from the volume at the surface point: a scalar through a grey
    /// ramp over the value domain, or RGBA as stored (marble).
    Solid,
    /// (N·H/|H|)^k looked up by (N·H, |H|, k) from a LUT volume.
    Specular,
    /// The volume as fog: view-aligned slabs over the lit scene, clipped
    /// by its depth ([`fog`]).
    Fog,
}

impl Use {
    /// Every use.
    pub const ALL: [Use; 5] = [
        Self::Attenuation,
        Self::LightVector,
        Self::Solid,
        Self::Specular,
        Self::Fog,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Attenuation => "attenuation",
            Self::LightVector => "light-vector",
            Self::Solid => "solid",
            Self::Specular => "specular",
            Self::Fog => "fog",
        }
    }

    /// Parse a command-line name.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|u| u.name().eq_ignore_ascii_case(s))
    }
}

/// Where the volume's [−1, 1]³ texture space sits in the scene: scale,
/// then rotation (degrees about x, y, z, applied in that order), then
/// translation. The chapter's texture-coordinate generation is the inverse:
/// a world point to volume space, then to (s, t, r).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Placement {
    /// Translation (world).
    pub translate: [f64; 3],
    /// Rotation in degrees about x, then y, then z.
    pub rotate_deg: [f64; 3],
    /// Scale per axis.
    pub scale: [f64; 3],
}

impl Default for Placement {
    fn default() -> Self {
        Self {
            translate: [0.0; 3],
            rotate_deg: [0.0; 3],
            scale: [1.0; 3],
        }
    }
}

impl Placement {
    /// The rotation alone (vectors stored in the volume turn with it).
    pub fn rotation(&self) -> DMat3 {
        let [x, y, z] = self.rotate_deg.map(f64::to_radians);
        DMat3::from_quat(DQuat::from_euler(EulerRot::ZYX, z, y, x))
    }

    /// World from volume space.
    pub fn world_from_volume(&self) -> DMat4 {
        DMat4::from_translation(DVec3::from(self.translate))
            * DMat4::from_mat3(self.rotation())
            * DMat4::from_scale(DVec3::from(self.scale))
    }

    /// Volume space from world (None when a scale is zero).
    pub fn volume_from_world(&self) -> Option<DMat4> {
        let m = self.world_from_volume();
        (m.determinant().abs() > 1e-300).then(|| m.inverse())
    }

    /// Parse `TX,TY,TZ,RX,RY,RZ,S` or `TX,TY,TZ,RX,RY,RZ,SX,SY,SZ`.
    pub fn parse(s: &str) -> Option<Self> {
        let v: Vec<f64> = s
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .ok()?;
        if v.iter().any(|x| !x.is_finite()) {
            return None;
        }
        let scale = match v.len() {
            7 => [v[6]; 3],
            9 => [v[6], v[7], v[8]],
            _ => return None,
        };
        (scale.iter().all(|s| *s != 0.0)).then_some(Self {
            translate: [v[0], v[1], v[2]],
            rotate_deg: [v[3], v[4], v[5]],
            scale,
        })
    }
}

/// The analytic function a use is compared with.
#[derive(Debug, Clone, PartialEq)]
pub enum Analytic {
    /// The point light's falloff about the volume's centre.
    PointLight {
        /// Falloff curve.
        curve: crate::bake::Curve,
        /// Radius in volume space.
        radius: f64,
        /// Inverse-square constant.
        k: f64,
    },
    /// The tube light: unit vector to the nearest point of segment ab and
    /// 1 − (d/R)² falloff, in volume space.
    TubeLight {
        /// One end.
        a: [f64; 3],
        /// The other end.
        b: [f64; 3],
        /// Radius.
        radius: f64,
    },
    /// Noise or turbulence at the texture coordinate (unwrapped: tiling is
    /// the texture's business, the intended function is continuous).
    Turbulence {
        /// The permutation (boxed: 256 bytes beside a few numbers).
        noise: Box<crate::bake::Noise>,
        /// Octaves, frequency, abs, periodic.
        params: crate::bake::TurbulenceParams,
        /// Through the marble colour table.
        marble: bool,
    },
    /// (N·H/|H|)^k exactly.
    SpecularLut {
        /// Largest exponent on the r axis.
        kmax: f64,
        /// The t axis holds H·H (the chapter's shader fetch) instead of |H|.
        hh: bool,
    },
}

impl Analytic {
    /// The use the function is baked for.
    pub fn usage(&self) -> Use {
        match self {
            Self::PointLight { .. } => Use::Attenuation,
            Self::TubeLight { .. } => Use::LightVector,
            Self::Turbulence { .. } => Use::Solid,
            Self::SpecularLut { .. } => Use::Specular,
        }
    }

    /// The LUT's largest exponent (the default 64 for other functions).
    pub fn kmax(&self) -> f64 {
        match self {
            Self::SpecularLut { kmax, .. } => *kmax,
            _ => 64.0,
        }
    }
}

/// True when a bake's metadata says it holds one octant ([0, 1]³ of volume
/// space, to be mirrored once).
pub fn octant_bake(meta: &[(String, String)]) -> bool {
    meta.iter()
        .any(|(k, v)| k == "domain" && v.starts_with("[0,1]^3"))
}

/// Everything about the effect but the geometry and camera.
#[cfg(feature = "app")]
#[derive(Debug, Clone, PartialEq)]
pub struct Effect {
    /// The use.
    pub usage: Use,
    /// The volume's placement.
    pub placement: Placement,
    /// Address mode per axis.
    pub address: [crate::view::address::Address; 3],
    /// The volume's (s, t, r) covers [0, 1]³ of volume space (an octant
    /// bake, mirrored once) instead of [−1, 1]³.
    pub octant: bool,
    /// Surface colour.
    pub albedo: [f64; 3],
    /// Ambient term.
    pub ambient: f64,
    /// Diffuse weight.
    pub diffuse: f64,
    /// Bump strength of the procedural normal map (0: flat).
    pub bump: f64,
    /// Specular use: the exponent k looked up.
    pub k: f64,
    /// Specular use: the LUT's largest exponent.
    pub kmax: f64,
    /// Solid use (scalar): the value domain of the grey ramp.
    pub domain: [f64; 2],
    /// The light's position (attenuation and specular uses); the volume's
    /// centre by default.
    pub light: Option<[f64; 3]>,
    /// Fog use: classification and slab spacing.
    pub fog: fog::FogParams,
}

#[cfg(feature = "app")]
impl Default for Effect {
    fn default() -> Self {
        Self {
            usage: Use::LightVector,
            placement: Placement::default(),
            address: [crate::view::address::Address::Clamp; 3],
            octant: false,
            albedo: [0.8, 0.8, 0.8],
            ambient: 0.1,
            diffuse: 0.9,
            bump: 0.0,
            k: 16.0,
            kmax: 64.0,
            domain: [0.0, 1.0],
            light: None,
            fog: fog::FogParams::default(),
        }
    }
}

#[cfg(feature = "app")]
impl Effect {
    /// The light's world position.
    pub fn light_position(&self) -> DVec3 {
        self.light
            .map_or(DVec3::from(self.placement.translate), DVec3::from)
    }
}

/// The analytic function a baked volume's metadata names, or None.
pub fn analytic_from_metadata(meta: &[(String, String)]) -> Option<Analytic> {
    let get = |k: &str| meta.iter().find(|(a, _)| a == k).map(|(_, v)| v.as_str());
    let num = |k: &str| get(k).and_then(|v| v.parse::<f64>().ok());
    match get("kind")? {
        "point-light" => {
            let curve = get("curve")
                .and_then(|c| c.split(':').next())
                .and_then(crate::bake::Curve::parse)
                .unwrap_or_default();
            let k = get("curve")
                .and_then(|c| c.split("/ (1 + ").nth(1))
                .and_then(|r| r.split(' ').next())
                .and_then(|x| x.parse().ok())
                .unwrap_or(25.0);
            Some(Analytic::PointLight {
                curve,
                radius: num("radius").unwrap_or(1.0),
                k,
            })
        }
        "tube-light" => {
            let seg = get("segment")?;
            let nums: Vec<f64> = seg
                .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e'))
                .filter(|s| !s.is_empty() && *s != "-")
                .filter_map(|s| s.parse().ok())
                .collect();
            let [a0, a1, a2, b0, b1, b2] = nums[..] else {
                return None;
            };
            Some(Analytic::TubeLight {
                a: [a0, a1, a2],
                b: [b0, b1, b2],
                radius: num("radius").unwrap_or(0.5),
            })
        }
        kind @ ("noise" | "turbulence" | "marble") => {
            let noise = match get("permutation") {
                Some(p) if p.starts_with("seed ") => p[5..].parse::<u64>().map_or_else(
                    |_| crate::bake::Noise::reference(),
                    crate::bake::Noise::seeded,
                ),
                _ => crate::bake::Noise::reference(),
            };
            let params = crate::bake::TurbulenceParams {
                frequency: num("frequency").map_or(4, |f| f as u32),
                octaves: if kind == "noise" {
                    1
                } else {
                    num("octaves").map_or(5, |o| o as u32)
                },
                abs: get("abs") == Some("true"),
                periodic: get("periodic") != Some("false"),
            };
            Some(Analytic::Turbulence {
                noise: Box::new(noise),
                params,
                marble: kind == "marble",
            })
        }
        "specular-lut" => {
            let d = get("domain")?;
            let kmax = d
                .rsplit(',')
                .next()
                .and_then(|x| x.trim_end_matches(']').trim().parse().ok())
                .unwrap_or(64.0);
            Some(Analytic::SpecularLut {
                kmax,
                hh: d.contains("t = H.H"),
            })
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bake::{bake, BakeOptions, Kind};

    #[test]
    fn placement_round_trips_world_and_volume_space() {
        let p = Placement::parse("0.5,-1,2,10,20,30,2").unwrap();
        let m = p.world_from_volume();
        let inv = p.volume_from_world().unwrap();
        let v = DVec3::new(0.3, -0.2, 0.9);
        let back = inv.transform_point3(m.transform_point3(v));
        assert!((back - v).length() < 1e-12);
        assert!(Placement::parse("0,0,0,0,0,0,0").is_none());
        assert!(Placement::parse("1,2,3").is_none());
    }

    #[test]
    fn baked_metadata_names_its_analytic_function() {
        let opts = BakeOptions {
            size: Some(8),
            ..BakeOptions::default()
        };
        let t = bake(Kind::TubeLight, &opts, None).unwrap();
        match analytic_from_metadata(&t.metadata) {
            Some(Analytic::TubeLight { a, b, radius }) => {
                assert_eq!(a, opts.a);
                assert_eq!(b, opts.b);
                assert!(radius > 0.0);
            }
            other => panic!("tube light: {other:?}"),
        }
        let p = bake(Kind::PointLight, &opts, None).unwrap();
        assert!(matches!(
            analytic_from_metadata(&p.metadata),
            Some(Analytic::PointLight { .. })
        ));
        let s = bake(Kind::SpecularLut, &opts, None).unwrap();
        assert_eq!(
            analytic_from_metadata(&s.metadata),
            Some(Analytic::SpecularLut {
                kmax: opts.kmax,
                hh: false
            })
        );
        let m = bake(Kind::Marble, &opts, None).unwrap();
        assert!(matches!(
            analytic_from_metadata(&m.metadata),
            Some(Analytic::Turbulence { marble: true, .. })
        ));
    }
}
