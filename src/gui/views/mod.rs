//! The four views (3D, XY, XZ, YZ) and their layouts (2×2 grid, 3D + 3
//! slices, a row), any of which can be maximised.

pub mod box_occlusion;
pub mod ray_debugger;
pub mod ruler_overlay;
mod slice_geometry;
mod slice_overlay;
pub mod slice_view;
pub mod volume_view;

use super::command::Command;
use super::state::{Layout, ViewId};
use egui::{Align2, Color32, FontId, Rect, Vec2};

/// Height of a view's header strip.
pub const HEADER: f32 = 20.0;

/// Gap between views, in points.
pub const GAP: f32 = 2.0;

/// The rects of the visible views in `area`: all four arranged by
/// `layout`, or the maximised one alone.
pub fn layout(area: Rect, layout: Layout, maximised: Option<ViewId>) -> Vec<(ViewId, Rect)> {
    use super::state::Axis;
    if let Some(v) = maximised {
        return vec![(v, area)];
    }
    let slices = [
        ViewId::Slice(Axis::Z),
        ViewId::Slice(Axis::Y),
        ViewId::Slice(Axis::X),
    ];
    let at = |x: f32, y: f32, w: f32, h: f32| {
        Rect::from_min_size(area.min + Vec2::new(x, y), Vec2::new(w, h))
    };
    let (w, h) = (area.width(), area.height());
    match layout {
        Layout::Grid => {
            let half = (area.size() - Vec2::splat(GAP)) / 2.0;
            let cell = |c: f32, r: f32| at(c * (half.x + GAP), r * (half.y + GAP), half.x, half.y);
            vec![
                (ViewId::Volume, cell(0.0, 0.0)),
                (slices[0], cell(1.0, 0.0)),
                (slices[1], cell(0.0, 1.0)),
                (slices[2], cell(1.0, 1.0)),
            ]
        }
        Layout::OneAndThree => {
            // The 3D view takes two thirds of the width; the slices share
            // the last third, one above the other.
            let big = ((w - GAP) * 2.0 / 3.0).round();
            let small_w = w - GAP - big;
            let small_h = (h - 2.0 * GAP) / 3.0;
            let mut v = vec![(ViewId::Volume, at(0.0, 0.0, big, h))];
            for (i, s) in slices.iter().enumerate() {
                let y = i as f32 * (small_h + GAP);
                v.push((*s, at(big + GAP, y, small_w, small_h)));
            }
            v
        }
        Layout::Row => {
            let cw = (w - 3.0 * GAP) / 4.0;
            std::iter::once(ViewId::Volume)
                .chain(slices)
                .enumerate()
                .map(|(i, id)| (id, at(i as f32 * (cw + GAP), 0.0, cw, h)))
                .collect()
        }
    }
}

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
