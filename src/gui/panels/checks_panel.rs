//! The checks report of the volume on screen (the same as `volscope check`),
//! with a "show" button per finding that moves the slice views to its worst
//! voxel.

use super::PanelCtx;
use crate::analysis::Severity;
use crate::gui::command::Command;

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
