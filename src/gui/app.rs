//! The eframe app: owns the view state and the runtime parts around it
//! (documents, views, workers, chrome, lifecycle: see `parts/`), lays out
//! the panels and views each frame, collects their [`Command`]s and applies
//! them after layout (see `apply.rs`).

use super::autosave::{self, Autosave, Tick};
use super::bridge::Bridge;
use super::command::Command;
use super::compare::{CompareMode, Comparison};
use super::document::Document;
use super::log::{Level, Log};
use super::panels::{self, export_dialog::ExportDialog, raw_dialog::RawDialog, PanelCtx};
use super::parts::{Chrome, Documents, Lifecycle, ViewParts, Workers};
use super::probe::Probe;
use super::restart::Restarter;
use super::tf_editor::TfEditor;
use super::tf_worker;
use super::views;
use crate::session::compose::ExportSettings;
use crate::session::state::{Axis, ViewId, ViewState};
use crate::session::{Session, STORAGE_KEY};
use egui::ColorImage;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

#[path = "app_central.rs"]
mod central;
#[path = "app_chrome.rs"]
mod chrome;
#[path = "app_inspect.rs"]
mod inspect;
#[path = "app_workers.rs"]
mod workers;

/// How the app starts.
#[derive(Debug, Clone, Default)]
pub struct AppConfig {
    /// File to open (None: the default volume, or the last session's file).
    pub file: Option<PathBuf>,
    /// How the command line asks that file to be shown.
    pub start: crate::session::start_view::StartView,
    /// Restore and save the last session through eframe's storage.
    pub persist: bool,
    /// Where F12 screenshots go (None: the current folder).
    pub screenshot_dir: Option<PathBuf>,
    /// The crash-safe autosave file (None: no autosave). Restored on start
    /// when newer than eframe's storage beside it; see [`super::autosave`].
    pub autosave: Option<PathBuf>,
}

/// The application: the saved view state, kept apart from the runtime
/// parts around it (see `parts/`), so what a session saves is one field.
pub struct VolscopeApp {
    /// What is shown and how: the model a session saves.
    pub(super) view: ViewState,
    pub(super) documents: Documents,
    pub(super) views: ViewParts,
    pub(super) workers: Workers,
    pub(super) chrome: Chrome,
    pub(super) lifecycle: Lifecycle,
}

impl VolscopeApp {
    /// Build the app from eframe's creation context.
    pub fn new(cc: &eframe::CreationContext<'_>, config: AppConfig) -> Self {
        let ctx = cc.egui_ctx.clone();
        // Dark whatever the desktop's theme: the views' backgrounds, the
        // overlays and the 3D view (whose background is the panel fill)
        // are made for it, and the window then looks as its pictures do.
        ctx.set_theme(egui::ThemePreference::Dark);
        let mut workers = Workers::new(&ctx);
        let view = ViewState::default();
        let (g, _) = workers.tf_worker.request(&view.tf);
        let tables = tf_worker::compute(g, &view.tf);
        let screenshot_dir = config
            .screenshot_dir
            .clone()
            .unwrap_or_else(|| PathBuf::from("."));
        let mut app = Self {
            documents: Documents::new(config.start.clone()),
            views: ViewParts::new(Bridge::new(cc.wgpu_render_state.as_ref()), tables),
            workers,
            chrome: Chrome::new(screenshot_dir),
            lifecycle: Lifecycle::new(ctx, config.persist),
            view,
        };
        let range = app.documents.doc.range(0);
        let colour = crate::volume::kind::is_colour(&app.documents.doc.volume);
        app.view
            .fit_to(app.documents.doc.volume.dims(), range, false, colour);
        let doc = &app.documents.doc;
        let file_use = crate::scene::defaults::default_use(&doc.volume, &doc.name, None);
        app.view.scene.start_on(file_use);
        app.request_tables();
        app.chrome.log.push(
            Level::Info,
            format!(
                "volscope {} on {}",
                env!("CARGO_PKG_VERSION"),
                app.views.bridge.adapter_name()
            ),
        );
        let restored_file = app.restore_last_session(cc.storage, &config);
        app.workers.autosave = config
            .autosave
            .clone()
            .map(|p| Autosave::new(p, Some(app.session())));
        if let Some(f) = config.file.or(restored_file) {
            app.apply(Command::Open(f));
        }
        app.note_restart();
        app
    }

    /// Restore the last session: the autosave when it is newer than
    /// eframe's storage (the last run did not exit cleanly), else the stored
    /// one. Returns its file, still to be opened, when it exists; the view
    /// restored waits for it unless the command line names another file.
    fn restore_last_session(
        &mut self,
        storage: Option<&dyn eframe::Storage>,
        config: &AppConfig,
    ) -> Option<PathBuf> {
        let stored = storage
            .filter(|_| config.persist)
            .and_then(|st| eframe::get_value::<Session>(st, STORAGE_KEY));
        let autosaved = config
            .autosave
            .as_deref()
            .and_then(|p| self.autosaved_session(p));
        let s = autosaved.or(stored)?;
        let restored_file = s.file.clone().filter(|p| p.exists());
        self.restore_session(s, false);
        if restored_file.is_some() && config.file.is_none() {
            self.documents.pending_view = Some(self.view.clone());
        }
        restored_file
    }

