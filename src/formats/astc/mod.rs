//! An ASTC decoder for 2D and 3D block footprints, LDR and HDR, written
//! from the Khronos Data Format Specification 1.3, chapter 23. No
//! maintained Rust crate decodes 3D footprints (astc-decode and
//! texture2ddecoder are 2D and LDR only), and KTX2 volumes use them; the
//! decoder is checked against ARM's astcenc (see tests/astc.rs).
//!
//! LDR blocks decode to RGBA8 with the spec's unorm8 rounding: endpoints
//! widened to 16 bits (by replication, or `e << 8 | 0x80` for sRGB, whose
//! codes are kept), interpolated, and the top 8 bits taken. HDR formats
//! decode to RGBA16F. Error blocks are magenta (LDR) or NaN (HDR), as the spec
//! says a decoder shows them.

mod block;
mod endpoints;
mod ise;
#[cfg(test)]
mod tests;

use crate::volume::{Dims, Samples};
use block::decode_block;
use half::f16;
use rayon::prelude::*;

/// The 2D block footprints ASTC defines, in Vulkan's (and the spec's) order.
pub const FOOTPRINTS_2D: [[u32; 3]; 14] = [
    [4, 4, 1],
    [5, 4, 1],
    [5, 5, 1],
    [6, 5, 1],
    [6, 6, 1],
    [8, 5, 1],
    [8, 6, 1],
    [8, 8, 1],
    [10, 5, 1],
    [10, 6, 1],
    [10, 8, 1],
    [10, 10, 1],
    [12, 10, 1],
    [12, 12, 1],
];

/// The 3D block footprints, in the same order.
pub const FOOTPRINTS_3D: [[u32; 3]; 10] = [
    [3, 3, 3],
    [4, 3, 3],
    [4, 4, 3],
    [4, 4, 4],
    [5, 4, 4],
    [5, 5, 4],
    [5, 5, 5],
    [6, 5, 5],
    [6, 6, 5],
    [6, 6, 6],
];

/// An ASTC block footprint and profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Footprint {
    /// Texels per block along x, y, z (z is 1 for 2D blocks).
    pub block: [u32; 3],
    /// The format is an sRGB one (LDR only).
    pub srgb: bool,
    /// The format is an HDR (SFLOAT) one.
    pub hdr: bool,
}

impl Footprint {
    /// Blocks along each axis for an image of `dims`.
    pub fn blocks(&self, dims: Dims) -> [u64; 3] {
        let d = dims.to_array();
        [0, 1, 2].map(|a| (d[a] as u64).div_ceil(self.block[a] as u64))
    }

    /// Bytes of one level of `dims` (16 a block), or None on overflow.
    pub fn level_bytes(&self, dims: Dims) -> Option<u64> {
        let b = self.blocks(dims);
        b[0].checked_mul(b[1])?.checked_mul(b[2])?.checked_mul(16)
    }

    /// "ASTC 6x6x6" and the like.
    pub fn name(&self) -> String {
        let [x, y, z] = self.block;
        let size = if z > 1 {
            format!("{x}x{y}x{z}")
        } else {
            format!("{x}x{y}")
        };
        let kind = if self.hdr {
            " HDR"
        } else if self.srgb {
            " sRGB"
        } else {
            ""
        };
        format!("ASTC {size}{kind}")
    }
}

/// One decoded texel: 8-bit codes (LDR) or half floats (HDR).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Texel {
    Ldr([u8; 4]),
    Hdr([u16; 4]),
}

/// Decode one level; `bytes` must hold [`Footprint::level_bytes`] bytes.
/// LDR gives `Samples::U8` RGBA, HDR `Samples::F16` RGBA, x fastest.
pub fn decode(f: Footprint, bytes: &[u8], dims: Dims) -> Samples {
    let [bx, by, bz] = f.blocks(dims).map(|n| n as usize);
    let (w, h) = (dims.w as usize, dims.h as usize);
    let slab = w * h * 4;
    let [fx, fy, fz] = f.block.map(|n| n as usize);
    // One z row of blocks at a time, rows in parallel.
    let rows: Vec<Vec<Texel>> = (0..bz)
        .into_par_iter()
        .map(|kz| {
            let depth = fz.min(dims.d as usize - kz * fz);
            let fill = if f.hdr {
                Texel::Hdr([0; 4])
            } else {
                Texel::Ldr([0; 4])
            };
            let mut out = vec![fill; w * h * depth];
            let mut texels = Vec::new();
            for ky in 0..by {
                for kx in 0..bx {
                    let i = (kz * by + ky) * bx + kx;
                    let b: [u8; 16] = bytes[i * 16..i * 16 + 16].try_into().unwrap_or([0; 16]);
                    decode_block(f, u128::from_le_bytes(b), &mut texels);
                    for z in 0..depth {
                        for y in 0..fy.min(h - ky * fy) {
                            for x in 0..fx.min(w - kx * fx) {
                                let t = texels[(z * fy + y) * fx + x];
                                out[(z * h + ky * fy + y) * w + kx * fx + x] = t;
                            }
                        }
                    }
                }
            }
            out
        })
        .collect();
    let n = slab * dims.d as usize;
    if f.hdr {
        let mut v = Vec::with_capacity(n);
        for t in rows.iter().flatten() {
            if let Texel::Hdr(c) = t {
                v.extend(c.iter().map(|&b| f16::from_bits(b)));
            }
        }
        Samples::F16(v.into())
    } else {
        let mut v = Vec::with_capacity(n);
        for t in rows.iter().flatten() {
            if let Texel::Ldr(c) = t {
                v.extend_from_slice(c);
            }
        }
        Samples::U8(v.into())
    }
}

