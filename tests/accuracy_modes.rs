//! The non-composite modes held to the f64 reference
//! ([`volscope::reference::modes`]): MIP, MinIP, average and depth-cued MIP
//! at the renderer's own sample points and against dense sampling; the
//! iso-surface's position on a distance-field sphere against the exact
//! crossing; its normals against the analytic ones; and lit images (iso and
//! shaded composite) against a CPU f64 render of the same lighting. Each
//! threshold carries its reason; measured numbers are printed
//! (`--nocapture`).

mod gpu_common;
use glam::DVec3;
use gpu_common::*;
use volscope::reference::modes::{
    iso_crossing, render_lit, render_projection, Lighting, Lit, Projection, Sampling,
};
use volscope::reference::{compare, ray_interval, RefVolume};
use volscope::render::{
    Camera, Light, ModeParams, RenderMode, RenderPath, RenderSettings, TargetFormat,
};
use volscope::tf::preset;

const LSB: f64 = 1.0 / 255.0;

/// Error over the pixels both images cover, in 8-bit steps (max) and RMS,
/// and how many pixels only one of them covers. A ray that clips a corner
/// of the box can hold no plane inside it while dense sampling still finds
/// one: such pixels are counted, not compared.
fn covered_error(got: &[[f32; 4]], want: &[[f64; 4]]) -> (f64, f64, usize) {
    let (mut max, mut se, mut n, mut only) = (0.0f64, 0.0, 0usize, 0usize);
    for (g, w) in got.iter().zip(want) {
        if (g[3] > 0.5) != (w[3] > 0.5) {
            only += 1;
            continue;
        }
        for c in 0..3 {
            let e = g[c] as f64 - w[c];
            max = max.max(e.abs());
            se += e * e;
            n += 1;
        }
    }
    (max / LSB, (se / n.max(1) as f64).sqrt(), only)
}

fn settings(mode: RenderMode, spacing: f64, params: ModeParams) -> RenderSettings {
    RenderSettings {
        path: RenderPath::Compute,
        mode,
        spacing,
        params,
        ..RenderSettings::default()
    }
}

fn face_on_ortho() -> Camera {
    Camera {
        azimuth_deg: 0.0,
        elevation_deg: 0.0,
        ortho: true,
        ortho_half_height: 0.8,
        ..Camera::default()
    }
}

/// A field with an off-centre maximum and minimum and smooth variation,
/// so every projection has something to find inside the box.
fn blobs(n: u32) -> volscope::volume::Volume {
    field(n, |x, y, z| {
        let g = |cx: f64, cy: f64, cz: f64, s: f64| {
            (-((x - cx).powi(2) + (y - cy).powi(2) + (z - cz).powi(2)) / (2.0 * s * s)).exp()
        };
        (0.5 + 0.45 * g(0.35, 0.6, 0.4, 0.12) - 0.4 * g(0.65, 0.4, 0.6, 0.1)
            + 0.05 * (9.0 * x).sin() * (7.0 * y).cos())
        .clamp(0.0, 1.0)
    })
}

