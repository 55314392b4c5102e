//! ASTC colour endpoint modes (§23.13 of the Khronos Data Format
//! Specification): the LDR modes give 8-bit endpoints, the HDR modes 12-bit
//! logarithmic ones (held here shifted to 16 bits, as the interpolation
//! wants them).

/// Two endpoints, per channel 16-bit, and whether each channel is HDR (LNS)
/// or LDR (unorm, expanded later).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Endpoints {
    /// Endpoint 0; LDR channels hold 0..=255, HDR ones 16-bit LNS.
    pub e0: [i32; 4],
    /// Endpoint 1.
    pub e1: [i32; 4],
    /// HDR (LNS) channels: RGB, alpha.
    pub hdr_rgb: bool,
    /// The alpha channel is HDR.
    pub hdr_a: bool,
}

/// Values a colour endpoint mode takes.
pub fn value_count(cem: u32) -> usize {
    2 * ((cem >> 2) as usize + 1)
}

fn bit_transfer_signed(a: i32, b: i32) -> (i32, i32) {
    let b = (b >> 1) | (a & 0x80);
    let mut a = (a >> 1) & 0x3F;
    if a & 0x20 != 0 {
        a -= 0x40;
    }
    (a, b)
}

fn blue_contract(c: [i32; 4]) -> [i32; 4] {
    [(c[0] + c[2]) >> 1, (c[1] + c[2]) >> 1, c[2], c[3]]
}

fn clamp8(c: [i32; 4]) -> [i32; 4] {
    c.map(|x| x.clamp(0, 255))
}

fn ldr(e0: [i32; 4], e1: [i32; 4]) -> Endpoints {
    Endpoints {
        e0,
        e1,
        hdr_rgb: false,
        hdr_a: false,
    }
}

/// The endpoints of mode `cem` from its unquantized values `v` (0..=255).
pub fn decode(cem: u32, v: &[i32]) -> Endpoints {
    match cem {
        0 => ldr([v[0], v[0], v[0], 255], [v[1], v[1], v[1], 255]),
        1 => {
            let l0 = (v[0] >> 2) | (v[1] & 0xC0);
            let l1 = (l0 + (v[1] & 0x3F)).min(255);
            ldr([l0, l0, l0, 255], [l1, l1, l1, 255])
        }
        2 => {
            let (y0, y1) = if v[1] >= v[0] {
                (v[0] << 4, v[1] << 4)
            } else {
                ((v[1] << 4) + 8, (v[0] << 4) - 8)
            };
            hdr_lum(y0, y1)
        }
        3 => {
            let (y0, d) = if v[0] & 0x80 != 0 {
                (
                    ((v[1] & 0xE0) << 4) | ((v[0] & 0x7F) << 2),
                    (v[1] & 0x1F) << 2,
                )
            } else {
                (
                    ((v[1] & 0xF0) << 4) | ((v[0] & 0x7F) << 1),
                    (v[1] & 0x0F) << 1,
                )
            };
            hdr_lum(y0, (y0 + d).min(0xFFF))
        }
        4 => ldr([v[0], v[0], v[0], v[2]], [v[1], v[1], v[1], v[3]]),
        5 => {
            let (a1, b0) = bit_transfer_signed(v[1], v[0]);
            let (a3, b2) = bit_transfer_signed(v[3], v[2]);
            ldr(
                [b0, b0, b0, b2],
                clamp8([b0 + a1, b0 + a1, b0 + a1, b2 + a3]),
            )
        }
        6 => ldr(
            [
                (v[0] * v[3]) >> 8,
                (v[1] * v[3]) >> 8,
                (v[2] * v[3]) >> 8,
                255,
            ],
            [v[0], v[1], v[2], 255],
        ),
        7 => hdr_rgbo(v),
        8 => rgb_direct([v[0], v[2], v[4], 255], [v[1], v[3], v[5], 255]),
        9 => rgb_offset(v, 255, 0),
        10 => ldr(
            [
                (v[0] * v[3]) >> 8,
                (v[1] * v[3]) >> 8,
                (v[2] * v[3]) >> 8,
                v[4],
            ],
            [v[0], v[1], v[2], v[5]],
        ),
        11 => hdr_rgb(v),
        12 => rgb_direct([v[0], v[2], v[4], v[6]], [v[1], v[3], v[5], v[7]]),
        13 => {
            let (a7, b6) = bit_transfer_signed(v[7], v[6]);
            rgb_offset(v, b6, a7)
        }
        14 => {
            let mut e = hdr_rgb(v);
            e.e0[3] = v[6];
            e.e1[3] = v[7];
            e.hdr_a = false;
            e
        }
        _ => {
            let mut e = hdr_rgb(v);
            let (a0, a1) = hdr_alpha(v[6], v[7]);
            e.e0[3] = a0 << 4;
            e.e1[3] = a1 << 4;
            e.hdr_a = true;
            e
        }
    }
}

