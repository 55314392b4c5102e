//! Applying commands to the app, after layout. The one place where state
//! changes.

use super::app::VolscopeApp;
use super::command::Command;
use super::compare::{self, CompareDone, CompareMode, Comparison};
use super::document::Document;
use super::loader::LoadRequest;
use super::log::Level;
use super::panels::export_dialog::ExportDialog;
use crate::session::compose::{self, ExportFormat, ExportSettings, ExportSize, ExportViews};
use crate::session::default_volume::default_volume;
use crate::session::tf_model::TransferFunction;
use crate::session::{self, Session};
use documents::name_layout_fits;
use std::path::{Path, PathBuf};

mod documents;

/// `p`, or else the file a dialog filtered to `filter` (its name and
/// extension) chooses: one to read, or with `save_as` one to write,
/// suggested under that name.
fn chosen(p: Option<PathBuf>, filter: (&str, &str), save_as: Option<&str>) -> Option<PathBuf> {
    p.or_else(|| {
        let dialog = rfd::FileDialog::new().add_filter(filter.0, &[filter.1]);
        match save_as {
            Some(name) => dialog.set_file_name(name).save_file(),
            None => dialog.pick_file(),
        }
    })
}

impl VolscopeApp {
    /// Apply one command.
    pub fn apply(&mut self, c: Command) {
        match c {
            Command::Open(_)
            | Command::OpenMany(_)
            | Command::OpenRaw(_, _)
            | Command::OpenDialog
            | Command::Reload
            | Command::LoadComponent(_)
            | Command::LoadDefault
            | Command::NextFile(_)
            | Command::CloseRawDialog
            | Command::OpenUrlDialog
            | Command::CloseUrlDialog => self.apply_file(c),
            Command::SetCrosshair(_)
            | Command::StepSlice(_, _)
            | Command::SetZoom(_, _)
            | Command::Maximise(_)
            | Command::SetLayout(_)
            | Command::NextLayout
            | Command::SetView(_)
            | Command::Camera(_)
            | Command::SetTf(_)
            | Command::SetSemantics(_) => self.apply_view(c),
            Command::LoadTf(_)
            | Command::SaveTf(_)
            | Command::SaveSession(_)
            | Command::OpenSession(_) => self.apply_saved(c),
            Command::Screenshot(_)
            | Command::ScreenshotDialog
            | Command::ExportDialog
            | Command::CloseExportDialog
            | Command::Export(_)
            | Command::ExportAgain => self.apply_image(c),
            Command::Compare(_)
            | Command::CompareDialog
            | Command::SetCompareMode(_)
            | Command::ToggleAB
            | Command::ToggleDifference
            | Command::CloseCompare => self.apply_compare(c),
            Command::ToggleHelp => self.chrome.show_help = !self.chrome.show_help,
            Command::ToggleLog => self.chrome.show_log = !self.chrome.show_log,
            Command::ClearRecent => self.documents.recent.clear(),
            Command::Quit => self
                .lifecycle
                .ctx
                .send_viewport_cmd(egui::ViewportCommand::Close),
        }
    }

