//! Pixel data of one file to stored values: native data (implicit or
//! explicit VR, either byte order, deflated data sets) is read from the
//! element itself; encapsulated data (RLE, the JPEG family) is decoded by
//! dicom-pixeldata. Transfer syntaxes without a pure-Rust decoder get a
//! "compressed with X" error.

use super::super::{io, FormatError, LoadOptions, Result};
use super::header::{self, Header, Object};
use super::values::{Layout, Raw};
use super::{rle, scan};
use dicom_core::value::{PrimitiveValue, Value};
use dicom_dictionary_std::tags;
use dicom_encoding::transfer_syntax::TransferSyntaxIndex;
use dicom_object::InMemDicomObject;
use dicom_transfer_syntax_registry::TransferSyntaxRegistry;
use std::path::Path;

/// RLE Lossless, decoded here for every bit depth.
const RLE_LOSSLESS: &str = "1.2.840.10008.1.2.5";

/// True for the JPEG family, whose decoders return RGB from YBR.
fn is_jpeg(uid: &str) -> bool {
    uid.starts_with("1.2.840.10008.1.2.4.")
}

/// Refuse what cannot be read, before any pixel is touched: missing or
/// float pixel data, bit depths other than 8/16/32, colour models other
/// than grey and RGB, and transfer syntaxes without a decoder.
pub fn check_supported(h: &Header) -> Result<()> {
    if h.float_pixels {
        return Err(FormatError::Unsupported(
            "float pixel data (FloatPixelData/DoubleFloatPixelData)".into(),
        ));
    }
    if !h.has_pixels {
        return Err(FormatError::invalid(
            "the file has no pixel data (it is not an image: a structure set, plan, report or directory)",
        ));
    }
    if h.rows == 0 || h.cols == 0 {
        return Err(FormatError::invalid(format!(
            "image is {}x{}: Rows and Columns must be at least 1",
            h.cols, h.rows
        )));
    }
    if !matches!(h.bits_allocated, 1 | 8 | 16 | 32) {
        return Err(FormatError::Unsupported(format!(
            "BitsAllocated {} (volscope reads 1, 8, 16 and 32)",
            h.bits_allocated
        )));
    }
    if h.bits_allocated == 1 && (h.samples != 1 || h.ts_uid == RLE_LOSSLESS) {
        return Err(FormatError::Unsupported(
            "1-bit pixel data with more than one sample per pixel, or compressed".into(),
        ));
    }
    let ts = TransferSyntaxRegistry.get(&h.ts_uid).ok_or_else(|| {
        FormatError::Unsupported(format!("transfer syntax {} (not a known one)", h.ts_uid))
    })?;
    if !ts.can_decode_all() {
        return Err(FormatError::Unsupported(format!(
            "pixel data compressed with {} ({})",
            ts.name(),
            h.ts_uid
        )));
    }
    let pi = h.photometric.as_str();
    match (h.samples, pi) {
        (1, "MONOCHROME1" | "MONOCHROME2") => {}
        (3, "RGB") => {}
        (3, p) if p.starts_with("YBR") && is_jpeg(&h.ts_uid) => {}
        (1, "PALETTE COLOR") => {
            return Err(FormatError::Unsupported("palette colour images".into()))
        }
        (s, p) => {
            return Err(FormatError::Unsupported(format!(
                "{s} samples per pixel with photometric interpretation {p}"
            )))
        }
    }
    Ok(())
}

/// Samples in all frames, and the stored bytes they take, checked against
/// the memory cap.
pub fn sizes(h: &Header, opts: &LoadOptions) -> Result<(usize, u64)> {
    let n = h
        .frame_samples()
        .and_then(|f| f.checked_mul(h.frames as u64))
        .ok_or_else(|| FormatError::invalid(format!("{} overflows", h.describe())))?;
    let bytes = opts.check_size(
        || format!("pixel data of {}", h.describe()),
        if h.bits_allocated == 1 {
            // Bits are packed across frames, eight pixels to a byte.
            Some(n.div_ceil(8))
        } else {
            n.checked_mul((h.bits_allocated / 8) as u64)
        },
    )?;
    let n =
        usize::try_from(n).map_err(|_| FormatError::invalid("image too large for this machine"))?;
    Ok((n, bytes))
}

/// Check that the file holds something for every frame, before anything is
/// allocated per frame: native pixel data at least the `need` bytes all
/// frames take, encapsulated data at least one fragment per frame (a frame
/// may span fragments, but a fragment holds at most one frame).
pub fn check_frames_present(obj: &Object, h: &Header, need: u64) -> Result<()> {
    if let Some(have) = h.pixel_len {
        if have < need {
            return Err(FormatError::Truncated {
                what: format!("pixel data of {}", h.describe()),
                expected: need,
                actual: have,
            });
        }
    }
    if let Some(Value::PixelSequence(seq)) = obj.get(tags::PIXEL_DATA).map(|e| e.value()) {
        let k = seq.fragments().len();
        if (k as u64) < h.frames as u64 {
            return Err(FormatError::invalid(format!(
                "compressed pixel data has {k} fragments for {} frames (every frame needs one at least)",
                h.frames
            )));
        }
    }
    Ok(())
}

