//! The channel mix (`ChannelMode::Mix`, src/render/mix.rs) held to the f64
//! reference and to closed forms: one channel alone is the scalar path with
//! a single-colour transfer function, media that overlap add extinction and
//! mix their colours by it, and a window maps stored values the same as
//! values already in [0, 1].

mod gpu_common;
use gpu_common::*;
use volscope::reference::{self, compare, RefOptions, RefVolume};
use volscope::render::{Camera, ChannelMix, ChannelMode, RenderPath, RenderSettings, TargetFormat};
use volscope::tf::{ColourPoint, OpacityPoint, TransferFunction};
use volscope::volume::{Dims, Samples, Volume};

const LSB: f64 = 1.0 / 255.0;
const N: u32 = 32;

/// Extinction k·u per reference voxel: a ramp, zero at u = 0 so an empty
/// channel adds nothing.
fn ramp(k: f32, rgb: [f32; 3]) -> TransferFunction {
    TransferFunction {
        name: "ramp".into(),
        domain: [0.0, 1.0],
        colour: vec![ColourPoint { x: 0.0, rgb }],
        opacity: vec![
            OpacityPoint { x: 0.0, tau: 0.0 },
            OpacityPoint { x: 1.0, tau: k },
        ],
    }
}

/// A two-channel volume from one function per channel of texture
/// coordinates.
fn two_channels(f0: impl Fn(f64, f64, f64) -> f64, f1: impl Fn(f64, f64, f64) -> f64) -> Volume {
    let (a, b) = (field(N, f0), field(N, f1));
    let (a, b) = (a.data().to_f32(true), b.data().to_f32(true));
    let s: Vec<f32> = a.iter().zip(&b).flat_map(|(&x, &y)| [x, y]).collect();
    Volume::new(Dims::new(N, N, N), 2, Samples::F32(s.into())).unwrap()
}

fn ball(cx: f64) -> impl Fn(f64, f64, f64) -> f64 {
    move |x, y, z| {
        let r = ((x - cx).powi(2) + (y - 0.5).powi(2) + (z - 0.5).powi(2)).sqrt();
        (1.0 - r / 0.2).clamp(0.0, 1.0)
    }
}

fn face_on() -> Camera {
    Camera {
        azimuth_deg: 0.0,
        elevation_deg: 0.0,
        ortho: true,
        ..Camera::default()
    }
}

fn mix_settings(path: RenderPath, mix: ChannelMix) -> RenderSettings {
    RenderSettings {
        path,
        channel: ChannelMode::Mix,
        slices: Some(512),
        mix,
        ..RenderSettings::default()
    }
}

fn red_green() -> ChannelMix {
    let mut m = ChannelMix::default();
    m.colours[0] = [1.0, 0.0, 0.0];
    m.colours[1] = [0.0, 1.0, 0.0];
    m
}

#[test]
fn two_channels_apart_are_each_the_scalar_reference_in_its_colour() {
    // A red ball on the left and a green ball on the right, seen face-on:
    // no ray meets both, so the mix is the sum of two scalar references,
    // each channel through the ramp in its own colour. Post-classified at
    // 512 slices the slicing error is well under a step (the scalar
    // invariance test), so the bound is one 8-bit step.
    let (left, right) = (ball(0.27), ball(0.73));
    let v = two_channels(&left, &right);
    let k = 1.0;
    let w = 48;
    let opts = RefOptions::default();
    let r0 = reference::render(
        &RefVolume::from_volume(&field(N, &left)),
        &ramp(k, [1.0, 0.0, 0.0]),
        &face_on(),
        w,
        w,
        &opts,
    );
    let r1 = reference::render(
        &RefVolume::from_volume(&field(N, &right)),
        &ramp(k, [0.0, 1.0, 0.0]),
        &face_on(),
        w,
        w,
        &opts,
    );
    let want: Vec<[f64; 4]> = r0
        .iter()
        .zip(&r1)
        .map(|(a, b)| std::array::from_fn(|c| a[c] + b[c]))
        .collect();
    let tf = ramp(k, [1.0; 3]);
    for path in [RenderPath::Raster, RenderPath::Compute] {
        let s = mix_settings(path, red_green());
        let g = render_gpu(&v, &tf, &face_on(), &s, w, w, TargetFormat::Rgba32f).gpu;
        let m = compare(&g, &want);
        eprintln!("mix apart {path:?}: vs reference {m:?}");
        assert_eq!(m.nan, 0);
        assert!(m.max_lsb <= 1.0, "{path:?}: {} LSB", m.max_lsb);
        // Not trivially black: the red ball on the left, the green one on
        // the right, and no pixel of both.
        let brightest = |c: usize| {
            (0..g.len())
                .max_by(|&a, &b| g[a][c].total_cmp(&g[b][c]))
                .unwrap()
        };
        let (pr, pg) = (brightest(0), brightest(1));
        assert!(g[pr][0] > 0.3 && g[pg][1] > 0.3, "{:?} {:?}", g[pr], g[pg]);
        assert!(pr % w as usize <= w as usize / 2 && pg % w as usize >= w as usize / 2);
        assert!(!g.iter().any(|p| p[0] > 1e-4 && p[1] > 1e-4));
        // The f64 CPU slicer agrees with the GPU.
        let cpu = render_cpu(&v, &tf, &face_on(), &s, w, w);
        let mc = compare(&g, &cpu);
        assert!(mc.max_lsb <= 0.5, "{path:?} GPU vs CPU slicer: {mc:?}");
    }
}

