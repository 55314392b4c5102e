//! Procedural volumes: the chapter's attenuation fields, noise, turbulence,
//! marble, lookup tables and light volumes, baked into a [`Volume`].
//!
//! This module owns the functions themselves (one file per kind) and the
//! small engine that evaluates a function at every voxel, in parallel over z
//! slices, and stores it in the requested texel format. It knows nothing of
//! files or the command line: `cli::bake` hands the result to
//! `formats::save`.
//!
//! Coordinates. Unless a kind says otherwise, voxel `i` of an axis of `n`
//! voxels is sampled at its texel centre `s = (i + 0.5) / n` in texture space
//! [0,1], which is `x = 2s − 1 = −1 + 1/n + i·2/n` in the chapter's
//! parametric space [−1,1]. The volume keeps unit grid spacing; the
//! texture-space range is recorded in the metadata under `domain` and
//! `sampling`.
//!
//! Formats. Every kind has a natural default ([`Kind::default_format`]);
//! [`TexelFormat`] converts. Unorm formats store `round(clamp(v,0,1)·max)`;
//! float formats store `v`. A scalar kind written to an RGBA format has its
//! value replicated into R, G, B and A. Four-channel kinds (marble,
//! tube-light) refuse single-channel formats.

mod kinds;
pub mod marble;
mod marschner_lobb;
mod noise;
mod point_light;
mod specular;
mod sphere;
mod texel_format;
mod tube_light;
mod turbulence;

pub use texel_format::TexelFormat;

pub use marble::{marble_colour, marble_colour_for_texel, marble_table, spline, MARBLE_KNOTS};
pub use marschner_lobb::{marschner_lobb, ALPHA as ML_ALPHA, F_M as ML_F_M};
pub use noise::{fade, to_unit, Noise, PERMUTATION};
pub use point_light::{point_light, Curve};
pub use specular::specular;
pub use sphere::chapter_coordinates;
pub use tube_light::{nearest_on_segment, tube_light};
pub use turbulence::{turbulence, TurbulenceParams};

use crate::volume::{ChannelSemantics, Dims, Recipe, SampleType, Samples, Volume, VolumeError};
use half::f16;
use rayon::prelude::*;

/// What to bake.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Kind {
    /// The chapter's "Complete Sphere" attenuation, 1 − d² inside the unit ball.
    Sphere,
    /// One octant of the sphere, for mirror-once addressing.
    SphereOctant,
    /// Perlin's improved noise, mapped to [0,1].
    Noise,
    /// Octaves of noise, as the chapter's `add_d2` chain sums them.
    Turbulence,
    /// Turbulence through the Blue Marble colour spline.
    Marble,
    /// The specular lookup table (N·H / |H|)^k.
    SpecularLut,
    /// Light vector and attenuation of a tube (segment) light.
    TubeLight,
    /// The "ball of light" glow.
    PointLight,
    /// The Marschner-Lobb test signal.
    MarschnerLobb,
}

impl Kind {
    /// Every kind, in the order `--help` lists them.
    pub const ALL: [Kind; 9] = [
        Kind::Sphere,
        Kind::SphereOctant,
        Kind::Noise,
        Kind::Turbulence,
        Kind::Marble,
        Kind::SpecularLut,
        Kind::TubeLight,
        Kind::PointLight,
        Kind::MarschnerLobb,
    ];

