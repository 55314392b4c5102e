//! GPU renders held to the f64 reference on colour and on the planes:
//! premultiplied interpolation, tiny per-voxel opacity through the spacing
//! correction, orthogonal planes at texel centres, and the quality plan
//! meeting its error target. Each threshold carries its reason.

mod gpu_common;
use gpu_common::*;
use volscope::render::{Camera, Classify, RenderPath, RenderSettings, TargetFormat};
use volscope::tf::preset;

fn rgba_volume(n: u32, f: impl Fn(u32, u32, u32) -> [f32; 4]) -> volscope::volume::Volume {
    let mut s = Vec::with_capacity((n * n * n * 4) as usize);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                s.extend(f(i, j, k));
            }
        }
    }
    let mut v = volscope::volume::Volume::new(
        volscope::volume::Dims::new(n, n, n),
        4,
        volscope::volume::Samples::F32(s.into()),
    )
    .unwrap();
    v.semantics = volscope::volume::ChannelSemantics::ColourOpacity;
    v
}

#[test]
fn premultiplied_interpolation_has_no_colour_fringe() {
    // Red texels of α = 0.9 beside transparent texels whose colour is
    // garbage green. Interpolating straight colour would mix green into the
    // boundary; interpolating premultiplied colour (what the upload does
    // for colour+opacity volumes) cannot, since green·0 = 0. Threshold: no
    // green above f32 rounding (1e-6) anywhere, and red present.
    let v = rgba_volume(16, |i, _, _| {
        if i < 8 {
            [1.0, 0.0, 0.0, 0.9]
        } else {
            [0.0, 1.0, 0.0, 0.0]
        }
    });
    for path in [RenderPath::Raster, RenderPath::Compute] {
        let s = RenderSettings {
            path,
            channel: volscope::render::ChannelMode::Rgba,
            ..RenderSettings::default()
        };
        let tf = preset("grey").unwrap();
        let g = render_gpu(
            &v,
            &tf,
            &Camera::default(),
            &s,
            48,
            48,
            TargetFormat::Rgba32f,
        )
        .gpu;
        let green = g.iter().map(|p| p[1]).fold(0.0f32, f32::max);
        let red = g.iter().map(|p| p[0]).fold(0.0f32, f32::max);
        eprintln!("fringe: {path:?}: max green {green:.2e}, max red {red:.3}");
        assert!(green <= 1e-6, "{path:?}: green fringe {green}");
        assert!(red > 0.5);
    }
}

#[test]
fn tiny_per_voxel_opacity_survives_the_spacing_correction() {
    // Colour+opacity volumes store α per voxel; a slab of Δ voxels has
    // α' = 1 − (1 − α)^Δ. For α = 1e-6 … 1e-3 the optical depth −ln(1 − α)
    // must not be taken through 1 − α in f32 (that rounding alone is
    // 6e-8/α relative: 6% at 1e-6). Threshold 1e-4 relative on the
    // 32-voxel cube: f32 compositing of 64 slabs costs at most ~64 ulps
    // (4e-6).
    for a in [1e-6f32, 1e-5, 1e-4, 1e-3] {
        let v = rgba_volume(32, |_, _, _| [a, a, a, a]);
        let want = -(32.0 * (-(a as f64)).ln_1p()).exp_m1();
        for path in [RenderPath::Raster, RenderPath::Compute] {
            for spacing in [0.25, 0.5, 1.0, 2.0, 4.0] {
                let s = RenderSettings {
                    path,
                    spacing,
                    channel: volscope::render::ChannelMode::Rgba,
                    ..RenderSettings::default()
                };
                let tf = preset("grey").unwrap();
                let g = render_gpu(&v, &tf, &face_on_ortho(), &s, 32, 32, TargetFormat::Rgba32f);
                let got = g.gpu[16 * 32 + 16][3] as f64;
                // Slabs must tile the 32 voxels exactly for the closed form.
                let covered = g.info.plan.count as f64 * g.info.plan.delta;
                if (covered - 32.0).abs() > 1e-6 {
                    continue;
                }
                let rel = (got - want).abs() / want;
                eprintln!("tiny α {a:e} {path:?} Δ={spacing}: relative error {rel:.2e}");
                assert!(rel <= 1e-4, "α={a} {path:?} Δ={spacing}: {rel}");
            }
        }
    }
}

