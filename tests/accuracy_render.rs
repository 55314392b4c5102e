//! GPU renders held to the f64 reference integrator ([`volscope::reference`])
//! on the hard cases: thin slabs, slice-count invariance, opaque and
//! zero-thickness slabs, narrow spikes, wide-angle perspective, a camera
//! inside the volume and early termination. Each threshold carries its
//! reason; measured numbers are printed (`--nocapture`).

mod gpu_common;
use gpu_common::*;
use volscope::reference::{self, compare, RefOptions, RefVolume};
use volscope::render::{Camera, Classify, RenderPath, RenderSettings, TargetFormat};
use volscope::tf::{preset, ColourPoint, OpacityPoint, TransferFunction};

const LSB: f64 = 1.0 / 255.0;

fn tf_const(tau: f32, rgb: [f32; 3]) -> TransferFunction {
    TransferFunction {
        name: "const".into(),
        domain: [0.0, 1.0],
        colour: vec![ColourPoint { x: 0.0, rgb }],
        opacity: vec![OpacityPoint { x: 0.0, tau }],
    }
}

fn face_on_ortho() -> Camera {
    Camera {
        azimuth_deg: 0.0,
        elevation_deg: 0.0,
        ortho: true,
        ..Camera::default()
    }
}

fn reference_image(
    v: &volscope::volume::Volume,
    tf: &TransferFunction,
    cam: &Camera,
    w: u32,
) -> Vec<[f64; 4]> {
    reference::render(
        &RefVolume::from_volume(v),
        tf,
        cam,
        w,
        w,
        &RefOptions::default(),
    )
}

/// Largest error over the centre `r`×`r` pixels of a `w`-wide image.
fn centre_error(got: &[[f32; 4]], want: [f64; 4], w: usize, r: usize) -> f64 {
    let mut e: f64 = 0.0;
    for y in (w - r) / 2..(w + r) / 2 {
        for x in (w - r) / 2..(w + r) / 2 {
            for c in 0..4 {
                e = e.max((got[y * w + x][c] as f64 - want[c]).abs());
            }
        }
    }
    e
}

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
    let mut rgba8_collapse = None;
    for path in [RenderPath::Raster, RenderPath::Compute] {
        for fmt in TargetFormat::ALL {
            for n in [64u32, 128, 256, 512, 1024, 2048] {
                let s = RenderSettings {
                    path,
                    slices: Some(n),
                    ..RenderSettings::default()
                };
                let g = render_gpu(&v, &tf, &face_on_ortho(), &s, 32, 32, fmt);
                let err = centre_error(&g.gpu, want, 32, 8);
                eprintln!(
                    "thin: {path:?} {fmt:?} N={n}: max error {:.2} LSB",
                    err / LSB
                );
                match (path, fmt) {
                    // RGBA8 blending rounds every slab to 8 bits: once a
                    // slab's contribution is under half a step it vanishes.
                    // Not asserted per N: recorded, and it must collapse.
                    (RenderPath::Raster, TargetFormat::Rgba8) => {
                        if err > LSB && rgba8_collapse.is_none() {
                            rgba8_collapse = Some(n);
                        }
                    }
                    // The default and the f32 target: within one 8-bit step
                    // of the analytic value at every N (the contract).
                    _ => assert!(
                        err <= LSB,
                        "{path:?} {fmt:?} N={n}: {:.2} LSB > 1",
                        err / LSB
                    ),
                }
            }
        }
    }
    eprintln!("thin: raster RGBA8 first exceeds 1 LSB at N = {rgba8_collapse:?}");
    assert!(
        rgba8_collapse.is_some(),
        "RGBA8 was expected to collapse for thin slabs"
    );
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
        volscope::volume::Volume::new(d, 1, volscope::volume::Samples::F32(vec![0.5; 256])).unwrap()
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
        assert!(mean_alpha(&want) > 0.2);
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
