//! The transfer-function editor: the volume's histogram (linear or log)
//! with the opacity curve and its control points over it (egui_plot), and
//! below it a colour bar with the colour stops (Painter).
//!
//! Opacity points: drag to move, click empty space to add, right-click to
//! delete. Colour stops: drag along the bar, click the bar to add,
//! right-click to delete, click a stop to select it and pick its colour.
//! The editor returns an edited copy; the app applies it.

use super::document::Histogram;
use crate::session::tf_model::{PointKind, TransferFunction};
use egui::{Color32, Pos2, Rect, Sense, Stroke, StrokeKind, Vec2};
use egui_plot::{Bar, BarChart, Line, MarkerShape, Plot, PlotPoint, PlotPoints, Points};

/// Screen distance within which a control point is picked.
pub const PICK_RADIUS: f32 = 9.0;

/// Editor state between frames.
#[derive(Debug, Default)]
pub struct TfEditor {
    drag: Option<(PointKind, usize)>,
    /// The selected point, edited with the widgets below the plot.
    pub selected: Option<(PointKind, usize)>,
    /// Screen rect of the plot in the last frame (tests aim at it).
    pub plot_rect: Option<Rect>,
    /// Screen rect of the colour bar in the last frame.
    pub bar_rect: Option<Rect>,
}

fn to_colour(c: [f32; 4]) -> Color32 {
    Color32::from_rgb(
        (c[0].clamp(0.0, 1.0) * 255.0) as u8,
        (c[1].clamp(0.0, 1.0) * 255.0) as u8,
        (c[2].clamp(0.0, 1.0) * 255.0) as u8,
    )
}

