//! Transfer functions: the model, presets, JSON files, and the tables the
//! renderer uploads (a 1D post-classification table and a 2D pre-integration
//! table). CPU only: this module never imports the GPU, the UI or a format.
//!
//! Model: colour and extinction are piecewise linear over the normalized value
//! axis u ∈ [0, 1], which maps onto the value domain `[lo, hi]` in the
//! volume's shader-visible units (unorm textures in [0, 1], CT in Hounsfield
//! units, floats as stored). Values outside the domain take the end values.
//!
//! Units: colour is emitted radiance (linear RGB, premultiplied by nothing);
//! opacity is an extinction coefficient τ per unit length, with **one voxel
//! as the reference length** (the smallest voxel spacing when the grid is
//! anisotropic). A slab of Δ voxels therefore has opacity
//! α = 1 − exp(−τΔ) = −expm1(−τΔ) and premultiplied colour E·α.

pub mod medical;
mod preint;
mod presets;
mod table;

pub use preint::{preintegrate, preintegrate_brute_force, PreintTable, DEFAULT_PREINT_SIZE};
pub use presets::{preset, preset_is_hu, preset_names};
pub use table::{bake_1d, lookup_1d, DEFAULT_TABLE_SIZE};

use serde::{Deserialize, Serialize};
use std::path::Path;

/// Why a transfer function could not be read, written or used.
#[derive(Debug, thiserror::Error)]
pub enum TfError {
    /// Reading or writing the file failed.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The file is not valid transfer-function JSON.
    #[error("not a transfer-function JSON file: {0}")]
    Json(#[from] serde_json::Error),
    /// The JSON parsed but a value is unusable; the string says which.
    #[error("{0}")]
    Invalid(String),
    /// No preset of that name.
    #[error("no transfer-function preset '{0}' (presets: {list})", list = preset_names().join(", "))]
    UnknownPreset(String),
}

/// One colour control point: normalized position and linear RGB emission.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ColourPoint {
    /// Position on the normalized value axis, 0 at `lo`, 1 at `hi`.
    pub x: f32,
    /// Emitted radiance, linear RGB (usually in [0, 1]).
    pub rgb: [f32; 3],
}

/// One opacity control point: normalized position and extinction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OpacityPoint {
    /// Position on the normalized value axis, 0 at `lo`, 1 at `hi`.
    pub x: f32,
    /// Extinction τ per voxel of path length (≥ 0).
    pub tau: f32,
}

/// A piecewise-linear colour and extinction transfer function.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransferFunction {
    /// A name to show ("grey", "ct", or a file's own).
    #[serde(default)]
    pub name: String,
    /// Value domain `[lo, hi]` in shader-visible units that u ∈ [0, 1] spans.
    pub domain: [f32; 2],
    /// Colour control points, sorted by x.
    pub colour: Vec<ColourPoint>,
    /// Extinction control points, sorted by x.
    pub opacity: Vec<OpacityPoint>,
}

/// Convert an opacity per voxel (what a user may think in) to extinction.
pub fn tau_from_alpha(alpha_per_voxel: f64) -> f64 {
    -(-alpha_per_voxel.clamp(0.0, 1.0 - 1e-12)).ln_1p()
}

/// Opacity of a slab of optical depth `tau_delta`, stable for small values.
#[inline]
pub fn slab_alpha(tau_delta: f64) -> f64 {
    -(-tau_delta).exp_m1()
}

