//! File → Open URL…: an OME-Zarr or Zarr store by `http(s)://` or
//! `file://` URL. It opens coarse to fine like a dropped store folder, and
//! the current volume stays until the first level arrives.

use crate::gui::command::Command;
use std::path::PathBuf;

/// The dialog's text.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UrlDialog {
    /// The URL as typed.
    pub url: String,
}

impl UrlDialog {
    /// Whether the text is a URL volscope opens.
    pub fn valid(&self) -> bool {
        crate::formats::zarr::is_url(self.url.trim())
    }

    /// Draw it; the command the user chose, if any.
    pub fn show(&mut self, ctx: &egui::Context) -> Option<Command> {
        let mut cmd = None;
        egui::Window::new("Open URL")
            .collapsible(false)
            .resizable(false)
            .show(ctx, |ui| {
                let l = ui.label("Zarr or OME-Zarr store URL");
                let edit = ui
                    .add(
                        egui::TextEdit::singleline(&mut self.url)
                            .hint_text("https://host/path/image.ome.zarr")
                            .desired_width(420.0),
                    )
                    .labelled_by(l.id);
                let ok = self.valid();
                let enter = edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                if !ok && !self.url.trim().is_empty() {
                    ui.colored_label(
                        egui::Color32::from_rgb(230, 150, 60),
                        "starts with http://, https:// or file://",
                    );
                }
                ui.horizontal(|ui| {
                    let open = ui
                        .add_enabled(ok, egui::Button::new("Open"))
                        .on_hover_text("Fetch the coarsest level first, then refine");
                    if open.clicked() || (enter && ok) {
                        cmd = Some(Command::Open(PathBuf::from(self.url.trim())));
                    }
                    if ui
                        .button("Cancel")
                        .on_hover_text("Keep the current volume")
                        .clicked()
                    {
                        cmd = Some(Command::CloseUrlDialog);
                    }
                });
            });
        cmd
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_urls_volscope_opens_are_valid() {
        let mut d = UrlDialog::default();
        assert!(!d.valid());
        d.url = " https://example.org/a.ome.zarr ".into();
        assert!(d.valid());
        d.url = "ftp://example.org/a.zarr".into();
        assert!(!d.valid());
        d.url = "file:///data/a.zarr".into();
        assert!(d.valid());
    }
}
