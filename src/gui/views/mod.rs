//! The four views (3D, XY, XZ, YZ) and their layouts (2×2 grid, 3D + 3
//! slices, a row), any of which can be maximised.

pub mod box_occlusion;
pub mod ray_debugger;
pub mod ruler_overlay;
mod slice_overlay;
pub mod slice_view;
pub mod volume_view;

use super::command::Command;
use crate::session::state::ViewId;
use egui::{Align2, Color32, FontId, Rect, Vec2};

pub use crate::session::layout::{layout, GAP, HEADER};

/// Mouse-wheel movement this frame in lines (points count 1/40 line,
/// pages 10 lines); positive when the content moves down.
pub fn wheel_lines(i: &egui::InputState) -> f32 {
    i.raw
        .events
        .iter()
        .map(|e| match e {
            egui::Event::MouseWheel {
                unit,
                delta,
                modifiers,
                ..
            } if !modifiers.command && !modifiers.ctrl => match unit {
                egui::MouseWheelUnit::Line => delta.y,
                egui::MouseWheelUnit::Point => delta.y / 40.0,
                egui::MouseWheelUnit::Page => delta.y * 10.0,
            },
            _ => 0.0,
        })
        .sum()
}

/// Draw a view's header (title and the maximise/restore button); returns
/// the content rect below it.
pub fn header(
    ui: &mut egui::Ui,
    rect: Rect,
    view: ViewId,
    maximised: bool,
    subtitle: &str,
    out: &mut Vec<Command>,
) -> Rect {
    let head = Rect::from_min_size(rect.min, Vec2::new(rect.width(), HEADER));
    ui.painter().rect_filled(head, 0.0, Color32::from_gray(36));
    ui.painter().text(
        head.left_center() + Vec2::new(6.0, 0.0),
        Align2::LEFT_CENTER,
        format!("{}  {}", view.title(), subtitle),
        FontId::proportional(12.0),
        Color32::from_gray(220),
    );
    let (text, tip) = if maximised {
        (
            format!("Restore {}", view.title()),
            "Back to all four views (Esc)",
        )
    } else {
        (
            format!("Maximise {}", view.title()),
            "Show this view alone (double-click its header, or M over it)",
        )
    };
    let bw = 88.0;
    let brect = Rect::from_min_size(
        head.right_top() - Vec2::new(bw + 2.0, -1.0),
        Vec2::new(bw, HEADER - 2.0),
    );
    let b = ui
        .put(
            brect,
            egui::Button::new(egui::RichText::new(text).size(11.0)).small(),
        )
        .on_hover_text(tip);
    let head_resp = ui.interact(
        head.with_max_x(brect.left()),
        ui.scope_id().with(("header", view.title())),
        egui::Sense::click(),
    );
    if b.clicked() || head_resp.double_clicked() {
        out.push(Command::Maximise(if maximised { None } else { Some(view) }));
    }
    let over = ui
        .input(|i| i.pointer.hover_pos())
        .is_some_and(|p| rect.contains(p));
    if over && !ui.ctx().text_edit_focused() && ui.input(|i| i.key_pressed(egui::Key::M)) {
        out.push(Command::Maximise(if maximised { None } else { Some(view) }));
    }
    Rect::from_min_max(rect.min + Vec2::new(0.0, HEADER), rect.max)
}
