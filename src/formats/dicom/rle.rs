//! DICOM RLE Lossless (PS3.5 Annex G) for 8-, 16- and 32-bit samples.
//! dicom-pixeldata's RLE decoder stops at 16 bits, and RT dose grids are
//! 32-bit. Each frame is one fragment: a 64-byte header with up to 15
//! segment offsets, then one PackBits segment per sample byte, most
//! significant byte first, channel by channel.

use super::super::{FormatError, Result};

/// Decode one frame into little-endian interleaved samples.
pub fn decode_frame(
    frag: &[u8],
    pixels: usize,
    channels: usize,
    bytes_per_sample: usize,
    out: &mut Vec<u8>,
) -> Result<()> {
    let bad = |m: String| FormatError::invalid(format!("RLE data is corrupt: {m}"));
    let word = |i: usize| -> Option<usize> {
        let b: [u8; 4] = frag.get(i * 4..i * 4 + 4)?.try_into().ok()?;
        Some(u32::from_le_bytes(b) as usize)
    };
    let n = word(0).ok_or_else(|| bad("fragment shorter than its 64-byte header".into()))?;
    let want = channels * bytes_per_sample;
    if n != want || n > 15 || frag.len() < 64 {
        return Err(bad(format!(
            "{n} segments where {channels} channel(s) of {} bits need {want}",
            bytes_per_sample * 8
        )));
    }
    let offsets: Vec<usize> = (1..=n).filter_map(word).collect();
    let start = out.len();
    out.resize(start + pixels * want, 0);
    let frame = &mut out[start..];
    for (s, &off) in offsets.iter().enumerate() {
        let end = offsets.get(s + 1).copied().unwrap_or(frag.len());
        let seg = frag
            .get(off..end.max(off).min(frag.len()))
            .ok_or_else(|| bad(format!("segment {s} starts at {off}, past the fragment")))?;
        let (ch, b) = (s / bytes_per_sample, s % bytes_per_sample);
        // Segment b of a channel holds byte b counted from the most
        // significant: little-endian position bytes_per_sample - 1 - b.
        let pos = ch * bytes_per_sample + (bytes_per_sample - 1 - b);
        let got = unpack(seg, pixels, |i, v| frame[i * want + pos] = v);
        if got < pixels {
            return Err(bad(format!(
                "segment {s} decodes to {got} bytes where the frame has {pixels} pixels"
            )));
        }
    }
    Ok(())
}

/// PackBits: write up to `limit` bytes through `put`; returns the count.
fn unpack(seg: &[u8], limit: usize, mut put: impl FnMut(usize, u8)) -> usize {
    let (mut i, mut n) = (0usize, 0usize);
    while i < seg.len() && n < limit {
        let h = seg[i] as i8;
        i += 1;
        if h >= 0 {
            let run = h as usize + 1;
            for k in 0..run {
                let Some(&v) = seg.get(i + k) else { return n };
                if n == limit {
                    return n;
                }
                put(n, v);
                n += 1;
            }
            i += run;
        } else if h != -128 {
            let Some(&v) = seg.get(i) else { return n };
            i += 1;
            for _ in 0..(1 - h as isize) as usize {
                if n == limit {
                    return n;
                }
                put(n, v);
                n += 1;
            }
        }
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(offsets: &[u32]) -> Vec<u8> {
        let mut h = vec![0u8; 64];
        h[..4].copy_from_slice(&(offsets.len() as u32).to_le_bytes());
        for (i, o) in offsets.iter().enumerate() {
            h[4 + 4 * i..8 + 4 * i].copy_from_slice(&o.to_le_bytes());
        }
        h
    }

    #[test]
    fn sixteen_bit_runs_and_literals() {
        // Two pixels 0x0102, 0x0103: high bytes a run of 2 x 0x01,
        // low bytes literals 02 03.
        let mut f = header(&[64, 66]);
        f.extend_from_slice(&[0xFF, 0x01]);
        f.extend_from_slice(&[0x01, 0x02, 0x03]);
        let mut out = Vec::new();
        decode_frame(&f, 2, 1, 2, &mut out).unwrap();
        assert_eq!(out, vec![0x02, 0x01, 0x03, 0x01]);
    }

    #[test]
    fn short_or_hostile_segments_are_errors() {
        let mut f = header(&[64]);
        f.extend_from_slice(&[0xFF, 0x07]);
        let mut out = Vec::new();
        assert!(decode_frame(&f, 3, 1, 1, &mut out).is_err());
        // Offset past the end.
        let f = header(&[9000]);
        assert!(decode_frame(&f, 1, 1, 1, &mut Vec::new()).is_err());
        // Segment count that does not fit the sample size.
        let f = header(&[64, 64, 64]);
        assert!(decode_frame(&f, 1, 1, 4, &mut Vec::new()).is_err());
        assert!(decode_frame(&[1, 2], 1, 1, 1, &mut Vec::new()).is_err());
        // A run longer than the frame stops at the frame.
        let mut f = header(&[64]);
        f.extend_from_slice(&[0x81, 0x05]);
        let mut out = Vec::new();
        decode_frame(&f, 4, 1, 1, &mut out).unwrap();
        assert_eq!(out, vec![5; 4]);
    }
}
