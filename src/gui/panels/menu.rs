//! The menu bar: File, View, Transfer function, Help.

use super::PanelCtx;
use crate::gui::command::Command;
use crate::gui::state::{Axis, Layout, ViewId};
use crate::gui::tf_model;

/// Draw the menu bar.
pub fn show(ui: &mut egui::Ui, p: &PanelCtx<'_>, out: &mut Vec<Command>) {
    egui::MenuBar::new().ui(ui, |ui| {
        ui.menu_button("File", |ui| {
            if ui
                .button("Open…  (Ctrl+O)")
                .on_hover_text("Open a volume file or folder")
                .clicked()
            {
                out.push(Command::OpenDialog);
            }
            if ui
                .button("Open URL…")
                .on_hover_text("Open a Zarr or OME-Zarr store over HTTP, coarse to fine")
                .clicked()
            {
                out.push(Command::OpenUrlDialog);
            }
            ui.menu_button("Open recent", |ui| {
                if p.recent.is_empty() {
                    ui.weak("No recent files");
                }
                for r in p.recent {
                    let name = r.display().to_string();
                    if ui
                        .button(&name)
                        .on_hover_text("Open this file again")
                        .clicked()
                    {
                        out.push(Command::Open(r.clone()));
                    }
                }
                ui.separator();
                if ui
                    .button("Clear recent files")
                    .on_hover_text("Forget the list")
                    .clicked()
                {
                    out.push(Command::ClearRecent);
                }
            });
            if ui
                .button("Compare with…")
                .on_hover_text(
                    "Load a second volume (B) of the same grid; B swaps A and B, D shows |A-B|",
                )
                .clicked()
            {
                out.push(Command::CompareDialog);
            }
            if p.compare.is_some()
                && ui
                    .button("Close comparison")
                    .on_hover_text("Forget B and show A alone")
                    .clicked()
            {
                out.push(Command::CloseCompare);
            }
            if ui
                .button("Reload  (F5)")
                .on_hover_text("Read the file on screen again")
                .clicked()
            {
                out.push(Command::Reload);
            }
            if ui
                .button("Default volume")
                .on_hover_text("Show the built-in volume")
                .clicked()
            {
                out.push(Command::LoadDefault);
            }
            ui.separator();
            if ui
                .button("Export image…  (Ctrl+Shift+S)")
                .on_hover_text(
                    "Render the 3D view or all views offscreen as PNG or EXR, at the window's \
                     size or a chosen one, with the settings embedded",
                )
                .clicked()
            {
                out.push(Command::ExportDialog);
            }
            if ui
                .button("Export again  (F12, Ctrl+S)")
                .on_hover_text("Export with the last settings under a fresh name")
                .clicked()
            {
                out.push(Command::ExportAgain);
            }
            if ui
                .button("Window screenshot (PNG)")
                .on_hover_text("Save the whole window, panels included, as it is on screen")
                .clicked()
            {
                out.push(Command::Screenshot(None));
            }
            if ui
                .button("Window screenshot as…")
                .on_hover_text("Choose where to save the window screenshot")
                .clicked()
            {
                out.push(Command::ScreenshotDialog);
            }
            ui.separator();
            if ui
                .button("Save session…")
                .on_hover_text("Save file, view and transfer function as .volscope.ron")
                .clicked()
            {
                out.push(Command::SaveSession(None));
            }
            if ui
                .button("Open session…")
                .on_hover_text("Restore a .volscope.ron session")
                .clicked()
            {
                out.push(Command::OpenSession(None));
            }
            ui.separator();
            if ui.button("Quit").on_hover_text("Close volscope").clicked() {
                out.push(Command::Quit);
            }
        });
        ui.menu_button("View", |ui| {
            for v in [
                ViewId::Volume,
                ViewId::Slice(Axis::Z),
                ViewId::Slice(Axis::Y),
                ViewId::Slice(Axis::X),
            ] {
                if ui
                    .button(format!("Maximise {}", v.title()))
                    .on_hover_text("Show this view alone")
                    .clicked()
                {
                    out.push(Command::Maximise(Some(v)));
                }
            }
            if ui
                .button("All views  (Esc)")
                .on_hover_text("Show all four views in the layout")
                .clicked()
            {
                out.push(Command::Maximise(None));
            }
            ui.separator();
            for l in Layout::ALL {
                let on = p.view.layout == l && p.view.maximised.is_none();
                if ui
                    .radio(on, format!("Layout: {}", l.label()))
                    .on_hover_text("Arrange the four views this way (L steps through the layouts)")
                    .clicked()
                {
                    out.push(Command::SetLayout(l));
                }
            }
            ui.separator();
            if ui
                .button("Log  (Ctrl+L)")
                .on_hover_text("Show or hide the log panel")
                .clicked()
            {
                out.push(Command::ToggleLog);
            }
        });
        ui.menu_button("Transfer function", |ui| {
            for name in tf_model::PRESETS {
                if ui
                    .button(format!("Preset: {name}"))
                    .on_hover_text("Replace the transfer function with this preset")
                    .clicked()
                {
                    if let Some(tf) = tf_model::preset_over(name, p.view.tf.range) {
                        out.push(Command::SetTf(tf));
                    }
                }
            }
            ui.separator();
            if ui
                .button("Load…")
                .on_hover_text("Load a transfer function (JSON)")
                .clicked()
            {
                out.push(Command::LoadTf(None));
            }
            if ui
                .button("Save…")
                .on_hover_text("Save the transfer function (JSON)")
                .clicked()
            {
                out.push(Command::SaveTf(None));
            }
        });
        ui.menu_button("Help", |ui| {
            if ui
                .button("Keyboard shortcuts  (H, F1)")
                .on_hover_text("Show the shortcut sheet")
                .clicked()
            {
                out.push(Command::ToggleHelp);
            }
        });
    });
}
