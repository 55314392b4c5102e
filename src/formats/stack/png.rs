//! PNG slices through the `image` crate's PNG codec: 8- and 16-bit grey,
//! grey+alpha, RGB and RGBA (palette and 1/2/4-bit images arrive expanded to
//! 8 bits), and the PNG writer for u8/u16 volumes.

use super::Shape;
use crate::formats::{FormatError, Result};
use crate::volume::SampleType;
use image::codecs::png::{PngDecoder, PngEncoder};
use image::{ColorType, ExtendedColorType, ImageDecoder, ImageEncoder, ImageError};
use std::io::Cursor;

/// Bytes the PNG decoder may allocate for itself (row buffers, ICC profiles,
/// text chunks) beyond the output image, which we allocate.
const DECODER_OVERHEAD: u64 = 64 << 20;

fn decoder(bytes: &[u8], image_bytes: u64) -> Result<PngDecoder<Cursor<&[u8]>>> {
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(image_bytes.saturating_add(DECODER_OVERHEAD));
    PngDecoder::with_limits(Cursor::new(bytes), limits).map_err(map_err)
}

/// The shape of a PNG, from its header chunks.
pub(super) fn probe(bytes: &[u8]) -> Result<Shape> {
    let d = decoder(bytes, 0)?;
    shape_of(&d)
}

fn shape_of(d: &PngDecoder<Cursor<&[u8]>>) -> Result<Shape> {
    let (w, h) = d.dimensions();
    let (channels, ty) = match d.color_type() {
        ColorType::L8 => (1, SampleType::U8),
        ColorType::La8 => (2, SampleType::U8),
        ColorType::Rgb8 => (3, SampleType::U8),
        ColorType::Rgba8 => (4, SampleType::U8),
        ColorType::L16 => (1, SampleType::U16),
        ColorType::La16 => (2, SampleType::U16),
        ColorType::Rgb16 => (3, SampleType::U16),
        ColorType::Rgba16 => (4, SampleType::U16),
        other => {
            return Err(FormatError::Unsupported(format!(
                "the PNG pixel layout {other:?}"
            )))
        }
    };
    if w == 0 || h == 0 {
        return Err(FormatError::invalid(format!(
            "PNG size {w}x{h} has a zero side"
        )));
    }
    Ok(Shape { w, h, channels, ty })
}

/// Decode a PNG whose header matches `shape` into `out` (native-endian
/// samples, `shape.bytes()` long).
pub(super) fn decode_into(bytes: &[u8], shape: &Shape, out: &mut [u8]) -> Result<()> {
    let d = decoder(bytes, out.len() as u64)?;
    let got = shape_of(&d)?;
    if got != *shape || d.total_bytes() != out.len() as u64 {
        return Err(FormatError::invalid(format!(
            "the PNG is {got}, not the {shape} expected"
        )));
    }
    d.read_image(out).map_err(map_err)
}

fn colour_type(shape: &Shape) -> Result<ExtendedColorType> {
    Ok(match (shape.ty, shape.channels) {
        (SampleType::U8, 1) => ExtendedColorType::L8,
        (SampleType::U8, 2) => ExtendedColorType::La8,
        (SampleType::U8, 3) => ExtendedColorType::Rgb8,
        (SampleType::U8, 4) => ExtendedColorType::Rgba8,
        (SampleType::U16, 1) => ExtendedColorType::L16,
        (SampleType::U16, 2) => ExtendedColorType::La16,
        (SampleType::U16, 3) => ExtendedColorType::Rgb16,
        (SampleType::U16, 4) => ExtendedColorType::Rgba16,
        (SampleType::U8 | SampleType::U16, n) => {
            return Err(FormatError::invalid(format!(
                "{n} channels: PNG holds 1 to 4"
            )))
        }
        (ty, _) => {
            return Err(FormatError::Unsupported(format!(
                "{ty} samples in PNG (PNG holds u8 and u16; write EXR to keep {ty} data)"
            )))
        }
    })
}

/// Fail early when a volume of this shape cannot be written as PNG.
pub(super) fn check_encodable(shape: &Shape) -> Result<()> {
    colour_type(shape).map(|_| ())
}

/// Encode one image: u8 → 8-bit, u16 → 16-bit; 1/2/3/4 channels → grey,
/// grey+alpha, RGB, RGBA. `data` holds native-endian samples.
pub(in crate::formats) fn encode(shape: &Shape, data: &[u8]) -> Result<Vec<u8>> {
    let ct = colour_type(shape)?;
    if shape.bytes() != Some(data.len() as u64) {
        return Err(FormatError::invalid(format!(
            "{} bytes given for a {shape} image",
            data.len()
        )));
    }
    let mut out = Vec::new();
    PngEncoder::new(&mut out)
        .write_image(data, shape.w, shape.h, ct)
        .map_err(map_err)?;
    Ok(out)
}

