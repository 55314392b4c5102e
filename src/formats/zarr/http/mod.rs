//! A read-only zarrs store over HTTP(S), built on `ureq` with rustls and ring.
//!
//! Why not `zarrs_http`: it depends on reqwest, whose default TLS pulls in
//! OpenSSL, and volscope must build on a fresh Debian machine without OpenSSL
//! headers or cmake. ureq's own `rustls` feature pulls aws-lc (cmake), so ureq
//! is used with `rustls-no-provider` and ring is installed as the provider
//! here. It also lacks what a viewer needs over a slow network: retries,
//! caching, bounded concurrency and errors that name the URL.
//!
//! Behaviour:
//! * 404 reads as a missing key (`Ok(None)`): zarr reads a missing chunk as
//!   the fill value. Every other non-2xx status is an error (403 included:
//!   treating it as missing would hide a permissions problem as empty data).
//! * 5xx, 429, connection errors, timeouts and short bodies are retried with
//!   exponential backoff; the final error names the request and the try count.
//! * Range reads send one single-range request per range (object stores
//!   rarely support multi-range responses), in parallel; a 200 with the whole
//!   object is accepted and sliced.
//! * At most [`HttpConfig::max_in_flight`] requests run at once over all
//!   threads: zarrs calls the store from many rayon threads at once, and
//!   servers throttle clients that open too many connections.
//! * Results are cached in memory and optionally on disk (see
//!   [`cache`]).

mod cache;
mod fetch;
#[cfg(test)]
mod tests;

use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};
use std::time::Duration;

use bytes::Bytes;
use ureq::Agent;
use url::Url;
use zarrs::storage::byte_range::ByteRangeIterator;
use zarrs::storage::{
    MaybeBytes, MaybeBytesIterator, ReadableStorageTraits, StorageError, StoreKey,
};

use cache::{Cached, DiskCache, MemoryCache, Span};
use fetch::{build_agent, get_once, head_once, Attempt, Got, Semaphore};

/// Tuning knobs of an [`HttpStore`].
#[derive(Clone, Debug)]
pub struct HttpConfig {
    /// Retries after the first try for retryable failures.
    pub max_retries: u32,
    /// Delay before the first retry; doubled for each further retry.
    pub retry_base_delay: Duration,
    /// Requests in flight at once, over all threads.
    pub max_in_flight: usize,
    /// Time allowed to establish a connection.
    pub connect_timeout: Duration,
    /// Time allowed for one whole request, body included.
    pub request_timeout: Duration,
    /// Redirects followed before giving up (which also ends redirect loops).
    pub max_redirects: u32,
    /// Budget of the in-memory cache in bytes; 0 disables it.
    pub memory_cache_bytes: u64,
    /// Largest response body accepted; larger ones are refused before being
    /// read, so a wrong URL cannot exhaust memory.
    pub max_object_bytes: u64,
}

impl Default for HttpConfig {
    fn default() -> Self {
        Self {
            max_retries: 3,
            retry_base_delay: Duration::from_millis(100),
            max_in_flight: 8,
            connect_timeout: Duration::from_secs(10),
            request_timeout: Duration::from_secs(60),
            max_redirects: 5,
            memory_cache_bytes: 256 << 20,
            max_object_bytes: 1 << 30,
        }
    }
}

