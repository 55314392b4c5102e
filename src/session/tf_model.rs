//! The GUI's transfer-function model: colour and opacity control points over
//! a data range, presets, JSON load/save, lookup tables and pre-integration
//! tables. Pure CPU code with no egui, so it is tested on its own.

use serde::{Deserialize, Serialize};

/// A colour control point at normalised position `x` in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ColourStop {
    /// Position in [0, 1] across the data range.
    pub x: f32,
    /// Linear RGB in [0, 1].
    pub rgb: [f32; 3],
}

/// An opacity control point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OpacityStop {
    /// Position in [0, 1] across the data range.
    pub x: f32,
    /// Opacity in [0, 1] per voxel of path length (the smallest spacing).
    pub a: f32,
}

/// Which kind of control point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointKind {
    /// A colour stop.
    Colour,
    /// An opacity stop.
    Opacity,
}

/// A 1D transfer function: data value → colour and opacity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransferFunction {
    /// Data values mapped to x = 0 and x = 1.
    pub range: [f32; 2],
    /// Colour stops, sorted by x, at least one.
    pub colour: Vec<ColourStop>,
    /// Opacity stops, sorted by x, at least one.
    pub opacity: Vec<OpacityStop>,
}

/// Why a transfer function file was refused.
#[derive(Debug, thiserror::Error)]
pub enum TfError {
    /// Not JSON of the right shape.
    #[error("not a transfer function file: {0}")]
    Json(#[from] serde_json::Error),
    /// Values out of range or no points.
    #[error("invalid transfer function: {0}")]
    Invalid(String),
}

impl Default for TransferFunction {
    fn default() -> Self {
        preset("fire").unwrap_or_else(Self::grey)
    }
}

/// Names of the built-in presets.
pub const PRESETS: [&str; 13] = [
    "grey",
    "fire",
    "cool-warm",
    "bone",
    "iso-band",
    "ct-bone",
    "ct-soft-tissue",
    "ct-lung",
    "ct-angio",
    "ct-skin",
    "mr-default",
    "mr-angio",
    "density",
];

/// A preset to replace a transfer function over `range`: the CT tables
/// keep their Hounsfield domain (so they mean the same on any CT), the
/// others take `range`.
pub fn preset_over(name: &str, range: [f32; 2]) -> Option<TransferFunction> {
    let mut t = preset(name)?;
    let hu = crate::tf::medical::medical(name)
        .is_some_and(|m| m.scale == crate::tf::medical::Scale::Hounsfield);
    if !hu {
        t.range = range;
    }
    Some(t)
}

/// A built-in preset by name (range [0, 1]; fit it to the data afterwards).
pub fn preset(name: &str) -> Option<TransferFunction> {
    let c = |x: f32, r: f32, g: f32, b: f32| ColourStop { x, rgb: [r, g, b] };
    let o = |x: f32, a: f32| OpacityStop { x, a };
    let (colour, opacity) = match name {
        "grey" => return Some(TransferFunction::grey()),
        "fire" => (
            vec![
                c(0.0, 0.0, 0.0, 0.0),
                c(0.35, 0.7, 0.05, 0.0),
                c(0.7, 1.0, 0.6, 0.0),
                c(1.0, 1.0, 1.0, 0.85),
            ],
            vec![o(0.0, 0.0), o(0.15, 0.0), o(0.6, 0.03), o(1.0, 0.12)],
        ),
        "cool-warm" => (
            vec![
                c(0.0, 0.23, 0.30, 0.75),
                c(0.5, 0.87, 0.87, 0.87),
                c(1.0, 0.71, 0.02, 0.15),
            ],
            vec![o(0.0, 0.0), o(0.2, 0.005), o(1.0, 0.1)],
        ),
        "bone" => (
            vec![
                c(0.0, 0.0, 0.0, 0.0),
                c(0.4, 0.55, 0.25, 0.15),
                c(0.7, 0.95, 0.88, 0.75),
                c(1.0, 1.0, 1.0, 1.0),
            ],
            vec![
                o(0.0, 0.0),
                o(0.35, 0.0),
                o(0.5, 0.05),
                o(0.7, 0.6),
                o(1.0, 0.9),
            ],
        ),
        "iso-band" => (
            vec![c(0.0, 0.2, 0.6, 1.0), c(1.0, 1.0, 0.9, 0.3)],
            vec![
                o(0.0, 0.0),
                o(0.45, 0.0),
                o(0.5, 0.4),
                o(0.55, 0.0),
                o(1.0, 0.0),
            ],
        ),
        other => {
            let m = crate::tf::medical::medical(other)?;
            let range = match m.scale {
                crate::tf::medical::Scale::Hounsfield => crate::tf::medical::HU_DOMAIN,
                crate::tf::medical::Scale::Relative => [0.0, 1.0],
            };
            return Some(TransferFunction {
                range,
                colour: m
                    .colour
                    .iter()
                    .map(|&(x, rgb)| c(m.normalized(x), rgb[0], rgb[1], rgb[2]))
                    .collect(),
                opacity: m
                    .opacity
                    .iter()
                    .map(|&(x, a)| o(m.normalized(x), a))
                    .collect(),
            });
        }
    };
    Some(TransferFunction {
        range: [0.0, 1.0],
        colour,
        opacity,
    })
}

impl TransferFunction {
    /// A grey ramp with a linear opacity ramp.
    pub fn grey() -> Self {
        Self {
            range: [0.0, 1.0],
            colour: vec![
                ColourStop {
                    x: 0.0,
                    rgb: [0.0; 3],
                },
                ColourStop {
                    x: 1.0,
                    rgb: [1.0; 3],
                },
            ],
            opacity: vec![
                OpacityStop { x: 0.0, a: 0.0 },
                OpacityStop { x: 1.0, a: 0.1 },
            ],
        }
    }

