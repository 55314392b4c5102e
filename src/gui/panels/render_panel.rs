//! 3D rendering settings and camera controls.

use super::{edit_view, radio_row, PanelCtx};
use crate::gui::bridge::TARGETS_LSB;
use crate::gui::command::Command;
use crate::gui::quality::estimate;
use crate::session::camera::AxisView;
use crate::session::state::{RenderPath, RenderSettings};
use crate::session::state_limits as limits;

/// Draw the section.
pub fn show(ui: &mut egui::Ui, p: &PanelCtx<'_>, out: &mut Vec<Command>) {
    edit_view(p.view, out, |v| {
        let r = &mut v.render;
        let slices = "View-aligned slices composited with blending";
        radio_row(
            ui,
            "Path:",
            &mut r.path,
            [
                (RenderPath::Slices, "slices", slices),
                (
                    RenderPath::Compute,
                    "compute",
                    "Ray marching in a compute shader",
                ),
            ],
        );
        super::mode_panel::show(ui, p, r);
        quality(ui, p, r);
        ui.add(
            egui::Slider::new(&mut r.resolution, limits::RESOLUTION)
                .text("Resolution")
                .logarithmic(true),
        )
        .on_hover_text("Longest side of the 3D image in pixels when still");
        ui.add(egui::Slider::new(&mut r.drag_divisor, limits::DRAG_DIVISOR).text("Drag divisor"))
            .on_hover_text("While dragging, divide slices and resolution by this");
        ui.checkbox(&mut r.preintegrated, "Pre-integrated")
            .on_hover_text("Use the pre-integrated transfer function table");
        ui.checkbox(&mut r.bounding_box, "Bounding box")
            .on_hover_text("Outline the volume's box");
        ui.horizontal(|ui| {
            ui.radio_value(&mut v.camera.perspective, true, "perspective")
                .on_hover_text("Perspective projection (P toggles)");
            ui.radio_value(&mut v.camera.perspective, false, "orthographic")
                .on_hover_text("Orthographic projection (P toggles)");
        });
        ui.horizontal_wrapped(|ui| {
            for (i, a) in AxisView::ALL.iter().enumerate() {
                if ui
                    .button(a.label())
                    .on_hover_text(format!("Look along {} (key {})", a.label(), i + 1))
                    .clicked()
                {
                    v.camera.look_along(*a);
                }
            }
            if ui
                .button("Reset")
                .on_hover_text("Reset the camera (R)")
                .clicked()
            {
                // The 3D view's own aspect is not known here; a square view
                // errs on the side of showing the whole box.
                v.camera.reset_fitted(p.doc.box_half(), 1.0);
            }
        });
    });
}

/// Quality as an error target (or slices by hand), with the predicted
/// largest error of the still image next to it.
fn quality(ui: &mut egui::Ui, p: &PanelCtx<'_>, r: &mut RenderSettings) {
    let name = |q: f32| {
        if q > 0.0 {
            format!("≤ {q} LSB")
        } else {
            "custom slices".to_owned()
        }
    };
    egui::ComboBox::from_label("Quality")
        .selected_text(name(r.quality_lsb))
        .show_ui(ui, |ui| {
            for q in TARGETS_LSB.iter().map(|&t| t as f32).chain([0.0]) {
                ui.selectable_value(&mut r.quality_lsb, q, name(q));
            }
        })
        .response
        .on_hover_text(
            "Largest error of the still image in 8-bit steps (1 LSB = 1/255 of \
             full colour), measured against an exact integration of a small view; \
             the slice count follows from it. \"custom slices\" sets the count by hand.",
        );
    let idle = !ui.input(|i| i.pointer.any_down());
    let est = estimate(ui.ctx(), &p.doc.volume, &p.view.tf, r, idle);
    if r.quality_lsb > 0.0 {
        if let Some(e) = est {
            r.slices = e.slices;
        }
    }
    ui.add_enabled(
        r.quality_lsb <= 0.0,
        egui::Slider::new(&mut r.slices, limits::SLICES)
            .text("Slices")
            .logarithmic(true),
    )
    .on_hover_text("Slices (samples) across the volume when still");
    let text = match est {
        Some(e) if e.met => format!("predicted error ≤ {:.2} LSB", e.predicted_lsb),
        Some(e) => format!(
            "target not reached: {:.2} LSB at {} slices",
            e.predicted_lsb, e.slices
        ),
        None if p.doc.volume.channels != 1 => "predicted error: scalar volumes only".into(),
        None => "predicted error: measuring…".into(),
    };
    ui.label(text).on_hover_text(
        "Predicted largest error of the still 3D image for this setting, from \
         the f64 slicer against the f64 reference on a 32×32 view, times 1.5",
    );
}
