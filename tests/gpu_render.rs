//! Golden renders on lavapipe against the f64 CPU implementation of the same
//! slicing, plus analytic and invariance checks.

mod gpu_common;
use gpu_common::*;
use volscope::render::{Camera, RenderPath, RenderSettings, TargetFormat};
use volscope::tf::preset;

#[test]
fn sphere_raster_matches_cpu_reference() {
    let v = sphere(32);
    let tf = preset("hot").unwrap();
    let cam = Camera::default();
    let s = RenderSettings::default();
    let (w, h) = (64, 64);
    let g = render_gpu(&v, &tf, &cam, &s, w, h, TargetFormat::Rgba32f);
    let c = render_cpu(&v, &tf, &cam, &s, w, h);
    let dir = out_dir();
    save_png(&dir.join("sphere_gpu.png"), &g.gpu, w, h);
    save_png(&dir.join("sphere_cpu.png"), &c, w, h);
    let (d, i) = max_diff(&g.gpu, &c);
    eprintln!(
        "sphere raster vs cpu: max {d} at {i}, mean alpha {}",
        mean_alpha(&g.gpu)
    );
    assert!(mean_alpha(&g.gpu) > 0.01);
    assert!(d < 2.0 / 255.0, "{d} at pixel {i}");
}

#[test]
fn sphere_compute_matches_cpu_reference() {
    let v = sphere(32);
    let tf = preset("hot").unwrap();
    let cam = Camera::default();
    let s = RenderSettings {
        path: RenderPath::Compute,
        ..RenderSettings::default()
    };
    let (w, h) = (64, 64);
    let g = render_gpu(&v, &tf, &cam, &s, w, h, TargetFormat::Rgba32f);
    let c = render_cpu(&v, &tf, &cam, &s, w, h);
    save_png(&out_dir().join("sphere_compute.png"), &g.gpu, w, h);
    let (d, i) = max_diff(&g.gpu, &c);
    eprintln!("sphere compute vs cpu: max {d} at {i}");
    assert!(d < 2.0 / 255.0, "{d} at pixel {i}");
}
