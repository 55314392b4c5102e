//! Frame rate of the 3D view while dragging, measured through the real app
//! on lavapipe: the 3D view maximised so its image is 512 pixels on its
//! longest side when still. Ignored by default (it measures, and timing
//! depends on the machine); run with
//! `cargo test --release --test gui_perf -- --ignored --nocapture`.
//! It asserts what makes the numbers meaningful (reduced quality while
//! dragging, full quality after), not a time.

mod gui_common;

use egui::{Pos2, Vec2};
use gui_common::*;
use std::time::Instant;
use volscope::gui::command::Command;
use volscope::session::state::ViewId;

#[test]
#[ignore]
fn drag_frame_rate_at_512() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness(dir.path(), [1500.0, 700.0]);
    h.state_mut().apply(Command::Maximise(Some(ViewId::Volume)));
    for _ in 0..3 {
        h.step();
    }
    let full = h.state().last_3d_frame().unwrap();
    assert_eq!(full.size[0].max(full.size[1]), 512, "{:?}", full.size);
    let r = h.state().view_rects()[0].1;
    let start = r.center();
    h.hover_at(start);
    h.step();
    h.drag_at(start);
    h.step();
    let frames = 60;
    let t = Instant::now();
    let mut render_ms = 0.0;
    for i in 0..frames {
        let p = start
            + Vec2::new(
                (i as f32 * 0.3).sin() * 120.0,
                (i as f32 * 0.2).cos() * 60.0,
            );
        h.hover_at(Pos2::new(p.x, p.y));
        h.step();
        // Painting the window is measured separately below: the harness
        // reads every painted frame back to the CPU, which a window does not.
        let f = h.state().last_3d_frame().unwrap();
        assert!(f.rendered, "frame {i} re-rendered while dragging");
        assert!(f.size[0].max(f.size[1]) < 512, "reduced while dragging");
        render_ms += f.render_ms;
    }
    let secs = t.elapsed().as_secs_f64();
    let fps = frames as f64 / secs;
    let tp = Instant::now();
    for _ in 0..5 {
        h.step();
        h.render().unwrap();
    }
    let paint_ms = tp.elapsed().as_secs_f64() * 1000.0 / 5.0;
    let reduced = h.state().last_3d_frame().unwrap();
    h.drop_at(start);
    for _ in 0..30 {
        h.step();
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let refined = h.state().last_3d_frame().unwrap();
    assert_eq!(
        refined.size[0].max(refined.size[1]),
        512,
        "refined when still"
    );
    println!(
        "adapter: {}\nstep + paint + readback of a still frame: {paint_ms:.1} ms\nwhile dragging: {fps:.1} frames/s over {frames} frames ({:.1} ms per frame, 3D {:.1} ms, {}x{} px, {} slices)\nstill: {}x{} px, {} slices, 3D {:.1} ms",
        h.state().adapter_name(),
        1000.0 * secs / frames as f64,
        render_ms / frames as f32,
        reduced.size[0],
        reduced.size[1],
        reduced.slices,
        refined.size[0],
        refined.size[1],
        refined.slices,
        refined.render_ms,
    );
}
