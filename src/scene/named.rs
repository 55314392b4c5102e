//! The analytic function of a volume: the one the user names (`--analytic`,
//! the Scene panel), else the one its recipe records. Files with no room
//! for a recipe (DDS, raw) are named by the user; the chapter's functions
//! are then taken with the bake's default parameters.

use super::{analytic_from_metadata, Analytic};
use crate::volume::Volume;

/// The names `--analytic` and the Scene panel accept, in the order listed.
pub const NAMES: [&str; 6] = [
    "point-light",
    "tube-light",
    "noise",
    "turbulence",
    "marble",
    "specular-lut",
];

/// [`NAMES`] as messages list them.
pub const NAMES_TEXT: &str = "point-light, tube-light, noise, turbulence, marble or specular-lut";

impl Analytic {
    /// The chapter function called `name`, with the bake's defaults; the
    /// error lists the names.
    pub fn named(name: &str) -> Result<Self, String> {
        let o = crate::bake::BakeOptions::default();
        let turb = |octaves, marble| Analytic::Turbulence {
            noise: Box::new(crate::bake::Noise::reference()),
            params: crate::bake::TurbulenceParams {
                octaves,
                ..Default::default()
            },
            marble,
        };
        Ok(match name {
            "point-light" => Analytic::PointLight {
                curve: o.curve,
                radius: 1.0,
                k: o.falloff_k,
            },
            "tube-light" => Analytic::TubeLight {
                a: o.a,
                b: o.b,
                radius: 0.5,
            },
            "noise" => turb(1, false),
            "turbulence" => turb(5, false),
            "marble" => turb(5, true),
            "specular-lut" => Analytic::SpecularLut {
                kmax: o.kmax,
                hh: false,
            },
            other => return Err(format!("{other}: expected {NAMES_TEXT}")),
        })
    }
}

/// The function `named` names (a name from [`NAMES`]), else the one `v`'s
/// recipe records, else None.
pub fn analytic_for(v: &Volume, named: Option<&str>) -> Option<Analytic> {
    named
        .and_then(|n| Analytic::named(n).ok())
        .or_else(|| analytic_from_metadata(v.recipe_pairs()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_listed_name_is_a_function_and_others_are_refused() {
        for n in NAMES {
            assert!(Analytic::named(n).is_ok(), "{n}");
            assert!(NAMES_TEXT.contains(n));
        }
        let e = Analytic::named("sphere").unwrap_err();
        assert!(e.contains("point-light") && e.starts_with("sphere"), "{e}");
    }
}
