//! Brick skipping in MIP and MinIP (`volscope::render::brick_bounds`): the
//! compute march steps over a brick whose greatest value (MinIP: least)
//! cannot change the ray's running maximum (minimum). The image must not
//! change:
//!
//! - against the march without skipping, bit for bit: a maximum or minimum
//!   of the same values is exact, and a skipped sample could not have
//!   changed it, so any difference at all is a wrong bound;
//! - against the f64 reference at the same sample points, within the
//!   tolerance the projections always had (tests/accuracy_modes.rs).
//!
//! The shader's COUNT_SKIPS variant writes how many samples each ray
//! stepped over, which shows that skipping ran where it should. Numbers are
//! printed (`--nocapture`).

mod gpu_common;
use gpu_common::*;
use std::sync::OnceLock;
use volscope::reference::modes::{render_projection, Projection, Sampling};
use volscope::reference::{compare, RefVolume};
use volscope::render::renderer::Scene;
use volscope::render::{
    read_target, Camera, ModeParams, RenderMode, RenderPath, RenderSettings, Target, TargetFormat,
    TfTextures, VolumeRenderer, VolumeTexture,
};
use volscope::tf::{preset, TransferFunction};
use volscope::volume::Volume;

/// A renderer whose projections write the samples they skipped to alpha.
fn counting() -> &'static VolumeRenderer {
    static R: OnceLock<VolumeRenderer> = OnceLock::new();
    R.get_or_init(|| {
        let r = renderer();
        VolumeRenderer::with_constants(
            ctx(),
            r.workgroup(),
            r.table_read(),
            vec![("COUNT_SKIPS", 1.0)],
        )
        .expect("pipelines")
    })
}

/// A smooth field in [0.1, 0.5] with a slab two texels thick near the +z
/// face (the front for the cameras below), bright (0.95) for x < ½ and
/// dark (0.02) for x ≥ ½: a ray through the bright half has its MIP
/// maximum there and one through the dark half its MinIP minimum, so every
/// brick behind the slab's (and its apron) can be skipped.
fn slab_in_front(n: u32) -> Volume {
    field(n, |x, y, z| {
        if (0.8..0.875).contains(&z) && (0.1..0.9).contains(&y) {
            if x < 0.5 {
                0.95
            } else {
                0.02
            }
        } else {
            0.3 + 0.2 * (7.0 * x).sin() * (5.0 * y + 3.0 * z).cos()
        }
    })
}

/// The volume of bench/peers/modes.py: baked turbulence as u8 (an 8-bit texture,
/// whose bricks share maxima far more often than a float field's).
fn turbulence_u8(n: u32) -> Volume {
    volscope::bake::bake(
        volscope::bake::Kind::Turbulence,
        &volscope::bake::BakeOptions {
            size: Some(n),
            ..Default::default()
        },
        None,
    )
    .expect("bake")
}

fn settings(mode: RenderMode, cue: f64, skip: bool) -> RenderSettings {
    RenderSettings {
        path: RenderPath::Compute,
        mode,
        spacing: 0.5,
        skip_empty: skip,
        params: ModeParams {
            depth_cue: cue,
            ..ModeParams::default()
        },
        ..RenderSettings::default()
    }
}

/// One frame of `r` into an f32 target of `w`².
fn draw(
    r: &VolumeRenderer,
    vt: &VolumeTexture,
    tf: &TransferFunction,
    cam: &Camera,
    s: &RenderSettings,
    w: u32,
) -> (Vec<[f32; 4]>, volscope::render::renderer::FrameInfo) {
    let c = ctx();
    let mut tables = TfTextures::new(c, tf).expect("tables");
    let target = Target::new(c, w, w, TargetFormat::Rgba32f).expect("target");
    let scene = Scene {
        volume: vt,
        camera: cam,
        settings: s,
    };
    let info = r
        .render(c, scene, &mut tables, &target, None)
        .expect("render");
    (read_target(c, &target).expect("readback"), info)
}

const CASES: [(RenderMode, f64); 3] = [
    (RenderMode::Mip, 0.0),
    (RenderMode::Minip, 0.0),
    (RenderMode::Mip, 2.0),
];

