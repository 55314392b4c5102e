//! Applying commands to the app, after layout. The one place where state
//! changes.

use super::app::VolscopeApp;
use super::command::Command;
use super::compare::{self, CompareDone, CompareMode, Comparison};
use super::default_volume::default_volume;
use super::document::Document;
use super::export::{self, ExportFormat, ExportSettings, ExportSize, ExportViews};
use super::loader::{needs_raw_layout, LoadRequest, Loaded};
use super::log::Level;
use super::panels::export_dialog::ExportDialog;
use super::panels::raw_dialog::RawDialog;
use super::session::{self, Session};
use super::tf_model::TransferFunction;
use crate::formats::raw::layout_from_name;
use std::path::{Path, PathBuf};

/// True when a raw file's name gives a layout whose size matches the file,
/// so it can be opened without asking.
fn name_layout_fits(p: &Path) -> bool {
    let (Some(l), Ok(m)) = (layout_from_name(p), std::fs::metadata(p)) else {
        return false;
    };
    l.dims.byte_count(l.channels, l.sample_type.size()) == Some(m.len())
}

/// Physical data (an anatomical frame, or integers taken at their value):
/// signed values there are data, not mistakes.
fn physical(v: &crate::volume::Volume) -> bool {
    v.grid.frame.is_anatomical()
        || (!v.normalized && !v.sample_type().is_float() && v.format != "raw")
}

