//! The reference held to closed forms and to its own convergence.

use super::*;
use crate::tf::{ColourPoint, OpacityPoint, TransferFunction};

fn tf_of(colour: Vec<(f32, [f32; 3])>, opacity: Vec<(f32, f32)>) -> TransferFunction {
    let mut tf = TransferFunction {
        name: "t".into(),
        domain: [0.0, 1.0],
        colour: colour
            .into_iter()
            .map(|(x, rgb)| ColourPoint { x, rgb })
            .collect(),
        opacity: opacity
            .into_iter()
            .map(|(x, tau)| OpacityPoint { x, tau })
            .collect(),
    };
    tf.validate().unwrap();
    tf
}

fn field(n: usize, f: impl Fn(f64, f64, f64) -> f64) -> RefVolume {
    let mut v = Vec::with_capacity(n * n * n);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let c = |x: usize| (x as f64 + 0.5) / n as f64;
                v.push(f(c(i), c(j), c(k)));
            }
        }
    }
    RefVolume::new([n; 3], v, [n as f64 / 2.0; 3]).unwrap()
}

fn face_on_ortho() -> Camera {
    Camera {
        azimuth_deg: 0.0,
        elevation_deg: 0.0,
        ortho: true,
        ..Camera::default()
    }
}

#[test]
fn homogeneous_slab_is_c_times_one_minus_exp() {
    // A ray along −z through 32 voxels of constant τ: C = E(1 − e^{−τL}).
    let v = field(32, |_, _, _| 0.5);
    for tau in [1e-6f32, 0.01, 0.3, 5.0] {
        let tf = tf_of(vec![(0.0, [0.9, 0.5, 0.2])], vec![(0.0, tau)]);
        let o = DVec3::new(1.3, -2.7, 40.0);
        let d = DVec3::new(0.0, 0.0, -1.0);
        let got = integrate_ray(&v, &tf, o, d, 24.0, 56.0, &RefOptions::default());
        let a = -(-(tau as f64) * 32.0).exp_m1();
        let e = [0.9f32, 0.5, 0.2].map(|x| x as f64);
        let want = [e[0] * a, e[1] * a, e[2] * a, a];
        for c in 0..4 {
            let rel = (got[c] - want[c]).abs() / want[c];
            assert!(rel < 1e-9, "τ={tau} channel {c}: {} vs {}", got[c], want[c]);
        }
    }
}

#[test]
fn linear_ramp_through_a_step_tf_has_its_closed_form() {
    // Values v = x (texture coordinate) along +x; trilinear interpolation
    // reproduces them between the first and last sample centres and clamps
    // outside, so u < 0.5 on the ray's first 16 voxels and u ≥ 0.5 on its
    // last 16. A step TF (τ₀, E₀ below 0.5; τ₁, E₁ above) then gives
    // C = E₀(1 − e^{−τ₀L₀}) + e^{−τ₀L₀} E₁(1 − e^{−τ₁L₁}), α = 1 − e^{−τ₀L₀ − τ₁L₁}.
    let v = field(32, |x, _, _| x);
    let (t0, t1) = (0.05f32, 0.2f32);
    let (e0, e1) = ([1.0f32, 0.2, 0.0], [0.0f32, 0.4, 1.0]);
    let tf = tf_of(
        vec![(0.0, e0), (0.5, e0), (0.5, e1), (1.0, e1)],
        vec![(0.0, t0), (0.5, t0), (0.5, t1), (1.0, t1)],
    );
    let o = DVec3::new(-40.0, 0.3, -0.7);
    let got = integrate_ray(&v, &tf, o, DVec3::X, 24.0, 56.0, &RefOptions::default());
    let (a0, a1) = (
        -(-(t0 as f64) * 16.0).exp_m1(),
        -(-(t1 as f64) * 16.0).exp_m1(),
    );
    let tr0 = (-(t0 as f64) * 16.0).exp();
    for c in 0..3 {
        let want = e0[c] as f64 * a0 + tr0 * e1[c] as f64 * a1;
        assert!((got[c] - want).abs() < 1e-9, "{c}: {} vs {want}", got[c]);
    }
    let want_a = -(-(t0 as f64 + t1 as f64) * 16.0).exp_m1();
    assert!((got[3] - want_a).abs() < 1e-12);
}

