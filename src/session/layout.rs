//! Where the four views (3D, XY, XZ, YZ) sit in an area: the 2×2 grid, the
//! 3D view beside three slices, or a row, any of which can be maximised.
//! The window lays out its views with it and the export composes its
//! picture with it, so an exported image is laid out as the window shows.

use super::state::{Axis, Layout, ViewId};
use emath::{Rect, Vec2};

/// Height of a view's header strip.
pub const HEADER: f32 = 20.0;

/// Gap between views, in points.
pub const GAP: f32 = 2.0;

/// The rects of the visible views in `area`: all four arranged by
/// `layout`, or the maximised one alone.
pub fn layout(area: Rect, layout: Layout, maximised: Option<ViewId>) -> Vec<(ViewId, Rect)> {
    if let Some(v) = maximised {
        return vec![(v, area)];
    }
    let slices = [
        ViewId::Slice(Axis::Z),
        ViewId::Slice(Axis::Y),
        ViewId::Slice(Axis::X),
    ];
    let at = |x: f32, y: f32, w: f32, h: f32| {
        Rect::from_min_size(area.min + Vec2::new(x, y), Vec2::new(w, h))
    };
    let (w, h) = (area.width(), area.height());
    match layout {
        Layout::Grid => {
            let half = (area.size() - Vec2::splat(GAP)) / 2.0;
            let cell = |c: f32, r: f32| at(c * (half.x + GAP), r * (half.y + GAP), half.x, half.y);
            vec![
                (ViewId::Volume, cell(0.0, 0.0)),
                (slices[0], cell(1.0, 0.0)),
                (slices[1], cell(0.0, 1.0)),
                (slices[2], cell(1.0, 1.0)),
            ]
        }
        Layout::OneAndThree => {
            // The 3D view takes two thirds of the width; the slices share
            // the last third, one above the other.
            let big = ((w - GAP) * 2.0 / 3.0).round();
            let small_w = w - GAP - big;
            let small_h = (h - 2.0 * GAP) / 3.0;
            let mut v = vec![(ViewId::Volume, at(0.0, 0.0, big, h))];
            for (i, s) in slices.iter().enumerate() {
                let y = i as f32 * (small_h + GAP);
                v.push((*s, at(big + GAP, y, small_w, small_h)));
            }
            v
        }
        Layout::Row => {
            let cw = (w - 3.0 * GAP) / 4.0;
            std::iter::once(ViewId::Volume)
                .chain(slices)
                .enumerate()
                .map(|(i, id)| (id, at(i as f32 * (cw + GAP), 0.0, cw, h)))
                .collect()
        }
    }
}
