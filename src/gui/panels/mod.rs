//! Panels around the views: the menu bar, the side panel sections (volume,
//! probe, display, 3D rendering, transfer function), the status bar, the
//! log, the shortcut sheet and the raw-layout dialog. Each reads state and
//! returns [`Command`]s; none changes state itself.

pub mod checks_panel;
pub mod compare_panel;
pub mod display_panel;
pub mod export_dialog;
pub mod help;
pub mod log_panel;
pub mod menu;
pub mod mode_panel;
pub mod probe_panel;
pub mod raw_dialog;
pub mod render_panel;
pub mod scene_panel;
pub mod status_bar;
pub mod tf_panel;
pub mod url_dialog;
pub mod volume_panel;

use super::command::Command;
use super::compare::Comparison;
use super::document::Document;
use super::probe::Probe;
use crate::session::state::ViewState;
use std::path::PathBuf;

/// What panels may read.
pub struct PanelCtx<'a> {
    /// The volume on screen.
    pub doc: &'a Document,
    /// How it is viewed.
    pub view: &'a ViewState,
    /// The probe under the pointer.
    pub probe: Option<&'a Probe>,
    /// Recent files, newest first.
    pub recent: &'a [PathBuf],
    /// The file list.
    pub files: &'a [PathBuf],
    /// The A/B comparison, if one is loaded (`doc` is A).
    pub compare: Option<&'a Comparison>,
}

/// Edit a copy of the view state with `f`; push [`Command::SetView`] when it changed.
pub fn edit_view(view: &ViewState, out: &mut Vec<Command>, f: impl FnOnce(&mut ViewState)) {
    let mut v = view.clone();
    f(&mut v);
    if v != *view {
        out.push(Command::SetView(Box::new(v)));
    }
}

/// A row of radio buttons after `label`, one per (value, text, tooltip);
/// a click sets `current` to its value.
pub fn radio_row<T: PartialEq>(
    ui: &mut egui::Ui,
    label: &str,
    current: &mut T,
    options: impl IntoIterator<Item = (T, &'static str, &'static str)>,
) {
    ui.horizontal(|ui| {
        ui.label(label);
        for (value, text, tip) in options {
            ui.radio_value(current, value, text).on_hover_text(tip);
        }
    });
}