/// 1-bit samples (segmentations) as 0/1 labels: PS3.5 8.1.1 packs them
/// least significant bit first, without padding between frames.
fn unpack_bits(b: &[u8], n: usize) -> Vec<u8> {
    (0..n).map(|i| (b[i / 8] >> (i % 8)) & 1).collect()
}

/// Decode all frames of a parsed file into stored values.
pub fn decode(obj: &Object, h: &Header, opts: &LoadOptions) -> Result<Raw> {
    Ok(decode_element(obj, Some(obj), h, opts)?.0)
}

/// The pixels of one file of a series, `h` being its header from the
/// header pass: the file is mapped once more, to be read on demand, and
/// only its pixel data element is parsed, from where the header pass found
/// it (the whole file is parsed where that element cannot be read alone).
/// Checks that the file still holds the pixel data the header pass saw,
/// and that it decodes to one frame's samples.
pub fn read_slice(path: &Path, h: &Header, opts: &LoadOptions) -> Result<Raw> {
    let bytes = io::map_file_lazy(path, 0)?;
    let (raw, n) = match element_alone(&bytes, h)? {
        Some(px) => decode_element(&px, None, h, opts)?,
        None => {
            let (obj, now) = header::open_bytes(&bytes, opts, false)?;
            if !same_layout(h, &now) {
                return Err(changed());
            }
            decode_element(&obj, Some(&obj), &now, opts)?
        }
    };
    if raw.len() != n {
        return Err(FormatError::invalid(format!(
            "decoded {} samples where {} has {n}",
            raw.len(),
            h.describe()
        )));
    }
    Ok(raw)
}

fn changed() -> FormatError {
    FormatError::invalid("the file changed while it was read")
}

/// True when two files' pixels are laid out alike (size, samples, type
/// and colour model), so that they can be slices of one volume.
pub fn same_layout(a: &Header, b: &Header) -> bool {
    (
        a.rows,
        a.cols,
        a.samples,
        a.bits_allocated,
        a.signed,
        &a.photometric,
    ) == (
        b.rows,
        b.cols,
        b.samples,
        b.bits_allocated,
        b.signed,
        &b.photometric,
    )
}

/// The top-level pixel data element of a file, parsed on its own from
/// `h.pixel_at` after a bounds walk of that part; None where it cannot be
/// read alone: a deflated data set, or compressed data other than RLE,
/// whose decoders read the whole object.
fn element_alone(bytes: &[u8], h: &Header) -> Result<Option<InMemDicomObject>> {
    let Some(at) = h.pixel_at else {
        return Ok(None);
    };
    if h.pixel_len.is_none() && h.ts_uid != RLE_LOSSLESS {
        return Ok(None);
    }
    let ts = TransferSyntaxRegistry.get(&h.ts_uid).ok_or_else(|| {
        FormatError::Unsupported(format!("transfer syntax {} (not a known one)", h.ts_uid))
    })?;
    let now = scan::scan_from(bytes, at, &h.ts_uid)?;
    if now.pixel_at != Some(at) || now.pixel_len != h.pixel_len {
        return Err(changed());
    }
    InMemDicomObject::read_dataset_with_ts(&bytes[at..], ts)
        .map(Some)
        .map_err(|e| FormatError::invalid(format!("DICOM parse error: {}", header::chain(&e))))
}

/// Decode the pixel data element of `pixels` into stored values, with the
/// number of samples expected. `whole` is the file's object, which the
/// decoders of compressed data other than RLE read.
fn decode_element(
    pixels: &InMemDicomObject,
    whole: Option<&Object>,
    h: &Header,
    opts: &LoadOptions,
) -> Result<(Raw, usize)> {
    check_supported(h)?;
    let (n, need) = sizes(h, opts)?;
    let elem = pixels
        .get(tags::PIXEL_DATA)
        .ok_or_else(|| FormatError::invalid("the file has no pixel data"))?;
    let layout = Layout {
        bits_allocated: h.bits_allocated,
        bits_stored: h.bits_stored,
        high_bit: h.high_bit,
        signed: h.signed,
        big_endian: h.big_endian,
    };
    // Decoders write native (little-endian) samples.
    let decoded = Layout {
        big_endian: false,
        ..layout
    };
    let raw = match elem.value() {
        Value::PixelSequence(seq) if h.ts_uid == RLE_LOSSLESS => {
            Raw::from_bytes(&decode_rle(seq.fragments(), h, need)?, n, decoded)
        }
        Value::PixelSequence(_) => {
            // Read alone only where the header pass found native or RLE data.
            let whole = whole.ok_or_else(changed)?;
            let data = decode_encapsulated(whole, h)?;
            if (data.len() as u64) < need {
                return Err(FormatError::invalid(format!(
                    "compressed pixel data decodes to {} bytes; {} needs {need}",
                    data.len(),
                    h.describe()
                )));
            }
            Raw::from_bytes(&data, n, decoded)
        }
        Value::Primitive(p) => decode_native(p, h, n, need, layout)?,
        _ => return Err(neither_bytes_nor_words()),
    };
    Ok((raw, n))
}

