//! What is open: the document on screen, the comparison beside it, the file
//! lists and what waits for the next file to arrive.

use crate::gui::compare::Comparison;
use crate::gui::document::Document;
use crate::session::default_volume::default_volume;
use crate::session::start_view::StartView;
use crate::session::state::ViewState;
use std::path::PathBuf;

/// The documents and the lists of files: grouped because opening,
/// reloading and closing change them together, and the session saves
/// them (with the view state) and nothing else of the app.
pub struct Documents {
    /// The document on screen (A while comparing).
    pub(in crate::gui) doc: Document,
    /// The A/B comparison, if one is loaded.
    pub(in crate::gui) compare: Option<Comparison>,
    pub(in crate::gui) recent: Vec<PathBuf>,
    /// The file list `[` and `]` step through.
    pub(in crate::gui) files: Vec<PathBuf>,
    /// A restored view that waits for its file to load.
    pub(in crate::gui) pending_view: Option<ViewState>,
    /// The command line's view overrides, until the first volume arrives.
    pub(in crate::gui) start: Option<StartView>,
}

impl Documents {
    /// The default volume, no files yet, and `start` for the first file.
    pub(in crate::gui) fn new(start: StartView) -> Self {
        Self {
            doc: Document::new(default_volume(), None, None),
            compare: None,
            recent: Vec::new(),
            files: Vec::new(),
            pending_view: None,
            start: Some(start),
        }
    }
}
