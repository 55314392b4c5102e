//! The threads that work for the app between frames, and what the app
//! keeps to hear from them: loads, comparisons, transfer-function tables,
//! screenshots, the autosave and the watch on the open file.

use crate::gui::autosave::Autosave;
use crate::gui::compare::CompareWorker;
use crate::gui::loader::BackgroundLoader;
use crate::gui::tf_worker::TfWorker;
use egui::ColorImage;
use std::path::PathBuf;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::Arc;
use std::time::Instant;

/// A screenshot on its way from the window to its file.
pub(in crate::gui) type Shot = (PathBuf, Arc<ColorImage>);

/// The workers: grouped because each frame polls them together
/// (`poll_workers`) and none of them draws or is saved.
pub struct Workers {
    pub(in crate::gui) loader: BackgroundLoader,
    pub(in crate::gui) compare_worker: CompareWorker,
    pub(in crate::gui) tf_worker: TfWorker,
    /// Where the window's screenshot callback sends its image.
    pub(in crate::gui) shot_tx: Sender<Shot>,
    pub(in crate::gui) shot_rx: Receiver<Shot>,
    /// The crash-safe autosave (None: no autosave).
    pub(in crate::gui) autosave: Option<Autosave>,
    /// The last autosave failed and was reported: not again until one works.
    pub(in crate::gui) autosave_failed: bool,
    /// When the open file was last checked for changes on disk.
    pub(in crate::gui) last_watch: Instant,
}

impl Workers {
    /// Workers that wake `ctx` when they have something; no autosave yet.
    pub(in crate::gui) fn new(ctx: &egui::Context) -> Self {
        let wake = ctx.clone();
        let (shot_tx, shot_rx) = channel();
        Self {
            loader: BackgroundLoader::new(ctx.clone()),
            compare_worker: CompareWorker::new(ctx.clone()),
            tf_worker: TfWorker::new(move || wake.request_repaint()),
            shot_tx,
            shot_rx,
            autosave: None,
            autosave_failed: false,
            last_watch: Instant::now(),
        }
    }
}
