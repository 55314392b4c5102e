//! The window's own life: its context, whether the session is kept, the
//! frames laid out and what they cost, and what happens when its GPU device
//! is lost.

use crate::gui::restart::{self, Restarter};
use crate::gui::views::volume_view::VolumeView;
use std::time::Instant;

/// The lifecycle: grouped because it belongs to the window and the process
/// rather than to anything shown, and only the frame loop, saving and the
/// restart path read it.
pub struct Lifecycle {
    pub(in crate::gui) ctx: egui::Context,
    /// Restore and save the last session through eframe's storage.
    pub(in crate::gui) persist: bool,
    /// Smoothed CPU time per frame, milliseconds.
    pub(in crate::gui) frame_ms: f32,
    /// `VOLSCOPE_FRAME_LOG` set: print every frame's interval, CPU time, 3D
    /// render time and where the last paint went to stderr; `=continuous` also repaints every frame, to
    /// measure what painting the window costs by itself.
    pub(in crate::gui) frame_log: Option<Instant>,
    /// Frames laid out so far.
    pub(in crate::gui) frames: u64,
    /// What happens when the window's own GPU device is lost.
    pub(in crate::gui) restarter: Restarter,
    /// Set once the window's device was lost and a restart was tried.
    pub(in crate::gui) restart_tried: bool,
    /// Frames after which the test hook destroys the window's device.
    pub(in crate::gui) destroy_after: Option<u64>,
}

impl Lifecycle {
    /// A window on `ctx` that has drawn nothing yet.
    pub(in crate::gui) fn new(ctx: egui::Context, persist: bool) -> Self {
        Self {
            ctx,
            persist,
            frame_ms: 0.0,
            frame_log: std::env::var_os("VOLSCOPE_FRAME_LOG").map(|_| Instant::now()),
            frames: 0,
            restarter: Restarter::default(),
            restart_tried: false,
            destroy_after: restart::destroy_after(),
        }
    }

    /// A frame was laid out in `ms` (its commands applied): log it and fold
    /// it into the smoothed frame time.
    pub(in crate::gui) fn frame_done(&mut self, ms: f32, volume_view: &VolumeView) {
        self.log_frame(ms, volume_view);
        self.frame_ms = if self.frame_ms == 0.0 {
            ms
        } else {
            self.frame_ms * 0.9 + ms * 0.1
        };
    }

    /// With `VOLSCOPE_FRAME_LOG` set, print this frame's line to stderr
    /// (`ms`: the time spent laying it out and applying its commands).
    fn log_frame(&mut self, ms: f32, volume_view: &VolumeView) {
        let Some(last) = &mut self.frame_log else {
            return;
        };
        let f = volume_view.last_frame;
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64());
        // The previous frame's paint (eframe paints after `ui` returns):
        // texture uploads, acquiring the surface, submit and present.
        let p = eframe::egui_wgpu::winit::last_paint_times();
        // One line per frame, parsed by scripts/measure-fps.
        eprintln!(
            "frame t={now:.6} dt={:.2} ui={ms:.2} 3d={:.2} slices={} size={}x{} reduced={} \
             paint={:.2} upload={:.2} upload_kb={} acquire={:.2} submit={:.2} present={:.2}",
            last.elapsed().as_secs_f32() * 1000.0,
            f.map_or(0.0, |f| if f.rendered { f.render_ms } else { 0.0 }),
            f.map_or(0, |f| f.slices),
            f.map_or(0, |f| f.size[0]),
            f.map_or(0, |f| f.size[1]),
            u8::from(volume_view.reduced),
            p.total_ms,
            p.upload_ms,
            p.upload_bytes / 1024,
            p.acquire_ms,
            p.submit_ms,
            p.present_ms,
        );
        *last = Instant::now();
        if std::env::var_os("VOLSCOPE_FRAME_LOG").is_some_and(|v| v == "continuous") {
            self.ctx.request_repaint();
        }
    }
}
