//! What a ray computes: the emission-absorption composite, a projection of
//! the values along it (maximum, minimum, mean, depth-cued maximum), the
//! first crossing of an iso-value, or the composite lit per sample.
//!
//! The projections and the iso-surface only run on the compute path: a
//! pixel needs the whole ray (a running maximum, a first hit), which a
//! blended slice stack cannot hold without extra targets.

use serde::{Deserialize, Serialize};

/// The ray's blend mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum RenderMode {
    /// Emission and absorption through the transfer function.
    #[default]
    Composite,
    /// Maximum intensity projection (optionally depth-cued).
    Mip,
    /// Minimum intensity projection.
    Minip,
    /// Mean value along the ray inside the box.
    Average,
    /// First crossing of the iso-value, shaded.
    Iso,
    /// Composite with Blinn-Phong lighting per sample.
    Shaded,
}

impl RenderMode {
    /// Every mode, in menu order.
    pub const ALL: [RenderMode; 6] = [
        Self::Composite,
        Self::Mip,
        Self::Minip,
        Self::Average,
        Self::Iso,
        Self::Shaded,
    ];

    /// The code the shaders switch on (keep in sync with
    /// shaders/volume_modes.wgsl).
    pub fn code(self) -> u32 {
        match self {
            Self::Composite => 0,
            Self::Mip => 1,
            Self::Minip => 2,
            Self::Average => 3,
            Self::Iso => 4,
            Self::Shaded => 5,
        }
    }

    /// The name the CLI and the session use.
    pub fn name(self) -> &'static str {
        match self {
            Self::Composite => "composite",
            Self::Mip => "mip",
            Self::Minip => "minip",
            Self::Average => "average",
            Self::Iso => "iso",
            Self::Shaded => "shaded",
        }
    }

    /// Parse a CLI name.
    pub fn parse(s: &str) -> Option<Self> {
        let s = s.to_ascii_lowercase();
        Self::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .or(match s.as_str() {
                "max" => Some(Self::Mip),
                "min" => Some(Self::Minip),
                "mean" | "avg" => Some(Self::Average),
                "isosurface" => Some(Self::Iso),
                _ => None,
            })
    }

    /// The mode a volume opens in: `mip` for an angiogram (what its
    /// metadata or file name says), `iso` for a level set (its surface is
    /// the zero crossing), else `composite`.
    pub fn default_for(v: &crate::volume::Volume, file_name: Option<&str>) -> Self {
        if crate::volume::kind::is_level_set(v) {
            Self::Iso
        } else if crate::volume::kind::is_angiogram(v, file_name) {
            Self::Mip
        } else {
            Self::Composite
        }
    }

    /// Whether the ray needs the whole path in one invocation (compute).
    pub fn needs_compute(self) -> bool {
        !matches!(self, Self::Composite)
    }

    /// Why the mode does not apply to a channel interpretation, or None.
    /// Colour+opacity voxels have no scalar to project or threshold, and
    /// the vector modes colour by direction, which a maximum or a gradient
    /// of the opacity channel would not show.
    #[cfg(feature = "app")]
    pub fn unavailable_for(self, channel: super::ChannelMode) -> Option<&'static str> {
        use super::ChannelMode as C;
        match (self, channel) {
            (Self::Composite, _) => None,
            (_, C::Rgba) => Some("colour+opacity voxels carry no scalar to project, threshold or shade; use composite"),
            (_, C::Mix) => Some("channels mixed in their colours carry no one scalar to project, threshold or shade; use composite, or one channel (R/G/B/A)"),
            (Self::Shaded, C::Bx2 | C::Vector) => None,
            (_, C::Bx2 | C::Vector) => Some("vector volumes are coloured by direction; a projection or iso-surface of |v| hides it (use channel R/G/B/A for one component)"),
            _ => None,
        }
    }
}

/// Where the light comes from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Light {
    /// From the eye along each ray.
    #[default]
    Headlight,
    /// From a fixed direction (towards the light) in the scene's world
    /// frame, so it stays put while the camera orbits.
    Fixed([f64; 3]),
}

