//! MetaImage (ITK MetaIO): `.mha` with the data after the header, `.mhd`
//! with the data in a file beside it. Reads every MET_ scalar type, 1 to 4
//! dimensions (a fourth is a time series: one volume is taken, `--frame`),
//! 1 to 4 channels, zlib-compressed data, ASCII data, either byte order,
//! `HeaderSize` (including -1) for separate data files.
//!
//! MetaImage holds medical and scientific data, so integers load with
//! `normalized = false`; the exception is 3- or 4-channel MET_UCHAR, which
//! is how ITK writes RGB(A) colour, and loads normalized. Spacing is
//! `ElementSpacing` (else `ElementSize`), the origin `Offset` (or `Position`,
//! `Origin`), the rotation `TransformMatrix` and the frame
//! `AnatomicalOrientation`.
//!
//! The writer produces `.mha` (`ElementDataFile = LOCAL`), raw or zlib.

mod header;
#[cfg(test)]
mod tests;

use super::nrrd::elements::{self, pick_frame, Elem};
use super::{io, FormatError, LoadOptions, Loader, Result};
use crate::volume::{
    recipe, ChannelSemantics, Dims, Frame, Grid, Recipe, SampleType, Samples, Volume,
};
use header::DataFile;
use std::io::Write;
use std::path::Path;

/// Reader for `.mha` and `.mhd` files.
pub struct MetaImageLoader;

/// True when `head`, after white space, starts with a MetaImage key.
fn looks_like_metaimage(head: &[u8]) -> bool {
    let start = head
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(head.len());
    let h = &head[start..];
    let starts = |k: &[u8]| h.len() >= k.len() && h[..k.len()].eq_ignore_ascii_case(k);
    starts(b"ObjectType") || starts(b"NDims")
}

impl Loader for MetaImageLoader {
    fn name(&self) -> &'static str {
        "metaimage"
    }
    fn sniff(&self, head: &[u8]) -> bool {
        looks_like_metaimage(head)
    }
    fn claims_name(&self, path: &Path) -> bool {
        path.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("mha") || e.eq_ignore_ascii_case("mhd"))
    }
    fn load(&self, path: &Path, opts: &LoadOptions) -> Result<Volume> {
        let bytes = io::map_file_lazy(path, opts.map_min)?;
        let h = header::parse(&bytes)?;
        let nd = h.dim_size.len();
        let dims = volume_dims(&h)?;
        let frames = h.dim_size.get(3).copied().unwrap_or(1);
        let channels = h.channels as u8;
        let mut warnings = Vec::new();
        let frame = pick_frame(nd, frames, opts.frame, &mut warnings)?;
        let what = || {
            let c = if channels > 1 {
                format!(" x{channels}")
            } else {
                String::new()
            };
            format!("{} {}{c}", join(&h.dim_size), h.elem.name())
        };
        // Uncompressed binary data whose bytes are the samples' may view
        // the file's map: it is then not held in memory, and the cap does
        // not apply to it (see `LoadOptions::map_min`).
        let big_endian = h.big_endian && h.binary;
        let map_as = h
            .elem
            .mappable()
            .filter(|_| h.binary && !h.compressed && (!big_endian || h.elem.size() == 1));
        let detached = match &h.data_file {
            DataFile::Local => None,
            DataFile::File(name) => Some(elements::open_data_file(
                path,
                name,
                map_as.is_some(),
                opts.map_min,
            )?),
        };
        let backing = map_as.and(detached.as_ref().unwrap_or(&bytes).backing());
        let all = dims
            .byte_count(channels, h.elem.size())
            .and_then(|b| b.checked_mul(frames));
        let total = match (&backing, all) {
            (Some(_), Some(b)) => b,
            _ => opts.check_size(what, all)?,
        };
        let check_frame = || {
            opts.check_size(
                || format!("one volume of {}", what()),
                dims.byte_count(channels, h.elem.stored_as().size()),
            )
        };
        if backing.is_none() {
            check_frame()?;
        }
        let region: &[u8] = match &detached {
            None => bytes.get(h.len..).unwrap_or(&[]),
            Some(d) if h.header_size > 0 => d.get(h.header_size as usize..).unwrap_or(&[]),
            Some(d) => d,
        };
        let data = payload(&h, region, total, what, opts, &mut warnings)?;
        let frame_bytes = total / frames;
        let start = (frame * frame_bytes) as usize;
        let one = &data[start..start + frame_bytes as usize];
        let mapped = map_as
            .zip(backing.clone())
            .and_then(|(ty, b)| io::view_samples(ty, b, one));
        if mapped.is_none() && backing.is_some() {
            // Not aligned for its type (an attached header of odd length):
            // read after all, within the cap.
            opts.check_size(what, all)?;
            check_frame()?;
        }
        let samples = match mapped {
            Some(m) => m,
            None => h.elem.decode(one, big_endian),
        };
        let grid = grid_of(&h, dims, &mut warnings);
        let v = Volume::with_levels(grid, channels, vec![samples])?;
        Ok(describe(v, &h, warnings))
    }
}

