//! NRRD ("nearly raw raster data", teem): reader and writer.
//!
//! Reads attached headers (`.nrrd`) and detached ones (`.nhdr` with a
//! `data file:`), raw, gzip, ASCII and hex encodings, every NRRD scalar type,
//! 1 to 5 axes. `kinds` decide which axes are spatial (without them, a
//! `none` in `space directions`). A leading non-spatial axis of 1 to 4
//! samples becomes the channels; one of more (DTI tensors, DWI lists) gives
//! one component (`--component`, with a warning). A trailing non-spatial
//! axis is a series, of which one volume is taken (`--frame`). The affine is
//! `space directions` (rotations, flips and permutations kept) in the
//! frame `space` names, else the `spacings` diagonal; the origin is
//! `space origin`.
//!
//! NRRD integers are data (CT units, labels, counts), so volumes load with
//! `normalized = false`, except integer colour axes (`RGB-color`,
//! `RGBA-color`, `3-color`, `4-color`), which load normalized. The writer
//! uses the same rule in reverse, so normalization round-trips.

pub mod elements;
mod header;
#[cfg(test)]
mod header_tests;
#[cfg(test)]
mod tests;
mod write;

use super::{io, FormatError, LoadOptions, Loader, Result};
use crate::volume::{
    recipe, ChannelSemantics, Dims, Frame, Grid, Recipe, SampleType, Samples, Volume,
};
use elements::{pick_frame, Elem};
use header::{Encoding, Header};
use std::io::Write;
use std::path::Path;

pub use write::encode;

/// Key of the pair that records whether integers are normalized.
const NORMALIZED_KEY: &str = "volscope normalized";
/// Key of the pair that records the channel semantics.
const SEMANTICS_KEY: &str = "volscope semantics";
/// Metadata keys a bake wrote as plain pairs before the recipe had a key
/// of its own: a file with them still names its bake.
const LEGACY_BAKE_KEYS: [&str; 13] = [
    "kind",
    "domain",
    "sampling",
    "texel format",
    "values",
    "frequency",
    "periodic",
    "permutation",
    "octaves",
    "abs",
    "segment",
    "radius",
    "curve",
];

/// Reader for `.nrrd` and `.nhdr` files.
pub struct NrrdLoader;

