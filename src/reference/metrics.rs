//! Image error against the reference: RMSE and PSNR of the premultiplied
//! colour, the largest error in 8-bit steps (LSB = 1/255), the alpha error
//! on its own, and how many pixels hold NaN or infinity.

use serde::{Deserialize, Serialize};

/// Errors of one image against a reference image.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Root mean square error over the R, G and B channels of finite pixels.
    pub rmse: f64,
    /// Peak signal-to-noise ratio in dB for a peak of 1 (∞ when exact).
    pub psnr: f64,
    /// Largest |error| over every channel of finite pixels.
    pub max_abs: f64,
    /// `max_abs` in 8-bit steps (× 255).
    pub max_lsb: f64,
    /// RMSE of the α channel alone.
    pub alpha_rmse: f64,
    /// Largest |error| of α.
    pub alpha_max_abs: f64,
    /// Pixels with a NaN in any channel.
    pub nan: usize,
    /// Pixels with an infinity in any channel (and no NaN).
    pub inf: usize,
}

/// Compare `got` with `want` pixel by pixel (equal lengths; extra pixels of
/// the longer one are ignored).
pub fn compare<A: Copy + Into<f64>, B: Copy + Into<f64>>(
    got: &[[A; 4]],
    want: &[[B; 4]],
) -> Metrics {
    let mut m = Metrics::default();
    let (mut se, mut sa, mut n) = (0.0, 0.0, 0usize);
    for (g, w) in got.iter().zip(want) {
        let g = g.map(Into::into);
        let w = w.map(Into::into);
        if g.iter().any(|x| x.is_nan()) {
            m.nan += 1;
            continue;
        }
        if g.iter().any(|x| x.is_infinite()) {
            m.inf += 1;
            continue;
        }
        n += 1;
        for c in 0..3 {
            let d = g[c] - w[c];
            se += d * d;
            m.max_abs = m.max_abs.max(d.abs());
        }
        let d = g[3] - w[3];
        sa += d * d;
        m.alpha_max_abs = m.alpha_max_abs.max(d.abs());
        m.max_abs = m.max_abs.max(d.abs());
    }
    let n = n.max(1) as f64;
    m.rmse = (se / (3.0 * n)).sqrt();
    m.alpha_rmse = (sa / n).sqrt();
    m.psnr = if m.rmse > 0.0 {
        -20.0 * m.rmse.log10()
    } else {
        f64::INFINITY
    };
    m.max_lsb = m.max_abs * 255.0;
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_of_known_errors() {
        let want = vec![[0.5f64, 0.5, 0.5, 0.5]; 4];
        let mut got = vec![[0.5f32, 0.5, 0.5, 0.5]; 4];
        let m = compare(&got, &want);
        assert_eq!(m.rmse, 0.0);
        assert!(m.psnr.is_infinite());
        got[0][0] += 0.1;
        got[1][3] = f32::NAN;
        got[2][1] = f32::INFINITY;
        got[3][3] += 2.0 / 255.0;
        let m = compare(&got, &want);
        assert_eq!((m.nan, m.inf), (1, 1));
        // Two finite pixels, 6 colour values, one off by 0.1.
        assert!((m.rmse - (0.01f64 / 6.0).sqrt()).abs() < 1e-7);
        assert!((m.psnr - (-20.0 * m.rmse.log10())).abs() < 1e-9);
        assert!((m.max_lsb - 0.1 * 255.0).abs() < 1e-4);
        assert!((m.alpha_max_abs - 2.0 / 255.0).abs() < 1e-7);
        assert!((m.alpha_rmse - (2.0f64 / 255.0) / 2f64.sqrt()).abs() < 1e-7);
    }
}