    /// Opening files: a path, a list, a raw layout, a dialog; reloading, the
    /// default volume, stepping through the list, and the open dialogs.
    fn apply_file(&mut self, c: Command) {
        match c {
            Command::Open(p) => self.open(p),
            Command::OpenMany(ps) => {
                let Some(first) = ps.first().cloned() else {
                    return;
                };
                self.documents.files = ps;
                self.open(first);
            }
            Command::OpenRaw(p, layout) => {
                self.chrome.raw_dialog = None;
                self.workers.loader.request(LoadRequest {
                    path: p,
                    raw: Some(layout),
                    reload: false,
                    component: 0,
                });
            }
            Command::OpenDialog => {
                if let Some(p) = rfd::FileDialog::new()
                    .set_title("Open a volume")
                    .pick_file()
                {
                    self.open(p);
                }
            }
            Command::Reload | Command::LoadComponent(_) => match &self.documents.doc.path {
                Some(p) => self.workers.loader.request(LoadRequest {
                    path: p.clone(),
                    raw: self.documents.doc.raw,
                    reload: true,
                    component: match c {
                        Command::LoadComponent(k) => k,
                        _ => self.documents.doc.component(),
                    },
                }),
                None => self
                    .chrome
                    .notify(Level::Info, "The default volume has no file to reload"),
            },
            Command::LoadDefault => {
                let d = Document::new(default_volume(), None, None);
                self.show_document(d, false);
            }
            Command::NextFile(step) => {
                if self.documents.files.len() > 1 {
                    let n = self.documents.files.len() as i64;
                    let cur = self
                        .documents
                        .doc
                        .path
                        .as_ref()
                        .and_then(|p| self.documents.files.iter().position(|f| f == p))
                        .unwrap_or(0) as i64;
                    let next = (cur + step as i64).rem_euclid(n) as usize;
                    let p = self.documents.files[next].clone();
                    self.open(p);
                }
            }
            Command::CloseRawDialog => self.chrome.raw_dialog = None,
            Command::OpenUrlDialog => self.chrome.url_dialog = Some(Default::default()),
            Command::CloseUrlDialog => self.chrome.url_dialog = None,
            other => unreachable!("not a file command: {other:?}"),
        }
    }

    /// Changes to how the volume is viewed: crosshair, slice, zoom, layout,
    /// the whole view state, camera, transfer function and semantics.
    fn apply_view(&mut self, c: Command) {
        match c {
            Command::SetCrosshair(c) => {
                let n = self.documents.doc.volume.dims().to_array();
                self.view.crosshair = [0, 1, 2].map(|a| c[a].min(n[a] - 1));
            }
            Command::StepSlice(axis, d) => {
                let a = axis.index();
                let n = self.documents.doc.volume.dims().to_array()[a] as i64;
                let v = (self.view.crosshair[a] as i64 + d as i64).clamp(0, n - 1);
                self.view.crosshair[a] = v as u32;
            }
            Command::SetZoom(axis, z) => self.view.zoom[axis.index()] = z,
            Command::Maximise(v) => self.view.maximised = v,
            Command::SetLayout(l) => {
                self.view.layout = l;
                self.view.maximised = None;
            }
            Command::NextLayout => {
                self.view.layout = self.view.layout.next();
                self.view.maximised = None;
            }
            Command::SetView(v) => {
                let tf_changed = v.tf != self.view.tf;
                self.view = *v;
                if tf_changed {
                    self.request_tables();
                }
            }
            Command::Camera(c) => self.view.camera = c,
            Command::SetTf(tf) => {
                self.view.tf = tf;
                self.request_tables();
            }
            Command::SetSemantics(s) => {
                match std::sync::Arc::get_mut(&mut self.documents.doc.volume) {
                    Some(v) => {
                        v.semantics = s;
                        for sv in &mut self.views.slices {
                            sv.invalidate();
                        }
                    }
                    None => self.chrome.log.push(
                        Level::Warning,
                        "the volume is in use; semantics not changed",
                    ),
                }
            }
            other => unreachable!("not a view command: {other:?}"),
        }
    }

    /// Transfer functions and sessions read from and written to files, a
    /// dialog choosing the file where none is given.
    fn apply_saved(&mut self, c: Command) {
        match c {
            Command::LoadTf(p) => {
                if let Some(p) = chosen(p, ("transfer function", "json"), None) {
                    self.load_tf(&p);
                }
            }
            Command::SaveTf(p) => {
                let save_as = Some("transfer-function.json");
                if let Some(p) = chosen(p, ("transfer function", "json"), save_as) {
                    match session::write_atomic(&p, self.view.tf.to_json().as_bytes()) {
                        Ok(()) => self
                            .chrome
                            .info(format!("transfer function saved: {}", p.display())),
                        Err(e) => self
                            .chrome
                            .error(format!("cannot save {}: {e}", p.display())),
                    }
                }
            }
            Command::SaveSession(p) => {
                let save_as = Some("session.volscope.ron");
                if let Some(p) = chosen(p, ("volscope session", "ron"), save_as) {
                    match self.session().save(&p) {
                        Ok(()) => self.chrome.info(format!("session saved: {}", p.display())),
                        Err(e) => self.chrome.error(format!("{e:#}")),
                    }
                }
            }
            Command::OpenSession(p) => {
                if let Some(p) = chosen(p, ("volscope session", "ron"), None) {
                    match Session::load(&p) {
                        Ok(mut s) => {
                            s.file = s.file.take().map(|f| session::resolve_file(&f, &p));
                            self.restore_session(s, true)
                        }
                        Err(e) => self.chrome.error(format!("{e:#}")),
                    }
                }
            }
            other => unreachable!("not a save or load command: {other:?}"),
        }
    }

