//! Perlin's improved noise (SIGGRAPH 2002), in f64, with his reference
//! permutation, plus a periodic variant whose lattice wraps so a baked
//! texture tiles under repeat addressing.
//!
//! The baked `noise` kind stores v = 0.5·n + 0.5. Improved noise does not
//! reach ±1 in practice (|n| stays below about 0.97; its standard deviation
//! is about 0.27), so v fills roughly [0.02, 0.98]; it is clamped to [0,1]
//! all the same, so no format can overflow.

use super::{texcoord, Field};

/// Perlin's reference permutation of 0..=255.
pub const PERMUTATION: [u8; 256] = [
    151, 160, 137, 91, 90, 15, 131, 13, 201, 95, 96, 53, 194, 233, 7, 225, 140, 36, 103, 30, 69,
    142, 8, 99, 37, 240, 21, 10, 23, 190, 6, 148, 247, 120, 234, 75, 0, 26, 197, 62, 94, 252, 219,
    203, 117, 35, 11, 32, 57, 177, 33, 88, 237, 149, 56, 87, 174, 20, 125, 136, 171, 168, 68, 175,
    74, 165, 71, 134, 139, 48, 27, 166, 77, 146, 158, 231, 83, 111, 229, 122, 60, 211, 133, 230,
    220, 105, 92, 41, 55, 46, 245, 40, 244, 102, 143, 54, 65, 25, 63, 161, 1, 216, 80, 73, 209, 76,
    132, 187, 208, 89, 18, 169, 200, 196, 135, 130, 116, 188, 159, 86, 164, 100, 109, 198, 173,
    186, 3, 64, 52, 217, 226, 250, 124, 123, 5, 202, 38, 147, 118, 126, 255, 82, 85, 212, 207, 206,
    59, 227, 47, 16, 58, 17, 182, 189, 28, 42, 223, 183, 170, 213, 119, 248, 152, 2, 44, 154, 163,
    70, 221, 153, 101, 155, 167, 43, 172, 9, 129, 22, 39, 253, 19, 98, 108, 110, 79, 113, 224, 232,
    178, 185, 112, 104, 218, 246, 97, 228, 251, 34, 242, 193, 238, 210, 144, 12, 191, 179, 162,
    241, 81, 51, 145, 235, 249, 14, 239, 107, 49, 192, 214, 31, 181, 199, 106, 157, 184, 84, 204,
    176, 115, 121, 50, 45, 127, 4, 150, 254, 138, 236, 205, 93, 222, 114, 67, 29, 24, 72, 243, 141,
    128, 195, 78, 66, 215, 61, 156, 180,
];

/// Improved noise with a given permutation.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Noise {
    perm: [u8; 256],
}

/// Perlin's quintic fade curve 6t⁵ − 15t⁴ + 10t³.
#[inline]
pub fn fade(t: f64) -> f64 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

#[inline]
fn lerp(t: f64, a: f64, b: f64) -> f64 {
    a + t * (b - a)
}

/// The reference gradient: the low 4 bits of the hash pick one of the 12
/// cube-edge directions (four repeated). Kept as the reference for
/// [`GRADIENTS`], which the noise uses (no unpredictable branches).
#[cfg(test)]
fn grad_reference(hash: u8, x: f64, y: f64, z: f64) -> f64 {
    let h = hash & 15;
    let u = if h < 8 { x } else { y };
    let v = if h < 4 {
        y
    } else if h == 12 || h == 14 {
        x
    } else {
        z
    };
    (if h & 1 == 0 { u } else { -u }) + (if h & 2 == 0 { v } else { -v })
}

/// The reference gradient's 16 directions, by hash & 15.
const GRADIENTS: [[f64; 3]; 16] = [
    [1.0, 1.0, 0.0],
    [-1.0, 1.0, 0.0],
    [1.0, -1.0, 0.0],
    [-1.0, -1.0, 0.0],
    [1.0, 0.0, 1.0],
    [-1.0, 0.0, 1.0],
    [1.0, 0.0, -1.0],
    [-1.0, 0.0, -1.0],
    [0.0, 1.0, 1.0],
    [0.0, -1.0, 1.0],
    [0.0, 1.0, -1.0],
    [0.0, -1.0, -1.0],
    [1.0, 1.0, 0.0],
    [0.0, -1.0, 1.0],
    [-1.0, 1.0, 0.0],
    [0.0, -1.0, -1.0],
];

