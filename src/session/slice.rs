//! Slice images for the three orthogonal views: one axis-aligned slice of
//! the volume turned into colours (channel isolation, window/level or the
//! transfer function, NaN/Inf/negative overlay, tiling with per-axis address
//! modes), plus the arrows drawn for vector volumes. Pure functions over a
//! [`Volume`]; the views only upload and draw the result.

use super::state::{AddressMode, Axis, ChannelView, Mapping};
use super::tf_model::TransferFunction;
use crate::render::ChannelMix;
use crate::volume::{ChannelSemantics, Volume};
use ecolor::Color32;

/// Colour drawn for NaN samples when the overlay is on.
pub const NAN_COLOUR: Color32 = Color32::from_rgb(255, 0, 255);
/// Colour drawn for +Inf.
pub const POS_INF_COLOUR: Color32 = Color32::from_rgb(255, 255, 0);
/// Colour drawn for −Inf.
pub const NEG_INF_COLOUR: Color32 = Color32::from_rgb(0, 255, 255);

/// Everything that decides a slice image; equal params give an equal image,
/// so views cache on it.
#[derive(Debug, Clone, PartialEq)]
pub struct SliceParams {
    /// Slice normal.
    pub normal: Axis,
    /// Slice index along the normal.
    pub index: u32,
    /// Channel isolation.
    pub channel: ChannelView,
    /// Grey/colour mapping.
    pub mapping: Mapping,
    /// The transfer function (used when `mapping` is [`Mapping::Tf`]).
    pub tf: TransferFunction,
    /// Mark NaN/Inf/negative values.
    pub overlay: bool,
    /// Repeats along each in-plane axis.
    pub tiles: u32,
    /// Address mode per volume axis (x, y, z).
    pub address: [AddressMode; 3],
}

impl SliceParams {
    /// The slice the view with normal `normal` shows for `view`.
    pub fn of(view: &super::state::ViewState, normal: Axis) -> Self {
        Self {
            normal,
            index: view.crosshair[normal.index()],
            channel: view.channel,
            mapping: view.mapping,
            tf: view.tf.clone(),
            overlay: view.bad_value_overlay,
            tiles: view.tiles,
            address: view.address,
        }
    }
}

/// In-plane size (width, height) in texels of one tile of the slice.
pub fn slice_size(vol: &Volume, normal: Axis) -> (u32, u32) {
    let n = vol.dims().to_array();
    let (u, v) = normal.plane();
    (n[u], n[v])
}

/// The voxel at in-plane texel (u, v) of slice `index` with normal `normal`.
pub fn voxel_of(normal: Axis, index: u32, u: u32, v: u32) -> [u32; 3] {
    let (a, b) = normal.plane();
    let mut ijk = [0u32; 3];
    ijk[normal.index()] = index;
    ijk[a] = u;
    ijk[b] = v;
    ijk
}

/// Channel values of a voxel as a shader reads them (missing channels 0,
/// alpha 1).
pub fn voxel_values(vol: &Volume, ijk: [u32; 3]) -> [f32; 4] {
    let mut out = [0.0, 0.0, 0.0, 1.0];
    for c in 0..vol.channels.min(4) {
        out[c as usize] = vol.value(ijk[0], ijk[1], ijk[2], c);
    }
    out
}

/// The scalar a view of `channel` reads from `vals` (None for RGBA colour of
/// a multi-channel volume).
fn scalar_of(channel: ChannelView, channels: u8, vals: [f32; 4]) -> Option<f32> {
    match channel.single() {
        Some(c) if c < channels || c == 3 => Some(vals[c as usize]),
        Some(_) => Some(0.0),
        None => match channel {
            ChannelView::Luminance if channels >= 3 => {
                Some(0.2126 * vals[0] + 0.7152 * vals[1] + 0.0722 * vals[2])
            }
            ChannelView::Luminance => Some(vals[0]),
            _ if channels == 1 => Some(vals[0]),
            _ => None,
        },
    }
}

