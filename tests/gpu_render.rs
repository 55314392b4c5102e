//! Golden renders on lavapipe against the f64 CPU implementation of the same
//! slicing, plus analytic and invariance checks. Images of each run land in
//! $TMPDIR/volscope-gpu-tests (with |difference| images when a test fails).

mod gpu_common;
use gpu_common::*;
use volscope::render::{
    Address, Camera, ChannelMode, Classify, Filter, RenderPath, RenderSettings, TargetFormat,
};
use volscope::tf::{preset, ColourPoint, OpacityPoint, TransferFunction};
use volscope::volume::{Dims, Samples, Volume};

/// Compare, save both images and a difference image, and assert.
fn check<A: Copy + Into<f64>, B: Copy + Into<f64>>(
    name: &str,
    got: &[[A; 4]],
    want: &[[B; 4]],
    w: u32,
    h: u32,
    tol: f64,
) {
    let dir = out_dir();
    save_png(&dir.join(format!("{name}_got.png")), got, w, h);
    save_png(&dir.join(format!("{name}_want.png")), want, w, h);
    let (d, i) = max_diff(got, want);
    eprintln!("{name}: max difference {d:.3e} at pixel {i}");
    if d > tol {
        save_diff(&dir.join(format!("{name}_diff.png")), got, want, w, h, 50.0);
    }
    assert!(
        d <= tol,
        "{name}: {d} > {tol} at pixel ({}, {}); images in {}",
        i % w as usize,
        i / w as usize,
        dir.display()
    );
}

// Tolerances, and why:
// - F32_TARGET: an Rgba32Float target holds the GPU's f32 arithmetic; lavapipe
//   filters float textures in f32 and JIT-compiles the shader for the host
//   CPU (FMA contraction, exp/log approximations), so a few 1e-6 remain.
//   1e-4 leaves room for another LLVM version without hiding real errors.
const F32_TARGET: f64 = 1e-4;
// - F16_TARGET: an Rgba16Float target rounds the blended colour to 11 bits
//   after every slice. lavapipe rounds those stores toward zero (measured: a
//   mean signed error of −1.7e-3 in α on this test), so the half-ulp bias of
//   each slice accumulates to about ulp / (2·α_slice) ≈ 1e-2 for thin slabs,
//   instead of averaging out. Hence 4/255 for the half-float target; the
//   f32 target is held to F32_TARGET.
const F16_TARGET: f64 = 4.0 / 255.0;

fn tf_const(tau: f32, rgb: [f32; 3]) -> TransferFunction {
    TransferFunction {
        name: "const".into(),
        domain: [0.0, 1.0],
        colour: vec![ColourPoint { x: 0.0, rgb }],
        opacity: vec![OpacityPoint { x: 0.0, tau }],
    }
}

#[test]
fn sphere_raster_matches_cpu_reference() {
    let v = sphere(32);
    let tf = preset("hot").unwrap();
    let (cam, s) = (Camera::default(), RenderSettings::default());
    let g = render_gpu(&v, &tf, &cam, &s, 64, 64, TargetFormat::Rgba32f);
    let c = render_cpu(&v, &tf, &cam, &s, 64, 64);
    assert!(mean_alpha(&g.gpu) > 0.01, "the image is empty");
    check("sphere_raster", &g.gpu, &c, 64, 64, F32_TARGET);
}

#[test]
fn f16_target_is_within_its_quantization() {
    let v = turbulence(32);
    let tf = preset("hot").unwrap();
    let (cam, s) = (Camera::default(), RenderSettings::default());
    let g = render_gpu(&v, &tf, &cam, &s, 64, 64, TargetFormat::Rgba16f);
    let c = render_cpu(&v, &tf, &cam, &s, 64, 64);
    check("turbulence_f16", &g.gpu, &c, 64, 64, F16_TARGET);
}

