//! Where a slice's texels land on screen: the oriented mapping of a slice
//! view (and of an exported one), the zoom that fits a slice to its
//! rectangle, and a view's placement of its slice in a frame.

use super::orientation::{self, Orientation};
use super::slice;
use super::state::{Axis, SliceZoom, ViewState};
use crate::volume::Volume;
use ecolor::Color32;
use emath::{Pos2, Rect, Vec2};

/// Points per texel above which texels are always drawn nearest-neighbour.
pub const NEAREST_ABOVE: f32 = 4.0;

/// Colour of an axis' crosshair line and header (x red, y green, z blue).
pub fn axis_colour(axis: usize) -> Color32 {
    [
        Color32::from_rgb(230, 80, 80),
        Color32::from_rgb(90, 200, 90),
        Color32::from_rgb(90, 140, 255),
    ][axis.min(2)]
}

/// Maps in-plane texel coordinates to screen points. For textures the XZ
/// and YZ views are flipped so that z points up and the XY view keeps row 0
/// at the top, as texture viewers show it; medical volumes are laid out by
/// their anatomy (see [`super::orientation`]).
#[derive(Debug, Clone, Copy)]
pub struct Geometry {
    /// Screen position of the view centre.
    pub centre_screen: Pos2,
    /// Texel coordinate shown at the view centre.
    pub centre_tex: [f32; 2],
    /// Points per texel along u and v (spacing-corrected).
    pub scale: Vec2,
    /// v grows upwards on screen.
    pub flip: bool,
    /// u grows to the left on screen.
    pub flip_u: bool,
}

impl Geometry {
    pub fn sign(&self) -> f32 {
        if self.flip {
            -1.0
        } else {
            1.0
        }
    }
    fn sign_u(&self) -> f32 {
        if self.flip_u {
            -1.0
        } else {
            1.0
        }
    }
    /// The geometry of a view laid out as `o` says.
    pub fn oriented(
        centre_screen: Pos2,
        centre_tex: [f32; 2],
        scale: Vec2,
        o: &Orientation,
    ) -> Self {
        Self {
            centre_screen,
            centre_tex,
            scale,
            flip: o.v_up,
            flip_u: o.flip_u,
        }
    }
    /// Screen point of texel coordinate (x, y).
    pub fn screen(&self, x: f32, y: f32) -> Pos2 {
        self.centre_screen
            + Vec2::new(
                self.sign_u() * (x - self.centre_tex[0]) * self.scale.x,
                self.sign() * (y - self.centre_tex[1]) * self.scale.y,
            )
    }
    /// Texel coordinate of a screen point.
    pub fn texel(&self, p: Pos2) -> (f32, f32) {
        let d = p - self.centre_screen;
        (
            self.centre_tex[0] + self.sign_u() * d.x / self.scale.x,
            self.centre_tex[1] + self.sign() * d.y / self.scale.y,
        )
    }
    /// The texel-space offset of a screen-space offset.
    pub fn delta(&self, d: Vec2) -> Vec2 {
        Vec2::new(
            self.sign_u() * d.x / self.scale.x,
            self.sign() * d.y / self.scale.y,
        )
    }
}

/// Spacing aspect of the two in-plane axes, normalised so the smaller is 1.
pub fn aspect(vol: &Volume, axis: Axis) -> Vec2 {
    let s = vol.grid.spacing;
    let (a, b) = axis.plane();
    let (sa, sb) = (s[a].abs().max(1e-9), s[b].abs().max(1e-9));
    let m = sa.min(sb);
    Vec2::new((sa / m) as f32, (sb / m) as f32)
}

/// Zoom actually used (fit when the state says 0).
pub fn effective_zoom(zoom: &SliceZoom, rect: Rect, tex: [u32; 2], asp: Vec2) -> (f32, [f32; 2]) {
    let fit = ((rect.width() / (tex[0] as f32 * asp.x))
        .min(rect.height() / (tex[1] as f32 * asp.y))
        * 0.95)
        .max(1e-3);
    let ppt = if zoom.points_per_texel > 0.0 {
        zoom.points_per_texel
    } else {
        fit
    };
    let centre = zoom
        .centre
        .unwrap_or([tex[0] as f32 / 2.0, tex[1] as f32 / 2.0]);
    (ppt, centre)
}

/// Where the slice lies in its view this frame: its axes, its size in
/// texels (one tile and all), its zoom and the screen mapping.
pub struct Placement {
    /// The slice view's normal.
    pub axis: Axis,
    /// The normal's index.
    pub ai: usize,
    /// The in-plane axes (u, v).
    pub pa: usize,
    /// The second in-plane axis.
    pub pb: usize,
    /// One tile's size in texels.
    pub w: u32,
    /// One tile's height in texels.
    pub h: u32,
    /// Tiles along each side.
    pub tiles: u32,
    /// The whole image's size in texels.
    pub tex: [u32; 2],
    /// The texel's shape (spacing).
    pub asp: Vec2,
    /// Points per texel, and the texel at the view centre.
    pub ppt: f32,
    /// The texel at the view centre.
    pub centre: [f32; 2],
    /// How the volume lies on screen.
    pub orient: Orientation,
    /// Texels to screen.
    pub geo: Geometry,
    /// The smaller side of a texel on screen, in points.
    pub texel_pts: f32,
}

impl Placement {
    /// The placement of `axis`' slice in `rect` for `view`.
    pub fn new(vol: &Volume, view: &ViewState, axis: Axis, rect: Rect) -> Self {
        let ai = axis.index();
        let (pa, pb) = axis.plane();
        let (w, h) = slice::slice_size(vol, axis);
        let tiles = view.tiles.clamp(1, 8);
        let tex = [w * tiles, h * tiles];
        let asp = aspect(vol, axis);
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
        Self {
            axis,
            ai,
            pa,
            pb,
            w,
            h,
            tiles,
            tex,
            asp,
            ppt,
            centre,
            orient,
            geo,
            texel_pts,
        }
    }
}