    /// The command-line name (`sphere-octant`).
    pub const fn name(self) -> &'static str {
        match self {
            Kind::Sphere => "sphere",
            Kind::SphereOctant => "sphere-octant",
            Kind::Noise => "noise",
            Kind::Turbulence => "turbulence",
            Kind::Marble => "marble",
            Kind::SpecularLut => "specular-lut",
            Kind::TubeLight => "tube-light",
            Kind::PointLight => "point-light",
            Kind::MarschnerLobb => "marschner-lobb",
        }
    }

    /// Parse a command-line name (case-insensitive).
    pub fn parse(s: &str) -> Option<Kind> {
        let s = s.to_ascii_lowercase();
        Kind::ALL.into_iter().find(|k| k.name() == s)
    }

    /// Edge length used when `size` is not given.
    pub const fn default_size(self) -> u32 {
        match self {
            Kind::Sphere => 32,
            Kind::SphereOctant => 16,
            Kind::SpecularLut => 32,
            Kind::MarschnerLobb => 41,
            _ => 64,
        }
    }

    /// The natural texel format: 8-bit unorm for the chapter's textures,
    /// RGBA8 for colour and light vectors, 16-bit unorm for the specular
    /// table (a steep power function bands visibly at 8 bits).
    pub const fn default_format(self) -> TexelFormat {
        match self {
            Kind::Marble | Kind::TubeLight => TexelFormat::Rgba8,
            Kind::SpecularLut => TexelFormat::R16,
            _ => TexelFormat::R8,
        }
    }

    /// Channels the function itself produces (1 scalar, or 4).
    pub const fn channels(self) -> u8 {
        match self {
            Kind::Marble | Kind::TubeLight => 4,
            _ => 1,
        }
    }

    /// How the baked channels are to be read.
    pub const fn semantics(self) -> ChannelSemantics {
        match self {
            Kind::Marble => ChannelSemantics::ColourOpacity,
            Kind::TubeLight => ChannelSemantics::Bx2Vector,
            _ => ChannelSemantics::Scalar,
        }
    }
}

impl std::fmt::Display for Kind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Everything a bake can be told. Each kind reads the fields it needs and
/// ignores the rest; [`BakeOptions::default`] gives every kind's defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct BakeOptions {
    /// Edge length in voxels (None: [`Kind::default_size`]).
    pub size: Option<u32>,
    /// Texel format (None: [`Kind::default_format`]).
    pub format: Option<TexelFormat>,
    /// Noise, turbulence, marble: lattice cells across the volume at the
    /// lowest octave (an integer, so the periodic lattice tiles).
    pub frequency: u32,
    /// Noise, turbulence, marble: shuffle the permutation with this seed
    /// (None: Perlin's reference permutation).
    pub seed: Option<u64>,
    /// Noise, turbulence, marble: wrap the lattice at the volume's edge so
    /// the texture tiles under repeat addressing.
    pub periodic: bool,
    /// Turbulence, marble: number of octaves.
    pub octaves: u32,
    /// Turbulence, marble: sum |noise| (Perlin's turbulence) instead of the
    /// [0,1]-mapped noise.
    pub abs: bool,
    /// Specular table: the largest exponent k, on the r axis.
    pub kmax: f64,
    /// Specular table: the t axis holds H·H (what the chapter's shader
    /// fetches with `dot3 r0.g, r1, r1`) instead of |H|.
    pub t_is_hh: bool,
    /// Tube light: one end of the segment, in [−1,1]³.
    pub a: [f64; 3],
    /// Tube light: the other end of the segment.
    pub b: [f64; 3],
    /// Tube and point light: radius where the attenuation reaches 0
    /// (None: 0.5 for the tube, 1 for the point light).
    pub radius: Option<f64>,
    /// Point light: the falloff curve.
    pub curve: Curve,
    /// Point light: k of the windowed inverse-square curve 1/(1 + k d²).
    pub falloff_k: f64,
}

impl Default for BakeOptions {
    fn default() -> Self {
        Self {
            size: None,
            format: None,
            frequency: 4,
            seed: None,
            periodic: true,
            octaves: 5,
            abs: false,
            kmax: 64.0,
            t_is_hh: false,
            a: [-0.5, 0.0, 0.0],
            b: [0.5, 0.0, 0.0],
            radius: None,
            curve: Curve::Quadratic,
            falloff_k: 25.0,
        }
    }
}

/// Why a bake cannot run.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BakeError {
    /// The edge length is 0 or too large.
    #[error("size {0}: give an edge length from 1 to {MAX_SIZE} voxels")]
    Size(u32),
    /// A four-channel kind asked for a one-channel format.
    #[error("{kind} makes 4 channels; --format {format} has 1 (use rgba8 or rgba16f)")]
    Format {
        /// The kind.
        kind: Kind,
        /// The format asked for.
        format: TexelFormat,
    },
    /// An option out of its range; the string says which and why.
    #[error("{0}")]
    Option(String),
    /// The volume would be larger than the memory cap.
    #[error("{dims} {format} needs {needed} bytes, more than the memory cap of {cap} bytes")]
    TooLarge {
        /// The dimensions asked for.
        dims: Dims,
        /// The format asked for.
        format: TexelFormat,
        /// Bytes needed.
        needed: u64,
        /// The cap (half of physical memory).
        cap: u64,
    },
    /// The volume could not be assembled.
    #[error(transparent)]
    Volume(#[from] VolumeError),
}

