//! What a slice view draws besides its texels: the tiled image, the heat
//! map's scale, and the orientation letters.

use crate::gui::compare::{heat_colour, Comparison};
use crate::session::orientation::Orientation;
use crate::session::slice::SliceParams;
use egui::{Align2, Color32, ColorImage, FontId, Pos2, Rect, Stroke, Vec2};

/// Repeat one tile of a slice image as the view's tiling asks (the same
/// lookup through the address modes as [`slice::render_slice`]).
pub(super) fn tile_image(tile: ColorImage, p: &SliceParams) -> ColorImage {
    let tiles = p.tiles.clamp(1, 8);
    if tiles == 1 {
        return tile;
    }
    let (w, h) = (tile.size[0] as u32, tile.size[1] as u32);
    let (au, av) = p.normal.plane();
    let (tw, th) = (w * tiles, h * tiles);
    let mut pixels = Vec::with_capacity((tw * th) as usize);
    for y in 0..th {
        let v = p.address[av].apply(y as i64, h);
        for x in 0..tw {
            let u = p.address[au].apply(x as i64, w);
            pixels.push(tile.pixels[(v * w + u) as usize]);
        }
    }
    ColorImage::new([tw as usize, th as usize], pixels)
}

/// The heat map's colour bar in the view's top-right corner: black (A = B)
/// to white (the largest |A − B|), with the scale in value units and file
/// steps.
pub(super) fn draw_heat_legend(painter: &egui::Painter, rect: Rect, c: &Comparison) {
    let (bar_w, bar_h) = (210.0, 10.0);
    let top_right = rect.right_top() + Vec2::new(-10.0, 8.0);
    let bar = Rect::from_min_size(top_right - Vec2::new(bar_w, 0.0), Vec2::new(bar_w, bar_h));
    let back = bar
        .expand2(Vec2::new(6.0, 4.0))
        .with_max_y(bar.bottom() + 34.0);
    painter.rect_filled(back, 3.0, Color32::from_black_alpha(190));
    let steps = 56;
    for s in 0..steps {
        let t0 = s as f32 / steps as f32;
        let x0 = bar.left() + t0 * bar_w;
        let seg = Rect::from_min_max(
            Pos2::new(x0, bar.top()),
            Pos2::new(x0 + bar_w / steps as f32 + 0.5, bar.bottom()),
        );
        painter.rect_filled(seg, 0.0, heat_colour((s as f32 + 0.5) / steps as f32));
    }
    painter.rect_stroke(
        bar,
        0.0,
        Stroke::new(1.0, Color32::from_gray(160)),
        egui::StrokeKind::Outside,
    );
    let font = FontId::monospace(10.0);
    let col = Color32::from_gray(230);
    painter.text(
        bar.left_bottom() + Vec2::new(0.0, 2.0),
        Align2::LEFT_TOP,
        "0",
        font.clone(),
        col,
    );
    painter.text(
        bar.right_bottom() + Vec2::new(0.0, 2.0),
        Align2::RIGHT_TOP,
        crate::gui::probe::fmt_value(c.max),
        font.clone(),
        col,
    );
    painter.text(
        bar.center_bottom() + Vec2::new(0.0, 14.0),
        Align2::CENTER_TOP,
        format!("|A-B| max {}", c.scale_text()),
        font,
        col,
    );
}

/// The anatomical letters at the view's edges, and the obliquity of a
/// volume whose axes are not the patient's (the letters are then the
/// nearest ones).
pub(super) fn draw_letters(painter: &egui::Painter, rect: Rect, o: &Orientation) {
    let Some([l, r, t, b]) = o.letters else {
        return;
    };
    let font = FontId::proportional(15.0);
    let col = Color32::from_rgb(250, 210, 90);
    let m = 6.0;
    for (c, pos, align) in [
        (
            l,
            rect.left_center() + Vec2::new(m, 0.0),
            Align2::LEFT_CENTER,
        ),
        (
            r,
            rect.right_center() - Vec2::new(m, 0.0),
            Align2::RIGHT_CENTER,
        ),
        (t, rect.center_top() + Vec2::new(0.0, m), Align2::CENTER_TOP),
        (
            b,
            rect.center_bottom() - Vec2::new(0.0, m + 14.0),
            Align2::CENTER_BOTTOM,
        ),
    ] {
        painter.text(pos, align, c.to_string(), font.clone(), col);
    }
    if let Some(deg) = o.oblique_degrees {
        painter.text(
            rect.right_top() + Vec2::new(-m, m),
            Align2::RIGHT_TOP,
            format!("oblique {deg:.1}°"),
            FontId::proportional(12.0),
            col,
        );
    }
}
