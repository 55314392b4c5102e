//! The scene preview's uses on lavapipe: the WGSL pass against its f64 twin
//! (golden), the baking error against the analytic effect as the bake
//! resolution rises, and planted baking mistakes caught by that error.
//! Measured numbers are printed (`--nocapture`).

mod gpu_common;
use gpu_common::ctx;
use volscope::bake::{bake, BakeOptions, Kind, TexelFormat};
use volscope::render::scene_pass::ScenePass;
use volscope::render::{Address, Camera, UploadOptions, VolumeTexture};
use volscope::scene::compare::{shade_all, surface_error, surfaces, SurfaceError};
use volscope::scene::geometry::Shape;
use volscope::scene::shade::{from_analytic, from_texture};
use volscope::scene::{analytic_from_metadata, Analytic, Effect, Placement, Use};
use volscope::volume::{Dims, Samples, Volume};

const W: u32 = 96;

fn pass() -> &'static ScenePass {
    static P: std::sync::OnceLock<ScenePass> = std::sync::OnceLock::new();
    P.get_or_init(|| ScenePass::new(ctx()).expect("scene pipeline"))
}

fn baked(kind: Kind, size: u32, format: TexelFormat, f: impl FnOnce(&mut BakeOptions)) -> Volume {
    let mut o = BakeOptions {
        size: Some(size),
        format: Some(format),
        ..BakeOptions::default()
    };
    f(&mut o);
    bake(kind, &o, None).expect("bake")
}

struct Run {
    /// GPU against the f64 twin reading the same texture.
    golden: SurfaceError,
    /// GPU against the analytic effect.
    baking: SurfaceError,
}

/// Where the planted mistakes' pictures go: $VOLSCOPE_SCENE_SHOTS, when
/// set (baked | analytic | |difference| at 10 LSB full scale).
fn save_shot(
    name: &str,
    a: &[[f32; 4]],
    b: &[[f64; 4]],
    s: &[Option<volscope::scene::shade::Surface>],
) {
    let Some(dir) = std::env::var_os("VOLSCOPE_SCENE_SHOTS") else {
        return;
    };
    let heat = volscope::scene::compare::heat_map(a, b, s, 10.0);
    let mut px = Vec::new();
    for y in 0..W as usize {
        let row = y * W as usize..(y + 1) * W as usize;
        px.extend_from_slice(&a[row.clone()]);
        px.extend(b[row.clone()].iter().map(|p| p.map(|c| c as f32)));
        px.extend_from_slice(&heat[row]);
    }
    let rgb = volscope::render::readback::to_srgb8(&px, [0.0; 3]);
    let path = std::path::Path::new(&dir).join(format!("{name}.png"));
    volscope::formats::image_out::write_png(&path, &rgb, 3 * W, W, name).expect("shot");
}

fn run(v: &Volume, analytic: &Analytic, shape: Shape, e: &Effect, cam: &Camera) -> Run {
    run_named(v, analytic, shape, e, cam, None)
}

fn run_named(
    v: &Volume,
    analytic: &Analytic,
    shape: Shape,
    e: &Effect,
    cam: &Camera,
    name: Option<&str>,
) -> Run {
    let c = ctx();
    let vt = VolumeTexture::new(
        c,
        v,
        UploadOptions {
            mips: false,
            premultiply: false,
            use_bc: true,
        },
    )
    .expect("upload");
    let img = pass()
        .render(c, &vt, &shape.mesh(), e, cam, W, W)
        .expect("scene render");
    let s = surfaces(&img.position, &img.normal, &img.tangent);
    let cpu = shade_all(e, &s, img.eye, from_texture(e, v));
    let exact = shade_all(e, &s, img.eye, from_analytic(e, analytic));
    let golden = surface_error(&img.colour, &cpu, &s, W);
    let baking = surface_error(&img.colour, &exact, &s, W);
    if let Some(n) = name {
        save_shot(n, &img.colour, &exact, &s);
    }
    assert!(
        golden.pixels > (W * W / 8) as usize,
        "{shape:?}: {} pixels",
        golden.pixels
    );
    Run { golden, baking }
}

/// Closer in, for the vase and the box.
fn near_camera() -> Camera {
    Camera {
        distance: 1.8,
        ..Camera::default()
    }
}