#[test]
fn projections_match_the_reference_at_the_same_samples_and_converge() {
    let v = blobs(32);
    let tf = preset("hot").unwrap();
    let rv = RefVolume::from_volume(&v);
    let cam = Camera::default();
    let (w, h) = (48u32, 48u32);
    for (mode, proj, cue) in [
        (RenderMode::Mip, Projection::Max, 0.0),
        (RenderMode::Minip, Projection::Min, 0.0),
        (RenderMode::Average, Projection::Mean, 0.0),
        (RenderMode::Mip, Projection::CuedMax(2.0), 2.0),
    ] {
        let params = ModeParams {
            depth_cue: cue,
            ..ModeParams::default()
        };
        // The converged answer, once per projection.
        let dense = render_projection(
            &rv,
            &tf,
            &cam,
            (w, h),
            proj,
            Sampling::Dense { step: 1.0 / 32.0 },
        );
        let mut fine_err = Vec::new();
        let mut fine_max = Vec::new();
        for spacing in [1.0, 0.5, 0.125] {
            let g = render_gpu(
                &v,
                &tf,
                &cam,
                &settings(mode, spacing, params),
                w,
                h,
                TargetFormat::Rgba32f,
            );
            let plan = g.info.plan;
            let same = render_projection(
                &rv,
                &tf,
                &cam,
                (w, h),
                proj,
                Sampling::Planes {
                    first: plan.first,
                    delta: plan.delta,
                },
            );
            let m = compare(&g.gpu, &same);
            println!(
                "{mode:?} {proj:?} spacing {spacing}: vs same samples max {:.2} LSB rmse {:.2e}",
                m.max_lsb, m.rmse
            );
            // Same sample points: what is left is f32 against f64 and the
            // texture unit's interpolation weights (8 fractional bits on
            // hardware: ≤ 1/512 of a neighbour difference, here < 0.1
            // LSB), plus the table's linear interpolation in f32. Two LSB
            // covers them with room.
            assert!(m.max_lsb <= 2.0, "{mode:?} {proj:?} at {spacing}: {m:?}");
            assert!(
                g.gpu.iter().filter(|p| p[3] > 0.5).count() > (w * h / 4) as usize,
                "{mode:?}: the box covers too few pixels"
            );
            let (max, rmse, only) = covered_error(&g.gpu, &dense);
            println!(
                "{mode:?} {proj:?} spacing {spacing}: vs dense max {max:.2} LSB rmse {rmse:.2e}, {only} corner pixels"
            );
            assert!(
                only <= (w * h / 50) as usize,
                "{mode:?}: {only} pixels covered by one image only"
            );
            fine_err.push(rmse);
            fine_max.push(max);
        }
        // The sampling error shrinks as the spacing does (the image does
        // not change with slice count beyond it), and at 1/8 voxel it is
        // below 2 LSB anywhere: the worst pixels have their extremum on the
        // box face, which the first plane misses by up to a spacing, times
        // the hot table's slope (about 3 per unit of value).
        assert!(
            fine_err[2] <= fine_err[0] + 1e-6,
            "{mode:?} {proj:?}: error did not shrink with spacing: {fine_err:?}"
        );
        let max = fine_max[2];
        // Depth cueing puts the maximum at the box entry more often than
        // not, and the first plane lies up to a spacing inside it: first
        // order in the spacing (19, 9, 2.3 LSB at 1, 1/2, 1/8 voxel).
        let bound = if cue > 0.0 { 3.0 } else { 2.0 };
        assert!(
            max <= bound,
            "{mode:?} {proj:?} at 1/8 voxel vs dense: {max} LSB"
        );
    }
}

#[test]
fn minip_and_mip_differ_and_average_lies_between() {
    // The three projections of one ray are ordered min ≤ mean ≤ max, so
    // their images through a monotonic grey ramp are too: a swap of two
    // modes or a sign slip fails here.
    let v = blobs(32);
    let tf = preset("grey").unwrap();
    let cam = face_on_ortho();
    let r = |mode| {
        render_gpu(
            &v,
            &tf,
            &cam,
            &settings(mode, 0.5, ModeParams::default()),
            32,
            32,
            TargetFormat::Rgba32f,
        )
        .gpu
    };
    let (mx, mn, av) = (
        r(RenderMode::Mip),
        r(RenderMode::Minip),
        r(RenderMode::Average),
    );
    let mut gap = 0.0f32;
    for i in 0..mx.len() {
        if mx[i][3] < 0.5 {
            continue;
        }
        assert!(
            mn[i][0] <= av[i][0] + 1e-5 && av[i][0] <= mx[i][0] + 1e-5,
            "pixel {i}"
        );
        gap = gap.max(mx[i][0] - mn[i][0]);
    }
    assert!(gap > 0.3, "MIP and MinIP barely differ: {gap}");
}

/// A distance field: the value is the distance from the box centre in
/// voxels, so the iso-value R is a sphere of radius R voxels.
fn distance_sphere(n: u32) -> volscope::volume::Volume {
    field(n, |x, y, z| {
        n as f64 * ((x - 0.5).powi(2) + (y - 0.5).powi(2) + (z - 0.5).powi(2)).sqrt()
    })
}

const RADIUS: f64 = 10.0;

fn iso_params(light: Light, depth_out: bool) -> ModeParams {
    ModeParams {
        iso: RADIUS,
        light,
        ambient: 0.0,
        diffuse: 1.0,
        specular: 0.0,
        surface: Some([1.0; 3]),
        depth_out,
        ..ModeParams::default()
    }
}