/// [`encode`], with a `tEXt` chunk `key` = `text` after the header: how a
/// slice atlas carries its layout (Latin-1 text; `key` 1–79 bytes).
pub(in crate::formats) fn encode_with_text(
    shape: &Shape,
    data: &[u8],
    texts: &[(&str, &str)],
) -> Result<Vec<u8>> {
    let png = encode(shape, data)?;
    // Signature (8 bytes), then IHDR: length, type, 13 bytes, CRC.
    const AFTER_IHDR: usize = 8 + 4 + 4 + 13 + 4;
    let mut out = Vec::with_capacity(png.len() + 1024);
    out.extend_from_slice(&png[..AFTER_IHDR]);
    for (key, text) in texts {
        let mut body = b"tEXt".to_vec();
        body.extend_from_slice(key.as_bytes());
        body.push(0);
        body.extend_from_slice(text.as_bytes());
        let mut crc = flate2::Crc::new();
        crc.update(&body);
        out.extend_from_slice(&((body.len() - 4) as u32).to_be_bytes());
        out.extend_from_slice(&body);
        out.extend_from_slice(&crc.sum().to_be_bytes());
    }
    out.extend_from_slice(&png[AFTER_IHDR..]);
    Ok(out)
}

/// The `tEXt` value under `key` in a PNG's header chunks, if there is one.
pub(in crate::formats) fn text(bytes: &[u8], key: &str) -> Option<String> {
    let r = ::png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .ok()?;
    r.info()
        .uncompressed_latin1_text
        .iter()
        .find(|t| t.keyword == key)
        .map(|t| t.text.clone())
}

fn map_err(e: ImageError) -> FormatError {
    match e {
        ImageError::IoError(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
            FormatError::invalid("the PNG data ends early: the file is truncated")
        }
        // Decoding and encoding run in memory: an I/O error is bad data.
        ImageError::IoError(e) => FormatError::invalid(format!("the PNG data is corrupt: {e}")),
        ImageError::Decoding(e) => {
            FormatError::invalid(format!("the PNG data is corrupt or truncated: {e}"))
        }
        ImageError::Unsupported(e) => FormatError::Unsupported(format!("this PNG ({e})")),
        ImageError::Limits(e) => FormatError::invalid(format!(
            "the PNG needs more memory than its size allows ({e})"
        )),
        other => FormatError::invalid(format!("PNG: {other}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grey16_round_trips_native_endian() {
        let shape = Shape {
            w: 3,
            h: 2,
            channels: 1,
            ty: SampleType::U16,
        };
        let vals: Vec<u16> = vec![0, 1, 256, 4095, 65535, 0x1234];
        let png = encode(&shape, bytemuck::cast_slice(&vals)).unwrap();
        assert_eq!(probe(&png).unwrap(), shape);
        let mut out = vec![0u16; 6];
        decode_into(&png, &shape, bytemuck::cast_slice_mut(&mut out)).unwrap();
        assert_eq!(out, vals);
    }

    #[test]
    fn floats_and_signed_are_refused_with_a_hint() {
        for ty in [
            SampleType::F32,
            SampleType::F16,
            SampleType::I8,
            SampleType::I16,
        ] {
            let shape = Shape {
                w: 1,
                h: 1,
                channels: 1,
                ty,
            };
            let e = check_encodable(&shape).unwrap_err();
            assert!(matches!(e, FormatError::Unsupported(_)), "{e}");
            assert!(e.to_string().contains("EXR"), "{e}");
        }
    }

    #[test]
    fn truncated_png_is_invalid() {
        let shape = Shape {
            w: 64,
            h: 64,
            channels: 3,
            ty: SampleType::U8,
        };
        let data: Vec<u8> = (0..64 * 64 * 3).map(|i| (i * 37 % 251) as u8).collect();
        let png = encode(&shape, &data).unwrap();
        let cut = &png[..png.len() / 2];
        let mut out = vec![0u8; data.len()];
        let e = decode_into(cut, &shape, &mut out).unwrap_err();
        assert!(matches!(e, FormatError::Invalid(_)), "{e}");
        let e = probe(&png[..20]).unwrap_err();
        assert!(matches!(e, FormatError::Invalid(_)), "{e}");
    }
}