    /// Map the data range to [lo, hi] (kept when degenerate or not finite).
    pub fn fit_range(&mut self, lo: f32, hi: f32) {
        if lo.is_finite() && hi.is_finite() && hi > lo {
            self.range = [lo, hi];
        } else if lo.is_finite() {
            self.range = [lo, lo + 1.0];
        }
    }

    /// Normalised position of a data value.
    pub fn normalise(&self, v: f32) -> f32 {
        let w = self.range[1] - self.range[0];
        if w > 0.0 {
            (v - self.range[0]) / w
        } else {
            0.0
        }
    }

    /// Colour and opacity at normalised position `x` (clamped to [0, 1]).
    pub fn eval(&self, x: f32) -> [f32; 4] {
        let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
        let rgb = interp(
            &self.colour,
            x,
            |s| s.x,
            |s| s.rgb,
            |a, b, t| [0, 1, 2].map(|i| a[i] + (b[i] - a[i]) * t),
        )
        .unwrap_or([0.0; 3]);
        let a = interp(
            &self.opacity,
            x,
            |s| s.x,
            |s| s.a,
            |a, b, t| a + (b - a) * t,
        )
        .unwrap_or(0.0);
        [rgb[0], rgb[1], rgb[2], a]
    }

    /// An `n`-entry lookup table sampled at texel centres.
    pub fn lut(&self, n: usize) -> Vec<[f32; 4]> {
        (0..n)
            .map(|i| self.eval((i as f32 + 0.5) / n as f32))
            .collect()
    }

    /// The lookup table as RGBA8 (for slice views and screenshots).
    pub fn lut_rgba8(&self, n: usize) -> Vec<[u8; 4]> {
        self.lut(n)
            .into_iter()
            .map(|c| c.map(|x| (x * 255.0).round().clamp(0.0, 255.0) as u8))
            .collect()
    }

    /// Add a point, keeping the list sorted; returns its index.
    pub fn add(&mut self, kind: PointKind, x: f32, y: f32) -> usize {
        let x = x.clamp(0.0, 1.0);
        match kind {
            PointKind::Opacity => {
                let i = self.opacity.partition_point(|s| s.x <= x);
                self.opacity.insert(
                    i,
                    OpacityStop {
                        x,
                        a: y.clamp(0.0, 1.0),
                    },
                );
                i
            }
            PointKind::Colour => {
                let c = self.eval(x);
                let i = self.colour.partition_point(|s| s.x <= x);
                self.colour.insert(
                    i,
                    ColourStop {
                        x,
                        rgb: [c[0], c[1], c[2]],
                    },
                );
                i
            }
        }
    }

