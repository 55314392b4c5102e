//! The 3D view's ray debugger: while the pointer rests over the 3D view, a
//! small plot of the samples along that pixel's ray (the value as a
//! transfer-function position, each sample's opacity, the opacity
//! accumulated front to back) over the distance along the ray, where the
//! ray enters and leaves the box, and the composited colour. The samples
//! come from the bridge, which traces the ray on the CPU exactly as the
//! renderer composites it.

use crate::render::cpu_slicer::RayTrace;
use egui::{Color32, Pos2, Rect, Vec2};
use egui_plot::{Legend, Line, Plot, PlotPoints, VLine};

/// What the debugger shows for the pixel under the pointer.
#[derive(Debug, Clone)]
pub struct RayDebug {
    /// Pixel of the 3D image (column, row from the top).
    pub pixel: [u32; 2],
    /// The trace, or why there is none.
    pub trace: Result<RayTrace, String>,
    /// The transfer function's domain, to plot values as positions in it.
    pub domain: [f32; 2],
}

impl RayDebug {
    /// (distance, value as TF position, sample alpha, accumulated alpha) of
    /// every sample: the plotted data.
    pub fn series(&self) -> Vec<[f64; 4]> {
        let Ok(t) = &self.trace else {
            return Vec::new();
        };
        let [lo, hi] = self.domain.map(f64::from);
        t.samples
            .iter()
            .map(|s| {
                let u = ((s.value - lo) / (hi - lo)).clamp(0.0, 1.0);
                [
                    s.t,
                    if u.is_nan() { 0.0 } else { u },
                    s.alpha,
                    s.accumulated[3],
                ]
            })
            .collect()
    }
}

/// Draw the debugger next to `pointer`, kept inside `view`.
pub fn show(ctx: &egui::Context, view: Rect, pointer: Pos2, d: &RayDebug) {
    let size = Vec2::new(300.0, 210.0);
    let mut at = pointer + Vec2::new(18.0, 18.0);
    if at.x + size.x > view.max.x {
        at.x = pointer.x - 18.0 - size.x;
    }
    if at.y + size.y > view.max.y {
        at.y = pointer.y - 18.0 - size.y;
    }
    at.x = at.x.max(view.min.x);
    at.y = at.y.max(view.min.y);
    egui::Area::new(egui::Id::unique("ray-debugger"))
        .fixed_pos(at)
        .order(egui::Order::Tooltip)
        .interactable(false)
        .show(ctx, |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                ui.set_max_width(size.x - 16.0);
                body(ui, d);
            });
        });
}

fn body(ui: &mut egui::Ui, d: &RayDebug) {
    ui.label(
        egui::RichText::new(format!("Ray of pixel ({}, {})", d.pixel[0], d.pixel[1])).strong(),
    );
    let t = match &d.trace {
        Ok(t) => t,
        Err(e) => {
            ui.label(format!("no trace: {e}"));
            return;
        }
    };
    let Some((t0, t1)) = t.box_interval else {
        ui.label("ray misses the volume");
        return;
    };
    let s = d.series();
    let line = |name: &str, k: usize, colour: Color32| {
        Line::new(
            name.to_string(),
            PlotPoints::from(s.iter().map(|p| [p[0], p[k]]).collect::<Vec<_>>()),
        )
        .color(colour)
        .width(1.5)
    };
    Plot::new("ray-debugger-plot")
        .width(280.0)
        .height(120.0)
        .allow_drag(false)
        .allow_zoom(false)
        .allow_scroll(false)
        .allow_boxed_zoom(false)
        .show_x(false)
        .show_y(false)
        .include_y(0.0)
        .include_y(1.0)
        .include_x(t0)
        .include_x(t1)
        .legend(Legend::default())
        .show(ui, |p| {
            p.line(line("value", 1, Color32::from_rgb(120, 180, 255)));
            p.line(line("sample alpha", 2, Color32::from_rgb(255, 150, 60)));
            p.line(line("accumulated", 3, Color32::from_rgb(240, 240, 240)));
            p.vline(VLine::new("enters", t0).color(Color32::from_gray(140)));
            p.vline(VLine::new("leaves", t1).color(Color32::from_gray(140)));
        });
    ui.label(format!(
        "box {t0:.1} to {t1:.1} along the ray, {} samples, Δ = {:.3}",
        t.samples.len(),
        t.delta
    ));
    let c = t.colour;
    ui.horizontal(|ui| {
        let (r, _) = ui.allocate_exact_size(Vec2::splat(14.0), egui::Sense::hover());
        let k = 1.0 - c[3] as f32;
        let bg = crate::gui::cpu_raycast::BACKGROUND;
        let srgb = |i: usize| {
            let lin = (c[i] as f32 + k * bg[i]).clamp(0.0, 1.0);
            (crate::render::readback::linear_to_srgb(lin) * 255.0).round() as u8
        };
        ui.painter()
            .rect_filled(r, 2.0, Color32::from_rgb(srgb(0), srgb(1), srgb(2)));
        ui.monospace(format!(
            "rgba {:.3} {:.3} {:.3} {:.3}",
            c[0], c[1], c[2], c[3]
        ));
    });
}