/// The largest edge length accepted.
pub const MAX_SIZE: u32 = 4096;

/// Called once per finished z slice, from any worker thread.
pub type Progress<'a> = Option<&'a (dyn Fn() + Sync)>;

/// Bake `kind` with `opts`. `progress` is called once per z slice done.
pub fn bake(kind: Kind, opts: &BakeOptions, progress: Progress) -> Result<Volume, BakeError> {
    let n = opts.size.unwrap_or(kind.default_size());
    if n == 0 || n > MAX_SIZE {
        return Err(BakeError::Size(n));
    }
    let format = opts.format.unwrap_or(kind.default_format());
    if kind.channels() > format.channels() {
        return Err(BakeError::Format { kind, format });
    }
    let dims = Dims::new(n, n, n);
    let cap = crate::formats::options::default_memory_cap();
    let needed = dims
        .byte_count(format.channels(), format.sample_type().size())
        .unwrap_or(u64::MAX);
    if needed > cap {
        return Err(BakeError::TooLarge {
            dims,
            format,
            needed,
            cap,
        });
    }
    let mut meta = vec![
        ("kind".to_string(), kind.name().to_string()),
        ("domain".to_string(), "[-1,1]^3".to_string()),
        (
            "sampling".to_string(),
            "texel centres x = -1 + (2i+1)/N".to_string(),
        ),
        ("texel format".to_string(), format.name().to_string()),
        ("size".to_string(), n.to_string()),
    ];
    use kinds::{bake_noise, bake_point_light, bake_specular, bake_sphere, bake_tube_light, Job};
    let job = Job {
        opts,
        n,
        format,
        progress,
    };
    let samples = match kind {
        Kind::Sphere | Kind::SphereOctant => bake_sphere(kind, &job, &mut meta),
        Kind::Noise | Kind::Turbulence | Kind::Marble => bake_noise(kind, &job, &mut meta)?,
        Kind::SpecularLut => bake_specular(&job, &mut meta)?,
        Kind::TubeLight => bake_tube_light(&job, &mut meta)?,
        Kind::PointLight => bake_point_light(&job, &mut meta)?,
        Kind::MarschnerLobb => {
            meta[2].1 = "grid points x = -1 + 2i/(N-1), faces included".into();
            meta.push((
                "values".into(),
                "Marschner-Lobb, f_M = 6, alpha = 0.25, in [0,1]".into(),
            ));
            render(&marschner_lobb::MlField::new(n), n, format, progress)
        }
    };
    let mut v = Volume::new(dims, format.channels(), samples)?;
    v.normalized = !format.sample_type().is_float();
    v.srgb = false;
    v.semantics = if format.channels() == 1 {
        ChannelSemantics::Scalar
    } else {
        kind.semantics()
    };
    v.format = "bake".into();
    meta.push((
        "volscope version".to_string(),
        env!("CARGO_PKG_VERSION").to_string(),
    ));
    v.recipe = Recipe::new(meta.clone());
    v.metadata = meta;
    Ok(v)
}

fn turbulence_params(opts: &BakeOptions, kind: Kind) -> Result<TurbulenceParams, BakeError> {
    if !(1..=4096).contains(&opts.frequency) {
        return Err(BakeError::Option(format!(
            "--frequency {}: give 1 to 4096 lattice cells across the volume",
            opts.frequency
        )));
    }
    let octaves = if kind == Kind::Noise { 1 } else { opts.octaves };
    if !(1..=16).contains(&octaves) {
        return Err(BakeError::Option(format!(
            "--octaves {octaves}: give 1 to 16"
        )));
    }
    let top = (opts.frequency as u64) << (octaves - 1);
    if top > 1 << 20 {
        return Err(BakeError::Option(format!(
            "--frequency {} with {octaves} octaves reaches {top} cells; keep it at most 1048576",
            opts.frequency
        )));
    }
    Ok(TurbulenceParams {
        frequency: opts.frequency,
        octaves,
        abs: opts.abs,
        periodic: opts.periodic,
    })
}

