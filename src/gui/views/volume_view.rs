//! The 3D view: orbit (left drag or arrow keys), pan (right/middle drag or
//! Shift+arrows), zoom (scroll or +/−), reset (R), views along ±X/±Y/±Z
//! (1–6), perspective/orthographic (P). While the camera moves the frame is
//! rendered with fewer slices at a lower resolution; once it has been still
//! for [`REFINE_AFTER_SECS`] it is rendered again at full quality.

use crate::gui::bridge::{Bridge, FrameInfo, FrameRequest};
use crate::gui::command::Command;
use crate::gui::document::Document;
use crate::gui::tf_worker::TfTables;
use crate::render::GpuContext;
use crate::session::camera::{AxisView, OrbitCamera};
use crate::session::state::ViewState;
use egui::{Color32, Pos2, Rect, Sense, Stroke, Vec2};
use glam::Vec3;
use std::time::{Duration, Instant};

/// Seconds without camera movement before the frame is refined.
pub const REFINE_AFTER_SECS: f32 = 0.25;

/// State of the 3D view between frames.
#[derive(Default)]
pub struct VolumeView {
    last_move: Option<Instant>,
    /// The last frame drawn.
    pub last_frame: Option<FrameInfo>,
    /// True when the last frame was drawn at reduced quality.
    pub reduced: bool,
    /// The ray debugger's trace of the pixel under the pointer, while the
    /// pointer rests over the view.
    pub ray: Option<super::ray_debugger::RayDebug>,
    /// The scene preview's GPU objects.
    pub scene: crate::gui::scene_preview::ScenePreview,
    /// The scene preview's last error over the lit surface.
    pub scene_error: Option<crate::scene::compare::SurfaceError>,
    /// The window clears to the panel fill, the view's background, so the
    /// view paints none under its image (see [`backdrop`]).
    pub backdrop: bool,
}

/// The image size and slice count for a view of `rect_px` pixels.
pub fn quality(
    rect_px: Vec2,
    max_res: u32,
    slices: u32,
    divisor: u32,
    reduced: bool,
) -> ([u32; 2], u32) {
    let longest = rect_px.x.max(rect_px.y).max(1.0);
    let scale = (max_res as f32 / longest).min(1.0);
    let d = if reduced { divisor.max(1) as f32 } else { 1.0 };
    let w = ((rect_px.x * scale / d).round() as u32).max(1);
    let h = ((rect_px.y * scale / d).round() as u32).max(1);
    let s = ((slices as f32 / d).round() as u32).max(8);
    ([w, h], s)
}

