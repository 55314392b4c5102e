//! The central area: the 3D view and the slice views, each under its
//! header, and the overlay shown while files are dragged over the window.

use super::*;

impl VolscopeApp {
    /// The views laid out by the view state. Their rects (for input) and
    /// pixel sizes (what "window size" means for an export) are kept for
    /// the next frame; the probe is whatever a slice view hovers.
    pub(super) fn central_views(&mut self, ui: &mut egui::Ui, out: &mut Vec<Command>) {
        let mut probe = None;
        egui::CentralPanel::no_frame().show(ui, |ui| {
            let area = ui.max_rect();
            let rects = views::layout(area, self.view.layout, self.view.maximised);
            let ppp = ui.ctx().pixels_per_point();
            let px = |r: egui::Rect| (r.size() * ppp).round().max(egui::Vec2::splat(1.0));
            let all = px(area);
            self.views.window_px.1 = [all.x as u32, all.y as u32];
            for (id, rect) in &rects {
                if *id == ViewId::Volume {
                    let c = px(rect.with_min_y(rect.min.y + views::HEADER));
                    self.views.window_px.0 = [c.x as u32, c.y as u32];
                }
                let maxed = self.view.maximised.is_some();
                let subtitle = self.subtitle(*id);
                let content = views::header(ui, *rect, *id, maxed, &subtitle, out);
                if let Some(pr) = self.draw_view(ui, *id, content, out) {
                    probe = Some(pr);
                }
            }
            self.views.view_rects = rects;
            if self.views.fit_camera {
                self.views.fit_camera = !fit_camera_to_view(
                    &mut self.view.camera,
                    &self.documents.doc,
                    &self.views.view_rects,
                );
            }
            if let Some(aspect) = volume_aspect(&self.views.view_rects) {
                self.view.camera.keep_fitted(aspect);
            }
            if ui.input(|i| !i.raw.hovered_files.is_empty()) {
                drop_overlay(ui, area);
            }
        });
        self.views.probe = probe;
    }

    /// The text in a view's header: which side of a comparison it shows,
    /// and for a slice its position.
    fn subtitle(&self, id: ViewId) -> String {
        match id {
            ViewId::Volume => match &self.documents.compare {
                Some(c) if c.mode == CompareMode::B => format!("[B: {}]", c.b.name),
                Some(_) => format!("[A: {}]", self.documents.doc.name),
                None => String::new(),
            },
            ViewId::Slice(a) => {
                let mode_tag = match &self.documents.compare {
                    Some(c) => match c.mode {
                        CompareMode::A => format!("   [A: {}]", self.documents.doc.name),
                        CompareMode::B => format!("   [B: {}]", c.b.name),
                        CompareMode::Difference => "   [|A-B|]".to_string(),
                    },
                    None => String::new(),
                };
                let (shown, _) = shown(&self.documents.doc, self.documents.compare.as_ref());
                let n = shown.volume.dims().to_array()[a.index()];
                format!("slice {} / {}{mode_tag}", self.view.crosshair[a.index()], n)
            }
        }
    }

    /// Draw view `id` into `content`; a slice view returns its probe.
    fn draw_view(
        &mut self,
        ui: &mut egui::Ui,
        id: ViewId,
        content: egui::Rect,
        out: &mut Vec<Command>,
    ) -> Option<Probe> {
        let (shown, layer) = shown(&self.documents.doc, self.documents.compare.as_ref());
        match id {
            ViewId::Volume => {
                self.views.volume_view.show(
                    ui,
                    content,
                    shown,
                    &self.view,
                    &mut self.views.bridge,
                    &self.views.tables,
                    out,
                );
                None
            }
            ViewId::Slice(a) => {
                self.views.slices[a.index()].show(ui, content, shown, &self.view, layer, out)
            }
        }
    }
}

/// The document the views show and the comparison layered on the slices:
/// while comparing they show A, B or (slices) |A-B|.
fn shown<'a>(
    doc: &'a Document,
    compare: Option<&'a Comparison>,
) -> (&'a Document, Option<(&'a Document, &'a Comparison)>) {
    match compare {
        Some(c) if c.mode == CompareMode::B => (&c.b, Some((doc, c))),
        Some(c) => (doc, Some((doc, c))),
        None => (doc, None),
    }
}

/// Darken the views and say what dropping the hovered files does.
fn drop_overlay(ui: &egui::Ui, area: egui::Rect) {
    ui.painter()
        .rect_filled(area, 0.0, egui::Color32::from_black_alpha(160));
    ui.painter().text(
        area.center(),
        egui::Align2::CENTER_CENTER,
        "Drop to open (Shift: compare with it)",
        egui::FontId::proportional(28.0),
        egui::Color32::WHITE,
    );
}
