//! Use 5, fog through the scene, on lavapipe: the WGSL slabs against their
//! f64 twin (golden), against the reference integral stopped at the
//! surface as the slab spacing shrinks, the surface's depth really
//! clipping the fog, and a camera inside the fog. Numbers are printed
//! (`--nocapture`).

mod gpu_common;
use gpu_common::ctx;
use volscope::bake::{bake, BakeOptions, Kind};
use volscope::reference::RefOptions;
use volscope::render::fog_pass::{FogPass, FOG_TABLE_SIZE};
use volscope::render::scene_pass::{SceneImage, ScenePass, SCENE_HALF};
use volscope::render::{Camera, UploadOptions, VolumeTexture};
use volscope::scene::compare::{error_over, shade_all, surfaces, SurfaceError};
use volscope::scene::fog::{self, FogFrame, FogParams, Twin};
use volscope::scene::geometry::Shape;
use volscope::scene::shade::from_texture;
use volscope::scene::{Effect, Placement, Use};
use volscope::volume::Volume;

const W: u32 = 80;

fn turbulence() -> &'static Volume {
    static V: std::sync::OnceLock<Volume> = std::sync::OnceLock::new();
    V.get_or_init(|| {
        let o = BakeOptions {
            size: Some(32),
            ..BakeOptions::default()
        };
        bake(Kind::Turbulence, &o, None).expect("bake")
    })
}

struct Frame {
    img: SceneImage,
    gpu: Vec<[f32; 4]>,
    view: volscope::view::View,
    frame: FogFrame,
    under: Vec<[f64; 4]>,
}

fn effect(spacing: f64) -> Effect {
    Effect {
        usage: Use::Fog,
        placement: Placement::parse("0,0,0,0,0,0,1.4").unwrap(),
        albedo: [0.75, 0.38, 0.25],
        fog: FogParams {
            // Thicker than the default, so the fog in front of the vase
            // is well above the 8-bit floor.
            tf: {
                let mut t = fog::default_tf();
                t.opacity.iter_mut().for_each(|p| p.tau *= 3.0);
                t
            },
            spacing,
        },
        ..Effect::default()
    }
}

fn draw(e: &Effect, camera: &Camera, shape: Shape) -> Frame {
    let ctx = ctx();
    let v = turbulence();
    let vt = VolumeTexture::new(
        ctx,
        v,
        UploadOptions {
            mips: false,
            premultiply: false,
            use_bc: false,
        },
    )
    .unwrap();
    let img = ScenePass::new(ctx)
        .unwrap()
        .render(ctx, &vt, &shape.mesh(), e, camera, W, W)
        .unwrap();
    let half = volscope::view::world_half_extent(v);
    let gpu = FogPass::new(ctx)
        .unwrap()
        .apply(ctx, &vt, half, &img, camera, e)
        .unwrap()
        .colour;
    let view = camera.view(SCENE_HALF, W, W);
    let frame = FogFrame::new(e, half, &view).unwrap();
    let s = surfaces(&img.position, &img.normal, &img.tangent);
    let under = shade_all(e, &s, img.eye, from_texture(e, v));
    Frame {
        img,
        gpu,
        view,
        frame,
        under,
    }
}

fn twin(f: &Frame, e: &Effect, t: Twin<'_>) -> Vec<[f64; 4]> {
    let rv = fog::ref_volume(turbulence());
    fog::render(&f.frame, &f.view, &rv, &e.fog, &f.img.position, &f.under, t)
}

fn exact_opts() -> Twin<'static> {
    Twin::Exact(RefOptions {
        tol: 1e-6,
        ..Default::default()
    })
}

fn err(f: &Frame, b: &[[f64; 4]]) -> SurfaceError {
    let mask = fog::mask(&f.frame, &f.view, &f.img.position);
    error_over(&f.gpu, b, &mask, W)
}

