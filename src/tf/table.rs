//! The 1D post-classification table: the transfer function sampled at
//! evenly spaced values, RGB = emission and A = extinction τ per voxel.
//!
//! The shader reads it with two texel loads and a linear blend in f32 (not
//! the sampler, whose blend weights may be 8-bit fixed point), so the table
//! reproduces the function exactly at its entries and linearly between them.
//! Error floor: with `n` entries, a kink of the function between entries is
//! rounded off over 1/(n−1) of the domain; for the default 4097 entries that
//! is 0.024 % of the domain, below one 12-bit step of the value axis. A
//! feature narrower than two entries (a spike under 0.05 % of the domain)
//! is attenuated; use pre-integration for those.

use super::TransferFunction;

/// Default entries: 2¹² + 1, so that entry k sits at u = k / 4096 exactly
/// and the pre-integration grid (2⁹ + 1 points) lands on entries.
pub const DEFAULT_TABLE_SIZE: usize = 4097;

/// Sample `tf` at `n` ≥ 2 evenly spaced normalized positions k / (n − 1).
pub fn bake_1d(tf: &TransferFunction, n: usize) -> Vec<[f32; 4]> {
    let n = n.max(2);
    (0..n)
        .map(|k| {
            let u = k as f64 / (n - 1) as f64;
            let (e, t) = tf.eval(u);
            [e[0] as f32, e[1] as f32, e[2] as f32, t as f32]
        })
        .collect()
}

/// Look a normalized position up in a baked table the way the shaders do:
/// clamp to [0, 1], two entries, linear blend (here in f64).
pub fn lookup_1d(table: &[[f32; 4]], u: f64) -> [f64; 4] {
    let n = table.len();
    if n == 0 {
        return [0.0; 4];
    }
    let x = if u.is_nan() { 0.0 } else { u.clamp(0.0, 1.0) } * (n - 1) as f64;
    let i = (x.floor() as usize).min(n - 1);
    let j = (i + 1).min(n - 1);
    let f = x - i as f64;
    [0, 1, 2, 3].map(|c| table[i][c] as f64 + (table[j][c] as f64 - table[i][c] as f64) * f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tf::preset;

    #[test]
    fn table_reproduces_a_ramp_between_entries() {
        let tf = preset("grey").unwrap();
        let t = bake_1d(&tf, DEFAULT_TABLE_SIZE);
        assert_eq!(t.len(), 4097);
        for k in 0..500 {
            let u = k as f64 / 499.0 * 1.2 - 0.1;
            let v = lookup_1d(&t, u);
            let (e, tau) = tf.eval(u);
            assert!((v[0] - e[0]).abs() < 1e-6);
            assert!((v[3] - tau).abs() < 1e-6);
        }
    }

    #[test]
    fn spike_survives_baking() {
        let tf = preset("spike").unwrap();
        let t = bake_1d(&tf, DEFAULT_TABLE_SIZE);
        assert_eq!(t[2048][3], 3.0);
        assert_eq!(lookup_1d(&t, 0.3)[3], 0.0);
    }
}
