//! What the BC1-BC5 encoder is given: texpresso's format and parameters,
//! and the checked 8-bit input.

use super::Quality;
use crate::formats::{FormatError, Result};
use crate::volume::{BcFormat, Dims, SampleType, Samples};

/// texpresso's name for a format it encodes (BC1-BC5).
pub(super) fn texpresso_format(f: BcFormat) -> Result<texpresso::Format> {
    Ok(match f {
        BcFormat::Bc1 { .. } => texpresso::Format::Bc1,
        BcFormat::Bc2 { .. } => texpresso::Format::Bc2,
        BcFormat::Bc3 { .. } => texpresso::Format::Bc3,
        BcFormat::Bc4 { .. } => texpresso::Format::Bc4,
        BcFormat::Bc5 { .. } => texpresso::Format::Bc5,
        BcFormat::Bc6h { .. } | BcFormat::Bc7 { .. } => {
            return Err(FormatError::Unsupported(format!(
                "encoding {} (volscope encodes BC1-BC5; BC6H and BC7 blocks are only written when the volume was loaded with them)",
                f.name()
            )))
        }
    })
}

/// Refuse what the format cannot store: the wrong channel count for BC4
/// (`want` 1) or BC5 (2), integers that are not normalized, and a level
/// whose samples do not fill `dims`.
pub(super) fn check_input(
    f: BcFormat,
    want: Option<u8>,
    samples: &Samples,
    dims: Dims,
    channels: u8,
    normalized: bool,
) -> Result<()> {
    if let Some(n) = want {
        if channels != n {
            return Err(FormatError::Unsupported(format!(
                "{} of a {channels}-channel volume ({} stores exactly {n}; use BC1/BC3 for colour, BC4 for one channel, BC5 for two)",
                f.name(),
                f.name()
            )));
        }
    }
    let ty = samples.sample_type();
    if !normalized && !ty.is_float() && ty != SampleType::U8 {
        return Err(FormatError::Unsupported(format!(
            "BC encoding of {ty} samples taken at their integer value (BC stores normalized values; convert the volume first)"
        )));
    }
    let expected = dims
        .sample_count(channels)
        .ok_or_else(|| FormatError::invalid(format!("{dims} overflows")))?;
    if samples.len() != expected || dims.w == 0 || dims.h == 0 || dims.d == 0 {
        return Err(FormatError::invalid(format!(
            "level {dims} x{channels} needs {expected} samples, has {}",
            samples.len()
        )));
    }
    Ok(())
}

/// The 8-bit source; signed data is offset by 128 so the unsigned encoder
/// can fit it (interpolation is linear, so the indices carry over).
pub(super) fn to_bytes(samples: &Samples, signed: bool) -> Vec<u8> {
    if signed {
        match samples.convert(SampleType::I8, true) {
            Samples::I8(v) => v.iter().map(|&s| (s as u8) ^ 0x80).collect(),
            _ => unreachable!("convert returns the type asked for"),
        }
    } else if samples.sample_type() == SampleType::U8 {
        match samples {
            Samples::U8(v) => v.to_vec(),
            _ => unreachable!("sample type is u8"),
        }
    } else {
        match samples.convert(SampleType::U8, true) {
            Samples::U8(v) => v.into_vec(),
            _ => unreachable!("convert returns the type asked for"),
        }
    }
}

/// The fit for the level's size, and colour weights by luminance
/// (`perceptual`) or equal.
pub(super) fn texpresso_params(dims: Dims, perceptual: bool) -> texpresso::Params {
    let quality = Quality::for_voxels(dims.voxel_count().unwrap_or(usize::MAX) as u64);
    texpresso::Params {
        algorithm: match quality {
            Quality::Cluster => texpresso::Algorithm::ClusterFit,
            Quality::Range => texpresso::Algorithm::RangeFit,
        },
        weights: if perceptual {
            texpresso::COLOUR_WEIGHTS_PERCEPTUAL
        } else {
            texpresso::COLOUR_WEIGHTS_UNIFORM
        },
        weigh_colour_by_alpha: false,
    }
}
