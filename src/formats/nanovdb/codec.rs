//! Decoding a grid payload (NONE, ZIP or BLOSC) back into the grid buffer.
//!
//! NONE stores the buffer as is. ZIP stores a u64 byte count and one zlib stream.
//! BLOSC stores the buffer in chunks of at most 1 GiB, each a u64 byte count and one
//! Blosc 1 frame. Decoded sizes come from the untrusted header, so before memory is
//! reserved they are held to what the compressed bytes could possibly expand to, and
//! a caller that only needs the first bytes (the grid and root headers) can ask for
//! a prefix: ZIP then stops inflating early, BLOSC stops after the first chunk.

use std::borrow::Cow;
use std::io::Read;

use super::container::{Codec, FileGrid};
use super::layout::u64_at;
use super::parse::NanoVdbError;

/// The chunk size `io::Internal::write` uses for BLOSC.
const BLOSC_CHUNK: usize = 1 << 30;
/// Deflate cannot expand by more than about 1032:1.
const ZIP_MAX_RATIO: usize = 1032;
/// LZ4 and BloscLZ, the codecs a Blosc frame from NanoVDB uses, stay under 256:1.
const BLOSC_MAX_RATIO: usize = 256;
/// Headroom for headers over the ratio bounds.
const SLACK: usize = 64 * 1024;

fn invalid(msg: String) -> NanoVdbError {
    NanoVdbError::Invalid(msg)
}

/// The first `want` bytes (all of them when `None`) of the grid buffer, possibly more.
pub fn decode<'a>(grid: &FileGrid<'a>, want: Option<usize>) -> Result<Cow<'a, [u8]>, NanoVdbError> {
    let size = usize::try_from(grid.grid_size).map_err(|_| {
        invalid(format!(
            "grid '{}' claims {} bytes",
            grid.name, grid.grid_size
        ))
    })?;
    let want = want.map_or(size, |w| w.min(size));
    match grid.codec {
        Codec::None => grid.payload.get(..size).map(Cow::Borrowed).ok_or_else(|| {
            invalid(format!(
                "grid '{}' needs {size} bytes, the file holds {}",
                grid.name,
                grid.payload.len()
            ))
        }),
        Codec::Zip => inflate(grid, size, want).map(Cow::Owned),
        Codec::Blosc => unblosc(grid, size, want).map(Cow::Owned),
    }
}

/// A vector of `n` bytes, reserved without aborting when memory is short.
fn reserve(n: usize, what: &str) -> Result<Vec<u8>, NanoVdbError> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|_| NanoVdbError::Unsupported(format!("cannot reserve {n} bytes for {what}")))?;
    Ok(v)
}

fn inflate(grid: &FileGrid<'_>, size: usize, want: usize) -> Result<Vec<u8>, NanoVdbError> {
    let stream_len = u64_at(grid.payload, 0, "ZIP stream size")?;
    let stream = usize::try_from(stream_len)
        .ok()
        .and_then(|n| grid.payload.get(8..8usize.checked_add(n)?))
        .ok_or_else(|| {
            invalid(format!(
                "ZIP stream of {stream_len} bytes does not fit the {} payload bytes",
                grid.payload.len()
            ))
        })?;
    if size
        > stream
            .len()
            .saturating_mul(ZIP_MAX_RATIO)
            .saturating_add(SLACK)
    {
        return Err(invalid(format!(
            "a ZIP stream of {} bytes cannot inflate to {size} bytes",
            stream.len()
        )));
    }
    let mut out = reserve(want, "an inflated grid")?;
    flate2::read::ZlibDecoder::new(stream)
        .take(want as u64)
        .read_to_end(&mut out)
        .map_err(|e| invalid(format!("ZIP stream of grid '{}': {e}", grid.name)))?;
    if out.len() < want {
        return Err(invalid(format!(
            "ZIP stream of grid '{}' ends after {} of {want} bytes",
            grid.name,
            out.len()
        )));
    }
    Ok(out)
}

fn unblosc(grid: &FileGrid<'_>, size: usize, want: usize) -> Result<Vec<u8>, NanoVdbError> {
    let mut out = Vec::new();
    let mut at = 0usize;
    while out.len() < want {
        let chunk_len = (size - out.len()).min(BLOSC_CHUNK);
        let frame_len = u64_at(grid.payload, at, "BLOSC chunk size")?;
        let frame = usize::try_from(frame_len)
            .ok()
            .and_then(|n| grid.payload.get(at + 8..(at + 8).checked_add(n)?))
            .ok_or_else(|| {
                invalid(format!(
                    "BLOSC chunk of {frame_len} bytes at payload byte {at} runs past the end"
                ))
            })?;
        at += 8 + frame.len();
        let frame_size = crate::formats::blosc::decoded_size(frame).ok_or_else(|| {
            invalid(format!(
                "BLOSC chunk at payload byte {} has an inconsistent header",
                at - frame.len()
            ))
        })?;
        if frame_size != chunk_len {
            return Err(invalid(format!(
                "BLOSC chunk holds {frame_size} bytes where {chunk_len} were expected"
            )));
        }
        if chunk_len
            > frame
                .len()
                .saturating_mul(BLOSC_MAX_RATIO)
                .saturating_add(SLACK)
        {
            return Err(invalid(format!(
                "a BLOSC chunk of {} bytes cannot hold {chunk_len} bytes",
                frame.len()
            )));
        }
        let start = out.len();
        out.try_reserve_exact(chunk_len).map_err(|_| {
            NanoVdbError::Unsupported(format!(
                "cannot reserve {chunk_len} bytes for a BLOSC chunk"
            ))
        })?;
        out.resize(start + chunk_len, 0);
        crate::formats::blosc::decode_into(frame, &mut out[start..])
            .map_err(|e| invalid(format!("BLOSC chunk of grid '{}': {e}", grid.name)))?;
    }
    Ok(out)
}
