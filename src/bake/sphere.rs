//! The chapter's point-light attenuation field: the "Complete Sphere" and
//! the "Sphere Octant" meant for mirror-once addressing.
//!
//! At r8 the bytes are the chapter's loop's, exactly: coordinates start at
//! −1 + 1/N (octant: 1/(2N)) and grow by `+= 2/N` (octant: `1/N`) in f32,
//! d² = x·x + y·y + z·z in f32, and the byte is `(unsigned char)(255 ·
//! (1 − d²))`, truncated, or 0 where d² > 1. The chapter's array is
//! `volume[ii][jj][kk]` with kk (z) fastest; ours is x fastest, so its
//! `volume[ii][jj][kk]` is our voxel (i = ii, j = jj, k = kk).
//!
//! At other formats the value is 1 − d² in f64 at the exact texel centres,
//! without the 255 scaling or truncation.

use super::{centre, fill_slices, Field, Progress};

/// The f32 coordinates the chapter's loop visits on one axis: `start`, then
/// `+= step` each iteration, accumulated in f32 as the C code does.
pub fn chapter_coordinates(n: u32, octant: bool) -> Vec<f32> {
    let nf = n as f32;
    let (mut x, step) = if octant {
        (1.0f32 / (2.0 * nf), 1.0f32 / nf)
    } else {
        (-1.0f32 + 1.0f32 / nf, 2.0f32 / nf)
    };
    let mut v = Vec::with_capacity(n as usize);
    for _ in 0..n {
        v.push(x);
        x += step;
    }
    v
}

/// The chapter's byte for f32 coordinates.
#[inline]
fn chapter_byte(x: f32, y: f32, z: f32) -> u8 {
    let dist = x * x + y * y + z * z;
    if dist > 1.0f32 {
        0
    } else {
        // A C cast from float to unsigned char truncates toward zero; the
        // value is in [0, 255] here.
        (255.0f32 * (1.0f32 - dist)) as u8
    }
}

/// The r8 volume, x fastest.
pub(super) fn chapter_bytes(n: u32, octant: bool, progress: Progress) -> Vec<u8> {
    let c = chapter_coordinates(n, octant);
    fill_slices(n, 1, progress, |k, slice: &mut [u8]| {
        let z = c[k as usize];
        for (j, row) in slice.chunks_exact_mut(n as usize).enumerate() {
            let y = c[j];
            for (v, &x) in row.iter_mut().zip(&c) {
                *v = chapter_byte(x, y, z);
            }
        }
    })
}

/// 1 − d² at exact texel centres, for float and 16-bit formats.
pub(super) struct SphereField {
    coords: Vec<f64>,
}

impl SphereField {
    pub(super) fn new(n: u32, octant: bool) -> Self {
        let coords = (0..n)
            .map(|i| {
                if octant {
                    (2 * i + 1) as f64 / (2 * n) as f64
                } else {
                    centre(i, n)
                }
            })
            .collect();
        Self { coords }
    }
}

impl Field for SphereField {
    const CHANNELS: usize = 1;
    #[inline]
    fn eval(&self, i: u32, j: u32, k: u32, out: &mut [f64; 4]) {
        let [x, y, z] = [i, j, k].map(|a| self.coords[a as usize]);
        let d2 = x * x + y * y + z * z;
        out[0] = if d2 > 1.0 { 0.0 } else { 1.0 - d2 };
    }
}

#[cfg(test)]
mod tests {
    use super::super::{bake, BakeOptions, Kind, TexelFormat};
    use super::*;
    use crate::volume::Samples;

    const VOLUME_SIZE: usize = 32;

    /// The chapter's "Complete Sphere" loop, literally: a C array
    /// `volume[ii][jj][kk]` flattened with kk fastest.
    fn chapter_complete_sphere() -> Vec<u8> {
        let mut volume = vec![0u8; VOLUME_SIZE * VOLUME_SIZE * VOLUME_SIZE];
        let at = |ii: usize, jj: usize, kk: usize| (ii * VOLUME_SIZE + jj) * VOLUME_SIZE + kk;
        let mut x: f32 = -1.0f32 + 1.0f32 / 32.0f32;
        for ii in 0..VOLUME_SIZE {
            let mut y: f32 = -1.0f32 + 1.0f32 / 32.0f32;
            for jj in 0..VOLUME_SIZE {
                let mut z: f32 = -1.0f32 + 1.0f32 / 32.0f32;
                for kk in 0..VOLUME_SIZE {
                    let dist: f32 = x * x + y * y + z * z;
                    if dist > 1.0f32 {
                        volume[at(ii, jj, kk)] = 0;
                    } else {
                        volume[at(ii, jj, kk)] = (255.0f32 * (1.0f32 - dist)) as u8;
                    }
                    z += 1.0f32 / 16.0f32;
                }
                y += 1.0f32 / 16.0f32;
            }
            x += 1.0f32 / 16.0f32;
        }
        volume
    }

    /// The chapter's "Sphere Octant" loop, literally (VOLUME_SIZE 16).
    fn chapter_octant() -> Vec<u8> {
        const N: usize = 16;
        let mut volume = vec![0u8; N * N * N];
        let mut x: f32 = 1.0f32 / 32.0f32;
        for ii in 0..N {
            let mut y: f32 = 1.0f32 / 32.0f32;
            for jj in 0..N {
                let mut z: f32 = 1.0f32 / 32.0f32;
                for kk in 0..N {
                    let dist: f32 = x * x + y * y + z * z;
                    volume[(ii * N + jj) * N + kk] = if dist > 1.0f32 {
                        0
                    } else {
                        (255.0f32 * (1.0f32 - dist)) as u8
                    };
                    z += 1.0f32 / 16.0f32;
                }
                y += 1.0f32 / 16.0f32;
            }
            x += 1.0f32 / 16.0f32;
        }
        volume
    }

