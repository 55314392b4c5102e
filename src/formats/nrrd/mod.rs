//! NRRD ("nearly raw raster data", teem): reader and writer.
//!
//! Reads attached headers (`.nrrd`) and detached ones (`.nhdr` with a
//! `data file:`), raw, gzip, ASCII and hex encodings, every NRRD scalar type,
//! 1 to 4 axes. A first axis of 1 to 4 non-spatial samples (by `kinds`, or of
//! a 4-axis file without `kinds`) becomes the channels; otherwise a fourth
//! axis is a time series, of which one volume is taken (`--frame`).
//! Spacing is the length of each `space directions` vector, else `spacings`;
//! the origin is `space origin`. Rotations are not kept.
//!
//! NRRD integers are data (CT units, labels, counts), so volumes load with
//! `normalized = false`, except integer colour axes (`RGB-color`,
//! `RGBA-color`, `3-color`, `4-color`), which load normalized. The writer
//! uses the same rule in reverse, so normalization round-trips.

pub mod elements;
mod header;
#[cfg(test)]
mod tests;

use super::{io, FormatError, LoadOptions, Loader, Result};
use crate::volume::{ChannelSemantics, Dims, Grid, SampleType, Samples, Volume};
use elements::{pick_frame, Elem};
use header::{Encoding, Header};
use std::io::Write;
use std::path::Path;

