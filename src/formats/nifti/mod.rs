//! NIfTI-1 and NIfTI-2 single files (`.nii`), plain or gzip (`.nii.gz`).
//!
//! Reads either byte order; uint8, int8, int16, uint16 as they are; int32,
//! uint32, int64, uint64 and float64 as f32 (with a warning); RGB24/RGBA32
//! as 3/4 normalized u8 channels. A `scl_slope` other than 0 (unset) or
//! 1-with-intercept-0 turns the data into f32 physical values
//! `slope · x + inter`. The placement follows nibabel's rule: the sform when
//! `sform_code` > 0, else the qform (quaternion, qfac and pixdim) when
//! `qform_code` > 0, both in RAS; else the pixdim diagonal at 0 with no
//! frame (NIfTI's method 1). Rotations and flips are kept. Files of 4 or more
//! dimensions are time series: one volume is taken (`--frame`), with a
//! warning.
//!
//! Integers are physical values here (scanner units), so volumes load with
//! `normalized = false`. Header/image pairs (`.hdr` + `.img`, Analyze 7.5
//! too) are read by [`pair`] with the same rules. The writer is in
//! [`write`].

mod extension;
mod header;
pub mod pair;
#[cfg(test)]
mod pair_tests;
#[cfg(test)]
mod tests;
mod write;

pub use write::encode;

use super::nrrd::elements::{pick_frame, Elem};
use super::{io, FormatError, LoadOptions, Loader, Result};
use crate::volume::{ChannelSemantics, Dims, Frame, Grid, Volume};
use header::Header;
use std::io::Read;
use std::path::Path;

/// Reader for `.nii` and `.nii.gz` files.
pub struct NiftiLoader;

const GZIP_MAGIC: [u8; 2] = [0x1f, 0x8b];

fn name_is_nifti(path: &Path) -> bool {
    let n = path
        .file_name()
        .and_then(|n| n.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    n.ends_with(".nii") || n.ends_with(".nii.gz")
}

impl Loader for NiftiLoader {
    fn name(&self) -> &'static str {
        "nifti"
    }
    fn sniff(&self, head: &[u8]) -> bool {
        header::sniff(head)
    }
    fn claims_name(&self, path: &Path) -> bool {
        name_is_nifti(path)
            || (path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("gz"))
                && !pair::is_pair_name(path))
    }
    fn load(&self, path: &Path, opts: &LoadOptions) -> Result<Volume> {
        let bytes = io::map_file_lazy(path, opts.map_min)?;
        let gz = bytes.starts_with(&GZIP_MAGIC);
        let head = if gz {
            gunzip_head(&bytes, header::N2_LEN + 4)?
        } else {
            bytes[..bytes.len().min(header::N2_LEN + 4)].to_vec()
        };
        let Some((version, be)) = header::detect(&head) else {
            if !name_is_nifti(path) {
                return Err(FormatError::Incompatible("NIfTI"));
            }
            return Err(FormatError::invalid(format!(
                "no NIfTI header: the first 4 bytes{} are not sizeof_hdr 348 (NIfTI-1) or 540 (NIfTI-2)",
                if gz { " after gunzip" } else { "" }
            )));
        };
        let h = header::parse(&head, version, be)?;
        load_with(&h, &bytes, bytes.backing().filter(|_| !gz), gz, opts)
    }
}

