//! Per-channel statistics, computed in parallel over z-slabs.

use super::Samples;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Statistics of one channel over all finite samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ChannelStats {
    /// Smallest finite value (NaN when there is none).
    pub min: f64,
    /// Largest finite value (NaN when there is none).
    pub max: f64,
    /// Mean of the finite values (NaN when there is none).
    pub mean: f64,
    /// NaN samples.
    pub nan: u64,
    /// ±Inf samples.
    pub inf: u64,
}

#[derive(Clone, Copy)]
struct Acc {
    min: f64,
    max: f64,
    sum: f64,
    n: u64,
    nan: u64,
    inf: u64,
}

impl Acc {
    const EMPTY: Acc = Acc {
        min: f64::INFINITY,
        max: f64::NEG_INFINITY,
        sum: 0.0,
        n: 0,
        nan: 0,
        inf: 0,
    };
    fn merge(a: Acc, b: Acc) -> Acc {
        Acc {
            min: a.min.min(b.min),
            max: a.max.max(b.max),
            sum: a.sum + b.sum,
            n: a.n + b.n,
            nan: a.nan + b.nan,
            inf: a.inf + b.inf,
        }
    }
}

/// Statistics of every channel of interleaved `samples`.
pub fn compute(samples: &Samples, channels: u8, normalized: bool) -> Vec<ChannelStats> {
    let c = channels as usize;
    let voxels = samples.len() / c;
    const CHUNK: usize = 1 << 16;
    let chunks = voxels.div_ceil(CHUNK);
    let accs = (0..chunks)
        .into_par_iter()
        .map(|ch| {
            let mut acc = vec![Acc::EMPTY; c];
            let end = ((ch + 1) * CHUNK).min(voxels);
            // The chunk converted in one run (one dispatch on the type, not
            // one a sample), then scanned channel by channel.
            let mut run = vec![0.0f32; (end - ch * CHUNK) * c];
            samples.read_run(ch * CHUNK * c, normalized, &mut run);
            for (k, a) in acc.iter_mut().enumerate() {
                let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
                // Four partial sums: one f64 add chain would bound the scan
                // by the add's latency.
                let mut sums = [0.0f64; 4];
                let mut finite = 0u64;
                for (i, &x) in run.iter().skip(k).step_by(c).enumerate() {
                    if x.is_finite() {
                        lo = lo.min(x);
                        hi = hi.max(x);
                        sums[i & 3] += x as f64;
                        finite += 1;
                    } else if x.is_nan() {
                        a.nan += 1;
                    } else {
                        a.inf += 1;
                    }
                }
                if finite > 0 {
                    a.min = a.min.min(lo as f64);
                    a.max = a.max.max(hi as f64);
                }
                a.sum += sums.iter().sum::<f64>();
                a.n += finite;
            }
            acc
        })
        .reduce(
            || vec![Acc::EMPTY; c],
            |a, b| a.iter().zip(&b).map(|(x, y)| Acc::merge(*x, *y)).collect(),
        );
    accs.into_iter()
        .map(|a| {
            let none = a.n == 0;
            ChannelStats {
                min: if none { f64::NAN } else { a.min },
                max: if none { f64::NAN } else { a.max },
                mean: if none { f64::NAN } else { a.sum / a.n as f64 },
                nan: a.nan,
                inf: a.inf,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_nan_and_inf_apart_from_finite_values() {
        let s = Samples::F32(vec![1.0, f32::NAN, 3.0, f32::INFINITY, -2.0, 0.0].into());
        let st = compute(&s, 2, false);
        assert_eq!(st[0].min, -2.0);
        assert_eq!(st[0].max, 3.0);
        assert_eq!(st[0].mean, 2.0 / 3.0);
        assert_eq!(st[1].nan, 1);
        assert_eq!(st[1].inf, 1);
        assert_eq!(st[1].max, 0.0);
    }

    #[test]
    fn all_nan_channel_has_nan_stats() {
        let st = compute(&Samples::F32(vec![f32::NAN; 4].into()), 1, false);
        assert!(st[0].min.is_nan());
        assert_eq!(st[0].nan, 4);
    }
}