    /// Images: window screenshots and offscreen exports, and their dialogs.
    fn apply_image(&mut self, c: Command) {
        match c {
            Command::Screenshot(p) => {
                let path = p.unwrap_or_else(|| {
                    super::screenshot::next_name(
                        &self.chrome.screenshot_dir,
                        &self.documents.doc.name,
                    )
                });
                let tx = self.workers.shot_tx.clone();
                let ctx = self.lifecycle.ctx.clone();
                self.lifecycle
                    .ctx
                    .send_viewport_cmd(egui::ViewportCommand::Screenshot(
                        egui::ScreenshotCallback::new(move |img| {
                            let _ = tx.send((path, img));
                            ctx.request_repaint();
                        }),
                    ));
                self.lifecycle.ctx.request_repaint();
            }
            Command::ScreenshotDialog => {
                if let Some(p) = rfd::FileDialog::new()
                    .add_filter("PNG", &["png"])
                    .set_file_name("volscope.png")
                    .save_file()
                {
                    self.apply(Command::Screenshot(Some(p)));
                }
            }
            Command::ExportDialog => {
                let s = self.chrome.last_export.clone().unwrap_or_default();
                let window = match s.views {
                    ExportViews::Volume3d => self.views.window_px.0,
                    ExportViews::All => self.views.window_px.1,
                };
                self.chrome.export_dialog = Some(ExportDialog::new(&s, window));
            }
            Command::CloseExportDialog => self.chrome.export_dialog = None,
            Command::Export(s) => {
                self.chrome.export_dialog = None;
                self.export_image(s);
            }
            Command::ExportAgain => match self.chrome.last_export.clone() {
                Some(mut s) => {
                    // Same settings, fresh name: in the folder of the last
                    // chosen file, or the screenshot folder.
                    if let Some(dir) = s.path.take().and_then(|p| {
                        p.parent()
                            .filter(|d| !d.as_os_str().is_empty())
                            .map(Path::to_path_buf)
                    }) {
                        self.chrome.screenshot_dir = dir;
                    }
                    self.export_image(s);
                }
                None => self.apply(Command::ExportDialog),
            },
            other => unreachable!("not an image command: {other:?}"),
        }
    }

    /// The A/B comparison: loading B, switching what is shown, closing it.
    fn apply_compare(&mut self, c: Command) {
        match c {
            Command::Compare(p) => self.start_compare(p),
            Command::CompareDialog => {
                if let Some(p) = rfd::FileDialog::new()
                    .set_title("Compare with a volume (B)")
                    .pick_file()
                {
                    self.start_compare(p);
                }
            }
            Command::SetCompareMode(m) => {
                if let Some(c) = &mut self.documents.compare {
                    c.mode = m;
                }
            }
            Command::ToggleAB => {
                if let Some(c) = &mut self.documents.compare {
                    c.mode = match c.mode {
                        CompareMode::B => CompareMode::A,
                        _ => CompareMode::B,
                    };
                }
            }
            Command::ToggleDifference => {
                if let Some(c) = &mut self.documents.compare {
                    c.mode = match c.mode {
                        CompareMode::Difference => CompareMode::A,
                        _ => CompareMode::Difference,
                    };
                }
            }
            Command::CloseCompare => {
                if let Some(c) = self.documents.compare.take() {
                    self.chrome
                        .info(format!("comparison with {} closed", c.b.name));
                }
            }
            other => unreachable!("not a comparison command: {other:?}"),
        }
    }