/// The qform's columns and offset: nifti1.h's quaternion-to-matrix rule,
/// with `qfac = pixdim[0]` (−1 flips k; 0 is read as 1, as nibabel does).
fn qform_columns(h: &Header) -> [[f64; 3]; 3] {
    let [mut b, mut c, mut d] = h.quatern;
    // nifti1_io: when a is lost to rounding (a rotation by 180°), the
    // stored (b, c, d) is renormalised and a is 0, not sqrt(rounding noise).
    let n2 = b * b + c * c + d * d;
    let a = if 1.0 - n2 < 1e-7 {
        let k = 1.0 / n2.sqrt();
        (b, c, d) = (b * k, c * k, d * k);
        0.0
    } else {
        (1.0 - n2).sqrt()
    };
    let r = [
        [
            a * a + b * b - c * c - d * d,
            2.0 * (b * c - a * d),
            2.0 * (b * d + a * c),
        ],
        [
            2.0 * (b * c + a * d),
            a * a + c * c - b * b - d * d,
            2.0 * (c * d - a * b),
        ],
        [
            2.0 * (b * d - a * c),
            2.0 * (c * d + a * b),
            a * a + d * d - c * c - b * b,
        ],
    ];
    let qfac = if h.pixdim[0] < 0.0 { -1.0 } else { 1.0 };
    let zoom = [h.pixdim[1], h.pixdim[2], h.pixdim[3] * qfac].map(|p| {
        if p.is_finite() && p != 0.0 {
            p
        } else {
            1.0
        }
    });
    // Column a of R·diag(zoom).
    [0, 1, 2].map(|col| [0, 1, 2].map(|row| r[row][col] * zoom[col]))
}

/// World placement of a NIfTI volume (see the module doc for the rule).
fn grid_of(h: &Header, dims: Dims, warnings: &mut Vec<String>) -> Grid {
    if h.analyze {
        return analyze_grid(h, dims);
    }
    let finite = |m: &[[f64; 4]; 3]| m.iter().flatten().all(|x| x.is_finite());
    if h.sform_code > 0
        && finite(&h.srow)
        && h.srow.iter().any(|r| r[..3].iter().any(|&x| x != 0.0))
    {
        let cols = [0, 1, 2].map(|a| [h.srow[0][a], h.srow[1][a], h.srow[2][a]]);
        let origin = [h.srow[0][3], h.srow[1][3], h.srow[2][3]];
        return Grid::from_columns(dims, cols, origin, Frame::Ras);
    }
    if h.sform_code > 0 {
        warnings.push("the sform is not finite or is all zero: the qform or pixdim is used".into());
    }
    if h.qform_code > 0 && h.quatern.iter().chain(&h.qoffset).all(|x| x.is_finite()) {
        return Grid::from_columns(dims, qform_columns(h), h.qoffset, Frame::Ras);
    }
    let spacing = [1, 2, 3].map(|a| {
        let p = h.pixdim[a].abs();
        if a <= h.dims.len() && p.is_finite() && p > 0.0 {
            p
        } else {
            1.0
        }
    });
    Grid::axis_aligned(dims, spacing, [0.0; 3])
}

/// nibabel's `AnalyzeImage` placement (`shape_zoom_affine` with its x
/// flip): the pixdim diagonal, x negated (Analyze is radiological), with
/// the volume's centre at the world origin.
fn analyze_grid(h: &Header, dims: Dims) -> Grid {
    let n = [dims.w, dims.h, dims.d];
    let zoom = [1, 2, 3].map(|a| {
        let p = h.pixdim[a];
        if a <= h.dims.len() && p.is_finite() && p != 0.0 {
            p
        } else {
            1.0
        }
    });
    let z = [-zoom[0], zoom[1], zoom[2]];
    let cols = [0, 1, 2].map(|a| {
        let mut c = [0.0; 3];
        c[a] = z[a];
        c
    });
    let origin = [0, 1, 2].map(|a| -((n[a] as f64 - 1.0) / 2.0) * z[a]);
    Grid::from_columns(dims, cols, origin, Frame::Ras)
}

/// The first `n` bytes of a gzip stream (fewer if it is shorter).
fn gunzip_head(data: &[u8], n: usize) -> Result<Vec<u8>> {
    let mut out = Vec::with_capacity(n);
    flate2::read::MultiGzDecoder::new(data)
        .take(n as u64)
        .read_to_end(&mut out)
        .map_err(|e| FormatError::invalid(format!("gzip data is corrupt or truncated: {e}")))?;
    Ok(out)
}

