//! OpenEXR slices through the `exr` crate: channels are kept in their own
//! type (f16 → f16, f32 → f32; u32 → f32) and mapped to 1–4 volume channels.
//!
//! Which channels are read, across all layers (parts) of the file and all
//! `layer.` name prefixes: the first layer holding any of R, G, B is read as
//! those of R, G, B, A it has, in that order; else the first holding Y is
//! read as Y (and A, if present); otherwise the first layer's channels are
//! taken in stored order (alphabetical in EXR), at most four. Channels left
//! out are named in a warning. The writer names 1–4 channels Y, Y A, R G B,
//! R G B A, so its files read back with the same channel order.

use super::Shape;
use crate::formats::{FormatError, LoadOptions, Result};
use crate::volume::{SampleType, Samples};
use exr::meta::attribute::{AttributeValue, SampleType as ExrType, Text};
use exr::prelude::{
    AnyChannel, AnyChannels, Encoding, FlatSamples, Image, Layer, LayerAttributes, ReadChannels,
    ReadLayers, WritableImage,
};
use half::f16;
use std::io::Cursor;

/// One channel as the selection sees it.
struct Desc {
    /// Layer (part) index.
    layer: usize,
    /// Full channel name ("diffuse.R").
    name: String,
    /// Stored type.
    ty: ExrType,
    /// Subsampled (sampling other than 1×1): never selected.
    sub: bool,
    /// Size of the channel's layer.
    size: (usize, usize),
}

/// The channels chosen, in volume channel order.
struct Selection {
    picked: Vec<usize>,
    shape: Shape,
    warnings: Vec<String>,
}

fn short(name: &str) -> &str {
    name.rsplit('.').next().unwrap_or(name)
}

fn group(name: &str) -> &str {
    name.rfind('.').map_or("", |p| &name[..p])
}