fn rgb_direct(e0: [i32; 4], e1: [i32; 4]) -> Endpoints {
    let s0 = e0[0] + e0[1] + e0[2];
    let s1 = e1[0] + e1[1] + e1[2];
    if s1 >= s0 {
        ldr(e0, e1)
    } else {
        ldr(blue_contract(e1), blue_contract(e0))
    }
}

/// Modes 9 and 13: base plus signed offset, alpha base `a` and offset `da`.
fn rgb_offset(v: &[i32], a: i32, da: i32) -> Endpoints {
    let (a1, b0) = bit_transfer_signed(v[1], v[0]);
    let (a3, b2) = bit_transfer_signed(v[3], v[2]);
    let (a5, b4) = bit_transfer_signed(v[5], v[4]);
    let base = [b0, b2, b4, a];
    let sum = [b0 + a1, b2 + a3, b4 + a5, a + da];
    if a1 + a3 + a5 >= 0 {
        ldr(clamp8(base), clamp8(sum))
    } else {
        ldr(clamp8(blue_contract(sum)), clamp8(blue_contract(base)))
    }
}

fn hdr_lum(y0: i32, y1: i32) -> Endpoints {
    Endpoints {
        e0: [y0 << 4, y0 << 4, y0 << 4, 0x7800],
        e1: [y1 << 4, y1 << 4, y1 << 4, 0x7800],
        hdr_rgb: true,
        hdr_a: true,
    }
}

/// Where mode 7 puts its extra bits, one column each: the modes that
/// have the bit (a mask of one-hot modes), the component it goes to (red,
/// green, blue, scale), which of bit0..bit6 it is, and its position.
const RGBO_MODES: [i32; 17] = [
    0x30, 0x3A, 0x30, 0x3A, 0x3D, 0x2D, 0x04, 0x3B, 0x04, 0x10, 0x0F, 0x05, 0x0A, 0x05, 0x02, 0x01,
    0x02,
];
const RGBO_COMPONENT: [usize; 17] = [1, 1, 2, 2, 3, 3, 3, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0];
const RGBO_BIT: [usize; 17] = [0, 1, 2, 3, 6, 5, 4, 4, 3, 5, 2, 1, 0, 0, 6, 3, 5];
const RGBO_AT: [i32; 17] = [6, 5, 6, 5, 5, 6, 7, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10];

/// Mode 7: HDR RGB base and scale.
fn hdr_rgbo(v: &[i32]) -> Endpoints {
    let (v0, v1, v2, v3) = (v[0], v[1], v[2], v[3]);
    let modeval = ((v0 & 0xC0) >> 6) | (((v1 & 0x80) >> 7) << 2) | (((v2 & 0x80) >> 7) << 3);
    let (majcomp, mode) = if modeval & 0xC != 0xC {
        (modeval >> 2, modeval & 3)
    } else if modeval != 0xF {
        (modeval & 3, 4)
    } else {
        (0, 5)
    };
    // bit0..bit6 of the spec (bits 6 and 5 of v1 and v2, 7 to 5 of v3),
    // placed by mode (one-hot `oh`).
    let bits = [
        (v1, 6),
        (v1, 5),
        (v2, 6),
        (v2, 5),
        (v3, 7),
        (v3, 6),
        (v3, 5),
    ]
    .map(|(x, at)| (x >> at) & 1);
    let mut comps = [v0 & 0x3F, v1 & 0x1F, v2 & 0x1F, v3 & 0x1F];
    let oh = 1 << mode;
    let places = RGBO_MODES
        .iter()
        .zip(RGBO_COMPONENT)
        .zip(RGBO_BIT)
        .zip(RGBO_AT);
    for (((&modes, comp), bit), at) in places {
        if oh & modes != 0 {
            comps[comp] |= bits[bit] << at;
        }
    }
    let [mut red, mut green, mut blue, mut scale] = comps;
    let shamt = [1, 1, 2, 3, 4, 5][mode as usize];
    red <<= shamt;
    green <<= shamt;
    blue <<= shamt;
    scale <<= shamt;
    if mode != 5 {
        green = red - green;
        blue = red - blue;
    }
    match majcomp {
        1 => std::mem::swap(&mut red, &mut green),
        2 => std::mem::swap(&mut red, &mut blue),
        _ => {}
    }
    let c = |x: i32| x.clamp(0, 4095);
    Endpoints {
        e0: [
            c(red - scale) << 4,
            c(green - scale) << 4,
            c(blue - scale) << 4,
            0x7800,
        ],
        e1: [c(red) << 4, c(green) << 4, c(blue) << 4, 0x7800],
        hdr_rgb: true,
        hdr_a: true,
    }
}

