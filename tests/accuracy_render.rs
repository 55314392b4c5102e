//! GPU renders held to the f64 reference integrator ([`volscope::reference`])
//! on the hard cases: thin slabs, slice-count invariance, opaque and
//! zero-thickness slabs, narrow spikes, wide-angle perspective, a camera
//! inside the volume and early termination. Each threshold carries its
//! reason; measured numbers are printed (`--nocapture`).

mod gpu_common;
use gpu_common::*;
use volscope::reference::compare;
use volscope::render::promote::blend_capacity;
use volscope::render::{Camera, Classify, RenderPath, RenderSettings, TargetFormat};
use volscope::tf::preset;

#[test]
fn thin_slices_per_target() {
    // A 32-voxel cube of total optical depth 1 seen face-on, cut into N
    // slices: each slab has α = 1 − e^{−1/N}, down to 4.9e-4 at N = 2048,
    // below half an 8-bit step. Want: C = E(1 − e^{−1}).
    let v = field(32, |_, _, _| 0.5);
    let e = [0.9f32, 0.6, 0.3];
    let tf = tf_const(1.0 / 32.0, e);
    let a = -(-1.0f64).exp_m1();
    let want = [e[0] as f64 * a, e[1] as f64 * a, e[2] as f64 * a, a];
    // The reference agrees with the closed form first.
    let r = reference_image(&v, &tf, &face_on_ortho(), 32);
    let er = (0..4)
        .map(|c| (r[16 * 32 + 16][c] - want[c]).abs())
        .fold(0.0, f64::max);
    assert!(er < 1e-9, "reference vs closed form: {er}");
    let settings = |path, n| RenderSettings {
        path,
        slices: Some(n),
        ..RenderSettings::default()
    };
    // Blending straight into the narrow targets, to find where each breaks:
    // RGBA8 rounds every slab to 8 bits (a slab under half a step vanishes),
    // lavapipe's half-float blend rounds toward zero. The renderer's
    // capacity for each format must lie below the first failing N.
    for fmt in [TargetFormat::Rgba8, TargetFormat::Rgba16f] {
        let mut first_bad = None;
        for n in [2u32, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048] {
            let s = settings(RenderPath::Raster, n);
            let g = render_gpu_in_target(&v, &tf, &face_on_ortho(), &s, 32, 32, fmt);
            let err = centre_error(&g.gpu, want, 32, 8);
            eprintln!(
                "thin: raster {fmt:?} blending in target, N={n}: {:.2} LSB",
                err / LSB
            );
            if err > LSB && first_bad.is_none() {
                first_bad = Some(n);
            }
        }
        let cap = blend_capacity(fmt);
        eprintln!("thin: raster {fmt:?} first exceeds 1 LSB at N = {first_bad:?}; capacity {cap}");
        let bad =
            first_bad.unwrap_or_else(|| panic!("{fmt:?} was expected to break for thin slabs"));
        assert!(
            cap < bad,
            "{fmt:?}: capacity {cap} but already {bad} slices exceed 1 LSB"
        );
    }
    // What a caller gets: every path and format within one 8-bit step of
    // the analytic value at every N (the contract), the narrow
    // raster targets through promotion to an f32 scratch target.
    let mut failures = Vec::new();
    for path in [RenderPath::Raster, RenderPath::Compute] {
        for fmt in TargetFormat::ALL {
            for n in [64u32, 128, 256, 512, 1024, 2048] {
                let g = render_gpu(&v, &tf, &face_on_ortho(), &settings(path, n), 32, 32, fmt);
                let err = centre_error(&g.gpu, want, 32, 8);
                eprintln!(
                    "thin: {path:?} {fmt:?} N={n}: max error {:.2} LSB",
                    err / LSB
                );
                if err > LSB {
                    failures.push(format!("{path:?} {fmt:?} N={n}: {:.2} LSB", err / LSB));
                }
                let promoted = g.info.note.is_some();
                let expect = path == RenderPath::Raster && n > blend_capacity(fmt);
                assert_eq!(
                    promoted, expect,
                    "{path:?} {fmt:?} N={n}: note {:?}",
                    g.info.note
                );
            }
        }
    }
    assert!(failures.is_empty(), "over 1 LSB: {failures:?}");
}