#[test]
fn u8_volume_matches_cpu_reference() {
    // R8Unorm texels; lavapipe filters unorm8 with 8-bit fixed-point
    // weights, so a sample may be off by up to 1/256 of a neighbour
    // difference: with this smooth field that is < 1e-3 in value, and the
    // image error stays under 2/255.
    let f = turbulence(32);
    let vals = f.data().to_f32(false);
    let mut v = Volume::new(
        f.dims(),
        1,
        Samples::U8(vals.iter().map(|x| (x * 255.0).round() as u8).collect()),
    )
    .unwrap();
    v.normalized = true;
    let tf = preset("grey").unwrap();
    let (cam, s) = (Camera::default(), RenderSettings::default());
    let g = render_gpu(&v, &tf, &cam, &s, 64, 64, TargetFormat::Rgba32f);
    let c = render_cpu(&v, &tf, &cam, &s, 64, 64);
    check("u8_raster", &g.gpu, &c, 64, 64, 2.0 / 255.0);
}

#[test]
fn homogeneous_cube_matches_the_analytic_opacity() {
    // Face-on orthographic: every ray crosses L = 32 voxels in exactly
    // 64 slabs of Δ = 0.5, so α = 1 − e^{−τL} and C = E·α with no
    // discretization error at all.
    let v = field(32, |_, _, _| 0.5);
    let (tau, e) = (0.05f32, [0.9f32, 0.5, 0.2]);
    let tf = tf_const(tau, e);
    let cam = Camera {
        azimuth_deg: 0.0,
        elevation_deg: 0.0,
        ortho: true,
        ..Camera::default()
    };
    let want_a = 1.0 - (-(tau as f64) * 32.0).exp();
    for (path, classify) in [
        (RenderPath::Raster, Classify::Post),
        (RenderPath::Raster, Classify::Preint),
        (RenderPath::Compute, Classify::Post),
    ] {
        let s = RenderSettings {
            path,
            classify,
            ..RenderSettings::default()
        };
        let g = render_gpu(&v, &tf, &cam, &s, 64, 64, TargetFormat::Rgba32f);
        assert_eq!(g.info.plan.count, 64);
        // The centre 16x16 pixels all look through the cube.
        for y in 24..40 {
            for x in 24..40 {
                let p = g.gpu[y * 64 + x];
                // f32 compositing over 64 slabs is ~1e-6; the table's f16
                // entries (2⁻¹¹ relative) move τ = 0.05 by 1.2e-5 and so
                // α = 1 − e^(−τL) by L·e^(−τL)·1.2e-5 = 7.7e-5, and E by
                // up to 2.4e-4 relative.
                assert!(
                    (p[3] as f64 - want_a).abs() < 1.5e-4,
                    "{path:?} {classify:?}: α {} vs {want_a}",
                    p[3]
                );
                for c in 0..3 {
                    assert!((p[c] as f64 - e[c] as f64 * want_a).abs() < 3e-4);
                }
            }
        }
        // Outside the cube's silhouette nothing is drawn.
        assert_eq!(g.gpu[0], [0.0; 4]);
    }
}

#[test]
fn raster_and_compute_agree_without_termination() {
    let v = turbulence(32);
    for (tfn, classify) in [("hot", Classify::Post), ("spike", Classify::Preint)] {
        let tf = preset(tfn).unwrap();
        let cam = Camera::default();
        let base = RenderSettings {
            classify,
            skip_empty: false,
            ..RenderSettings::default()
        };
        let r = render_gpu(&v, &tf, &cam, &base, 64, 64, TargetFormat::Rgba32f);
        let comp = RenderSettings {
            path: RenderPath::Compute,
            ..base.clone()
        };
        let c = render_gpu(&v, &tf, &cam, &comp, 64, 64, TargetFormat::Rgba32f);
        assert!(mean_alpha(&r.gpu) > 0.005, "{tfn}: empty image");
        check(
            &format!("raster_vs_compute_{tfn}"),
            &c.gpu,
            &r.gpu,
            64,
            64,
            1.0 / 255.0,
        );
        // Both in the default half-float target too.
        let r16 = render_gpu(&v, &tf, &cam, &base, 64, 64, TargetFormat::Rgba16f);
        let c16 = render_gpu(&v, &tf, &cam, &comp, 64, 64, TargetFormat::Rgba16f);
        // The compute path rounds to f16 once; the raster path after every
        // slice (see F16_TARGET).
        check(
            &format!("raster_vs_compute16_{tfn}"),
            &c16.gpu,
            &r16.gpu,
            64,
            64,
            F16_TARGET,
        );
    }
}