impl TfEditor {
    /// Show the editor; returns the edited transfer function if it changed.
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        tf: &TransferFunction,
        hist: Option<&Histogram>,
        log_scale: bool,
    ) -> Option<TransferFunction> {
        let mut edited = tf.clone();
        let [lo, hi] = tf.range;
        let span = (hi - lo).max(f32::EPSILON);
        let norm_x = |v: f64| ((v as f32 - lo) / span).clamp(0.0, 1.0);
        let (r, pointer, nearest, pressed_on) =
            self.opacity_plot(ui, tf, histogram_bars(hist, log_scale));
        self.plot_rect = Some(r.rect);
        r.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, "Opacity curve"));
        let r = r.on_hover_text(
            "Opacity over the histogram. Drag a point to move it, click empty space to add one, right-click a point to delete it.",
        );
        let at = pointer.map(|p| (norm_x(p.x), p.y as f32));
        self.point_edits(&r, PointKind::Opacity, pressed_on, nearest, at, &mut edited);

        self.colour_bar(ui, &mut edited);
        self.selected_point(ui, &mut edited);
        (edited != *tf).then_some(edited)
    }

    /// The plot: the histogram `bars`, the opacity curve (held flat to the
    /// range's ends) and its points, the selected one ringed. Returns the
    /// plot's response, the pointer in plot coordinates, the point under
    /// the pointer and the point where the button went down.
    fn opacity_plot(
        &self,
        ui: &mut egui::Ui,
        tf: &TransferFunction,
        bars: Vec<Bar>,
    ) -> (
        egui::Response,
        Option<PlotPoint>,
        Option<usize>,
        Option<usize>,
    ) {
        let [lo, hi] = tf.range;
        let span = (hi - lo).max(f32::EPSILON);
        let data_x = |x: f32| (lo + x * span) as f64;
        let curve: Vec<[f64; 2]> = tf
            .opacity
            .iter()
            .map(|p| [data_x(p.x), p.a as f64])
            .collect();
        let mut line_pts = curve.clone();
        if let (Some(f), Some(l)) = (curve.first(), curve.last()) {
            line_pts.insert(0, [lo as f64, f[1]]);
            line_pts.push([hi as f64, l[1]]);
        }
        let sel_pt: Vec<[f64; 2]> = match self.selected {
            Some((PointKind::Opacity, i)) => curve.get(i).copied().into_iter().collect(),
            _ => Vec::new(),
        };
        let plot = Plot::new("tf-plot")
            .height(130.0)
            .allow_drag(false)
            .allow_zoom(false)
            .allow_scroll(false)
            .allow_boxed_zoom(false)
            .allow_double_click_reset(false)
            .show_x(true)
            .show_y(true)
            .y_axis_min_width(2.0);
        plot.show(ui, |pui| {
            pui.set_plot_bounds_x(lo as f64..=hi as f64);
            pui.set_plot_bounds_y(0.0..=1.05);
            plot_items(pui, bars, line_pts, &curve, sel_pt);
            let r = pui.response().clone();
            let pointer = pui.pointer_coordinate();
            let pick = |p: Pos2| {
                curve
                    .iter()
                    .enumerate()
                    .map(|(i, c)| {
                        (
                            i,
                            pui.screen_from_plot(PlotPoint::new(c[0], c[1])).distance(p),
                        )
                    })
                    .filter(|(_, d)| *d <= PICK_RADIUS)
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .map(|(i, _)| i)
            };
            let nearest = r.hover_pos().or(r.interact_pointer_pos()).and_then(pick);
            // A drag picks the point where the button went down.
            let pressed_on = pui.ctx().input(|i| i.pointer.press_origin()).and_then(pick);
            (r, pointer, nearest, pressed_on)
        })
        .inner
    }

    /// Pointer edits of one kind of point on its widget `r`: a drag that
    /// starts on a point (`pressed_on`) selects and moves it, a click
    /// selects the point under the pointer (`nearest`) or adds one in empty
    /// space, a right-click deletes the point under the pointer. `at` is
    /// the pointer as the point's (x in 0..1, y).
    fn point_edits(
        &mut self,
        r: &egui::Response,
        kind: PointKind,
        pressed_on: Option<usize>,
        nearest: Option<usize>,
        at: Option<(f32, f32)>,
        tf: &mut TransferFunction,
    ) {
        if r.drag_started() {
            self.drag = pressed_on.map(|i| (kind, i));
            if let Some(d) = self.drag {
                self.selected = Some(d);
            }
        }
        if let (Some((k, i)), Some((x, y))) = (self.drag, at) {
            if k == kind && r.dragged() {
                tf.move_point(kind, i, x, y);
            }
        }
        if r.drag_stopped() {
            self.drag = None;
        }
        if r.clicked() {
            self.selected = nearest.map(|i| (kind, i));
            if let (None, Some((x, y))) = (nearest, at) {
                let i = tf.add(kind, x, y);
                self.selected = Some((kind, i));
            }
        }
        if r.secondary_clicked() {
            if let Some(i) = nearest {
                tf.delete(kind, i);
                self.selected = None;
            }
        }
    }

    fn colour_bar(&mut self, ui: &mut egui::Ui, tf: &mut TransferFunction) {
        let width = ui.available_width();
        let (rect, r) = ui.allocate_exact_size(Vec2::new(width, 26.0), Sense::click_and_drag());
        self.bar_rect = Some(rect);
        r.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, "Colour bar"));
        let r = r.on_hover_text(
            "Colour stops. Drag a stop to move it, click the bar to add one, right-click to delete, click a stop to pick its colour.",
        );
        let bar = Rect::from_min_max(rect.min, Pos2::new(rect.max.x, rect.max.y - 8.0));
        let xs: Vec<f32> = tf
            .colour
            .iter()
            .map(|s| bar.left() + s.x * bar.width())
            .collect();
        self.paint_colour_bar(&ui.painter_at(rect), bar, tf, &xs);
        let pos = r.interact_pointer_pos().or(r.hover_pos());
        let nearest = pos.and_then(|p| stop_near(&xs, p.x));
        let origin = ui.input(|i| i.pointer.press_origin());
        let pressed_on = origin.and_then(|p| stop_near(&xs, p.x));
        let at = pos.map(|p| {
            let x = ((p.x - bar.left()) / bar.width().max(1.0)).clamp(0.0, 1.0);
            (x, 0.0)
        });
        self.point_edits(&r, PointKind::Colour, pressed_on, nearest, at, tf);
    }

    /// The colour bar: the transfer function's colour across `bar`, and
    /// below it a triangle per stop (at screen x `xs`), the selected one
    /// outlined in orange.
    fn paint_colour_bar(
        &self,
        painter: &egui::Painter,
        bar: Rect,
        tf: &TransferFunction,
        xs: &[f32],
    ) {
        let n = (bar.width() as usize).clamp(2, 512);
        for i in 0..n {
            let x0 = bar.left() + bar.width() * i as f32 / n as f32;
            let x1 = bar.left() + bar.width() * (i + 1) as f32 / n as f32;
            let c = tf.eval((i as f32 + 0.5) / n as f32);
            painter.rect_filled(
                Rect::from_min_max(Pos2::new(x0, bar.top()), Pos2::new(x1 + 0.5, bar.bottom())),
                0.0,
                to_colour(c),
            );
        }
        painter.rect_stroke(
            bar,
            0.0,
            Stroke::new(1.0, Color32::from_gray(90)),
            StrokeKind::Inside,
        );
        for (i, &x) in xs.iter().enumerate() {
            let sel = self.selected == Some((PointKind::Colour, i));
            let tip = Pos2::new(x, bar.bottom());
            let pts = vec![tip, tip + Vec2::new(-5.0, 8.0), tip + Vec2::new(5.0, 8.0)];
            painter.add(egui::Shape::convex_polygon(
                pts,
                to_colour(tf.eval(tf.colour[i].x)),
                Stroke::new(
                    if sel { 2.0 } else { 1.0 },
                    if sel {
                        Color32::from_rgb(255, 120, 40)
                    } else {
                        Color32::WHITE
                    },
                ),
            ));
        }
    }

    fn selected_point(&mut self, ui: &mut egui::Ui, tf: &mut TransferFunction) {
        let Some((kind, i)) = self.selected else {
            ui.weak("Click a point to edit it.");
            return;
        };
        let [lo, hi] = tf.range;
        let span = (hi - lo).max(f32::EPSILON);
        ui.horizontal(|ui| match kind {
            PointKind::Opacity => {
                let Some(p) = tf.opacity.get(i).copied() else {
                    self.selected = None;
                    return;
                };
                let mut v = lo + p.x * span;
                let mut a = p.a;
                let l = ui.label("Value");
                let c1 = ui
                    .add(
                        egui::DragValue::new(&mut v)
                            .speed(span / 200.0)
                            .range(lo..=hi),
                    )
                    .labelled_by(l.id)
                    .on_hover_text("Data value of the selected opacity point")
                    .changed();
                let l = ui.label("Opacity");
                let c2 = ui
                    .add(egui::DragValue::new(&mut a).speed(0.005).range(0.0..=1.0))
                    .labelled_by(l.id)
                    .on_hover_text("Opacity per slice at the reference spacing")
                    .changed();
                if c1 || c2 {
                    tf.move_point(kind, i, (v - lo) / span, a);
                }
                if ui
                    .button("Delete point")
                    .on_hover_text("Remove the selected point (the last one stays)")
                    .clicked()
                {
                    tf.delete(kind, i);
                    self.selected = None;
                }
            }
            PointKind::Colour => {
                let Some(p) = tf.colour.get(i).copied() else {
                    self.selected = None;
                    return;
                };
                let mut v = lo + p.x * span;
                let l = ui.label("Value");
                if ui
                    .add(
                        egui::DragValue::new(&mut v)
                            .speed(span / 200.0)
                            .range(lo..=hi),
                    )
                    .labelled_by(l.id)
                    .on_hover_text("Data value of the selected colour stop")
                    .changed()
                {
                    tf.move_point(kind, i, (v - lo) / span, 0.0);
                }
                let mut rgb = p.rgb;
                let l = ui.label("Colour");
                if ui
                    .color_edit_button_rgb(&mut rgb)
                    .labelled_by(l.id)
                    .on_hover_text("Colour of the selected stop")
                    .changed()
                {
                    tf.set_colour(i, rgb);
                }
                if ui
                    .button("Delete stop")
                    .on_hover_text("Remove the selected colour stop (the last one stays)")
                    .clicked()
                {
                    tf.delete(kind, i);
                    self.selected = None;
                }
            }
        });
    }
}

