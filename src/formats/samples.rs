//! The sample files shipped in `samples/`: each of the chapter's kinds,
//! baked and written in a format users have. One list drives both
//! `volscope samples DIR` (which writes them) and the test that regenerates
//! them and fails when a shipped file differs, so they never go stale.

use super::{save, FileError, SaveOptions};
use crate::bake::{self, BakeOptions, Kind, TexelFormat};
use crate::volume::BcFormat;
use std::path::{Path, PathBuf};

/// One shipped sample.
#[derive(Debug, Clone)]
pub struct Sample {
    /// File name inside `samples/`.
    pub file: &'static str,
    /// What is baked.
    pub kind: Kind,
    /// Edge length.
    pub size: u32,
    /// Texel format.
    pub format: TexelFormat,
    /// Writer options (compression, BC format).
    pub save: SaveOptions,
    /// What it is, for the README.
    pub about: &'static str,
}

fn plain() -> SaveOptions {
    SaveOptions::default()
}

fn compressed() -> SaveOptions {
    SaveOptions {
        compress: true,
        ..Default::default()
    }
}

/// Every shipped sample, 2 MB in all at most.
pub fn samples() -> Vec<Sample> {
    use Kind::*;
    use TexelFormat::*;
    let s = |file, kind, size, format, save, about| Sample {
        file,
        kind,
        size,
        format,
        save,
        about,
    };
    vec![
        s(
            "turbulence_64x64x64_uint8.raw",
            Turbulence,
            64,
            R8,
            plain(),
            "the default volume: five octaves of periodic noise; tiles",
        ),
        s(
            "sphere.dds",
            Sphere,
            32,
            R8,
            plain(),
            "the chapter's Complete Sphere, byte for byte",
        ),
        s(
            "sphere-octant_16x16x16_uint8.raw",
            SphereOctant,
            16,
            R8,
            plain(),
            "its octant, for mirror-once",
        ),
        s(
            "noise.nrrd",
            Noise,
            64,
            R8,
            compressed(),
            "Perlin's improved noise, periodic, gzip NRRD",
        ),
        s(
            "marble.ktx2",
            Marble,
            64,
            Rgba8,
            compressed(),
            "turbulence through the Blue Marble table, zstd KTX2",
        ),
        s(
            "tube-light.dds",
            TubeLight,
            32,
            Rgba8,
            plain(),
            "bx2 light vectors toward a segment, attenuation in A",
        ),
        s(
            "point-light.nrrd",
            PointLight,
            32,
            R8,
            compressed(),
            "the ball-of-light glow, 1 − d²",
        ),
        s(
            "specular-lut.ktx2",
            SpecularLut,
            32,
            R16,
            compressed(),
            "(N·H/|H|)^k over s = N·H, t = |H|, r = k",
        ),
        s(
            "marschner-lobb.nrrd",
            MarschnerLobb,
            41,
            R8,
            compressed(),
            "the classic reconstruction test signal",
        ),
        s(
            "turbulence_bc4.dds",
            Turbulence,
            64,
            R8,
            SaveOptions {
                bc: Some(BcFormat::Bc4 { signed: false }),
                ..Default::default()
            },
            "the default volume block-compressed as BC4",
        ),
    ]
}

/// Bake and write every sample into `dir`.
pub fn write_samples(dir: &Path) -> Result<Vec<PathBuf>, FileError> {
    std::fs::create_dir_all(dir).map_err(|e| super::FormatError::Io(e).at(dir))?;
    samples()
        .iter()
        .map(|s| {
            let p = dir.join(s.file);
            let opts = BakeOptions {
                size: Some(s.size),
                format: Some(s.format),
                ..Default::default()
            };
            let v = bake::bake(s.kind, &opts, None)
                .map_err(|e| super::FormatError::Invalid(e.to_string()).at(&p))?;
            save(&v, &p, &s.save)?;
            Ok(p)
        })
        .collect()
}
