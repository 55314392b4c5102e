//! The menu bar: File, View, Transfer function, Help.

use super::PanelCtx;
use crate::gui::command::Command;
use crate::session::state::{Axis, Layout, ViewId};
use crate::session::tf_model;

/// Draw the menu bar.
pub fn show(ui: &mut egui::Ui, p: &PanelCtx<'_>, out: &mut Vec<Command>) {
    egui::MenuBar::new().ui(ui, |ui| {
        ui.menu_button("File", |ui| file_menu(ui, p, out));
        ui.menu_button("View", |ui| view_menu(ui, p, out));
        ui.menu_button("Transfer function", |ui| tf_menu(ui, p, out));
        ui.menu_button("Help", |ui| {
            if item(ui, "Keyboard shortcuts  (H, F1)", "Show the shortcut sheet") {
                out.push(Command::ToggleHelp);
            }
        });
    });
}

/// A menu button with its tooltip; true when it was clicked.
fn item(ui: &mut egui::Ui, label: impl Into<egui::WidgetText>, tip: &str) -> bool {
    ui.button(label).on_hover_text(tip).clicked()
}

/// The File menu: opening, comparing and reloading volumes, then images,
/// then sessions, then Quit.
fn file_menu(ui: &mut egui::Ui, p: &PanelCtx<'_>, out: &mut Vec<Command>) {
    let open_url = "Open a Zarr or OME-Zarr store over HTTP, coarse to fine";
    items(
        ui,
        out,
        [
            (
                "Open…  (Ctrl+O)",
                "Open a volume file or folder",
                Command::OpenDialog,
            ),
            ("Open URL…", open_url, Command::OpenUrlDialog),
        ],
    );
    ui.menu_button("Open recent", |ui| recent_menu(ui, p, out));
    let compare = "Load a second volume (B) of the same grid; B swaps A and B, D shows |A-B|";
    if item(ui, "Compare with…", compare) {
        out.push(Command::CompareDialog);
    }
    if p.compare.is_some() && item(ui, "Close comparison", "Forget B and show A alone") {
        out.push(Command::CloseCompare);
    }
    items(
        ui,
        out,
        [
            (
                "Reload  (F5)",
                "Read the file on screen again",
                Command::Reload,
            ),
            (
                "Default volume",
                "Show the built-in volume",
                Command::LoadDefault,
            ),
        ],
    );
    ui.separator();
    image_items(ui, out);
    ui.separator();
    let save = "Save file, view and transfer function as .volscope.ron";
    items(
        ui,
        out,
        [
            ("Save session…", save, Command::SaveSession(None)),
            (
                "Open session…",
                "Restore a .volscope.ron session",
                Command::OpenSession(None),
            ),
        ],
    );
    ui.separator();
    if item(ui, "Quit", "Close volscope") {
        out.push(Command::Quit);
    }
}

/// Menu buttons in order, each with its tooltip and the command a click
/// pushes.
fn items<const N: usize>(
    ui: &mut egui::Ui,
    out: &mut Vec<Command>,
    list: [(&str, &str, Command); N],
) {
    for (label, tip, c) in list {
        if item(ui, label, tip) {
            out.push(c);
        }
    }
}

/// The recent files, newest first, and a button that forgets them.
fn recent_menu(ui: &mut egui::Ui, p: &PanelCtx<'_>, out: &mut Vec<Command>) {
    if p.recent.is_empty() {
        ui.weak("No recent files");
    }
    for r in p.recent {
        let name = r.display().to_string();
        if item(ui, &name, "Open this file again") {
            out.push(Command::Open(r.clone()));
        }
    }
    ui.separator();
    if item(ui, "Clear recent files", "Forget the list") {
        out.push(Command::ClearRecent);
    }
}

/// The File menu's images: offscreen exports and window screenshots.
fn image_items(ui: &mut egui::Ui, out: &mut Vec<Command>) {
    let export = "Render the 3D view or all views offscreen as PNG or EXR, at the window's \
                  size or a chosen one, with the settings embedded";
    let again = "Export with the last settings under a fresh name";
    let window = "Save the whole window, panels included, as it is on screen";
    let window_as = "Choose where to save the window screenshot";
    items(
        ui,
        out,
        [
            (
                "Export image…  (Ctrl+Shift+S)",
                export,
                Command::ExportDialog,
            ),
            ("Export again  (F12, Ctrl+S)", again, Command::ExportAgain),
            ("Window screenshot (PNG)", window, Command::Screenshot(None)),
            (
                "Window screenshot as…",
                window_as,
                Command::ScreenshotDialog,
            ),
        ],
    );
}

/// The View menu: maximise one view or show all, the layouts, the log.
fn view_menu(ui: &mut egui::Ui, p: &PanelCtx<'_>, out: &mut Vec<Command>) {
    for v in [
        ViewId::Volume,
        ViewId::Slice(Axis::Z),
        ViewId::Slice(Axis::Y),
        ViewId::Slice(Axis::X),
    ] {
        if item(
            ui,
            format!("Maximise {}", v.title()),
            "Show this view alone",
        ) {
            out.push(Command::Maximise(Some(v)));
        }
    }
    if item(ui, "All views  (Esc)", "Show all four views in the layout") {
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
    if item(ui, "Log  (Ctrl+L)", "Show or hide the log panel") {
        out.push(Command::ToggleLog);
    }
}

/// The Transfer function menu: the presets over the current range, then
/// loading and saving one as JSON.
fn tf_menu(ui: &mut egui::Ui, p: &PanelCtx<'_>, out: &mut Vec<Command>) {
    for name in tf_model::PRESETS {
        if item(
            ui,
            format!("Preset: {name}"),
            "Replace the transfer function with this preset",
        ) {
            if let Some(tf) = tf_model::preset_over(name, p.view.tf.range) {
                out.push(Command::SetTf(tf));
            }
        }
    }
    ui.separator();
    items(
        ui,
        out,
        [
            (
                "Load…",
                "Load a transfer function (JSON)",
                Command::LoadTf(None),
            ),
            (
                "Save…",
                "Save the transfer function (JSON)",
                Command::SaveTf(None),
            ),
        ],
    );
}
