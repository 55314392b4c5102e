//! The eframe app: owns the document, the view state and the workers, lays
//! out the panels and views each frame, collects their [`Command`]s and
//! applies them after layout (see `apply.rs`).

use super::autosave::{self, Autosave, Tick};
use super::bridge::Bridge;
use super::command::Command;
use super::compare::{CompareMode, CompareWorker, Comparison};
use super::document::Document;
use super::loader::BackgroundLoader;
use super::log::{Level, Log};
use super::panels::{self, export_dialog::ExportDialog, raw_dialog::RawDialog, PanelCtx};
use super::probe::Probe;
use super::restart::{self, Restarter};
use super::tf_editor::TfEditor;
use super::tf_worker::{self, TfTables, TfWorker};
use super::views::{self, slice_view::SliceView, volume_view::VolumeView};
use crate::session::compose::ExportSettings;
use crate::session::default_volume::default_volume;
use crate::session::state::{Axis, ViewId, ViewState};
use crate::session::{Session, STORAGE_KEY};
use egui::ColorImage;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::Arc;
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

/// The application.
pub struct VolscopeApp {
    pub(super) doc: Document,
    pub(super) view: ViewState,
    pub(super) loader: BackgroundLoader,
    /// The A/B comparison, if one is loaded.
    pub(super) compare: Option<Comparison>,
    pub(super) compare_worker: CompareWorker,
    /// Open the comparison section on the next frame (a B just arrived).
    pub(super) reveal_compare: bool,
    pub(super) toasts: egui_notify::Toasts,
    /// Recent failures, to fold a burst of them into one toast.
    pub(super) burst: super::toast_burst::Burst,
    /// Window width in points when last drawn, to wrap toasts inside it.
    pub(super) window_width: f32,
    pub(super) log: Log,
    /// Slice views indexed by [`Axis::index`].
    pub(super) slices: [SliceView; 3],
    pub(super) volume_view: VolumeView,
    pub(super) bridge: Bridge,
    pub(super) tf_worker: TfWorker,
    pub(super) tables: TfTables,
    pub(super) tf_editor: TfEditor,
    pub(super) recent: Vec<PathBuf>,
    pub(super) files: Vec<PathBuf>,
    pub(super) raw_dialog: Option<RawDialog>,
    pub(super) url_dialog: Option<panels::url_dialog::UrlDialog>,
    pub(super) export_dialog: Option<ExportDialog>,
    /// The settings of the last export, repeated by F12.
    pub(super) last_export: Option<ExportSettings>,
    /// Pixel sizes of the 3D view's content and of the whole view area in
    /// the last frame: what "window size" means for an export.
    pub(super) window_px: ([u32; 2], [u32; 2]),
    pub(super) show_help: bool,
    pub(super) show_log: bool,
    pub(super) screenshot_dir: PathBuf,
    pub(super) shot_tx: Sender<(PathBuf, Arc<ColorImage>)>,
    shot_rx: Receiver<(PathBuf, Arc<ColorImage>)>,
    pub(super) last_screenshot: Option<PathBuf>,
    pub(super) probe: Option<Probe>,
    pub(super) view_rects: Vec<(ViewId, egui::Rect)>,
    pub(super) pending_view: Option<ViewState>,
    /// The command line's view overrides, until the first volume arrives.
    pub(super) start: Option<crate::session::start_view::StartView>,
    /// Fit the 3D camera to the box once the 3D view has a size (a new
    /// file, before the layout knows the view's aspect).
    pub(super) fit_camera: bool,
    pub(super) ctx: egui::Context,
    persist: bool,
    autosave: Option<Autosave>,
    autosave_failed: bool,
    last_watch: Instant,
    frame_ms: f32,
    /// `VOLSCOPE_FRAME_LOG` set: print every frame's interval, CPU time and
    /// 3D render time to stderr; `=continuous` also repaints every frame, to
    /// measure what painting the window costs by itself.
    frame_log: Option<Instant>,
    title: String,
    frames: u64,
    /// What happens when the window's own GPU device is lost.
    pub(super) restarter: Restarter,
    /// Set once the window's device was lost and a restart was tried.
    pub(super) restart_tried: bool,
    /// Frames after which the test hook destroys the window's device.
    destroy_after: Option<u64>,
}

