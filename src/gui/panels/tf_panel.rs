//! The transfer-function section: presets, load/save, range, log-scale
//! histogram toggle, and the editor.

use super::{edit_view, PanelCtx};
use crate::gui::command::Command;
use crate::gui::tf_editor::TfEditor;
use crate::session::tf_model;

/// Draw the section.
pub fn show(ui: &mut egui::Ui, p: &PanelCtx<'_>, editor: &mut TfEditor, out: &mut Vec<Command>) {
    let tf = &p.view.tf;
    ui.horizontal(|ui| {
        let mut choice: Option<&str> = None;
        egui::ComboBox::from_label("TF preset")
            .selected_text("choose…")
            .show_ui(ui, |ui| {
                for name in tf_model::PRESETS {
                    if ui.selectable_label(false, name).clicked() {
                        choice = Some(name);
                    }
                }
            })
            .response
            .on_hover_text("Replace the transfer function with a preset");
        if let Some(t) = choice.and_then(|n| tf_model::preset_over(n, tf.range)) {
            out.push(Command::SetTf(t));
        }
        if ui
            .button("Load…")
            .on_hover_text("Load a transfer function from JSON")
            .clicked()
        {
            out.push(Command::LoadTf(None));
        }
        if ui
            .button("Save…")
            .on_hover_text("Save the transfer function as JSON")
            .clicked()
        {
            out.push(Command::SaveTf(None));
        }
    });
    ui.horizontal(|ui| {
        let mut lo = tf.range[0];
        let mut hi = tf.range[1];
        let span = (hi - lo).abs().max(f32::EPSILON);
        let l = ui.label("Range");
        let c1 = ui
            .add(egui::DragValue::new(&mut lo).speed(span / 200.0))
            .labelled_by(l.id)
            .on_hover_text("Data value at the left end of the transfer function")
            .changed();
        let l2 = ui.label("to");
        let c2 = ui
            .add(egui::DragValue::new(&mut hi).speed(span / 200.0))
            .labelled_by(l2.id)
            .on_hover_text("Data value at the right end of the transfer function")
            .changed();
        if (c1 || c2) && hi > lo {
            let mut t = tf.clone();
            t.range = [lo, hi];
            out.push(Command::SetTf(t));
        }
        if ui
            .button("Fit")
            .on_hover_text("Fit the range to the data's finite values")
            .clicked()
        {
            let (a, b) = p.doc.range(
                p.view
                    .channel
                    .single()
                    .unwrap_or(0)
                    .min(p.doc.volume.channels - 1),
            );
            let mut t = tf.clone();
            t.fit_range(a, b);
            out.push(Command::SetTf(t));
        }
    });
    edit_view(p.view, out, |v| {
        ui.checkbox(&mut v.log_histogram, "Log-scale histogram")
            .on_hover_text("Show histogram counts on a log scale");
    });
    let ch = p.view.channel.single().unwrap_or(0) as usize;
    let hist = p.doc.histograms.get(ch).or(p.doc.histograms.first());
    if let Some(t) = editor.show(ui, tf, hist, p.view.log_histogram) {
        out.push(Command::SetTf(t));
    }
}
