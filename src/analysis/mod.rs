//! Correctness checks for baked volumes, the storage advisor and diffs.
//!
//! Every check is a pure function over a [`Volume`] that returns
//! [`Finding`]s, each with a measured value, the threshold it was held to,
//! the worst voxel, and a sentence a user can act on. No GPU, no UI.

mod basics;
mod bptc;
mod diff;
mod falloff;
mod field;
mod finding;
mod layout;
mod noise;
mod sparse_grids;
mod storage;
mod symmetry;
mod tiling;
mod vectors;

pub use diff::{diff, ChannelDiff, DiffReport};
pub use field::Field;
pub use finding::{Finding, Report, Severity};
pub use storage::{StorageAdvice, StorageOption};
pub use vectors::quantization_floor;

use crate::volume::{ChannelSemantics, Volume};
use serde::{Deserialize, Serialize};

/// What the user says the volume should be; it selects the checks that only
/// make sense for that kind of data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Expect {
    /// Light vectors (bx2 or snorm) in RGB, maybe attenuation in A.
    Vector,
    /// A distance or attenuation falloff.
    Attenuation,
    /// Procedural noise or turbulence.
    Noise,
    /// A lookup table of three variables.
    Lut,
    /// Generic scalar data.
    Scalar,
}

impl Expect {
    /// Parse the CLI name.
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "vector" => Self::Vector,
            "attenuation" => Self::Attenuation,
            "noise" => Self::Noise,
            "lut" => Self::Lut,
            "scalar" => Self::Scalar,
            _ => return None,
        })
    }

    /// The guess when the user says nothing: what the file's bake recipe
    /// records, else vectors when the semantics say so, else generic
    /// scalar data.
    pub fn infer(v: &Volume) -> Self {
        if let Some(e) = v.recipe.as_ref().and_then(|r| Self::of_kind(r.kind())) {
            return e;
        }
        match v.semantics {
            ChannelSemantics::Bx2Vector | ChannelSemantics::SnormVector => Self::Vector,
            _ => Self::Scalar,
        }
    }

    /// What a bake kind should be checked as.
    pub fn of_kind(kind: &str) -> Option<Self> {
        Some(match kind {
            "tube-light" => Self::Vector,
            "point-light" | "sphere" | "sphere-octant" => Self::Attenuation,
            "noise" | "turbulence" | "marble" => Self::Noise,
            "specular-lut" => Self::Lut,
            "marschner-lobb" => Self::Scalar,
            _ => return None,
        })
    }
}

/// Options of [`check`].
#[derive(Debug, Clone)]
pub struct CheckOptions {
    /// The kind of data, or None to infer it.
    pub expect: Option<Expect>,
    /// Largest error the storage advisor may accept, in value units
    /// (default 1/255: one 8-bit step).
    pub tolerance: f64,
}

impl Default for CheckOptions {
    fn default() -> Self {
        Self {
            expect: None,
            tolerance: 1.0 / 255.0,
        }
    }
}

/// Run every check that applies and the storage advisor.
pub fn check(v: &Volume, o: &CheckOptions) -> Report {
    // Each stage's time goes to the debug log (RUST_LOG=volscope=debug).
    let t = std::time::Instant::now();
    let lap = |what: &str| log::debug!("check: {what} at {:?}", t.elapsed());
    let expect = o.expect.unwrap_or_else(|| Expect::infer(v));
    lap("inferred what to expect");
    let mut f = Vec::new();
    f.extend(basics::check(v, expect == Expect::Lut));
    lap("basics");
    f.extend(layout::check(v, expect));
    lap("layout");
    let sym = symmetry::measure(v);
    f.extend(symmetry::findings(v, &sym, expect));
    lap("symmetry");
    f.extend(tiling::check(v, expect));
    lap("tiling");
    f.extend(sparse_grids::check(v));
    lap("fog and level-set checks");
    match expect {
        Expect::Vector => f.extend(vectors::check(v)),
        Expect::Attenuation => f.extend(falloff::check(v)),
        Expect::Noise => f.extend(noise::check(v)),
        Expect::Lut | Expect::Scalar => {}
    }
    lap("the expected kind's checks");
    let storage = storage::advise(v, o.tolerance, &sym);
    lap("storage advice");
    Report::new(v, expect, f, storage)
}