impl VolumeView {
    /// Draw the view, push camera commands.
    #[allow(clippy::too_many_arguments)]
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        rect: Rect,
        doc: &Document,
        view: &ViewState,
        bridge: &mut Bridge,
        tables: &TfTables,
        out: &mut Vec<Command>,
    ) {
        let id = ui.scope_id().with("volume-view");
        let resp = ui.interact(rect, id, Sense::click_and_drag());
        resp.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, "3D view"));
        let (cam, moved) = camera_input(ui, &resp, rect, doc, view, out);
        if moved && cam != view.camera {
            out.push(Command::Camera(cam));
            self.last_move = Some(Instant::now());
        }
        let reduced = self.reduced_quality(ui, &resp);
        let ppp = ui.ctx().pixels_per_point();
        let r = view.render;
        let (size, slices) = quality(
            rect.size() * ppp,
            r.resolution,
            r.slices,
            r.drag_divisor,
            reduced,
        );
        if view.scene.enabled {
            self.scene_frame(ui, rect, doc, view, bridge.gpu_context(), &cam, size);
            self.ray = None;
            return;
        }
        let req = FrameRequest {
            volume: &doc.volume,
            camera: cam,
            size,
            slices,
            tables,
            tf: &view.tf,
            channel: view.channel,
            filter: view.filter,
            address: view.address,
            settings: r,
            moving: reduced,
        };
        let painter = ui.painter_at(rect);
        backdrop(&painter, rect, self.backdrop);
        self.volume_frame(ui, &painter, rect, bridge, &req);
        if r.bounding_box {
            draw_box(&painter, rect, &cam, doc, view);
        }
        draw_triad(&painter, rect, &cam, doc);
        self.ray = ray_under_pointer(ui, &resp, rect, view.tf.range, bridge, &req);
    }

    /// Whether this frame is drawn at reduced quality: while dragging, and
    /// for [`REFINE_AFTER_SECS`] after the camera last moved, with a repaint
    /// asked for when that time is up so the still frame gets refined.
    fn reduced_quality(&self, ui: &egui::Ui, resp: &egui::Response) -> bool {
        let still_for = self
            .last_move
            .map_or(f32::MAX, |t| t.elapsed().as_secs_f32());
        let reduced = resp.dragged() || still_for < REFINE_AFTER_SECS;
        if reduced && !resp.dragged() {
            ui.ctx().request_repaint_after(Duration::from_secs_f32(
                REFINE_AFTER_SECS - still_for + 0.01,
            ));
        }
        reduced
    }

    /// Paint the renderer's frame for `req`, or, while the renderer is
    /// still being prepared, how long that has taken.
    fn volume_frame(
        &mut self,
        ui: &mut egui::Ui,
        painter: &egui::Painter,
        rect: Rect,
        bridge: &mut Bridge,
        req: &FrameRequest,
    ) {
        if let Some(info) = bridge.frame(ui.ctx(), req) {
            paint_image(painter, info.texture, rect);
            self.last_frame = Some(info);
            self.reduced = req.moving;
        } else if let Some(t) = bridge.preparing() {
            // A label, not painted text, so that screen readers (and the
            // GUI tests) find it.
            let text = format!("preparing the 3D view… {:.0} s", t.as_secs_f32());
            let at = Rect::from_center_size(rect.center(), egui::vec2(rect.width(), 40.0));
            ui.put(
                at,
                egui::Label::new(egui::RichText::new(text).color(Color32::from_gray(210))),
            );
        }
    }

    /// The scene preview in place of the volume: its image, the probe of
    /// both images under the pointer, and a line on its error against the
    /// reference (or why there is none).
    #[allow(clippy::too_many_arguments)]
    fn scene_frame(
        &mut self,
        ui: &mut egui::Ui,
        rect: Rect,
        doc: &Document,
        view: &ViewState,
        gpu: Option<&GpuContext>,
        cam: &OrbitCamera,
        size: [u32; 2],
    ) {
        let painter = ui.painter_at(rect);
        backdrop(&painter, rect, self.backdrop);
        let text = match gpu {
            Some(gpu) => match self
                .scene
                .frame(ui.ctx(), gpu, &doc.volume, &view.scene, cam, size)
            {
                Ok((tex, err)) => {
                    paint_image(&painter, tex, rect);
                    self.scene_error = err;
                    scene_error_text(err, &view.scene)
                }
                Err(e) => format!("scene: {e}"),
            },
            None => "scene: needs the GPU path".into(),
        };
        self.scene_probe(ui, rect, size);
        let label_rect = Rect::from_min_size(
            rect.min + Vec2::new(8.0, 24.0),
            Vec2::new(rect.width() - 16.0, 20.0),
        );
        ui.put(
            label_rect,
            egui::Label::new(egui::RichText::new(text).color(Color32::from_gray(220))),
        );
    }

    /// The probe of the preview: both images' values under the pointer, in
    /// a label along the view's bottom.
    fn scene_probe(&self, ui: &mut egui::Ui, rect: Rect, size: [u32; 2]) {
        let pointer = ui.input(|i| i.pointer.hover_pos());
        let Some(pos) = pointer.filter(|p| rect.contains(*p)) else {
            return;
        };
        if let Some(t) = self.scene.probe(pixel_at(rect, pos, size)) {
            let r = Rect::from_min_size(
                Pos2::new(rect.min.x + 8.0, rect.max.y - 28.0),
                Vec2::new(rect.width() - 16.0, 20.0),
            );
            ui.put(
                r,
                egui::Label::new(egui::RichText::new(t).color(Color32::from_gray(220))),
            );
        }
    }
}

