//! An array's binary payload in VTK XML: a header of UInt32 or UInt64 words
//! (`header_type`), one byte count, or for zlib `nblocks, block_size,
//! last_block_size, csize[nblocks]`, then the bytes, read from the raw
//! appended block or from base64 text.
//!
//! VTK base64-encodes a header and its data either as one stream or as two
//! (each padded); decoding quantum by quantum reads both the same way. Every
//! size in a header is checked against the bytes present and the size the
//! extent needs before a buffer is made from it.

use super::elements::{invalid, too_big, truncated};
use super::parse::{Result, VtkError};
use std::borrow::Cow;
use std::io::Read;

/// zlib cannot expand data by more than about 1032:1, so a block claiming
/// more than this from its compressed size is a lie; used to size buffers.
const ZLIB_MAX_RATIO: u64 = 1032;

/// How the file stores payloads (from the `<VTKFile>` attributes).
pub(super) struct Layout<'s> {
    pub(super) header64: bool,
    pub(super) big_endian: bool,
    pub(super) compressor: Option<&'s str>,
}

/// Where a payload's bytes come from.
pub(super) enum Source<'a> {
    Raw { data: &'a [u8], pos: usize },
    B64(B64<'a>),
}

impl<'a> Source<'a> {
    /// Raw bytes from `pos`; the caller checks `pos <= data.len()`.
    pub(super) fn raw(data: &'a [u8], pos: usize) -> Self {
        Source::Raw {
            data,
            pos: pos.min(data.len()),
        }
    }

    /// Base64 text from character `pos`.
    pub(super) fn base64(text: &'a [u8], pos: usize) -> Self {
        Source::B64(B64 {
            text,
            pos: pos.min(text.len()),
            carry: Vec::new(),
        })
    }

    fn take(&mut self, n: u64, what: &str) -> Result<Cow<'a, [u8]>> {
        match self {
            Source::Raw { data, pos } => {
                let avail = data.len() - *pos;
                let n = usize::try_from(n)
                    .ok()
                    .filter(|&n| n <= avail)
                    .ok_or_else(|| truncated(format!("{what} needs {n} bytes, {avail} remain")))?;
                let s = &data[*pos..*pos + n];
                *pos += n;
                Ok(Cow::Borrowed(s))
            }
            Source::B64(b) => b.take(n, what).map(Cow::Owned),
        }
    }
}

/// Read one array's payload (header, then plain or zlib blocks); its size
/// must be exactly `expected`, which the caller has already budgeted.
pub(super) fn read_payload<'a>(
    src: &mut Source<'a>,
    scan: &Layout,
    expected: u64,
    what: &str,
) -> Result<Cow<'a, [u8]>> {
    let hs: u64 = if scan.header64 { 8 } else { 4 };
    let words = |b: &[u8]| -> Vec<u64> {
        b.chunks_exact(hs as usize)
            .map(|c| {
                let mut a = [0u8; 8];
                if scan.big_endian {
                    a[8 - c.len()..].copy_from_slice(c);
                    u64::from_be_bytes(a)
                } else {
                    a[..c.len()].copy_from_slice(c);
                    u64::from_le_bytes(a)
                }
            })
            .collect()
    };
    let Some(compressor) = scan.compressor else {
        let n = words(&src.take(hs, what)?)[0];
        if n != expected {
            return Err(invalid(format!(
                "{what}: header says {n} bytes, its extent needs {expected}"
            )));
        }
        return src.take(n, what);
    };
    if compressor != "vtkZLibDataCompressor" {
        return Err(VtkError::Unsupported(format!("compressor {compressor}")));
    }
    let h = words(&src.take(3 * hs, what)?);
    let (nblocks, block, last) = (h[0], h[1], h[2]);
    let lie = |m: String| invalid(format!("{what}: {m}"));
    if nblocks == 0 {
        return if expected == 0 {
            Ok(Cow::Borrowed(&[]))
        } else {
            Err(lie("no compressed blocks".into()))
        };
    }
    if block == 0 || last > block {
        return Err(lie(format!("block size {block}, last block {last}")));
    }
    let last_len = if last == 0 { block } else { last };
    let total = (nblocks - 1)
        .checked_mul(block)
        .and_then(|t| t.checked_add(last_len));
    if total != Some(expected) {
        let held = total.map_or("over 2^64".to_string(), |t| t.to_string());
        return Err(lie(format!(
            "{nblocks} blocks of {block} hold {held} bytes, its extent needs {expected}"
        )));
    }
    let sizes_len = nblocks.checked_mul(hs).ok_or_else(|| too_big(what))?;
    let csizes = words(&src.take(sizes_len, what)?);
    let csum = csizes
        .iter()
        .try_fold(0u64, |a, &c| a.checked_add(c))
        .ok_or_else(|| too_big(what))?;
    let packed = src.take(csum, what)?;
    let cap = expected.min(csum.saturating_mul(ZLIB_MAX_RATIO).saturating_add(64));
    let mut out = Vec::with_capacity(usize::try_from(cap).map_err(|_| too_big(what))?);
    let mut at = 0usize;
    for (k, &c) in csizes.iter().enumerate() {
        let c = c as usize; // c ≤ csum, which was taken from the input
        let want = if k as u64 + 1 == nblocks {
            last_len
        } else {
            block
        };
        let before = out.len();
        flate2::read::ZlibDecoder::new(&packed[at..at + c])
            .take(want.saturating_add(1))
            .read_to_end(&mut out)
            .map_err(|e| lie(format!("zlib block {k}: {e}")))?;
        if (out.len() - before) as u64 != want {
            return Err(lie(format!(
                "zlib block {k} holds {} bytes, not {want}",
                out.len() - before
            )));
        }
        at += c;
    }
    Ok(Cow::Owned(out))
}

