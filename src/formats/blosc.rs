//! Blosc1 chunks, as OpenVDB and NanoVDB store compressed node data,
//! through c-blosc (the `blosc-src` crate builds it with a C compiler, with
//! its LZ4, zlib and Zstandard codecs; Zarr's Blosc codec is the same
//! library).
//!
//! c-blosc trusts a chunk's header, so every chunk is validated against the
//! bytes present before it is decoded, and its size against what the
//! caller expects: a hostile header cannot make it read or write outside
//! the two buffers.

/// The decoded size a Blosc chunk's header declares, if the header is
/// consistent with the `frame.len()` bytes present.
pub fn decoded_size(frame: &[u8]) -> Option<usize> {
    if frame.len() < 16 {
        return None;
    }
    let mut nbytes = 0usize;
    // SAFETY: the pointer and length describe `frame`, borrowed for the
    // call; c-blosc reads at most `frame.len()` bytes and writes `nbytes`.
    let status = unsafe {
        blosc_src::blosc_cbuffer_validate(frame.as_ptr().cast(), frame.len(), &mut nbytes)
    };
    (status == 0).then_some(nbytes)
}

/// Decode the chunk `frame` into `dest`, which must be exactly the size its
/// header declares. Err names what did not hold.
pub fn decode_into(frame: &[u8], dest: &mut [u8]) -> Result<(), String> {
    match decoded_size(frame) {
        None => return Err("the Blosc chunk's header does not fit its bytes".into()),
        Some(n) if n != dest.len() => {
            return Err(format!(
                "the Blosc chunk holds {n} bytes where {} were expected",
                dest.len()
            ))
        }
        Some(_) => {}
    }
    // SAFETY: `frame` passed `blosc_cbuffer_validate`, so c-blosc reads
    // within it; `dest` is exactly the declared size and c-blosc never
    // writes past `destsize`. One internal thread keeps the call free of
    // shared state.
    let n = unsafe {
        blosc_src::blosc_decompress_ctx(
            frame.as_ptr().cast(),
            dest.as_mut_ptr().cast(),
            dest.len(),
            1,
        )
    };
    if usize::try_from(n).ok() == Some(dest.len()) {
        Ok(())
    } else {
        Err(format!("the Blosc chunk does not decode (status {n})"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_that_lie_are_refused_before_decoding() {
        assert_eq!(decoded_size(&[]), None);
        assert_eq!(decoded_size(&[0u8; 8]), None);
        // Version 2, flags "memcpyed", typesize 1, nbytes 4, blocksize 4,
        // cbytes 20: a stored chunk of 4 bytes.
        let mut ok = vec![2u8, 1, 0x02, 1];
        for w in [4u32, 4, 20] {
            ok.extend(w.to_le_bytes());
        }
        ok.extend([7, 8, 9, 10]);
        assert_eq!(decoded_size(&ok), Some(4));
        let mut out = [0u8; 4];
        decode_into(&ok, &mut out).unwrap();
        assert_eq!(out, [7, 8, 9, 10]);
        // The wrong destination size, and a header promising more bytes than present.
        assert!(decode_into(&ok, &mut [0u8; 3]).is_err());
        let mut cut = ok.clone();
        cut.truncate(18);
        assert_eq!(decoded_size(&cut), None);
    }
}