/// The view's background, the panel fill. Where the window already clears
/// to it (`cleared`) nothing is painted: the image covers the whole view,
/// and a software rasterizer would shade every pixel of it twice, a third
/// of what a frame painted while dragging in the maximised view. The test
/// harness clears to transparent, so there it is painted.
fn backdrop(painter: &egui::Painter, rect: Rect, cleared: bool) {
    if !cleared {
        let fill = painter.ctx().global_style().visuals.panel_fill;
        painter.rect_filled(rect, 0.0, fill);
    }
}

/// Paint texture `tex` over the whole of `rect`.
fn paint_image(painter: &egui::Painter, tex: egui::TextureId, rect: Rect) {
    painter.image(
        tex,
        rect,
        Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
        Color32::WHITE,
    );
}

/// The image pixel under `pos` for an image of `size` pixels filling `rect`.
fn pixel_at(rect: Rect, pos: Pos2, size: [u32; 2]) -> [u32; 2] {
    let rel = (pos - rect.min) / rect.size();
    [
        ((rel.x * size[0] as f32) as u32).min(size[0].saturating_sub(1)),
        ((rel.y * size[1] as f32) as u32).min(size[1].saturating_sub(1)),
    ]
}

/// The scene preview's line on its error: what was compared with what and
/// how far apart they are, or that there is no analytic reference.
fn scene_error_text(
    err: Option<crate::scene::compare::SurfaceError>,
    scene: &crate::session::scene_state::SceneState,
) -> String {
    match err {
        Some(e) => format!(
            "scene: {} max {:.2} LSB, rms {:.3} LSB at ({}, {})",
            if scene.usage() == crate::scene::Use::Fog {
                "fog slabs vs reference integral"
            } else {
                "baked vs analytic"
            },
            e.max_lsb,
            e.rms_lsb,
            e.worst_pixel[0],
            e.worst_pixel[1]
        ),
        None => "scene: no analytic function to compare with (the file records no recipe: name one under Scene preview)".into(),
    }
}

/// The ray debugger: while the pointer rests over the view (no button
/// down), trace the ray of the pixel under it and show the trace, its
/// values against the transfer function's `domain`.
fn ray_under_pointer(
    ui: &egui::Ui,
    resp: &egui::Response,
    rect: Rect,
    domain: [f32; 2],
    bridge: &mut Bridge,
    req: &FrameRequest,
) -> Option<super::ray_debugger::RayDebug> {
    let pointer = resp.hover_pos().filter(|p| rect.contains(*p));
    let (Some(pos), false) = (
        pointer,
        resp.dragged() || ui.input(|i| i.pointer.any_down()),
    ) else {
        return None;
    };
    let pixel = pixel_at(rect, pos, req.size);
    let d = super::ray_debugger::RayDebug {
        pixel,
        trace: bridge.trace_ray(req, pixel),
        domain,
    };
    super::ray_debugger::show(ui.ctx(), rect, pos, &d);
    Some(d)
}

/// The camera after this frame's pointer and keys over the view, and
/// whether it moved. Ctrl+drag in the scene preview moves the volume's
/// placement instead (pushed to `out`), leaving the camera alone.
fn camera_input(
    ui: &egui::Ui,
    resp: &egui::Response,
    rect: Rect,
    doc: &Document,
    view: &ViewState,
    out: &mut Vec<Command>,
) -> (OrbitCamera, bool) {
    let mut cam = view.camera;
    let mut moved = camera_drag(ui, resp, rect, view, &mut cam, out);
    if resp.hovered() {
        moved |= camera_keys(ui, rect, doc, &mut cam);
    }
    if resp.double_clicked() {
        cam.reset_fitted(doc.box_half(), rect.width() / rect.height().max(1.0));
        moved = true;
    }
    (cam, moved)
}

