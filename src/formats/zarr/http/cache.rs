//! Caches behind [`super::HttpStore`].
//!
//! A viewer re-reads the same chunks constantly (panning back, switching
//! channels, re-opening a dataset), and every HTTP round trip costs tens to
//! hundreds of milliseconds. Two layers avoid most of them:
//!
//! * [`MemoryCache`]: a byte-bounded LRU of whole objects, byte ranges, sizes
//!   and "missing" answers, shared by all threads of one store.
//! * [`DiskCache`]: a directory of files that survives restarts, so re-opening
//!   a remote dataset does not download it again.
//!
//! Both are written by hand rather than pulled in as crates because the needs
//! are small and the project keeps its dependency tree short.

use std::collections::{BTreeMap, HashMap};
use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, PoisonError};
use std::time::{Duration, SystemTime};

use bytes::Bytes;
use zarrs::storage::byte_range::ByteRange;

/// The part of an object a request asks for.
///
/// Kept separate from zarrs' [`ByteRange`] so that it can be hashed, used as a
/// cache key and turned into a `Range` header in one place.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Span {
    /// The whole object, no `Range` header.
    Whole,
    /// `bytes=start-(start+len-1)`; `len` is never 0.
    Range { start: u64, len: u64 },
    /// `bytes=start-`; `start` is never 0.
    From(u64),
    /// `bytes=-n`, the last `n` bytes, answered without a HEAD first.
    Suffix(u64),
    /// A zero-length read: nothing to fetch.
    Empty,
}

impl From<ByteRange> for Span {
    fn from(range: ByteRange) -> Self {
        match range {
            ByteRange::FromStart(0, None) => Self::Whole,
            ByteRange::FromStart(start, None) => Self::From(start),
            ByteRange::FromStart(_, Some(0)) | ByteRange::Suffix(0) => Self::Empty,
            ByteRange::FromStart(start, Some(len)) => Self::Range { start, len },
            ByteRange::Suffix(n) => Self::Suffix(n),
        }
    }
}

impl Span {
    /// The `Range` header value, or `None` for a plain GET.
    pub(crate) fn header(self) -> Option<String> {
        match self {
            Self::Whole | Self::Empty => None,
            Self::Range { start, len } => Some(format!("bytes={start}-{}", start + len - 1)),
            Self::From(start) => Some(format!("bytes={start}-")),
            Self::Suffix(n) => Some(format!("bytes=-{n}")),
        }
    }

    /// Cuts this span out of a whole object, or `None` if it lies outside it.
    pub(crate) fn slice(self, whole: &Bytes) -> Option<Bytes> {
        let size = whole.len() as u64;
        let (start, end) = match self {
            Self::Whole => (0, size),
            Self::Empty => (0, 0),
            Self::Range { start, len } => (start, start.checked_add(len)?),
            Self::From(start) => (start, size),
            Self::Suffix(n) => (size.checked_sub(n)?, size),
        };
        if start > end || end > size {
            return None;
        }
        Some(whole.slice(usize::try_from(start).ok()?..usize::try_from(end).ok()?))
    }
}

/// What the memory cache remembers about one (key, span).
#[derive(Clone, Debug)]
pub(crate) enum Cached {
    /// The server answered 404: zarr reads a missing chunk as the fill value,
    /// and sparse datasets ask for the same missing chunks over and over.
    Missing,
    /// Bytes of the object (or of a range of it).
    Data(Bytes),
    /// The object size from a HEAD request.
    Size(u64),
}

/// Cache key: the store key plus the span; `Span::Empty` stands for "size".
type MemKey = (String, Span);

struct MemEntry {
    value: Cached,
    tick: u64,
    cost: u64,
}

#[derive(Default)]
struct Lru {
    map: HashMap<MemKey, MemEntry>,
    order: BTreeMap<u64, MemKey>,
    tick: u64,
    bytes: u64,
}

/// A byte-bounded least-recently-used cache shared between threads.
///
/// One mutex around a map is enough: lookups are short compared to the
/// network requests they save.
pub(crate) struct MemoryCache {
    capacity: u64,
    lru: Mutex<Lru>,
}

/// Rough per-entry bookkeeping overhead, so that many tiny entries (404s,
/// sizes) still count against the budget.
const ENTRY_OVERHEAD: u64 = 96;

impl MemoryCache {
    pub(crate) fn new(capacity: u64) -> Self {
        Self {
            capacity,
            lru: Mutex::new(Lru::default()),
        }
    }

    pub(crate) fn get(&self, key: &str, span: Span) -> Option<Cached> {
        let mut lru = self.lru.lock().unwrap_or_else(PoisonError::into_inner);
        let lru = &mut *lru;
        lru.tick += 1;
        let tick = lru.tick;
        let map_key = (key.to_owned(), span);
        let entry = lru.map.get_mut(&map_key)?;
        lru.order.remove(&entry.tick);
        entry.tick = tick;
        lru.order.insert(tick, map_key);
        Some(entry.value.clone())
    }

