//! Reading helpers shared by the loaders: bounded reads, memory mapping and
//! decompression with an output cap (the defence against bombs).

#[cfg(unix)]
mod sigbus;

use super::{FormatError, Result};
use std::io::Read;
use std::path::Path;

/// The first `n` bytes of a file (fewer if it is shorter).
pub fn read_head(path: &Path, n: usize) -> Result<Vec<u8>> {
    let f = std::fs::File::open(path)?;
    let mut buf = Vec::with_capacity(n);
    f.take(n as u64).read_to_end(&mut buf)?;
    Ok(buf)
}

/// A read-only view of a whole file. Memory mapping gives page-cache speed
/// for large raw, NRRD and DDS payloads; small files are read.
pub enum FileBytes {
    /// Mapped file.
    Mapped(Mapped),
    /// Mapped file, read on demand and shareable with the samples that
    /// view it (see [`map_lazy`]).
    Lazy(std::sync::Arc<Mapped>),
    /// Read into memory.
    Owned(Vec<u8>),
}

impl FileBytes {
    /// The map, where samples may view it instead of copying it.
    pub fn backing(&self) -> Option<std::sync::Arc<dyn crate::volume::Backing>> {
        match self {
            FileBytes::Lazy(m) => Some(m.clone()),
            _ => None,
        }
    }
}

/// A mapped file, watched so that its shrinking under the map is caught
/// (see [`shrink_count`]).
pub struct Mapped {
    // Field order is drop order: stop watching before unmapping.
    #[cfg(unix)]
    _watch: sigbus::Watch,
    map: memmap2::Mmap,
}

impl std::ops::Deref for FileBytes {
    type Target = [u8];
    fn deref(&self) -> &[u8] {
        match self {
            FileBytes::Mapped(m) => &m.map,
            FileBytes::Lazy(m) => &m.map,
            FileBytes::Owned(v) => v,
        }
    }
}

/// How many times, in this process, a mapped file was found cut short
/// while being read. Such reads see zeros past the cut instead of killing
/// the process; a load during which this count moves must fail.
pub fn shrink_count() -> u64 {
    #[cfg(unix)]
    {
        sigbus::faults()
    }
    #[cfg(not(unix))]
    {
        0
    }
}

/// Watch a fresh map, or give it back when it cannot be watched.
fn watched(map: memmap2::Mmap) -> Option<Mapped> {
    #[cfg(unix)]
    {
        let w = sigbus::watch(map.as_ptr(), map.len())?;
        Some(Mapped { _watch: w, map })
    }
    #[cfg(not(unix))]
    {
        Some(Mapped { map })
    }
}

/// Map a file (or read it, when it is small or cannot be mapped).
pub fn map_file(path: &Path) -> Result<FileBytes> {
    let f = std::fs::File::open(path)?;
    let meta = f.metadata()?;
    if !meta.is_file() {
        // A header may name /dev/zero or a FIFO as its data file: reading
        // that would never end.
        return Err(FormatError::invalid(format!(
            "{} is not a regular file",
            path.display()
        )));
    }
    let len = meta.len();
    if len >= 1 << 20 {
        // SAFETY: the map is read-only, and every read of it is bounds-checked
        // slice access. A file truncated by another process while mapped
        // raises SIGBUS, which the watch turns into zeros and a count that
        // the registry checks (see `sigbus`); unwatched maps are not used.
        // `populate` faults the pages in one go, which makes large loads fast.
        if let Some(m) = unsafe { memmap2::MmapOptions::new().populate().map(&f) }
            .ok()
            .and_then(watched)
        {
            return Ok(FileBytes::Mapped(m));
        }
    }
    let mut v = Vec::with_capacity(len.min(1 << 30) as usize);
    let mut f = f;
    f.read_to_end(&mut v)?;
    Ok(FileBytes::Owned(v))
}

/// A whole file mapped read-only and left in the page cache: its pages are
/// read when first touched and given back under memory pressure, so a
/// volume can be larger than memory. None when the file cannot be mapped
/// or watched (the caller reads it then). A file cut short after this
/// reads as zeros past the cut and moves [`shrink_count`].
pub fn map_lazy(f: &std::fs::File) -> Option<std::sync::Arc<Mapped>> {
    // SAFETY: as in `map_file`: read-only, bounds-checked reads, and a
    // watched map, so a shrinking file gives zeros rather than SIGBUS. No
    // `populate`: the point is to read on demand.
    // The kernel's default read-ahead suits bricks: each z-slice of a brick
    // is a run of rows in one contiguous stretch of the file.
    let map = unsafe { memmap2::MmapOptions::new().map(f) }.ok()?;
    watched(map).map(std::sync::Arc::new)
}

/// [`map_file`], but a file of at least `min` bytes is mapped with
/// [`map_lazy`] (read on demand), so that its samples can view the map.
pub fn map_file_lazy(path: &Path, min: u64) -> Result<FileBytes> {
    let f = std::fs::File::open(path)?;
    let meta = f.metadata()?;
    if meta.is_file() && meta.len() >= min {
        if let Some(m) = map_lazy(&f) {
            return Ok(FileBytes::Lazy(m));
        }
    }
    map_file(path)
}

impl crate::volume::Backing for Mapped {
    fn bytes(&self) -> &[u8] {
        &self.map
    }
}