/// The weight grid of a block mode: (x, y, z weights, dual plane, quant).
fn block_mode(mode: u32, three_d: bool) -> Option<([u32; 3], bool, usize)> {
    let a = (mode >> 5) & 3;
    let mut h = (mode >> 9) & 1;
    let mut d = (mode >> 10) & 1;
    let mut base = (mode >> 4) & 1;
    let dims: [u32; 3];
    if !three_d {
        if mode & 3 != 0 {
            base |= (mode & 3) << 1;
            let b = (mode >> 7) & 3;
            dims = match (mode >> 2) & 3 {
                0 => [b + 4, a + 2, 1],
                1 => [b + 8, a + 2, 1],
                2 => [a + 2, b + 8, 1],
                _ => {
                    let b = b & 1;
                    if mode & 0x100 != 0 {
                        [b + 2, a + 2, 1]
                    } else {
                        [a + 2, b + 6, 1]
                    }
                }
            };
        } else {
            base |= ((mode >> 2) & 3) << 1;
            if (mode >> 2) & 3 == 0 {
                return None;
            }
            let b = (mode >> 9) & 3;
            dims = match (mode >> 7) & 3 {
                0 => [12, a + 2, 1],
                1 => [a + 2, 12, 1],
                2 => {
                    d = 0;
                    h = 0;
                    [a + 6, b + 6, 1]
                }
                _ => match (mode >> 5) & 3 {
                    0 => [6, 10, 1],
                    1 => [10, 6, 1],
                    _ => return None,
                },
            };
        }
    } else if mode & 3 != 0 {
        base |= (mode & 3) << 1;
        let b = (mode >> 7) & 3;
        let c = (mode >> 2) & 3;
        dims = [a + 2, b + 2, c + 2];
    } else {
        base |= ((mode >> 2) & 3) << 1;
        if (mode >> 2) & 3 == 0 {
            return None;
        }
        let b = (mode >> 9) & 3;
        if (mode >> 7) & 3 != 3 {
            d = 0;
            h = 0;
        }
        dims = match (mode >> 7) & 3 {
            0 => [6, b + 2, a + 2],
            1 => [a + 2, 6, b + 2],
            2 => [a + 2, b + 2, 6],
            _ => match (mode >> 5) & 3 {
                0 => [6, 2, 2],
                1 => [2, 6, 2],
                2 => [2, 2, 6],
                _ => return None,
            },
        };
    }
    let quant = (base as usize).checked_sub(2)? + 6 * h as usize;
    Some((dims, d == 1, quant))
}

/// The partition of texel (x, y, z) (§23.21).
fn partition(seed: u32, x: u32, y: u32, z: u32, count: u32, small: bool) -> usize {
    let (x, y, z) = if small {
        (x << 1, y << 1, z << 1)
    } else {
        (x, y, z)
    };
    let seed = seed + (count - 1) * 1024;
    let mut r = seed;
    r ^= r >> 15;
    r = r.wrapping_sub(r << 17);
    r = r.wrapping_add(r << 7);
    r = r.wrapping_add(r << 4);
    r ^= r >> 5;
    r = r.wrapping_add(r << 16);
    r ^= r >> 7;
    r ^= r >> 3;
    r ^= r << 6;
    r ^= r >> 17;
    let mut s = [
        r & 0xF,
        (r >> 4) & 0xF,
        (r >> 8) & 0xF,
        (r >> 12) & 0xF,
        (r >> 16) & 0xF,
        (r >> 20) & 0xF,
        (r >> 24) & 0xF,
        (r >> 28) & 0xF,
        (r >> 18) & 0xF,
        (r >> 22) & 0xF,
        (r >> 26) & 0xF,
        r.rotate_left(2) & 0xF,
    ];
    for v in s.iter_mut() {
        *v *= *v;
    }
    let (sh1, sh2) = if seed & 1 != 0 {
        (
            if seed & 2 != 0 { 4 } else { 5 },
            if count == 3 { 6 } else { 5 },
        )
    } else {
        (
            if count == 3 { 6 } else { 5 },
            if seed & 2 != 0 { 4 } else { 5 },
        )
    };
    let sh3 = if seed & 0x10 != 0 { sh1 } else { sh2 };
    for (i, v) in s.iter_mut().enumerate() {
        *v >>= match i {
            0 | 2 | 4 | 6 => sh1,
            1 | 3 | 5 | 7 => sh2,
            _ => sh3,
        };
    }
    let f = |p: u32, q: u32, t: u32, add: u32| {
        (p.wrapping_mul(x)
            .wrapping_add(q.wrapping_mul(y))
            .wrapping_add(t.wrapping_mul(z))
            .wrapping_add(add))
            & 0x3F
    };
    let a = f(s[0], s[1], s[10], r >> 14);
    let mut b = f(s[2], s[3], s[11], r >> 10);
    let mut c = f(s[4], s[5], s[8], r >> 6);
    let mut d = f(s[6], s[7], s[9], r >> 2);
    if count <= 3 {
        d = 0;
    }
    if count <= 2 {
        c = 0;
    }
    if count <= 1 {
        b = 0;
    }
    if a >= b && a >= c && a >= d {
        0
    } else if b >= c && b >= d {
        1
    } else if c >= d {
        2
    } else {
        3
    }
}