    pub(crate) fn insert(&self, key: &str, span: Span, value: Cached) {
        let data_len = match &value {
            Cached::Data(b) => b.len() as u64,
            Cached::Missing | Cached::Size(_) => 0,
        };
        let cost = data_len + key.len() as u64 + ENTRY_OVERHEAD;
        if cost > self.capacity / 2 {
            return; // one huge object must not flush everything else
        }
        let mut lru = self.lru.lock().unwrap_or_else(PoisonError::into_inner);
        let lru = &mut *lru;
        lru.tick += 1;
        let tick = lru.tick;
        let map_key = (key.to_owned(), span);
        if let Some(old) = lru.map.remove(&map_key) {
            lru.order.remove(&old.tick);
            lru.bytes -= old.cost;
        }
        while lru.bytes + cost > self.capacity {
            let Some((_, oldest)) = lru.order.pop_first() else {
                break;
            };
            if let Some(old) = lru.map.remove(&oldest) {
                lru.bytes -= old.cost;
            }
        }
        lru.bytes += cost;
        lru.order.insert(tick, map_key.clone());
        lru.map.insert(map_key, MemEntry { value, tick, cost });
    }
}

/// File header: magic, identity length (u32), payload length (u64),
/// payload checksum (u64), then the identity and the payload.
const MAGIC: &[u8; 8] = b"VSHC\x01\0\0\0";
const HEADER_LEN: usize = 8 + 4 + 8 + 8;