impl Loader for NrrdLoader {
    fn name(&self) -> &'static str {
        "nrrd"
    }
    fn sniff(&self, head: &[u8]) -> bool {
        head.starts_with(b"NRRD000")
    }
    fn claims_name(&self, path: &Path) -> bool {
        path.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("nrrd") || e.eq_ignore_ascii_case("nhdr"))
    }
    fn load(&self, path: &Path, opts: &LoadOptions) -> Result<Volume> {
        let bytes = io::map_file_lazy(path, opts.map_min)?;
        if !bytes.starts_with(b"NRRD") {
            return Err(FormatError::Incompatible("NRRD"));
        }
        let h = header::parse(&bytes)?;
        let layout = Layout::of(&h, opts.component)?;
        let mut warnings = Vec::new();
        let frame = pick_frame(h.dimension, layout.frames, opts.frame, &mut warnings)?;
        let what = || {
            let s: Vec<String> = h.sizes.iter().map(u64::to_string).collect();
            format!("{} {}", s.join("x"), h.elem.name())
        };
        // Raw data in one file whose bytes are the samples' (no widening,
        // swap or component to pick) may view the file's map: it is then
        // not held in memory, and the cap does not apply to it.
        let be = h.big_endian.unwrap_or(false);
        let map_as = h.elem.mappable().filter(|_| {
            h.encoding == Encoding::Raw
                && h.data_files.is_empty()
                && layout.component.is_none()
                && (!be || h.elem.size() == 1)
        });
        let detached = match &h.data_file {
            Some(name) if h.data_files.is_empty() => Some(elements::open_data_file(
                path,
                name,
                map_as.is_some(),
                opts.map_min,
            )?),
            _ => None,
        };
        let source = detached.as_ref().unwrap_or(&bytes);
        let backing = map_as.and(source.backing());
        let all = layout.file_bytes(h.elem);
        let total = match (&backing, all) {
            (Some(_), Some(b)) => b,
            _ => opts.check_size(what, all)?,
        };
        let frame_bytes = total / layout.frames;
        let check_frame = || {
            opts.check_size(
                || format!("one volume of {}", what()),
                layout
                    .dims
                    .byte_count(layout.channels, h.elem.stored_as().size()),
            )
        };
        if backing.is_none() {
            check_frame()?;
        }
        let (data, big_endian) = if !h.data_files.is_empty() {
            many_files(&h, path, total, &what, opts)?
        } else {
            let region: &[u8] = match &detached {
                Some(d) => d,
                None => bytes.get(h.len..).unwrap_or(&[]),
            };
            let region = elements::skip_lines(region, h.line_skip)?;
            payload(&h, region, total, what, opts)?
        };
        let start = (frame * frame_bytes) as usize;
        let one = &data[start..start + frame_bytes as usize];
        let mapped = map_as
            .zip(backing)
            .and_then(|(ty, b)| io::view_samples(ty, b, one));
        if mapped.is_none() && map_as.is_some() && source.backing().is_some() {
            // Not aligned for its type (an attached header of odd length):
            // read after all, within the cap.
            opts.check_size(what, all)?;
            check_frame()?;
        }
        let samples = match (mapped, layout.component) {
            (Some(m), _) => m,
            (None, Some(c)) => {
                warnings.push(format!(
                    "{} components per voxel (kind {}); showing component {c} (choose with --component)",
                    layout.per_voxel,
                    h.kinds.as_ref().and_then(|k| k.first()).map_or("none", String::as_str)
                ));
                h.elem.decode(
                    &take_component(one, layout.per_voxel, c, h.elem.size()),
                    big_endian,
                )
            }
            (None, None) => h.elem.decode(one, big_endian),
        };
        drop(data);
        volume(&h, &layout, samples, warnings)
    }
}

/// The volume of the samples read, with the header's flags and metadata
/// (and the pairs volscope writes: normalized, channel semantics).
fn volume(
    h: &Header,
    layout: &Layout,
    samples: Samples,
    mut warnings: Vec<String>,
) -> Result<Volume> {
    let grid = layout.grid(h);
    let mut v = Volume::with_levels(grid, layout.channels, vec![samples])?;
    v.normalized = layout.colour && !h.elem.is_float();
    v.semantics = ChannelSemantics::default_for(layout.channels);
    v.format = if h.data_file.is_some() {
        "nrrd (detached)".into()
    } else {
        "nrrd".into()
    };
    warnings.extend(h.elem.widening_warning());
    v.warnings = warnings;
    v.metadata.push(("type".into(), h.elem.name().into()));
    if let Some(c) = layout.component {
        v.metadata.push(("component".into(), c.to_string()));
        v.metadata
            .push(("components".into(), layout.per_voxel.to_string()));
    }
    if let Some(c) = &h.content {
        v.metadata.push(("content".into(), c.clone()));
    }
    if let Some(s) = &h.space {
        v.metadata.push(("space".into(), s.clone()));
    }
    if let Some(k) = &h.kinds {
        v.metadata.push(("kinds".into(), k.join(" ")));
    }
    for (k, val) in &h.pairs {
        match k.as_str() {
            NORMALIZED_KEY if !h.elem.is_float() => v.normalized = val == "true",
            SEMANTICS_KEY => {
                if let Ok(s) = serde_json::from_value(serde_json::Value::String(val.clone())) {
                    v.semantics = s;
                }
            }
            _ => {}
        }
    }
    let recipe = h.pairs.iter().find(|(k, _)| k == recipe::KEY);
    v.metadata
        .extend(h.pairs.iter().filter(|(k, _)| k != recipe::KEY).cloned());
    let legacy = || {
        let pairs = h.pairs.iter();
        Recipe::new(
            pairs
                .filter(|(k, _)| LEGACY_BAKE_KEYS.contains(&k.as_str()))
                .cloned()
                .collect(),
        )
    };
    if let Some(r) = recipe.map_or_else(legacy, |(_, text)| Recipe::parse(text)) {
        v.set_recipe(r);
    }
    Ok(v)
}