fn wall_camera() -> Camera {
    Camera {
        azimuth_deg: 0.0,
        elevation_deg: 10.0,
        ..Camera::default()
    }
}

fn tube_effect() -> Effect {
    Effect {
        usage: Use::LightVector,
        placement: Placement::parse("0,0,-0.3,0,0,0,1.5").unwrap(),
        bump: 0.3,
        ..Effect::default()
    }
}

fn tube_analytic(v: &Volume) -> Analytic {
    analytic_from_metadata(&v.metadata).expect("a tube light's metadata")
}

#[test]
fn every_use_matches_its_f64_twin() {
    // (what, volume, shape, effect, camera)
    let tube = baked(Kind::TubeLight, 32, TexelFormat::Rgba8, |_| {});
    let point = baked(Kind::PointLight, 32, TexelFormat::R8, |_| {});
    let marble = baked(Kind::Marble, 32, TexelFormat::Rgba8, |_| {});
    let turb = baked(Kind::Turbulence, 32, TexelFormat::R16, |_| {});
    let lut = baked(Kind::SpecularLut, 32, TexelFormat::R16, |_| {});
    let cases: Vec<(&str, &Volume, Shape, Effect, Camera)> = vec![
        (
            "tube light on the bumped wall",
            &tube,
            Shape::Wall,
            tube_effect(),
            wall_camera(),
        ),
        (
            "point light on the floor",
            &point,
            Shape::Floor,
            Effect {
                usage: Use::Attenuation,
                placement: Placement::parse("0,-0.6,0,0,0,0,1.2").unwrap(),
                ..Effect::default()
            },
            Camera::default(),
        ),
        (
            "marble on the vase",
            &marble,
            Shape::Vase,
            Effect {
                usage: Use::Solid,
                placement: Placement::parse("0,0,0,0,0,0,1.05").unwrap(),
                ..Effect::default()
            },
            near_camera(),
        ),
        (
            "turbulence on the box",
            &turb,
            Shape::Cube,
            Effect {
                usage: Use::Solid,
                ..Effect::default()
            },
            near_camera(),
        ),
        (
            "specular LUT on the sphere",
            &lut,
            Shape::Sphere,
            Effect {
                usage: Use::Specular,
                light: Some([2.0, 2.0, 3.0]),
                albedo: [0.3, 0.3, 0.6],
                ..Effect::default()
            },
            near_camera(),
        ),
    ];
    for (what, v, shape, e, cam) in cases {
        let a = analytic_from_metadata(&v.metadata).expect("bake metadata");
        let r = run(v, &a, shape, &e, &cam);
        println!(
            "{what}: GPU vs f64 twin max {:.3} LSB rms {:.4}; baked vs analytic max {:.2} LSB rms {:.3} at {:?} over {} px",
            r.golden.max_lsb, r.golden.rms_lsb, r.baking.max_lsb, r.baking.rms_lsb, r.baking.worst_pixel, r.golden.pixels
        );
        // Same texels, same formulas: f32 against f64 and the sampler's
        // interpolation (8-bit texels filtered at the adapter's fixed-point
        // precision, which the bx2 decode doubles: 1.2 LSB measured on the
        // tube light). Two 8-bit steps hold it.
        assert!(r.golden.max_lsb <= 2.0, "{what}: {:?}", r.golden);
        // The comparison can see a difference at all.
        assert!(
            r.baking.rms_lsb > 0.0,
            "{what}: baked equals analytic exactly"
        );
    }
}

#[test]
fn the_tube_lights_baking_error_falls_as_the_resolution_rises() {
    let mut rms = Vec::new();
    for n in [8, 16, 32, 64] {
        let v = baked(Kind::TubeLight, n, TexelFormat::Rgba16f, |_| {});
        let r = run(
            &v,
            &tube_analytic(&v),
            Shape::Wall,
            &tube_effect(),
            &wall_camera(),
        );
        println!(
            "tube light {n}³ RGBA16F: max {:.2} LSB, rms {:.3} LSB",
            r.baking.max_lsb, r.baking.rms_lsb
        );
        rms.push(r.baking.rms_lsb);
    }
    // Trilinear reconstruction of a smooth field: error about halves or
    // better with each doubling (second order away from the segment).
    for w in rms.windows(2) {
        assert!(w[1] < 0.8 * w[0], "did not converge: {rms:?}");
    }
}

