//! 2D slice atlases (flipbooks): one image holding `rows × cols` equal tiles,
//! each tile one z slice, the way volumes are shipped to engines and WebGL
//! without 3D texture support.
//!
//! Tiles run row by row from the top left (slice 0 top left, slice 1 to its
//! right), or down the columns first with `column_major`. Only the first
//! `slices` tiles are slices (all of them when not given); the rest are
//! padding, written as zeros. The image may be PNG, EXR or a single-page
//! TIFF; its width and height must split evenly into the columns and rows.
//! Samples follow the image format's rules (see [`super::stack`]).

use super::stack::{self, Shape};
use super::{io, AtlasLayout, FormatError, LoadOptions, Result};
use crate::volume::{Dims, Grid, Samples, Volume};
use std::path::Path;

/// The PNG text or EXR attribute under which an atlas volscope writes says
/// its layout, so `-o vol.png` reopens as the volume it was.
pub const LAYOUT_KEY: &str = "volscope-atlas";

/// The layout as [`LAYOUT_KEY`] holds it: `ROWSxCOLS:SLICES`, then
/// `:columns` when tiles run down the columns first.
pub fn layout_text(l: &AtlasLayout) -> String {
    let mut s = format!("{}x{}", l.rows, l.cols);
    if let Some(n) = l.slices {
        s.push_str(&format!(":{n}"));
    }
    if l.column_major {
        s.push_str(":columns");
    }
    s
}

/// Parse [`layout_text`]'s form.
pub fn parse_layout_text(s: &str) -> Option<AtlasLayout> {
    let mut parts = s.trim().split(':');
    let (rows, cols) = parts.next()?.split_once('x')?;
    let mut l = AtlasLayout {
        rows: rows.parse().ok()?,
        cols: cols.parse().ok()?,
        slices: None,
        column_major: false,
    };
    for p in parts {
        match p {
            "columns" => l.column_major = true,
            n => l.slices = Some(n.parse().ok()?),
        }
    }
    Some(l)
}

/// The layout a PNG or EXR atlas records under [`LAYOUT_KEY`], if any.
pub fn recorded_layout(bytes: &[u8]) -> Option<AtlasLayout> {
    parse_layout_text(&stack::header_text(bytes, LAYOUT_KEY)?)
}

/// A near-square layout for `d` slices: ⌈√d⌉ columns and as many rows as
/// needed, row-major.
pub fn square_layout(d: u32) -> AtlasLayout {
    let c = (d as f64).sqrt().ceil() as u32;
    AtlasLayout {
        rows: d.div_ceil(c.max(1)),
        cols: c.max(1),
        slices: Some(d),
        column_major: false,
    }
}

/// Tiles of the layout and slices used, after checking both.
fn counts(l: &AtlasLayout) -> Result<(u32, u32)> {
    if l.rows == 0 || l.cols == 0 {
        return Err(FormatError::invalid(format!(
            "atlas layout {} rows x {} columns has no tiles",
            l.rows, l.cols
        )));
    }
    let tiles = l.rows.checked_mul(l.cols).ok_or_else(|| {
        FormatError::invalid(format!("atlas layout {}x{} is too large", l.rows, l.cols))
    })?;
    let slices = l.slices.unwrap_or(tiles);
    if slices == 0 || slices > tiles {
        return Err(FormatError::invalid(format!(
            "atlas of {} rows x {} columns holds 1 to {tiles} slices, not {slices}",
            l.rows, l.cols
        )));
    }
    Ok((tiles, slices))
}

/// Tile (row, column) of slice `k`.
fn tile_of(k: u32, l: &AtlasLayout) -> (u32, u32) {
    if l.column_major {
        (k % l.rows, k / l.rows)
    } else {
        (k / l.cols, k % l.cols)
    }
}

/// Copy tile rows between the atlas image and the volume, one slice at a
/// time: from `src` (the image when `to_volume`, else the volume) into
/// `dst`. Both hold bytes in the samples' in-memory layout; the caller
/// checked their sizes against the layout.
fn copy_tiles(
    src: &[u8],
    dst: &mut [u8],
    tile: (usize, usize),
    pixel: usize,
    slices: u32,
    l: &AtlasLayout,
    to_volume: bool,
) {
    let (tw, th) = tile;
    let row = tw * pixel;
    let image_row = row * l.cols as usize;
    for k in 0..slices {
        let (r, c) = tile_of(k, l);
        for y in 0..th {
            let img = (r as usize * th + y) * image_row + c as usize * row;
            let vol = (k as usize * th + y) * row;
            let (from, to) = if to_volume { (img, vol) } else { (vol, img) };
            dst[to..to + row].copy_from_slice(&src[from..from + row]);
        }
    }
}

