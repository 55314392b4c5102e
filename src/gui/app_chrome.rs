//! The chrome around the views: the menu, the status bar and log at the
//! bottom, the side panels, and the windows and toasts drawn over it all.

use super::*;

impl VolscopeApp {
    /// The menu, the status bar, the log and the two side panels, in the
    /// order egui lays them out around the central views.
    pub(super) fn panels(&mut self, ui: &mut egui::Ui, out: &mut Vec<Command>) {
        let p = PanelCtx {
            doc: &self.documents.doc,
            view: &self.view,
            probe: self.views.probe.as_ref(),
            recent: &self.documents.recent,
            files: &self.documents.files,
            compare: self.documents.compare.as_ref(),
        };
        let frame = panel_frame(ui, self.chrome.backdrop);
        egui::Panel::top("menu")
            .frame(frame)
            .show(ui, |ui| panels::menu::show(ui, &p, out));
        let status = self.status();
        egui::Panel::bottom("status").frame(frame).show(ui, |ui| {
            if panels::status_bar::show(ui, &status) {
                out.push(Command::ToggleLog);
            }
        });
        if self.chrome.show_log {
            egui::Panel::bottom("log")
                .frame(frame)
                .resizable(true)
                .default_size(140.0)
                .show(ui, |ui| panels::log_panel::show(ui, &self.chrome.log));
        }
        let reveal = std::mem::take(&mut self.chrome.reveal_compare);
        let mesh_name = self
            .views
            .volume_view
            .scene
            .mesh
            .as_ref()
            .map(|m| m.0.clone());
        side_panel(ui, frame, &p, reveal, out);
        let tf_editor = &mut self.views.tf_editor;
        controls_panel(ui, frame, &p, tf_editor, mesh_name.as_deref(), out);
    }

    /// What the status bar shows this frame.
    fn status(&self) -> panels::status_bar::Status<'_> {
        panels::status_bar::Status {
            frame_ms: self.lifecycle.frame_ms,
            render_ms: self.views.volume_view.last_frame.map(|f| f.render_ms),
            slices: self.views.volume_view.last_frame.map(|f| f.slices),
            reduced: self.views.volume_view.reduced,
            stream: self.views.volume_view.last_frame.and_then(|f| f.stream),
            adapter: self.views.bridge.adapter_name(),
            path: self.views.bridge.path_name(),
            loading: self.workers.loader.busy().map(|(p, s, b)| {
                (
                    p.file_name().map_or_else(
                        || p.display().to_string(),
                        |n| n.to_string_lossy().into_owned(),
                    ),
                    s,
                    b,
                )
            }),
            load_progress: self.workers.loader.progress(),
            probe: self.views.probe.as_ref(),
            errors: self.chrome.log.errors(),
        }
    }

    /// The help, the line profile and the open dialogs as windows, then the
    /// toasts on top, wrapped inside the window's current width.
    pub(super) fn windows(&mut self, ctx: &egui::Context, out: &mut Vec<Command>) {
        panels::help::show(ctx, &mut self.chrome.show_help);
        super::views::ruler_overlay::profile_window(ctx, &self.documents.doc, &self.view, out);
        if let Some(d) = &mut self.chrome.raw_dialog {
            if let Some(c) = d.show(ctx) {
                out.push(c);
            }
        }
        if let Some(d) = &mut self.chrome.url_dialog {
            if let Some(c) = d.show(ctx) {
                out.push(c);
            }
        }
        if let Some(d) = &mut self.chrome.export_dialog {
            if let Some(c) = d.show(ctx, self.views.window_px) {
                out.push(c);
            }
        }
        self.chrome.window_width = ctx.content_rect().width();
        self.chrome.toasts.show(ctx);
    }
}

/// The left panel: the volume, the probe, the checks and the comparison.
/// `reveal` opens the comparison once (a B just arrived); it stays closed
/// until then.
fn side_panel(
    ui: &mut egui::Ui,
    frame: egui::Frame,
    p: &PanelCtx<'_>,
    reveal: bool,
    out: &mut Vec<Command>,
) {
    let panel = egui::Panel::left("side").frame(frame);
    scrolling_panel(ui, panel, 300.0, "side-scroll", |ui| {
        egui::CollapsingHeader::new("Volume")
            .default_open(true)
            .show(ui, |ui| panels::volume_panel::show(ui, p, out));
        egui::CollapsingHeader::new("Probe")
            .default_open(true)
            .show(ui, |ui| panels::probe_panel::show(ui, p));
        egui::CollapsingHeader::new("Checks")
            .default_open(false)
            .show(ui, |ui| panels::checks_panel::show(ui, p, out));
        egui::CollapsingHeader::new("Compare A/B")
            .default_open(false)
            .open(reveal.then_some(true))
            .show(ui, |ui| panels::compare_panel::show(ui, p, out));
    });
}

/// The right panel: the transfer function, the slice display, the 3D
/// rendering and the scene.
fn controls_panel(
    ui: &mut egui::Ui,
    frame: egui::Frame,
    p: &PanelCtx<'_>,
    tf_editor: &mut TfEditor,
    mesh_name: Option<&str>,
    out: &mut Vec<Command>,
) {
    scrolling_panel(
        ui,
        egui::Panel::right("controls").frame(frame),
        320.0,
        "controls-scroll",
        |ui| {
            egui::CollapsingHeader::new("Transfer function")
                .default_open(true)
                .show(ui, |ui| panels::tf_panel::show(ui, p, tf_editor, out));
            egui::CollapsingHeader::new("Slice display")
                .default_open(true)
                .show(ui, |ui| panels::display_panel::show(ui, p, out));
            egui::CollapsingHeader::new("3D rendering")
                .default_open(false)
                .show(ui, |ui| panels::render_panel::show(ui, p, out));
            egui::CollapsingHeader::new("Scene")
                .default_open(false)
                .show(ui, |ui| panels::scene_panel::show(ui, p, mesh_name, out));
        },
    );
}

/// A panel's frame. The window clears to the panel fill
/// ([`VolscopeApp`]'s `clear_color`), so there (`backdrop`) panels are
/// left unfilled: a software rasterizer pays for every pixel filled, and
/// the side panels' fills were a third of the pixels a frame painted.
/// The test harness clears to transparent, so there they keep their fill.
fn panel_frame(ui: &egui::Ui, backdrop: bool) -> egui::Frame {
    let frame = egui::Frame::side_top_panel(ui.style());
    if backdrop {
        frame.fill(egui::Color32::TRANSPARENT)
    } else {
        frame
    }
}

/// A resizable side `panel`, `width` points wide at first, whose contents
/// scroll vertically.
fn scrolling_panel(
    ui: &mut egui::Ui,
    panel: egui::Panel,
    width: f32,
    scroll_id: &str,
    contents: impl FnOnce(&mut egui::Ui),
) {
    panel.resizable(true).default_size(width).show(ui, |ui| {
        egui::ScrollArea::vertical()
            .id_salt(scroll_id)
            .show(ui, contents);
    });
}
