//! The volume sampled as a GPU sampler does it, in f64: texel centres at
//! (i + 0.5)/n, trilinear, with clamp-to-edge, repeat, mirrored repeat or
//! mirror-once (|t|, then clamped) per axis. The scene's f64 twin reads the
//! texture through this, so it sees what the shader sees.

use crate::view::address::Address;
use crate::volume::Volume;

/// The two texels and the weight of the second along one axis of n texels.
fn axis(t: f64, n: u32, mode: Address) -> (u32, u32, f64) {
    let n_f = n as f64;
    let t = if mode == Address::MirrorOnce {
        t.abs()
    } else {
        t
    };
    let x = t * n_f - 0.5;
    let i = x.floor();
    let f = x - i;
    let wrap = |k: f64| -> u32 {
        let k = k as i64;
        let n = n as i64;
        match mode {
            Address::Clamp | Address::MirrorOnce => k.clamp(0, n - 1) as u32,
            Address::Repeat => k.rem_euclid(n) as u32,
            Address::Mirror => {
                let p = k.rem_euclid(2 * n);
                (if p < n { p } else { 2 * n - 1 - p }) as u32
            }
        }
    };
    (wrap(i), wrap(i + 1.0), f)
}

/// Channel values (shader-visible units, padded to 4 with 0 and A = 1
/// where the volume has fewer) at texture coordinate t.
pub fn sample(v: &Volume, t: [f64; 3], address: [Address; 3]) -> [f64; 4] {
    let d = v.dims().to_array();
    if t.iter().any(|x| !x.is_finite()) {
        return [0.0; 4];
    }
    let ax = [0, 1, 2].map(|a| axis(t[a], d[a], address[a]));
    let mut out = [0.0, 0.0, 0.0, 1.0];
    for c in 0..v.channels.min(4) {
        let at = |i: u32, j: u32, k: u32| v.value(i, j, k, c) as f64;
        let l = |a: f64, b: f64, f: f64| a + (b - a) * f;
        let ((x0, x1, fx), (y0, y1, fy), (z0, z1, fz)) = (ax[0], ax[1], ax[2]);
        let c00 = l(at(x0, y0, z0), at(x1, y0, z0), fx);
        let c10 = l(at(x0, y1, z0), at(x1, y1, z0), fx);
        let c01 = l(at(x0, y0, z1), at(x1, y0, z1), fx);
        let c11 = l(at(x0, y1, z1), at(x1, y1, z1), fx);
        out[c as usize] = l(l(c00, c10, fy), l(c01, c11, fy), fz);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Dims, Samples};

    fn ramp() -> Volume {
        // 4×1×1, values 0, 1, 2, 3 (f32, as stored).
        Volume::new(
            Dims::new(4, 1, 1),
            1,
            Samples::F32(vec![0.0, 1.0, 2.0, 3.0].into()),
        )
        .unwrap()
    }

    #[test]
    fn texel_centres_are_exact_and_modes_wrap_as_samplers_do() {
        let v = ramp();
        let at = |t: f64, m: Address| sample(&v, [t, 0.5, 0.5], [m; 3])[0];
        assert_eq!(at(0.125, Address::Clamp), 0.0);
        assert_eq!(at(0.375, Address::Clamp), 1.0);
        assert_eq!(at(0.25, Address::Clamp), 0.5);
        // Beyond the edge: clamp holds the edge texel, repeat blends the
        // last into the first, mirror reflects.
        assert_eq!(at(1.0, Address::Clamp), 3.0);
        assert_eq!(at(1.0, Address::Repeat), 1.5);
        assert_eq!(at(1.0, Address::Mirror), 3.0);
        assert_eq!(at(1.125, Address::Mirror), 3.0);
        assert_eq!(at(1.375, Address::Mirror), 2.0);
        assert_eq!(at(-0.125, Address::MirrorOnce), 0.0);
        assert_eq!(at(-0.375, Address::MirrorOnce), 1.0);
    }
}