    /// Move a point, keeping it between its neighbours; returns the index
    /// (unchanged, since points cannot pass each other).
    pub fn move_point(&mut self, kind: PointKind, i: usize, x: f32, y: f32) {
        let xs: Vec<f32> = match kind {
            PointKind::Opacity => self.opacity.iter().map(|s| s.x).collect(),
            PointKind::Colour => self.colour.iter().map(|s| s.x).collect(),
        };
        if i >= xs.len() {
            return;
        }
        let lo = if i == 0 { 0.0 } else { xs[i - 1] };
        let hi = xs.get(i + 1).copied().unwrap_or(1.0);
        let x = x.clamp(lo, hi);
        match kind {
            PointKind::Opacity => {
                self.opacity[i] = OpacityStop {
                    x,
                    a: y.clamp(0.0, 1.0),
                }
            }
            PointKind::Colour => self.colour[i].x = x,
        }
    }

    /// Set the colour of a colour stop.
    pub fn set_colour(&mut self, i: usize, rgb: [f32; 3]) {
        if let Some(s) = self.colour.get_mut(i) {
            s.rgb = rgb.map(|c| c.clamp(0.0, 1.0));
        }
    }

    /// Delete a point; the last one of each kind is kept.
    pub fn delete(&mut self, kind: PointKind, i: usize) -> bool {
        match kind {
            PointKind::Opacity if self.opacity.len() > 1 && i < self.opacity.len() => {
                self.opacity.remove(i);
                true
            }
            PointKind::Colour if self.colour.len() > 1 && i < self.colour.len() => {
                self.colour.remove(i);
                true
            }
            _ => false,
        }
    }

    /// Serialise as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Parse and check JSON written by [`TransferFunction::to_json`].
    pub fn from_json(s: &str) -> Result<Self, TfError> {
        let mut tf: TransferFunction = serde_json::from_str(s)?;
        tf.validate()?;
        tf.colour.sort_by(|a, b| a.x.total_cmp(&b.x));
        tf.opacity.sort_by(|a, b| a.x.total_cmp(&b.x));
        Ok(tf)
    }