/// Errors creating an [`HttpStore`].
#[derive(Debug, thiserror::Error)]
pub enum HttpError {
    /// The base URL does not parse.
    #[error("invalid URL {url:?}: {source}")]
    InvalidUrl {
        /// The URL as given.
        url: String,
        /// Why it does not parse.
        source: url::ParseError,
    },
    /// Only `http` and `https` are supported.
    #[error("unsupported URL scheme {0:?} (only http and https are supported)")]
    UnsupportedScheme(String),
    /// The disk cache directory cannot be created or read.
    #[error("cannot use disk cache directory {dir}: {source}")]
    DiskCache {
        /// The directory.
        dir: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

/// A snapshot of an [`HttpStore`]'s counters, e.g. for a status bar.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HttpStats {
    /// HTTP requests sent, retries and HEADs included.
    pub requests: u64,
    /// Response body bytes received from the network.
    pub bytes_fetched: u64,
    /// Reads answered by the memory cache.
    pub memory_hits: u64,
    /// Reads answered by the disk cache.
    pub disk_hits: u64,
    /// Retries after a failed try.
    pub retries: u64,
    /// Reads that failed and returned an error to zarrs.
    pub errors: u64,
    /// Requests running right now.
    pub in_flight: u64,
}

#[derive(Default)]
struct Counters {
    requests: AtomicU64,
    bytes_fetched: AtomicU64,
    memory_hits: AtomicU64,
    disk_hits: AtomicU64,
    retries: AtomicU64,
    errors: AtomicU64,
}

fn bump(counter: &AtomicU64, n: u64) {
    counter.fetch_add(n, Ordering::Relaxed);
}

/// A read-only zarrs store reading `base_url/<key>` over HTTP(S).
///
/// Use it as `Arc<HttpStore>`: `zarrs::array::Array::open` and
/// `zarrs::group::Group::open` only need [`ReadableStorageTraits`]. It does
/// not implement listing, which HTTP cannot do; OME-Zarr metadata names the
/// arrays, so a viewer does not need it.
pub struct HttpStore {
    base: Url,
    agent: Agent,
    config: HttpConfig,
    permits: Semaphore,
    memory: MemoryCache,
    disk: Option<DiskCache>,
    counters: Counters,
}

impl std::fmt::Debug for HttpStore {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HttpStore")
            .field("base", &self.base.as_str())
            .field("stats", &self.stats())
            .finish_non_exhaustive()
    }
}

impl HttpStore {
    /// A store at `base_url` with default settings.
    ///
    /// # Errors
    /// Returns [`HttpError`] if the URL is invalid or not http/https.
    pub fn new(base_url: &str) -> Result<Self, HttpError> {
        Self::with_config(base_url, HttpConfig::default())
    }

    /// A store at `base_url` with the given settings.
    ///
    /// # Errors
    /// Returns [`HttpError`] if the URL is invalid or not http/https.
    pub fn with_config(base_url: &str, config: HttpConfig) -> Result<Self, HttpError> {
        let base = Url::parse(base_url).map_err(|source| HttpError::InvalidUrl {
            url: base_url.to_owned(),
            source,
        })?;
        if !matches!(base.scheme(), "http" | "https") {
            return Err(HttpError::UnsupportedScheme(base.scheme().to_owned()));
        }
        Ok(Self {
            base,
            agent: build_agent(&config),
            permits: Semaphore::new(config.max_in_flight),
            memory: MemoryCache::new(config.memory_cache_bytes),
            disk: None,
            counters: Counters::default(),
            config,
        })
    }

    /// Adds a persistent cache under `dir` holding at most `max_bytes`, so a
    /// dataset viewed once opens again without downloading it again.
    ///
    /// Entries are never revalidated: remote datasets are treated as
    /// immutable, as published OME-Zarr datasets are. Delete the directory
    /// to drop stale data.
    ///
    /// # Errors
    /// Returns [`HttpError::DiskCache`] if `dir` cannot be created or read.
    pub fn with_disk_cache(
        mut self,
        dir: impl Into<PathBuf>,
        max_bytes: u64,
    ) -> Result<Self, HttpError> {
        let dir = dir.into();
        let cache = DiskCache::open(&dir, max_bytes)
            .map_err(|source| HttpError::DiskCache { dir, source })?;
        self.disk = Some(cache);
        Ok(self)
    }

    /// The counters so far.
    #[must_use]
    pub fn stats(&self) -> HttpStats {
        let c = &self.counters;
        let get = |a: &AtomicU64| a.load(Ordering::Relaxed);
        HttpStats {
            requests: get(&c.requests),
            bytes_fetched: get(&c.bytes_fetched),
            memory_hits: get(&c.memory_hits),
            disk_hits: get(&c.disk_hits),
            retries: get(&c.retries),
            errors: get(&c.errors),
            in_flight: self.permits.in_use() as u64,
        }
    }

