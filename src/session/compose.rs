//! Image export: the 3D view, or all four views composed as the layout
//! shows them, rendered offscreen at any size and written as PNG (8-bit
//! sRGB over the view background) or EXR (linear premultiplied f32 RGBA,
//! which keeps values above 1). Each image carries its settings as JSON
//! under `volscope-render`, like `volscope render`, including the whole
//! session, so an image says how to make it again.
//!
//! The 3D part comes from a caller-supplied renderer ([`scene::render_3d`]
//! on the window's device, or on a headless one for the CLI), so the
//! viewer and `volscope render --session` compose the same picture.

use super::headless::Rendered;
use super::layout::layout;
use super::slice::{self, SliceParams};
use super::slice_geometry::{self as geometry, Geometry};
use super::state::{Axis, Filter, SliceZoom, ViewId, ViewState};
use super::Session;
use crate::formats::image_out;
use crate::formats::FormatError;
use crate::volume::Volume;
use ecolor::linear_f32_from_gamma_u8 as linear;
use emath::{Pos2, Rect, Vec2};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Why a picture could not be sized or written.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// Not `WIDTHxHEIGHT`.
    #[error("size {0}: expected WIDTHxHEIGHT, e.g. 1920x1080")]
    NotASize(String),
    /// A side of 0 or over [`MAX_SIDE`].
    #[error("an image of {0}x{1} pixels: each side must be 1 to {MAX_SIDE}")]
    SizeOutOfRange(u32, u32),
    /// The image could not be written.
    #[error("cannot write {}", .path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: FormatError,
    },
}

/// Largest side of an exported image, in pixels.
pub const MAX_SIDE: u32 = 8192;

/// What goes in the image.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ExportViews {
    /// The 3D view alone.
    Volume3d,
    /// All four views, arranged as the layout arranges them.
    All,
}

impl ExportViews {
    /// Name used in the settings text and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ExportViews::Volume3d => "3d",
            ExportViews::All => "all",
        }
    }
}

/// The file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ExportFormat {
    /// 8-bit sRGB PNG.
    Png,
    /// Linear f32 EXR.
    Exr,
}

impl ExportFormat {
    /// File extension.
    pub fn extension(self) -> &'static str {
        match self {
            ExportFormat::Png => "png",
            ExportFormat::Exr => "exr",
        }
    }

    /// The format a path's extension names.
    pub fn of_path(p: &Path) -> Option<Self> {
        match p.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "png" => Some(ExportFormat::Png),
            "exr" => Some(ExportFormat::Exr),
            _ => None,
        }
    }
}

/// The image size.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ExportSize {
    /// What the view (or all views) measure on screen, in pixels.
    Window,
    /// This many pixels, width × height.
    Custom([u32; 2]),
}

/// Everything the export dialog asks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExportSettings {
    /// What goes in the image.
    pub views: ExportViews,
    /// File format.
    pub format: ExportFormat,
    /// Image size.
    pub size: ExportSize,
    /// Where to write (None: the next free name in the screenshot folder).
    pub path: Option<PathBuf>,
}

impl Default for ExportSettings {
    fn default() -> Self {
        Self {
            views: ExportViews::Volume3d,
            format: ExportFormat::Png,
            size: ExportSize::Window,
            path: None,
        }
    }
}

/// Parse `WxH` (e.g. `1920x1080`) into a size both of whose sides are 1 to
/// [`MAX_SIDE`].
pub fn parse_size(s: &str) -> Result<[u32; 2], ExportError> {
    let lower = s.to_ascii_lowercase();
    match lower
        .split_once('x')
        .map(|(a, b)| (a.trim().parse::<u32>(), b.trim().parse::<u32>()))
    {
        Some((Ok(w), Ok(h))) => check_size([w, h]),
        _ => Err(ExportError::NotASize(s.to_string())),
    }
}

/// Refuse sizes with a side of 0 or over [`MAX_SIDE`].
pub fn check_size(size: [u32; 2]) -> Result<[u32; 2], ExportError> {
    let [w, h] = size;
    if w == 0 || h == 0 || w > MAX_SIDE || h > MAX_SIDE {
        return Err(ExportError::SizeOutOfRange(w, h));
    }
    Ok(size)
}

/// A composed picture: linear premultiplied RGBA, rows top to bottom.
#[derive(Debug, Clone)]
pub struct Picture {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Pixels.
    pub px: Vec<[f32; 4]>,
    /// The 3D render in it, if there is one (its pixels are in `px`).
    pub render: Option<Rendered>,
}

/// The 3D view's background as linear RGB: the colour the view is filled
/// with on screen (sRGB 20, 20, 26), so a PNG looks like the window.
pub fn background() -> [f32; 3] {
    [linear(20), linear(20), linear(26)]
}