/// DimSize's first three axes as the volume's size; none may be 0.
fn volume_dims(h: &header::Header) -> Result<Dims> {
    if h.dim_size.contains(&0) {
        return Err(FormatError::invalid(format!(
            "MetaImage DimSize {} has an axis of size 0",
            join(&h.dim_size)
        )));
    }
    let mut d = [1u32; 3];
    for (a, &s) in h.dim_size.iter().take(3).enumerate() {
        d[a] = u32::try_from(s).map_err(|_| {
            FormatError::invalid(format!(
                "MetaImage DimSize {s} is larger than volscope takes ({})",
                u32::MAX
            ))
        })?;
    }
    Ok(Dims::new(d[0], d[1], d[2]))
}

/// The volume's flags, warnings and metadata.
fn describe(mut v: Volume, h: &header::Header, mut warnings: Vec<String>) -> Volume {
    let channels = v.channels;
    v.normalized = channels >= 3 && h.elem == Elem::U8;
    v.semantics = ChannelSemantics::default_for(channels);
    v.format = match h.data_file {
        DataFile::Local => "mha".into(),
        DataFile::File(_) => "mhd".into(),
    };
    warnings.extend(h.elem.widening_warning());
    v.warnings = warnings;
    v.metadata.push(("type".into(), h.elem.name().into()));
    let is_recipe = |k: &str| k == recipe::METAIMAGE_KEY;
    v.metadata
        .extend(h.extra.iter().filter(|(k, _)| !is_recipe(k)).cloned());
    let recorded = h.extra.iter().find(|(k, _)| is_recipe(k));
    if let Some(r) = recorded.and_then(|(_, text)| Recipe::parse(text)) {
        v.set_recipe(r);
    }
    v
}

fn join(s: &[u64]) -> String {
    s.iter().map(u64::to_string).collect::<Vec<_>>().join("x")
}

/// The data bytes (little-endian for ASCII data, else as stored).
fn payload<'a>(
    h: &header::Header,
    region: &'a [u8],
    need: u64,
    what: impl Fn() -> String,
    opts: &LoadOptions,
    warnings: &mut Vec<String>,
) -> Result<std::borrow::Cow<'a, [u8]>> {
    let have = region.len() as u64;
    if !h.binary {
        let count = need / h.elem.size() as u64;
        return Ok(elements::parse_text(h.elem, region, count)?.into());
    }
    if h.compressed {
        // The zlib stream says where it ends; ITK's readers trust it over
        // `CompressedDataSize`, which some writers get wrong, so volscope
        // reads the stream and warns when the two disagree.
        if let Some(n) = h.compressed_size.filter(|&n| n != have) {
            warnings.push(format!(
                "CompressedDataSize = {n} disagrees with the {have} bytes of compressed data; the zlib stream is read to its end"
            ));
        }
        return Ok(
            io::decompress(io::Codec::Zlib, region, opts.max_bytes, Some(need))
                .map_err(|e| match e {
                    FormatError::Truncated {
                        expected, actual, ..
                    } => FormatError::Truncated {
                        what: format!("zlib data of {}", what()),
                        expected,
                        actual,
                    },
                    e => e,
                })?
                .into(),
        );
    }
    let start = if h.header_size == -1 {
        have.checked_sub(need)
    } else {
        Some(0).filter(|_| need <= have)
    };
    let start = start.ok_or_else(|| FormatError::Truncated {
        what: what(),
        expected: need,
        actual: have,
    })? as usize;
    Ok(region[start..start + need as usize].into())
}

/// The placement: `TransformMatrix` (each group of three numbers is the
/// unit direction of one axis, as ITK's MetaImageIO reads it), scaled by
/// `ElementSpacing`, with `Offset` as the origin. `AnatomicalOrientation`
/// names the frame (`RAI` is LPS, ITK's); without it the frame is none,
/// though ITK would take LPS.
fn grid_of(h: &header::Header, dims: Dims, warnings: &mut Vec<String>) -> Grid {
    let nd = h.dim_size.len().min(3);
    let mut spacing = [1.0; 3];
    let mut origin = [0.0; 3];
    for a in 0..nd {
        if let Some(s) = h.spacing.as_ref().and_then(|s| s.get(a)) {
            if *s != 0.0 {
                spacing[a] = s.abs();
            }
        }
        if let Some(o) = h.origin.as_ref().and_then(|o| o.get(a)) {
            origin[a] = *o;
        }
    }
    let mut cols = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    if let Some(m) = &h.transform {
        let n = h.dim_size.len();
        if m.len() == n * n && n >= 2 {
            for a in 0..nd {
                for r in 0..nd {
                    cols[a][r] = m[a * n + r];
                }
                if n == 2 {
                    cols[a][2] = 0.0;
                }
            }
        } else {
            warnings.push(format!(
                "TransformMatrix has {} numbers where {n} axes need {}: it is ignored",
                m.len(),
                n * n
            ));
        }
    }
    let cols = [0, 1, 2].map(|a| cols[a].map(|x| x * spacing[a]));
    let frame = h
        .orientation
        .as_deref()
        .and_then(Frame::from_metaimage_orientation)
        .unwrap_or(Frame::None);
    Grid::from_columns(dims, cols, origin, frame)
}