fn neither_bytes_nor_words() -> FormatError {
    FormatError::invalid("pixel data is neither bytes (OB) nor words (OW)")
}

/// RLE fragments, one per frame, to the frames' bytes (little-endian).
fn decode_rle(frags: &[Vec<u8>], h: &Header, need: u64) -> Result<Vec<u8>> {
    if frags.len() != h.frames as usize {
        return Err(FormatError::invalid(format!(
            "RLE pixel data has {} fragments for {} frames (each frame must be one fragment)",
            frags.len(),
            h.frames
        )));
    }
    let pixels = h.rows as usize * h.cols as usize;
    let bps = (h.bits_allocated / 8) as usize;
    let mut data = Vec::with_capacity(need as usize);
    for f in frags {
        rle::decode_frame(f, pixels, h.samples as usize, bps, &mut data)?;
    }
    Ok(data)
}

/// Native pixel data: bytes (OB) or words (OW), at least `need` bytes.
fn decode_native(
    p: &PrimitiveValue,
    h: &Header,
    n: usize,
    need: u64,
    layout: Layout,
) -> Result<Raw> {
    let truncated = |have: u64| FormatError::Truncated {
        what: format!("pixel data of {}", h.describe()),
        expected: need,
        actual: have,
    };
    Ok(match p {
        PrimitiveValue::U8(b) if h.bits_allocated == 1 => {
            if (b.len() as u64) < need {
                return Err(truncated(b.len() as u64));
            }
            Raw::U8(unpack_bits(b, n))
        }
        PrimitiveValue::U16(w) if h.bits_allocated == 1 => {
            let b: Vec<u8> = w.iter().flat_map(|x| x.to_le_bytes()).collect();
            if (b.len() as u64) < need {
                return Err(truncated(b.len() as u64));
            }
            Raw::U8(unpack_bits(&b, n))
        }
        PrimitiveValue::U8(b) => {
            if (b.len() as u64) < need {
                return Err(truncated(b.len() as u64));
            }
            let b = planar_to_interleaved(b, h);
            Raw::from_bytes(&b, n, layout)
        }
        PrimitiveValue::U16(w) => {
            let have = w.len() as u64 * 2;
            if have < need {
                return Err(truncated(have));
            }
            // OW was decoded into native words; rebuild the file's byte
            // order so that 8- and 32-bit samples in OW read right too.
            let mut b = Vec::with_capacity(w.len() * 2);
            for x in w.iter() {
                b.extend_from_slice(&if h.big_endian {
                    x.to_be_bytes()
                } else {
                    x.to_le_bytes()
                });
            }
            let b = planar_to_interleaved(&b, h);
            Raw::from_bytes(&b, n, layout)
        }
        PrimitiveValue::Empty => return Err(truncated(0)),
        _ => return Err(neither_bytes_nor_words()),
    })
}

/// Colour planes one after the other (PlanarConfiguration 1) to
/// interleaved RGB, frame by frame.
fn planar_to_interleaved<'a>(b: &'a [u8], h: &Header) -> std::borrow::Cow<'a, [u8]> {
    if h.samples != 3 || h.planar != 1 || h.bits_allocated != 8 {
        return b.into();
    }
    let plane = h.rows as usize * h.cols as usize;
    let frame = plane * 3;
    let mut out = Vec::with_capacity(b.len());
    for f in b.chunks_exact(frame) {
        for i in 0..plane {
            out.extend_from_slice(&[f[i], f[plane + i], f[2 * plane + i]]);
        }
    }
    out.into()
}

fn decode_encapsulated(obj: &Object, h: &Header) -> Result<Vec<u8>> {
    use dicom_pixeldata::PixelDecoder;
    let name = TransferSyntaxRegistry
        .get(&h.ts_uid)
        .map_or("compressed", |t| t.name());
    // The decoders are third-party code fed untrusted bytes: a panic in
    // one is reported as corrupt data rather than taking the program down.
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        obj.decode_pixel_data().map(|d| d.into_data())
    }));
    match r {
        Ok(Ok(d)) => Ok(d),
        Ok(Err(e)) => Err(FormatError::invalid(format!(
            "{name} pixel data could not be decoded: {}",
            super::header::chain(&e)
        ))),
        Err(_) => Err(FormatError::invalid(format!(
            "{name} pixel data is corrupt (the decoder failed)"
        ))),
    }
}
