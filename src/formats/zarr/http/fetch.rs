//! Single HTTP requests for [`super::HttpStore`]: building the
//! ureq agent, sending one GET or HEAD, and judging the answer (done, retry,
//! or fail for good). Retrying and caching live in the store.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, PoisonError};

use bytes::Bytes;
use ureq::http::HeaderMap;
use ureq::Agent;

use super::cache::Span;
use super::HttpConfig;

/// The outcome of one try.
pub(crate) enum Attempt<T> {
    Done(T),
    /// Worth trying again (5xx, 429, network trouble, short body).
    Retry(String),
    /// Trying again would give the same answer.
    Fatal(String),
}

fn fatal<T>(msg: impl Into<String>) -> Attempt<T> {
    Attempt::Fatal(msg.into())
}

/// A successful GET.
pub(crate) struct Got {
    /// The requested span.
    pub(crate) part: Bytes,
    /// The whole object, when the server ignored the `Range` header and sent
    /// it all: worth caching, later ranges can be cut from it.
    pub(crate) whole: Option<Bytes>,
}

/// A counting semaphore; `std` has none and this is all that is needed.
pub(crate) struct Semaphore {
    max: usize,
    used: Mutex<usize>,
    freed: Condvar,
}

/// One slot of a [`Semaphore`], given back on drop.
pub(crate) struct Permit<'a>(&'a Semaphore);

impl Semaphore {
    pub(crate) fn new(max: usize) -> Self {
        Self {
            max: max.max(1),
            used: Mutex::new(0),
            freed: Condvar::new(),
        }
    }

    pub(crate) fn acquire(&self) -> Permit<'_> {
        let mut used = self.used.lock().unwrap_or_else(PoisonError::into_inner);
        while *used >= self.max {
            used = self
                .freed
                .wait(used)
                .unwrap_or_else(PoisonError::into_inner);
        }
        *used += 1;
        Permit(self)
    }

    pub(crate) fn in_use(&self) -> usize {
        *self.used.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

impl Drop for Permit<'_> {
    fn drop(&mut self) {
        *self.0.used.lock().unwrap_or_else(PoisonError::into_inner) -= 1;
        self.0.freed.notify_one();
    }
}

/// The rustls provider on ring.
///
/// rustls deprecated ring's provider because it lacks post-quantum key
/// exchange, but the alternative, aws-lc, needs cmake to build, which
/// volscope's build machines do not have. Classical key exchange is fine for
/// downloading public image data.
#[allow(deprecated)]
fn ring_provider() -> Arc<rustls::crypto::CryptoProvider> {
    Arc::new(rustls::crypto::ring::default_provider())
}

/// The agent: statuses are judged here rather than turned into errors by
/// ureq, and redirects are capped so that a loop ends in an error.
pub(crate) fn build_agent(config: &HttpConfig) -> Agent {
    let tls = ureq::tls::TlsConfig::builder()
        .provider(ureq::tls::TlsProvider::Rustls)
        .unversioned_rustls_crypto_provider(ring_provider())
        .build();
    Agent::config_builder()
        .http_status_as_error(false)
        .timeout_connect(Some(config.connect_timeout))
        .timeout_global(Some(config.request_timeout))
        .max_redirects(config.max_redirects)
        .max_redirects_will_error(true)
        .max_idle_connections_per_host(config.max_in_flight.max(1))
        .tls_config(tls)
        .build()
        .into()
}