/// Element type and channel count of a NIfTI datatype code.
fn datatype(code: i16) -> Result<(Elem, u8)> {
    Ok(match code {
        2 => (Elem::U8, 1),
        4 => (Elem::I16, 1),
        8 => (Elem::I32, 1),
        16 => (Elem::F32, 1),
        64 => (Elem::F64, 1),
        128 => (Elem::U8, 3),
        256 => (Elem::I8, 1),
        512 => (Elem::U16, 1),
        768 => (Elem::U32, 1),
        1024 => (Elem::I64, 1),
        1280 => (Elem::U64, 1),
        2304 => (Elem::U8, 4),
        _ => {
            let name = match code {
                0 => "unknown",
                1 => "binary",
                32 => "complex64",
                1536 => "float128",
                1792 => "complex128",
                2048 => "complex256",
                _ => "not a NIfTI type",
            };
            return Err(FormatError::Unsupported(format!(
                "NIfTI datatype {code} ({name})"
            )));
        }
    })
}

/// `backing`: the uncompressed file's map, where level 0 may view it.
fn load_with(
    h: &Header,
    bytes: &[u8],
    backing: Option<std::sync::Arc<dyn crate::volume::Backing>>,
    gz: bool,
    opts: &LoadOptions,
) -> Result<Volume> {
    let (elem, channels) = datatype(h.datatype)?;
    let dims = spatial_dims(h)?;
    let frames = h
        .dims
        .iter()
        .skip(3)
        .try_fold(1u64, |acc, &n| acc.checked_mul(n))
        .ok_or_else(|| FormatError::invalid("NIfTI dims 4 to 7 overflow"))?;
    let mut warnings = Vec::new();
    let frame = pick_frame(h.dims.len(), frames, opts.frame, &mut warnings)?;
    let shape = h
        .dims
        .iter()
        .map(u64::to_string)
        .collect::<Vec<_>>()
        .join("x");
    let what = || format!("{shape} {}", elem.name());
    let frame_bytes = dims.byte_count(channels, elem.size());
    let scaled = channels == 1
        && h.slope.is_finite()
        && h.slope != 0.0
        && !(h.slope == 1.0 && (h.inter == 0.0 || !h.inter.is_finite()));
    // Stored bytes that are the samples' (no scaling, no widening, no
    // byte swap) view the map: they are not held in memory, so the cap
    // does not apply to them.
    let map_as = elem
        .mappable()
        .filter(|_| backing.is_some() && !scaled && (!h.big_endian || elem.size() == 1));
    let all_bytes = frame_bytes.and_then(|b| b.checked_mul(frames));
    let total = match (map_as, all_bytes) {
        (Some(_), Some(b)) => b,
        _ => opts.check_size(what, all_bytes)?,
    };
    let frame_bytes = total / frames;
    let offset = data_offset(h)?;
    let end = offset
        .checked_add(total)
        .ok_or_else(|| FormatError::invalid("NIfTI vox_offset plus data size overflows"))?;
    let stored = if scaled { 4 } else { elem.stored_as().size() };
    if map_as.is_none() {
        opts.check_size(
            || format!("one volume of {}", what()),
            dims.byte_count(channels, stored),
        )?;
    }
    let data = stored_data(bytes, gz, offset, end, opts, &what)?;
    let header_len = if h.version == 1 { 348 } else { 540 };
    let recipe = (!h.pair)
        .then(|| extension::find_recipe(&data[..offset as usize], header_len, h.big_endian))
        .flatten();
    let start = (offset + frame * frame_bytes) as usize;
    let one = &data[start..start + frame_bytes as usize];
    let mapped = map_as
        .zip(backing)
        .and_then(|(ty, b)| io::view_samples(ty, b, one));
    let samples = if let Some(m) = mapped {
        m
    } else if map_as.is_some() && total > opts.max_bytes {
        // Not aligned for its type: read after all, within the cap.
        return Err(FormatError::TooLarge {
            what: what(),
            needed: total,
            cap: opts.max_bytes,
        });
    } else if scaled {
        let inter = if h.inter.is_finite() { h.inter } else { 0.0 };
        elem.decode_scaled(one, h.big_endian, h.slope, inter)
    } else {
        elem.decode(one, h.big_endian)
    };
    let grid = grid_of(h, dims, &mut warnings);
    let v = Volume::with_levels(grid, channels, vec![samples])?;
    let mut v = describe(v, h, elem, scaled, warnings);
    if let Some(r) = recipe {
        v.set_recipe(r);
    }
    Ok(v)
}

