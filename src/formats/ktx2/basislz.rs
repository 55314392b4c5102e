//! KTX2 with BasisLZ supercompression (ETC1S): the header's shape mapped to
//! the images of the global data, each level transcoded by
//! [`crate::formats::etc1s`].

use super::{DfdBasic, LevelEntry};
use crate::formats::etc1s::{self, Etc1sChannels, GlobalData};
use crate::formats::{FormatError, LoadOptions, Result};
use crate::volume::{Dims, Grid, Samples, Volume};

/// KHR_DF_TRANSFER_SRGB.
const TRANSFER_SRGB: u8 = 2;

pub(super) fn load(
    b: &[u8],
    h: &ktx2::Header,
    entries: &[LevelEntry],
    dfd: &DfdBasic,
    opts: &LoadOptions,
) -> Result<Volume> {
    let channels = Etc1sChannels::from_samples(&dfd.channels)?;
    check_shape(h)?;
    let faces = h.face_count;
    let (w, ht) = (h.pixel_width, h.pixel_height.max(1));
    let volume = h.pixel_depth > 0;
    let layers = h.layer_count.max(1) as u64;
    let base = Dims::new(w, ht, h.pixel_depth.max(1));
    let full = base.full_mip_count();
    let mut warnings = Vec::new();
    let n_levels = (entries.len() as u32).min(full);
    if (entries.len() as u32) > full {
        warnings.push(format!(
            "header claims {} mip levels; {base} has at most {full}, so {full} were read",
            entries.len()
        ));
    }
    // Images of each level, in the order the global data lists them.
    let per_level: Vec<u64> = (0..n_levels)
        .map(|l| layers * faces as u64 * base.mip(l).d as u64)
        .collect();
    let image_count: u64 = per_level.iter().sum();
    if image_count > 1 << 24 {
        return Err(FormatError::invalid(format!(
            "KTX2 BasisLZ with {image_count} images"
        )));
    }
    let global = GlobalData::parse(global_data(b, h)?, image_count as usize)?;

    // Which images to decode: all slices of one 3D layer per level, or
    // level 0's surfaces of a 2D array or cube map stacked as depth.
    let stack = !volume && layers * faces as u64 > 1;
    let surfaces = layers * faces as u64;
    // (first image, image count) of each level to decode.
    let (dims, picks): (Dims, Vec<(u64, u64)>) = if stack {
        let n = surfaces as u32;
        warnings.push(if faces == 6 {
            format!("cube map: the {n} faces are shown as slices")
        } else {
            format!("2D texture array of {n} surfaces read as {n} depth slices")
        });
        if n_levels > 1 {
            warnings.push(format!("its {n_levels} mip levels were dropped"));
        }
        (Dims::new(w, ht, n), vec![(0, surfaces)])
    } else {
        let layer = super::array_layer(opts, layers, &mut warnings)?;
        let picks = (0..n_levels)
            .map(|l| {
                let before: u64 = per_level[..l as usize].iter().sum();
                let d = base.mip(l).d as u64;
                (before + layer * d, d)
            })
            .collect();
        (base, picks)
    };
    let per = channels.channels() as u64;
    let used = picks.len() as u32;
    let need = (0..used).try_fold(0u64, |acc, l| {
        let m = dims.mip(l);
        acc.checked_add((m.w as u64 * m.h as u64).checked_mul(m.d as u64 * per)?)
    });
    opts.check_size(|| format!("KTX2 BasisLZ {base}"), need)?;

    let levels = decode_levels(b, entries, &global, dims, &picks, channels)?;
    let mut v = Volume::with_levels(Grid::unit(dims), channels.channels(), levels)?;
    v.normalized = true;
    v.srgb = dfd.transfer == TRANSFER_SRGB;
    v.format = "ktx2".into();
    let what = match channels {
        Etc1sChannels::Rgb => "ETC1S RGB",
        Etc1sChannels::Rgba => "ETC1S RGBA",
        Etc1sChannels::R => "ETC1S R",
        Etc1sChannels::Rg => "ETC1S RG",
    };
    v.metadata
        .push(("pixel format".into(), format!("{what} (BasisLZ)")));
    v.warnings = warnings;
    Ok(v)
}

/// One or six faces, and no faces or zero height for a 3D texture.
fn check_shape(h: &ktx2::Header) -> Result<()> {
    let faces = h.face_count;
    if faces != 1 && faces != 6 {
        return Err(FormatError::invalid(format!(
            "KTX2 face count {faces} (1 or 6 expected)"
        )));
    }
    if h.pixel_depth > 0 && (faces == 6 || h.pixel_height == 0) {
        return Err(FormatError::invalid(
            "KTX2 3D texture with 6 faces or height 0",
        ));
    }
    Ok(())
}

/// The supercompression global data, checked to be in the file.
fn global_data<'a>(b: &'a [u8], h: &ktx2::Header) -> Result<&'a [u8]> {
    usize::try_from(h.index.sgd_byte_offset)
        .ok()
        .zip(usize::try_from(h.index.sgd_byte_length).ok())
        .and_then(|(o, n)| b.get(o..o.checked_add(n)?))
        .ok_or_else(|| FormatError::Truncated {
            what: "KTX2 BasisLZ global data".into(),
            expected: h
                .index
                .sgd_byte_offset
                .saturating_add(h.index.sgd_byte_length),
            actual: b.len() as u64,
        })
}

/// Transcode each level used: `picks` gives its (first image, image
/// count) in the global data.
fn decode_levels(
    b: &[u8],
    entries: &[LevelEntry],
    global: &GlobalData,
    dims: Dims,
    picks: &[(u64, u64)],
    channels: Etc1sChannels,
) -> Result<Vec<Samples>> {
    let used = picks.len() as u32;
    let mut levels = Vec::with_capacity(used as usize);
    for l in 0..used {
        let e = entries[l as usize];
        let data = &b[e.offset as usize..(e.offset + e.length) as usize];
        let (first_image, images) = picks[l as usize];
        let m = dims.mip(l);
        let level = etc1s::Level {
            data,
            width: m.w,
            height: m.h,
            first_image: first_image as usize,
            images: images as usize,
        };
        let px = etc1s::decode_level(global, &level, channels)
            .map_err(|e| FormatError::invalid(format!("level {l}: {e}")))?;
        levels.push(Samples::U8(px.into()));
    }
    Ok(levels)
}