#[test]
fn slice_count_doubling_changes_under_one_lsb() {
    // A smooth field and a smooth TF: once the slabs are thin against the
    // field's variation, N and 2N slices sample the same integral and must
    // agree within one 8-bit step (f32 target, so only discretization is
    // measured). Both are also reported against the reference.
    let v = sphere(32);
    let tf = preset("grey").unwrap();
    let cam = Camera::default();
    let r = reference_image(&v, &tf, &cam, 48);
    let mut prev: Option<Vec<[f32; 4]>> = None;
    for n in [128u32, 256, 512, 1024] {
        let s = RenderSettings {
            slices: Some(n),
            ..RenderSettings::default()
        };
        let g = render_gpu(&v, &tf, &cam, &s, 48, 48, TargetFormat::Rgba32f).gpu;
        let m = compare(&g, &r);
        eprintln!(
            "invariance: N={n}: vs reference rmse {:.2e}, max {:.3} LSB",
            m.rmse, m.max_lsb
        );
        if let Some(p) = &prev {
            let d = compare(&g, p);
            eprintln!("invariance: N={n} vs N/2: max {:.3} LSB", d.max_lsb);
            assert!(d.max_lsb <= 1.0, "N={n} vs {}: {} LSB", n / 2, d.max_lsb);
        }
        assert_eq!(m.nan, 0);
        prev = Some(g);
    }
}

#[test]
fn opaque_and_zero_thickness_slabs_make_no_nan() {
    // τ so large that every slab has α = 1 in f32 (the pre-integration
    // table saturates and its rescale takes a log of 1 − α = 0), and a box
    // one voxel thin seen edge-on (slabs of zero length at its faces):
    // every pixel must stay finite. Opaque pixels must equal E exactly up
    // to f32 rounding, as the reference says (C = E for α = 1).
    let e = [0.8f32, 0.4, 0.2];
    let cube = field(16, |_, _, _| 0.5);
    let tf = tf_const(1e30, e);
    let cam = Camera::default();
    let want = reference_image(&cube, &tf, &cam, 32);
    let thin = {
        let d = volscope::volume::Dims::new(16, 16, 1);
        volscope::volume::Volume::new(d, 1, volscope::volume::Samples::F32(vec![0.5; 256].into()))
            .unwrap()
    };
    let edge_on = Camera {
        azimuth_deg: 90.0,
        elevation_deg: 0.0,
        ..Camera::default()
    };
    for path in [RenderPath::Raster, RenderPath::Compute] {
        for classify in [Classify::Post, Classify::Preint] {
            let s = RenderSettings {
                path,
                classify,
                ..RenderSettings::default()
            };
            for fmt in TargetFormat::ALL {
                let g = render_gpu(&cube, &tf, &cam, &s, 32, 32, fmt).gpu;
                let m = compare(&g, &want);
                eprintln!("opaque: {path:?} {classify:?} {fmt:?}: {m:?}");
                assert_eq!((m.nan, m.inf), (0, 0), "{path:?} {classify:?} {fmt:?}");
                // Interior pixels: α = 1 and C = E; edge pixels see the
                // silhouette, where one sample more or less flips them.
                let centre = centre_error(&g, [e[0] as f64, e[1] as f64, e[2] as f64, 1.0], 32, 8);
                let tol = if fmt == TargetFormat::Rgba8 {
                    0.5 * LSB
                } else {
                    1e-3
                };
                assert!(centre <= tol, "{path:?} {classify:?} {fmt:?}: {centre}");
                let t = render_gpu(&thin, &tf, &edge_on, &s, 32, 32, fmt).gpu;
                let mt = compare(&t, &vec![[0.0f64; 4]; t.len()]);
                assert_eq!(
                    (mt.nan, mt.inf),
                    (0, 0),
                    "thin {path:?} {classify:?} {fmt:?}"
                );
            }
        }
    }
}

#[test]
fn wide_angle_perspective_of_a_uniform_cube() {
    // 90° field of view from close by: rays at the image corners run ~35°
    // off the view axis, so each slab is Δ/cos θ long along them. The
    // per-pixel optical depth must be τ·L_ray (the reference), within one
    // 8-bit step. Slabs are thin (N = 1024) so that the partial slab at each
    // face (at most τΔ/cos θ ≈ 2e-3 here) stays inside that step.
    let v = field(32, |_, _, _| 0.5);
    let tf = tf_const(0.03, [1.0, 0.7, 0.4]);
    let cam = Camera {
        azimuth_deg: 0.0,
        elevation_deg: 0.0,
        distance: 1.6,
        fov_y_deg: 90.0,
        ..Camera::default()
    };
    let want = reference_image(&v, &tf, &cam, 64);
    for path in [RenderPath::Raster, RenderPath::Compute] {
        let s = RenderSettings {
            path,
            slices: Some(1024),
            ..RenderSettings::default()
        };
        let g = render_gpu(&v, &tf, &cam, &s, 64, 64, TargetFormat::Rgba32f).gpu;
        let m = compare(&g, &want);
        eprintln!("wide fov: {path:?}: {m:?}");
        assert!(mean_alpha(&want) > 0.01, "the image is empty");
        assert!(m.max_lsb <= 1.0, "{path:?}: {} LSB", m.max_lsb);
    }
}

