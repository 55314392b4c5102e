//! The log panel: every load, error and export, newest at the bottom.

use crate::gui::log::{Level, Log};

/// Draw the log.
pub fn show(ui: &mut egui::Ui, log: &Log) {
    egui::ScrollArea::vertical()
        .stick_to_bottom(true)
        .auto_shrink([false, false])
        .show(ui, |ui| {
            for e in log.entries() {
                let secs =
                    e.at.duration_since(std::time::UNIX_EPOCH)
                        .map_or(0, |d| d.as_secs());
                let hms = format!(
                    "{:02}:{:02}:{:02}",
                    secs / 3600 % 24,
                    secs / 60 % 60,
                    secs % 60
                );
                let (colour, tag) = match e.level {
                    Level::Info => (ui.visuals().text_color(), "info"),
                    Level::Warning => (egui::Color32::from_rgb(230, 180, 60), "warn"),
                    Level::Error => (egui::Color32::from_rgb(240, 90, 90), "error"),
                };
                ui.colored_label(colour, format!("{hms} {tag:5} {}", e.text));
            }
        });
}