#[test]
fn overlapping_channels_add_extinction_and_mix_colour_by_it() {
    // Uniform channels 0.5 and 0.25 through τ(u) = k·u, over the cube's
    // depth L = 32 voxels: τ = k(0.5 + 0.25), E = (0.5·c0 + 0.25·c1)/0.75,
    // C = E(1 − e^{−τL}), α = 1 − e^{−τL}.
    let v = two_channels(|_, _, _| 0.5, |_, _, _| 0.25);
    let (k, l) = (0.04, N as f64);
    let mut mix = red_green();
    mix.colours[1] = [0.0, 0.5, 1.0];
    let tau = k * 0.75;
    let a = -(-tau * l).exp_m1();
    let e: [f64; 3] = std::array::from_fn(|c| {
        (0.5 * mix.colours[0][c] as f64 + 0.25 * mix.colours[1][c] as f64) / 0.75
    });
    let want = [e[0] * a, e[1] * a, e[2] * a, a];
    let tf = ramp(k as f32, [1.0; 3]);
    let w = 32usize;
    for path in [RenderPath::Raster, RenderPath::Compute] {
        let g = render_gpu(
            &v,
            &tf,
            &face_on(),
            &mix_settings(path, mix),
            32,
            32,
            TargetFormat::Rgba32f,
        )
        .gpu;
        let px = g[(w / 2) * w + w / 2];
        let err = (0..4)
            .map(|c| (px[c] as f64 - want[c]).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "mix overlap {path:?}: {px:?} vs {want:?}: {:.3} LSB",
            err / LSB
        );
        assert!(err <= 0.5 * LSB, "{path:?}: {px:?} vs {want:?}");
    }
}

#[test]
fn a_window_maps_stored_values_as_values_already_in_unit_range() {
    // The same two balls stored as 100 + 200·v and shown through windows
    // [100, 300] render as the unit-range volume through [0, 1].
    let (left, right) = (ball(0.27), ball(0.73));
    let unit = two_channels(&left, &right);
    let stored = two_channels(
        |x, y, z| 100.0 + 200.0 * left(x, y, z),
        |x, y, z| 100.0 + 200.0 * right(x, y, z),
    );
    let mut windowed = red_green();
    windowed.windows = [[100.0, 300.0]; 4];
    let tf = ramp(1.0, [1.0; 3]);
    let s = |m| mix_settings(RenderPath::Compute, m);
    let a = render_gpu(
        &unit,
        &tf,
        &face_on(),
        &s(red_green()),
        32,
        32,
        TargetFormat::Rgba32f,
    )
    .gpu;
    let b = render_gpu(
        &stored,
        &tf,
        &face_on(),
        &s(windowed),
        32,
        32,
        TargetFormat::Rgba32f,
    )
    .gpu;
    let m = compare(&b, &a);
    eprintln!("mix window: {m:?}");
    assert!(m.max_lsb <= 0.1, "{m:?}");
    assert!(mean_alpha(&a) > 0.01);
}
