//! One orthogonal slice view (XY, XZ or YZ): the slice through the
//! crosshair, zoom and pan, nearest-neighbour texels with their values
//! printed when zoomed far in, the crosshair of the other two views, arrows
//! for vector volumes, and the probe under the pointer. While comparing, the
//! probe also reads A, B and A − B, and the difference mode draws |A − B| as
//! a heat map with its scale.

use super::slice_overlay::{draw_heat_legend, draw_letters, tile_image};
use crate::gui::command::Command;
use crate::gui::compare::{heat_slice, CompareMode, CompareProbe, Comparison};
use crate::gui::document::Document;
use crate::gui::orientation;
use crate::gui::probe::{fmt_value, probe, Probe};
use crate::gui::slice::{self, Arrow, SliceParams};
use crate::gui::state::{Axis, Filter, SliceZoom, ViewState};
use crate::session::slice_geometry::aspect;
pub use crate::session::slice_geometry::{axis_colour, effective_zoom, Geometry, NEAREST_ABOVE};
use egui::{
    Align2, Color32, ColorImage, FontId, Pos2, Rect, Sense, Stroke, TextureHandle, TextureOptions,
    Vec2,
};

/// Points per texel above which texel values are printed.
pub const VALUES_ABOVE: f32 = 44.0;

/// A slice view and what it caches.
pub struct SliceView {
    /// Its normal.
    pub axis: Axis,
    texture: Option<TextureHandle>,
    image: Option<ColorImage>,
    /// (volume or difference-magnitude address, params, nearest, difference).
    key: Option<(usize, SliceParams, bool, bool)>,
    arrows: Option<((usize, u32, u32), Vec<Arrow>)>,
    scroll_acc: f32,
}

impl SliceView {
    /// A view with this normal.
    pub fn new(axis: Axis) -> Self {
        Self {
            axis,
            texture: None,
            image: None,
            key: None,
            arrows: None,
            scroll_acc: 0.0,
        }
    }

    /// The slice index of the image last drawn.
    pub fn shown_index(&self) -> Option<u32> {
        self.key.as_ref().map(|(_, p, _, _)| p.index)
    }

    /// The image last drawn (one texel per pixel, all tiles).
    pub fn image(&self) -> Option<&ColorImage> {
        self.image.as_ref()
    }

    /// Forget cached images (after the volume changed in place).
    pub fn invalidate(&mut self) {
        self.key = None;
        self.arrows = None;
    }

    /// Parameters of the slice shown for `view`.
    pub fn params(&self, view: &ViewState) -> SliceParams {
        SliceParams::of(view, self.axis)
    }

    fn update_texture(
        &mut self,
        ui: &egui::Ui,
        doc: &Document,
        view: &ViewState,
        nearest: bool,
        diff: Option<&Comparison>,
    ) {
        let params = self.params(view);
        let id = match diff {
            Some(c) => std::sync::Arc::as_ptr(&c.magnitude) as usize,
            None => std::sync::Arc::as_ptr(&doc.volume) as usize,
        };
        let key = (id, params.clone(), nearest, diff.is_some());
        if self.key.as_ref() == Some(&key) && self.texture.is_some() {
            return;
        }
        let img = match diff {
            Some(c) => tile_image(
                heat_slice(
                    &c.magnitude,
                    doc.volume.dims().to_array(),
                    self.axis,
                    params.index,
                    c.max,
                ),
                &params,
            ),
            None => {
                let img = slice::render_slice(&doc.volume, &params);
                ColorImage::new(img.size, img.pixels)
            }
        };
        let opts = if nearest {
            TextureOptions::NEAREST
        } else {
            TextureOptions::LINEAR
        };
        match &mut self.texture {
            Some(t) => t.set(img.clone(), opts),
            None => {
                self.texture = Some(ui.ctx().load_texture(
                    format!("volscope-slice-{}", self.axis.view_name()),
                    img.clone(),
                    opts,
                ))
            }
        }
        self.image = Some(img);
        self.key = Some(key);
    }

