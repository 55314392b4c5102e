//! A bounds-checked little-endian cursor over the bytes of a `.vdb` file.
//!
//! Every read in the OpenVDB reader goes through [`Reader`], so that a cut or corrupted file
//! yields [`VdbError::Invalid`] instead of a panic, and so that no length read from the file
//! is trusted before it has been checked against the bytes that are actually left.

use super::parse::VdbError;

/// A position in a byte slice; reads advance it and fail past the end.
#[derive(Clone)]
pub(super) struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// A reader at `pos`, which must lie inside the slice (the end itself is allowed).
    pub(super) fn at(data: &'a [u8], pos: u64, what: &str) -> Result<Self, VdbError> {
        match usize::try_from(pos) {
            Ok(p) if p <= data.len() => Ok(Self { data, pos: p }),
            _ => Err(VdbError::Invalid(format!(
                "{what} offset {pos} lies past the end of the {}-byte file",
                data.len()
            ))),
        }
    }

    /// The current offset from the start of the file.
    pub(super) fn pos(&self) -> usize {
        self.pos
    }

    /// Bytes left after the current position.
    pub(super) fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }

    /// The next `n` bytes, or an error naming `what` if the file ends first.
    pub(super) fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], VdbError> {
        if n > self.remaining() {
            return Err(VdbError::Invalid(format!(
                "file ends at byte {} while reading {what} ({n} bytes needed, {} left)",
                self.data.len(),
                self.remaining()
            )));
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    /// Skips `n` bytes.
    pub(super) fn skip(&mut self, n: usize, what: &str) -> Result<(), VdbError> {
        self.take(n, what).map(|_| ())
    }

    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], VdbError> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N, what)?);
        Ok(a)
    }

    pub(super) fn u8(&mut self, what: &str) -> Result<u8, VdbError> {
        Ok(self.array::<1>(what)?[0])
    }

    pub(super) fn u32(&mut self, what: &str) -> Result<u32, VdbError> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }

    pub(super) fn i32(&mut self, what: &str) -> Result<i32, VdbError> {
        Ok(i32::from_le_bytes(self.array(what)?))
    }

    pub(super) fn i64(&mut self, what: &str) -> Result<i64, VdbError> {
        Ok(i64::from_le_bytes(self.array(what)?))
    }

    pub(super) fn f64(&mut self, what: &str) -> Result<f64, VdbError> {
        Ok(f64::from_le_bytes(self.array(what)?))
    }

    /// Three `i32`s, as OpenVDB writes a `Coord`.
    pub(super) fn coord(&mut self, what: &str) -> Result<[i32; 3], VdbError> {
        Ok([self.i32(what)?, self.i32(what)?, self.i32(what)?])
    }

    /// `n` doubles in file order.
    pub(super) fn f64s<const N: usize>(&mut self, what: &str) -> Result<[f64; N], VdbError> {
        let mut out = [0.0; N];
        for v in &mut out {
            *v = self.f64(what)?;
        }
        Ok(out)
    }

    /// A `u32` length followed by that many bytes, as OpenVDB writes names and strings.
    /// Bytes that are not UTF-8 are replaced rather than rejected, since names are only shown.
    pub(super) fn string(&mut self, what: &str) -> Result<String, VdbError> {
        let len = self.u32(what)? as usize;
        let raw = self.take(len, what)?;
        Ok(String::from_utf8_lossy(raw).into_owned())
    }

    /// A node mask of `words` 64-bit words.
    pub(super) fn mask(&mut self, words: usize, what: &str) -> Result<Vec<u64>, VdbError> {
        let raw = self.take(words.saturating_mul(8), what)?;
        Ok(raw
            .chunks_exact(8)
            .map(|c| u64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
            .collect())
    }
}

/// Whether bit `i` of a node mask is set; bits past the mask read as unset.
pub(super) fn bit(mask: &[u64], i: usize) -> bool {
    mask.get(i / 64).is_some_and(|w| (w >> (i % 64)) & 1 == 1)
}

/// Number of set bits in a node mask.
pub(super) fn count_ones(mask: &[u64]) -> usize {
    mask.iter().map(|w| w.count_ones() as usize).sum()
}