#[test]
fn camera_inside_the_volume_matches_the_reference() {
    // The eye sits inside the box: rays start at the near plane (as the
    // reference's do) and slices are clipped there. Within one 8-bit step
    // at N = 1024 (f32 target; the slab discretization of this smooth
    // field is far below that).
    let v = sphere(32);
    let tf = preset("grey").unwrap();
    let cam = Camera {
        distance: 0.2,
        fov_y_deg: 70.0,
        ..Camera::default()
    };
    let want = reference_image(&v, &tf, &cam, 48);
    for path in [RenderPath::Raster, RenderPath::Compute] {
        let s = RenderSettings {
            path,
            slices: Some(1024),
            ..RenderSettings::default()
        };
        let g = render_gpu(&v, &tf, &cam, &s, 48, 48, TargetFormat::Rgba32f).gpu;
        let m = compare(&g, &want);
        eprintln!("inside: {path:?}: {m:?}");
        assert!(mean_alpha(&want) > 0.01);
        assert!(m.max_lsb <= 1.0, "{path:?}: {} LSB", m.max_lsb);
    }
}

#[test]
fn early_termination_error_is_bounded() {
    // Stopping a ray at opacity α_thr drops at most (1 − α_thr)·E_max of
    // colour (and the same of α): measured against the same render without
    // termination, on a dense field.
    let v = sphere(32);
    let mut tf = preset("hot").unwrap();
    for p in &mut tf.opacity {
        p.tau *= 20.0;
    }
    let e_max = tf
        .colour
        .iter()
        .flat_map(|p| p.rgb)
        .fold(0.0f32, f32::max)
        .max(1.0) as f64;
    let cam = Camera::default();
    let base = RenderSettings {
        path: RenderPath::Compute,
        ..RenderSettings::default()
    };
    let full = render_gpu(&v, &tf, &cam, &base, 48, 48, TargetFormat::Rgba32f).gpu;
    let want = reference_image(&v, &tf, &cam, 48);
    for thr in [0.95f32, 0.99, 0.995, 0.999] {
        let s = RenderSettings {
            termination: thr,
            ..base.clone()
        };
        let g = render_gpu(&v, &tf, &cam, &s, 48, 48, TargetFormat::Rgba32f).gpu;
        let d = compare(&g, &full);
        let r = compare(&g, &want);
        let bound = (1.0 - thr as f64) * e_max;
        eprintln!(
            "termination {thr}: vs full {:.2e} (bound {bound:.2e}), vs reference {:.3} LSB",
            d.max_abs, r.max_lsb
        );
        // f32 compositing noise on top of the bound: 1e-5.
        assert!(d.max_abs <= bound + 1e-5, "{thr}: {} > {bound}", d.max_abs);
    }
}

#[test]
fn preintegration_beats_post_classification_on_a_narrow_spike() {
    // The spike preset's shell (τ = 3 over 1% of the value range) on a
    // smooth field: post-classification misses the shell between samples,
    // pre-integration integrates it inside each slab. Claimed: RMSE of
    // pre-integration at N ≤ RMSE of post-classification at 2N, and
    // neither grows as N doubles. The f32 target and the compute path
    // measure sampling alone; 1e-5 of slack for "never grows" is the f32
    // compositing floor (RMSE moves by ~1e-6 between runs of equal error).
    let v = turbulence(32);
    let tf = preset("spike").unwrap();
    let cam = Camera::default();
    let want = reference_image(&v, &tf, &cam, 48);
    assert!(mean_alpha(&want) > 0.01);
    let mut err = std::collections::BTreeMap::new();
    for classify in [Classify::Post, Classify::Preint] {
        for n in [32u32, 64, 128, 256, 512] {
            let s = RenderSettings {
                path: RenderPath::Compute,
                classify,
                slices: Some(n),
                ..RenderSettings::default()
            };
            let g = render_gpu(&v, &tf, &cam, &s, 48, 48, TargetFormat::Rgba32f).gpu;
            let m = compare(&g, &want);
            eprintln!(
                "spike: {classify:?} N={n}: rmse {:.3e}, max {:.2} LSB",
                m.rmse, m.max_lsb
            );
            assert_eq!(m.nan, 0);
            err.insert((classify == Classify::Preint, n), m.rmse);
        }
    }
    for n in [32u32, 64, 128, 256] {
        let (pre, post2) = (err[&(true, n)], err[&(false, 2 * n)]);
        assert!(
            pre <= post2,
            "preint at {n}: {pre} > post at {}: {post2}",
            2 * n
        );
        for p in [false, true] {
            let (a, b) = (err[&(p, n)], err[&(p, 2 * n)]);
            assert!(
                b <= a + 1e-5,
                "preint={p}: error grew from {a} at {n} to {b} at {}",
                2 * n
            );
        }
    }
}
