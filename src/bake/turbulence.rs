//! Turbulence: octaves of noise at doubling frequency, summed as the
//! chapter's ps.1.4 chain sums its five noise maps.
//!
//! The chain, on textures holding t = 0.5·n + 0.5 in [0,1], with `_x2`
//! doubling a source and `_d2`/`_d4` halving/quartering the result:
//!
//! ```text
//! add_d2 r3, r3_x2, r4   r3 = (2t3 + t4)/2     = t3 + t4/2
//! add_d2 r3, r2_x2, r3   r3 = (2t2 + r3)/2     = t2 + t3/2 + t4/4
//! add_d2 r3, r1_x2, r3   r3 = (2t1 + r3)/2     = t1 + t2/2 + t3/4 + t4/8
//! add_d4 r0, r0_x2, r3   r0 = (2t0 + r3)/4     = t0/2 + t1/4 + t2/8 + t3/16 + t4/32
//! ```
//!
//! so the baked value is T = Σ_{i<octaves} t_i / 2^(i+1), octave i at
//! frequency F·2^i, in [0, 1 − 2^−octaves] (no intermediate exceeds 2, well
//! inside ps.1.4's [−8, 8] register range). RenderMan's `turbulence`
//! (weights 1, 1/2, 1/4, ...) is 2T. With `abs`, t_i = |n_i| (Perlin's 1985
//! turbulence) instead of the [0,1]-mapped noise. With `periodic`, octave i
//! wraps every F·2^i cells, so the volume tiles.

use super::noise::{to_unit, Axis, Noise};
use super::{texcoord, Field};

/// What the baked turbulence values are, for the metadata.
pub(super) const VALUES_DOC: &str =
    "T = sum_i t_i / 2^(i+1), t_i = 0.5*noise(F*2^i*s) + 0.5 (or |noise| with abs), the chapter's add_d2 chain";

/// How turbulence sums its octaves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TurbulenceParams {
    /// Lattice cells across the volume at octave 0.
    pub frequency: u32,
    /// Number of octaves (the chapter uses 5).
    pub octaves: u32,
    /// Sum |noise| instead of 0.5·noise + 0.5.
    pub abs: bool,
    /// Wrap each octave's lattice at the volume's edge.
    pub periodic: bool,
}

impl Default for TurbulenceParams {
    fn default() -> Self {
        Self {
            frequency: 4,
            octaves: 5,
            abs: false,
            periodic: true,
        }
    }
}

/// An octave's texel value from raw noise n: 0.5·n + 0.5, or |n| with `abs`.
#[inline]
fn octave_value(n: f64, abs: bool) -> f64 {
    if abs {
        n.abs().min(1.0)
    } else {
        to_unit(n)
    }
}

/// The octave values t_i at texture coordinates `s` in [0,1]³ (finite).
fn octaves(noise: &Noise, s: [f64; 3], p: &TurbulenceParams, out: &mut impl FnMut(f64)) {
    let mut f = p.frequency;
    for _ in 0..p.octaves {
        let [ax, ay, az] = s.map(|c| Axis::new(c * f as f64, f, p.periodic));
        out(octave_value(noise.at(&ax, &ay, &az), p.abs));
        f = f.saturating_mul(2);
    }
}

/// Turbulence T at texture coordinates `s` in [0,1]³ (see the module doc);
/// 0 for non-finite `s`.
pub fn turbulence(noise: &Noise, s: [f64; 3], p: &TurbulenceParams) -> f64 {
    if s.iter().any(|c| !c.is_finite()) {
        return 0.0;
    }
    let mut t = 0.0;
    let mut w = 0.5;
    octaves(noise, s, p, &mut |ti| {
        t += w * ti;
        w *= 0.5;
    });
    t
}

/// The `turbulence` kind, also the input of `marble`: the lattice lookups
/// of every octave are made once per axis.
pub(super) struct TurbulenceField {
    noise: Noise,
    tables: Vec<Vec<Axis>>,
    abs: bool,
}

impl TurbulenceField {
    pub(super) fn new(noise: Noise, n: u32, p: TurbulenceParams) -> Self {
        let mut f = p.frequency;
        let mut tables = Vec::with_capacity(p.octaves as usize);
        for _ in 0..p.octaves {
            tables.push(
                (0..n)
                    .map(|i| Axis::new(texcoord(i, n) * f as f64, f, p.periodic))
                    .collect(),
            );
            f = f.saturating_mul(2);
        }
        Self {
            noise,
            tables,
            abs: p.abs,
        }
    }

    /// Turbulence at voxel (i, j, k); equals [`turbulence`] at its texel centre.
    #[inline]
    pub(super) fn at(&self, i: u32, j: u32, k: u32) -> f64 {
        let mut t = 0.0;
        let mut w = 0.5;
        for a in &self.tables {
            let n = self
                .noise
                .at(&a[i as usize], &a[j as usize], &a[k as usize]);
            t += w * octave_value(n, self.abs);
            w *= 0.5;
        }
        t
    }
}