/// dim[1..3] as the volume's size.
fn spatial_dims(h: &Header) -> Result<Dims> {
    let mut d = [1u32; 3];
    for (a, &n) in h.dims.iter().take(3).enumerate() {
        d[a] = u32::try_from(n).map_err(|_| {
            FormatError::invalid(format!(
                "NIfTI dim[{}] = {n} is larger than volscope takes ({})",
                a + 1,
                u32::MAX
            ))
        })?;
    }
    Ok(Dims::new(d[0], d[1], d[2]))
}

/// Where the voxels start: vox_offset, and never inside the header of a
/// single file.
fn data_offset(h: &Header) -> Result<u64> {
    let min_offset = match (h.pair, h.version) {
        (true, _) => 0.0,
        (false, 1) => 352.0,
        _ => 544.0,
    };
    if !(h.vox_offset.is_finite() && h.vox_offset >= 0.0 && h.vox_offset < 1e15) {
        return Err(FormatError::invalid(format!(
            "NIfTI vox_offset {} is not a valid byte offset",
            h.vox_offset
        )));
    }
    Ok(h.vox_offset.max(min_offset) as u64)
}

/// The file's bytes up to `end` (header and voxels): unzipped, within the
/// cap, or checked to be there.
fn stored_data<'a>(
    bytes: &'a [u8],
    gz: bool,
    offset: u64,
    end: u64,
    opts: &LoadOptions,
    what: &dyn Fn() -> String,
) -> Result<std::borrow::Cow<'a, [u8]>> {
    if gz {
        let unzipped = io::decompress(
            io::Codec::Gzip,
            bytes,
            opts.max_bytes.saturating_add(offset),
            Some(end),
        )?;
        return Ok(unzipped.into());
    }
    if (bytes.len() as u64) < end {
        return Err(FormatError::Truncated {
            what: format!("a {offset}-byte header and {}", what()),
            expected: end,
            actual: bytes.len() as u64,
        });
    }
    Ok(bytes.into())
}

/// The volume's flags, warnings and metadata: type, scaling, byte order,
/// units, description.
fn describe(
    mut v: Volume,
    h: &Header,
    elem: Elem,
    scaled: bool,
    mut warnings: Vec<String>,
) -> Volume {
    let channels = v.channels;
    v.normalized = channels > 1;
    v.semantics = ChannelSemantics::default_for(channels);
    v.format = if h.version == 1 { "nifti" } else { "nifti2" }.into();
    if !scaled {
        warnings.extend(elem.widening_warning());
    }
    v.warnings = warnings;
    v.metadata.push(("type".into(), elem.name().into()));
    if scaled {
        v.metadata.push((
            "scaling".into(),
            format!("value = {} · stored + {}", h.slope, h.inter),
        ));
    }
    if h.big_endian {
        v.metadata.push(("byte order".into(), "big-endian".into()));
    }
    let unit = match h.xyzt_units & 7 {
        1 => Some("m"),
        2 => Some("mm"),
        3 => Some("µm"),
        _ => None,
    };
    if let Some(u) = unit {
        v.metadata.push(("space units".into(), u.into()));
    }
    if !h.descrip.is_empty() {
        v.metadata.push(("description".into(), h.descrip.clone()));
    }
    v
}