/// Dragging: orbit with the left button, pan with the right or middle one
/// (or Shift+left); Ctrl+left in the scene preview moves the placement.
/// True when the camera moved.
fn camera_drag(
    ui: &egui::Ui,
    resp: &egui::Response,
    rect: Rect,
    view: &ViewState,
    cam: &mut OrbitCamera,
    out: &mut Vec<Command>,
) -> bool {
    let ctrl = ui.input(|i| i.modifiers.command);
    if view.scene.enabled && ctrl && resp.dragged_by(egui::PointerButton::Primary) {
        // Ctrl+drag in the scene preview moves the volume in the view
        // plane (the placement's translation), a point per pixel at the
        // target's depth.
        let d = resp.drag_delta();
        let (_, right, up) = cam.basis();
        let per_px = crate::gui::scene_preview::world_per_point(cam, rect.height());
        let shift = (right * d.x - up * d.y) * per_px;
        crate::gui::panels::edit_view(view, out, |v| {
            for (t, s) in v.scene.placement.translate.iter_mut().zip(shift.to_array()) {
                *t += s as f64;
            }
        });
        false
    } else if resp.dragged_by(egui::PointerButton::Primary) && !ui.input(|i| i.modifiers.shift) {
        let d = resp.drag_delta();
        cam.orbit(d.x, d.y);
        true
    } else if resp.dragged_by(egui::PointerButton::Secondary)
        || resp.dragged_by(egui::PointerButton::Middle)
        || resp.dragged_by(egui::PointerButton::Primary)
    {
        let d = resp.drag_delta();
        cam.pan(d.x, d.y, rect.height());
        true
    } else {
        false
    }
}

/// Wheel, pinch and keys over the view: arrows orbit (Shift+arrows pan),
/// scroll, pinch and +/− zoom, R resets, P toggles the projection and 1–6
/// look along ±X/±Y/±Z. True when the camera moved.
fn camera_keys(ui: &egui::Ui, rect: Rect, doc: &Document, cam: &mut OrbitCamera) -> bool {
    let mut moved = false;
    let (scroll, zoom, keys, shift) = ui.input(|i| {
        let k = |key| i.key_pressed(key);
        use egui::Key::*;
        (
            super::wheel_lines(i) * 40.0,
            i.zoom_delta(),
            [
                k(ArrowLeft),
                k(ArrowRight),
                k(ArrowUp),
                k(ArrowDown),
                k(Plus) || k(Equals),
                k(Minus),
                k(R),
                k(P),
                k(Num1),
                k(Num2),
                k(Num3),
                k(Num4),
                k(Num5),
                k(Num6),
            ],
            i.modifiers.shift,
        )
    });
    let step = 20.0;
    let dirs = [(-step, 0.0), (step, 0.0), (0.0, -step), (0.0, step)];
    for (on, (dx, dy)) in keys[..4].iter().zip(dirs) {
        if *on {
            if shift {
                cam.pan(dx, dy, rect.height());
            } else {
                cam.orbit(dx * 0.87, dy * 0.87);
            }
            moved = true;
        }
    }
    let mut factor = zoom * (1.0 + scroll * 0.002).clamp(0.5, 2.0);
    if keys[4] {
        factor *= 1.2;
    }
    if keys[5] {
        factor /= 1.2;
    }
    if (factor - 1.0).abs() > 1e-4 {
        cam.zoom(factor);
        moved = true;
    }
    if keys[6] {
        cam.reset_fitted(doc.box_half(), rect.width() / rect.height().max(1.0));
        moved = true;
    }
    if keys[7] {
        cam.perspective = !cam.perspective;
        moved = true;
    }
    for (i, v) in AxisView::ALL.iter().enumerate() {
        if keys[8 + i] {
            cam.look_along(*v);
            moved = true;
        }
    }
    moved
}

/// A small axes triad in the view's lower-left corner: the patient's R, A
/// and S directions for an anatomical volume (letters at the arrow tips),
/// the texture's s, t, r otherwise. Only the camera's rotation applies.
fn draw_triad(painter: &egui::Painter, rect: Rect, cam: &OrbitCamera, doc: &Document) {
    let view = cam.view_from_world();
    let g = &doc.volume.grid;
    // Display axes (see `crate::view::box_axes`): x toward the patient's
    // left, y superior, z anterior.
    let (dirs, names): ([Vec3; 3], [&str; 3]) = if g.frame.is_anatomical() {
        (
            [
                Vec3::new(-1.0, 0.0, 0.0),
                Vec3::new(0.0, 0.0, 1.0),
                Vec3::new(0.0, 1.0, 0.0),
            ],
            ["R", "A", "S"],
        )
    } else {
        let a = crate::view::box_axes(&doc.volume)
            .map(|c| Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32));
        (a, ["s", "t", "r"])
    };
    let origin = Pos2::new(rect.left() + 34.0, rect.bottom() - 34.0);
    let len = 24.0;
    for (axis, (d, name)) in dirs.iter().zip(names).enumerate() {
        let v = view.transform_vector3(*d);
        let tip = origin + egui::vec2(v.x, -v.y) * len;
        let colour = crate::gui::views::slice_view::axis_colour(axis);
        painter.line_segment([origin, tip], Stroke::new(2.0, colour));
        painter.text(
            origin + egui::vec2(v.x, -v.y) * (len + 8.0),
            egui::Align2::CENTER_CENTER,
            name,
            egui::FontId::proportional(12.0),
            colour,
        );
    }
}