impl VolscopeApp {
    /// Build the app from eframe's creation context.
    pub fn new(cc: &eframe::CreationContext<'_>, config: AppConfig) -> Self {
        let ctx = cc.egui_ctx.clone();
        let wake = ctx.clone();
        let mut tf_worker = TfWorker::new(move || wake.request_repaint());
        let view = ViewState::default();
        let (shot_tx, shot_rx) = channel();
        let doc = Document::new(default_volume(), None, None);
        let (g, _) = tf_worker.request(&view.tf);
        let tables = tf_worker::compute(g, &view.tf);
        let mut app = Self {
            loader: BackgroundLoader::new(ctx.clone()),
            compare: None,
            compare_worker: CompareWorker::new(ctx.clone()),
            reveal_compare: false,
            toasts: egui_notify::Toasts::default(),
            burst: Default::default(),
            window_width: 1280.0,
            log: Log::default(),
            slices: [Axis::X, Axis::Y, Axis::Z].map(SliceView::new),
            volume_view: VolumeView::default(),
            bridge: Bridge::new(cc.wgpu_render_state.as_ref()),
            tf_worker,
            tables,
            tf_editor: TfEditor::default(),
            recent: Vec::new(),
            files: Vec::new(),
            raw_dialog: None,
            url_dialog: None,
            export_dialog: None,
            last_export: None,
            window_px: ([512, 512], [1024, 768]),
            show_help: false,
            show_log: false,
            screenshot_dir: config
                .screenshot_dir
                .clone()
                .unwrap_or_else(|| PathBuf::from(".")),
            shot_tx,
            shot_rx,
            last_screenshot: None,
            probe: None,
            view_rects: Vec::new(),
            pending_view: None,
            start: Some(config.start.clone()),
            fit_camera: true,
            ctx,
            persist: config.persist,
            autosave: None,
            autosave_failed: false,
            last_watch: Instant::now(),
            frame_ms: 0.0,
            frame_log: std::env::var_os("VOLSCOPE_FRAME_LOG").map(|_| Instant::now()),
            title: String::new(),
            frames: 0,
            restarter: Restarter::default(),
            restart_tried: false,
            destroy_after: restart::destroy_after(),
            doc,
            view,
        };
        let range = app.doc.range(0);
        let colour = crate::volume::kind::is_colour(&app.doc.volume);
        app.view.fit_to(app.doc.volume.dims(), range, false, colour);
        app.request_tables();
        app.log.push(
            Level::Info,
            format!(
                "volscope {} on {}",
                env!("CARGO_PKG_VERSION"),
                app.bridge.adapter_name()
            ),
        );
        let restored_file = app.restore_last_session(cc.storage, &config);
        app.autosave = config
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
            self.pending_view = Some(self.view.clone());
        }
        restored_file
    }

    /// The session autosaved at `path` when it is newer than eframe's
    /// storage, logging what was found.
    fn autosaved_session(&mut self, path: &Path) -> Option<Session> {
        match autosave::newer_session(path) {
            Ok(s) => s.inspect(|_| {
                self.log.push(
                    Level::Info,
                    format!(
                        "restored the autosaved session {} (the last run did not exit cleanly)",
                        path.display()
                    ),
                )
            }),
            Err(e) => {
                self.log.push(
                    Level::Warning,
                    format!("the autosaved session could not be read: {e:#}"),
                );
                None
            }
        }
    }

    /// Show a toast. The icons are plain text: the bundled fonts have no emoji.
    /// Long text is wrapped inside the window and cut to a few lines (the
    /// log keeps it whole); a burst of errors becomes one counting toast.
    pub(super) fn notify(&mut self, level: Level, text: impl Into<String>) {
        use super::toast_burst::{wrap, Show};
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

    /// Ask the worker for tables of the current transfer function.
    pub(super) fn request_tables(&mut self) {
        let (_, now) = self.tf_worker.request(&self.view.tf);
        if let Some(t) = now {
            self.tables = t;
        }
    }

    fn update_title(&mut self) {
        let t = match &self.doc.path {
            Some(_) => format!("{} — volscope", self.doc.name),
            None => "volscope — default volume".to_string(),
        };
        if t != self.title {
            self.ctx
                .send_viewport_cmd(egui::ViewportCommand::Title(t.clone()));
            self.title = t;
        }
    }

    /// The window title (as last sent).
    pub fn title(&self) -> &str {
        &self.title
    }

    /// The session as it stands.
    pub fn session(&self) -> Session {
        Session {
            version: 1,
            file: self.doc.path.clone(),
            raw: self.doc.raw.map(Into::into),
            view: self.view.clone(),
            recent: self.recent.clone(),
            files: self.files.clone(),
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
        self.log_frame(ms);
        self.frame_ms = if self.frame_ms == 0.0 {
            ms
        } else {
            self.frame_ms * 0.9 + ms * 0.1
        };
    }

    /// With `VOLSCOPE_FRAME_LOG` set, print this frame's line to stderr
    /// (`ms`: the time spent laying it out and applying its commands).
    fn log_frame(&mut self, ms: f32) {
        let Some(last) = &mut self.frame_log else {
            return;
        };
        let f = self.volume_view.last_frame;
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64());
        // One line per frame, parsed by scripts/measure-fps.
        eprintln!(
            "frame t={now:.6} dt={:.2} ui={ms:.2} 3d={:.2} slices={} size={}x{} reduced={}",
            last.elapsed().as_secs_f32() * 1000.0,
            f.map_or(0.0, |f| if f.rendered { f.render_ms } else { 0.0 }),
            f.map_or(0, |f| f.slices),
            f.map_or(0, |f| f.size[0]),
            f.map_or(0, |f| f.size[1]),
            u8::from(self.volume_view.reduced),
        );
        *last = Instant::now();
        if std::env::var_os("VOLSCOPE_FRAME_LOG").is_some_and(|v| v == "continuous") {
            self.ctx.request_repaint();
        }
    }
}

impl eframe::App for VolscopeApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.frame_ui(ui);
        self.frames += 1;
        if self.destroy_after == Some(self.frames) {
            self.bridge.destroy_window_device();
        }
        if let Some(why) = self.bridge.window_device_lost() {
            self.restart_after_device_loss(&why);
        }
        self.autosave_tick(ui.ctx());
        for (error, text) in self.bridge.take_messages() {
            let level = if error { Level::Error } else { Level::Warning };
            self.notify(level, text.clone());
            self.log.push(level, text);
        }
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        if self.persist {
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