    fn bytes(kind: Kind, opts: &BakeOptions) -> Vec<u8> {
        match bake(kind, opts, None).unwrap().levels.remove(0) {
            Samples::U8(v) => v.into_vec(),
            other => panic!("expected u8, got {:?}", other.sample_type()),
        }
    }

    #[test]
    fn sphere_is_the_chapters_bytes() {
        let chapter = chapter_complete_sphere();
        let ours = bytes(Kind::Sphere, &BakeOptions::default());
        assert_eq!(ours.len(), 32 * 32 * 32);
        let n = VOLUME_SIZE;
        for ii in 0..n {
            for jj in 0..n {
                for kk in 0..n {
                    // Chapter: volume[ii][jj][kk], kk fastest. Ours: x = ii
                    // fastest, so voxel (i=ii, j=jj, k=kk) is at (kk*n+jj)*n+ii.
                    assert_eq!(
                        ours[(kk * n + jj) * n + ii],
                        chapter[(ii * n + jj) * n + kk],
                        "voxel ({ii},{jj},{kk})"
                    );
                }
            }
        }
        // Hand values: the eight centre voxels have d² = 3/1024, so
        // 255·(1 − 3/1024) = 254.25 truncates to 254; the corners are outside.
        assert_eq!(ours[(16 * n + 16) * n + 16], 254);
        assert_eq!(ours[(15 * n + 15) * n + 15], 254);
        assert_eq!(ours[0], 0);
        // x = 31/32, y = z = 1/32: d² = 963/1024, 255·61/1024 = 15.19...,
        // truncated to 15.
        assert_eq!(ours[(16 * n + 16) * n + 31], 15);
    }

    #[test]
    fn octant_is_the_chapters_bytes() {
        let chapter = chapter_octant();
        let ours = bytes(Kind::SphereOctant, &BakeOptions::default());
        let n = 16;
        for ii in 0..n {
            for jj in 0..n {
                for kk in 0..n {
                    assert_eq!(
                        ours[(kk * n + jj) * n + ii],
                        chapter[(ii * n + jj) * n + kk]
                    );
                }
            }
        }
    }

    /// Mirror-once addressing: a coordinate u in [−1,1] reads |u|, clamped
    /// to [0,1]; nearest filtering takes texel floor(|u|·M) of M.
    fn mirror_once_texel(u: f64, m: usize) -> usize {
        let a = u.abs().min(1.0);
        ((a * m as f64) as usize).min(m - 1)
    }

    #[test]
    fn mirrored_octant_reproduces_the_sphere() {
        let sphere = bytes(Kind::Sphere, &BakeOptions::default());
        let octant = bytes(Kind::SphereOctant, &BakeOptions::default());
        let (n, m) = (32usize, 16usize);
        let mut inside = 0;
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let [a, b, c] = [i, j, k].map(|t| mirror_once_texel(centre(t as u32, 32), m));
                    let s = sphere[(k * n + j) * n + i];
                    assert_eq!(s, octant[(c * m + b) * m + a], "voxel ({i},{j},{k})");
                    inside += (s > 0) as usize;
                }
            }
        }
        // Not vacuous: about π/6 of the voxels are inside the ball.
        assert!(inside > 15000, "{inside}");
        // The mirror maps i and 31 − i to the same octant texel.
        assert_eq!(mirror_once_texel(centre(0, 32), 16), 15);
        assert_eq!(mirror_once_texel(centre(15, 32), 16), 0);
        assert_eq!(mirror_once_texel(centre(16, 32), 16), 0);
        assert_eq!(mirror_once_texel(centre(31, 32), 16), 15);
    }

    #[test]
    fn float_formats_hold_one_minus_d_squared_untruncated() {
        let opts = BakeOptions {
            format: Some(TexelFormat::R32f),
            ..Default::default()
        };
        let v = bake(Kind::Sphere, &opts, None).unwrap();
        let want = 1.0 - 3.0 / 1024.0;
        assert_eq!(v.value(16, 16, 16, 0), want as f32);
        assert_eq!(v.value(0, 0, 0, 0), 0.0);
        let o = bake(
            Kind::SphereOctant,
            &BakeOptions {
                format: Some(TexelFormat::R32f),
                ..Default::default()
            },
            None,
        )
        .unwrap();
        assert_eq!(o.value(0, 0, 0, 0), want as f32);
        // The 8-bit version differs from 255·value by the truncation only.
        let b = bytes(Kind::Sphere, &BakeOptions::default());
        for k in 0..32 {
            for j in 0..32 {
                for i in 0..32 {
                    let f = v.value(i, j, k, 0) as f64 * 255.0;
                    let byte = b[((k * 32 + j) * 32 + i) as usize] as f64;
                    assert!(f - byte >= -1e-3 && f - byte < 1.0 + 1e-3, "{f} {byte}");
                }
            }
        }
    }

    #[test]
    fn coordinates_accumulate_like_the_loop() {
        let c = chapter_coordinates(32, false);
        assert_eq!(c[0], -1.0 + 1.0 / 32.0);
        assert_eq!(c[31], 1.0 - 1.0 / 32.0);
        let o = chapter_coordinates(16, true);
        assert_eq!(o[0], 1.0 / 32.0);
        assert_eq!(o[15], 31.0 / 32.0);
        // At a size whose step is inexact in f32, the accumulation drifts
        // from the exact centre, as the chapter's loop would.
        let c = chapter_coordinates(100, false);
        let exact = centre(99, 100) as f32;
        assert_ne!(c[99], exact);
        assert!((c[99] - exact).abs() < 1e-5);
    }
}