#[test]
fn iso_surface_sits_at_the_exact_crossing() {
    let n = 32;
    let v = distance_sphere(n);
    let rv = RefVolume::from_volume(&v);
    let tf = preset("grey").unwrap().with_domain(0.0, 30.0);
    let cam = face_on_ortho();
    let w = 64u32;
    let g = render_gpu(
        &v,
        &tf,
        &cam,
        &settings(RenderMode::Iso, 0.5, iso_params(Light::Headlight, true)),
        w,
        w,
        TargetFormat::Rgba32f,
    );
    let view = g.info.view;
    let (mut worst, mut hits, mut both_miss, mut radius_err) = (0.0f64, 0usize, 0usize, 0.0f64);
    for y in 0..w {
        for x in 0..w {
            let px = g.gpu[(y * w + x) as usize];
            let (o, d) = view.pixel_ray(x, y);
            let want = ray_interval(&view, rv.half_extent, o, d)
                .and_then(|span| iso_crossing(&rv, (o, d), span, RADIUS, 1.0 / 64.0));
            match (px[3] > 0.5, want) {
                (true, Some(t)) => {
                    let p = o + d * t;
                    let depth_ref = (p - view.eye).dot(view.forward);
                    worst = worst.max((px[0] as f64 - depth_ref).abs());
                    radius_err = radius_err.max((p.length() - RADIUS).abs());
                    hits += 1;
                }
                (false, None) => both_miss += 1,
                // A grazing ray whose crossing the 0.5-voxel samples step
                // over: allowed only where the ray passes within a voxel of
                // the silhouette.
                (hit, _) => {
                    let (o, d) = view.pixel_ray(x, y);
                    let closest = (o - d * o.dot(d)).length();
                    assert!(
                        (closest - RADIUS).abs() < 1.0,
                        "pixel {x},{y}: gpu hit {hit}, ray passes {closest:.2} from the centre"
                    );
                }
            }
        }
    }
    println!(
        "iso: {hits} hits, {both_miss} misses agree; worst depth error {worst:.2e} voxels; \
         exact crossing vs analytic radius {radius_err:.3} voxels"
    );
    // π·10² voxels² over (44/64 voxel)² pixels: 664 expected.
    assert!(hits > 600, "only {hits} hits");
    // 14 bisections of a 0.5-voxel slab leave 3e-5 voxel; hardware
    // filtering weights (1/256 texel) move a crossing of this unit-gradient
    // field by up to ~2e-3 voxel. 5e-3 voxel holds either.
    assert!(worst < 5e-3, "surface off by {worst} voxels");
    // Trilinear interpolation of |p| overestimates off the grid by at most
    // h²/(8R)·3 ≈ 0.04 voxel at R = 10, so the surface itself is within
    // that of the analytic sphere.
    assert!(radius_err < 0.05, "crossing off the sphere by {radius_err}");
}

#[test]
fn iso_normals_match_the_analytic_sphere() {
    let n = 32;
    let v = distance_sphere(n);
    let rv = RefVolume::from_volume(&v);
    let tf = preset("grey").unwrap().with_domain(0.0, 30.0);
    let cam = face_on_ortho();
    let w = 64u32;
    let run = |light: Light, depth: bool| {
        render_gpu(
            &v,
            &tf,
            &cam,
            &settings(RenderMode::Iso, 0.5, iso_params(light, depth)),
            w,
            w,
            TargetFormat::Rgba32f,
        )
    };
    let depth = run(Light::Headlight, true);
    let lit = |d: [f64; 3]| run(Light::Fixed(d), false).gpu;
    let (px, nx, py, ny, pz) = (
        lit([1.0, 0.0, 0.0]),
        lit([-1.0, 0.0, 0.0]),
        lit([0.0, 1.0, 0.0]),
        lit([0.0, -1.0, 0.0]),
        lit([0.0, 0.0, 1.0]),
    );
    let view = depth.info.view;
    let (mut worst, mut worst_ref, mut sum, mut count) = (0.0f64, 0.0f64, 0.0, 0usize);
    for i in 0..(w * w) as usize {
        if depth.gpu[i][3] < 0.5 {
            continue;
        }
        let (x, y) = (i as u32 % w, i as u32 / w);
        let (o, d) = view.pixel_ray(x, y);
        let t = (depth.gpu[i][0] as f64 - view.origin_depth(o)) / d.dot(view.forward);
        let p = o + d * t;
        // Skip the rim, where the normal is nearly perpendicular to the
        // view and a pixel spans a large angle.
        if p.z < 0.3 * RADIUS {
            continue;
        }
        // For a unit normal, n·e = max(n·e, 0) − max(−n·e, 0).
        let g = DVec3::new(
            (px[i][0] - nx[i][0]) as f64,
            (py[i][0] - ny[i][0]) as f64,
            pz[i][0] as f64,
        );
        let analytic = p.normalize();
        let a = g.angle_between(analytic).to_degrees();
        let r = g.angle_between(rv.gradient(p)).to_degrees();
        worst = worst.max(a);
        worst_ref = worst_ref.max(r);
        sum += a;
        count += 1;
    }
    println!(
        "normals over {count} pixels: mean {:.3}°, worst {worst:.3}° vs analytic; \
         worst {worst_ref:.3}° vs the f64 central differences",
        sum / count as f64
    );
    assert!(count > 400, "{count} pixels");
    // Same operator in f64: only f32 rounding and filtering weights
    // separate them.
    assert!(worst_ref < 0.5, "GPU normals vs f64 operator: {worst_ref}°");
    // Central differences one texel apart on trilinear samples of |p|:
    // the field's curvature (1/R per voxel) bends the difference quotient
    // by O(h²/R²), a fraction of a degree at R = 10 voxels; 2° bounds it.
    assert!(worst < 2.0, "normals off the sphere's by {worst}°");
}