/// The data of `data file: LIST` or a pattern: each file holds an equal
/// share, read with the header's encoding and skips, in the order named.
fn many_files<'a>(
    h: &Header,
    path: &Path,
    total: u64,
    what: &dyn Fn() -> String,
    opts: &LoadOptions,
) -> Result<(std::borrow::Cow<'a, [u8]>, bool)> {
    let n = h.data_files.len() as u64;
    if !total.is_multiple_of(n) {
        return Err(FormatError::invalid(format!(
            "NRRD data of {total} bytes does not split evenly over {n} data files"
        )));
    }
    let share = total / n;
    let mut out = Vec::with_capacity(total as usize);
    let mut big_endian = false;
    for name in &h.data_files {
        let file = elements::data_path(path, name);
        let bytes = io::map_named(&file)?;
        let region = elements::skip_lines(&bytes, h.line_skip)?;
        let (part, be) = payload(h, region, share, || format!("{} in {name}", what()), opts)?;
        big_endian = be;
        out.extend_from_slice(&part);
    }
    Ok((out.into(), big_endian))
}

/// The data bytes in the file's element type, and their byte order.
fn payload<'a>(
    h: &Header,
    region: &'a [u8],
    need: u64,
    what: impl Fn() -> String,
    opts: &LoadOptions,
) -> Result<(std::borrow::Cow<'a, [u8]>, bool)> {
    let be = h.big_endian.unwrap_or(false);
    let have = region.len() as u64;
    let skip = h.byte_skip.max(0) as u64;
    Ok(match h.encoding {
        Encoding::Raw => {
            let start = if h.byte_skip == -1 {
                have.checked_sub(need)
            } else {
                Some(skip).filter(|s| s.checked_add(need).is_some_and(|e| e <= have))
            };
            let start = start.ok_or_else(|| FormatError::Truncated {
                what: what(),
                expected: need.saturating_add(skip),
                actual: have,
            })? as usize;
            (region[start..start + need as usize].into(), be)
        }
        Encoding::Gzip | Encoding::Bzip2 => {
            let codec = if h.encoding == Encoding::Gzip {
                io::Codec::Gzip
            } else {
                io::Codec::Bzip2
            };
            let out = if h.byte_skip == -1 {
                let all = io::decompress(codec, region, opts.max_bytes, None)?;
                let n = all.len() as u64;
                let start = n.checked_sub(need).ok_or_else(|| FormatError::Truncated {
                    what: format!("decompressed {}", what()),
                    expected: need,
                    actual: n,
                })?;
                all[start as usize..].to_vec()
            } else {
                let full = skip.checked_add(need).ok_or_else(|| {
                    FormatError::invalid("NRRD byte skip plus data size overflows")
                })?;
                let mut all = io::decompress(
                    codec,
                    region,
                    opts.max_bytes.saturating_add(skip),
                    Some(full),
                )?;
                all.drain(..skip as usize);
                all
            };
            (out.into(), be)
        }
        Encoding::Ascii => {
            let text = region.get(skip as usize..).unwrap_or(&[]);
            let count = need / h.elem.size() as u64;
            (elements::parse_text(h.elem, text, count)?.into(), false)
        }
        Encoding::Hex => {
            let text = region.get(skip as usize..).unwrap_or(&[]);
            (elements::parse_hex(text, need)?.into(), be)
        }
    })
}

/// Which file axes are channels, space and time.
#[derive(Debug)]
struct Layout {
    /// File axes of x, y, z (None where the file has fewer).
    spatial: [Option<usize>; 3],
    dims: Dims,
    /// Channels of the loaded volume.
    channels: u8,
    /// Samples per voxel in the file: `channels`, or the size of a leading
    /// axis of more than 4 components, of which one is taken.
    per_voxel: u64,
    /// The component taken when `per_voxel` > 4.
    component: Option<u64>,
    frames: u64,
    colour: bool,
}

