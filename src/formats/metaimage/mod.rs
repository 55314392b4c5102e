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
//! `Origin`). A `TransformMatrix` is shown as metadata, not applied.
//!
//! The writer produces `.mha` (`ElementDataFile = LOCAL`), raw or zlib.

mod header;
#[cfg(test)]
mod tests;

use super::nrrd::elements::{self, pick_frame, Elem};
use super::{io, FormatError, LoadOptions, Loader, Result};
use crate::volume::{ChannelSemantics, Dims, Grid, SampleType, Samples, Volume};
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
        let bytes = io::map_file(path)?;
        let h = header::parse(&bytes)?;
        let nd = h.dim_size.len();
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
        let dims = Dims::new(d[0], d[1], d[2]);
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
        let total = opts.check_size(
            what,
            dims.byte_count(channels, h.elem.size())
                .and_then(|b| b.checked_mul(frames)),
        )?;
        opts.check_size(
            || format!("one volume of {}", what()),
            dims.byte_count(channels, h.elem.stored_as().size()),
        )?;
        let detached;
        let region: &[u8] = match &h.data_file {
            DataFile::Local => bytes.get(h.len..).unwrap_or(&[]),
            DataFile::File(name) => {
                detached = io::map_named(&elements::data_path(path, name))?;
                if h.header_size > 0 {
                    detached.get(h.header_size as usize..).unwrap_or(&[])
                } else {
                    &detached
                }
            }
        };
        let data = payload(&h, region, total, what, opts)?;
        let frame_bytes = total / frames;
        let start = (frame * frame_bytes) as usize;
        let one = &data[start..start + frame_bytes as usize];
        let big_endian = h.big_endian && h.binary;
        let samples = h.elem.decode(one, big_endian);
        let mut spacing = [1.0; 3];
        let mut origin = [0.0; 3];
        for a in 0..nd.min(3) {
            if let Some(s) = h.spacing.as_ref().and_then(|s| s.get(a)) {
                if *s != 0.0 {
                    spacing[a] = s.abs();
                }
            }
            if let Some(o) = h.origin.as_ref().and_then(|o| o.get(a)) {
                origin[a] = *o;
            }
        }
        let grid = Grid {
            dims,
            spacing,
            origin,
        };
        let mut v = Volume::with_levels(grid, channels, vec![samples])?;
        v.normalized = channels >= 3 && h.elem == Elem::U8;
        v.semantics = ChannelSemantics::default_for(channels);
        v.format = match h.data_file {
            DataFile::Local => "mha".into(),
            DataFile::File(_) => "mhd".into(),
        };
        warnings.extend(h.elem.widening_warning());
        v.warnings = warnings;
        v.metadata.push(("type".into(), h.elem.name().into()));
        v.metadata.extend(h.extra.iter().cloned());
        Ok(v)
    }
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
) -> Result<std::borrow::Cow<'a, [u8]>> {
    let have = region.len() as u64;
    if !h.binary {
        let count = need / h.elem.size() as u64;
        return Ok(elements::parse_text(h.elem, region, count)?.into());
    }
    if h.compressed {
        let comp = match h.compressed_size {
            Some(n) if n > have => {
                return Err(FormatError::Truncated {
                    what: format!("compressed data of {}", what()),
                    expected: n,
                    actual: have,
                })
            }
            Some(n) => &region[..n as usize],
            None => region,
        };
        return Ok(io::decompress(io::Codec::Zlib, comp, opts.max_bytes, Some(need))?.into());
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

/// Write `v` (level 0) as a `.mha` file with the data after the header,
/// zlib-compressed when `compress`. f16 samples are written as MET_FLOAT,
/// which holds them exactly; the data is little-endian.
pub fn encode(v: &Volume, compress: bool) -> Result<Vec<u8>> {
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
    if v.grid
        .spacing
        .iter()
        .chain(&v.grid.origin)
        .any(|x| !x.is_finite())
    {
        return Err(FormatError::invalid(
            "spacing and origin must be finite to write MetaImage",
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
    let [sx, sy, sz] = v.grid.spacing;
    let [ox, oy, oz] = v.grid.origin;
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
    h += "TransformMatrix = 1 0 0 0 1 0 0 0 1\n";
    h += &format!("Offset = {ox} {oy} {oz}\n");
    h += "CenterOfRotation = 0 0 0\n";
    h += &format!("ElementSpacing = {sx} {sy} {sz}\n");
    h += &format!("DimSize = {} {} {}\n", d.w, d.h, d.d);
    if v.channels > 1 {
        h += &format!("ElementNumberOfChannels = {}\n", v.channels);
    }
    h += &format!("ElementType = {ty}\nElementDataFile = LOCAL\n");
    let mut out = h.into_bytes();
    out.extend_from_slice(&data);
    Ok(out)
}