    /// Check ranges and point counts (what [`TransferFunction::from_json`]
    /// refuses); sessions use it on the function they carry.
    pub fn validate(&self) -> Result<(), TfError> {
        if self.colour.is_empty() || self.opacity.is_empty() {
            return Err(TfError::Invalid(
                "needs at least one colour and one opacity point".into(),
            ));
        }
        if !self.range.iter().all(|v| v.is_finite()) || self.range[1] <= self.range[0] {
            return Err(TfError::Invalid(format!(
                "range {:?} must be two finite values, low < high",
                self.range
            )));
        }
        let unit = |v: f32| (0.0..=1.0).contains(&v);
        let ok = self
            .colour
            .iter()
            .all(|s| unit(s.x) && s.rgb.iter().all(|&c| unit(c)))
            && self.opacity.iter().all(|s| unit(s.x) && unit(s.a));
        if !ok {
            return Err(TfError::Invalid(
                "point positions, colours and opacities must lie in [0, 1]".into(),
            ));
        }
        Ok(())
    }
}

fn interp<S, V: Copy>(
    stops: &[S],
    x: f32,
    sx: impl Fn(&S) -> f32,
    sv: impl Fn(&S) -> V,
    lerp: impl Fn(V, V, f32) -> V,
) -> Option<V> {
    let first = stops.first()?;
    let last = stops.last()?;
    if x <= sx(first) {
        return Some(sv(first));
    }
    if x >= sx(last) {
        return Some(sv(last));
    }
    let i = stops.partition_point(|s| sx(s) <= x);
    let (a, b) = (&stops[i - 1], &stops[i]);
    let w = sx(b) - sx(a);
    let t = if w > 0.0 { (x - sx(a)) / w } else { 1.0 };
    Some(lerp(sv(a), sv(b), t))
}

/// A pre-integrated table: entry `[back * n + front]` is the premultiplied
/// colour and opacity of a slab whose front sample maps to LUT index
/// `front` and back sample to `back`, assuming linear variation between
/// them (Engel et al. 2001, without self-attenuation inside the slab).
pub fn preintegrate(lut: &[[f32; 4]]) -> Vec<[f32; 4]> {
    let n = lut.len();
    // Extinction per slab from per-slab opacity, and its prefix sums.
    let tau: Vec<f32> = lut
        .iter()
        .map(|c| -(1.0 - c[3].clamp(0.0, 0.9999)).ln())
        .collect();
    let mut t_sum = vec![0f64; n + 1];
    let mut k_sum = vec![[0f64; 3]; n + 1];
    for i in 0..n {
        t_sum[i + 1] = t_sum[i] + tau[i] as f64;
        for c in 0..3 {
            k_sum[i + 1][c] = k_sum[i][c] + (lut[i][c] * tau[i]) as f64;
        }
    }
    let mut out = vec![[0f32; 4]; n * n];
    for b in 0..n {
        for f in 0..n {
            let (lo, hi) = if f <= b { (f, b + 1) } else { (b, f + 1) };
            let len = (hi - lo) as f64;
            let tau_avg = (t_sum[hi] - t_sum[lo]) / len;
            let alpha = 1.0 - (-tau_avg).exp();
            let rgb = if tau_avg > 0.0 {
                [0, 1, 2].map(|c| ((k_sum[hi][c] - k_sum[lo][c]) / len / tau_avg * alpha) as f32)
            } else {
                [0.0; 3]
            };
            out[b * n + f] = [rgb[0], rgb[1], rgb[2], alpha as f32];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eval_interpolates_and_clamps() {
        let tf = TransferFunction::grey();
        assert_eq!(tf.eval(0.5), [0.5, 0.5, 0.5, 0.05]);
        assert_eq!(tf.eval(-1.0), [0.0, 0.0, 0.0, 0.0]);
        assert_eq!(tf.eval(2.0)[3], 0.1);
        assert_eq!(tf.eval(f32::NAN)[3], 0.0);
    }

    #[test]
    fn add_move_delete_keep_order() {
        let mut tf = TransferFunction::grey();
        let i = tf.add(PointKind::Opacity, 0.5, 0.9);
        assert_eq!(i, 1);
        assert_eq!(tf.eval(0.5)[3], 0.9);
        tf.move_point(PointKind::Opacity, 1, 5.0, 2.0);
        assert_eq!(tf.opacity[1], OpacityStop { x: 1.0, a: 1.0 });
        assert!(tf.delete(PointKind::Opacity, 1));
        assert!(tf.delete(PointKind::Opacity, 0));
        assert!(!tf.delete(PointKind::Opacity, 0), "the last point stays");
        assert_eq!(tf.opacity.len(), 1);
    }

    #[test]
    fn json_round_trip_and_rejects_bad_files() {
        for name in PRESETS {
            let tf = preset(name).unwrap();
            assert_eq!(TransferFunction::from_json(&tf.to_json()).unwrap(), tf);
        }
        assert!(matches!(
            TransferFunction::from_json("{]"),
            Err(TfError::Json(_))
        ));
        let mut bad = TransferFunction::grey();
        bad.opacity[0].a = 3.0;
        assert!(matches!(
            TransferFunction::from_json(&bad.to_json()),
            Err(TfError::Invalid(_))
        ));
        let mut bad = TransferFunction::grey();
        bad.range = [1.0, 1.0];
        assert!(TransferFunction::from_json(&bad.to_json()).is_err());
    }

    #[test]
    fn preintegration_diagonal_matches_the_lut() {
        let lut = TransferFunction::grey().lut(16);
        let t = preintegrate(&lut);
        for i in 0..16 {
            let d = t[i * 16 + i];
            assert!(
                (d[3] - lut[i][3]).abs() < 1e-3,
                "{i}: {} vs {}",
                d[3],
                lut[i][3]
            );
            assert!((d[0] - lut[i][0] * lut[i][3]).abs() < 1e-3);
        }
        // Symmetric in front/back without self-attenuation.
        assert_eq!(t[3 * 16 + 9], t[9 * 16 + 3]);
    }
}