#[test]
fn compute_matches_cpu_and_skipping_changes_nothing() {
    // A small sphere in a corner of the box leaves most bricks empty.
    let v = field(64, |x, y, z| {
        let r = ((x - 0.25).powi(2) + (y - 0.3).powi(2) + (z - 0.25).powi(2)).sqrt();
        (1.0 - r / 0.12).clamp(0.0, 1.0)
    });
    let tf = preset("hot").unwrap();
    let cam = Camera::default();
    for classify in [Classify::Post, Classify::Preint] {
        let on = RenderSettings {
            path: RenderPath::Compute,
            classify,
            ..RenderSettings::default()
        };
        let off = RenderSettings {
            skip_empty: false,
            ..on.clone()
        };
        let a = render_gpu(&v, &tf, &cam, &on, 64, 64, TargetFormat::Rgba32f);
        let b = render_gpu(&v, &tf, &cam, &off, 64, 64, TargetFormat::Rgba32f);
        let (empty, total) = a.info.empty_bricks.expect("skipping was on");
        eprintln!("{classify:?}: {empty} of {total} bricks empty");
        assert!(empty > total / 2, "{empty} of {total} bricks empty");
        assert!(b.info.empty_bricks.is_none());
        // Skipped bricks contribute exactly zero: only f32 reordering.
        check(&format!("skip_{classify:?}"), &a.gpu, &b.gpu, 64, 64, 1e-6);
        let c = render_cpu(&v, &tf, &cam, &on, 64, 64);
        check(
            &format!("compute_cpu_{classify:?}"),
            &a.gpu,
            &c,
            64,
            64,
            F32_TARGET,
        );
    }
}

#[test]
fn early_termination_stays_within_its_bound() {
    let v = sphere(32);
    let mut tf = preset("grey").unwrap();
    for p in &mut tf.opacity {
        p.tau *= 20.0; // nearly opaque, so termination matters
    }
    let cam = Camera::default();
    let full = RenderSettings {
        path: RenderPath::Compute,
        ..RenderSettings::default()
    };
    let thr = 0.95f32;
    let cut = RenderSettings {
        termination: thr,
        ..full.clone()
    };
    let a = render_gpu(&v, &tf, &cam, &full, 64, 64, TargetFormat::Rgba32f);
    let b = render_gpu(&v, &tf, &cam, &cut, 64, 64, TargetFormat::Rgba32f);
    // The documented bound: what is left behind a terminated ray is at most
    // (1 − α_thr) × the brightest emission (1 for grey).
    let (d, _) = max_diff(&a.gpu, &b.gpu);
    assert!(d > 0.0, "termination never happened");
    assert!(d <= (1.0 - thr as f64) * 1.0 + 1e-6, "{d}");
}

#[test]
fn slice_count_invariance_on_a_smooth_field() {
    let v = sphere(32);
    let tf = preset("grey").unwrap();
    let cam = Camera::default();
    for classify in [Classify::Post, Classify::Preint] {
        let n = |k| RenderSettings {
            classify,
            slices: Some(k),
            ..RenderSettings::default()
        };
        let a = render_gpu(&v, &tf, &cam, &n(256), 64, 64, TargetFormat::Rgba32f);
        let b = render_gpu(&v, &tf, &cam, &n(512), 64, 64, TargetFormat::Rgba32f);
        check(
            &format!("slices_256_512_{classify:?}"),
            &a.gpu,
            &b.gpu,
            64,
            64,
            1.0 / 255.0,
        );
    }
}

