//! What the app shows of its state to tests, the headless harness and the
//! scripts: the document and view, the last frames and images, the GPU's
//! state, and the switches that simulate a device loss or a smaller GPU.

use super::*;

impl VolscopeApp {
    /// The document on screen.
    pub fn document(&self) -> &Document {
        &self.documents.doc
    }

    /// The view state.
    pub fn view(&self) -> &ViewState {
        &self.view
    }

    /// True while a load runs (a comparison volume's included).
    pub fn is_loading(&self) -> bool {
        self.workers.loader.busy().is_some() || self.workers.compare_worker.busy()
    }

    /// The A/B comparison, if one is loaded.
    pub fn comparison(&self) -> Option<&Comparison> {
        self.documents.compare.as_ref()
    }

    /// The document the slice and 3D views show: B while comparing in B
    /// mode, else A.
    pub fn shown_document(&self) -> &Document {
        match &self.documents.compare {
            Some(c) if c.mode == CompareMode::B => &c.b,
            _ => &self.documents.doc,
        }
    }

    /// The image a slice view last drew (one texel per pixel, all tiles).
    pub fn slice_image(&self, axis: Axis) -> Option<&ColorImage> {
        self.views.slices[axis.index()].image()
    }

    /// The log.
    pub fn log(&self) -> &Log {
        &self.chrome.log
    }

    /// The last screenshot or exported image written.
    pub fn last_screenshot(&self) -> Option<&Path> {
        self.chrome.last_screenshot.as_deref()
    }

    /// The export dialog, if open.
    pub fn export_dialog(&self) -> Option<&ExportDialog> {
        self.chrome.export_dialog.as_ref()
    }

    /// The export dialog's fields, if open (tests fill them in).
    pub fn export_dialog_mut(&mut self) -> Option<&mut ExportDialog> {
        self.chrome.export_dialog.as_mut()
    }

    /// The settings of the last export.
    pub fn last_export(&self) -> Option<&ExportSettings> {
        self.chrome.last_export.as_ref()
    }

    /// The raw-layout dialog, if open.
    pub fn raw_dialog(&self) -> Option<&RawDialog> {
        self.chrome.raw_dialog.as_ref()
    }

    /// The TF editor's widget state (tests aim at its rects).
    pub fn tf_editor(&self) -> &TfEditor {
        &self.views.tf_editor
    }

    /// Screen rects of the visible views in the last frame.
    pub fn view_rects(&self) -> &[(ViewId, egui::Rect)] {
        &self.views.view_rects
    }

    /// The generation of the transfer-function tables in use.
    pub fn tables_generation(&self) -> u64 {
        self.views.tables.generation
    }

    /// The 3D view's last frame, if one was drawn.
    pub fn last_3d_frame(&self) -> Option<crate::gui::bridge::FrameInfo> {
        self.views.volume_view.last_frame
    }

    /// The ray debugger's trace of the 3D view's pixel under the pointer.
    pub fn ray_debug(&self) -> Option<&crate::gui::views::ray_debugger::RayDebug> {
        self.views.volume_view.ray.as_ref()
    }

    /// The last 3D image, read back from the GPU (or the CPU copy).
    pub fn last_3d_image(&self) -> Option<ColorImage> {
        self.views.bridge.read_last_image()
    }

    /// True while the 3D view is still improving its frame: moving, or
    /// waiting for a pre-integration table computed in the background.
    pub fn is_refining(&self) -> bool {
        self.views.volume_view.reduced
            || self.views.bridge.preint_pending()
            || self.views.bridge.preparing().is_some()
            || self.stream_status().is_some_and(|s| !s.complete())
    }

    /// True when the last 3D frame was pre-integrated.
    pub fn last_3d_preintegrated(&self) -> bool {
        self.views.bridge.last_preintegrated()
    }

    /// Frames laid out so far.
    pub fn frames(&self) -> u64 {
        self.lifecycle.frames
    }

    /// Mark the 3D view's GPU device as lost, as a driver reset would; the
    /// next frame rebuilds the renderer (test hook for the recovery path).
    pub fn simulate_gpu_device_loss(&mut self) {
        self.views.bridge.simulate_device_loss();
    }

    /// Report the window's own GPU device as lost (test hook): the next
    /// frame saves the session and restarts as [`Restarter`] says.
    pub fn simulate_window_device_loss(&mut self, why: &str) {
        self.views.bridge.simulate_window_device_loss(why);
    }

    /// Record restarts instead of replacing the process (tests).
    pub fn record_restarts(&mut self) {
        self.lifecycle.restarter = Restarter::Record(Vec::new());
    }

    /// The session files restarts were recorded on (see
    /// [`Self::record_restarts`]).
    pub fn recorded_restarts(&self) -> &[PathBuf] {
        match &self.lifecycle.restarter {
            Restarter::Record(p) => p,
            Restarter::Exec => &[],
        }
    }

    /// Times the 3D renderer was rebuilt after a device loss.
    pub fn gpu_recoveries(&self) -> u32 {
        self.views.bridge.recoveries()
    }

    /// Cap the 3D texture size below the device's (None: the device's
    /// limit); larger volumes are downsampled on upload, with a message.
    pub fn set_gpu_max_texture_3d(&mut self, n: Option<u32>) {
        self.views.bridge.set_max_texture_3d(n);
    }

    /// Stream volumes over `bytes` of GPU memory (None: the default), as on
    /// a GPU with less memory (tests; `$VOLSCOPE_GPU_BUDGET` otherwise).
    pub fn set_gpu_budget(&mut self, bytes: Option<u64>, brick: Option<u32>) {
        self.views.bridge.set_gpu_budget(bytes, brick);
    }

    /// Prepare 3D-view volumes over `bytes` (level 0) on a worker thread
    /// (tests lower the 32 MiB default to reach that path with small
    /// volumes).
    pub fn set_background_upload_bytes(&mut self, bytes: u64) {
        self.views.bridge.set_background_upload_bytes(bytes);
    }

    /// How long the 3D view's volume has been preparing on a worker thread,
    /// while it is.
    pub fn preparing_3d(&self) -> Option<std::time::Duration> {
        self.views.bridge.preparing()
    }

    /// A streamed volume's state after the last 3D frame.
    pub fn stream_status(&self) -> Option<crate::render::paging::StreamStatus> {
        self.views.volume_view.last_frame.and_then(|f| f.stream)
    }

    /// Why the GPU 3D path is off, if it is.
    pub fn gpu_error(&self) -> Option<&str> {
        self.views.bridge.gpu_error()
    }

    /// The GPU adapter's name and backend.
    pub fn adapter_name(&self) -> &str {
        self.views.bridge.adapter_name()
    }

    /// Smoothed CPU time per frame, milliseconds.
    pub fn frame_ms(&self) -> f32 {
        self.lifecycle.frame_ms
    }

    /// The probe under the pointer in the last frame.
    pub fn probe(&self) -> Option<&Probe> {
        self.views.probe.as_ref()
    }

    /// The slice index a slice view shows (from the image it last drew).
    pub fn slice_shown(&self, axis: Axis) -> Option<u32> {
        self.views.slices[axis.index()].shown_index()
    }

    /// Show an in-memory volume (a baked or generated one) as if loaded.
    pub fn show_volume(&mut self, volume: crate::volume::Volume) {
        let d = Document::new(volume, None, None);
        self.apply_document(d);
    }

    /// Recent files.
    pub fn recent(&self) -> &[PathBuf] {
        &self.documents.recent
    }

    /// The file list.
    pub fn files(&self) -> &[PathBuf] {
        &self.documents.files
    }
}
