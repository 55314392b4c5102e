//! Opening files and showing what they hold: a volume (after asking for a
//! raw layout where the name gives none that fits), a mesh for the scene
//! preview, or a session; a finished load replaces the document and keeps
//! the comparison where the grids still match.

use crate::formats::raw::layout_from_name;
use crate::gui::app::VolscopeApp;
use crate::gui::command::Command;
use crate::gui::compare::{self, Comparison};
use crate::gui::document::Document;
use crate::gui::loader::{needs_raw_layout, LoadRequest, Loaded};
use crate::gui::log::Level;
use crate::gui::panels::raw_dialog::RawDialog;
use crate::session::{self, Session};
use std::path::{Path, PathBuf};

/// True when a raw file's name gives a layout whose size matches the file,
/// so it can be opened without asking.
pub(super) fn name_layout_fits(p: &Path) -> bool {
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
    pub(super) fn open(&mut self, p: PathBuf) {
        self.chrome.url_dialog = None;
        if session::is_session_file(&p) {
            self.apply(Command::OpenSession(Some(p)));
            return;
        }
        if crate::mesh::io::is_mesh_file(&p) {
            self.open_mesh(&p);
            return;
        }
        if !self.documents.files.contains(&p) {
            self.documents.files = vec![p.clone()];
        }
        if needs_raw_layout(&p) && !name_layout_fits(&p) {
            self.chrome.raw_dialog = Some(RawDialog::new(p));
            return;
        }
        self.chrome
            .log
            .push(Level::Info, format!("loading {}", p.display()));
        self.workers.loader.request(LoadRequest {
            path: p,
            raw: None,
            reload: false,
            component: 0,
        });
    }

    /// Show a finished load, or report its error and keep the current volume.
    pub(in crate::gui) fn finish_load(&mut self, done: Loaded) {
        match done.result {
            Ok(doc) => {
                let same = doc.path == self.documents.doc.path;
                if let Some(p) = &doc.path {
                    session::push_recent(&mut self.documents.recent, p);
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
                    self.chrome
                        .log
                        .push(Level::Warning, format!("{}: {w}", doc.name));
                }
                self.chrome.log.push(Level::Info, msg.clone());
                self.chrome.notify(Level::Info, msg);
                self.show_document(doc, same || done.request.reload);
                if let Some(v) = self.documents.pending_view.take() {
                    let n = self.documents.doc.volume.dims().to_array();
                    self.view = v;
                    self.views.fit_camera = false;
                    self.view.crosshair = [0, 1, 2].map(|a| self.view.crosshair[a].min(n[a] - 1));
                    self.request_tables();
                }
            }
            Err(e) => {
                self.documents.pending_view = None;
                let msg = format!("could not open {}: {e}", done.request.path.display());
                self.chrome.error(msg);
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
                self.views.volume_view.scene.mesh = Some((name, std::sync::Arc::new(m)));
                self.view.scene.geometry = "mesh".into();
                self.view.scene.enabled = true;
                self.chrome.log.push(Level::Info, msg.clone());
                self.chrome.notify(Level::Info, msg);
            }
            Err(e) => {
                let msg = format!("could not open {}: {e}", p.display());
                self.chrome.error(msg);
            }
        }
    }

    /// Show a document that came from nowhere on disk.
    pub(in crate::gui) fn apply_document(&mut self, doc: Document) {
        self.show_document(doc, false);
    }

    pub(super) fn show_document(&mut self, doc: Document, same_file: bool) {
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
            self.view.channel = crate::session::state::ChannelView::Rgba;
        }
        let range = doc.range(ch);
        let (old, new) = (
            self.documents.doc.volume.dims().to_array(),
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
        self.view.fit_to(
            doc.volume.dims(),
            range,
            same_file,
            crate::volume::kind::is_colour(&doc.volume),
        );
        if !same_file {
            // Negative values are a warning sign in a texture (a bx2 vector
            // baked wrong) but normal in physical data (air in HU, MR phase).
            self.view.bad_value_overlay = !physical(&doc.volume);
            crate::session::data_defaults::apply(&mut self.view, &doc.volume, &doc.name, range);
            self.view.ruler = None;
            if let Some(s) = self.documents.start.take() {
                s.apply(&mut self.view);
            }
            // The whole box in view, whatever its shape: now if the 3D view
            // has a size, else once it is laid out.
            self.views.fit_camera = true;
        }
        self.view.use_file_window(doc.file_window(), same_file);
        self.documents.doc = doc;
        if self.views.fit_camera {
            self.views.fit_camera = !crate::gui::app::fit_camera_to_view(
                &mut self.view.camera,
                &self.documents.doc,
                &self.views.view_rects,
            );
        }
        self.request_tables();
        // A new A: compare it with the same B when the grids still match.
        if let Some(c) = self.documents.compare.take() {
            match compare::compare(&self.documents.doc.volume, &c.b) {
                Ok(r) => {
                    let mode = c.mode;
                    let mut n = Comparison::new(&self.documents.doc.volume, c.b, r);
                    n.mode = mode;
                    self.documents.compare = Some(n);
                }
                Err(e) => {
                    let msg = format!("comparison closed: {e}");
                    self.chrome.warn(msg);
                }
            }
        }
    }

    /// Take over a saved session; `open_file` also loads its file.
    pub fn restore_session(&mut self, mut s: Session, open_file: bool) {
        if s.view.sanitise() {
            self.chrome.log.push(
                Level::Warning,
                "the session held view settings out of range; they were reset",
            );
        }
        self.view = s.view;
        self.views.fit_camera = false;
        self.documents.recent = s.recent;
        self.documents.files = s.files;
        self.request_tables();
        if open_file {
            if let Some(f) = s.file {
                self.documents.pending_view = Some(self.view.clone());
                match s.raw {
                    Some(r) => self.apply(Command::OpenRaw(f, r.into())),
                    None => self.open(f),
                }
            }
        }
    }
}