impl Layout {
    /// Which axes are spatial. `kinds` decide where they say domain or not;
    /// without `kinds`, a `none` in `space directions` marks the non-spatial
    /// axis; with neither, a small first axis of a 4-axis file is channels
    /// and a fourth axis otherwise time, and a first axis of 2 to 4 of a
    /// 3-axis file with no space fields is channels.
    fn spatial_axes(h: &Header) -> Vec<bool> {
        let n = h.dimension;
        let kinds: Option<Vec<String>> = h
            .kinds
            .as_ref()
            .map(|k| k.iter().map(|k| k.to_ascii_lowercase()).collect());
        let decided_by_kinds = kinds
            .as_ref()
            .is_some_and(|k| k.iter().any(|k| k != "???" && k != "none"));
        if let (true, Some(k)) = (decided_by_kinds, &kinds) {
            // `time` is a domain but not space: it is the frame axis.
            return k
                .iter()
                .enumerate()
                .map(|(ax, k)| match k.as_str() {
                    "domain" | "space" => true,
                    "???" | "none" => h
                        .directions
                        .as_ref()
                        .map_or(ax < 3, |d| d.get(ax).is_some_and(Option::is_some)),
                    _ => false,
                })
                .collect();
        }
        if let Some(d) = &h.directions {
            return (0..n)
                .map(|ax| d.get(ax).is_some_and(Option::is_some))
                .collect();
        }
        // A 3-axis file that says nothing of its axes (no kinds, no space
        // fields) with a fastest axis of 2 to 4 is an image with channels,
        // as VTK reads it.
        let image_with_channels =
            n == 3 && h.kinds.is_none() && h.space.is_none() && (2..=4).contains(&h.sizes[0]);
        let first_is_channels = (n == 4 && h.sizes[0] <= 4) || image_with_channels;
        (0..n)
            .map(|ax| if first_is_channels { ax > 0 } else { ax < 3 })
            .collect()
    }

    fn of(h: &Header, component: usize) -> Result<Layout> {
        let s = &h.sizes;
        if s.contains(&0) {
            return Err(FormatError::invalid(format!(
                "NRRD sizes {} have an axis of size 0",
                s.iter().map(u64::to_string).collect::<Vec<_>>().join(" ")
            )));
        }
        if h.dimension > 5 {
            return Err(FormatError::Unsupported(format!(
                "NRRD files of {} axes (volscope reads 1 to 5: components, three of space, time)",
                h.dimension
            )));
        }
        let kind_of = |ax: usize| {
            h.kinds
                .as_ref()
                .and_then(|k| k.get(ax))
                .map(|k| k.to_ascii_lowercase())
        };
        let is_space = Self::spatial_axes(h);
        let mut space: Vec<usize> = (0..h.dimension).filter(|&ax| is_space[ax]).collect();
        let mut rest: Vec<usize> = (0..h.dimension).filter(|&ax| !is_space[ax]).collect();
        if space.len() > 3 {
            // A fourth domain axis without a kind is time.
            rest.extend(space.drain(3..));
            rest.sort_unstable();
        }
        // The non-spatial axes: at most a leading one (channels or
        // components) and a trailing one (frames).
        let lead = (h.dimension >= 2 && rest.first() == Some(&0)).then_some(0);
        let trail: Vec<usize> = rest
            .iter()
            .copied()
            .filter(|&ax| Some(ax) != lead)
            .collect();
        let trail = match trail.as_slice() {
            [] => None,
            [t] if *t == h.dimension - 1 => Some(*t),
            _ => {
                return Err(FormatError::Unsupported(format!(
                    "NRRD non-spatial axes {} (kinds {}): volscope reads a leading component axis and a trailing time axis",
                    rest.iter().map(usize::to_string).collect::<Vec<_>>().join(", "),
                    h.kinds.as_ref().map_or("none".into(), |k| k.join(" "))
                )))
            }
        };
        let kind0 = kind_of(0);
        let (channels, per_voxel, comp) = match lead {
            None => (1u8, 1u64, None),
            Some(_) if s[0] <= 4 => (s[0] as u8, s[0], None),
            Some(_) => {
                let c = component as u64;
                if c >= s[0] {
                    return Err(FormatError::invalid(format!(
                        "--component {component} is out of range: the file has {} components (0 to {})",
                        s[0],
                        s[0] - 1
                    )));
                }
                (1, s[0], Some(c))
            }
        };
        let mut spatial = [None; 3];
        let mut d = [1u32; 3];
        for (a, &ax) in space.iter().enumerate() {
            spatial[a] = Some(ax);
            d[a] = u32::try_from(s[ax]).map_err(|_| {
                FormatError::invalid(format!(
                    "NRRD axis {ax} has {} samples; volscope takes at most {}",
                    s[ax],
                    u32::MAX
                ))
            })?;
        }
        let colour = lead.is_some()
            && comp.is_none()
            && kind0
                .as_deref()
                .is_some_and(|k| matches!(k, "rgb-color" | "rgba-color" | "3-color" | "4-color"));
        Ok(Layout {
            spatial,
            dims: Dims::new(d[0], d[1], d[2]),
            channels,
            per_voxel,
            component: comp,
            frames: trail.map_or(1, |t| s[t]),
            colour,
        })
    }