/// The iso-surface's default colour: bone-white, as surface renderers
/// draw it (VTK, Slicer), whatever the transfer function.
pub const IVORY: [f32; 3] = [0.9, 0.86, 0.78];

/// Parameters of the non-composite modes and the lighting.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ModeParams {
    /// Iso-value in the transfer function's units (shader-visible values:
    /// HU for CT, [0, 1] for unorm textures).
    pub iso: f64,
    /// Depth cueing of `mip`: the maximum of u·exp(−k·d), d the distance
    /// from where the ray enters the box over the box diagonal (0: off).
    pub depth_cue: f64,
    /// The light.
    pub light: Light,
    /// Blinn-Phong ambient weight.
    pub ambient: f32,
    /// Diffuse weight.
    pub diffuse: f32,
    /// Specular weight (white highlights).
    pub specular: f32,
    /// Specular exponent.
    pub shininess: f32,
    /// The iso-surface's colour ([`IVORY`] by default); None takes the
    /// transfer function's colour at the iso-value.
    pub surface: Option<[f32; 3]>,
    /// Levoy's surface enhancement for `shaded`: opacity is scaled by
    /// min(1, |∇u| / g), with u the transfer-function coordinate and the
    /// gradient per reference voxel; None leaves opacity alone.
    pub gradient_opacity: Option<f32>,
    /// `iso` writes the hit's view depth (distance along the view
    /// direction from the eye, world units) to R and 1 to A instead of a
    /// colour: the surface's position, for measuring it and for overlays
    /// that must hide behind it.
    pub depth_out: bool,
}

impl Default for ModeParams {
    fn default() -> Self {
        Self {
            iso: 0.5,
            depth_cue: 0.0,
            light: Light::Headlight,
            ambient: 0.2,
            diffuse: 0.7,
            specular: 0.3,
            shininess: 32.0,
            surface: Some(IVORY),
            gradient_opacity: None,
            depth_out: false,
        }
    }
}

impl Light {
    /// Parse `headlight` or `DX,DY,DZ` (normalized).
    pub fn parse(s: &str) -> Option<Self> {
        if s.eq_ignore_ascii_case("headlight") {
            return Some(Self::Headlight);
        }
        let v: Vec<f64> = s
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .ok()?;
        let [x, y, z] = v.as_slice() else {
            return None;
        };
        let n = (x * x + y * y + z * z).sqrt();
        (n.is_finite() && n > 0.0).then(|| Self::Fixed([x / n, y / n, z / n]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::ChannelMode;

    #[test]
    fn names_round_trip_and_aliases_parse() {
        for m in RenderMode::ALL {
            assert_eq!(RenderMode::parse(m.name()), Some(m));
        }
        assert_eq!(RenderMode::parse("MAX"), Some(RenderMode::Mip));
        assert_eq!(RenderMode::parse("volume"), None);
        let codes: std::collections::BTreeSet<u32> =
            RenderMode::ALL.iter().map(|m| m.code()).collect();
        assert_eq!(codes.len(), RenderMode::ALL.len());
    }

    #[test]
    fn light_parses_and_normalizes() {
        assert_eq!(Light::parse("headlight"), Some(Light::Headlight));
        let Some(Light::Fixed(d)) = Light::parse("0,3,4") else {
            panic!("fixed light did not parse");
        };
        assert!((d[1] - 0.6).abs() < 1e-12 && (d[2] - 0.8).abs() < 1e-12);
        assert_eq!(Light::parse("0,0,0"), None);
        assert_eq!(Light::parse("1,2"), None);
    }

    #[test]
    fn colour_volumes_refuse_projections_but_composite() {
        assert!(RenderMode::Mip.unavailable_for(ChannelMode::Rgba).is_some());
        assert!(RenderMode::Composite
            .unavailable_for(ChannelMode::Rgba)
            .is_none());
        assert!(RenderMode::Iso.unavailable_for(ChannelMode::Bx2).is_some());
        assert!(RenderMode::Shaded
            .unavailable_for(ChannelMode::Bx2)
            .is_none());
        assert!(RenderMode::Mip.unavailable_for(ChannelMode::R).is_none());
    }
}