/// The gradient's dot product with (x, y, z): the same sums as the
/// reference's `u ± v` (multiplying by ±1 and adding a zero are exact).
#[inline]
fn grad(hash: u8, x: f64, y: f64, z: f64) -> f64 {
    let g = GRADIENTS[(hash & 15) as usize];
    g[0] * x + g[1] * y + g[2] * z
}

/// Map noise in [−1,1] to a texture value: 0.5·n + 0.5, clamped to [0,1].
#[inline]
pub fn to_unit(n: f64) -> f64 {
    (0.5 * n + 0.5).clamp(0.0, 1.0)
}

impl Noise {
    /// Perlin's reference permutation.
    pub fn reference() -> Self {
        Self { perm: PERMUTATION }
    }

    /// The reference permutation shuffled by a Fisher-Yates pass driven by
    /// SplitMix64 from `seed`: the same seed gives the same noise on every
    /// platform.
    pub fn seeded(seed: u64) -> Self {
        let mut perm = PERMUTATION;
        let mut state = seed;
        let mut next = || {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        };
        for i in (1..256usize).rev() {
            let j = (next() % (i as u64 + 1)) as usize;
            perm.swap(i, j);
        }
        Self { perm }
    }

    /// The permutation in use.
    pub fn permutation(&self) -> &[u8; 256] {
        &self.perm
    }

    /// Noise at a point given by its three axis lookups.
    #[inline]
    pub fn at(&self, ax: &Axis, ay: &Axis, az: &Axis) -> f64 {
        let p = &self.perm;
        let h = |i: usize| p[i & 255] as usize;
        // Perlin's A = p[X] + Y, AA = p[A] + Z, ... with the lattice
        // neighbours taken from the axis lookups (wrapped or not).
        let (hx0, hx1) = (h(ax.c0), h(ax.c1));
        let (a0, a1) = (h(hx0 + ay.c0), h(hx0 + ay.c1));
        let (b0, b1) = (h(hx1 + ay.c0), h(hx1 + ay.c1));
        let g = |hash: usize, dx, dy, dz| grad(p[hash & 255], dx, dy, dz);
        let (x, y, z) = (ax.f, ay.f, az.f);
        let (x1, y1, z1) = (x - 1.0, y - 1.0, z - 1.0);
        lerp(
            az.u,
            lerp(
                ay.u,
                lerp(ax.u, g(a0 + az.c0, x, y, z), g(b0 + az.c0, x1, y, z)),
                lerp(ax.u, g(a1 + az.c0, x, y1, z), g(b1 + az.c0, x1, y1, z)),
            ),
            lerp(
                ay.u,
                lerp(ax.u, g(a0 + az.c1, x, y, z1), g(b0 + az.c1, x1, y, z1)),
                lerp(ax.u, g(a1 + az.c1, x, y1, z1), g(b1 + az.c1, x1, y1, z1)),
            ),
        )
    }

    /// Improved noise at (x, y, z), as Perlin's reference code computes it
    /// (its lattice repeats every 256 cells). Non-finite input gives 0.
    pub fn noise(&self, x: f64, y: f64, z: f64) -> f64 {
        if !(x.is_finite() && y.is_finite() && z.is_finite()) {
            return 0.0;
        }
        self.at(&Axis::plain(x), &Axis::plain(y), &Axis::plain(z))
    }

    /// Improved noise whose lattice wraps every `period` cells on each axis:
    /// noise(x + period, y, z) = noise(x, y, z). At period 256 it equals
    /// [`Noise::noise`]. A period of 0 is taken as 1.
    pub fn periodic(&self, x: f64, y: f64, z: f64, period: u32) -> f64 {
        if !(x.is_finite() && y.is_finite() && z.is_finite()) {
            return 0.0;
        }
        self.at(
            &Axis::periodic(x, period),
            &Axis::periodic(y, period),
            &Axis::periodic(z, period),
        )
    }
}