/// The shader sums the same slabs as the f64 twin. Tolerance 1 LSB: the
/// only differences are f32 arithmetic and the sampler's trilinear
/// weights, which lavapipe quantises to 8 bits (1/256 of a texel step).
#[test]
fn fog_slabs_match_their_f64_twin() {
    for spacing in [1.0, 0.5] {
        let e = effect(spacing);
        let f = draw(&e, &Camera::default(), Shape::Vase);
        let table = volscope::tf::bake_1d(&e.fog.tf, FOG_TABLE_SIZE);
        let g = err(&f, &twin(&f, &e, Twin::Slabs(&table)));
        eprintln!("fog golden at spacing {spacing}: {g:?}");
        assert!(
            g.pixels > (W * W / 4) as usize,
            "the fog covers little: {g:?}"
        );
        assert!(g.max_lsb <= 1.0, "spacing {spacing}: {g:?}");
    }
}

/// Against the reference integral stopped at the surface, the slabs'
/// own error (their f64 twin, free of the GPU's rounding) falls as the
/// spacing shrinks, and the GPU image stays within 1.5 LSB of the integral
/// at every spacing up to a voxel (its floor is the 8-bit sampler weights
/// of the golden test).
#[test]
fn fog_converges_to_the_reference_integral_stopped_at_the_surface() {
    let mut rms = Vec::new();
    for spacing in [2.0, 1.0, 0.5] {
        let e = effect(spacing);
        let f = draw(&e, &Camera::default(), Shape::Vase);
        let exact = twin(&f, &e, exact_opts());
        let table = volscope::tf::bake_1d(&e.fog.tf, FOG_TABLE_SIZE);
        let slabs = twin(&f, &e, Twin::Slabs(&table));
        let mask = fog::mask(&f.frame, &f.view, &f.img.position);
        let own = error_over(&slabs, &exact, &mask, W);
        let gpu = err(&f, &exact);
        eprintln!("fog vs reference at spacing {spacing}: slabs (f64) {own:?}, GPU {gpu:?}");
        rms.push(own.rms_lsb);
        if spacing <= 1.0 {
            assert!(gpu.max_lsb < 1.5, "spacing {spacing}: {gpu:?}");
        }
    }
    assert!(rms[1] < 0.7 * rms[0] && rms[2] < 0.7 * rms[1], "{rms:?}");
}

/// The surface's depth clips the fog: over the vase the GPU agrees with
/// the integral stopped at the vase and not with the one through the whole
/// box, which would put the fog behind the vase in front of it.
#[test]
fn the_surface_depth_clips_the_fog() {
    let e = effect(0.25);
    let f = draw(&e, &Camera::default(), Shape::Vase);
    let clipped = twin(&f, &e, exact_opts());
    // The same rays, not stopped at the vase.
    let open: Vec<[f32; 4]> = f.img.position.iter().map(|_| [0.0; 4]).collect();
    let rv = fog::ref_volume(turbulence());
    let through = fog::render(
        &f.frame,
        &f.view,
        &rv,
        &e.fog,
        &open,
        &f.under,
        exact_opts(),
    );
    let on_vase: Vec<bool> = f.img.position.iter().map(|p| p[3] != 0.0).collect();
    let near = error_over(&f.gpu, &clipped, &on_vase, W);
    let far = error_over(&f.gpu, &through, &on_vase, W);
    eprintln!("over the vase: vs clipped {near:?}, vs through the box {far:?}");
    assert!(near.pixels > 200, "{near:?}");
    assert!(near.rms_lsb < 1.0, "{near:?}");
    assert!(
        far.rms_lsb > 5.0 * near.rms_lsb.max(0.2),
        "{far:?} vs {near:?}"
    );
}

/// A camera inside the fog: rays start at the near plane, inside the box,
/// and still meet the reference.
#[test]
fn a_camera_inside_the_fog_starts_at_the_near_plane() {
    let e = effect(0.25);
    let cam = Camera {
        distance: 0.35,
        ..Camera::default()
    };
    let f = draw(&e, &cam, Shape::Vase);
    let (o, _) = f.view.pixel_ray(W / 2, W / 2);
    let inside = f.frame.box_from_world.transform_point3(o);
    let half = glam::DVec3::from(f.frame.half);
    assert!(
        inside.abs().cmplt(half).all(),
        "the eye {inside} is not inside the box {half}"
    );
    let r = err(&f, &twin(&f, &e, exact_opts()));
    eprintln!("camera inside the fog: {r:?}");
    assert_eq!(r.pixels, (W * W) as usize, "every pixel sees fog");
    assert!(r.max_lsb < 3.0, "{r:?}");
}
