//! The 3D view's ray debugger, driven through the real app on lavapipe:
//! hovering the middle of the view traces a ray through the box centre
//! whose accumulated opacity rises monotonically to what the f64 reference
//! integrator (an adaptive emission-absorption integral, no slices) gives
//! for the same ray; hovering a corner outside the box says the ray misses.

mod gui_common;

use egui::Pos2;
use egui_kittest::kittest::Queryable;
use gui_common::*;
use volscope::gui::views::HEADER;
use volscope::reference::{integrate_ray, RefOptions, RefVolume};
use volscope::session::state::ViewId;

#[test]
fn hovering_the_3d_view_traces_the_pixel_ray() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), [1400.0, 900.0]);
    settle_3d(&mut h);
    let rect = h
        .state()
        .view_rects()
        .iter()
        .find(|(v, _)| *v == ViewId::Volume)
        .map(|(_, r)| *r)
        .expect("3D view on screen");
    let content = egui::Rect::from_min_max(rect.min + egui::vec2(0.0, HEADER), rect.max);
    h.hover_at(content.center());
    h.step();
    h.step();
    let d = h
        .state()
        .ray_debug()
        .expect("ray debugger while hovering")
        .clone();
    let trace = d.trace.as_ref().expect("a trace");
    let (t0, t1) = trace.box_interval.expect("the centre ray hits the box");

    // The default camera looks at the box centre: the ray through the
    // middle pixel passes within a pixel or so of it (world units are
    // voxels; the 64³ box is a few hundred pixels across).
    let miss = {
        let o = trace.origin;
        let v = -o;
        (v - trace.dir * v.dot(trace.dir)).length()
    };
    assert!(
        miss < 1.5,
        "centre ray passes {miss} voxels from the centre"
    );

    let s = d.series();
    assert!(s.len() > 20, "{} samples", s.len());
    for w in s.windows(2) {
        assert!(w[1][0] > w[0][0], "distance increases");
        assert!(
            w[1][3] >= w[0][3] - 1e-12,
            "accumulated opacity never falls"
        );
    }
    for p in &s {
        assert!(
            p[0] >= t0 - 1e-6 && p[0] <= t1 + 1e-6,
            "sample inside the box"
        );
        assert!((0.0..=1.0).contains(&p[2]) && (0.0..=1.0).contains(&p[3]));
    }

    // Independent: the continuous integral along the same ray.
    let app = h.state();
    let vol = RefVolume::from_volume(&app.document().volume);
    let tf = volscope::gui::bridge::render_tf(&app.view().tf);
    let want = integrate_ray(
        &vol,
        &tf,
        trace.origin,
        trace.dir,
        t0,
        t1,
        &RefOptions::default(),
    )[3];
    let got = s.last().unwrap()[3];
    // Slicing at Δ ≈ 0.9 voxels and stopping at 0.995 differ from the
    // integral by discretization only: a few parts in a thousand here.
    assert!(
        (got - want).abs() < 0.02,
        "accumulated opacity {got}, reference {want}"
    );
    assert!((trace.colour[3] - got).abs() < 1e-12);
    println!(
        "centre ray: {} samples, opacity {got:.4}, reference {want:.4}",
        s.len()
    );

    // A corner pixel: the default view leaves the corners empty.
    h.hover_at(Pos2::new(content.min.x + 3.0, content.min.y + 3.0));
    h.step();
    h.step();
    let d = h
        .state()
        .ray_debug()
        .expect("ray debugger in the corner")
        .clone();
    assert!(d.trace.as_ref().unwrap().box_interval.is_none());
    assert!(d.series().is_empty());
    h.get_by_label("ray misses the volume");
}
