//! BPTC candidates for the storage advisor: BC7 (RGBA, 8-bit endpoints) and
//! BC6H (RGB half float). Both are encoded with Intel's ISPC texture
//! compressor (the `intel_tex_2` crate, which ships prebuilt kernels, so no
//! ISPC compiler is needed) and decoded with `bcdec_rs`, the decoder the
//! loaders use, so the error the advisor reports is what a GPU would read.
//!
//! Works on one 2D slice at a time, as a 3D BC texture is a stack of 2D
//! block planes. Pure CPU; no GPU, no UI.

// The prebuilt kernels include a C++ object (the ASTC part of the library)
// that needs the C++ runtime; the crate does not ask for it on Linux.
#[cfg(target_os = "linux")]
#[link(name = "stdc++")]
extern "C" {}

use half::f16;

/// Pad a `w`×`h` image of `bpp`-byte texels to whole 4×4 blocks by
/// repeating the last column and row (the kernels read whole blocks); the
/// padding is never measured.
fn pad(src: &[u8], w: usize, h: usize, bpp: usize) -> (Vec<u8>, usize, usize) {
    let (pw, ph) = (w.div_ceil(4) * 4, h.div_ceil(4) * 4);
    if (pw, ph) == (w, h) {
        return (src.to_vec(), w, h);
    }
    let mut out = vec![0u8; pw * ph * bpp];
    for y in 0..ph {
        let sy = y.min(h - 1);
        for x in 0..pw {
            let sx = x.min(w - 1);
            let s = (sy * w + sx) * bpp;
            let d = (y * pw + x) * bpp;
            out[d..d + bpp].copy_from_slice(&src[s..s + bpp]);
        }
    }
    (out, pw, ph)
}

/// BC7-encode a `w`×`h` RGBA8 slice and decode it again: the RGBA8 texels a
/// sampler would return. `alpha` selects the encoder's alpha-aware settings
/// (needed when A holds data; the opaque settings ignore A).
///
/// Settings: `alpha_basic_settings` / `opaque_basic_settings`, the middle
/// of the encoder's speed/quality range.
pub fn bc7_roundtrip(rgba: &[u8], w: usize, h: usize, alpha: bool) -> Vec<u8> {
    let (src, pw, ph) = pad(rgba, w, h, 4);
    let settings = if alpha {
        intel_tex_2::bc7::alpha_basic_settings()
    } else {
        intel_tex_2::bc7::opaque_basic_settings()
    };
    let surface = intel_tex_2::RgbaSurface {
        data: &src,
        width: pw as u32,
        height: ph as u32,
        stride: pw as u32 * 4,
    };
    let blocks = intel_tex_2::bc7::compress_blocks(&settings, &surface);
    let mut out = vec![0u8; w * h * 4];
    let mut tile = [0u8; 64];
    let bw = pw / 4;
    for (b, block) in blocks.chunks_exact(16).enumerate() {
        let (bx, by) = (b % bw * 4, b / bw * 4);
        bcdec_rs::bc7(block, &mut tile, 16);
        for y in 0..4 {
            for x in 0..4 {
                let (px, py) = (bx + x, by + y);
                if px < w && py < h {
                    let d = (py * w + px) * 4;
                    out[d..d + 4].copy_from_slice(&tile[(y * 4 + x) * 4..(y * 4 + x) * 4 + 4]);
                }
            }
        }
    }
    out
}

/// BC6H-encode (unsigned half float) a `w`×`h` slice of RGB values and
/// decode it again: three f32 per texel. Values must lie in [0, 65504]; the
/// caller checks (BC6H_UF16 holds no negatives).
pub fn bc6h_roundtrip(rgb: &[f32], w: usize, h: usize) -> Vec<f32> {
    let mut halves = Vec::with_capacity(w * h * 8);
    for t in rgb.chunks_exact(3) {
        for c in [t[0], t[1], t[2], 1.0] {
            halves.extend_from_slice(&f16::from_f32(c).to_bits().to_le_bytes());
        }
    }
    let (src, pw, ph) = pad(&halves, w, h, 8);
    let surface = intel_tex_2::RgbaSurface {
        data: &src,
        width: pw as u32,
        height: ph as u32,
        stride: pw as u32 * 8,
    };
    let blocks = intel_tex_2::bc6h::compress_blocks(&intel_tex_2::bc6h::basic_settings(), &surface);
    let mut out = vec![0f32; w * h * 3];
    let mut tile = [0f32; 48];
    let bw = pw / 4;
    for (b, block) in blocks.chunks_exact(16).enumerate() {
        let (bx, by) = (b % bw * 4, b / bw * 4);
        bcdec_rs::bc6h_float(block, &mut tile, 12, false);
        for y in 0..4 {
            for x in 0..4 {
                let (px, py) = (bx + x, by + y);
                if px < w && py < h {
                    let d = (py * w + px) * 3;
                    out[d..d + 3].copy_from_slice(&tile[(y * 4 + x) * 3..(y * 4 + x) * 3 + 3]);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flat_slice_survives_bc7_exactly_and_odd_sizes_are_padded() {
        // A constant colour lies between two 7-bit(+p-bit) endpoints of
        // the same block, so BC7 returns it to within one 8-bit step; 6×5
        // needs padding, and only the 30 real texels come back.
        let (w, h) = (6usize, 5usize);
        let rgba: Vec<u8> = (0..w * h).flat_map(|_| [200u8, 100, 50, 255]).collect();
        let out = bc7_roundtrip(&rgba, w, h, false);
        assert_eq!(out.len(), rgba.len());
        for (a, b) in rgba.iter().zip(&out) {
            assert!(a.abs_diff(*b) <= 1, "{a} vs {b}");
        }
    }

    #[test]
    fn bc6h_returns_a_flat_colour_and_keeps_a_ramp_within_its_endpoint_precision() {
        let (w, h) = (8usize, 8usize);
        // A flat HDR colour: the layout (half floats, 8-byte texels) is
        // right when it comes back to half precision.
        let flat: Vec<f32> = (0..w * h).flat_map(|_| [3.0f32, 2.0, 1.0]).collect();
        for (a, b) in flat.iter().zip(&bc6h_roundtrip(&flat, w, h)) {
            assert!((a - b).abs() <= a * 4e-3, "{a} vs {b}");
        }
        // A ramp over 0..10 in R: BC6H interpolates between endpoints in
        // half-float bit patterns, which are close to logarithmic, so a
        // linear ramp starting at 0 bends inside a block: measured 0.375
        // at worst here; bound 0.6 (6% of the span).
        let rgb: Vec<f32> = (0..w * h)
            .flat_map(|i| {
                let x = i as f32 / 64.0;
                [x * 10.0, x * 5.0, 1.0]
            })
            .collect();
        let out = bc6h_roundtrip(&rgb, w, h);
        let worst = rgb
            .iter()
            .zip(&out)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert!(worst > 0.0 && worst < 0.6, "{worst}");
    }
}