/// A tube light baked by hand from the chapter's function, with a mistake.
fn tube_with(n: u32, mistake: impl Fn([f64; 3], ([f64; 3], f64)) -> ([f64; 3], f64)) -> Volume {
    let o = BakeOptions::default();
    let mut s = Vec::with_capacity((n * n * n * 4) as usize);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let c = |x: u32| -1.0 + (2.0 * x as f64 + 1.0) / n as f64;
                let p = [c(i), c(j), c(k)];
                let (l, a) = mistake(p, volscope::bake::tube_light(p, o.a, o.b, 0.5));
                for x in [0.5 * l[0] + 0.5, 0.5 * l[1] + 0.5, 0.5 * l[2] + 0.5, a] {
                    s.push(x as f32);
                }
            }
        }
    }
    let mut v = Volume::new(Dims::new(n, n, n), 4, Samples::F32(s.into())).unwrap();
    v.semantics = volscope::volume::ChannelSemantics::Bx2Vector;
    v
}

#[test]
fn planted_baking_mistakes_raise_the_error_past_a_threshold() {
    let n = 32;
    let truth = Analytic::TubeLight {
        a: BakeOptions::default().a,
        b: BakeOptions::default().b,
        radius: 0.5,
    };
    let err = |v: &Volume, name: &str| {
        run_named(
            v,
            &truth,
            Shape::Wall,
            &tube_effect(),
            &wall_camera(),
            Some(name),
        )
        .baking
    };
    let good = err(&tube_with(n, |_, x| x), "scene-tube-correct");
    println!(
        "correct bake: max {:.2} rms {:.3} LSB",
        good.max_lsb, good.rms_lsb
    );
    let half = 1.0 / n as f64;
    let mistakes: Vec<(&str, Volume)> = vec![
        (
            "scene-tube-y-flipped",
            tube_with(n, |_, (l, a)| ([l[0], -l[1], l[2]], a)),
        ),
        (
            "scene-tube-not-renormalised",
            tube_with(n, |_, (l, a)| (l.map(|c| 0.9 * c), a)),
        ),
        (
            "scene-tube-half-texel-offset",
            tube_with(n, |p, _| {
                let o = BakeOptions::default();
                volscope::bake::tube_light(p.map(|c| c - half), o.a, o.b, 0.5)
            }),
        ),
    ];
    for (what, v) in mistakes {
        let e = err(&v, what);
        println!("{what}: max {:.2} rms {:.3} LSB", e.max_lsb, e.rms_lsb);
        // Each mistake at least doubles the RMS error of the correct bake
        // and reaches 4 LSB somewhere on the lit wall.
        assert!(
            e.rms_lsb > 2.0 * good.rms_lsb && e.max_lsb > 4.0,
            "{what}: {e:?} vs {good:?}"
        );
    }
}

#[test]
fn a_non_periodic_noise_seams_on_a_repeating_vase() {
    let eff = Effect {
        usage: Use::Solid,
        // Half scale: the texture repeats twice across the vase.
        placement: Placement::parse("0,0,0,0,0,0,0.5").unwrap(),
        address: [Address::Repeat; 3],
        ..Effect::default()
    };
    let periodic = baked(Kind::Turbulence, 32, TexelFormat::R16, |_| {});
    let flat = baked(Kind::Turbulence, 32, TexelFormat::R16, |o| {
        o.periodic = false
    });
    let ok = run_named(
        &periodic,
        &analytic_from_metadata(&periodic.metadata).unwrap(),
        Shape::Vase,
        &eff,
        &near_camera(),
        Some("scene-vase-periodic-noise"),
    );
    let seam = run_named(
        &flat,
        &analytic_from_metadata(&flat.metadata).unwrap(),
        Shape::Vase,
        &eff,
        &near_camera(),
        Some("scene-vase-non-periodic-noise"),
    );
    println!(
        "turbulence on a repeating vase: periodic max {:.2} rms {:.3}; non-periodic max {:.2} rms {:.3} LSB",
        ok.baking.max_lsb, ok.baking.rms_lsb, seam.baking.max_lsb, seam.baking.rms_lsb
    );
    assert!(
        seam.baking.max_lsb > 2.0 * ok.baking.max_lsb
            && seam.baking.rms_lsb > 1.5 * ok.baking.rms_lsb,
        "the seam does not show: {:?} vs {:?}",
        seam.baking,
        ok.baking
    );
}
