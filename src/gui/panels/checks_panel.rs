//! The checks report of the volume on screen (the same as `volscope check`),
//! with a "show" button per finding that moves the slice views to its worst
//! voxel, and "show in scene" where the finding's effect shows on a lit
//! surface.

use super::{edit_view, PanelCtx};
use crate::analysis::Severity;
use crate::gui::command::Command;
use crate::gui::scene_preview::Show;
use crate::scene::Use;

/// Report text with the symbols the default UI font lacks spelled out, so
/// they never draw as boxes.
fn plain(s: &str) -> String {
    s.replace('→', "->")
        .replace('≥', ">=")
        .replace('∞', "inf")
        .replace('∇', "grad ")
        .replace('√', "sqrt ")
        .replace('⁵', "^5")
        .replace('⁴', "^4")
        .replace('−', "-")
}

/// The scene use that shows a finding's effect on a lit surface: the
/// light-vector findings on the bumped wall, a half-texel offset of a
/// scalar on the floor under its glow; None for the rest.
pub fn scene_use_for(id: &str, channels: u8) -> Option<Use> {
    match id {
        "light-sign" | "light-direction" | "axis-flip" | "axis-swap" | "vector-length"
        | "filter-shortening" | "zero-vector" | "centre-offset"
            if channels >= 4 =>
        {
            Some(Use::LightVector)
        }
        "half-offset" if channels >= 4 => Some(Use::LightVector),
        "half-offset" => Some(Use::Attenuation),
        _ => None,
    }
}

/// Draw the section.
pub fn show(ui: &mut egui::Ui, p: &PanelCtx<'_>, out: &mut Vec<Command>) {
    let Some(report) = p.doc.checks.get() else {
        ui.horizontal(|ui| {
            ui.spinner();
            ui.weak("checking…");
        });
        ui.ctx()
            .request_repaint_after(std::time::Duration::from_millis(100));
        return;
    };
    ui.label(plain(&report.summary))
        .on_hover_text("What `volscope check` reports for this volume");
    for (n, f) in report.findings.iter().enumerate() {
        let (tag, colour) = match f.severity {
            Severity::Error => ("error", egui::Color32::from_rgb(230, 90, 80)),
            Severity::Warn => ("warn", egui::Color32::from_rgb(230, 180, 60)),
            Severity::Info => ("info", ui.visuals().weak_text_color()),
        };
        ui.horizontal_wrapped(|ui| {
            ui.colored_label(colour, tag);
            ui.strong(&f.id);
            if let Some(v) = f.voxel {
                if ui
                    .small_button("show")
                    .on_hover_text(format!(
                        "Move the slice views to voxel ({}, {}, {})",
                        v[0], v[1], v[2]
                    ))
                    .clicked()
                {
                    out.push(Command::SetCrosshair(v));
                }
            }
        });
        if let Some(u) = scene_use_for(&f.id, p.doc.volume.channels) {
            if ui
                .small_button("show in scene")
                .on_hover_text("See what this does on a lit surface: the Scene preview, baked against analytic")
                .clicked()
            {
                edit_view(p.view, out, |v| {
                    let s = &mut v.scene;
                    s.enabled = true;
                    s.usage = Some(u);
                    s.set_stage(u);
                    s.show = Show::Difference;
                });
            }
        }
        ui.label(plain(&f.message)).on_hover_text(format!(
            "value {:.4e}, threshold {:.4e}",
            f.value, f.threshold
        ));
        if !f.advice.is_empty() {
            ui.weak(plain(&f.advice));
        }
        if n + 1 < report.findings.len() {
            ui.separator();
        }
    }
    if !report.storage.advice.is_empty() {
        ui.separator();
        ui.label("Storage")
            .on_hover_text("The smallest format within 1/255 of the range, measured by encoding");
        ui.weak(plain(&report.storage.advice));
    }
}