fn window(mapping: Mapping, x: f32) -> f32 {
    match mapping {
        Mapping::WindowLevel { window, level } => {
            let w = if window.abs() > f32::EPSILON {
                window
            } else {
                f32::EPSILON
            };
            ((x - (level - w / 2.0)) / w).clamp(0.0, 1.0)
        }
        Mapping::Tf | Mapping::Stored => x.clamp(0.0, 1.0),
    }
}

fn grey(t: f32) -> Color32 {
    let g = (t * 255.0).round() as u8;
    Color32::from_rgb(g, g, g)
}

fn overlay_colour(x: f32) -> Option<Color32> {
    if x.is_nan() {
        Some(NAN_COLOUR)
    } else if x == f32::INFINITY {
        Some(POS_INF_COLOUR)
    } else if x == f32::NEG_INFINITY {
        Some(NEG_INF_COLOUR)
    } else {
        None
    }
}

/// Colour of one voxel under `p`.
pub fn voxel_colour(
    vol: &Volume,
    p: &SliceParams,
    lut: &[[u8; 4]],
    alpha_max: f32,
    mix: Option<&ChannelMix>,
    vals: [f32; 4],
) -> Color32 {
    let used: &[f32] = match (p.channel.single(), vol.channels) {
        (Some(c), _) => &vals[c as usize..c as usize + 1],
        (None, n) => &vals[..n.min(4) as usize],
    };
    if p.overlay {
        if let Some(c) = used.iter().find_map(|&x| overlay_colour(x)) {
            return c;
        }
    }
    let negative = p.overlay && used.iter().any(|&x| x < 0.0);
    let c = match scalar_of(p.channel, vol.channels, vals) {
        Some(x) => match p.mapping {
            Mapping::Tf if !lut.is_empty() => {
                let t = p.tf.normalise(x).clamp(0.0, 1.0);
                let i = ((t * lut.len() as f32) as usize).min(lut.len() - 1);
                let [r, g, b, a] = lut[i];
                let k = if alpha_max > 0.0 {
                    (a as f32 / 255.0 / alpha_max).min(1.0)
                } else {
                    0.0
                };
                let s = |c: u8| (c as f32 * k).round() as u8;
                Color32::from_rgb(s(r), s(g), s(b))
            }
            m => grey(window(m, x)),
        },
        None if let Some(m) = mix => mix_colour(vol, m, vals),
        None => {
            let m = match p.mapping {
                Mapping::Tf => Mapping::WindowLevel {
                    window: p.tf.range[1] - p.tf.range[0],
                    level: (p.tf.range[0] + p.tf.range[1]) / 2.0,
                },
                m => m,
            };
            let ch = |c: usize| (window(m, vals[c]) * 255.0).round() as u8;
            let b = if vol.channels >= 3 { ch(2) } else { 0 };
            Color32::from_rgb(ch(0), ch(1), b)
        }
    };
    if negative {
        // Tint towards blue so negative values stand out but stay readable.
        let [r, g, b, _] = c.to_array();
        Color32::from_rgb(r / 2, g / 2, b / 2 + 128)
    } else {
        c
    }
}

/// Channels in their colours, added, as the 3D view's mix shows them.
fn mix_colour(vol: &Volume, m: &ChannelMix, vals: [f32; 4]) -> Color32 {
    let mut rgb = [0.0f64; 3];
    for (c, &v) in vals.iter().enumerate().take(vol.channels.min(4) as usize) {
        let w = m.weight(c, v as f64);
        for (k, x) in rgb.iter_mut().enumerate() {
            *x += w * m.colours[c][k] as f64;
        }
    }
    let [r, g, b] = rgb.map(|x| crate::render::mix::linear_to_srgb8(x as f32));
    Color32::from_rgb(r, g, b)
}

/// A slice drawn as colours: what a slice view uploads as its texture and
/// what the export composes. Opaque sRGB colours, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub struct SliceImage {
    /// Width and height in pixels.
    pub size: [usize; 2],
    /// Row-major colours.
    pub pixels: Vec<Color32>,
}