impl VolscopeApp {
    /// Apply one command.
    pub fn apply(&mut self, c: Command) {
        match c {
            Command::Open(p) => self.open(p),
            Command::OpenMany(ps) => {
                let Some(first) = ps.first().cloned() else {
                    return;
                };
                self.files = ps;
                self.open(first);
            }
            Command::OpenRaw(p, layout) => {
                self.raw_dialog = None;
                self.loader.request(LoadRequest {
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
            Command::Reload | Command::LoadComponent(_) => match &self.doc.path {
                Some(p) => self.loader.request(LoadRequest {
                    path: p.clone(),
                    raw: self.doc.raw,
                    reload: true,
                    component: match c {
                        Command::LoadComponent(k) => k,
                        _ => self.doc.component(),
                    },
                }),
                None => self.notify(Level::Info, "The default volume has no file to reload"),
            },
            Command::LoadDefault => {
                let d = Document::new(default_volume(), None, None);
                self.show_document(d, false);
            }
            Command::NextFile(step) => {
                if self.files.len() > 1 {
                    let n = self.files.len() as i64;
                    let cur = self
                        .doc
                        .path
                        .as_ref()
                        .and_then(|p| self.files.iter().position(|f| f == p))
                        .unwrap_or(0) as i64;
                    let next = (cur + step as i64).rem_euclid(n) as usize;
                    let p = self.files[next].clone();
                    self.open(p);
                }
            }
            Command::CloseRawDialog => self.raw_dialog = None,
            Command::OpenUrlDialog => self.url_dialog = Some(Default::default()),
            Command::CloseUrlDialog => self.url_dialog = None,
            Command::SetCrosshair(c) => {
                let n = self.doc.volume.dims().to_array();
                self.view.crosshair = [0, 1, 2].map(|a| c[a].min(n[a] - 1));
            }
            Command::StepSlice(axis, d) => {
                let a = axis.index();
                let n = self.doc.volume.dims().to_array()[a] as i64;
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
            Command::SetSemantics(s) => match std::sync::Arc::get_mut(&mut self.doc.volume) {
                Some(v) => {
                    v.semantics = s;
                    for sv in &mut self.slices {
                        sv.invalidate();
                    }
                }
                None => self.log.push(
                    Level::Warning,
                    "the volume is in use; semantics not changed",
                ),
            },
            Command::LoadTf(p) => {
                let p = p.or_else(|| {
                    rfd::FileDialog::new()
                        .add_filter("transfer function", &["json"])
                        .pick_file()
                });
                if let Some(p) = p {
                    self.load_tf(&p);
                }
            }
            Command::SaveTf(p) => {
                let p = p.or_else(|| {
                    rfd::FileDialog::new()
                        .add_filter("transfer function", &["json"])
                        .set_file_name("transfer-function.json")
                        .save_file()
                });
                if let Some(p) = p {
                    match session::write_atomic(&p, self.view.tf.to_json().as_bytes()) {
                        Ok(()) => self.info(format!("transfer function saved: {}", p.display())),
                        Err(e) => self.error(format!("cannot save {}: {e}", p.display())),
                    }
                }
            }
            Command::Screenshot(p) => {
                let path = p.unwrap_or_else(|| {
                    super::screenshot::next_name(&self.screenshot_dir, &self.doc.name)
                });
                let tx = self.shot_tx.clone();
                let ctx = self.ctx.clone();
                self.ctx
                    .send_viewport_cmd(egui::ViewportCommand::Screenshot(
                        egui::ScreenshotCallback::new(move |img| {
                            let _ = tx.send((path, img));
                            ctx.request_repaint();
                        }),
                    ));
                self.ctx.request_repaint();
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
                let s = self.last_export.clone().unwrap_or_default();
                let window = match s.views {
                    ExportViews::Volume3d => self.window_px.0,
                    ExportViews::All => self.window_px.1,
                };
                self.export_dialog = Some(ExportDialog::new(&s, window));
            }
            Command::CloseExportDialog => self.export_dialog = None,
            Command::Export(s) => {
                self.export_dialog = None;
                self.export_image(s);
            }
            Command::ExportAgain => match self.last_export.clone() {
                Some(mut s) => {
                    // Same settings, fresh name: in the folder of the last
                    // chosen file, or the screenshot folder.
                    if let Some(dir) = s.path.take().and_then(|p| {
                        p.parent()
                            .filter(|d| !d.as_os_str().is_empty())
                            .map(Path::to_path_buf)
                    }) {
                        self.screenshot_dir = dir;
                    }
                    self.export_image(s);
                }
                None => self.apply(Command::ExportDialog),
            },
            Command::SaveSession(p) => {
                let p = p.or_else(|| {
                    rfd::FileDialog::new()
                        .add_filter("volscope session", &["ron"])
                        .set_file_name("session.volscope.ron")
                        .save_file()
                });
                if let Some(p) = p {
                    match self.session().save(&p) {
                        Ok(()) => self.info(format!("session saved: {}", p.display())),
                        Err(e) => self.error(format!("{e:#}")),
                    }
                }
            }
            Command::OpenSession(p) => {
                let p = p.or_else(|| {
                    rfd::FileDialog::new()
                        .add_filter("volscope session", &["ron"])
                        .pick_file()
                });
                if let Some(p) = p {
                    match Session::load(&p) {
                        Ok(mut s) => {
                            s.file = s.file.take().map(|f| session::resolve_file(&f, &p));
                            self.restore_session(s, true)
                        }
                        Err(e) => self.error(format!("{e:#}")),
                    }
                }
            }
            Command::ToggleHelp => self.show_help = !self.show_help,
            Command::ToggleLog => self.show_log = !self.show_log,
            Command::ClearRecent => self.recent.clear(),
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
                if let Some(c) = &mut self.compare {
                    c.mode = m;
                }
            }
            Command::ToggleAB => {
                if let Some(c) = &mut self.compare {
                    c.mode = match c.mode {
                        CompareMode::B => CompareMode::A,
                        _ => CompareMode::B,
                    };
                }
            }
            Command::ToggleDifference => {
                if let Some(c) = &mut self.compare {
                    c.mode = match c.mode {
                        CompareMode::Difference => CompareMode::A,
                        _ => CompareMode::Difference,
                    };
                }
            }
            Command::CloseCompare => {
                if let Some(c) = self.compare.take() {
                    self.info(format!("comparison with {} closed", c.b.name));
                }
            }
            Command::Quit => self.ctx.send_viewport_cmd(egui::ViewportCommand::Close),
        }
    }

    /// Render and write an image as `s` says; report the result once
    /// (toast and log).
    fn export_image(&mut self, s: ExportSettings) {
        match self.try_export(&s) {
            Ok((path, [w, h])) => {
                self.info(format!("exported {} ({w}×{h})", path.display()));
                self.last_screenshot = Some(path);
                self.last_export = Some(s);
            }
            Err(e) => self.error(format!("export failed: {e:#}")),
        }
    }

    fn try_export(&mut self, s: &ExportSettings) -> anyhow::Result<(PathBuf, [u32; 2])> {
        let size = match s.size {
            ExportSize::Custom(sz) => sz,
            ExportSize::Window => match s.views {
                ExportViews::Volume3d => self.window_px.0,
                ExportViews::All => self.window_px.1,
            },
        };
        let ext = s.format.extension();
        let path = match &s.path {
            Some(p) if ExportFormat::of_path(p) == Some(s.format) => p.clone(),
            Some(p) => p.with_extension(ext),
            None => super::screenshot::next_name_ext(&self.screenshot_dir, &self.doc.name, ext),
        };
        let session = self.session();
        let (vol, view, tables) = (&self.doc.volume, &self.view, &self.tables);
        let bridge = &mut self.bridge;
        let pic = export::compose(vol, view, s.views, size, &mut |sz| {
            bridge.export_3d(vol, view, tables, sz)
        })?;
        let text = export::settings_text(&pic, &session, vol, &bridge.export_adapter(), s.views);
        export::write(&path, s.format, &pic, &text)?;
        Ok((path, [pic.width, pic.height]))
    }

    pub(super) fn info(&mut self, msg: String) {
        self.notify(Level::Info, msg.clone());
        self.log.push(Level::Info, msg);
    }

    pub(super) fn error(&mut self, msg: String) {
        self.notify(Level::Error, msg.clone());
        self.log.push(Level::Error, msg);
    }

    pub(super) fn warn(&mut self, msg: String) {
        self.notify(Level::Warning, msg.clone());
        self.log.push(Level::Warning, msg);
    }

    fn load_tf(&mut self, p: &Path) {
        let r = std::fs::read_to_string(p)
            .map_err(|e| e.to_string())
            .and_then(|s| TransferFunction::from_json(&s).map_err(|e| e.to_string()));
        match r {
            Ok(tf) => {
                self.view.tf = tf;
                self.request_tables();
                self.info(format!("transfer function loaded: {}", p.display()));
            }
            Err(e) => self.error(format!("{}: {e}", p.display())),
        }
    }

    /// Load `p` as B in the background and compare it with A.
    fn start_compare(&mut self, p: PathBuf) {
        let fits = name_layout_fits(&p);
        let req = compare::request_for(p, &self.doc, fits);
        self.log.push(
            Level::Info,
            format!("loading {} to compare", req.path.display()),
        );
        self.compare_worker
            .request(req, std::sync::Arc::clone(&self.doc.volume));
    }

    /// Take a finished comparison, or report why not and keep what was
    /// there (A, and any comparison already loaded).
    pub(super) fn finish_compare(&mut self, done: CompareDone) {
        let path = done.request.path.display().to_string();
        let (b, report) = match done.result {
            Ok(r) => r,
            Err(e) => {
                self.error(format!("could not compare with {path}: {e}"));
                return;
            }
        };
        // A was replaced while B loaded: compare with the A on screen now.
        let report = if std::sync::Arc::ptr_eq(&done.a, &self.doc.volume) {
            report
        } else {
            match compare::compare(&self.doc.volume, &b) {
                Ok(r) => r,
                Err(e) => {
                    self.error(format!("could not compare with {path}: {e}"));
                    return;
                }
            }
        };
        let mode = self.compare.as_ref().map_or(CompareMode::A, |c| c.mode);
        let mut c = Comparison::new(&self.doc.volume, b, report);
        c.mode = mode;
        self.info(format!(
            "comparing {} (A) with {} (B): max |A-B| {}; B swaps, D shows the difference",
            self.doc.name,
            c.b.name,
            c.scale_text()
        ));
        self.compare = Some(c);
        self.reveal_compare = true;
    }

    fn open(&mut self, p: PathBuf) {
        self.url_dialog = None;
        if session::is_session_file(&p) {
            self.apply(Command::OpenSession(Some(p)));
            return;
        }
        if crate::mesh::io::is_mesh_file(&p) {
            self.open_mesh(&p);
            return;
        }
        if !self.files.contains(&p) {
            self.files = vec![p.clone()];
        }
        if needs_raw_layout(&p) && !name_layout_fits(&p) {
            self.raw_dialog = Some(RawDialog::new(p));
            return;
        }
        self.log
            .push(Level::Info, format!("loading {}", p.display()));
        self.loader.request(LoadRequest {
            path: p,
            raw: None,
            reload: false,
            component: 0,
        });
    }

    /// Show a finished load, or report its error and keep the current volume.
    pub(super) fn finish_load(&mut self, done: Loaded) {
        match done.result {
            Ok(doc) => {
                let same = doc.path == self.doc.path;
                if let Some(p) = &doc.path {
                    session::push_recent(&mut self.recent, p);
                }
                let verb = if done.request.reload {
                    "reloaded"
                } else {
                    "loaded"
                };
                let msg = format!(
                    "{verb} {} ({} in {:.2} s)",
                    doc.name,
                    doc.volume.dims(),
                    doc.load_secs
                );
                for w in &doc.volume.warnings {
                    self.log.push(Level::Warning, format!("{}: {w}", doc.name));
                }
                self.log.push(Level::Info, msg.clone());
                self.notify(Level::Info, msg);
                self.show_document(doc, same || done.request.reload);
                if let Some(v) = self.pending_view.take() {
                    let n = self.doc.volume.dims().to_array();
                    self.view = v;
                    self.fit_camera = false;
                    self.view.crosshair = [0, 1, 2].map(|a| self.view.crosshair[a].min(n[a] - 1));
                    self.request_tables();
                }
            }
            Err(e) => {
                self.pending_view = None;
                let msg = format!("could not open {}: {e}", done.request.path.display());
                self.notify(Level::Error, msg.clone());
                self.log.push(Level::Error, msg);
            }
        }
    }

    /// A mesh for the scene preview: shown at once; a broken one is
    /// reported and the last geometry stays.
    fn open_mesh(&mut self, p: &std::path::Path) {
        match crate::mesh::io::load(p) {
            Ok(m) => {
                let name = p.file_name().map_or_else(
                    || p.display().to_string(),
                    |n| n.to_string_lossy().into_owned(),
                );
                let msg = format!(
                    "mesh {name}: {} triangles, shown in the scene preview",
                    m.indices.len() / 3
                );
                self.volume_view.scene.mesh = Some((name, std::sync::Arc::new(m)));
                self.view.scene.geometry = "mesh".into();
                self.view.scene.enabled = true;
                self.log.push(Level::Info, msg.clone());
                self.notify(Level::Info, msg);
            }
            Err(e) => {
                let msg = format!("could not open {}: {e}", p.display());
                self.notify(Level::Error, msg.clone());
                self.log.push(Level::Error, msg);
            }
        }
    }

    /// Show a document that came from nowhere on disk.
    pub(super) fn apply_document(&mut self, doc: Document) {
        self.show_document(doc, false);
    }

    fn show_document(&mut self, doc: Document, same_file: bool) {
        let ch = self
            .view
            .channel
            .single()
            .unwrap_or(0)
            .min(doc.volume.channels - 1);
        if self
            .view
            .channel
            .single()
            .is_some_and(|c| c >= doc.volume.channels && c != 3)
        {
            self.view.channel = super::state::ChannelView::Rgba;
        }
        let range = doc.range(ch);
        let (old, new) = (
            self.doc.volume.dims().to_array(),
            doc.volume.dims().to_array(),
        );
        if same_file && old != new {
            // A finer level of the same image (or the file grew): keep the
            // crosshair on the same place, not the same index.
            self.view.crosshair = [0, 1, 2].map(|a| {
                let f =
                    (self.view.crosshair[a] as f64 + 0.5) * new[a] as f64 / old[a].max(1) as f64;
                (f - 0.5).floor().clamp(0.0, (new[a] - 1) as f64) as u32
            });
        }
        self.view.fit_to(doc.volume.dims(), range, same_file);
        if !same_file {
            // Negative values are a warning sign in a texture (a bx2 vector
            // baked wrong) but normal in physical data (air in HU, MR phase).
            self.view.bad_value_overlay = !physical(&doc.volume);
            super::data_defaults::apply(&mut self.view, &doc.volume, &doc.name, range);
            self.view.ruler = None;
            if let Some(s) = self.start.take() {
                s.apply(&mut self.view);
            }
            // The whole box in view, whatever its shape: now if the 3D view
            // has a size, else once it is laid out.
            self.fit_camera = true;
        }
        self.view.use_file_window(doc.file_window(), same_file);
        self.doc = doc;
        if self.fit_camera {
            self.fit_camera =
                !super::app::fit_camera_to_view(&mut self.view.camera, &self.doc, &self.view_rects);
        }
        self.request_tables();
        // A new A: compare it with the same B when the grids still match.
        if let Some(c) = self.compare.take() {
            match compare::compare(&self.doc.volume, &c.b) {
                Ok(r) => {
                    let mode = c.mode;
                    let mut n = Comparison::new(&self.doc.volume, c.b, r);
                    n.mode = mode;
                    self.compare = Some(n);
                }
                Err(e) => {
                    let msg = format!("comparison closed: {e}");
                    self.notify(Level::Warning, msg.clone());
                    self.log.push(Level::Warning, msg);
                }
            }
        }
    }

    /// Take over a saved session; `open_file` also loads its file.
    pub fn restore_session(&mut self, mut s: Session, open_file: bool) {
        if s.view.sanitise() {
            self.log.push(
                Level::Warning,
                "the session held view settings out of range; they were reset",
            );
        }
        self.view = s.view;
        self.fit_camera = false;
        self.recent = s.recent;
        self.files = s.files;
        self.request_tables();
        if open_file {
            if let Some(f) = s.file {
                self.pending_view = Some(self.view.clone());
                match s.raw {
                    Some(r) => self.apply(Command::OpenRaw(f, r.into())),
                    None => self.open(f),
                }
            }
        }
    }
}