/// Compose the picture of `views` at `size` pixels; `render3d` draws the 3D
/// view at the size it is given; its error type is the caller's.
pub fn compose<E: From<ExportError>>(
    vol: &Volume,
    view: &ViewState,
    views: ExportViews,
    size: [u32; 2],
    render3d: &mut dyn FnMut([u32; 2]) -> Result<Rendered, E>,
) -> Result<Picture, E> {
    let [w, h] = check_size(size)?;
    if views == ExportViews::Volume3d {
        let mut r = render3d([w, h])?;
        let px = std::mem::take(&mut r.px);
        return Ok(Picture {
            width: w,
            height: h,
            px,
            render: Some(r),
        });
    }
    let mut px = vec![[0.0f32; 4]; (w * h) as usize];
    let mut render = None;
    let area = Rect::from_min_size(Pos2::ZERO, Vec2::new(w as f32, h as f32));
    for (id, rect) in layout(area, view.layout, None) {
        let x0 = rect.min.x.round().max(0.0) as u32;
        let y0 = rect.min.y.round().max(0.0) as u32;
        let x1 = (rect.max.x.round() as u32).min(w);
        let y1 = (rect.max.y.round() as u32).min(h);
        if x1 <= x0 || y1 <= y0 {
            continue;
        }
        let (cw, ch) = (x1 - x0, y1 - y0);
        let cell = match id {
            ViewId::Volume => {
                let mut r = render3d([cw, ch])?;
                let cell = std::mem::take(&mut r.px);
                render = Some(r);
                cell
            }
            ViewId::Slice(axis) => slice_cell(vol, view, axis, [cw, ch]),
        };
        for y in 0..ch {
            let src = &cell[(y * cw) as usize..][..cw as usize];
            px[((y0 + y) * w + x0) as usize..][..cw as usize].copy_from_slice(src);
        }
    }
    Ok(Picture {
        width: w,
        height: h,
        px,
        render,
    })
}

/// A slice view drawn into `size` pixels: the slice fitted to the cell (as
/// the view shows it before any zoom), with the crosshair lines. Pixels
/// outside the slice are transparent.
pub fn slice_cell(vol: &Volume, view: &ViewState, axis: Axis, size: [u32; 2]) -> Vec<[f32; 4]> {
    let [w, h] = size;
    let img = slice::render_slice(vol, &SliceParams::of(view, axis));
    let (sw, sh) = slice::slice_size(vol, axis);
    let tiles = view.tiles.clamp(1, 8);
    let tex = [sw * tiles, sh * tiles];
    let (pa, pb) = axis.plane();
    let asp = geometry::aspect(vol, axis);
    let rect = Rect::from_min_size(Pos2::ZERO, Vec2::new(w as f32, h as f32));
    let (ppt, centre) = geometry::effective_zoom(&SliceZoom::default(), rect, tex, asp);
    let geo = Geometry::oriented(
        rect.center(),
        centre,
        Vec2::new(ppt * asp.x, ppt * asp.y),
        &super::orientation::of(&vol.grid, axis, view.convention),
    );
    let nearest =
        view.filter == Filter::Nearest || geo.scale.x.min(geo.scale.y) >= geometry::NEAREST_ABOVE;
    let [iw, ih] = img.size;
    let lin: Vec<[f32; 4]> = img
        .pixels
        .iter()
        .map(|c| {
            let [r, g, b, a] = c.to_srgba_unmultiplied();
            let a = a as f32 / 255.0;
            [linear(r) * a, linear(g) * a, linear(b) * a, a]
        })
        .collect();
    let at = |x: i64, y: i64| -> [f32; 4] {
        let x = x.clamp(0, iw as i64 - 1) as usize;
        let y = y.clamp(0, ih as i64 - 1) as usize;
        lin[y * iw + x]
    };
    let mut out = vec![[0.0f32; 4]; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            let (tx, ty) = geo.texel(Pos2::new(x as f32 + 0.5, y as f32 + 0.5));
            if tx < 0.0 || ty < 0.0 || tx >= tex[0] as f32 || ty >= tex[1] as f32 {
                continue;
            }
            out[(y * w + x) as usize] = if nearest {
                at(tx as i64, ty as i64)
            } else {
                // Bilinear between texel centres, in linear light.
                let (fx, fy) = (tx - 0.5, ty - 0.5);
                let (ix, iy) = (fx.floor() as i64, fy.floor() as i64);
                let (ax, ay) = (fx - fx.floor(), fy - fy.floor());
                let (p00, p10, p01, p11) = (
                    at(ix, iy),
                    at(ix + 1, iy),
                    at(ix, iy + 1),
                    at(ix + 1, iy + 1),
                );
                std::array::from_fn(|c| {
                    (p00[c] * (1.0 - ax) + p10[c] * ax) * (1.0 - ay)
                        + (p01[c] * (1.0 - ax) + p11[c] * ax) * ay
                })
            };
        }
    }
    // The crosshair: the other two views' slices, in their axes' colours.
    let line = |out: &mut Vec<[f32; 4]>, axis_of: usize, vertical: bool, at_px: f32| {
        let c = geometry::axis_colour(axis_of);
        let (col, k) = ([linear(c.r()), linear(c.g()), linear(c.b())], 0.8f32);
        let lo = geo.screen(0.0, 0.0);
        let hi = geo.screen(tex[0] as f32, tex[1] as f32);
        let i = at_px.floor() as i64;
        let (n, span) = if vertical { (w, h) } else { (h, w) };
        if !(0..n as i64).contains(&i) {
            return;
        }
        let (a, b) = if vertical { (lo.y, hi.y) } else { (lo.x, hi.x) };
        let (a, b) = (a.min(b).max(0.0) as u32, (a.max(b).ceil() as u32).min(span));
        for j in a..b {
            let idx = if vertical {
                (j * w) as usize + i as usize
            } else {
                (i as u32 * w + j) as usize
            };
            let p = &mut out[idx];
            for ch in 0..3 {
                p[ch] = p[ch] * (1.0 - k) + col[ch] * k;
            }
            p[3] = p[3] * (1.0 - k) + k;
        }
    };
    let cx = geo.screen(view.crosshair[pa] as f32 + 0.5, 0.0).x;
    let cy = geo.screen(0.0, view.crosshair[pb] as f32 + 0.5).y;
    line(&mut out, pa, true, cx);
    line(&mut out, pb, false, cy);
    out
}