    /// The URL of `key`: the key is appended to the base path; a query
    /// string of the base URL (e.g. a signed URL) is kept.
    #[must_use]
    pub fn url_for(&self, key: &StoreKey) -> String {
        let mut url = self.base.clone();
        let path = format!(
            "{}/{}",
            self.base.path().trim_end_matches('/'),
            key.as_str()
        );
        url.set_path(&path);
        url.into()
    }

    /// The memory cache's answer for `span` of `key`, if it has one; a
    /// range of a cached whole object is cut from it.
    fn memory_answer(&self, key: &str, span: Span) -> Option<MaybeBytes> {
        if span == Span::Empty {
            return Some(Some(Bytes::new()));
        }
        let cached =
            self.memory
                .get(key, span)
                .or_else(|| match self.memory.get(key, Span::Whole)? {
                    Cached::Data(whole) => span.slice(&whole).map(Cached::Data),
                    other => Some(other),
                });
        let answer = match cached? {
            Cached::Data(bytes) => Some(bytes),
            Cached::Missing => None,
            Cached::Size(_) => return None,
        };
        bump(&self.counters.memory_hits, 1);
        Some(answer)
    }

    /// Reads `span` of `key` through the caches.
    fn fetch(&self, key: &StoreKey, span: Span) -> Result<MaybeBytes, StorageError> {
        if let Some(answer) = self.memory_answer(key.as_str(), span) {
            return Ok(answer);
        }
        let k = key.as_str();
        let url = self.url_for(key);
        let identity = format!("{url} {}", span.header().unwrap_or_default());
        if let Some(bytes) = self.disk.as_ref().and_then(|d| d.get(&identity)) {
            bump(&self.counters.disk_hits, 1);
            self.memory.insert(k, span, Cached::Data(bytes.clone()));
            return Ok(Some(bytes));
        }
        let what = match span.header() {
            Some(range) => format!("GET {url} ({range})"),
            None => format!("GET {url}"),
        };
        let fetched = &self.counters.bytes_fetched;
        let got = self.with_retries(&what, || {
            get_once(&self.agent, &self.config, &url, span, fetched)
        })?;
        let Some(Got { part, whole }) = got else {
            self.memory.insert(k, Span::Whole, Cached::Missing);
            return Ok(None);
        };
        if let Some(whole) = whole {
            self.memory.insert(k, Span::Whole, Cached::Data(whole));
        }
        self.memory.insert(k, span, Cached::Data(part.clone()));
        if let Some(disk) = &self.disk {
            // Best effort: a full disk must not fail a read that worked.
            let _ = disk.put(&identity, &part);
        }
        Ok(Some(part))
    }

    /// Runs `try_once` under a permit until it succeeds, fails for good or
    /// the retries are used up. The permit is released while backing off.
    fn with_retries<T>(
        &self,
        what: &str,
        try_once: impl Fn() -> Attempt<T>,
    ) -> Result<T, StorageError> {
        let mut tries = 0u32;
        let error = loop {
            tries += 1;
            let attempt = {
                let _permit = self.permits.acquire();
                bump(&self.counters.requests, 1);
                try_once()
            };
            match attempt {
                Attempt::Done(value) => return Ok(value),
                Attempt::Fatal(msg) => break StorageError::Other(format!("{what}: {msg}")),
                Attempt::Retry(msg) if tries > self.config.max_retries => {
                    let s = if tries == 1 { "try" } else { "tries" };
                    break StorageError::Other(format!("{what}: {msg} after {tries} {s}"));
                }
                Attempt::Retry(_) => {
                    bump(&self.counters.retries, 1);
                    let factor = 1u32 << (tries - 1).min(16);
                    std::thread::sleep(self.config.retry_base_delay.saturating_mul(factor));
                }
            }
        };
        bump(&self.counters.errors, 1);
        Err(error)
    }
}