#[test]
fn linear_ramp_through_a_linear_tf_matches_the_exponential_of_a_quadratic() {
    // τ(u) = k·u on v = x: along +x inside the sample centres u(s) =
    // (s + 0.5)/n for s voxels past the first centre, so the optical depth
    // over the full 31 voxels between centres is k(31·0.5 + 31²/2)/n.
    let n = 32usize;
    let v = field(n, |x, _, _| x);
    let k = 0.2f32;
    let tf = tf_of(vec![(0.0, [1.0; 3])], vec![(0.0, 0.0), (1.0, k)]);
    let o = DVec3::new(-15.5, 0.1, 0.2);
    let got = integrate_ray(&v, &tf, o, DVec3::X, 0.0, 31.0, &RefOptions::default());
    let depth = k as f64 * (31.0 * 0.5 + 31.0 * 31.0 / 2.0) / n as f64;
    let want = -(-depth).exp_m1();
    assert!((got[3] - want).abs() < 1e-12, "{} vs {want}", got[3]);
    // E = 1 everywhere: C = α exactly.
    assert!((got[0] - want).abs() < 1e-9, "{} vs {want}", got[0]);
}

fn wavy(n: usize) -> RefVolume {
    field(n, |x, y, z| {
        0.5 + 0.25 * (7.0 * x).sin() * (5.0 * y).cos() + 0.2 * (9.0 * z + 3.0 * x).sin()
    })
}

#[test]
fn results_converge_as_the_tolerance_shrinks() {
    let v = wavy(16);
    let tf = crate::tf::preset("spike").unwrap();
    let cam = Camera::default();
    let r = |tol| {
        render(
            &v,
            &tf,
            &cam,
            24,
            24,
            &RefOptions {
                tol,
                ..RefOptions::default()
            },
        )
    };
    let (a, b, c) = (r(1e-4), r(1e-6), r(1e-8));
    let d = |x: &[[f64; 4]], y: &[[f64; 4]]| {
        x.iter()
            .zip(y)
            .flat_map(|(p, q)| (0..4).map(move |i| (p[i] - q[i]).abs()))
            .fold(0.0, f64::max)
    };
    let (d1, d2) = (d(&a, &b), d(&b, &c));
    assert!(d1 < 1e-4, "1e-4 vs 1e-6: {d1}");
    assert!(d2 < 1e-6, "1e-6 vs 1e-8: {d2}");
    assert!(b.iter().any(|p| p[3] > 0.05), "the image is empty");
}

#[test]
fn trilinear_sample_hits_the_texels_and_clamps() {
    let v = wavy(8);
    // Sample (2, 3, 4) sits at world ((2 + 0.5) − 4, ...).
    let p = DVec3::new(-1.5, -0.5, 0.5);
    assert!((v.sample(p) - v.at(2, 3, 4)).abs() < 1e-12);
    // Outside the sample centres values clamp to the edge sample.
    let q = DVec3::new(-3.9, -0.5, 0.5);
    assert!((v.sample(q) - v.at(0, 3, 4)).abs() < 1e-12);
}

#[test]
fn empty_and_opaque_are_finite() {
    let v = field(8, |_, _, _| 0.5);
    let tf = tf_of(vec![(0.0, [1.0; 3])], vec![(0.0, 1e4)]);
    let img = render(&v, &tf, &face_on_ortho(), 16, 16, &RefOptions::default());
    assert!(img.iter().all(|p| p.iter().all(|x| x.is_finite())));
    // Opaque: α = 1 and C = E, however thin the layer that emits it.
    assert!((img[8 * 16 + 8][3] - 1.0).abs() < 1e-12);
    assert!(
        (img[8 * 16 + 8][0] - 1.0).abs() < 1e-12,
        "{:?}",
        img[8 * 16 + 8]
    );
    let d = DVec3::NEG_Z;
    assert_eq!(
        integrate_ray(&v, &tf, DVec3::ZERO, d, 1.0, 1.0, &RefOptions::default()),
        [0.0; 4]
    );
}

