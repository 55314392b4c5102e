//! One ASTC block to texels (§23): the void extent, the block mode and
//! partitions, the colour endpoints, the weights, and the texels they give.

use super::{
    block_mode, endpoints, error_block, infill, ise, lns_to_f16, partition, unorm16_to_f16,
    Footprint, Texel,
};
use ise::Bits;

/// Decode one block into `out` (block texels, x fastest).
pub(super) fn decode_block(f: Footprint, v: u128, out: &mut Vec<Texel>) {
    let bits = Bits { v };
    let mode = bits.get(0, 11);
    // Void extent: one colour for the whole block.
    if mode & 0x1FF == 0x1FC {
        return void_extent(f, &bits, mode, out);
    }
    let Some(cfg) = Config::read(f, &bits, mode) else {
        return error_block(f, out);
    };
    let Some(eps) = colour_endpoints(f, &bits, &cfg) else {
        return error_block(f, out);
    };
    // Weights are stored bit-reversed from the top of the block.
    let rev = Bits {
        v: v.reverse_bits(),
    };
    let wraw = ise::decode(&rev, 0, cfg.wcount, cfg.wq);
    let wv: Vec<u32> = wraw
        .iter()
        .map(|&x| ise::unquantize_weight(x, cfg.wq))
        .collect();
    texels(f, &cfg, &eps, &wv, out);
}

/// A void-extent block: one colour for every texel, or the error colour
/// where the extent or the colour's kind is not legal.
fn void_extent(f: Footprint, bits: &Bits, mode: u32, out: &mut Vec<Texel>) {
    // The extent must be all ones or a real range on every axis; 2D void
    // extents also have two reserved bits that must be set.
    let bad = if f.block[2] > 1 {
        let e = [10, 19, 28, 37, 46, 55].map(|at| bits.get(at, 9));
        let ones = e.iter().all(|&x| x == 0x1FF);
        !ones && (e[0] >= e[1] || e[2] >= e[3] || e[4] >= e[5])
    } else {
        let e = [12, 25, 38, 51].map(|at| bits.get(at, 13));
        let ones = e.iter().all(|&x| x == 0x1FFF);
        bits.get(10, 2) != 3 || (!ones && (e[0] >= e[1] || e[2] >= e[3]))
    };
    if bad {
        return error_block(f, out);
    }
    let hdr_block = (mode >> 9) & 1 == 1;
    let c = [0, 1, 2, 3].map(|i| bits.get(64 + 16 * i, 16));
    let t = if f.hdr {
        if hdr_block {
            Texel::Hdr(c.map(|x| x as u16))
        } else {
            Texel::Hdr(c.map(unorm16_to_f16))
        }
    } else if hdr_block {
        return error_block(f, out);
    } else {
        Texel::Ldr(c.map(|x| (x >> 8) as u8))
    };
    let [fx, fy, fz] = f.block;
    out.clear();
    out.resize((fx * fy * fz) as usize, t);
}

/// What the block mode and partition fields say: the weight grid and its
/// quantization, dual plane, the partitions and their endpoint modes, and
/// where the colour data lies.
struct Config {
    wdims: [u32; 3],
    dual: bool,
    wq: usize,
    planes: u32,
    wcount: usize,
    parts: u32,
    cems: [u32; 4],
    seed: u32,
    colour_start: u32,
    /// Where the colour data ends (the weights and extra CEM bits above).
    below: u32,
    /// The colour component of the second plane.
    ccs: usize,
}

impl Config {
    /// None where the block is not a legal encoding (the error colour).
    fn read(f: Footprint, bits: &Bits, mode: u32) -> Option<Config> {
        let [fx, fy, fz] = f.block;
        let (wdims, dual, wq) = block_mode(mode, fz > 1)?;
        let [wx, wy, wz] = wdims;
        let planes = if dual { 2 } else { 1 };
        let wcount = (wx * wy * wz * planes) as usize;
        let wbits = ise::bit_count(wcount as u32, wq);
        if wcount > 64 || !(24..=96).contains(&wbits) || wx > fx || wy > fy || wz > fz {
            return None;
        }
        let parts = bits.get(11, 2) + 1;
        if parts == 4 && dual {
            return None;
        }
        let mut below = 128 - wbits;
        let mut cems = [0u32; 4];
        let (seed, colour_start) = if parts == 1 {
            cems[0] = bits.get(13, 4);
            (0, 17)
        } else {
            let seed = bits.get(13, 10);
            let cem = bits.get(23, 6);
            if cem & 3 == 0 {
                for c in cems.iter_mut().take(parts as usize) {
                    *c = cem >> 2;
                }
            } else {
                let extra = 3 * parts - 4;
                below -= extra;
                let all = cem | (bits.get(below, extra) << 6);
                let class = (all & 3) - 1;
                for (i, c) in cems.iter_mut().enumerate().take(parts as usize) {
                    let ci = (all >> (2 + i as u32)) & 1;
                    let mi = (all >> (2 + parts + 2 * i as u32)) & 3;
                    *c = ((class + ci) << 2) | mi;
                }
            }
            (seed, 29)
        };
        let ccs = if dual {
            below -= 2;
            bits.get(below, 2) as usize
        } else {
            0
        };
        Some(Config {
            wdims,
            dual,
            wq,
            planes,
            wcount,
            parts,
            cems,
            seed,
            colour_start,
            below,
            ccs,
        })
    }
}