impl ReadableStorageTraits for HttpStore {
    fn get(&self, key: &StoreKey) -> Result<MaybeBytes, StorageError> {
        self.fetch(key, Span::Whole)
    }

    fn get_partial_many<'a>(
        &'a self,
        key: &StoreKey,
        byte_ranges: ByteRangeIterator<'a>,
    ) -> Result<MaybeBytesIterator<'a>, StorageError> {
        let spans: Vec<Span> = byte_ranges.map(Span::from).collect();
        if !spans.is_empty() && spans.iter().all(|s| *s == Span::Empty) {
            // Nothing to read, but a missing key must still read as missing.
            if self.size_key(key)?.is_none() {
                return Ok(None);
            }
        }
        let results = self.fetch_many(key, &spans)?;
        if results.iter().any(Option::is_none) {
            return Ok(None);
        }
        Ok(Some(Box::new(results.into_iter().flatten().map(Ok))))
    }

    fn size_key(&self, key: &StoreKey) -> Result<Option<u64>, StorageError> {
        let k = key.as_str();
        match self.memory.get(k, Span::Whole) {
            Some(Cached::Data(b)) => return Ok(Some(b.len() as u64)),
            Some(Cached::Missing) => return Ok(None),
            _ => {}
        }
        if let Some(Cached::Size(n)) = self.memory.get(k, Span::Empty) {
            return Ok(Some(n));
        }
        let url = self.url_for(key);
        let size = self.with_retries(&format!("HEAD {url}"), || {
            head_once(&self.agent, &self.config, &url)
        })?;
        match size {
            Some(n) => self.memory.insert(k, Span::Empty, Cached::Size(n)),
            None => self.memory.insert(k, Span::Whole, Cached::Missing),
        }
        Ok(size)
    }

    fn supports_get_partial(&self) -> bool {
        // Servers without range support answer 200 with the whole object,
        // which is sliced (and cached whole), so claiming support is safe.
        true
    }
}

impl HttpStore {
    /// Fetches several spans of one key, in parallel when there are several:
    /// a sharded array asks for many inner chunks of one shard at once, and
    /// one round trip after another would add up to seconds.
    fn fetch_many(&self, key: &StoreKey, spans: &[Span]) -> Result<Vec<MaybeBytes>, StorageError> {
        // Spawn threads only for what the memory cache cannot answer.
        let hits: Vec<Option<MaybeBytes>> = spans
            .iter()
            .map(|s| self.memory_answer(key.as_str(), *s))
            .collect();
        let misses = hits.iter().filter(|h| h.is_none()).count();
        let workers = misses.min(self.config.max_in_flight.max(1));
        if workers <= 1 {
            return hits
                .into_iter()
                .zip(spans)
                .map(|(hit, span)| hit.map_or_else(|| self.fetch(key, *span), Ok))
                .collect();
        }
        let next = AtomicUsize::new(0);
        let slots: Vec<Mutex<Option<Result<MaybeBytes, StorageError>>>> = hits
            .into_iter()
            .map(|hit| Mutex::new(hit.map(Ok)))
            .collect();
        std::thread::scope(|scope| {
            for _ in 0..workers {
                scope.spawn(|| {
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(span) = spans.get(i) else { break };
                        let mut slot = slots[i].lock().unwrap_or_else(PoisonError::into_inner);
                        if slot.is_some() {
                            continue; // answered from memory
                        }
                        let result = self.fetch(key, *span);
                        let failed = result.is_err();
                        *slot = Some(result);
                        if failed {
                            // Stop the other workers early: one error fails the read.
                            next.store(spans.len(), Ordering::Relaxed);
                        }
                    }
                });
            }
        });
        // A slot is empty only if it was skipped after another range failed,
        // so the first error in order is returned before an empty slot matters.
        let results: Vec<_> = slots
            .into_iter()
            .filter_map(|slot| slot.into_inner().unwrap_or_else(PoisonError::into_inner))
            .collect::<Result<_, _>>()?;
        if results.len() < spans.len() {
            return Err(StorageError::Other("range read aborted".into()));
        }
        Ok(results)
    }
}
