//! What the scene preview starts with for a file: the use its recipe
//! records, else the use its data looks made for, and the stage each use
//! is seen on (the chapter's receivers). The CLI's `scene` and the viewer's
//! Scene preview both start from here.
//!
//! Without a recipe, the data decides:
//! - RGB(A) that decodes to unit vectors (`check`'s vector test) is a light
//!   vector, seen on the normal-mapped wall;
//! - other colour, and scalar noise, is a solid texture on the vase;
//! - a scalar falling off from the centre alike in every direction is an
//!   attenuation, seen on the floor;
//! - a density (a fog volume, or physical data a scanner or a simulation
//!   placed in the world) is fog;
//! - a three-variable table (a file named as a LUT) is the specular use.

use super::geometry::Shape;
use super::{analytic_from_metadata, Analytic, Use};
use crate::volume::{kind, ChannelSemantics, Volume};

/// Where a use is seen: the receiver, the volume's placement and the wall's
/// bump strength.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stage {
    /// The receiver.
    pub shape: Shape,
    /// The placement, as `Placement::parse` reads it.
    pub placement: &'static str,
    /// Bump strength of the normal map (only the wall has one).
    pub bump: f64,
}

impl Use {
    /// The stage this use is seen on.
    pub fn stage(self) -> Stage {
        let (shape, placement, bump) = match self {
            Use::LightVector => (Shape::Wall, "0,0,-0.3,0,0,0,1.5", 0.3),
            Use::Attenuation => (Shape::Floor, "0,-0.6,0,0,0,0,1.2", 0.0),
            Use::Solid => (Shape::Vase, "0,0,0,0,0,0,1.05", 0.0),
            Use::Fog => (Shape::Vase, "0,0,0,0,0,0,1.4", 0.0),
            Use::Specular => (Shape::Sphere, "0,0,0,0,0,0,1", 0.0),
        };
        Stage {
            shape,
            placement,
            bump,
        }
    }
}

/// The use a bake kind is made for.
pub fn use_of_kind(kind: &str) -> Option<Use> {
    Some(match kind {
        "point-light" | "sphere" | "sphere-octant" => Use::Attenuation,
        "tube-light" => Use::LightVector,
        "noise" | "turbulence" | "marble" => Use::Solid,
        "specular-lut" => Use::Specular,
        "marschner-lobb" => Use::Fog,
        _ => return None,
    })
}

/// The use `v` (from the file `file_name`) starts with: the recipe's, the
/// named function's, else what the data looks made for.
pub fn default_use(v: &Volume, file_name: &str, named: Option<&Analytic>) -> Use {
    if let Some(u) = v.recipe.as_ref().and_then(|r| use_of_kind(r.kind())) {
        return u;
    }
    if let Some(a) = named
        .cloned()
        .or_else(|| analytic_from_metadata(&v.metadata))
    {
        return a.usage();
    }
    if v.channels >= 3 {
        return if v.channels >= 4 && decodes_to_unit_vectors(v) {
            Use::LightVector
        } else {
            Use::Solid
        };
    }
    if names_a_table(file_name) {
        Use::Specular
    } else if is_density(v) {
        Use::Fog
    } else if falls_off_from_centre(v) {
        Use::Attenuation
    } else {
        Use::Solid
    }
}

/// At most this many voxels per axis are looked at: the guesses read the
/// shape of the data, not its detail.
const PROBES: u32 = 24;

/// Voxel indices of an even grid of at most [`PROBES`]³ voxels.
fn probe_points(v: &Volume) -> impl Iterator<Item = [u32; 3]> + '_ {
    let d = v.dims().to_array();
    let n = d.map(|e| e.clamp(1, PROBES));
    let at = move |a: usize, i: u32| ((2 * i + 1) as u64 * d[a] as u64 / (2 * n[a]) as u64) as u32;
    (0..n[2]).flat_map(move |k| {
        (0..n[1]).flat_map(move |j| (0..n[0]).map(move |i| [at(0, i), at(1, j), at(2, k)]))
    })
}

/// RGB decodes to unit vectors: bx2 (2c − 1) for unsigned data, as stored
/// for snorm or signed floats, within twice the format's quantization floor
/// (the bound `check`'s vector test uses), for 95 % of the voxels looked at
/// (a light's own voxel may hold a zero vector).
pub fn decodes_to_unit_vectors(v: &Volume) -> bool {
    if v.channels < 3 {
        return false;
    }
    let signed = v.semantics == ChannelSemantics::SnormVector
        || (v.sample_type().is_float() && v.stats().iter().take(3).any(|s| s.min < 0.0));
    let tol = 2.0 * crate::analysis::quantization_floor(v) + 1e-6;
    let (mut unit, mut all) = (0usize, 0usize);
    for [i, j, k] in probe_points(v) {
        let c = |ch| {
            let x = v.value(i, j, k, ch) as f64;
            if signed {
                x
            } else {
                2.0 * x - 1.0
            }
        };
        let len = (c(0).powi(2) + c(1).powi(2) + c(2).powi(2)).sqrt();
        all += 1;
        unit += usize::from((len - 1.0).abs() <= tol);
    }
    all > 0 && unit * 100 >= all * 95
}

/// The file's name says it is a lookup table.
fn names_a_table(file_name: &str) -> bool {
    let stem = file_name.to_ascii_lowercase();
    stem.split(|c: char| !c.is_ascii_alphanumeric())
        .any(|w| matches!(w, "lut" | "lookup" | "table"))
}

/// A fog volume, or physical data: a modality, an anatomical frame, or a
/// format of densities (cryo-EM maps, VDB grids).
fn is_density(v: &Volume) -> bool {
    kind::is_fog(v)
        || v.grid.frame.is_anatomical()
        || v.metadata.iter().any(|(k, _)| k == "modality")
        || matches!(v.format.as_str(), "mrc" | "vdb" | "nanovdb")
}

/// The values fall from the centre outward alike in every direction: they
/// do not change when the axes are swapped or mirrored (mean change under
/// 3 % of the range), and the centre is above the corners by a quarter of
/// the range. Noise changes under both; a table changes when its axes are
/// swapped.
fn falls_off_from_centre(v: &Volume) -> bool {
    let d = v.dims().to_array();
    let at = |u: [f64; 3]| {
        let ijk: [u32; 3] =
            std::array::from_fn(|a| ((u[a] * d[a] as f64) as u32).min(d[a].saturating_sub(1)));
        v.value(ijk[0], ijk[1], ijk[2], 0) as f64
    };
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut swapped, mut mirrored, mut n) = (0.0, 0.0, 0usize);
    for p in probe_points(v) {
        let u: [f64; 3] = std::array::from_fn(|a| (p[a] as f64 + 0.5) / d[a] as f64);
        let x = at(u);
        lo = lo.min(x);
        hi = hi.max(x);
        swapped += (x - at([u[1], u[2], u[0]])).abs();
        mirrored += (x - at(u.map(|c| 1.0 - c))).abs();
        n += 1;
    }
    let range = hi - lo;
    if n == 0 || range.is_nan() || range <= 0.0 {
        return false;
    }
    let corners = (0..8)
        .map(|c| {
            at(std::array::from_fn(|a| {
                if c >> a & 1 == 1 {
                    0.999
                } else {
                    0.0
                }
            }))
        })
        .sum::<f64>()
        / 8.0;
    let symmetric = swapped.max(mirrored) / (n as f64) < 0.03 * range;
    symmetric && at([0.5; 3]) - corners > 0.25 * range
}

#[cfg(test)]
mod tests;