/// The settings text embedded in the image: the render's settings as
/// `volscope render` writes them, plus what was exported and the session.
pub fn settings_text(
    pic: &Picture,
    session: &Session,
    vol: &Volume,
    adapter: &str,
    views: ExportViews,
) -> String {
    let mut j = serde_json::json!({
        "input": session
            .file
            .as_ref()
            .map_or_else(|| "default volume".to_string(), |p| p.display().to_string()),
        "dims": vol.dims().to_string(),
        "adapter": adapter,
        "views": views.name(),
        "width": pic.width,
        "height": pic.height,
        "tf": { "name": "editor", "domain": session.view.tf.range },
    });
    if let Some(r) = &pic.render {
        j["settings"] = serde_json::json!(r.settings);
        j["camera"] = serde_json::json!(r.camera);
        j["target"] = serde_json::json!(format!("{:?}", r.target));
        j["slices"] = serde_json::json!(r.slices);
        j["delta"] = serde_json::json!(r.delta);
    }
    // A session with a path that is not UTF-8 cannot be JSON: leave it out.
    if let Ok(s) = serde_json::to_value(session) {
        j["session"] = s;
    }
    j.to_string()
}

/// The session embedded in an image written by [`write`], if any.
pub fn read_session(path: &Path) -> Option<Session> {
    let text = match ExportFormat::of_path(path)? {
        ExportFormat::Png => image_out::read_png_settings(path)?,
        ExportFormat::Exr => image_out::read_exr_settings(path)?,
    };
    let j: serde_json::Value = serde_json::from_str(&text).ok()?;
    serde_json::from_value(j.get("session")?.clone()).ok()
}

/// Write `pic` as `format` at `path` (atomically), with `text` embedded.
pub fn write(
    path: &Path,
    format: ExportFormat,
    pic: &Picture,
    text: &str,
) -> Result<(), ExportError> {
    let r = match format {
        ExportFormat::Png => {
            let rgb = crate::render::readback::to_srgb8(&pic.px, background());
            image_out::write_png(path, &rgb, pic.width, pic.height, text)
        }
        ExportFormat::Exr => image_out::write_exr(path, &pic.px, pic.width, pic.height, text),
    };
    r.map_err(|source| ExportError::Write {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Dims, Samples};

    #[test]
    fn sizes_parse_and_are_bounded() {
        assert_eq!(parse_size("640x480").unwrap(), [640, 480]);
        assert_eq!(parse_size(" 8X9 ").unwrap(), [8, 9]);
        assert!(parse_size("0x10").is_err());
        assert!(parse_size("10").is_err());
        assert!(parse_size("9000x10").is_err());
    }

    #[test]
    fn a_slice_fills_its_cell_with_the_crosshair_drawn() {
        // A 4×2×1 volume of value 1 seen along z in a 40×20 cell: fitted at
        // 0.95 × 10 = 9.5 pixels per texel, 38×19 pixels, centred.
        let vol = Volume::new(Dims::new(4, 2, 1), 1, Samples::F32(vec![1.0; 8].into())).unwrap();
        // The default mapping is window 1 at level 0.5: value 1 is white.
        let view = ViewState {
            crosshair: [0, 0, 0],
            ..Default::default()
        };
        let px = slice_cell(&vol, &view, Axis::Z, [40, 20]);
        assert_eq!(px.len(), 800);
        // Outside the fitted slice: transparent; the corner texel inside it: white.
        assert_eq!(px[0], [0.0; 4]);
        assert_eq!(px[(10 * 40 + 30) as usize], [1.0; 4]);
        // The vertical crosshair through texel 0's centre (x = 1 + 4.75).
        let line = px[(10 * 40 + 5) as usize];
        assert!(line[0] > line[2], "red x line: {line:?}");
    }
}