fn cameras() -> [(&'static str, Camera); 2] {
    [
        ("face-on ortho", face_on_ortho()),
        ("default", Camera::default()),
    ]
}

#[test]
fn skipping_changes_no_pixel_and_skips() {
    let tf = preset("hot").unwrap();
    let w = 48;
    for (name, v) in [
        ("slab", slab_in_front(32)),
        ("turbulence u8", turbulence_u8(128)),
    ] {
        let vt = VolumeTexture::new(
            ctx(),
            &v,
            upload_options(&settings(RenderMode::Mip, 0.0, true)),
        )
        .expect("upload");
        for (cam_name, cam) in cameras() {
            for (mode, cue) in CASES {
                let (on, _) = draw(renderer(), &vt, &tf, &cam, &settings(mode, cue, true), w);
                let (off, _) = draw(renderer(), &vt, &tf, &cam, &settings(mode, cue, false), w);
                let (counted, _) = draw(counting(), &vt, &tf, &cam, &settings(mode, cue, true), w);
                let (unskipped, _) =
                    draw(counting(), &vt, &tf, &cam, &settings(mode, cue, false), w);
                let label = format!("{name}, {cam_name}, {mode:?} cue {cue}");
                // Bit for bit: see the module's comment.
                let bits = |p: &[[f32; 4]]| -> Vec<[u32; 4]> {
                    p.iter().map(|x| x.map(f32::to_bits)).collect()
                };
                let (diff, at) = max_diff(&on, &off);
                assert!(
                    bits(&on) == bits(&off),
                    "{label}: skipping changed pixel {at} by {diff}"
                );
                let covered = on.iter().filter(|p| p[3] > 0.5).count();
                assert!(covered > (w * w / 4) as usize, "{label}: {covered} pixels");
                let mut skipped = 0.0f64;
                for ((a, b), c) in on.iter().zip(&counted).zip(&unskipped) {
                    // The counting variant draws the same colours.
                    assert_eq!(a[..3], b[..3], "{label}");
                    assert_eq!(c[3], 0.0, "{label}: skipped with skipping off");
                    skipped += f64::from(b[3]);
                }
                let rays = counted.iter().filter(|p| p[3] > 0.0).count();
                println!(
                    "{label}: {skipped} samples skipped, {rays} of {covered} rays skipped some"
                );
                assert!(skipped > 0.0, "{label}: no brick was skipped");
                if name == "slab" && cue == 0.0 {
                    // A ray through the slab has its extremum there: the
                    // rays through its bright (MIP) or dark (MinIP) half,
                    // nearly half of those that meet the box, skip.
                    assert!(
                        rays > covered / 4,
                        "{label}: {rays} of {covered} rays skipped"
                    );
                }
            }
        }
    }
}

#[test]
fn skipped_projections_match_the_reference_at_the_same_samples() {
    let tf = preset("hot").unwrap();
    let v = slab_in_front(32);
    let rv = RefVolume::from_volume(&v);
    let vt = VolumeTexture::new(
        ctx(),
        &v,
        upload_options(&settings(RenderMode::Mip, 0.0, true)),
    )
    .expect("upload");
    let w = 48;
    for (cam_name, cam) in cameras() {
        for ((mode, cue), proj) in
            CASES
                .into_iter()
                .zip([Projection::Max, Projection::Min, Projection::CuedMax(2.0)])
        {
            let s = settings(mode, cue, true);
            let (gpu, info) = draw(renderer(), &vt, &tf, &cam, &s, w);
            let want = render_projection(
                &rv,
                &tf,
                &cam,
                (w, w),
                proj,
                Sampling::Planes {
                    first: info.plan.first,
                    delta: info.plan.delta,
                },
            );
            let m = compare(&gpu, &want);
            println!(
                "{cam_name} {mode:?} {proj:?}, skipping: vs same samples max {:.2} LSB rmse {:.2e}",
                m.max_lsb, m.rmse
            );
            // As in tests/accuracy_modes.rs: f32 against f64, the texture
            // unit's 8-bit interpolation weights (< 0.1 LSB here) and the
            // table's linear interpolation; two LSB covers them with room.
            assert!(m.max_lsb <= 2.0, "{cam_name} {mode:?}: {m:?}");
        }
    }
}