/// Mode 11: HDR RGB direct.
fn hdr_rgb(v: &[i32]) -> Endpoints {
    let (v0, v1, v2, v3, v4, v5) = (v[0], v[1], v[2], v[3], v[4], v[5]);
    let modeval = ((v1 & 0x80) >> 7) | (((v2 & 0x80) >> 7) << 1) | (((v3 & 0x80) >> 7) << 2);
    let majcomp = ((v4 & 0x80) >> 7) | (((v5 & 0x80) >> 7) << 1);
    if majcomp == 3 {
        return Endpoints {
            e0: [v0 << 8, v2 << 8, (v4 & 0x7F) << 9, 0x7800],
            e1: [v1 << 8, v3 << 8, (v5 & 0x7F) << 9, 0x7800],
            hdr_rgb: true,
            hdr_a: true,
        };
    }
    let mut a = v0 | ((v1 & 0x40) << 2);
    let mut b0 = v2 & 0x3F;
    let mut b1 = v3 & 0x3F;
    let mut c = v1 & 0x3F;
    let mut d0 = v4 & 0x7F;
    let mut d1 = v5 & 0x7F;
    let dbits = [7, 6, 7, 6, 5, 6, 5, 6][modeval as usize];
    let bit0 = (v2 >> 6) & 1;
    let bit1 = (v3 >> 6) & 1;
    let bit2 = (v4 >> 6) & 1;
    let bit3 = (v5 >> 6) & 1;
    let bit4 = (v4 >> 5) & 1;
    let bit5 = (v5 >> 5) & 1;
    let oh = 1 << modeval;
    if oh & 0xA4 != 0 {
        a |= bit0 << 9;
    }
    if oh & 0x8 != 0 {
        a |= bit2 << 9;
    }
    if oh & 0x50 != 0 {
        a |= bit4 << 9;
    }
    if oh & 0x50 != 0 {
        a |= bit5 << 10;
    }
    if oh & 0xA0 != 0 {
        a |= bit1 << 10;
    }
    if oh & 0xC0 != 0 {
        a |= bit2 << 11;
    }
    if oh & 0x4 != 0 {
        c |= bit1 << 6;
    }
    if oh & 0xE8 != 0 {
        c |= bit3 << 6;
    }
    if oh & 0x20 != 0 {
        c |= bit2 << 7;
    }
    if oh & 0x5B != 0 {
        b0 |= bit0 << 6;
        b1 |= bit1 << 6;
    }
    if oh & 0x12 != 0 {
        b0 |= bit2 << 7;
        b1 |= bit3 << 7;
    }
    if oh & 0xAF != 0 {
        d0 |= bit4 << 5;
        d1 |= bit5 << 5;
    }
    if oh & 0x5 != 0 {
        d0 |= bit2 << 6;
        d1 |= bit3 << 6;
    }
    let sx = 32 - dbits;
    let d0 = (d0 << sx) >> sx;
    let d1 = (d1 << sx) >> sx;
    let sh = (modeval >> 1) ^ 3;
    let (a, b0, b1, c, d0, d1) = (a << sh, b0 << sh, b1 << sh, c << sh, d0 << sh, d1 << sh);
    let cl = |x: i32| x.clamp(0, 4095);
    let mut e1 = [cl(a), cl(a - b0), cl(a - b1)];
    let mut e0 = [cl(a - c), cl(a - b0 - c - d0), cl(a - b1 - c - d1)];
    match majcomp {
        1 => {
            e0.swap(0, 1);
            e1.swap(0, 1);
        }
        2 => {
            e0.swap(0, 2);
            e1.swap(0, 2);
        }
        _ => {}
    }
    Endpoints {
        e0: [e0[0] << 4, e0[1] << 4, e0[2] << 4, 0x7800],
        e1: [e1[0] << 4, e1[1] << 4, e1[2] << 4, 0x7800],
        hdr_rgb: true,
        hdr_a: true,
    }
}

/// Mode 15's HDR alpha pair, 12-bit.
fn hdr_alpha(v6: i32, v7: i32) -> (i32, i32) {
    let selector = ((v6 >> 7) & 1) | ((v7 >> 6) & 2);
    let (mut v6, mut v7) = (v6 & 0x7F, v7 & 0x7F);
    if selector == 3 {
        return (v6 << 5, v7 << 5);
    }
    v6 |= (v7 << (selector + 1)) & 0x780;
    v7 &= 0x3F >> selector;
    v7 ^= 32 >> selector;
    v7 -= 32 >> selector;
    v6 <<= 4 - selector;
    v7 <<= 4 - selector;
    v7 += v6;
    (v6, v7.clamp(0, 0xFFF))
}