/// Key of the pair that records whether integers are normalized.
const NORMALIZED_KEY: &str = "volscope normalized";
/// Key of the pair that records the channel semantics.
const SEMANTICS_KEY: &str = "volscope semantics";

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
        let bytes = io::map_file(path)?;
        if !bytes.starts_with(b"NRRD") {
            return Err(FormatError::Incompatible("NRRD"));
        }
        let h = header::parse(&bytes)?;
        let layout = Layout::of(&h)?;
        let mut warnings = Vec::new();
        let frame = pick_frame(h.dimension, layout.frames, opts.frame, &mut warnings)?;
        let what = || {
            let s: Vec<String> = h.sizes.iter().map(u64::to_string).collect();
            format!("{} {}", s.join("x"), h.elem.name())
        };
        let total = opts.check_size(what, layout.file_bytes(h.elem))?;
        let frame_bytes = total / layout.frames;
        opts.check_size(
            || format!("one volume of {}", what()),
            layout
                .dims
                .byte_count(layout.channels, h.elem.stored_as().size()),
        )?;
        let detached;
        let region: &[u8] = match &h.data_file {
            Some(name) => {
                detached = io::map_named(&elements::data_path(path, name))?;
                &detached
            }
            None => bytes.get(h.len..).unwrap_or(&[]),
        };
        let region = elements::skip_lines(region, h.line_skip)?;
        let (data, big_endian) = payload(&h, region, total, what, opts)?;
        let start = (frame * frame_bytes) as usize;
        let one = &data[start..start + frame_bytes as usize];
        let samples = h.elem.decode(one, big_endian);
        drop(data);
        let grid = Grid {
            dims: layout.dims,
            spacing: layout.spacing(&h),
            origin: layout.origin(&h),
        };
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
        v.metadata.extend(h.pairs.iter().cloned());
        Ok(v)
    }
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
        Encoding::Gzip => {
            let out = if h.byte_skip == -1 {
                let all = io::decompress(io::Codec::Gzip, region, opts.max_bytes, None)?;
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
                    io::Codec::Gzip,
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
    channels: u8,
    frames: u64,
    colour: bool,
}

fn is_domain(kind: &str) -> bool {
    matches!(kind, "domain" | "space" | "time")
}

impl Layout {
    fn of(h: &Header) -> Result<Layout> {
        let s = &h.sizes;
        if s.contains(&0) {
            return Err(FormatError::invalid(format!(
                "NRRD sizes {} have an axis of size 0",
                s.iter().map(u64::to_string).collect::<Vec<_>>().join(" ")
            )));
        }
        if h.dimension > 4 {
            return Err(FormatError::Unsupported(format!(
                "NRRD files of {} axes (volscope reads 1 to 4)",
                h.dimension
            )));
        }
        let kind0 = h
            .kinds
            .as_ref()
            .and_then(|k| k.first())
            .map(|k| k.to_ascii_lowercase());
        let kind0 = kind0.as_deref();
        // An explicit non-spatial kind on the first axis makes it channels;
        // so does a small first axis of a 4-axis file that does not call it
        // spatial. Otherwise a fourth axis is time.
        let explicit = kind0.is_some_and(|k| !is_domain(k) && k != "???" && k != "none");
        let implicit = h.dimension == 4 && !kind0.is_some_and(is_domain) && s[0] <= 4;
        let channel_axis = h.dimension >= 2 && (explicit || implicit);
        if channel_axis && s[0] > 4 {
            return Err(FormatError::Unsupported(format!(
                "a first axis of {} samples (kind '{}'): a volume has 1 to 4 channels",
                s[0],
                kind0.unwrap_or("none")
            )));
        }
        let first = usize::from(channel_axis);
        let mut space: Vec<usize> = (first..h.dimension).collect();
        let mut frames = 1;
        if space.len() == 4 {
            frames = s[3];
            space.truncate(3);
        }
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
        let channels = if channel_axis { s[0] as u8 } else { 1 };
        let colour = channel_axis
            && kind0
                .is_some_and(|k| matches!(k, "rgb-color" | "rgba-color" | "3-color" | "4-color"));
        Ok(Layout {
            spatial,
            dims: Dims::new(d[0], d[1], d[2]),
            channels,
            frames,
            colour,
        })
    }

    /// Bytes of the whole payload in the file's element type.
    fn file_bytes(&self, elem: Elem) -> Option<u64> {
        self.dims
            .byte_count(self.channels, elem.size())?
            .checked_mul(self.frames)
    }

    fn spacing(&self, h: &Header) -> [f64; 3] {
        self.spatial.map(|ax| {
            let Some(ax) = ax else { return 1.0 };
            let s = if let Some(d) = &h.directions {
                d[ax]
                    .as_ref()
                    .map_or(f64::NAN, |v| v.iter().map(|x| x * x).sum::<f64>().sqrt())
            } else if let Some(sp) = &h.spacings {
                sp[ax].abs()
            } else {
                f64::NAN
            };
            if s.is_finite() && s > 0.0 {
                s
            } else {
                1.0
            }
        })
    }

    fn origin(&self, h: &Header) -> [f64; 3] {
        let o = h.origin.as_deref().unwrap_or(&[]);
        [0, 1, 2].map(|a| o.get(a).copied().unwrap_or(0.0))
    }
}

/// Write `v` (level 0) as an attached-header NRRD, raw or gzip.
///
/// Channels become a first axis (`kinds: RGB-color` / `RGBA-color` for
/// normalized integer colour, `vector` otherwise); spacing and origin are
/// written as axis-aligned `space directions` and `space origin` in a plain
/// 3D space (`space dimension: 3`), which claims no patient orientation. f16
/// samples are written as float, which holds them exactly; the data is
/// little-endian.
pub fn encode(v: &Volume, gzip: bool) -> Result<Vec<u8>> {
    let (ty, data): (&str, std::borrow::Cow<[u8]>) = match v.data() {
        Samples::U8(_) => ("uint8", v.data().as_bytes().into()),
        Samples::I8(_) => ("int8", v.data().as_bytes().into()),
        Samples::U16(_) => ("uint16", v.data().as_bytes().into()),
        Samples::I16(_) => ("int16", v.data().as_bytes().into()),
        Samples::F32(_) => ("float", v.data().as_bytes().into()),
        Samples::F16(_) => (
            "float",
            v.data()
                .convert(SampleType::F32, false)
                .as_bytes()
                .to_vec()
                .into(),
        ),
    };
    for a in 0..3 {
        if !v.grid.spacing[a].is_finite() || !v.grid.origin[a].is_finite() {
            return Err(FormatError::invalid(
                "spacing and origin must be finite to write NRRD",
            ));
        }
    }
    let d = v.dims();
    let c = v.channels;
    let [sx, sy, sz] = v.grid.spacing;
    let [ox, oy, oz] = v.grid.origin;
    let mut h = String::from("NRRD0004\n# Complete NRRD file format specification at:\n# http://teem.sourceforge.net/nrrd/format.html\n");
    h += &format!("type: {ty}\n");
    let (dim, sizes, dirs, kinds) = if c > 1 {
        let kind = match c {
            3 if v.normalized && !v.sample_type().is_float() => "RGB-color",
            4 if v.normalized && !v.sample_type().is_float() => "RGBA-color",
            _ => "vector",
        };
        (4, format!("{c} "), "none ", format!("{kind} "))
    } else {
        (3, String::new(), "", String::new())
    };
    h += &format!("dimension: {dim}\nspace dimension: 3\n");
    h += &format!("sizes: {sizes}{} {} {}\n", d.w, d.h, d.d);
    h += &format!("space directions: {dirs}({sx},0,0) (0,{sy},0) (0,0,{sz})\n");
    h += &format!("kinds: {kinds}domain domain domain\n");
    h += "endian: little\n";
    h += if gzip {
        "encoding: gzip\n"
    } else {
        "encoding: raw\n"
    };
    h += &format!("space origin: ({ox},{oy},{oz})\n");
    // NRRD has no notion of normalized integers or of bx2 vectors: keep
    // both as key/value pairs, which other readers ignore.
    if !v.sample_type().is_float() {
        h += &format!("{NORMALIZED_KEY}:={}\n", v.normalized);
    }
    if v.semantics != ChannelSemantics::default_for(c) {
        if let Ok(serde_json::Value::String(name)) = serde_json::to_value(v.semantics) {
            h += &format!("{SEMANTICS_KEY}:={name}\n");
        }
    }
    h += "\n";
    let mut out = h.into_bytes();
    if gzip {
        let mut e = flate2::write::GzEncoder::new(out, flate2::Compression::default());
        e.write_all(&data)?;
        out = e.finish()?;
    } else {
        out.extend_from_slice(&data);
    }
    Ok(out)
}