/// A base64 reader that decodes 4-character quanta one at a time, so a
/// padded header followed by separately encoded data reads correctly.
pub(super) struct B64<'a> {
    text: &'a [u8],
    pos: usize,
    carry: Vec<u8>,
}

impl<'a> B64<'a> {
    fn take(&mut self, n: u64, what: &str) -> Result<Vec<u8>> {
        let most = (self.text.len() - self.pos) as u64 / 4 * 3 + self.carry.len() as u64;
        if n > most {
            return Err(truncated(format!(
                "{what} needs {n} bytes, the base64 text holds at most {most}"
            )));
        }
        let n = n as usize; // n ≤ most, which is below the text length
        let mut out = Vec::with_capacity(n);
        let from_carry = n.min(self.carry.len());
        out.extend(self.carry.drain(..from_carry));
        while out.len() < n {
            let (q, len) = self
                .quantum()?
                .ok_or_else(|| truncated(format!("{what}: base64 text ends early")))?;
            let need = n - out.len();
            out.extend_from_slice(&q[..len.min(need)]);
            if len > need {
                self.carry.extend_from_slice(&q[need..len]);
            }
        }
        Ok(out)
    }

    fn quantum(&mut self) -> Result<Option<([u8; 3], usize)>> {
        let mut c = [0u8; 4];
        let mut k = 0;
        while k < 4 {
            let Some(&b) = self.text.get(self.pos) else {
                return if k == 0 {
                    Ok(None)
                } else {
                    Err(invalid("base64 text ends inside a quantum"))
                };
            };
            self.pos += 1;
            if !b.is_ascii_whitespace() {
                c[k] = b;
                k += 1;
            }
        }
        let bad = || invalid("bad base64 text");
        let v = |b: u8| -> Option<u32> {
            Some(match b {
                b'A'..=b'Z' => b - b'A',
                b'a'..=b'z' => b - b'a' + 26,
                b'0'..=b'9' => b - b'0' + 52,
                b'+' => 62,
                b'/' => 63,
                _ => return None,
            } as u32)
        };
        let len = match (c[2], c[3]) {
            (b'=', b'=') => 1,
            (_, b'=') => 2,
            _ => 3,
        };
        let mut word = 0u32;
        for (i, &ch) in c.iter().enumerate() {
            let d = if i > len { 0 } else { v(ch).ok_or_else(bad)? };
            word = word << 6 | d;
        }
        Ok(Some((
            [(word >> 16) as u8, (word >> 8) as u8, word as u8],
            len,
        )))
    }
}