/// Read a slice atlas with the given layout.
pub fn load(path: &Path, layout: &AtlasLayout, opts: &LoadOptions) -> Result<Volume> {
    let (_, slices) = counts(layout)?;
    let bytes = io::map_file(path)?;
    let img = stack::decode_image(&bytes, opts)?;
    drop(bytes);
    let s = img.shape;
    if s.w % layout.cols != 0 || s.h % layout.rows != 0 {
        return Err(FormatError::invalid(format!(
            "the {}x{} atlas image does not split evenly into {} columns x {} rows \
             (width must be a multiple of {}, height of {})",
            s.w, s.h, layout.cols, layout.rows, layout.cols, layout.rows
        )));
    }
    let (tw, th) = (s.w / layout.cols, s.h / layout.rows);
    let dims = Dims::new(tw, th, slices);
    let len = stack::alloc_len(
        opts,
        || format!("{dims} from the atlas"),
        dims.byte_count(s.channels, s.ty.size()),
        s.ty,
    )?;
    let mut samples = Samples::zeros(s.ty, len);
    let pixel = s.channels as usize * s.ty.size();
    copy_tiles(
        img.samples.as_bytes(),
        stack::bytes_mut(&mut samples),
        (tw as usize, th as usize),
        pixel,
        slices,
        layout,
        true,
    );
    let mut v = Volume::with_levels(Grid::unit(dims), s.channels, vec![samples])?;
    stack::finish_volume(img.kind, &mut v);
    v.format = format!("atlas-{}", img.kind.name());
    v.warnings = img.warnings;
    v.metadata.push((
        "atlas".into(),
        format!(
            "{}x{} tiles (rows x columns), {slices} slices, {}",
            layout.rows,
            layout.cols,
            if layout.column_major {
                "column-major"
            } else {
                "row-major"
            }
        ),
    ));
    Ok(v)
}

/// Encode level 0 of `v` as one atlas image: PNG (u8 → 8-bit, u16 → 16-bit)
/// or, with `exr`, EXR (f16/f32 kept, integers as f32 of their normalized
/// value). The layout must have room for every slice; if it names a slice
/// count, that must be the volume's depth. Unused tiles are zero.
pub fn encode(v: &Volume, layout: &AtlasLayout, exr: bool) -> Result<Vec<u8>> {
    let d = v.dims();
    let (tiles, _) = counts(&AtlasLayout {
        slices: None,
        ..*layout
    })?;
    if d.d > tiles {
        return Err(FormatError::invalid(format!(
            "an atlas of {} rows x {} columns has {tiles} tiles, too few for {} slices",
            layout.rows, layout.cols, d.d
        )));
    }
    if let Some(s) = layout.slices {
        if s != d.d {
            return Err(FormatError::invalid(format!(
                "the atlas layout says {s} slices but the volume has {}",
                d.d
            )));
        }
    }
    let (w, h) = match (d.w.checked_mul(layout.cols), d.h.checked_mul(layout.rows)) {
        (Some(w), Some(h)) => (w, h),
        _ => {
            return Err(FormatError::invalid(format!(
                "a {}x{} atlas of {}x{} tiles is too large for one image",
                layout.cols, layout.rows, d.w, d.h
            )))
        }
    };
    let shape = Shape {
        w,
        h,
        channels: v.channels,
        ty: v.sample_type(),
    };
    if !exr {
        stack::check_png(&shape)?;
    }
    let n = shape
        .samples()
        .ok_or_else(|| FormatError::invalid(format!("a {shape} atlas does not fit in memory")))?;
    let mut image = Samples::zeros(shape.ty, n);
    if v.data().len() != d.sample_count(v.channels).unwrap_or(usize::MAX) {
        return Err(FormatError::invalid("volume data does not match its size"));
    }
    copy_tiles(
        v.data().as_bytes(),
        stack::bytes_mut(&mut image),
        (d.w as usize, d.h as usize),
        v.channels as usize * shape.ty.size(),
        d.d,
        layout,
        false,
    );
    let text = layout_text(layout);
    let recipe = v.recipe.as_ref().map(|r| r.to_json());
    let mut texts = vec![(LAYOUT_KEY, text.as_str())];
    texts.extend(recipe.as_deref().map(|r| (crate::volume::recipe::KEY, r)));
    if exr {
        stack::encode_exr(&shape, &image, v.normalized, &texts)
    } else {
        stack::encode_png(&shape, image.as_bytes(), &texts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layouts_are_checked() {
        let l = |rows, cols, slices| AtlasLayout {
            rows,
            cols,
            slices,
            column_major: false,
        };
        assert!(matches!(
            counts(&l(0, 3, None)),
            Err(FormatError::Invalid(_))
        ));
        assert!(matches!(
            counts(&l(2, 2, Some(5))),
            Err(FormatError::Invalid(_))
        ));
        assert!(matches!(
            counts(&l(2, 2, Some(0))),
            Err(FormatError::Invalid(_))
        ));
        assert_eq!(counts(&l(2, 3, None)).unwrap(), (6, 6));
        assert_eq!(counts(&l(2, 3, Some(5))).unwrap(), (6, 5));
        let sq = square_layout(10);
        assert_eq!((sq.rows, sq.cols, sq.slices), (3, 4, Some(10)));
    }

    #[test]
    fn tiles_run_by_rows_or_columns() {
        let mut l = AtlasLayout {
            rows: 2,
            cols: 3,
            slices: None,
            column_major: false,
        };
        let order: Vec<_> = (0..6).map(|k| tile_of(k, &l)).collect();
        assert_eq!(order, vec![(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2)]);
        l.column_major = true;
        let order: Vec<_> = (0..6).map(|k| tile_of(k, &l)).collect();
        assert_eq!(order, vec![(0, 0), (1, 0), (0, 1), (1, 1), (0, 2), (1, 2)]);
    }
}
