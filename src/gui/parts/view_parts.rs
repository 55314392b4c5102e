//! What draws the volume: the slice views, the 3D view and its bridge to
//! the renderer, the transfer-function tables and editor, and what the last
//! frame's layout left behind.

use crate::gui::bridge::Bridge;
use crate::gui::probe::Probe;
use crate::gui::tf_editor::TfEditor;
use crate::gui::tf_worker::TfTables;
use crate::gui::views::{slice_view::SliceView, volume_view::VolumeView};
use crate::session::state::{Axis, ViewId};

/// The views and their per-frame state: grouped because layout draws them
/// together each frame and keeps their sizes and rects for the next one;
/// none of it is saved.
pub struct ViewParts {
    /// Slice views indexed by [`Axis::index`].
    pub(in crate::gui) slices: [SliceView; 3],
    pub(in crate::gui) volume_view: VolumeView,
    /// The one way to the 3D renderer.
    pub(in crate::gui) bridge: Bridge,
    /// The transfer function's tables in use.
    pub(in crate::gui) tables: TfTables,
    pub(in crate::gui) tf_editor: TfEditor,
    /// The probe under the pointer in the last frame.
    pub(in crate::gui) probe: Option<Probe>,
    /// Screen rects of the visible views in the last frame (for input).
    pub(in crate::gui) view_rects: Vec<(ViewId, egui::Rect)>,
    /// Pixel sizes of the 3D view's content and of the whole view area in
    /// the last frame: what "window size" means for an export.
    pub(in crate::gui) window_px: ([u32; 2], [u32; 2]),
    /// Fit the 3D camera to the box once the 3D view has a size (a new
    /// file, before the layout knows the view's aspect).
    pub(in crate::gui) fit_camera: bool,
}

impl ViewParts {
    /// Views not laid out yet, drawing through `bridge` with `tables`.
    pub(in crate::gui) fn new(bridge: Bridge, tables: TfTables) -> Self {
        Self {
            slices: [Axis::X, Axis::Y, Axis::Z].map(SliceView::new),
            volume_view: VolumeView::default(),
            bridge,
            tables,
            tf_editor: TfEditor::default(),
            probe: None,
            view_rects: Vec::new(),
            window_px: ([512, 512], [1024, 768]),
            fit_camera: true,
        }
    }
}
