//! The volume shown when volscope starts without a file, behind one function
//! so that the GUI does not care where it comes from: the chapter's 64³
//! periodic turbulence from [`crate::bake::default_volume`].
//!
//! [`analytic_volume`] is a small analytic stand-in with no dependency on
//! the bake module (tests use it for known values), and
//! [`light_vector_volume`] builds a bx2 light-vector volume (RGB = unit
//! direction to a point light, A = attenuation) for checking the arrows;
//! [`tube_light_volume`] is the chapter's baked tube light.

use crate::volume::{ChannelSemantics, Dims, Samples, Volume};

/// Edge length of the default volume.
pub const DEFAULT_N: u32 = 64;

/// The embedded default volume (64³, one u8 channel).
pub fn default_volume() -> Volume {
    let mut v = crate::bake::default_volume();
    if v.format.is_empty() {
        v.format = "baked".into();
    }
    v.metadata.push((
        "description".into(),
        "periodic turbulence, 64³ (the chapter's)".into(),
    ));
    v
}

/// The chapter's tube light, baked at 32³ (RGBA8, bx2 light vectors).
pub fn tube_light_volume() -> Volume {
    let opts = crate::bake::BakeOptions {
        size: Some(32),
        ..crate::bake::BakeOptions::default()
    };
    crate::bake::bake(crate::bake::Kind::TubeLight, &opts, None)
        .unwrap_or_else(|_| light_vector_volume())
}

/// An analytic 64³ scalar volume: a sphere modulated by octaves of a
/// smooth periodic function.
pub fn analytic_volume() -> Volume {
    let n = DEFAULT_N;
    let mut data = Vec::with_capacity((n * n * n) as usize);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let p = [i, j, k].map(|c| (c as f32 + 0.5) / n as f32);
                data.push((turbulence(p) * 255.0).round().clamp(0.0, 255.0) as u8);
            }
        }
    }
    let mut v = Volume::new(Dims::new(n, n, n), 1, Samples::U8(data.into()))
        .expect("dims and data agree by construction");
    v.format = "builtin".into();
    v.metadata
        .push(("description".into(), "analytic turbulence, 64³".into()));
    v
}

/// A value in [0, 1]: a sphere of density modulated by octaves of a smooth
/// periodic function.
fn turbulence(p: [f32; 3]) -> f32 {
    use std::f32::consts::TAU;
    let mut t = 0.0;
    let mut amp = 0.5;
    let mut f = 2.0;
    for o in 0..4 {
        let ph = o as f32 * 1.7;
        let s = (TAU * f * p[0] + ph).sin()
            * (TAU * f * p[1] + 2.0 * ph).sin()
            * (TAU * f * p[2] + 0.5 * ph).sin();
        t += amp * s.abs();
        amp *= 0.5;
        f *= 2.0;
    }
    let r = ((p[0] - 0.5).powi(2) + (p[1] - 0.5).powi(2) + (p[2] - 0.5).powi(2)).sqrt();
    let sphere = (1.0 - r / 0.5).clamp(0.0, 1.0);
    (sphere * (0.35 + 1.3 * t)).clamp(0.0, 1.0)
}

/// A 32³ RGBA8 bx2 light-vector volume: RGB holds the unit vector from each
/// voxel to a light above the centre, A its distance attenuation.
pub fn light_vector_volume() -> Volume {
    let n = 32u32;
    let light = [0.5f32, 0.5, 1.1];
    let mut data = Vec::with_capacity((n * n * n * 4) as usize);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let p = [i, j, k].map(|c| (c as f32 + 0.5) / n as f32);
                let d = [light[0] - p[0], light[1] - p[1], light[2] - p[2]];
                let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-6);
                for c in d {
                    data.push(((c / len * 0.5 + 0.5) * 255.0).round() as u8);
                }
                let att = 1.0 / (1.0 + 4.0 * len * len);
                data.push((att * 255.0).round() as u8);
            }
        }
    }
    let mut v = Volume::new(Dims::new(n, n, n), 4, Samples::U8(data.into()))
        .expect("dims and data agree by construction");
    v.semantics = ChannelSemantics::Bx2Vector;
    v.format = "builtin".into();
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_volume_is_the_baked_turbulence() {
        let v = default_volume();
        assert_eq!(v.dims(), Dims::new(64, 64, 64));
        assert_eq!(v.channels, 1);
        let s = v.stats()[0];
        assert!(s.max > s.min, "not constant");
        let opts = crate::bake::BakeOptions {
            size: Some(32),
            ..crate::bake::BakeOptions::default()
        };
        if let Err(e) = crate::bake::bake(crate::bake::Kind::TubeLight, &opts, None) {
            panic!("tube light: {e}");
        }
        let t = tube_light_volume();
        assert_eq!(t.semantics, ChannelSemantics::Bx2Vector);
        assert_eq!(t.channels, 4);
    }

    #[test]
    fn analytic_volume_has_structure() {
        let v = analytic_volume();
        assert_eq!(v.dims(), Dims::new(64, 64, 64));
        let s = v.stats()[0];
        assert_eq!(s.min, 0.0, "corners are outside the sphere");
        assert!(s.max > 0.8, "max {}", s.max);
        assert!(s.mean > 0.05 && s.mean < 0.5, "mean {}", s.mean);
    }

    #[test]
    fn light_vectors_are_unit_length() {
        let v = light_vector_volume();
        for (i, j, k) in [(0, 0, 0), (31, 5, 9), (16, 16, 16)] {
            let rgb = [0, 1, 2].map(|c| v.value(i, j, k, c));
            let d = v.semantics.decode_vector(rgb);
            let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            assert!((len - 1.0).abs() < 0.02, "{len}");
        }
    }
}