impl TransferFunction {
    /// Check every value and sort the control points. Called by the JSON
    /// loader; call it after building one by hand from untrusted numbers.
    pub fn validate(&mut self) -> Result<(), TfError> {
        let [lo, hi] = self.domain;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(TfError::Invalid(format!(
                "domain [{lo}, {hi}]: needs two finite numbers with lo < hi"
            )));
        }
        if self.colour.is_empty() || self.opacity.is_empty() {
            return Err(TfError::Invalid(
                "a transfer function needs at least one colour and one opacity point".into(),
            ));
        }
        for p in &self.colour {
            if !(0.0..=1.0).contains(&p.x) || p.rgb.iter().any(|c| !c.is_finite() || *c < 0.0) {
                return Err(TfError::Invalid(format!(
                    "colour point x={} rgb={:?}: x must be in [0, 1] and colours finite and ≥ 0",
                    p.x, p.rgb
                )));
            }
        }
        for p in &self.opacity {
            if !(0.0..=1.0).contains(&p.x) || !p.tau.is_finite() || p.tau < 0.0 {
                return Err(TfError::Invalid(format!(
                    "opacity point x={} tau={}: x must be in [0, 1] and tau finite and ≥ 0",
                    p.x, p.tau
                )));
            }
        }
        self.colour.sort_by(|a, b| a.x.total_cmp(&b.x));
        self.opacity.sort_by(|a, b| a.x.total_cmp(&b.x));
        Ok(())
    }

    /// Read a transfer function from JSON text.
    pub fn from_json(text: &str) -> Result<Self, TfError> {
        let mut tf: TransferFunction = serde_json::from_str(text)?;
        tf.validate()?;
        Ok(tf)
    }

    /// The JSON text of this transfer function.
    pub fn to_json(&self) -> String {
        // Serializing plain numbers and strings cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Load from a JSON file.
    pub fn load(path: &Path) -> Result<Self, TfError> {
        Self::from_json(&std::fs::read_to_string(path)?)
    }

    /// Save as JSON, atomically (temporary file, then rename), so a crash
    /// never leaves half a file.
    pub fn save(&self, path: &Path) -> Result<(), TfError> {
        crate::formats::write_atomic(path, self.to_json().as_bytes())
            .map_err(|e| TfError::Io(std::io::Error::other(e.to_string())))
    }

    /// The same function over another value domain.
    pub fn with_domain(mut self, lo: f32, hi: f32) -> Self {
        self.domain = [lo, hi];
        self
    }

    /// Normalized position u of a shader-visible value (not clamped).
    pub fn normalize(&self, value: f64) -> f64 {
        let [lo, hi] = self.domain;
        (value - lo as f64) / (hi as f64 - lo as f64)
    }

    /// Emission at normalized position u (clamped to [0, 1]).
    pub fn colour_at(&self, u: f64) -> [f64; 3] {
        let (i, f) = locate(&self.colour, |p| p.x, u);
        let a = self.colour[i].rgb;
        let b = self.colour[(i + 1).min(self.colour.len() - 1)].rgb;
        [0, 1, 2].map(|c| a[c] as f64 + (b[c] as f64 - a[c] as f64) * f)
    }

    /// Extinction per voxel at normalized position u (clamped to [0, 1]).
    pub fn tau_at(&self, u: f64) -> f64 {
        let (i, f) = locate(&self.opacity, |p| p.x, u);
        let a = self.opacity[i].tau as f64;
        let b = self.opacity[(i + 1).min(self.opacity.len() - 1)].tau as f64;
        a + (b - a) * f
    }

    /// Emission and extinction at u.
    pub fn eval(&self, u: f64) -> ([f64; 3], f64) {
        (self.colour_at(u), self.tau_at(u))
    }

    /// Largest extinction anywhere (the control points bound it).
    pub fn max_tau(&self) -> f64 {
        self.opacity
            .iter()
            .map(|p| p.tau as f64)
            .fold(0.0, f64::max)
    }

    /// Largest extinction over the normalized interval [u0, u1] (either
    /// order), exact for the piecewise-linear function. Empty-space skipping
    /// uses it to decide that a brick contributes nothing.
    pub fn max_tau_over(&self, u0: f64, u1: f64) -> f64 {
        let (a, b) = if u0 <= u1 { (u0, u1) } else { (u1, u0) };
        let mut m = self.tau_at(a).max(self.tau_at(b));
        for p in &self.opacity {
            let x = p.x as f64;
            if x > a && x < b {
                m = m.max(p.tau as f64);
            }
        }
        m
    }

    /// Every position in (u0, u1) where the function has a kink, sorted.
    pub(crate) fn breakpoints_in(&self, u0: f64, u1: f64, out: &mut Vec<f64>) {
        out.clear();
        for x in self
            .colour
            .iter()
            .map(|p| p.x as f64)
            .chain(self.opacity.iter().map(|p| p.x as f64))
        {
            if x > u0 && x < u1 {
                out.push(x);
            }
        }
        out.sort_by(f64::total_cmp);
        out.dedup();
    }
}