fn select(descs: &[Desc]) -> Result<Selection> {
    // Groups (layer, name prefix) in order of first appearance.
    let mut groups: Vec<(usize, &str)> = Vec::new();
    for d in descs.iter().filter(|d| !d.sub) {
        let g = (d.layer, group(&d.name));
        if !groups.contains(&g) {
            groups.push(g);
        }
    }
    let members = |g: &(usize, &str)| -> Vec<usize> {
        descs
            .iter()
            .enumerate()
            .filter(|(_, d)| !d.sub && d.layer == g.0 && group(&d.name) == g.1)
            .map(|(i, _)| i)
            .collect()
    };
    let find = |m: &[usize], n: &str| {
        m.iter()
            .copied()
            .find(|&i| short(&descs[i].name).eq_ignore_ascii_case(n))
    };
    let mut warnings = Vec::new();
    let rgb = groups.iter().find_map(|g| {
        let m = members(g);
        let p: Vec<usize> = ["R", "G", "B", "A"]
            .iter()
            .filter_map(|n| find(&m, n))
            .collect();
        (["R", "G", "B"].iter().any(|n| find(&m, n).is_some())).then_some(p)
    });
    let luma = || {
        groups.iter().find_map(|g| {
            let m = members(g);
            let y = find(&m, "Y")?;
            Some(std::iter::once(y).chain(find(&m, "A")).collect::<Vec<_>>())
        })
    };
    let picked = match rgb.or_else(luma) {
        Some(p) => p,
        None => {
            let m = groups.first().map(members).unwrap_or_default();
            if m.is_empty() {
                return Err(FormatError::invalid(
                    "the EXR file has no full-resolution channels to read",
                ));
            }
            if m.len() > 1 {
                warnings.push(format!(
                    "EXR channels {} have no R/G/B/Y names; loaded in stored order",
                    m.iter()
                        .take(4)
                        .map(|&i| descs[i].name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
            m.into_iter().take(4).collect()
        }
    };
    let unused: Vec<&str> = (0..descs.len())
        .filter(|i| !picked.contains(i))
        .map(|i| descs[i].name.as_str())
        .collect();
    if !unused.is_empty() {
        warnings.push(format!(
            "EXR channels not loaded: {}{}",
            unused[..unused.len().min(8)].join(", "),
            if unused.len() > 8 { ", …" } else { "" }
        ));
    }
    let (w, h) = descs[picked[0]].size;
    let (w, h) = match (u32::try_from(w), u32::try_from(h)) {
        (Ok(w), Ok(h)) if w > 0 && h > 0 => (w, h),
        _ => {
            return Err(FormatError::invalid(format!(
                "EXR layer size {w}x{h} is empty or too large"
            )))
        }
    };
    let ty = if picked.iter().all(|&i| descs[i].ty == ExrType::F16) {
        SampleType::F16
    } else {
        SampleType::F32
    };
    Ok(Selection {
        shape: Shape {
            w,
            h,
            channels: picked.len() as u8,
            ty,
        },
        picked,
        warnings,
    })
}

fn bytes_per(ty: ExrType) -> u64 {
    match ty {
        ExrType::F16 => 2,
        ExrType::F32 | ExrType::U32 => 4,
    }
}

/// The shape an EXR file loads as, from its headers. Also checks that
/// decoding every channel of every layer (which the decoder does) fits the
/// memory cap.
pub(super) fn probe(bytes: &[u8], opts: &LoadOptions) -> Result<Shape> {
    let meta =
        exr::meta::MetaData::read_from_buffered(Cursor::new(bytes), false).map_err(map_err)?;
    let mut descs = Vec::new();
    let mut total: Option<u64> = Some(0);
    for (layer, h) in meta.headers.iter().enumerate() {
        if h.deep {
            return Err(FormatError::Unsupported("deep EXR data".into()));
        }
        let size = (h.layer_size.0, h.layer_size.1);
        for c in &h.channels.list {
            let (sx, sy) = (c.sampling.0.max(1) as u64, c.sampling.1.max(1) as u64);
            total = total.and_then(|t| {
                let n = (size.0 as u64 / sx).checked_mul(size.1 as u64 / sy)?;
                t.checked_add(n.checked_mul(bytes_per(c.sample_type))?)
            });
            descs.push(Desc {
                layer,
                name: c.name.to_string(),
                ty: c.sample_type,
                sub: c.sampling.0 != 1 || c.sampling.1 != 1,
                size,
            });
        }
    }
    opts.check_size(|| format!("the EXR's {} channels", descs.len()), total)?;
    Ok(select(&descs)?.shape)
}

/// Decode an EXR whose selection matches `shape` into `out`.
pub(super) fn decode_into(
    bytes: &[u8],
    shape: &Shape,
    out: &mut [u8],
    parallel: bool,
) -> Result<Vec<String>> {
    let reader = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes();
    let reader = if parallel {
        reader
    } else {
        reader.non_parallel()
    };
    let image = reader.from_buffered(Cursor::new(bytes)).map_err(map_err)?;
    let mut descs = Vec::new();
    let mut data: Vec<&FlatSamples> = Vec::new();
    for (layer, l) in image.layer_data.iter().enumerate() {
        for c in &l.channel_data.list {
            descs.push(Desc {
                layer,
                name: c.name.to_string(),
                ty: match c.sample_data {
                    FlatSamples::F16(_) => ExrType::F16,
                    FlatSamples::F32(_) => ExrType::F32,
                    FlatSamples::U32(_) => ExrType::U32,
                },
                sub: c.sampling.0 != 1 || c.sampling.1 != 1,
                size: (l.size.0, l.size.1),
            });
            data.push(&c.sample_data);
        }
    }
    let sel = select(&descs)?;
    if sel.shape != *shape {
        return Err(FormatError::invalid(format!(
            "the EXR decodes as {}, not the {shape} its header promised",
            sel.shape
        )));
    }
    let pixels = shape.w as usize * shape.h as usize;
    let ch = shape.channels as usize;
    for &i in &sel.picked {
        if data[i].len() != pixels {
            return Err(FormatError::invalid(format!(
                "EXR channel {} has {} samples for {} pixels",
                descs[i].name,
                data[i].len(),
                pixels
            )));
        }
    }
    let size = shape.ty.size();
    if out.len() != pixels * ch * size {
        return Err(FormatError::invalid("EXR output buffer has the wrong size"));
    }
    for (c, &i) in sel.picked.iter().enumerate() {
        let dst = out.chunks_exact_mut(size).skip(c).step_by(ch);
        match (shape.ty, data[i]) {
            (SampleType::F16, FlatSamples::F16(v)) => dst
                .zip(v)
                .for_each(|(d, x)| d.copy_from_slice(&x.to_ne_bytes())),
            (_, FlatSamples::F16(v)) => dst
                .zip(v)
                .for_each(|(d, x)| d.copy_from_slice(&x.to_f32().to_ne_bytes())),
            (_, FlatSamples::F32(v)) => dst
                .zip(v)
                .for_each(|(d, x)| d.copy_from_slice(&x.to_ne_bytes())),
            (_, FlatSamples::U32(v)) => dst
                .zip(v)
                .for_each(|(d, &x)| d.copy_from_slice(&(x as f32).to_ne_bytes())),
        }
    }
    Ok(sel.warnings)
}

/// Encode one image of `shape` from `data[start..]` (interleaved): f16 and
/// f32 are kept, integers are written as f32 of their normalized (or, when
/// `normalized` is false, integer) value.
pub(in crate::formats) fn encode(
    shape: &Shape,
    data: &Samples,
    start: usize,
    normalized: bool,
    text: &[(&str, &str)],
) -> Result<Vec<u8>> {
    let names: &[&str] = match shape.channels {
        1 => &["Y"],
        2 => &["Y", "A"],
        3 => &["R", "G", "B"],
        4 => &["R", "G", "B", "A"],
        n => {
            return Err(FormatError::invalid(format!(
                "{n} channels: EXR output takes 1 to 4"
            )))
        }
    };
    let n = shape
        .samples()
        .filter(|&n| start.checked_add(n).is_some_and(|e| e <= data.len()))
        .ok_or_else(|| FormatError::invalid(format!("no {shape} image at sample {start}")))?;
    let ch = shape.channels as usize;
    let channels = names.iter().enumerate().map(|(c, name)| {
        let idx = (c..n).step_by(ch).map(|i| start + i);
        let samples = if shape.ty == SampleType::F16 {
            FlatSamples::F16(
                idx.map(|i| f16::from_f32(data.get(i, normalized)))
                    .collect(),
            )
        } else {
            FlatSamples::F32(idx.map(|i| data.get(i, normalized)).collect())
        };
        AnyChannel::new(*name, samples)
    });
    let mut attributes = LayerAttributes::default();
    for (k, v) in text {
        if let (Some(k), Some(v)) = (Text::new_or_none(*k), Text::new_or_none(*v)) {
            attributes.other.insert(k, AttributeValue::Text(v));
        }
    }
    let layer = Layer::new(
        (shape.w as usize, shape.h as usize),
        attributes,
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(channels.collect()),
    );
    let mut out = Cursor::new(Vec::new());
    Image::from_layer(layer)
        .write()
        .non_parallel()
        .to_buffered(&mut out)
        .map_err(map_err)?;
    Ok(out.into_inner())
}

/// The text attribute `key` of an EXR's first header, if there is one.
pub(in crate::formats) fn text(bytes: &[u8], key: &str) -> Option<String> {
    let meta = exr::meta::MetaData::read_from_buffered(Cursor::new(bytes), false).ok()?;
    let h = meta.headers.first()?;
    h.own_attributes
        .other
        .iter()
        .find(|(k, _)| *k == key)
        .and_then(|(_, v)| match v {
            AttributeValue::Text(t) => Some(t.to_string()),
            _ => None,
        })
}

fn map_err(e: exr::error::Error) -> FormatError {
    use exr::error::Error as E;
    match e {
        E::NotSupported(m) => FormatError::Unsupported(format!("the EXR feature '{m}'")),
        E::Invalid(m) => FormatError::invalid(format!("the EXR data is corrupt or truncated: {m}")),
        E::Io(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
            FormatError::invalid("the EXR data ends early: the file is truncated")
        }
        // Reading and writing run in memory: an I/O error is bad data.
        E::Io(e) => FormatError::invalid(format!("the EXR data is corrupt: {e}")),
        E::Aborted => FormatError::invalid("EXR reading was aborted"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn d(layer: usize, name: &str, ty: ExrType) -> Desc {
        Desc {
            layer,
            name: name.into(),
            ty,
            sub: false,
            size: (4, 2),
        }
    }

    #[test]
    fn selection_prefers_rgba_then_y_then_anything() {
        let s = select(&[
            d(0, "A", ExrType::F16),
            d(0, "B", ExrType::F16),
            d(0, "G", ExrType::F16),
            d(0, "R", ExrType::F16),
            d(0, "Z", ExrType::F32),
        ])
        .unwrap();
        assert_eq!(s.picked, vec![3, 2, 1, 0]);
        assert_eq!(s.shape.ty, SampleType::F16);
        assert!(s.warnings[0].contains('Z'), "{:?}", s.warnings);

        let s = select(&[d(0, "A", ExrType::F32), d(0, "Y", ExrType::F16)]).unwrap();
        assert_eq!(s.picked, vec![1, 0]);
        assert_eq!(s.shape.ty, SampleType::F32);

        let s = select(&[d(0, "density", ExrType::U32)]).unwrap();
        assert_eq!((s.picked.clone(), s.shape.ty), (vec![0], SampleType::F32));
        assert!(s.warnings.is_empty());

        // A second layer with colour wins over a first one without.
        let s = select(&[
            d(0, "depth.Z", ExrType::F32),
            d(1, "beauty.R", ExrType::F32),
        ])
        .unwrap();
        assert_eq!(s.picked, vec![1]);
    }

    #[test]
    fn f16_rgb_round_trips_bit_exact() {
        let shape = Shape {
            w: 5,
            h: 3,
            channels: 3,
            ty: SampleType::F16,
        };
        let vals: Vec<f16> = (0..45)
            .map(|i| f16::from_f32(i as f32 * 0.37 - 4.0))
            .chain([f16::INFINITY])
            .collect();
        let data = Samples::F16((vals[..45].to_vec()).into());
        let bytes = encode(&shape, &data, 0, false, &[]).unwrap();
        let opts = LoadOptions::default();
        assert_eq!(probe(&bytes, &opts).unwrap(), shape);
        let mut out = vec![f16::ZERO; 45];
        decode_into(&bytes, &shape, bytemuck::cast_slice_mut(&mut out), false).unwrap();
        assert_eq!(out, vals[..45].to_vec());
    }

    #[test]
    fn truncated_exr_is_invalid() {
        let shape = Shape {
            w: 64,
            h: 64,
            channels: 1,
            ty: SampleType::F32,
        };
        let data = Samples::F32((0..4096).map(|i| (i as f32).sin()).collect());
        let bytes = encode(&shape, &data, 0, false, &[]).unwrap();
        let mut out = vec![0u8; 4096 * 4];
        let e = decode_into(&bytes[..bytes.len() / 2], &shape, &mut out, false).unwrap_err();
        assert!(matches!(e, FormatError::Invalid(_)), "{e}");
    }
}