    /// Draw the view in `rect`, push commands, and return the probe under
    /// the pointer. `doc` is the volume shown; `compare` is A and the
    /// comparison while one is loaded.
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        rect: Rect,
        doc: &Document,
        view: &ViewState,
        compare: Option<(&Document, &Comparison)>,
        out: &mut Vec<Command>,
    ) -> Option<Probe> {
        let diff = compare
            .map(|(_, c)| c)
            .filter(|c| c.mode == CompareMode::Difference);
        let axis = self.axis;
        let ai = axis.index();
        let (pa, pb) = axis.plane();
        let vol = &doc.volume;
        let dims = vol.dims().to_array();
        let (w, h) = slice::slice_size(vol, axis);
        let tiles = view.tiles.clamp(1, 8);
        let tex = [w * tiles, h * tiles];
        let asp = aspect(&doc.volume, axis);
        let zoom = view.zoom[ai];
        let (ppt, centre) = effective_zoom(&zoom, rect, tex, asp);
        let orient = orientation::of(&vol.grid, axis, view.convention);
        let geo = Geometry::oriented(
            rect.center(),
            centre,
            Vec2::new(ppt * asp.x, ppt * asp.y),
            &orient,
        );
        let texel_pts = geo.scale.x.min(geo.scale.y);
        let nearest = view.filter == Filter::Nearest || texel_pts >= NEAREST_ABOVE;
        self.update_texture(ui, doc, view, nearest, diff);

        let id = ui.scope_id().with(("slice-view", axis.view_name()));
        let resp = ui.interact(rect, id, Sense::click_and_drag());
        let label = format!("{} slice view", axis.view_name());
        resp.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, &label));

        // Input.
        let hover = resp.hover_pos();
        let slice_index = view.crosshair[ai];
        let probe_at = |p: Pos2| -> Option<Probe> {
            let (x, y) = geo.texel(p);
            if x < 0.0 || y < 0.0 || x >= tex[0] as f32 || y >= tex[1] as f32 {
                return None;
            }
            let u = slice::fold(view.address[pa], x as f64, w);
            let v = slice::fold(view.address[pb], y as f64, h);
            let mut str_ = [0.0; 3];
            str_[pa] = u / w as f64;
            str_[pb] = v / h as f64;
            str_[ai] = crate::volume::Grid::texel_centre(slice_index, dims[ai]);
            let mut p = probe(vol, str_.map(|s| s.clamp(0.0, 1.0)))?;
            if let Some((a, c)) = compare {
                p.compare = Some(CompareProbe::at(&a.volume, &c.b.volume, p.ijk));
            }
            Some(p)
        };
        let probe_here = hover.and_then(probe_at);
        let ruling = super::ruler_overlay::drag(
            ui,
            &resp,
            |p| geo.texel(p),
            [w, h],
            axis,
            slice_index,
            view,
            out,
        );
        if !ruling && (resp.clicked() || resp.dragged_by(egui::PointerButton::Primary)) {
            if let Some(p) = resp.interact_pointer_pos().and_then(probe_at) {
                let mut c = view.crosshair;
                c[pa] = p.ijk[pa];
                c[pb] = p.ijk[pb];
                if c != view.crosshair {
                    out.push(Command::SetCrosshair(c));
                }
            }
        }
        if resp.dragged_by(egui::PointerButton::Secondary)
            || resp.dragged_by(egui::PointerButton::Middle)
        {
            let d = resp.drag_delta();
            out.push(Command::SetZoom(
                axis,
                SliceZoom {
                    points_per_texel: ppt,
                    centre: {
                        let t = geo.delta(d);
                        Some([centre[0] - t.x, centre[1] - t.y])
                    },
                },
            ));
        }
        if resp.double_clicked() {
            out.push(Command::SetZoom(axis, SliceZoom::default()));
        }
        if resp.hovered() {
            let (zoom_delta, scroll, keys) = ui.input(|i| {
                let up = i.key_pressed(egui::Key::ArrowUp) || i.key_pressed(egui::Key::PageUp);
                let down =
                    i.key_pressed(egui::Key::ArrowDown) || i.key_pressed(egui::Key::PageDown);
                let zin = i.key_pressed(egui::Key::Plus) || i.key_pressed(egui::Key::Equals);
                let zout = i.key_pressed(egui::Key::Minus);
                let fit = i.key_pressed(egui::Key::Num0);
                (
                    i.zoom_delta(),
                    super::wheel_lines(i),
                    (up, down, zin, zout, fit),
                )
            });
            let (up, down, zin, zout, fit) = keys;
            let factor = zoom_delta * if zin { 1.25 } else { 1.0 } * if zout { 0.8 } else { 1.0 };
            if (factor - 1.0).abs() > 1e-4 {
                let at = hover.unwrap_or(rect.center());
                let (tx, ty) = geo.texel(at);
                let np = (ppt * factor).clamp(0.05, 2000.0);
                let zoomed = Geometry {
                    scale: Vec2::new(np * asp.x, np * asp.y),
                    ..geo
                };
                let off = zoomed.delta(at - rect.center());
                out.push(Command::SetZoom(
                    axis,
                    SliceZoom {
                        points_per_texel: np,
                        centre: Some([tx - off.x, ty - off.y]),
                    },
                ));
            } else if scroll != 0.0 {
                // Wheel down (content moving up) goes to the next slice.
                self.scroll_acc += scroll;
                let steps = self.scroll_acc.trunc();
                if steps != 0.0 {
                    self.scroll_acc -= steps;
                    out.push(Command::StepSlice(axis, steps as i32));
                }
            }
            if up {
                out.push(Command::StepSlice(axis, 1));
            }
            if down {
                out.push(Command::StepSlice(axis, -1));
            }
            if fit {
                out.push(Command::SetZoom(axis, SliceZoom::default()));
            }
        }

        // Drawing.
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, Color32::from_gray(18));
        let img_rect = Rect::from_min_max(
            geo.screen(0.0, 0.0),
            geo.screen(tex[0] as f32, tex[1] as f32),
        );
        if let Some(t) = &self.texture {
            painter.image(
                t.id(),
                img_rect,
                Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
                Color32::WHITE,
            );
        }
        if tiles > 1 {
            for i in 0..=tiles {
                let x = geo.screen((i * w) as f32, 0.0).x;
                let y = geo.screen(0.0, (i * h) as f32).y;
                let s = Stroke::new(1.0, Color32::from_white_alpha(40));
                painter.line_segment(
                    [
                        Pos2::new(x, img_rect.top()),
                        Pos2::new(x, img_rect.bottom()),
                    ],
                    s,
                );
                painter.line_segment(
                    [
                        Pos2::new(img_rect.left(), y),
                        Pos2::new(img_rect.right(), y),
                    ],
                    s,
                );
            }
        }
        if let Some(c) = diff {
            draw_heat_legend(&painter, rect, c);
        }
        if texel_pts >= VALUES_ABOVE && diff.is_none() {
            self.draw_values(&painter, rect, &geo, doc, view, tex, [w, h]);
        }
        if view.arrows {
            self.draw_arrows(&painter, &geo, doc, view, texel_pts);
        }
        // Crosshair: the other two views' slices.
        let cx = geo.screen(view.crosshair[pa] as f32 + 0.5, 0.0).x;
        let cy = geo.screen(0.0, view.crosshair[pb] as f32 + 0.5).y;
        painter.line_segment(
            [
                Pos2::new(cx, geo.screen(0.0, 0.0).y),
                Pos2::new(cx, geo.screen(0.0, h as f32).y),
            ],
            Stroke::new(1.0, axis_colour(pa).gamma_multiply(0.8)),
        );
        painter.line_segment(
            [
                Pos2::new(geo.screen(0.0, 0.0).x, cy),
                Pos2::new(geo.screen(w as f32, 0.0).x, cy),
            ],
            Stroke::new(1.0, axis_colour(pb).gamma_multiply(0.8)),
        );
        super::ruler_overlay::draw(
            &painter,
            |x, y| geo.screen(x, y),
            axis,
            view.crosshair[ai],
            view,
            doc,
        );
        draw_letters(&painter, rect, &orient);
        if diff.is_none() {
            if let Some(wl) = crate::gui::wl_presets::label(&view.mapping) {
                painter.text(
                    rect.right_bottom() + Vec2::new(-6.0, -4.0),
                    Align2::RIGHT_BOTTOM,
                    wl,
                    FontId::monospace(11.0),
                    Color32::from_gray(200),
                );
            }
        }
        let names = ["x", "y", "z"];
        painter.text(
            rect.left_bottom() + Vec2::new(6.0, -4.0),
            Align2::LEFT_BOTTOM,
            format!(
                "{} = {} / {}   {:.0}%",
                names[ai],
                view.crosshair[ai],
                dims[ai],
                texel_pts * 100.0
            ),
            FontId::monospace(11.0),
            axis_colour(ai),
        );
        probe_here
    }

    #[allow(clippy::too_many_arguments)]
    fn draw_values(
        &self,
        painter: &egui::Painter,
        rect: Rect,
        geo: &Geometry,
        doc: &Document,
        view: &ViewState,
        tex: [u32; 2],
        wh: [u32; 2],
    ) {
        let (xa, ya) = geo.texel(rect.min);
        let (xb, yb) = geo.texel(rect.max);
        let (x0, x1, y0, y1) = (xa.min(xb), xa.max(xb), ya.min(yb), ya.max(yb));
        let xs = (x0.floor().max(0.0) as u32)..(x1.ceil().min(tex[0] as f32) as u32);
        let ys = (y0.floor().max(0.0) as u32)..(y1.ceil().min(tex[1] as f32) as u32);
        if xs.len() * ys.len() > 2000 {
            return;
        }
        let (pa, pb) = self.axis.plane();
        let vol = &doc.volume;
        let chans: Vec<u8> = match view.channel.single() {
            Some(c) if c < vol.channels => vec![c],
            _ => (0..vol.channels).collect(),
        };
        let size = (geo.scale.x.min(geo.scale.y) / (chans.len() as f32 + 2.5)).clamp(7.0, 14.0);
        for y in ys {
            for x in xs.clone() {
                let u = view.address[pa].apply(x as i64, wh[0]);
                let v = view.address[pb].apply(y as i64, wh[1]);
                let ijk = slice::voxel_of(self.axis, view.crosshair[self.axis.index()], u, v);
                let vals = slice::voxel_values(vol, ijk);
                let bright = self
                    .image
                    .as_ref()
                    .and_then(|im| im.pixels.get((y * tex[0] + x) as usize))
                    .is_some_and(|p| {
                        0.299 * p.r() as f32 + 0.587 * p.g() as f32 + 0.114 * p.b() as f32 > 140.0
                    });
                let col = if bright {
                    Color32::BLACK
                } else {
                    Color32::WHITE
                };
                let text: Vec<String> =
                    chans.iter().map(|&c| fmt_value(vals[c as usize])).collect();
                painter.text(
                    geo.screen(x as f32 + 0.5, y as f32 + 0.5),
                    Align2::CENTER_CENTER,
                    text.join("\n"),
                    FontId::monospace(size),
                    col,
                );
            }
        }
    }

    fn draw_arrows(
        &mut self,
        painter: &egui::Painter,
        geo: &Geometry,
        doc: &Document,
        view: &ViewState,
        texel_pts: f32,
    ) {
        let step = (18.0 / texel_pts).ceil().max(1.0) as u32;
        let index = view.crosshair[self.axis.index()];
        let key = (std::sync::Arc::as_ptr(&doc.volume) as usize, index, step);
        if self.arrows.as_ref().map(|(k, _)| *k) != Some(key) {
            match slice::arrows(&doc.volume, self.axis, index, step) {
                Some(a) => self.arrows = Some((key, a)),
                None => {
                    self.arrows = None;
                    return;
                }
            }
        }
        let Some((_, arrows)) = &self.arrows else {
            return;
        };
        let len = step as f32 * 0.45;
        let stroke = Stroke::new(1.2, Color32::from_rgb(255, 220, 60));
        for a in arrows {
            let o = geo.screen(a.at[0], a.at[1]);
            let v = Vec2::new(
                a.dir[0] * len * geo.scale.x,
                a.dir[1] * len * geo.scale.y * geo.sign(),
            );
            painter.arrow(o, v, stroke);
        }
    }
}