    /// The session autosaved at `path` when it is newer than eframe's
    /// storage, logging what was found.
    fn autosaved_session(&mut self, path: &Path) -> Option<Session> {
        match autosave::newer_session(path) {
            Ok(s) => s.inspect(|_| {
                self.chrome.log.push(
                    Level::Info,
                    format!(
                        "restored the autosaved session {} (the last run did not exit cleanly)",
                        path.display()
                    ),
                )
            }),
            Err(e) => {
                self.chrome.log.push(
                    Level::Warning,
                    format!("the autosaved session could not be read: {e:#}"),
                );
                None
            }
        }
    }

    /// Ask the worker for tables of the current transfer function.
    pub(super) fn request_tables(&mut self) {
        let (_, now) = self.workers.tf_worker.request(&self.view.tf);
        if let Some(t) = now {
            self.views.tables = t;
        }
    }

    fn update_title(&mut self) {
        let t = match &self.documents.doc.path {
            Some(_) => format!("{} — volscope", self.documents.doc.name),
            None => "volscope — default volume".to_string(),
        };
        if t != self.chrome.title {
            self.lifecycle
                .ctx
                .send_viewport_cmd(egui::ViewportCommand::Title(t.clone()));
            self.chrome.title = t;
        }
    }

    /// The window title (as last sent).
    pub fn title(&self) -> &str {
        &self.chrome.title
    }

    /// The session as it stands.
    pub fn session(&self) -> Session {
        Session {
            version: 1,
            file: self.documents.doc.path.clone(),
            raw: self.documents.doc.raw.map(Into::into),
            view: self.view.clone(),
            recent: self.documents.recent.clone(),
            files: self.documents.files.clone(),
        }
    }

    /// Lay out one frame and apply its commands.
    fn frame_ui(&mut self, ui: &mut egui::Ui) {
        let t0 = Instant::now();
        let mut out = Vec::new();
        self.poll_workers(&mut out);
        super::input::global(self, ui.ctx(), &mut out);
        self.panels(ui, &mut out);
        self.central_views(ui, &mut out);
        self.windows(ui.ctx(), &mut out);
        for c in out {
            self.apply(c);
        }
        self.update_title();
        let ms = t0.elapsed().as_secs_f32() * 1000.0;
        self.lifecycle.frame_done(ms, &self.views.volume_view);
    }
}

impl VolscopeApp {
    /// The window clears to the panel fill ([`eframe::App::clear_color`]),
    /// so its panels are drawn without a fill of their own. eframe's window
    /// does; the test harness clears to transparent and does not.
    pub fn clear_to_panel_fill(mut self) -> Self {
        self.chrome.backdrop = true;
        self.views.volume_view.backdrop = true;
        self
    }
}

impl eframe::App for VolscopeApp {
    /// The panel fill, so that panels need not fill themselves (see
    /// [`VolscopeApp::clear_to_panel_fill`]).
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.frame_ui(ui);
        self.lifecycle.frames += 1;
        if self.lifecycle.destroy_after == Some(self.lifecycle.frames) {
            self.views.bridge.destroy_window_device();
        }
        if let Some(why) = self.views.bridge.window_device_lost() {
            self.restart_after_device_loss(&why);
        }
        self.autosave_tick(ui.ctx());
        for (error, text) in self.views.bridge.take_messages() {
            let level = if error { Level::Error } else { Level::Warning };
            self.chrome.report(level, text);
        }
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        if self.lifecycle.persist {
            eframe::set_value(storage, STORAGE_KEY, &self.session());
        }
    }
}

/// Fit `camera` to `doc`'s box at the 3D view's aspect; false (nothing
/// done) while that view has not been laid out yet.
pub(super) fn fit_camera_to_view(
    camera: &mut crate::session::camera::OrbitCamera,
    doc: &Document,
    view_rects: &[(ViewId, egui::Rect)],
) -> bool {
    let Some(aspect) = volume_aspect(view_rects) else {
        return false;
    };
    camera.reset_fitted(doc.box_half(), aspect);
    true
}

/// Width over height of the 3D view's image (its rect below the header),
/// once it has been laid out.
pub(super) fn volume_aspect(view_rects: &[(ViewId, egui::Rect)]) -> Option<f32> {
    let (_, r) = view_rects.iter().find(|(v, _)| *v == ViewId::Volume)?;
    let c = r.with_min_y(r.min.y + views::HEADER);
    Some(c.width() / c.height().max(1.0))
}
