//! The debugger part of the scene preview: the G-buffer turned back into
//! surface points, each shaded again in f64 (from the texture, or from the
//! analytic function), and the error between two images over the lit
//! surface, in 8-bit steps of linear RGB (the EXR output's values × 255).

use super::shade::{shade, Fetched, Query, Surface};
use super::Effect;
use glam::DVec3;

/// The surface point under each pixel, or None where nothing was drawn.
pub fn surfaces(
    position: &[[f32; 4]],
    normal: &[[f32; 4]],
    tangent: &[[f32; 4]],
) -> Vec<Option<Surface>> {
    position
        .iter()
        .zip(normal)
        .zip(tangent)
        .map(|((p, n), t)| {
            (p[3] != 0.0).then(|| Surface {
                p: DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64),
                n: DVec3::new(n[0] as f64, n[1] as f64, n[2] as f64),
                t: DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64),
                w: p[3] as f64,
                uv: [n[3] as f64, t[3] as f64],
            })
        })
        .collect()
}

/// Every covered pixel shaded in f64 through `fetch`; transparent black
/// elsewhere.
pub fn shade_all(
    e: &Effect,
    s: &[Option<Surface>],
    eye: [f64; 3],
    fetch: impl Fn(Query) -> Fetched + Sync,
) -> Vec<[f64; 4]> {
    use rayon::prelude::*;
    let eye = DVec3::from(eye);
    s.par_iter()
        .map(|p| match p {
            Some(p) => {
                let c = shade(e, p, eye, &fetch);
                [c[0], c[1], c[2], 1.0]
            }
            None => [0.0; 4],
        })
        .collect()
}

/// Error over the lit surface.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SurfaceError {
    /// Largest |A − B| over R, G, B of covered pixels, in 8-bit steps.
    pub max_lsb: f64,
    /// RMS over the same, in 8-bit steps.
    pub rms_lsb: f64,
    /// Where the largest is (x, y).
    pub worst_pixel: [u32; 2],
    /// Covered pixels.
    pub pixels: usize,
}

/// Which pixels a surface covers.
pub fn covered(s: &[Option<Surface>]) -> Vec<bool> {
    s.iter().map(Option::is_some).collect()
}

/// |A − B| over the pixels `s` covers, for an image `width` wide.
pub fn surface_error<A: Copy + Into<f64>, B: Copy + Into<f64>>(
    a: &[[A; 4]],
    b: &[[B; 4]],
    s: &[Option<Surface>],
    width: u32,
) -> SurfaceError {
    error_over(a, b, &covered(s), width)
}

/// |A − B| over the pixels where `mask` is set (the fog counts every pixel
/// it or a surface covers).
pub fn error_over<A: Copy + Into<f64>, B: Copy + Into<f64>>(
    a: &[[A; 4]],
    b: &[[B; 4]],
    mask: &[bool],
    width: u32,
) -> SurfaceError {
    let (mut max, mut se, mut n, mut worst, mut px) = (0.0f64, 0.0f64, 0usize, 0usize, 0usize);
    for (i, ((x, y), &m)) in a.iter().zip(b).zip(mask).enumerate() {
        if !m {
            continue;
        }
        px += 1;
        for c in 0..3 {
            let d = (x[c].into() - y[c].into()).abs() * 255.0;
            if d > max {
                max = d;
                worst = i;
            }
            se += d * d;
            n += 1;
        }
    }
    let w = width.max(1) as usize;
    SurfaceError {
        max_lsb: max,
        rms_lsb: (se / n.max(1) as f64).sqrt(),
        worst_pixel: [(worst % w) as u32, (worst / w) as u32],
        pixels: px,
    }
}

/// A heat map of |A − B| (black 0, red at `scale_lsb`, white beyond
/// twice it) over covered pixels, as linear RGBA.
pub fn heat_map<A: Copy + Into<f64>, B: Copy + Into<f64>>(
    a: &[[A; 4]],
    b: &[[B; 4]],
    s: &[Option<Surface>],
    scale_lsb: f64,
) -> Vec<[f32; 4]> {
    heat_over(a, b, &covered(s), scale_lsb)
}

/// [`heat_map`] over the pixels where `mask` is set.
pub fn heat_over<A: Copy + Into<f64>, B: Copy + Into<f64>>(
    a: &[[A; 4]],
    b: &[[B; 4]],
    mask: &[bool],
    scale_lsb: f64,
) -> Vec<[f32; 4]> {
    a.iter()
        .zip(b)
        .zip(mask)
        .map(|((x, y), &m)| {
            if !m {
                return [0.0; 4];
            }
            let d = (0..3)
                .map(|c| (x[c].into() - y[c].into()).abs() * 255.0)
                .fold(0.0, f64::max)
                / scale_lsb.max(1e-12);
            let r = d.min(1.0) as f32;
            let g = (d - 1.0).clamp(0.0, 1.0) as f32;
            [r, g, g, 1.0]
        })
        .collect()
}
