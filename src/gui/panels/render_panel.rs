//! 3D rendering settings and camera controls.

use super::{edit_view, PanelCtx};
use crate::gui::camera::AxisView;
use crate::gui::command::Command;
use crate::gui::state::RenderPath;
use crate::gui::state_limits as limits;

/// Draw the section.
pub fn show(ui: &mut egui::Ui, p: &PanelCtx<'_>, out: &mut Vec<Command>) {
    edit_view(p.view, out, |v| {
        let r = &mut v.render;
        ui.horizontal(|ui| {
            ui.label("Path:");
            ui.radio_value(&mut r.path, RenderPath::Slices, "slices")
                .on_hover_text("View-aligned slices composited with blending");
            ui.radio_value(&mut r.path, RenderPath::Compute, "compute")
                .on_hover_text("Ray marching in a compute shader");
        });
        ui.add(
            egui::Slider::new(&mut r.slices, limits::SLICES)
                .text("Slices")
                .logarithmic(true),
        )
        .on_hover_text("Slices (samples) across the volume when still");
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
                v.camera.reset();
            }
        });
    });
}
