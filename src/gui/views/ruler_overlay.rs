//! The ruler on a slice view: Shift+drag draws it, it is drawn with its
//! length at the middle, and the line-profile window plots the values
//! under it (with the length as a widget, so tests and screen readers see
//! it).

use crate::gui::command::Command;
use crate::gui::document::Document;
use crate::gui::panels::edit_view;
use crate::session::ruler::Ruler;
use crate::session::state::{Axis, ViewState};
use egui::{Align2, Color32, FontId, Pos2, Stroke, Vec2};

const COLOUR: Color32 = Color32::from_rgb(255, 210, 60);

/// Shift+primary drag on a slice view: the ruler from the press to the
/// pointer, in texel coordinates clamped to the slice. Returns true when
/// the drag was the ruler's (so it does not also move the crosshair).
#[allow(clippy::too_many_arguments)]
pub fn drag(
    ui: &egui::Ui,
    resp: &egui::Response,
    texel: impl Fn(Pos2) -> (f32, f32),
    size: [u32; 2],
    axis: Axis,
    slice: u32,
    view: &ViewState,
    out: &mut Vec<Command>,
) -> bool {
    let shift = ui.input(|i| i.modifiers.shift);
    if !(shift && resp.dragged_by(egui::PointerButton::Primary)) {
        return false;
    }
    let (Some(o), Some(p)) = (
        ui.input(|i| i.pointer.press_origin()),
        resp.interact_pointer_pos(),
    ) else {
        return true;
    };
    let clamp = |q: Pos2| {
        let (x, y) = texel(q);
        [x.clamp(0.0, size[0] as f32), y.clamp(0.0, size[1] as f32)]
    };
    let r = Ruler {
        axis,
        slice,
        a: clamp(o),
        b: clamp(p),
    };
    edit_view(view, out, |v| v.ruler = Some(r));
    true
}

/// Draw the ruler when it is on this view's slice.
pub fn draw(
    painter: &egui::Painter,
    screen: impl Fn(f32, f32) -> Pos2,
    axis: Axis,
    slice: u32,
    view: &ViewState,
    doc: &Document,
) {
    let Some(r) = view.ruler.filter(|r| r.axis == axis && r.slice == slice) else {
        return;
    };
    let (a, b) = (screen(r.a[0], r.a[1]), screen(r.b[0], r.b[1]));
    painter.line_segment([a, b], Stroke::new(2.0, COLOUR));
    let d = b - a;
    let n = if d.length() > 0.0 {
        Vec2::new(-d.y, d.x).normalized() * 5.0
    } else {
        Vec2::ZERO
    };
    for e in [a, b] {
        painter.line_segment([e - n, e + n], Stroke::new(2.0, COLOUR));
    }
    let l = r.length(&doc.volume);
    painter.text(
        a + d * 0.5 + n * 2.0,
        Align2::CENTER_CENTER,
        format!("{} {}", crate::volume::sig6(l.value), l.unit),
        FontId::monospace(12.0),
        COLOUR,
    );
}

/// The line-profile window, while a ruler exists.
pub fn profile_window(
    ctx: &egui::Context,
    doc: &Document,
    view: &ViewState,
    out: &mut Vec<Command>,
) {
    let Some(r) = view.ruler else {
        return;
    };
    let channel = view.channel.single().unwrap_or(0);
    let l = r.length(&doc.volume);
    let pts = r.profile(&doc.volume, channel);
    egui::Window::new("Line profile")
        .default_size([360.0, 200.0])
        .show(ctx, |ui| {
            ui.horizontal(|ui| {
                ui.label(format!(
                    "length {} {} on {} slice {}",
                    crate::volume::sig6(l.value),
                    l.unit,
                    r.axis.view_name(),
                    r.slice
                ));
                if ui
                    .button("Clear")
                    .on_hover_text("Remove the ruler (Shift+drag on a slice draws one)")
                    .clicked()
                {
                    edit_view(view, out, |v| v.ruler = None);
                }
            });
            let (lo, hi) = pts
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                    (a.min(p.1), b.max(p.1))
                });
            ui.label(format!(
                "values {} to {}",
                crate::volume::sig6(lo),
                crate::volume::sig6(hi)
            ));
            let line = egui_plot::Line::new(
                "profile",
                egui_plot::PlotPoints::from_iter(pts.iter().map(|p| [p.0, p.1])),
            );
            egui_plot::Plot::new("line-profile")
                .height(140.0)
                .x_axis_label(l.unit)
                .allow_scroll(false)
                .show(ui, |p| p.line(line));
        });
}