/// Segments each box edge is cut into for the iso-surface's occlusion.
const EDGE_SEGMENTS: usize = 24;

/// Draw the volume's bounding box, each edge coloured by its axis. In iso
/// mode the parts of edges behind the surface are left out, as a depth
/// test would (see [`super::box_occlusion`]).
fn draw_box(
    painter: &egui::Painter,
    rect: Rect,
    cam: &OrbitCamera,
    doc: &Document,
    view: &ViewState,
) {
    let ext = doc.volume.grid.extent();
    let m = ext.iter().cloned().fold(f64::MIN_POSITIVE, f64::max);
    let half = Vec3::new(ext[0] as f32, ext[1] as f32, ext[2] as f32) / (2.0 * m as f32);
    let clip_from_world =
        cam.clip_from_view(rect.width() / rect.height().max(1.0)) * cam.view_from_world();
    // The box turned as the renderer shows it (its axes in the world).
    let axes = crate::view::box_axes(&doc.volume)
        .map(|c| Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32));
    let world_from_box = glam::Mat3::from_cols(axes[0], axes[1], axes[2]);
    let occluder = (view.render.mode == crate::render::RenderMode::Iso)
        .then(|| {
            super::box_occlusion::Occluder::new(
                &doc.volume,
                crate::session::headless::channel_mode(&doc.volume, view.channel),
                view.render.mode_params.iso,
                half,
                world_from_box,
            )
        })
        .flatten();
    let project = |c: Vec3| -> Option<Pos2> {
        let p = clip_from_world * (world_from_box * (c * half)).extend(1.0);
        (p.w > 1e-4).then(|| {
            let ndc = p.truncate() / p.w;
            Pos2::new(
                rect.center().x + ndc.x * rect.width() * 0.5,
                rect.center().y - ndc.y * rect.height() * 0.5,
            )
        })
    };
    for axis in 0..3 {
        let colour = crate::gui::views::slice_view::axis_colour(axis).gamma_multiply(0.7);
        for a in [-1.0f32, 1.0] {
            for b in [-1.0f32, 1.0] {
                let (mut p, mut q) = (Vec3::ZERO, Vec3::ZERO);
                let (o1, o2) = ((axis + 1) % 3, (axis + 2) % 3);
                p[axis] = -1.0;
                q[axis] = 1.0;
                p[o1] = a;
                q[o1] = a;
                p[o2] = b;
                q[o2] = b;
                let pieces = if occluder.is_some() { EDGE_SEGMENTS } else { 1 };
                for i in 0..pieces {
                    let (s0, s1) = (i as f32 / pieces as f32, (i + 1) as f32 / pieces as f32);
                    let (u, w) = (p.lerp(q, s0), p.lerp(q, s1));
                    if let Some(o) = &occluder {
                        let mid = world_from_box * (u.lerp(w, 0.5) * half);
                        if o.hides(cam, mid) {
                            continue;
                        }
                    }
                    if let (Some(u), Some(w)) = (project(u), project(w)) {
                        painter.line_segment([u, w], Stroke::new(1.0, colour));
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reduced_quality_divides_size_and_slices() {
        let (s, n) = quality(Vec2::new(1024.0, 512.0), 512, 128, 2, false);
        assert_eq!((s, n), ([512, 256], 128));
        let (s, n) = quality(Vec2::new(1024.0, 512.0), 512, 128, 2, true);
        assert_eq!((s, n), ([256, 128], 64));
        let (s, _) = quality(Vec2::new(300.0, 200.0), 512, 128, 2, false);
        assert_eq!(s, [300, 200]);
    }
}