#[test]
fn camera_inside_the_volume() {
    let v = turbulence(32);
    let tf = preset("hot").unwrap();
    for path in [RenderPath::Raster, RenderPath::Compute] {
        let cam = Camera {
            distance: 0.25,
            ..Camera::default()
        };
        let s = RenderSettings {
            path,
            ..RenderSettings::default()
        };
        let g = render_gpu(&v, &tf, &cam, &s, 64, 64, TargetFormat::Rgba32f);
        assert!(g.info.view.box_depth.0 < 0.0, "the eye should be inside");
        // Every pixel looks through volume.
        let lit = g.gpu.iter().filter(|p| p[3] > 0.0).count();
        assert!(lit > 64 * 64 * 9 / 10, "{path:?}: only {lit} pixels drawn");
        let c = render_cpu(&v, &tf, &cam, &s, 64, 64);
        check(&format!("inside_{path:?}"), &g.gpu, &c, 64, 64, F32_TARGET);
    }
}

#[test]
fn address_modes_and_tiling_match_the_reference() {
    let v = turbulence(32);
    let tf = preset("hot").unwrap();
    let cam = Camera {
        azimuth_deg: 15.0,
        elevation_deg: 10.0,
        ..Camera::default()
    };
    for filter in [Filter::Nearest, Filter::Trilinear] {
        let s = RenderSettings {
            tile: 1,
            filter,
            address: [Address::Repeat, Address::Mirror, Address::MirrorOnce],
            ..RenderSettings::default()
        };
        let g = render_gpu(&v, &tf, &cam, &s, 64, 64, TargetFormat::Rgba32f);
        let c = render_cpu(&v, &tf, &cam, &s, 64, 64);
        // Nearest sampling picks a texel by floor(): a coordinate within
        // f32 rounding of a texel boundary can land on either side, which
        // changes one sample of one slab (measured 2.5e-4 here).
        let tol = if filter == Filter::Nearest {
            5e-3
        } else {
            F32_TARGET
        };
        check(&format!("tiled_{filter:?}"), &g.gpu, &c, 64, 64, tol);
    }
}

#[test]
fn colour_and_vector_channels_match_the_reference() {
    let n = 24u32;
    let d = Dims::new(n, n, n);
    let mut rgba = Vec::new();
    let mut vec3 = Vec::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let c = |x: u32| (x as f32 + 0.5) / n as f32;
                let (x, y, z) = (c(i), c(j), c(k));
                let r = ((x - 0.5).powi(2) + (y - 0.5).powi(2) + (z - 0.5).powi(2)).sqrt();
                let a = (0.4 - r).clamp(0.0, 0.2);
                rgba.extend_from_slice(&[x, y, 1.0 - z, a]);
                let len = (x - 0.5).hypot(y - 0.5).hypot(z - 0.5).max(1e-3);
                vec3.extend_from_slice(&[
                    0.5 + 0.5 * (x - 0.5) / len,
                    0.5 + 0.5 * (y - 0.5) / len,
                    0.5 + 0.5 * (z - 0.5) / len,
                    a * 3.0,
                ]);
            }
        }
    }
    let colour = Volume::new(d, 4, Samples::F32(rgba.into())).unwrap();
    let vectors = Volume::new(d, 4, Samples::F32(vec3.into())).unwrap();
    let tf = preset("grey").unwrap().with_domain(0.0, 0.6);
    let cam = Camera::default();
    for (name, v, mode) in [
        ("rgba", &colour, ChannelMode::Rgba),
        ("bx2", &vectors, ChannelMode::Bx2),
        ("luminance", &colour, ChannelMode::Luminance),
    ] {
        let s = RenderSettings {
            channel: mode,
            ..RenderSettings::default()
        };
        let g = render_gpu(v, &tf, &cam, &s, 64, 64, TargetFormat::Rgba32f);
        assert!(mean_alpha(&g.gpu) > 0.005, "{name}: empty image");
        let c = render_cpu(v, &tf, &cam, &s, 64, 64);
        check(&format!("channel_{name}"), &g.gpu, &c, 64, 64, F32_TARGET);
    }
}