/// The grid in LPS for an anatomical frame; as it is otherwise, with the
/// frame dropped (and said) when MetaImage has no way to name it.
fn lps_grid(g: &Grid, warnings: &mut Vec<String>) -> Grid {
    g.in_frame(Frame::Lps).unwrap_or_else(|| {
        if g.frame != Frame::None {
            warnings.push(format!(
                "MetaImage cannot name the frame {}: written without AnatomicalOrientation",
                g.frame.name()
            ));
        }
        Grid {
            frame: Frame::None,
            ..*g
        }
    })
}

/// Write `v` (level 0) as a `.mha` file with the data after the header,
/// zlib-compressed when `compress`. f16 samples are written as MET_FLOAT,
/// which holds them exactly; the data is little-endian.
pub fn encode(v: &Volume, compress: bool) -> Result<Vec<u8>> {
    encode_with(v, compress, &mut Vec::new())
}

/// [`encode`], saying what MetaImage could not keep. Its world is ITK's
/// LPS: a RAS or LAS volume is turned into LPS (the same placement) and
/// written with `AnatomicalOrientation`; a frame with no anatomy (scanner
/// axes, a handed 3D space) is written without one, with a warning.
pub fn encode_with(v: &Volume, compress: bool, warnings: &mut Vec<String>) -> Result<Vec<u8>> {
    let (ty, data): (&str, std::borrow::Cow<[u8]>) = match v.data() {
        Samples::U8(_) => ("MET_UCHAR", v.data().as_bytes().into()),
        Samples::I8(_) => ("MET_CHAR", v.data().as_bytes().into()),
        Samples::U16(_) => ("MET_USHORT", v.data().as_bytes().into()),
        Samples::I16(_) => ("MET_SHORT", v.data().as_bytes().into()),
        Samples::F32(_) => ("MET_FLOAT", v.data().as_bytes().into()),
        Samples::F16(_) => (
            "MET_FLOAT",
            v.data()
                .convert(SampleType::F32, false)
                .as_bytes()
                .to_vec()
                .into(),
        ),
    };
    let g = lps_grid(&v.grid, warnings);
    if [g.column(0), g.column(1), g.column(2)]
        .iter()
        .flatten()
        .chain(&g.origin)
        .any(|x| !x.is_finite())
    {
        return Err(FormatError::invalid(
            "spacing, directions and origin must be finite to write MetaImage",
        ));
    }
    let data: std::borrow::Cow<[u8]> = if compress {
        let mut e = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        e.write_all(&data)?;
        e.finish()?.into()
    } else {
        data
    };
    let d = v.dims();
    let [sx, sy, sz] = g.spacing;
    let [ox, oy, oz] = g.origin;
    let mut h = String::from(
        "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n",
    );
    if compress {
        h += &format!(
            "CompressedData = True\nCompressedDataSize = {}\n",
            data.len()
        );
    } else {
        h += "CompressedData = False\n";
    }
    let m: Vec<String> = g
        .directions
        .iter()
        .flatten()
        .map(|x| x.to_string())
        .collect();
    h += &format!("TransformMatrix = {}\n", m.join(" "));
    h += &format!("Offset = {ox} {oy} {oz}\n");
    h += "CenterOfRotation = 0 0 0\n";
    if let Some(codes) = g.axis_codes() {
        // ITK names the side each axis comes from: the opposite of the
        // direction it runs toward.
        let from: String = codes
            .iter()
            .map(|c| match c {
                'L' => 'R',
                'R' => 'L',
                'A' => 'P',
                'P' => 'A',
                'S' => 'I',
                _ => 'S',
            })
            .collect();
        h += &format!("AnatomicalOrientation = {from}\n");
    }
    h += &format!("ElementSpacing = {sx} {sy} {sz}\n");
    h += &format!("DimSize = {} {} {}\n", d.w, d.h, d.d);
    if v.channels > 1 {
        h += &format!("ElementNumberOfChannels = {}\n", v.channels);
    }
    if let Some(r) = &v.recipe {
        h += &format!("{} = {}\n", recipe::METAIMAGE_KEY, r.to_json());
    }
    h += &format!("ElementType = {ty}\nElementDataFile = LOCAL\n");
    let mut out = h.into_bytes();
    out.extend_from_slice(&data);
    Ok(out)
}