fn error_block(f: Footprint, out: &mut Vec<Texel>) {
    let n = (f.block[0] * f.block[1] * f.block[2]) as usize;
    out.clear();
    out.resize(
        n,
        if f.hdr {
            Texel::Hdr([0xFFFF; 4])
        } else {
            Texel::Ldr([255, 0, 255, 255])
        },
    );
}

/// A logarithmic 16-bit value to a half float (§23.19).
fn lns_to_f16(c: u32) -> u16 {
    let (e, m) = (c >> 11, c & 0x7FF);
    let mt = if m < 512 {
        3 * m
    } else if m < 1536 {
        4 * m - 512
    } else {
        5 * m - 2048
    };
    (((e << 10) | (mt >> 3)) as u16).min(0x7BFF)
}

/// unorm16 to a half float, truncating the mantissa as astcenc does.
fn unorm16_to_f16(p: u32) -> u16 {
    if p == 0xFFFF {
        return 0x3C00;
    }
    if p < 4 {
        return (p << 8) as u16;
    }
    let lz = p.leading_zeros() - 16;
    let q = ((p << (lz + 1)) & 0xFFFF) >> 6;
    (q | ((14 - lz) << 10)) as u16
}

/// The weight of texel `t` of a block of `b` from a grid of `g` weights
/// (plane `plane` of `planes`, interleaved): bilinear in 2D, simplex in 3D
/// (§23.17).
fn infill(w: &[u32], t: [u32; 3], b: [u32; 3], g: [u32; 3], planes: usize, plane: usize) -> u32 {
    let at = |i: usize| w.get(i * planes + plane).copied().unwrap_or(0);
    let coord = |a: usize| -> (usize, u32) {
        if b[a] <= 1 {
            return (0, 0);
        }
        let ds = (1024 + b[a] / 2) / (b[a] - 1);
        let cs = ds * t[a];
        let gs = (cs * (g[a] - 1) + 32) >> 6;
        ((gs >> 4) as usize, gs & 0xF)
    };
    let (js, fs) = coord(0);
    let (jt, ft) = coord(1);
    let nx = g[0] as usize;
    if b[2] <= 1 {
        let v0 = js + jt * nx;
        let w11 = (fs * ft + 8) >> 4;
        let w10 = ft - w11;
        let w01 = fs - w11;
        let w00 = 16 - fs - ft + w11;
        let p = |i: usize, wt: u32| if wt == 0 { 0 } else { at(i) * wt };
        return (p(v0, w00) + p(v0 + 1, w01) + p(v0 + nx, w10) + p(v0 + nx + 1, w11) + 8) >> 4;
    }
    let (jr, fr) = coord(2);
    let nm = nx * g[1] as usize;
    let v0 = js + jt * nx + jr * nm;
    let cas = (u32::from(fs > ft) << 2) | (u32::from(ft > fr) << 1) | u32::from(fs > fr);
    let (s1, s2, w) = match cas {
        7 => (1, nx, [16 - fs, fs - ft, ft - fr, fr]),
        3 => (nx, 1, [16 - ft, ft - fs, fs - fr, fr]),
        5 => (1, nm, [16 - fs, fs - fr, fr - ft, ft]),
        4 => (nm, 1, [16 - fr, fr - fs, fs - ft, ft]),
        2 => (nx, nm, [16 - ft, ft - fr, fr - fs, fs]),
        _ => (nm, nx, [16 - fr, fr - ft, ft - fs, fs]),
    };
    let p = |i: usize, wt: u32| if wt == 0 { 0 } else { at(i) * wt };
    (p(v0, w[0]) + p(v0 + s1, w[1]) + p(v0 + s1 + s2, w[2]) + p(v0 + nx + nm + 1, w[3]) + 8) >> 4
}