/// Render the slice (all tiles) as an image, row 0 at the top.
pub fn render_slice(vol: &Volume, p: &SliceParams) -> SliceImage {
    let (w, h) = slice_size(vol, p.normal);
    let tiles = p.tiles.clamp(1, 8);
    let (tw, th) = (w * tiles, h * tiles);
    let (au, av) = p.normal.plane();
    let index = p
        .index
        .min(vol.dims().to_array()[p.normal.index()].saturating_sub(1));
    let lut = if p.mapping == Mapping::Tf {
        p.tf.lut_rgba8(256)
    } else {
        Vec::new()
    };
    let alpha_max = p.tf.opacity.iter().map(|s| s.a).fold(0.0f32, f32::max);
    let mix = (super::headless::channel_mode(vol, p.channel) == crate::render::ChannelMode::Mix)
        .then(|| ChannelMix::for_volume(vol));
    // One tile is computed, the others are looked up through the address modes.
    let mut tile = Vec::with_capacity((w * h) as usize);
    for v in 0..h {
        for u in 0..w {
            let ijk = voxel_of(p.normal, index, u, v);
            tile.push(voxel_colour(
                vol,
                p,
                &lut,
                alpha_max,
                mix.as_ref(),
                voxel_values(vol, ijk),
            ));
        }
    }
    if tiles == 1 {
        return SliceImage {
            size: [w as usize, h as usize],
            pixels: tile,
        };
    }
    let mut pixels = Vec::with_capacity((tw * th) as usize);
    for y in 0..th {
        let v = p.address[av].apply(y as i64, h);
        for x in 0..tw {
            let u = p.address[au].apply(x as i64, w);
            pixels.push(tile[(v * w + u) as usize]);
        }
    }
    SliceImage {
        size: [tw as usize, th as usize],
        pixels,
    }
}

/// Fold a texel coordinate on the tiled image back into the slice through
/// the axis' address mode, keeping the fractional part.
pub fn fold(mode: AddressMode, x: f64, n: u32) -> f64 {
    let i = x.floor();
    let f = x - i;
    let k = mode.apply(i as i64, n) as f64;
    let mirrored =
        mode == AddressMode::Mirror && (i as i64).rem_euclid(2 * n.max(1) as i64) >= n as i64;
    k + if mirrored { 1.0 - f } else { f }
}

/// An arrow for a vector volume: start texel centre (u, v) and its in-plane
/// direction (du, dv) in texels, v pointing down the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arrow {
    /// In-plane texel coordinate of the arrow's tail (texel centre).
    pub at: [f32; 2],
    /// In-plane direction, length ≤ 1 (the projected unit vector).
    pub dir: [f32; 2],
}