    /// Render and write an image as `s` says; report the result once
    /// (toast and log).
    fn export_image(&mut self, s: ExportSettings) {
        match self.try_export(&s) {
            Ok((path, [w, h])) => {
                self.chrome
                    .info(format!("exported {} ({w}×{h})", path.display()));
                self.chrome.last_screenshot = Some(path);
                self.chrome.last_export = Some(s);
            }
            Err(e) => self.chrome.error(format!("export failed: {e:#}")),
        }
    }

    fn try_export(&mut self, s: &ExportSettings) -> anyhow::Result<(PathBuf, [u32; 2])> {
        let size = match s.size {
            ExportSize::Custom(sz) => sz,
            ExportSize::Window => match s.views {
                ExportViews::Volume3d => self.views.window_px.0,
                ExportViews::All => self.views.window_px.1,
            },
        };
        let ext = s.format.extension();
        let path = match &s.path {
            Some(p) if ExportFormat::of_path(p) == Some(s.format) => p.clone(),
            Some(p) => p.with_extension(ext),
            None => super::screenshot::next_name_ext(
                &self.chrome.screenshot_dir,
                &self.documents.doc.name,
                ext,
            ),
        };
        let session = self.session();
        let (vol, view, tables) = (&self.documents.doc.volume, &self.view, &self.views.tables);
        let bridge = &mut self.views.bridge;
        let pic = compose::compose(vol, view, s.views, size, &mut |sz| {
            bridge.export_3d(vol, view, tables, sz)
        })?;
        let text = compose::settings_text(&pic, &session, vol, &bridge.export_adapter(), s.views);
        compose::write(&path, s.format, &pic, &text)?;
        Ok((path, [pic.width, pic.height]))
    }

    fn load_tf(&mut self, p: &Path) {
        let r = std::fs::read_to_string(p)
            .map_err(|e| e.to_string())
            .and_then(|s| TransferFunction::from_json(&s).map_err(|e| e.to_string()));
        match r {
            Ok(tf) => {
                self.view.tf = tf;
                self.request_tables();
                self.chrome
                    .info(format!("transfer function loaded: {}", p.display()));
            }
            Err(e) => self.chrome.error(format!("{}: {e}", p.display())),
        }
    }

    /// Load `p` as B in the background and compare it with A.
    fn start_compare(&mut self, p: PathBuf) {
        let fits = name_layout_fits(&p);
        let req = compare::request_for(p, &self.documents.doc, fits);
        self.chrome.log.push(
            Level::Info,
            format!("loading {} to compare", req.path.display()),
        );
        self.workers
            .compare_worker
            .request(req, std::sync::Arc::clone(&self.documents.doc.volume));
    }

    /// Take a finished comparison, or report why not and keep what was
    /// there (A, and any comparison already loaded).
    pub(super) fn finish_compare(&mut self, done: CompareDone) {
        let path = done.request.path.display().to_string();
        let (b, report) = match done.result {
            Ok(r) => r,
            Err(e) => {
                self.chrome
                    .error(format!("could not compare with {path}: {e}"));
                return;
            }
        };
        // A was replaced while B loaded: compare with the A on screen now.
        let report = if std::sync::Arc::ptr_eq(&done.a, &self.documents.doc.volume) {
            report
        } else {
            match compare::compare(&self.documents.doc.volume, &b) {
                Ok(r) => r,
                Err(e) => {
                    self.chrome
                        .error(format!("could not compare with {path}: {e}"));
                    return;
                }
            }
        };
        let mode = self
            .documents
            .compare
            .as_ref()
            .map_or(CompareMode::A, |c| c.mode);
        let mut c = Comparison::new(&self.documents.doc.volume, b, report);
        c.mode = mode;
        self.chrome.info(format!(
            "comparing {} (A) with {} (B): max |A-B| {}; B swaps, D shows the difference",
            self.documents.doc.name,
            c.b.name,
            c.scale_text()
        ));
        self.documents.compare = Some(c);
        self.chrome.reveal_compare = true;
    }
}