/// Where a coordinate falls on the lattice: the two lattice indices around
/// it (after wrapping), its fraction in the cell and the faded fraction.
/// Computed once per texel column, so a bake does it n times per axis, not
/// n³ times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    c0: usize,
    c1: usize,
    f: f64,
    u: f64,
}

impl Axis {
    /// The reference lattice (indices mod 256). `x` must be finite.
    #[inline]
    pub fn plain(x: f64) -> Axis {
        let fl = x.floor();
        let i = fl as i64;
        Axis {
            c0: (i & 255) as usize,
            c1: ((i + 1) & 255) as usize,
            f: x - fl,
            u: fade(x - fl),
        }
    }

    /// A lattice wrapping every `period` cells (0 is taken as 1). `x` must
    /// be finite.
    #[inline]
    pub fn periodic(x: f64, period: u32) -> Axis {
        let p = period.max(1) as i64;
        let fl = x.floor();
        let i = (fl as i64).rem_euclid(p);
        Axis {
            c0: i as usize,
            c1: ((i + 1) % p) as usize,
            f: x - fl,
            u: fade(x - fl),
        }
    }

    /// `plain` or `periodic`, by flag.
    #[inline]
    pub fn new(x: f64, period: u32, periodic: bool) -> Axis {
        if periodic {
            Axis::periodic(x, period)
        } else {
            Axis::plain(x)
        }
    }
}

/// The `noise` kind: one octave at `frequency` cells across the volume.
pub(super) struct NoiseField {
    noise: Noise,
    axis: Vec<Axis>,
}

impl NoiseField {
    pub(super) fn new(noise: Noise, n: u32, frequency: u32, periodic: bool) -> Self {
        let axis = (0..n)
            .map(|i| Axis::new(texcoord(i, n) * frequency as f64, frequency, periodic))
            .collect();
        Self { noise, axis }
    }
}

impl Field for NoiseField {
    const CHANNELS: usize = 1;
    #[inline]
    fn eval(&self, i: u32, j: u32, k: u32, out: &mut [f64; 4]) {
        let a = &self.axis;
        out[0] = to_unit(
            self.noise
                .at(&a[i as usize], &a[j as usize], &a[k as usize]),
        );
    }
}

/// Mean |difference| across the wrap (texel n−1 against texel 0 along each
/// axis) and between interior neighbours, of channel 0 of a cube.
#[cfg(test)]
pub(super) fn seam_and_interior(v: &crate::volume::Volume) -> (f64, f64) {
    let n = v.dims().w;
    let (mut seam, mut ns, mut inner, mut ni) = (0.0, 0u64, 0.0, 0u64);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let a = v.value(i, j, k, 0) as f64;
                for axis in 0..3 {
                    let mut q = [i, j, k];
                    q[axis] = (q[axis] + 1) % n;
                    let b = v.value(q[0], q[1], q[2], 0) as f64;
                    if q[axis] == 0 {
                        seam += (a - b).abs();
                        ns += 1;
                    } else {
                        inner += (a - b).abs();
                        ni += 1;
                    }
                }
            }
        }
    }
    (seam / ns as f64, inner / ni as f64)
}

#[cfg(test)]
// Perlin's published test point is x = 3.14, not π.
#[allow(clippy::approx_constant)]
mod tests {
    use super::super::{bake, BakeOptions, Kind, TexelFormat};
    use super::*;

    #[test]
    fn reference_values() {
        let n = Noise::reference();
        assert!((n.noise(3.14, 42.0, 7.0) - 0.13691995878400012).abs() < 1e-15);
        assert!((n.noise(-4.2, 10.0, 6.0) - 0.14208000000000043).abs() < 1e-15);
        assert_eq!(fade(0.75), 0.896484375);
        assert_eq!(fade(0.0), 0.0);
        assert_eq!(fade(1.0), 1.0);
        // Zero at every lattice point.
        assert_eq!(n.noise(5.0, -3.0, 200.0), 0.0);
        assert_eq!(n.noise(f64::NAN, 0.5, 0.5), 0.0);
    }

