//! CPU-side accuracy: opacity correction in f32, the pre-integration table
//! against the reference integrator, and how well trilinear interpolation
//! reconstructs the Marschner-Lobb signal. Measured numbers are printed.

use glam::DVec3;
use volscope::bake::marschner_lobb;
use volscope::reference::{integrate_ray, RefOptions, RefVolume};
use volscope::tf::{preintegrate, preset};

/// The shader's opacity correction, written the same way in f32: optical
/// depth by a series below a = 0.03 (`depth_of_alpha`), opacity by a series
/// below x = 0.03 (`alpha_of_depth`), exp/log elsewhere.
fn corrected_stable_f32(a: f32, r: f32) -> f32 {
    let d = if a < 0.03 {
        a * (1.0 + a * (0.5 + a * (1.0 / 3.0 + a * (0.25 + a * 0.2))))
    } else {
        -(1.0 - a).max(1e-30).ln()
    };
    let x = d * r;
    if x < 0.03 {
        x * (1.0 - x * (0.5 - x * (1.0 / 6.0 - x / 24.0)))
    } else {
        1.0 - (-x).exp()
    }
}

/// The textbook form 1 − (1 − α)^r in f32.
fn corrected_naive_f32(a: f32, r: f32) -> f32 {
    1.0 - (1.0 - a).powf(r)
}

#[test]
fn opacity_correction_is_stable_for_tiny_alpha() {
    // α from 1e-8 to 1e-3, spacing ratios 0.25 … 4. The exact value is
    // −expm1(r·log1p(−α)) in f64. Threshold 1e-5 relative: a few f32 ulps
    // (6e-8) times the series' conditioning, far below what any target
    // can show; the naive form loses all digits once 1 − α rounds to 1.
    let mut worst_stable: f64 = 0.0;
    let mut worst_naive: f64 = 0.0;
    for e in 0..=50 {
        let a = 10f64.powf(-8.0 + 5.0 * e as f64 / 50.0);
        for r in [0.25f64, 0.5, 1.0, 1.5, 2.0, 4.0] {
            let exact = -(r * (-a).ln_1p()).exp_m1();
            let s = corrected_stable_f32(a as f32, r as f32) as f64;
            let n = corrected_naive_f32(a as f32, r as f32) as f64;
            // Relative to the f32 input's own exact correction, so that
            // rounding α to f32 is not counted.
            let a32 = a as f32 as f64;
            let exact32 = -(r * (-a32).ln_1p()).exp_m1();
            worst_stable = worst_stable.max((s - exact32).abs() / exact32);
            worst_naive = worst_naive.max((n - exact).abs() / exact);
        }
    }
    eprintln!("opacity correction: stable {worst_stable:.2e}, naive pow {worst_naive:.2e}");
    assert!(worst_stable <= 1e-5, "stable form: {worst_stable}");
    assert!(
        worst_naive > 1e-2,
        "the naive form was expected to fail: {worst_naive}"
    );
}

/// The slab the table entry (uf, ub) stands for, by the reference: two
/// samples Δ apart along x, integrated between them.
fn slab(tf: &volscope::tf::TransferFunction, uf: f64, ub: f64, delta: f64) -> [f64; 4] {
    let v = RefVolume::new([2, 1, 1], vec![uf, ub], [delta, 0.5, 0.5]).unwrap();
    let o = DVec3::new(-0.5 * delta, 0.0, 0.0);
    integrate_ray(&v, tf, o, DVec3::X, 0.0, delta, &RefOptions::default())
}

#[test]
fn preintegration_table_is_continuous_across_its_diagonal() {
    // On the diagonal (f = b) and one and two entries off it, on both
    // sides, every entry must be within 1e-4 of the reference's slab (f32
    // entries and the closed-form cells are good to ~1e-7; the 1e-4 leaves
    // room for nothing else). Lookups half an entry off the diagonal must
    // lie between their neighbours (no jump where uf == ub is special-cased).
    for name in ["spike", "hot", "grey"] {
        let tf = preset(name).unwrap();
        let delta = 0.5;
        let t = preintegrate(&tf, 257, delta);
        let r = (t.size - 1) as f64;
        let mut worst: f64 = 0.0;
        for f in (0..t.size).step_by(3) {
            for off in [-2i64, -1, 0, 1, 2] {
                let b = f as i64 + off;
                if b < 0 || b >= t.size as i64 {
                    continue;
                }
                let got = t.get(f, b as usize);
                let want = slab(&tf, f as f64 / r, b as f64 / r, delta);
                for c in 0..4 {
                    worst = worst.max((got[c] as f64 - want[c]).abs());
                }
            }
        }
        eprintln!("preint {name}: diagonal band vs reference {worst:.2e}");
        assert!(worst <= 1e-4, "{name}: {worst}");
        // Continuity: a lookup at (u, u + ε) tends to the diagonal's value.
        for i in 0..200 {
            let u = i as f64 / 199.0 * 0.98 + 0.01;
            let d = t.lookup(u, u);
            let n = t.lookup(u, u + 1e-7);
            let jump = (0..4).map(|c| (d[c] - n[c]).abs()).fold(0.0, f64::max);
            assert!(jump < 1e-4, "{name}: jump {jump} at u = {u}");
        }
    }
}

#[test]
fn marschner_lobb_trilinear_error_is_reported() {
    // The 41³ benchmark grid (grid points at x = −1 + 2i/40, faces
    // included) reconstructed trilinearly, against the analytic signal at
    // 20³ points inside. Trilinear interpolation is known to blur the
    // f_M = 6 ripples badly at this rate; the numbers are recorded and
    // bounded by the ripple's own amplitude (α/(1+α) = 0.2): an error that
    // large would mean the grid is misaligned, not merely blurred.
    let n = 41usize;
    let g = |i: usize| -1.0 + 2.0 * i as f64 / (n - 1) as f64;
    let mut vals = Vec::with_capacity(n * n * n);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                vals.push(marschner_lobb(g(i), g(j), g(k)));
            }
        }
    }
    // Sample centres at world ±20 when the half extent is 20.5: one world
    // unit per grid step, so world = 20·x.
    let v = RefVolume::new([n; 3], vals, [n as f64 / 2.0; 3]).unwrap();
    let (mut se, mut max, mut cnt) = (0.0, 0.0f64, 0);
    for k in 0..20 {
        for j in 0..20 {
            for i in 0..20 {
                let p = [i, j, k].map(|x| -0.95 + 1.9 * (x as f64 + 0.5) / 20.0);
                let want = marschner_lobb(p[0], p[1], p[2]);
                let got = v.sample(DVec3::new(p[0], p[1], p[2]) * 20.0);
                se += (got - want).powi(2);
                max = max.max((got - want).abs());
                cnt += 1;
            }
        }
    }
    let rmse = (se / cnt as f64).sqrt();
    eprintln!("marschner-lobb 41³ trilinear: rmse {rmse:.4}, max {max:.4}");
    assert!(rmse < 0.2 && max < 0.2, "rmse {rmse}, max {max}");
    // At grid points the reconstruction is exact.
    let at = v.sample(DVec3::new(g(3), g(17), g(30)) * 20.0);
    assert!((at - marschner_lobb(g(3), g(17), g(30))).abs() < 1e-12);
}