fn radius(opts: &BakeOptions, default: f64) -> Result<f64, BakeError> {
    let r = opts.radius.unwrap_or(default);
    if r.is_finite() && r > 0.0 {
        Ok(r)
    } else {
        Err(BakeError::Option(format!(
            "--radius {r}: give a finite radius > 0"
        )))
    }
}

/// The volume the GUI opens with: a 64³ periodic turbulence (reference
/// permutation, frequency 4, five octaves), R8. It tiles under repeat
/// addressing and takes a few milliseconds to make.
pub fn default_volume() -> Volume {
    let opts = BakeOptions {
        size: Some(64),
        ..BakeOptions::default()
    };
    match bake(Kind::Turbulence, &opts, None) {
        Ok(v) => v,
        // The options above are valid; an error here is a bug, but the GUI
        // still gets a volume.
        Err(_) => match Volume::new(Dims::new(1, 1, 1), 1, Samples::U8(vec![0].into())) {
            Ok(v) => v,
            Err(_) => unreachable!("a 1x1x1 u8 volume is valid"),
        },
    }
}

/// The texel-centre coordinate in [−1,1] of voxel `i` on an axis of `n`:
/// −1 + (2i + 1)/n.
#[inline]
pub fn centre(i: u32, n: u32) -> f64 {
    (2.0 * i as f64 + 1.0) / n as f64 - 1.0
}

/// The texel-centre texture coordinate in [0,1] of voxel `i` of `n`.
#[inline]
pub fn texcoord(i: u32, n: u32) -> f64 {
    (i as f64 + 0.5) / n as f64
}

/// A function sampled at every voxel of an `n`³ grid.
pub(crate) trait Field: Sync {
    /// 1 (scalar, in `out[0]`) or 4 (`out[0..4]`).
    const CHANNELS: usize;
    /// The value(s) at voxel (i, j, k).
    fn eval(&self, i: u32, j: u32, k: u32, out: &mut [f64; 4]);
}

/// Evaluate `f` over the `n`³ grid and store it as `fmt`.
pub(crate) fn render<F: Field>(f: &F, n: u32, fmt: TexelFormat, progress: Progress) -> Samples {
    let c = fmt.channels() as usize;
    match fmt.sample_type() {
        SampleType::U8 => {
            Samples::U8(render_as(f, n, c, progress, |v| unorm(v, 255.0) as u8).into())
        }
        SampleType::U16 => {
            Samples::U16(render_as(f, n, c, progress, |v| unorm(v, 65535.0) as u16).into())
        }
        SampleType::F16 => Samples::F16(render_as(f, n, c, progress, f16::from_f64).into()),
        _ => Samples::F32(render_as(f, n, c, progress, |v| v as f32).into()),
    }
}

/// Round to the nearest unorm code; NaN stores 0.
#[inline]
fn unorm(v: f64, max: f64) -> f64 {
    if v.is_nan() {
        0.0
    } else {
        (v.clamp(0.0, 1.0) * max).round()
    }
}

fn render_as<F: Field, T: Copy + Default + Send>(
    f: &F,
    n: u32,
    c: usize,
    progress: Progress,
    q: impl Fn(f64) -> T + Sync,
) -> Vec<T> {
    fill_slices(n, c, progress, |k, slice: &mut [T]| {
        let mut out = [0.0; 4];
        let mut idx = 0;
        for j in 0..n {
            for i in 0..n {
                f.eval(i, j, k, &mut out);
                if F::CHANNELS == 1 {
                    let v = q(out[0]);
                    slice[idx..idx + c].fill(v);
                } else {
                    for (s, o) in slice[idx..idx + c].iter_mut().zip(out) {
                        *s = q(o);
                    }
                }
                idx += c;
            }
        }
    })
}

/// Allocate `n`³·`c` samples and let `f(k, slice)` fill each z slice, in
/// parallel, calling `progress` after each.
pub(crate) fn fill_slices<T: Copy + Default + Send>(
    n: u32,
    c: usize,
    progress: Progress,
    f: impl Fn(u32, &mut [T]) + Sync,
) -> Vec<T> {
    let slice = n as usize * n as usize * c;
    let mut v = vec![T::default(); slice * n as usize];
    v.par_chunks_mut(slice).enumerate().for_each(|(k, s)| {
        f(k as u32, s);
        if let Some(p) = progress {
            p();
        }
    });
    v
}

#[cfg(test)]
mod tests;