    #[test]
    fn gradient_table_is_the_reference_gradient() {
        for h in 0..=255u8 {
            for &(x, y, z) in &[(0.3, -0.7, 0.11), (-0.9, 0.25, 0.6), (0.0, 1.0, -1.0)] {
                assert_eq!(grad(h, x, y, z), grad_reference(h, x, y, z), "hash {h}");
            }
        }
    }

    #[test]
    fn reference_permutation_is_a_permutation() {
        let mut seen = [false; 256];
        for &p in &PERMUTATION {
            seen[p as usize] = true;
        }
        assert!(seen.iter().all(|&s| s));
        assert_eq!(PERMUTATION[0], 151);
        assert_eq!(PERMUTATION[255], 180);
    }

    #[test]
    fn periodic_wraps_and_equals_reference_at_256() {
        let n = Noise::reference();
        for &(x, y, z) in &[(0.3, 1.7, 2.2), (3.14, 42.0, 7.0), (-4.2, 10.0, 6.0)] {
            let a = n.periodic(x, y, z, 4);
            assert!((a - n.periodic(x + 4.0, y, z, 4)).abs() < 1e-12);
            assert!((a - n.periodic(x, y - 8.0, z + 4.0, 4)).abs() < 1e-12);
            assert_eq!(n.periodic(x, y, z, 256), n.noise(x, y, z));
        }
        // The plain reference does not wrap at 4.
        assert!((n.noise(0.3, 1.7, 2.2) - n.noise(4.3, 1.7, 2.2)).abs() > 1e-3);
    }

    #[test]
    fn seeds_shuffle_deterministically() {
        let a = Noise::seeded(7);
        assert_eq!(a, Noise::seeded(7));
        assert_ne!(a, Noise::seeded(8));
        assert_ne!(a, Noise::reference());
        let mut seen = [false; 256];
        for &p in a.permutation() {
            seen[p as usize] = true;
        }
        assert!(seen.iter().all(|&s| s));
        assert_ne!(
            a.noise(3.14, 42.0, 7.0),
            Noise::reference().noise(3.14, 42.0, 7.0)
        );
    }

    #[test]
    fn baked_noise_is_the_mapped_function() {
        let opts = BakeOptions {
            size: Some(16),
            format: Some(TexelFormat::R32f),
            ..Default::default()
        };
        let v = bake(Kind::Noise, &opts, None).unwrap();
        let n = Noise::reference();
        // Texel (3, 9, 14) of 16 at frequency 4: s = (i + 0.5)/16, x = 4s.
        let p = [3.0, 9.0, 14.0].map(|i: f64| (i + 0.5) / 16.0 * 4.0);
        let want = 0.5 * n.periodic(p[0], p[1], p[2], 4) + 0.5;
        assert!((v.value(3, 9, 14, 0) as f64 - want).abs() < 1e-7);
        let st = &v.stats()[0];
        assert!(st.min > 0.0 && st.max < 1.0 && (st.mean - 0.5).abs() < 0.1);
    }

    #[test]
    fn periodic_noise_tiles_and_plain_noise_does_not() {
        let bake_noise = |periodic| {
            let opts = BakeOptions {
                size: Some(48),
                format: Some(TexelFormat::R32f),
                periodic,
                ..Default::default()
            };
            bake(Kind::Noise, &opts, None).unwrap()
        };
        let (seam, inner) = seam_and_interior(&bake_noise(true));
        let ratio = seam / inner;
        assert!((1.0 / 1.5..1.5).contains(&ratio), "periodic ratio {ratio}");
        // The same measure catches a seam: without wrapping, opposite faces
        // are unrelated.
        let (seam, inner) = seam_and_interior(&bake_noise(false));
        assert!(seam / inner > 2.0, "plain ratio {}", seam / inner);
    }
}