/// FNV-1a, 64 bit: stable across Rust versions and platforms (unlike
/// `DefaultHasher`), which file names that outlive the process need.
fn fnv1a(data: &[u8], seed: u64) -> u64 {
    data.iter().fold(seed, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}
const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// A persistent cache of fetched objects and ranges under one directory.
///
/// Each entry is one file named by a hash of its identity (URL plus range).
/// The identity is repeated inside the file, so a hash collision is a miss,
/// never wrong data; a length and checksum make truncated or corrupted files
/// (a crash mid-write on another machine, a full disk) read as misses too.
/// Files are written to a temporary name and renamed, so a reader never sees
/// a half-written entry, even from another process. They are not fsynced:
/// that would cost a disk flush per chunk, and an entry garbled by a crash
/// fails its checksum and is fetched again.
pub(crate) struct DiskCache {
    dir: PathBuf,
    max_bytes: u64,
    /// Approximate total size; recomputed from the directory on eviction.
    total: Mutex<u64>,
    tmp_counter: AtomicU64,
}

impl DiskCache {
    pub(crate) fn open(dir: &Path, max_bytes: u64) -> io::Result<Self> {
        fs::create_dir_all(dir)?;
        let total = entries(dir)?.iter().map(|e| e.1).sum();
        Ok(Self {
            dir: dir.to_owned(),
            max_bytes,
            total: Mutex::new(total),
            tmp_counter: AtomicU64::new(0),
        })
    }

    fn path_for(&self, identity: &str) -> PathBuf {
        let a = fnv1a(identity.as_bytes(), FNV_OFFSET);
        let b = fnv1a(identity.as_bytes(), a);
        self.dir.join(format!("{a:016x}{b:016x}.bin"))
    }

    /// Returns the cached bytes, or `None` on a miss or an unreadable entry.
    pub(crate) fn get(&self, identity: &str) -> Option<Bytes> {
        let path = self.path_for(identity);
        let data = fs::read(&path).ok()?;
        match parse_entry(&data, identity) {
            Entry::Valid(range) => {
                // Refresh the mtime so that eviction drops the least recently used.
                if let Ok(file) = fs::File::options().write(true).open(&path) {
                    let _ = file.set_modified(SystemTime::now());
                }
                Some(Bytes::from(data).slice(range))
            }
            Entry::OtherIdentity => None,
            Entry::Corrupt => {
                let _ = fs::remove_file(&path);
                None
            }
        }
    }

    /// Stores an entry. Failures are returned but callers treat the cache as
    /// best effort: a full disk must not fail a read that already succeeded.
    pub(crate) fn put(&self, identity: &str, payload: &[u8]) -> io::Result<()> {
        let size = (HEADER_LEN + identity.len() + payload.len()) as u64;
        if size > self.max_bytes {
            return Ok(());
        }
        let n = self.tmp_counter.fetch_add(1, Ordering::Relaxed);
        let tmp = self.dir.join(format!(".{}-{n}.tmp", std::process::id()));
        let id_len = u32::try_from(identity.len()).map_err(io::Error::other)?;
        let write = || -> io::Result<()> {
            let mut file = fs::File::create(&tmp)?;
            file.write_all(MAGIC)?;
            file.write_all(&id_len.to_le_bytes())?;
            file.write_all(&(payload.len() as u64).to_le_bytes())?;
            file.write_all(&fnv1a(payload, FNV_OFFSET).to_le_bytes())?;
            file.write_all(identity.as_bytes())?;
            file.write_all(payload)?;
            fs::rename(&tmp, self.path_for(identity))
        };
        if let Err(e) = write() {
            let _ = fs::remove_file(&tmp);
            return Err(e);
        }
        let over = {
            let mut total = self.total.lock().unwrap_or_else(PoisonError::into_inner);
            *total += size;
            *total > self.max_bytes
        };
        if over {
            self.evict()?;
        }
        Ok(())
    }

    /// Deletes the oldest entries (by mtime) until the cache is at 90 % of its
    /// budget, leaving headroom so that not every write triggers a scan.
    fn evict(&self) -> io::Result<()> {
        let mut total = self.total.lock().unwrap_or_else(PoisonError::into_inner);
        let mut files = entries(&self.dir)?;
        files.sort_by_key(|e| e.2);
        let mut sum: u64 = files.iter().map(|e| e.1).sum();
        let target = self.max_bytes / 10 * 9;
        for (path, len, _) in files {
            if sum <= target {
                break;
            }
            if fs::remove_file(&path).is_ok() {
                sum -= len;
            }
        }
        *total = sum;
        Ok(())
    }
}

/// Cache entries as (path, size, mtime); stale temporary files of crashed
/// writers are removed on the way.
fn entries(dir: &Path) -> io::Result<Vec<(PathBuf, u64, SystemTime)>> {
    let mut out = Vec::new();
    for entry in fs::read_dir(dir)? {
        let entry = entry?;
        let path = entry.path();
        let Ok(meta) = entry.metadata() else { continue };
        let mtime = meta.modified().unwrap_or(SystemTime::UNIX_EPOCH);
        match path.extension().and_then(|e| e.to_str()) {
            Some("bin") if meta.is_file() => out.push((path, meta.len(), mtime)),
            Some("tmp") => {
                let age = SystemTime::now().duration_since(mtime).unwrap_or_default();
                if age > Duration::from_secs(3600) {
                    let _ = fs::remove_file(&path);
                }
            }
            _ => {}
        }
    }
    Ok(out)
}

enum Entry {
    Valid(std::ops::Range<usize>),
    OtherIdentity,
    Corrupt,
}

fn parse_entry(data: &[u8], identity: &str) -> Entry {
    let field = |at: usize, n: usize| data.get(at..at + n);
    let Some(magic) = field(0, 8) else {
        return Entry::Corrupt;
    };
    let (Some(id_len), Some(len), Some(sum)) = (field(8, 4), field(12, 8), field(20, 8)) else {
        return Entry::Corrupt;
    };
    if magic != MAGIC {
        return Entry::Corrupt;
    }
    let id_len = u32::from_le_bytes(id_len.try_into().unwrap_or_default()) as usize;
    let len = u64::from_le_bytes(len.try_into().unwrap_or_default());
    let sum = u64::from_le_bytes(sum.try_into().unwrap_or_default());
    let start = HEADER_LEN + id_len;
    if usize::try_from(len).ok().and_then(|l| l.checked_add(start)) != Some(data.len()) {
        return Entry::Corrupt;
    }
    if &data[HEADER_LEN..start] != identity.as_bytes() {
        return Entry::OtherIdentity;
    }
    if fnv1a(&data[start..], FNV_OFFSET) != sum {
        return Entry::Corrupt;
    }
    Entry::Valid(start..data.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memory_cache_evicts_least_recently_used() {
        let cache = MemoryCache::new(3 * (100 + 1 + ENTRY_OVERHEAD));
        for k in ["a", "b", "c"] {
            cache.insert(k, Span::Whole, Cached::Data(Bytes::from(vec![0; 100])));
        }
        assert!(cache.get("a", Span::Whole).is_some()); // "b" is now the oldest
        cache.insert("d", Span::Whole, Cached::Data(Bytes::from(vec![0; 100])));
        assert!(cache.get("b", Span::Whole).is_none());
        assert!(cache.get("a", Span::Whole).is_some());
        assert!(cache.get("d", Span::Whole).is_some());
    }

    #[test]
    fn disk_cache_rejects_damaged_files_and_evicts() {
        let dir = std::env::temp_dir().join(format!("vs-diskcache-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        let cache = DiskCache::open(&dir, 10_000).expect("open");
        cache.put("http://x/a", b"hello").expect("put");
        assert_eq!(cache.get("http://x/a").as_deref(), Some(&b"hello"[..]));
        assert!(cache.get("http://x/b").is_none());
        // Truncate the file: it must read as a miss, not as short data.
        let path = cache.path_for("http://x/a");
        let data = fs::read(&path).expect("read");
        fs::write(&path, &data[..data.len() - 2]).expect("write");
        assert!(cache.get("http://x/a").is_none());
        // Flip a payload byte: the checksum catches it.
        cache.put("http://x/a", b"hello").expect("put");
        let mut data = fs::read(&path).expect("read");
        let last = data.len() - 1;
        data[last] ^= 1;
        fs::write(&path, &data).expect("write");
        assert!(cache.get("http://x/a").is_none());
        // Over budget: old entries go.
        for i in 0..20 {
            cache
                .put(&format!("http://x/{i}"), &[0; 1000])
                .expect("put");
        }
        let total: u64 = entries(&dir).expect("entries").iter().map(|e| e.1).sum();
        assert!(total <= 10_000, "{total}");
        assert!(cache.get("http://x/19").is_some());
        let _ = fs::remove_dir_all(&dir);
    }
}