/// The reference must share no code with the renderer it checks: nothing
/// under `src/reference/` may name `render` (the camera and box it shares
/// with the renderer live in `crate::view`).
#[test]
fn the_reference_imports_nothing_from_the_renderer() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/reference");
    // Built here so that this file's own text does not hold them.
    let path = format!("{}::{}", "crate", "render");
    let short = format!("{}::", "render");
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        let text = std::fs::read_to_string(&p).unwrap();
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            assert!(
                !code.contains(&path) && !code.trim_start().starts_with(&format!("use {short}")),
                "{}:{}: {line}",
                p.display(),
                n + 1
            );
        }
    }
}

/// An asymmetric 10×8×6 volume placed by `grid`, with its value at voxel
/// (i, j, k) taken from `f` of the anatomical position it stands for.
fn anatomy(
    dims: crate::volume::Dims,
    cols: [[f64; 3]; 3],
    origin: [f64; 3],
    f: impl Fn([f64; 3]) -> f32,
) -> crate::volume::Volume {
    use crate::volume::{Frame, Grid, Samples, Volume};
    let g = Grid::from_columns(dims, cols, origin, Frame::Ras);
    let mut s = Vec::new();
    for k in 0..dims.d {
        for j in 0..dims.h {
            for i in 0..dims.w {
                s.push(f(g.world_from_voxel([i as f64, j as f64, k as f64])));
            }
        }
    }
    Volume::with_levels(g, 1, vec![Samples::F32(s.into())]).unwrap()
}

/// A flipped and a permuted file of the same anatomy must render the same
/// image: the renderers see the box through the affine, not through the
/// order the voxels are stored in. A copy whose data is flipped but whose
/// affine is not (the silent left/right swap) must not.
#[test]
fn flipped_and_permuted_files_of_one_anatomy_render_alike() {
    use crate::volume::Dims;
    // Lopsided in every axis: a blob to the right, anterior and up.
    let f = |p: [f64; 3]| {
        let d = [(p[0] - 2.5) / 3.0, (p[1] - 1.0) / 2.5, (p[2] - 1.5) / 2.0];
        (1.0 - (d[0] * d[0] + d[1] * d[1] + d[2] * d[2])).max(0.0) as f32 + 0.02 * p[0] as f32
    };
    let ras = anatomy(
        Dims::new(10, 8, 6),
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [-4.5, -3.5, -2.5],
        f,
    );
    // x stored right to left (LAS), origin at the right end.
    let las = anatomy(
        Dims::new(10, 8, 6),
        [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [4.5, -3.5, -2.5],
        f,
    );
    // i along y and j along x (a permutation), same box.
    let perm = anatomy(
        Dims::new(8, 10, 6),
        [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
        [-4.5, -3.5, -2.5],
        f,
    );
    let tf = tf_of(
        vec![(0.0, [1.0, 0.6, 0.2]), (1.0, [0.2, 0.6, 1.0])],
        vec![(0.0, 0.0), (1.0, 0.6)],
    );
    let cam = Camera {
        azimuth_deg: 35.0,
        elevation_deg: 25.0,
        ..Camera::default()
    };
    let opts = RefOptions {
        tol: 1e-7,
        ..RefOptions::default()
    };
    let img =
        |v: &crate::volume::Volume| render(&RefVolume::from_volume(v), &tf, &cam, 20, 16, &opts);
    let (a, b, c) = (img(&ras), img(&las), img(&perm));
    let worst = |x: &[[f64; 4]], y: &[[f64; 4]]| {
        x.iter()
            .zip(y)
            .flat_map(|(p, q)| (0..4).map(move |k| (p[k] - q[k]).abs()))
            .fold(0.0, f64::max)
    };
    // Both integrate the same field to 1e-7: agreement to 1e-5 is the
    // integrator's tolerance with room, far below one 8-bit step.
    assert!(a.iter().any(|p| p[3] > 0.05), "the image shows the blob");
    assert!(worst(&a, &b) < 1e-5, "flipped: {}", worst(&a, &b));
    assert!(worst(&a, &c) < 1e-5, "permuted: {}", worst(&a, &c));
    // The same flipped voxels with the identity affine: the blob moves.
    let mut swapped = anatomy(
        Dims::new(10, 8, 6),
        [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [4.5, -3.5, -2.5],
        f,
    );
    swapped.grid = ras.grid;
    let d = img(&swapped);
    assert!(
        worst(&a, &d) > 0.05,
        "a left/right swap must show: {}",
        worst(&a, &d)
    );
}
