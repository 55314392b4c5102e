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
use crate::gui::probe::{fmt_value, probe, Probe};
use crate::session::slice::{self, Arrow, SliceParams};
pub use crate::session::slice_geometry::{
    axis_colour, effective_zoom, Geometry, Placement, NEAREST_ABOVE,
};
use crate::session::state::{Axis, Filter, SliceZoom, ViewState};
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
        let pl = Placement::new(&doc.volume, view, self.axis, rect);
        let nearest = view.filter == Filter::Nearest || pl.texel_pts >= NEAREST_ABOVE;
        self.update_texture(ui, doc, view, nearest, diff);

        let id = ui.scope_id().with(("slice-view", pl.axis.view_name()));
        let resp = ui.interact(rect, id, Sense::click_and_drag());
        let label = format!("{} slice view", pl.axis.view_name());
        resp.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, &label));

        let probe_here = resp
            .hover_pos()
            .and_then(|p| probe_point(&pl, p, doc, view, compare));
        pointer_input(ui, &resp, &pl, doc, view, compare, out);
        if resp.hovered() {
            self.hover_input(ui, &resp, rect, &pl, out);
        }
        self.draw(ui, rect, &pl, doc, view, diff);
        probe_here
    }

    /// Wheel, pinch and keys over the view: zoom about the pointer (pinch,
    /// +/−), step through slices (wheel, arrows, Page Up/Down), fit (0).
    fn hover_input(
        &mut self,
        ui: &egui::Ui,
        resp: &egui::Response,
        rect: Rect,
        pl: &Placement,
        out: &mut Vec<Command>,
    ) {
        let axis = pl.axis;
        let (zoom_delta, scroll, keys) = ui.input(|i| {
            let up = i.key_pressed(egui::Key::ArrowUp) || i.key_pressed(egui::Key::PageUp);
            let down = i.key_pressed(egui::Key::ArrowDown) || i.key_pressed(egui::Key::PageDown);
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
            let at = resp.hover_pos().unwrap_or(rect.center());
            let (tx, ty) = pl.geo.texel(at);
            let np = (pl.ppt * factor).clamp(0.05, 2000.0);
            let zoomed = Geometry {
                scale: Vec2::new(np * pl.asp.x, np * pl.asp.y),
                ..pl.geo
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

    /// Paint the view: the slice, the heat legend, texel values, arrows,
    /// the crosshair, the ruler, the orientation letters and captions.
    fn draw(
        &mut self,
        ui: &egui::Ui,
        rect: Rect,
        pl: &Placement,
        doc: &Document,
        view: &ViewState,
        diff: Option<&Comparison>,
    ) {
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, Color32::from_gray(18));
        self.draw_image(&painter, pl);
        if let Some(c) = diff {
            draw_heat_legend(&painter, rect, c);
        }
        if pl.texel_pts >= VALUES_ABOVE && diff.is_none() {
            self.draw_values(&painter, rect, &pl.geo, doc, view, pl.tex, [pl.w, pl.h]);
        }
        if view.arrows {
            self.draw_arrows(&painter, &pl.geo, doc, view, pl.texel_pts);
        }
        draw_crosshair(&painter, pl, view);
        super::ruler_overlay::draw(
            &painter,
            |x, y| pl.geo.screen(x, y),
            pl.axis,
            view.crosshair[pl.ai],
            view,
            doc,
        );
        draw_letters(&painter, rect, &pl.orient);
        draw_captions(
            &painter,
            rect,
            pl,
            view,
            doc.volume.dims().to_array(),
            diff.is_none(),
        );
    }

    /// The slice's texture, and the lines between tiles when tiled.
    fn draw_image(&self, painter: &egui::Painter, pl: &Placement) {
        let geo = &pl.geo;
        let img_rect = Rect::from_min_max(
            geo.screen(0.0, 0.0),
            geo.screen(pl.tex[0] as f32, pl.tex[1] as f32),
        );
        if let Some(t) = &self.texture {
            painter.image(
                t.id(),
                img_rect,
                Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
                Color32::WHITE,
            );
        }
        if pl.tiles > 1 {
            for i in 0..=pl.tiles {
                let x = geo.screen((i * pl.w) as f32, 0.0).x;
                let y = geo.screen(0.0, (i * pl.h) as f32).y;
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

/// The probe at screen point `p` (the texel under it, folded by the
/// address modes into one tile), with A, B and A − B while comparing.
fn probe_point(
    pl: &Placement,
    p: Pos2,
    doc: &Document,
    view: &ViewState,
    compare: Option<(&Document, &Comparison)>,
) -> Option<Probe> {
    let (w, h, ai) = (pl.w, pl.h, pl.ai);
    let (x, y) = pl.geo.texel(p);
    if x < 0.0 || y < 0.0 || x >= pl.tex[0] as f32 || y >= pl.tex[1] as f32 {
        return None;
    }
    let u = slice::fold(view.address[pl.pa], x as f64, w);
    let v = slice::fold(view.address[pl.pb], y as f64, h);
    let mut str_ = [0.0; 3];
    str_[pl.pa] = u / w as f64;
    str_[pl.pb] = v / h as f64;
    let dims = doc.volume.dims().to_array();
    str_[ai] = crate::volume::Grid::texel_centre(view.crosshair[ai], dims[ai]);
    let mut p = probe(&doc.volume, str_.map(|s| s.clamp(0.0, 1.0)))?;
    if let Some((a, c)) = compare {
        p.compare = Some(CompareProbe::at(&a.volume, &c.b.volume, p.ijk));
    }
    Some(p)
}

/// Pointer buttons on the view: Shift+drag rules, a click or left drag
/// moves the crosshair, a right or middle drag pans, a double click fits.
fn pointer_input(
    ui: &egui::Ui,
    resp: &egui::Response,
    pl: &Placement,
    doc: &Document,
    view: &ViewState,
    compare: Option<(&Document, &Comparison)>,
    out: &mut Vec<Command>,
) {
    let (axis, pa, pb) = (pl.axis, pl.pa, pl.pb);
    let ruling = super::ruler_overlay::drag(
        ui,
        resp,
        |p| pl.geo.texel(p),
        [pl.w, pl.h],
        axis,
        view.crosshair[pl.ai],
        view,
        out,
    );
    if !ruling && (resp.clicked() || resp.dragged_by(egui::PointerButton::Primary)) {
        let at = resp.interact_pointer_pos();
        if let Some(p) = at.and_then(|p| probe_point(pl, p, doc, view, compare)) {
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
                points_per_texel: pl.ppt,
                centre: {
                    let t = pl.geo.delta(d);
                    Some([pl.centre[0] - t.x, pl.centre[1] - t.y])
                },
            },
        ));
    }
    if resp.double_clicked() {
        out.push(Command::SetZoom(axis, SliceZoom::default()));
    }
}

/// The crosshair: the other two views' slices, each in its axis' colour.
fn draw_crosshair(painter: &egui::Painter, pl: &Placement, view: &ViewState) {
    let (geo, pa, pb) = (&pl.geo, pl.pa, pl.pb);
    let cx = geo.screen(view.crosshair[pa] as f32 + 0.5, 0.0).x;
    let cy = geo.screen(0.0, view.crosshair[pb] as f32 + 0.5).y;
    painter.line_segment(
        [
            Pos2::new(cx, geo.screen(0.0, 0.0).y),
            Pos2::new(cx, geo.screen(0.0, pl.h as f32).y),
        ],
        Stroke::new(1.0, axis_colour(pa).gamma_multiply(0.8)),
    );
    painter.line_segment(
        [
            Pos2::new(geo.screen(0.0, 0.0).x, cy),
            Pos2::new(geo.screen(pl.w as f32, 0.0).x, cy),
        ],
        Stroke::new(1.0, axis_colour(pb).gamma_multiply(0.8)),
    );
}

/// The window/level preset's name (lower right, when `preset_name`: not
/// in the difference view) and the slice index of the volume's `dims`
/// with the zoom (lower left).
fn draw_captions(
    painter: &egui::Painter,
    rect: Rect,
    pl: &Placement,
    view: &ViewState,
    dims: [u32; 3],
    preset_name: bool,
) {
    if preset_name {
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
    let ai = pl.ai;
    painter.text(
        rect.left_bottom() + Vec2::new(6.0, -4.0),
        Align2::LEFT_BOTTOM,
        format!(
            "{} = {} / {}   {:.0}%",
            names[ai],
            view.crosshair[ai],
            dims[ai],
            pl.texel_pts * 100.0
        ),
        FontId::monospace(11.0),
        axis_colour(ai),
    );
}