/// One GET of `span` of `url`. Body bytes received are added to `fetched`,
/// also for answers that are then rejected.
pub(crate) fn get_once(
    agent: &Agent,
    config: &HttpConfig,
    url: &str,
    span: Span,
    fetched: &AtomicU64,
) -> Attempt<Option<Got>> {
    let mut request = agent.get(url);
    if let Some(range) = span.header() {
        request = request.header("Range", range);
    }
    let mut response = match request.call() {
        Ok(response) => response,
        Err(e) => return classify(config, e, "request failed"),
    };
    let status = response.status().as_u16();
    match status {
        200 | 206 => {}
        404 => return Attempt::Done(None),
        416 => {
            let size = content_range(response.headers()).and_then(|r| r.2);
            let size = size.map_or_else(|| "unknown".into(), |n| n.to_string());
            return fatal(format!(
                "status 416: range not satisfiable (object size {size})"
            ));
        }
        429 | 500..=599 => return Attempt::Retry(format!("status {status}")),
        _ => return fatal(format!("status {status}")),
    }
    let declared = header_u64(response.headers(), "content-length");
    let max = config.max_object_bytes;
    if let Some(n) = declared.filter(|n| *n > max) {
        return fatal(format!("Content-Length {n} exceeds the {max}-byte limit"));
    }
    let body = match response.body_mut().with_config().limit(max).read_to_vec() {
        Ok(body) => body,
        Err(e) => {
            let length = declared.map_or_else(String::new, |n| format!(" of {n} bytes"));
            return classify(
                config,
                e,
                &format!("short body{length} or dropped connection"),
            );
        }
    };
    fetched.fetch_add(body.len() as u64, Ordering::Relaxed);
    if let Some(n) = declared.filter(|n| *n != body.len() as u64) {
        let got = body.len();
        return Attempt::Retry(format!("short body: {got} of {n} bytes (Content-Length)"));
    }
    let body = Bytes::from(body);
    if status == 200 {
        let Some(part) = span.slice(&body) else {
            return fatal(format!("range outside the {}-byte object", body.len()));
        };
        let whole = (span != Span::Whole).then_some(body);
        return Attempt::Done(Some(Got { part, whole }));
    }
    check_partial(span, content_range(response.headers()), body)
}

/// One HEAD of `url`: the object size, or `None` if it is missing.
pub(crate) fn head_once(agent: &Agent, config: &HttpConfig, url: &str) -> Attempt<Option<u64>> {
    let response = match agent.head(url).call() {
        Ok(response) => response,
        Err(e) => return classify(config, e, "request failed"),
    };
    match response.status().as_u16() {
        200..=299 => match header_u64(response.headers(), "content-length") {
            Some(n) => Attempt::Done(Some(n)),
            None => fatal("no valid Content-Length in the HEAD response"),
        },
        404 => Attempt::Done(None),
        s @ (429 | 500..=599) => Attempt::Retry(format!("status {s}")),
        s => fatal(format!("status {s}")),
    }
}

/// Maps a ureq error to retry or fail; `context` says what was going on.
fn classify<T>(config: &HttpConfig, error: ureq::Error, context: &str) -> Attempt<T> {
    use ureq::Error as E;
    match error {
        E::Timeout(_) | E::Io(_) | E::ConnectionFailed | E::BodyStalled | E::Protocol(_) => {
            Attempt::Retry(format!("{context}: {error}"))
        }
        E::TooManyRedirects => fatal(format!(
            "too many redirects (more than {}; a redirect loop?)",
            config.max_redirects
        )),
        E::BodyExceedsLimit(n) => fatal(format!("body exceeds the {n}-byte limit")),
        other => fatal(format!("{context}: {other}")),
    }
}

/// Checks that a 206 answer holds exactly the requested bytes. A mismatch
/// is not retried: the server would send the same again.
fn check_partial(
    span: Span,
    range: Option<(u64, u64, Option<u64>)>,
    body: Bytes,
) -> Attempt<Option<Got>> {
    let got = body.len() as u64;
    let (want_start, want_len) = match span {
        Span::Range { start, len } => (Some(start), Some(len)),
        Span::From(start) => (
            Some(start),
            range.and_then(|r| r.2).map(|t| t.saturating_sub(start)),
        ),
        Span::Suffix(n) => (None, Some(n)),
        Span::Whole | Span::Empty => (None, None),
    };
    if let (Some(want), Some((start, _, _))) =
        (want_start, range.filter(|r| Some(r.0) != want_start))
    {
        return fatal(format!(
            "wrong range: asked from byte {want}, got from {start}"
        ));
    }
    if let Some(want) = want_len.filter(|w| *w != got) {
        return fatal(format!("wrong length: asked for {want} bytes, got {got}"));
    }
    Attempt::Done(Some(Got {
        part: body,
        whole: None,
    }))
}

fn header_u64(headers: &HeaderMap, name: &str) -> Option<u64> {
    headers.get(name)?.to_str().ok()?.trim().parse().ok()
}

/// Parses `Content-Range: bytes a-b/total` (or `bytes */total`) into
/// (a, b, total), with `total` `None` when given as `*`.
fn content_range(headers: &HeaderMap) -> Option<(u64, u64, Option<u64>)> {
    let value = headers.get("content-range")?.to_str().ok()?;
    let (range, total) = value.trim().strip_prefix("bytes ")?.split_once('/')?;
    let total = total.parse().ok();
    match range.split_once('-') {
        Some((a, b)) => Some((a.parse().ok()?, b.parse().ok()?, total)),
        None => Some((0, 0, total)),
    }
}
