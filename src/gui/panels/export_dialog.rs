//! The export dialog (File → Export image…, or F12 before the first
//! export): what to export (the 3D view or all views), PNG or EXR, the
//! window's size or a chosen one, and where. Returns a command; the app
//! renders and writes the image.

use super::radio_row;
use crate::gui::command::Command;
use crate::session::compose::{ExportFormat, ExportSettings, ExportSize, ExportViews, MAX_SIDE};
use std::path::PathBuf;

/// The dialog's fields.
#[derive(Debug, Clone)]
pub struct ExportDialog {
    /// What to export.
    pub views: ExportViews,
    /// File format.
    pub format: ExportFormat,
    /// Use a chosen size instead of the window's.
    pub custom: bool,
    /// The chosen size, pixels.
    pub size: [u32; 2],
    /// File to write; empty: the next free name in the screenshot folder.
    pub file: String,
}

impl ExportDialog {
    /// A dialog showing `s`.
    pub fn new(s: &ExportSettings, window: [u32; 2]) -> Self {
        let (custom, size) = match s.size {
            ExportSize::Window => (false, window),
            ExportSize::Custom(sz) => (true, sz),
        };
        Self {
            views: s.views,
            format: s.format,
            custom,
            size: size.map(|x| x.clamp(1, MAX_SIDE)),
            file: s
                .path
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default(),
        }
    }

    /// The settings the fields describe.
    pub fn settings(&self) -> ExportSettings {
        let file = self.file.trim();
        ExportSettings {
            views: self.views,
            format: self.format,
            size: if self.custom {
                ExportSize::Custom(self.size.map(|x| x.clamp(1, MAX_SIDE)))
            } else {
                ExportSize::Window
            },
            path: (!file.is_empty()).then(|| PathBuf::from(file)),
        }
    }

    /// Draw the dialog; `window` is the size "window size" means for each
    /// choice of views, (3D view, all views).
    pub fn show(&mut self, ctx: &egui::Context, window: ([u32; 2], [u32; 2])) -> Option<Command> {
        let mut cmd = None;
        egui::Window::new("Export image")
            .collapsible(false)
            .resizable(false)
            .show(ctx, |ui| {
                self.what_and_format(ui);
                self.size_fields(ui, window);
                self.file_field(ui);
                ui.horizontal(|ui| {
                    if ui
                        .button("Export")
                        .on_hover_text("Render and write the image (F12 repeats it)")
                        .clicked()
                    {
                        cmd = Some(Command::Export(self.settings()));
                    }
                    if ui
                        .button("Cancel")
                        .on_hover_text("Close without exporting")
                        .clicked()
                    {
                        cmd = Some(Command::CloseExportDialog);
                    }
                });
            });
        cmd
    }

    /// The views to export (3D alone or all) and the file format.
    fn what_and_format(&mut self, ui: &mut egui::Ui) {
        let all = "The 3D view and the three slice views, arranged as the layout \
                   arranges them (slices fitted to their cells)";
        radio_row(
            ui,
            "Views",
            &mut self.views,
            [
                (
                    ExportViews::Volume3d,
                    "3D view",
                    "The 3D view alone, at full quality",
                ),
                (ExportViews::All, "All views", all),
            ],
        );
        let png = "sRGB over the view background, for sharing";
        let exr = "Linear premultiplied RGBA in 32-bit float: keeps values above 1 \
                   and the alpha, for checking in tev or a compositor";
        radio_row(
            ui,
            "Format",
            &mut self.format,
            [
                (ExportFormat::Png, "PNG (8-bit sRGB)", png),
                (ExportFormat::Exr, "EXR (linear float)", exr),
            ],
        );
    }

    /// The window's size (for the views chosen) or a custom one, and the
    /// custom width and height, enabled only when chosen.
    fn size_fields(&mut self, ui: &mut egui::Ui, window: ([u32; 2], [u32; 2])) {
        let win = match self.views {
            ExportViews::Volume3d => window.0,
            ExportViews::All => window.1,
        };
        ui.horizontal(|ui| {
            ui.label("Size");
            ui.radio_value(
                &mut self.custom,
                false,
                format!("Window ({}×{})", win[0], win[1]),
            )
            .on_hover_text("The size the view has on screen, in pixels");
            ui.radio_value(&mut self.custom, true, "Custom size")
                .on_hover_text("Render offscreen at the size below");
        });
        ui.add_enabled_ui(self.custom, |ui| {
            ui.horizontal(|ui| {
                let l = ui.label("Width");
                ui.add(egui::DragValue::new(&mut self.size[0]).range(1..=MAX_SIDE))
                    .labelled_by(l.id)
                    .on_hover_text("Image width in pixels");
                let l = ui.label("Height");
                ui.add(egui::DragValue::new(&mut self.size[1]).range(1..=MAX_SIDE))
                    .labelled_by(l.id)
                    .on_hover_text("Image height in pixels");
            });
        });
    }

    /// The file to write (empty: an automatic name), and Browse… to pick it.
    fn file_field(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let l = ui.label("File");
            ui.add(
                egui::TextEdit::singleline(&mut self.file)
                    .hint_text("automatic name in the screenshot folder")
                    .desired_width(260.0),
            )
            .labelled_by(l.id)
            .on_hover_text(
                "Where to write; empty: volscope-<volume>-NNN in the screenshot folder. \
                 The extension follows the format.",
            );
            if ui
                .button("Browse…")
                .on_hover_text("Choose the file with a dialog")
                .clicked()
            {
                let ext = self.format.extension();
                if let Some(p) = rfd::FileDialog::new()
                    .add_filter(ext.to_ascii_uppercase(), &[ext])
                    .set_file_name(format!("volscope.{ext}"))
                    .save_file()
                {
                    self.file = p.display().to_string();
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_round_trip_to_settings() {
        let s = ExportSettings {
            views: ExportViews::All,
            format: ExportFormat::Exr,
            size: ExportSize::Custom([320, 200]),
            path: Some("/tmp/a.exr".into()),
        };
        assert_eq!(ExportDialog::new(&s, [10, 10]).settings(), s);
        let d = ExportDialog::new(&ExportSettings::default(), [640, 480]);
        assert_eq!(d.size, [640, 480]);
        assert_eq!(d.settings(), ExportSettings::default());
    }
}