#[test]
fn quadrilinear_uses_cpu_built_mips() {
    let v = turbulence(32);
    let tf = preset("hot").unwrap();
    let cam = Camera {
        distance: 8.0,
        ..Camera::default()
    };
    let s = RenderSettings {
        filter: Filter::Quadrilinear,
        ..RenderSettings::default()
    };
    let c = ctx();
    let vt = volscope::render::VolumeTexture::new(c, &v, upload_options(&s)).unwrap();
    assert_eq!(vt.mip_levels, 6);
    assert!(vt.notes.iter().any(|n| n.contains("mip")), "{:?}", vt.notes);
    let q = render_gpu(&v, &tf, &cam, &s, 48, 48, TargetFormat::Rgba32f);
    let t = render_gpu(
        &v,
        &tf,
        &cam,
        &RenderSettings::default(),
        48,
        48,
        TargetFormat::Rgba32f,
    );
    assert!(q.gpu.iter().all(|p| p.iter().all(|x| x.is_finite())));
    assert!(mean_alpha(&q.gpu) > 0.005);
    // From far away the mip levels smooth the image but keep its coverage.
    let (qa, ta) = (mean_alpha(&q.gpu), mean_alpha(&t.gpu));
    assert!((qa - ta).abs() < 0.1 * ta, "{qa} vs {ta}");
    let (d, _) = max_diff(&q.gpu, &t.gpu);
    assert!(d > 1e-4, "quadrilinear made no difference");
}