impl Field for TurbulenceField {
    const CHANNELS: usize = 1;
    #[inline]
    fn eval(&self, i: u32, j: u32, k: u32, out: &mut [f64; 4]) {
        out[0] = self.at(i, j, k);
    }
}

#[cfg(test)]
mod tests {
    use super::super::noise::seam_and_interior;
    use super::super::{bake, BakeOptions, Kind, TexelFormat};
    use super::*;

    /// ps.1.4 arithmetic: `_x2` source modifier, `_d2`/`_d4` instruction
    /// modifiers, registers clamped to the hardware range [−8, 8].
    fn reg(x: f64) -> f64 {
        x.clamp(-8.0, 8.0)
    }
    fn x2(r: f64) -> f64 {
        reg(2.0 * r)
    }
    fn add_d2(a: f64, b: f64) -> f64 {
        reg((a + b) / 2.0)
    }
    fn add_d4(a: f64, b: f64) -> f64 {
        reg((a + b) / 4.0)
    }

    /// The chapter's chain, step by step, on the five fetched noise texels.
    fn chapter_chain(t: [f64; 5]) -> f64 {
        let [r0, r1, r2, r3, r4] = t;
        let r3 = add_d2(x2(r3), r4);
        let r3 = add_d2(x2(r2), r3);
        let r3 = add_d2(x2(r1), r3);
        add_d4(x2(r0), r3)
    }

    #[test]
    fn formula_equals_the_ps14_chain() {
        let noise = Noise::reference();
        let p = TurbulenceParams::default();
        let mut checked = 0;
        for k in 0..12u32 {
            for j in 0..12u32 {
                for i in 0..12u32 {
                    let s = [i, j, k].map(|a| (a as f64 + 0.5) / 12.0);
                    let mut t = [0.0; 5];
                    let mut o = 0;
                    octaves(&noise, s, &p, &mut |ti| {
                        t[o] = ti;
                        o += 1;
                    });
                    assert_eq!(o, 5);
                    let chain = chapter_chain(t);
                    assert!((turbulence(&noise, s, &p) - chain).abs() < 1e-15);
                    // And the chain is the weighted sum its comment states.
                    let stated = t[0] / 2.0 + t[1] / 4.0 + t[2] / 8.0 + t[3] / 16.0 + t[4] / 32.0;
                    assert!((chain - stated).abs() < 1e-15);
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 12 * 12 * 12);
        // The extremes: all-ones texels give 31/32, all-zeros 0.
        assert_eq!(chapter_chain([1.0; 5]), 31.0 / 32.0);
        assert_eq!(chapter_chain([0.0; 5]), 0.0);
    }

    #[test]
    fn octaves_double_in_frequency() {
        let noise = Noise::reference();
        let s = [0.3, 0.61, 0.17];
        let p = TurbulenceParams {
            octaves: 3,
            ..Default::default()
        };
        let by_hand: f64 = (0..3)
            .map(|i| {
                let f = 4u32 << i;
                let [x, y, z] = s.map(|c| c * f as f64);
                (0.5 * noise.periodic(x, y, z, f) + 0.5) / (2u32 << i) as f64
            })
            .sum();
        assert!((turbulence(&noise, s, &p) - by_hand).abs() < 1e-15);
        let a = TurbulenceParams { abs: true, ..p };
        let by_hand: f64 = (0..3)
            .map(|i| {
                let f = 4u32 << i;
                let [x, y, z] = s.map(|c| c * f as f64);
                noise.periodic(x, y, z, f).abs() / (2u32 << i) as f64
            })
            .sum();
        assert!((turbulence(&noise, s, &a) - by_hand).abs() < 1e-15);
    }

    #[test]
    fn field_equals_the_function_exactly() {
        let n = 20;
        for abs in [false, true] {
            for periodic in [false, true] {
                let p = TurbulenceParams {
                    frequency: 3,
                    octaves: 4,
                    abs,
                    periodic,
                };
                let noise = Noise::seeded(5);
                let f = TurbulenceField::new(noise.clone(), n, p);
                for k in 0..n {
                    for j in 0..n {
                        for i in 0..n {
                            let s = [i, j, k].map(|a| texcoord(a, n));
                            assert_eq!(f.at(i, j, k), turbulence(&noise, s, &p));
                        }
                    }
                }
            }
        }
        assert_eq!(
            turbulence(
                &Noise::reference(),
                [f64::NAN, 0.0, 0.0],
                &Default::default()
            ),
            0.0
        );
    }

    #[test]
    fn turbulence_tiles() {
        for abs in [false, true] {
            let opts = BakeOptions {
                size: Some(48),
                format: Some(TexelFormat::R32f),
                abs,
                ..Default::default()
            };
            let v = bake(Kind::Turbulence, &opts, None).unwrap();
            let (seam, inner) = seam_and_interior(&v);
            let ratio = seam / inner;
            assert!(
                (1.0 / 1.5..1.5).contains(&ratio),
                "abs {abs}: seam {seam} interior {inner}"
            );
            let st = &v.stats()[0];
            assert!(st.min >= 0.0 && st.max <= 31.0 / 32.0);
        }
    }
}