/// The histogram as bars over its data range, heights scaled to the
/// tallest (on a log scale when `log_scale`); none without a histogram.
fn histogram_bars(hist: Option<&Histogram>, log_scale: bool) -> Vec<Bar> {
    hist.map(|h| {
        let max = h.counts.iter().copied().max().unwrap_or(1).max(1) as f64;
        let w = (h.hi - h.lo) as f64 / h.counts.len().max(1) as f64;
        h.counts
            .iter()
            .enumerate()
            .map(|(i, &c)| {
                let y = if log_scale {
                    (1.0 + c as f64).ln() / (1.0 + max).ln()
                } else {
                    c as f64 / max
                };
                Bar::new(h.lo as f64 + (i as f64 + 0.5) * w, y).width(w)
            })
            .collect()
    })
    .unwrap_or_default()
}

/// What the plot draws: the histogram, the opacity line, its points and
/// the selected point's ring (`sel_pt`, empty when none is selected).
fn plot_items(
    pui: &mut egui_plot::PlotUi,
    bars: Vec<Bar>,
    line_pts: Vec<[f64; 2]>,
    curve: &[[f64; 2]],
    sel_pt: Vec<[f64; 2]>,
) {
    pui.bar_chart(
        BarChart::new("histogram", bars)
            .color(Color32::from_gray(110))
            .allow_hover(false),
    );
    pui.line(
        Line::new("opacity", PlotPoints::from(line_pts))
            .color(Color32::from_rgb(255, 200, 80))
            .width(1.5)
            .allow_hover(false),
    );
    pui.points(
        Points::new("points", PlotPoints::from(curve.to_vec()))
            .radius(4.0)
            .shape(MarkerShape::Circle)
            .filled(true)
            .color(Color32::WHITE)
            .allow_hover(false),
    );
    if !sel_pt.is_empty() {
        pui.points(
            Points::new("selected", PlotPoints::from(sel_pt))
                .radius(6.0)
                .filled(false)
                .color(Color32::from_rgb(255, 120, 40))
                .allow_hover(false),
        );
    }
}

/// The colour stop (at screen x `xs`) nearest to screen x `x`, if one lies
/// within [`PICK_RADIUS`].
fn stop_near(xs: &[f32], x: f32) -> Option<usize> {
    xs.iter()
        .enumerate()
        .map(|(i, s)| (i, (s - x).abs()))
        .filter(|(_, d)| *d <= PICK_RADIUS)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}