/// Each partition's endpoints from the colour data, at the finest
/// quantization that fits; None where the values do not fit legally.
fn colour_endpoints(f: Footprint, bits: &Bits, cfg: &Config) -> Option<Vec<endpoints::Endpoints>> {
    let cems = &cfg.cems[..cfg.parts as usize];
    let nvals: usize = cems.iter().map(|&c| endpoints::value_count(c)).sum();
    if nvals > 18 || cfg.below < cfg.colour_start {
        return None;
    }
    let avail = cfg.below - cfg.colour_start;
    let cq = (0..21)
        .rev()
        .find(|&q| ise::bit_count(nvals as u32, q) <= avail)?;
    if cq < 4 {
        // Fewer than 6 colour levels is not a legal encoding.
        return None;
    }
    let raw = ise::decode(bits, cfg.colour_start, nvals, cq);
    let vals: Vec<i32> = raw
        .iter()
        .map(|&x| ise::unquantize_colour(x, cq) as i32)
        .collect();
    let mut eps: Vec<endpoints::Endpoints> = Vec::with_capacity(cems.len());
    let mut at = 0;
    for &c in cems {
        let k = endpoints::value_count(c);
        eps.push(endpoints::decode(c, &vals[at..at + k]));
        at += k;
    }
    if !f.hdr {
        // HDR endpoints in an LDR format: that partition shows the error
        // colour (the rest of the block decodes), as astcenc does.
        for e in eps.iter_mut().filter(|e| e.hdr_rgb || e.hdr_a) {
            *e = endpoints::Endpoints {
                e0: [255, 0, 255, 255],
                e1: [255, 0, 255, 255],
                hdr_rgb: false,
                hdr_a: false,
            };
        }
    }
    Some(eps)
}

/// The block's texels from the endpoints of each texel's partition and its
/// infilled weights.
fn texels(
    f: Footprint,
    cfg: &Config,
    eps: &[endpoints::Endpoints],
    wv: &[u32],
    out: &mut Vec<Texel>,
) {
    let [fx, fy, fz] = f.block;
    let small = ((fx * fy * fz) as usize) < 31;
    out.clear();
    for z in 0..fz {
        for y in 0..fy {
            for x in 0..fx {
                let p = if cfg.parts > 1 {
                    partition(cfg.seed, x, y, z, cfg.parts, small)
                } else {
                    0
                };
                let w0 = infill(wv, [x, y, z], f.block, cfg.wdims, cfg.planes as usize, 0);
                let w1 = if cfg.dual {
                    infill(wv, [x, y, z], f.block, cfg.wdims, 2, 1)
                } else {
                    w0
                };
                out.push(texel(f, &eps[p], w0, w1, cfg));
            }
        }
    }
}

/// One texel between its partition's endpoints `e` at weights `w0` (and
/// `w1` for the second plane's component).
fn texel(f: Footprint, e: &endpoints::Endpoints, w0: u32, w1: u32, cfg: &Config) -> Texel {
    let mut c16 = [0u32; 4];
    for (ch, slot) in c16.iter_mut().enumerate() {
        let w = if cfg.dual && ch == cfg.ccs { w1 } else { w0 };
        let is_hdr = if ch < 3 { e.hdr_rgb } else { e.hdr_a };
        // Endpoints widened to 16 bits: HDR as they are, LDR by
        // replication, sRGB as `e << 8 | 0x80` (§23.19).
        let widen = |x: i32| {
            let x = x as u32;
            if is_hdr {
                x
            } else if f.srgb {
                (x << 8) | 0x80
            } else {
                x * 257
            }
        };
        let c = (widen(e.e0[ch]) * (64 - w) + widen(e.e1[ch]) * w + 32) >> 6;
        *slot = if f.hdr {
            if is_hdr {
                lns_to_f16(c) as u32
            } else {
                unorm16_to_f16(c) as u32
            }
        } else {
            c
        };
    }
    if f.hdr {
        Texel::Hdr(c16.map(|x| x as u16))
    } else {
        // The unorm8 result: the top 8 bits (the spec's decode_unorm8
        // rounding, which astcenc uses for 8-bit output too).
        Texel::Ldr(c16.map(|x| (x >> 8) as u8))
    }
}