/// Index of the segment holding u and the fraction along it. Points are
/// sorted and non-empty (validated).
fn locate<P>(pts: &[P], x: impl Fn(&P) -> f32, u: f64) -> (usize, f64) {
    let n = pts.len();
    if n == 1 || u.is_nan() || u <= x(&pts[0]) as f64 {
        return (0, 0.0);
    }
    if u >= x(&pts[n - 1]) as f64 {
        return (n - 1, 0.0);
    }
    // First point with x > u; u is strictly inside, so 1 ≤ hi ≤ n-1.
    let hi = pts.partition_point(|p| (x(p) as f64) <= u);
    let i = hi - 1;
    let (x0, x1) = (x(&pts[i]) as f64, x(&pts[hi]) as f64);
    let f = if x1 > x0 { (u - x0) / (x1 - x0) } else { 0.0 };
    (i, f)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp() -> TransferFunction {
        TransferFunction {
            name: "t".into(),
            domain: [0.0, 1.0],
            colour: vec![
                ColourPoint {
                    x: 0.0,
                    rgb: [0.0; 3],
                },
                ColourPoint {
                    x: 1.0,
                    rgb: [1.0, 0.5, 0.25],
                },
            ],
            opacity: vec![
                OpacityPoint { x: 0.0, tau: 0.0 },
                OpacityPoint { x: 0.5, tau: 2.0 },
                OpacityPoint { x: 1.0, tau: 0.0 },
            ],
        }
    }

    #[test]
    fn piecewise_linear_eval_and_clamp() {
        let tf = ramp();
        assert_eq!(tf.tau_at(0.25), 1.0);
        assert_eq!(tf.tau_at(0.5), 2.0);
        assert_eq!(tf.tau_at(-3.0), 0.0);
        assert_eq!(tf.tau_at(7.0), 0.0);
        assert_eq!(tf.colour_at(0.5), [0.5, 0.25, 0.125]);
        assert_eq!(tf.max_tau_over(0.6, 0.1), 2.0);
        assert!((tf.max_tau_over(0.7, 0.9) - 1.2).abs() < 1e-6);
        assert_eq!(tf.tau_at(f64::NAN), 0.0);
    }

    #[test]
    fn json_round_trip_and_rejects_bad_values() {
        let tf = ramp();
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("tf.json");
        tf.save(&p).unwrap();
        assert_eq!(TransferFunction::load(&p).unwrap(), tf);
        let mut bad = tf.clone();
        bad.opacity[1].tau = -2.0;
        assert!(matches!(
            TransferFunction::from_json(&bad.to_json()),
            Err(TfError::Invalid(_))
        ));
        let mut bad = tf.clone();
        bad.colour[0].x = -1.0;
        assert!(matches!(
            TransferFunction::from_json(&bad.to_json()),
            Err(TfError::Invalid(_))
        ));
        let mut bad = tf.clone();
        bad.domain = [1.0, 1.0];
        assert!(matches!(
            TransferFunction::from_json(&bad.to_json()),
            Err(TfError::Invalid(_))
        ));
        assert!(matches!(
            TransferFunction::from_json("{\"domain\": 3}"),
            Err(TfError::Json(_))
        ));
        let empty = r#"{"domain":[0,1],"colour":[],"opacity":[]}"#;
        assert!(matches!(
            TransferFunction::from_json(empty),
            Err(TfError::Invalid(_))
        ));
    }

    #[test]
    fn unsorted_points_are_sorted() {
        let j = r#"{"domain":[0,10],"colour":[{"x":1,"rgb":[1,1,1]},{"x":0,"rgb":[0,0,0]}],
                   "opacity":[{"x":1,"tau":1},{"x":0,"tau":0}]}"#;
        let tf = TransferFunction::from_json(j).unwrap();
        assert_eq!(tf.tau_at(tf.normalize(5.0)), 0.5);
    }

    #[test]
    fn slab_alpha_is_stable() {
        assert_eq!(slab_alpha(0.0), 0.0);
        let t = 1e-12;
        assert!((slab_alpha(t) - t).abs() < 1e-24);
        assert!((tau_from_alpha(slab_alpha(0.3)) - 0.3).abs() < 1e-12);
    }
}