/// [`map_file`] for a file a header names (a detached data file): I/O
/// errors say which file they concern, since the registry names only the
/// header.
pub fn map_named(path: &Path) -> Result<FileBytes> {
    map_file(path).map_err(|e| naming_data_file(path, e))
}

/// An I/O error of a data file a header names, saying which file.
fn naming_data_file(path: &Path, e: FormatError) -> FormatError {
    match e {
        FormatError::Io(e) => FormatError::Io(std::io::Error::new(
            e.kind(),
            format!("data file {}: {e}", path.display()),
        )),
        e => e,
    }
}

/// `part`, a slice of `backing`'s bytes, as `ty` samples that view the map
/// instead of copying it; None where `part` is not in the map (it was
/// decoded) or is not aligned for `ty` (the caller decodes it then).
pub fn view_samples(
    ty: crate::volume::SampleType,
    backing: std::sync::Arc<dyn crate::volume::Backing>,
    part: &[u8],
) -> Option<crate::volume::Samples> {
    let base = backing.bytes().as_ptr() as usize;
    let at = (part.as_ptr() as usize).checked_sub(base)?;
    crate::volume::Samples::mapped(ty, backing, at, part.len() / ty.size())
}

/// [`map_file_lazy`] for a file a header names, with I/O errors naming it
/// (see [`map_named`]).
pub fn map_named_lazy(path: &Path, min: u64) -> Result<FileBytes> {
    map_file_lazy(path, min).map_err(|e| naming_data_file(path, e))
}

/// Compression of a payload.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Codec {
    /// gzip (RFC 1952).
    Gzip,
    /// zlib (RFC 1950).
    Zlib,
    /// Zstandard.
    Zstd,
    /// bzip2.
    Bzip2,
}

/// Decompress `data`, refusing to produce more than `cap` bytes. When
/// `expected` is given the output must be exactly that long.
pub fn decompress(codec: Codec, data: &[u8], cap: u64, expected: Option<u64>) -> Result<Vec<u8>> {
    let limit = expected.map_or(cap, |e| e.min(cap));
    let reader: Box<dyn Read + '_> = match codec {
        Codec::Gzip => Box::new(flate2::read::MultiGzDecoder::new(data)),
        Codec::Zlib => Box::new(flate2::read::ZlibDecoder::new(data)),
        Codec::Bzip2 => Box::new(bzip2::read::MultiBzDecoder::new(data)),
        Codec::Zstd => Box::new(
            ruzstd::decoding::StreamingDecoder::new(data)
                .map_err(|e| FormatError::invalid(format!("zstd stream: {e}")))?,
        ),
    };
    let mut out = Vec::with_capacity(limit.min(1 << 28) as usize);
    // Read one byte past the limit to tell "exactly full" from "bomb".
    let n = reader.take(limit + 1).read_to_end(&mut out).map_err(|e| {
        FormatError::invalid(format!("{codec:?} data is corrupt or truncated: {e}"))
    })?;
    if n as u64 > limit {
        return Err(match expected {
            Some(e) if e <= cap => FormatError::invalid(format!(
                "{codec:?} data decompresses to more than the {e} bytes the header says"
            )),
            _ => FormatError::TooLarge {
                what: format!("{codec:?} data"),
                needed: n as u64,
                cap,
            },
        });
    }
    if let Some(e) = expected {
        if (n as u64) < e {
            return Err(FormatError::Truncated {
                what: format!("decompressed {codec:?} data"),
                expected: e,
                actual: n as u64,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn gz(data: &[u8]) -> Vec<u8> {
        let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        e.write_all(data).unwrap();
        e.finish().unwrap()
    }

    #[test]
    fn bomb_is_capped() {
        let z = gz(&vec![0u8; 10 << 20]);
        assert!(z.len() < 100_000);
        let e = decompress(Codec::Gzip, &z, 1 << 20, None).unwrap_err();
        assert!(matches!(e, FormatError::TooLarge { .. }), "{e}");
    }

    #[test]
    fn truncated_stream_is_an_error() {
        let z = gz(&(0..100_000u32)
            .map(|i| (i * 7 % 251) as u8)
            .collect::<Vec<_>>());
        let cut = &z[..z.len() / 2];
        assert!(decompress(Codec::Gzip, cut, 1 << 30, Some(100_000)).is_err());
    }

    #[test]
    fn devices_are_not_read() {
        let e = map_file(Path::new("/dev/zero")).err().expect("refused");
        assert!(e.to_string().contains("not a regular file"), "{e}");
    }

    #[test]
    fn data_file_errors_name_the_file() {
        // A regular file by its mode whose reads fail.
        let e = map_named(Path::new("/proc/self/mem"))
            .err()
            .expect("refused");
        assert!(matches!(e, FormatError::Io(_)), "{e}");
        assert!(e.to_string().contains("/proc/self/mem"), "{e}");
        let e = map_named(Path::new("/no/such/data.raw"))
            .err()
            .expect("refused");
        assert!(e.to_string().contains("/no/such/data.raw"), "{e}");
    }

    #[test]
    fn exact_length_passes() {
        let z = gz(&[1, 2, 3]);
        assert_eq!(
            decompress(Codec::Gzip, &z, 3, Some(3)).unwrap(),
            vec![1, 2, 3]
        );
        assert!(decompress(Codec::Gzip, &z, 100, Some(2)).is_err());
    }
}