/// Arrows every `step` texels for a vector volume (None for other semantics).
pub fn arrows(vol: &Volume, normal: Axis, index: u32, step: u32) -> Option<Vec<Arrow>> {
    if !matches!(
        vol.semantics,
        ChannelSemantics::Bx2Vector | ChannelSemantics::SnormVector
    ) || vol.channels < 3
    {
        return None;
    }
    let (w, h) = slice_size(vol, normal);
    let (a, b) = normal.plane();
    let step = step.max(1);
    let index = index.min(vol.dims().to_array()[normal.index()].saturating_sub(1));
    let mut out = Vec::new();
    let mut v = step / 2;
    while v < h {
        let mut u = step / 2;
        while u < w {
            let vals = voxel_values(vol, voxel_of(normal, index, u, v));
            let d = vol.semantics.decode_vector([vals[0], vals[1], vals[2]]);
            if d.iter().all(|c| c.is_finite()) {
                out.push(Arrow {
                    at: [u as f32 + 0.5, v as f32 + 0.5],
                    dir: [d[a], d[b]],
                });
            }
            u += step;
        }
        v += step;
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::volume::{Dims, Samples};

    fn params(normal: Axis, index: u32) -> SliceParams {
        SliceParams {
            normal,
            index,
            channel: ChannelView::Rgba,
            mapping: Mapping::WindowLevel {
                window: 1.0,
                level: 0.5,
            },
            tf: TransferFunction::grey(),
            overlay: true,
            tiles: 1,
            address: [AddressMode::Clamp; 3],
        }
    }

    fn ramp() -> Volume {
        // value = i + 10 j + 100 k, as f32.
        let d = Dims::new(3, 4, 5);
        let data = (0..60)
            .map(|n| {
                let (i, j, k) = (n % 3, (n / 3) % 4, n / 12);
                (i + 10 * j + 100 * k) as f32
            })
            .collect();
        Volume::new(d, 1, Samples::F32(data)).unwrap()
    }

    #[test]
    fn slices_pick_the_right_voxels() {
        let v = ramp();
        let mut p = params(Axis::Y, 2);
        p.mapping = Mapping::WindowLevel {
            window: 255.0,
            level: 127.5,
        };
        let img = render_slice(&v, &p);
        assert_eq!(img.size, [3, 5], "XZ view is w × d");
        // Pixel (u=1, v=3) is voxel (1, 2, 3) = 1 + 20 + 300 → clamps to white.
        assert_eq!(img.pixels[3 * 3 + 1], Color32::WHITE);
        // Pixel (2, 0) is voxel (2, 2, 0) = 22.
        assert_eq!(img.pixels[2], Color32::from_rgb(22, 22, 22));
        assert_eq!(voxel_of(Axis::X, 2, 3, 4), [2, 3, 4]);
        assert_eq!(slice_size(&v, Axis::X), (4, 5));
    }

    #[test]
    fn overlay_marks_nan_inf_and_negative() {
        let data = vec![
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            -0.5,
            0.5,
            1.0,
            0.0,
            0.0,
        ];
        let v = Volume::new(Dims::new(2, 2, 2), 1, Samples::F32(data.into())).unwrap();
        let img = render_slice(&v, &params(Axis::Z, 0));
        assert_eq!(img.pixels[0], NAN_COLOUR);
        assert_eq!(img.pixels[1], POS_INF_COLOUR);
        assert_eq!(img.pixels[2], NEG_INF_COLOUR);
        assert!(
            img.pixels[3].b() >= 128 && img.pixels[3].r() == 0,
            "{:?}",
            img.pixels[3]
        );
        let mut p = params(Axis::Z, 0);
        p.overlay = false;
        assert_ne!(render_slice(&v, &p).pixels[0], NAN_COLOUR);
    }

    #[test]
    fn channel_isolation_and_tiling() {
        let data = vec![255u8, 0, 128, 64, 0, 255, 0, 255];
        let v = Volume::new(Dims::new(2, 1, 1), 4, Samples::U8(data.into())).unwrap();
        let mut p = params(Axis::Z, 0);
        p.channel = ChannelView::R;
        let img = render_slice(&v, &p);
        assert_eq!(img.pixels, vec![Color32::WHITE, Color32::BLACK]);
        p.channel = ChannelView::A;
        assert_eq!(
            render_slice(&v, &p).pixels[0],
            Color32::from_rgb(64, 64, 64)
        );
        p.channel = ChannelView::Rgba;
        assert_eq!(render_slice(&v, &p).pixels[1], Color32::from_rgb(0, 255, 0));
        p.channel = ChannelView::R;
        p.tiles = 2;
        p.address = [AddressMode::Mirror, AddressMode::Repeat, AddressMode::Clamp];
        let t = render_slice(&v, &p);
        assert_eq!(t.size, [4, 2]);
        let row: Vec<_> = t.pixels[..4].to_vec();
        assert_eq!(
            row,
            vec![
                Color32::WHITE,
                Color32::BLACK,
                Color32::BLACK,
                Color32::WHITE
            ]
        );
        assert!((fold(AddressMode::Mirror, 2.25, 2) - 1.75).abs() < 1e-9);
        assert!((fold(AddressMode::Repeat, 2.25, 2) - 0.25).abs() < 1e-9);
    }

    #[test]
    fn arrows_follow_decoded_vectors() {
        let v = super::super::default_volume::light_vector_volume();
        let a = arrows(&v, Axis::Z, 0, 8).unwrap();
        assert_eq!(a.len(), 16);
        // The light is above the centre: in-plane components point to the centre.
        let first = a[0];
        assert!(first.dir[0] > 0.0 && first.dir[1] > 0.0, "{first:?}");
        assert!(arrows(&ramp(), Axis::Z, 0, 4).is_none());
    }
}