/// A volume of `dims` placed by `cols`/`origin` in RAS whose voxels sample
/// `f` at the world position they stand for.
fn placed(
    dims: Dims,
    cols: [[f64; 3]; 3],
    origin: [f64; 3],
    f: impl Fn([f64; 3]) -> f32,
) -> Volume {
    use volscope::volume::{Frame, Grid};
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

#[test]
fn flipped_and_oblique_volumes_render_where_their_affine_puts_them() {
    // A lopsided blob: right, anterior and up of the centre.
    let f = |p: [f64; 3]| {
        let d = [(p[0] - 4.0) / 6.0, (p[1] - 2.0) / 5.0, (p[2] - 3.0) / 4.0];
        (1.0 - (d[0] * d[0] + d[1] * d[1] + d[2] * d[2])).max(0.0) as f32
    };
    let dims = Dims::new(24, 20, 16);
    let o = [-11.5, -9.5, -7.5];
    let ras = placed(
        dims,
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        o,
        f,
    );
    let las = placed(
        dims,
        [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [11.5, -9.5, -7.5],
        f,
    );
    let t = 20f64.to_radians();
    let oblique = placed(
        dims,
        [
            [t.cos(), t.sin(), 0.0],
            [-t.sin(), t.cos(), 0.0],
            [0.0, 0.0, 1.0],
        ],
        [
            -11.5 * t.cos() + 9.5 * t.sin(),
            -11.5 * t.sin() - 9.5 * t.cos(),
            -7.5,
        ],
        f,
    );
    let tf = preset("hot").unwrap();
    let cam = Camera {
        azimuth_deg: 25.0,
        elevation_deg: 15.0,
        ..Camera::default()
    };
    let s = RenderSettings {
        path: RenderPath::Compute,
        ..RenderSettings::default()
    };
    let (w, h) = (64, 64);
    let g_ras = render_gpu(&ras, &tf, &cam, &s, w, h, TargetFormat::Rgba32f);
    let g_las = render_gpu(&las, &tf, &cam, &s, w, h, TargetFormat::Rgba32f);
    assert!(mean_alpha(&g_ras.gpu) > 0.01, "the image is empty");
    // The flipped file holds the same anatomy: the same picture. The view-
    // aligned slices sample the same world points, so only f32 arithmetic
    // separates the two (measured 2e-7).
    check(
        "placed_las_vs_ras",
        &g_las.gpu,
        &g_ras.gpu,
        w,
        h,
        F32_TARGET,
    );
    // Each placed volume against the f64 slicer seeing the same placement.
    for (name, v) in [("placed_las", &las), ("placed_oblique", &oblique)] {
        let g = render_gpu(v, &tf, &cam, &s, w, h, TargetFormat::Rgba32f);
        let c = render_cpu(v, &tf, &cam, &s, w, h);
        check(name, &g.gpu, &c, w, h, F32_TARGET);
    }
    // Without the affine (the silent left/right swap) the picture changes.
    let mut swapped = placed(
        dims,
        [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [11.5, -9.5, -7.5],
        f,
    );
    swapped.grid = ras.grid;
    let g_sw = render_gpu(&swapped, &tf, &cam, &s, w, h, TargetFormat::Rgba32f);
    let (d, _) = max_diff(&g_sw.gpu, &g_ras.gpu);
    assert!(d > 0.05, "a left/right swap must show ({d})");
}

#[test]
fn every_table_read_draws_the_same_image() {
    // The compute march may read the table from its texture or from a
    // storage buffer (`TableRead`, chosen per device, the override
    // TABLE_IN_BUFFER). Both hold the same f16 bits, so the image is the
    // same.
    use volscope::render::renderer::TableRead;
    use volscope::render::VolumeRenderer;
    let r = VolumeRenderer::with_table(ctx(), [8, 8], TableRead::Buffer).expect("buffer");
    march_draws_the_product_image("buffer", &r);
    // Other workgroup shapes (the override WG_X, WG_Y) draw it too.
    let r = VolumeRenderer::with_table(ctx(), [16, 4], TableRead::Buffer).expect("16x4");
    march_draws_the_product_image("buffer 16x4", &r);
}

/// `fetching` draws what the texture-reading product draws, with skipping
/// on (a sphere leaves most bricks empty) and off, and from inside the
/// volume (a partial first slab).
fn march_draws_the_product_image(name: &str, fetching: &volscope::render::VolumeRenderer) {
    march_draws_the_product_image_within(name, fetching, 1e-6);
}

/// [`march_draws_the_product_image`] to `tol`.
fn march_draws_the_product_image_within(
    name: &str,
    fetching: &volscope::render::VolumeRenderer,
    tol: f64,
) {
    use volscope::render::renderer::{Scene, TableRead};
    use volscope::render::{read_target, Target, TfTextures, VolumeRenderer, VolumeTexture};
    let c = ctx();
    let product = VolumeRenderer::with_table(c, [8, 8], TableRead::Texture).expect("product");
    let v = field(48, |x, y, z| {
        let r = ((x - 0.3).powi(2) + (y - 0.35).powi(2) + (z - 0.3).powi(2)).sqrt();
        (1.0 - r / 0.2).clamp(0.0, 1.0) + 0.3 * (9.0 * x).sin().abs() * (r < 0.2) as u8 as f64
    });
    let tf = preset("hot").unwrap();
    let inside = Camera {
        distance: 0.25,
        ..Camera::default()
    };
    for (cam, skip) in [
        (Camera::default(), true),
        (Camera::default(), false),
        (inside, false),
    ] {
        let s = RenderSettings {
            path: RenderPath::Compute,
            classify: Classify::Post,
            skip_empty: skip,
            ..RenderSettings::default()
        };
        let vt = VolumeTexture::new(c, &v, upload_options(&s)).expect("upload");
        let mut tables = TfTextures::new(c, &tf).expect("tables");
        let draw = |r: &VolumeRenderer, tables: &mut TfTextures| {
            let target = Target::new(c, 64, 64, TargetFormat::Rgba32f).expect("target");
            let scene = Scene {
                volume: &vt,
                camera: &cam,
                settings: &s,
            };
            r.render(c, scene, tables, &target, None).expect("render");
            read_target(c, &target).expect("readback")
        };
        let want = draw(&product, &mut tables);
        let got = draw(fetching, &mut tables);
        let m = mean_alpha(&want);
        eprintln!("mean alpha {m:.4}");
        assert!(m > 0.01, "the sphere is drawn: mean alpha {m}");
        check(
            &format!("{name}_skip{skip}_d{}", cam.distance),
            &got,
            &want,
            64,
            64,
            tol,
        );
    }
}