    /// Bytes of the whole payload in the file's element type.
    fn file_bytes(&self, elem: Elem) -> Option<u64> {
        self.dims
            .byte_count(1, elem.size())?
            .checked_mul(self.per_voxel)?
            .checked_mul(self.frames)
    }

    /// The world placement: `space directions` as the affine's columns in
    /// the file's `space` (rotations, flips and permutations kept), else a
    /// `spacings` diagonal; `space origin` as the translation.
    fn grid(&self, h: &Header) -> Grid {
        let frame = h
            .space
            .as_deref()
            .and_then(Frame::from_nrrd_space)
            .unwrap_or(Frame::None);
        let cols = self.spatial.map(|ax| {
            let Some(ax) = ax else { return [0.0; 3] };
            if let Some(Some(v)) = h.directions.as_ref().and_then(|d| d.get(ax)) {
                [0, 1, 2].map(|r| v.get(r).copied().unwrap_or(0.0))
            } else {
                [0.0; 3]
            }
        });
        let mut cols = cols;
        for (a, col) in cols.iter_mut().enumerate() {
            if col.iter().all(|&x| x == 0.0) {
                let sp = self.spatial[a]
                    .and_then(|ax| h.spacings.as_ref().and_then(|s| s.get(ax).copied()))
                    .filter(|s| s.is_finite() && *s != 0.0)
                    .map_or(1.0, f64::abs);
                col[a] = sp;
            }
        }
        let o = h.origin.as_deref().unwrap_or(&[]);
        let origin = [0, 1, 2].map(|a| o.get(a).copied().unwrap_or(0.0));
        Grid::from_columns(self.dims, cols, origin, frame)
    }
}

/// The NRRD `space` value of a frame (None: no frame, written as a bare
/// `space dimension`).
fn nrrd_space(f: Frame) -> Option<&'static str> {
    Some(match f {
        Frame::None => return None,
        Frame::Ras => "right-anterior-superior",
        Frame::Las => "left-anterior-superior",
        Frame::Lps => "left-posterior-superior",
        Frame::ScannerXyz => "scanner-xyz",
        Frame::RightHanded => "3D-right-handed",
        Frame::LeftHanded => "3D-left-handed",
    })
}

/// One component of interleaved `per`-sample voxels, as raw bytes.
fn take_component(data: &[u8], per: u64, comp: u64, size: usize) -> Vec<u8> {
    let stride = per as usize * size;
    let at = comp as usize * size;
    data.chunks_exact(stride)
        .flat_map(|v| &v[at..at + size])
        .copied()
        .collect()
}
