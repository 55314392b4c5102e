//! The chrome around the views: toasts, the log, the dialogs and windows
//! over them, and where screenshots and exports go.

use crate::gui::log::{Level, Log};
use crate::gui::panels::{
    export_dialog::ExportDialog, raw_dialog::RawDialog, url_dialog::UrlDialog,
};
use crate::gui::toast_burst::{self, Burst};
use crate::session::compose::ExportSettings;
use std::path::PathBuf;
use std::time::Duration;

/// The chrome: grouped because it is what reports to the person at the
/// window (toasts and log, which every part writes to) and what opens over
/// the views; none of it changes what the views show, and none is saved.
pub struct Chrome {
    pub(in crate::gui) toasts: egui_notify::Toasts,
    /// Recent failures, to fold a burst of them into one toast.
    pub(in crate::gui) burst: Burst,
    /// Window width in points when last drawn, to wrap toasts inside it.
    pub(in crate::gui) window_width: f32,
    pub(in crate::gui) log: Log,
    pub(in crate::gui) raw_dialog: Option<RawDialog>,
    pub(in crate::gui) url_dialog: Option<UrlDialog>,
    pub(in crate::gui) export_dialog: Option<ExportDialog>,
    /// The settings of the last export, repeated by F12.
    pub(in crate::gui) last_export: Option<ExportSettings>,
    pub(in crate::gui) show_help: bool,
    pub(in crate::gui) show_log: bool,
    /// Open the comparison section on the next frame (a B just arrived).
    pub(in crate::gui) reveal_compare: bool,
    pub(in crate::gui) screenshot_dir: PathBuf,
    /// The last screenshot or exported image written.
    pub(in crate::gui) last_screenshot: Option<PathBuf>,
    /// The window title as last sent.
    pub(in crate::gui) title: String,
    /// The window clears to the panel fill, so panels need none of their
    /// own (see `app_chrome::panel_frame`). Off under the test harness.
    pub(in crate::gui) backdrop: bool,
}

impl Chrome {
    /// Nothing open yet; screenshots go to `screenshot_dir`.
    pub(in crate::gui) fn new(screenshot_dir: PathBuf) -> Self {
        Self {
            toasts: egui_notify::Toasts::default(),
            burst: Default::default(),
            window_width: 1280.0,
            log: Log::default(),
            raw_dialog: None,
            url_dialog: None,
            export_dialog: None,
            last_export: None,
            show_help: false,
            show_log: false,
            reveal_compare: false,
            screenshot_dir,
            last_screenshot: None,
            title: String::new(),
            backdrop: false,
        }
    }

    /// Show a toast. The icons are plain text: the bundled fonts have no emoji.
    /// Long text is wrapped inside the window and cut to a few lines (the
    /// log keeps it whole); a burst of errors becomes one counting toast.
    pub(in crate::gui) fn notify(&mut self, level: Level, text: impl Into<String>) {
        use toast_burst::{wrap, Show};
        let text = text.into();
        // About 7 points a character at the toast font; toasts take at most
        // 60 % of the window.
        let chars = ((self.window_width * 0.6) / 7.0) as usize;
        let text = if level == Level::Error {
            match self.burst.failure(std::time::Instant::now(), &text, chars) {
                Show::One(t) => t,
                Show::Summary(t) => {
                    self.toasts.dismiss_all_toasts();
                    t
                }
            }
        } else {
            wrap(&text, chars, 4)
        };
        let (icon, colour, secs) = match level {
            Level::Info => ("i", egui::Color32::from_rgb(120, 180, 255), 4),
            Level::Warning => ("!", egui::Color32::from_rgb(230, 180, 60), 6),
            Level::Error => ("!", egui::Color32::from_rgb(240, 90, 90), 10),
        };
        self.toasts
            .custom(text, icon.to_string(), colour)
            .closable(false)
            .duration(Some(Duration::from_secs(secs)));
    }

    /// Report `msg` once: as a toast and in the log.
    pub(in crate::gui) fn report(&mut self, level: Level, msg: String) {
        self.notify(level, msg.clone());
        self.log.push(level, msg);
    }

    pub(in crate::gui) fn info(&mut self, msg: String) {
        self.report(Level::Info, msg);
    }

    pub(in crate::gui) fn error(&mut self, msg: String) {
        self.report(Level::Error, msg);
    }

    pub(in crate::gui) fn warn(&mut self, msg: String) {
        self.report(Level::Warning, msg);
    }
}