#[test]
fn lit_images_match_a_cpu_render_of_the_same_lighting() {
    let light = Lighting {
        light: None,
        ambient: 0.2,
        diffuse: 0.7,
        specular: 0.3,
        shininess: 32.0,
    };
    let params = ModeParams {
        ambient: 0.2,
        diffuse: 0.7,
        specular: 0.3,
        shininess: 32.0,
        ..ModeParams::default()
    };
    let cam = Camera::default();
    let w = 48u32;
    // Iso-surface of the distance sphere, coloured by the TF at the iso.
    let v = distance_sphere(32);
    let rv = RefVolume::from_volume(&v);
    let tf = preset("hot").unwrap().with_domain(0.0, 30.0);
    let p = ModeParams {
        iso: RADIUS,
        surface: None,
        ..params
    };
    let g = render_gpu(
        &v,
        &tf,
        &cam,
        &settings(RenderMode::Iso, 0.5, p),
        w,
        w,
        TargetFormat::Rgba32f,
    );
    let colour = tf.colour_at(tf.normalize(RADIUS));
    let want = render_lit(
        &rv,
        &tf,
        &cam,
        (w, w),
        &light,
        Lit::Iso {
            iso: RADIUS,
            colour,
            step: 1.0 / 64.0,
        },
    );
    let (mut worst, mut rim) = (0.0f64, 0usize);
    for (a, b) in g.gpu.iter().zip(&want) {
        if (a[3] > 0.5) != (b[3] > 0.5) {
            rim += 1;
            continue;
        }
        for c in 0..3 {
            worst = worst.max((a[c] as f64 - b[c]).abs());
        }
    }
    println!(
        "iso lit: worst {:.2} LSB, {rim} silhouette pixels differ",
        worst / LSB
    );
    // A shininess-32 highlight turns a 0.1° normal difference into ~0.5
    // LSB; 3 LSB bounds it. Silhouette pixels (grazing rays the samples
    // step over) are few.
    assert!(worst <= 3.0 * LSB, "iso lit: {} LSB", worst / LSB);
    assert!(rim <= 12, "{rim} silhouette pixels differ");

    // Shaded composite of the soft sphere, same planes, then dense.
    let v = sphere(32);
    let rv = RefVolume::from_volume(&v);
    let mut tf = preset("hot").unwrap();
    for o in &mut tf.opacity {
        o.tau *= 2.0;
    }
    for fixed in [None, Some([0.3, 0.8, 0.52])] {
        let (pl, ll) = match fixed {
            None => (Light::Headlight, None),
            Some(d) => {
                let d = DVec3::from(d).normalize();
                (Light::Fixed(d.to_array()), Some(d))
            }
        };
        let p = ModeParams {
            light: pl,
            ..params
        };
        let l = Lighting { light: ll, ..light };
        let mut dense_err = Vec::new();
        for spacing in [1.0, 0.5, 0.25] {
            let g = render_gpu(
                &v,
                &tf,
                &cam,
                &settings(RenderMode::Shaded, spacing, p),
                w,
                w,
                TargetFormat::Rgba32f,
            );
            let plan = g.info.plan;
            let same = render_lit(
                &rv,
                &tf,
                &cam,
                (w, w),
                &l,
                Lit::Shaded(Sampling::Planes {
                    first: plan.first,
                    delta: plan.delta,
                }),
            );
            let m = compare(&g.gpu, &same);
            let dense = render_lit(
                &rv,
                &tf,
                &cam,
                (w, w),
                &l,
                Lit::Shaded(Sampling::Dense { step: 1.0 / 32.0 }),
            );
            let md = compare(&g.gpu, &dense);
            println!(
                "shaded {fixed:?} spacing {spacing}: same samples max {:.2} LSB; dense max {:.2} LSB rmse {:.2e}",
                m.max_lsb, md.max_lsb, md.rmse
            );
            // Same slabs: f32 against f64 over ~60 slabs and the lighting
            // of each (a highlight amplifies gradient rounding).
            assert!(m.max_lsb <= 2.0, "shaded at {spacing}: {m:?}");
            dense_err.push(md.rmse);
        }
        // Post-classified sampling error is first order in the spacing.
        assert!(
            dense_err[2] < dense_err[0],
            "shaded error did not shrink: {dense_err:?}"
        );
    }
}
