//! The A/B comparison section: load B, switch between A, B and the
//! difference heat map, and the per-channel max, RMS and PSNR of
//! `volscope diff`.

use super::PanelCtx;
use crate::gui::command::Command;
use crate::gui::compare::{CompareMode, Comparison};
use crate::gui::probe::fmt_value;

/// Draw the section.
pub fn show(ui: &mut egui::Ui, p: &PanelCtx<'_>, out: &mut Vec<Command>) {
    let Some(c) = p.compare else {
        ui.weak("Compare this volume (A) with a second one (B) of the same grid.");
        if ui
            .button("Compare with…")
            .on_hover_text("Pick B; or drop a file with Shift held")
            .clicked()
        {
            out.push(Command::CompareDialog);
        }
        return;
    };
    ui.label(format!("A: {}", p.doc.name))
        .on_hover_text("The volume that was open");
    ui.label(format!("B: {}", c.b.name))
        .on_hover_text("The volume compared against");
    ui.horizontal(|ui| {
        for (m, tip) in [
            (
                CompareMode::A,
                "Show A in the slice and 3D views (key B swaps)",
            ),
            (
                CompareMode::B,
                "Show B in the slice and 3D views (key B swaps)",
            ),
            (
                CompareMode::Difference,
                "Show |A-B| per voxel as a heat map in the slice views (key D)",
            ),
        ] {
            if ui
                .selectable_label(c.mode == m, m.label())
                .on_hover_text(tip)
                .clicked()
                && c.mode != m
            {
                out.push(Command::SetCompareMode(m));
            }
        }
    });
    statistics_table(ui, c);
    ui.label(format!("|A-B| scale: 0 to {}", c.scale_text()))
        .on_hover_text("The heat map runs from black (equal) to white (this value)");
    let worst = c
        .report
        .channels
        .iter()
        .filter(|ch| ch.max > 0.0)
        .max_by(|x, y| x.max.total_cmp(&y.max));
    ui.horizontal(|ui| {
        if let Some(w) = worst {
            let v = w.worst_voxel;
            if ui
                .button("Show worst voxel")
                .on_hover_text(format!(
                    "Move the slice views to ({}, {}, {}), where |A-B| is largest",
                    v[0], v[1], v[2]
                ))
                .clicked()
            {
                out.push(Command::SetCrosshair(v));
            }
        } else {
            ui.weak("A and B are identical");
        }
        if ui
            .button("Close comparison")
            .on_hover_text("Forget B and show A alone")
            .clicked()
        {
            out.push(Command::CloseCompare);
        }
    });
}

/// Per channel: the largest |A-B|, its RMS and the PSNR.
fn statistics_table(ui: &mut egui::Ui, c: &Comparison) {
    let names = ["R", "G", "B", "A"];
    egui::Grid::new("compare-stats")
        .num_columns(4)
        .striped(true)
        .show(ui, |ui| {
            ui.strong("channel");
            ui.strong("max")
                .on_hover_text("Largest |A-B|, in the units the probe shows");
            ui.strong("RMS").on_hover_text("Root mean square of A-B");
            ui.strong("PSNR")
                .on_hover_text("20 log10(range / RMS), in dB; inf when identical");
            ui.end_row();
            for (i, ch) in c.report.channels.iter().enumerate() {
                ui.label(names.get(i).copied().unwrap_or("?"));
                ui.monospace(fmt_value(ch.max as f32));
                ui.monospace(fmt_value(ch.rms as f32));
                ui.monospace(if ch.psnr.is_finite() {
                    format!("{:.1} dB", ch.psnr)
                } else {
                    "inf".into()
                });
                ui.end_row();
            }
        });
}