#[test]
fn orthogonal_planes_at_texel_centres_are_exact() {
    // Case 16: with nearest filtering and one pixel per voxel, every pixel
    // centre lands on a texel centre, so each plane must reproduce the
    // voxel values bit for bit (window 0..1 is the identity on [0, 1]; an
    // f32 volume and target leave no rounding anywhere). A non-cubic
    // volume and every index on every axis catch swapped or flipped axes
    // and half-texel offsets. Also at 3× magnification (3×3 pixels per
    // voxel, none of whose centres sits on a texel edge).
    use volscope::render::{
        read_target, Address, ChannelMode, Filter, PlaneRenderer, PlaneSettings, PlaneView, Target,
        TfTextures, UploadOptions, VolumeTexture,
    };
    let dims = [12u32, 10, 7];
    let value = |i: u32, j: u32, k: u32| {
        // Distinct, irregular f32 values in [0, 1).
        let h =
            (i.wrapping_mul(73_856_093) ^ j.wrapping_mul(19_349_663) ^ k.wrapping_mul(83_492_791))
                % 65_521;
        h as f32 / 65_521.0
    };
    let mut s = Vec::new();
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                s.push(value(i, j, k));
            }
        }
    }
    let v = volscope::volume::Volume::new(
        volscope::volume::Dims::new(dims[0], dims[1], dims[2]),
        1,
        volscope::volume::Samples::F32(s.into()),
    )
    .unwrap();
    let c = ctx();
    let vt = VolumeTexture::new(c, &v, UploadOptions::default()).unwrap();
    let tables = TfTextures::new(c, &preset("grey").unwrap()).unwrap();
    let pr = PlaneRenderer::new(c).unwrap();
    let settings = PlaneSettings {
        filter: Filter::Nearest,
        address: [Address::Clamp; 3],
        tile: 0,
        channel: ChannelMode::R,
        window: Some([0.0, 1.0]),
        mix: Default::default(),
    };
    let mut checked = 0usize;
    for axis in 0..3usize {
        // In-plane axes: a z slice shows x right, y up; x: y right, z up;
        // y: x right, z up (src/render/plane.rs).
        let (ua, va) = match axis {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        for zoom in [1u32, 3] {
            let (w, h) = (dims[ua] * zoom, dims[va] * zoom);
            let target = Target::new(c, w, h, TargetFormat::Rgba32f).unwrap();
            for index in 0..dims[axis] {
                pr.render(
                    c,
                    &vt,
                    &tables,
                    PlaneView { axis, index },
                    &settings,
                    &target,
                )
                .unwrap();
                let px = read_target(c, &target).unwrap();
                for y in 0..h {
                    for x in 0..w {
                        let (a, b) = (x / zoom, dims[va] - 1 - y / zoom);
                        let mut ijk = [0u32; 3];
                        ijk[axis] = index;
                        ijk[ua] = a;
                        ijk[va] = b;
                        let want = value(ijk[0], ijk[1], ijk[2]);
                        let got = px[(y * w + x) as usize];
                        assert!(
                            got[0] == want && got[3] == 1.0,
                            "plane axis {axis} index {index} zoom {zoom} pixel ({x},{y}): \
                             got {got:?}, voxel {ijk:?} is {want}"
                        );
                        checked += 1;
                    }
                }
            }
        }
    }
    eprintln!("planes: {checked} pixels equal their voxels exactly");
}

#[test]
fn quality_plan_meets_its_target() {
    // The GUI's quality setting: an error target turned into a slice count,
    // table size and termination threshold by probing the scene
    // (src/render/quality.rs). Held here to what it promises: render with
    // the plan on the GPU at twice the probe's resolution, into the GUI's
    // RGBA16F target, and the largest error against the f64 reference must
    // be within the target (and within the prediction).
    use volscope::reference::compare;
    use volscope::render::quality::Probe;
    use volscope::render::renderer::Scene;
    use volscope::render::{read_target, Target, TfTextures, UploadOptions, VolumeTexture};
    let mut hot = preset("hot").unwrap();
    for p in &mut hot.opacity {
        p.tau *= 4.0;
    }
    // The spike on turbulence cannot reach 1 LSB within the ladder (the
    // f64 slicer itself is still ~3 LSB off at 4096 slices): the plan must
    // say so rather than claim it.
    let spike = || preset("spike").unwrap();
    let scenes = [
        (
            "sphere/grey",
            sphere(32),
            preset("grey").unwrap(),
            Classify::Post,
            RenderPath::Raster,
            vec![1.0, 2.0, 4.0],
        ),
        (
            "sphere/hot",
            sphere(32),
            hot,
            Classify::Post,
            RenderPath::Compute,
            vec![1.0, 2.0, 4.0],
        ),
        (
            "turbulence/spike",
            turbulence(32),
            spike(),
            Classify::Preint,
            RenderPath::Compute,
            vec![1.0, 8.0],
        ),
        (
            "turbulence/spike",
            turbulence(32),
            spike(),
            Classify::Preint,
            RenderPath::Raster,
            vec![8.0],
        ),
    ];
    let cam = Camera::default();
    let c = ctx();
    for (name, v, tf, classify, path, targets) in scenes {
        let probe = Probe::new(&v, &tf, &cam);
        let want = reference_image(&v, &tf, &cam, 64);
        assert!(mean_alpha(&want) > 0.01, "{name}: empty image");
        let vt = VolumeTexture::new(c, &v, UploadOptions::default()).unwrap();
        for target in targets {
            let plan = probe.plan(target, path, classify);
            let s = RenderSettings {
                path,
                classify,
                slices: Some(plan.slices),
                termination: plan.termination,
                ..RenderSettings::default()
            };
            let mut tables = TfTextures::new(c, &tf).unwrap();
            tables.preint_size = plan.preint_size;
            let out = Target::new(c, 64, 64, TargetFormat::Rgba16f).unwrap();
            let scene = Scene {
                volume: &vt,
                camera: &cam,
                settings: &s,
            };
            renderer()
                .render(c, scene, &mut tables, &out, None)
                .unwrap();
            let m = compare(&read_target(c, &out).unwrap(), &want);
            eprintln!(
                "quality: {name} {path:?} {classify:?} ≤{target} LSB: {} slices, table {}, \
                 termination {}, predicted {:.2}, measured {:.2} LSB (met {})",
                plan.slices,
                plan.preint_size,
                plan.termination,
                plan.predicted_lsb,
                m.max_lsb,
                plan.met
            );
            if !plan.met {
                // An honest miss: the prediction is over the target.
                assert!(plan.predicted_lsb > target, "{name}: {plan:?}");
                assert!(
                    !(name == "sphere/grey" || name == "sphere/hot"),
                    "{name}: {plan:?}"
                );
                continue;
            }
            assert!(
                m.max_lsb <= target && m.max_lsb <= plan.predicted_lsb,
                "{name} {path:?}: target {target} LSB, measured {} with {plan:?}",
                m.max_lsb
            );
        }
    }
}
