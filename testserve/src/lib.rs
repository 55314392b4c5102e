//! A small HTTP/1.1 file server for tests, with fault injection.
//!
//! It serves a directory on 127.0.0.1 (port chosen by the OS) and can be
//! told to misbehave the ways real servers and networks do: slow answers,
//! error statuses, bodies cut short, lying `Content-Length`s, redirect loops
//! and dying mid-stream.
//!
//! It is written on `std::net` rather than on `tiny_http`: a cut-short body
//! is only seen by the client when the server closes the connection, and
//! `tiny_http` keeps keep-alive connections open with no way to close one from
//! the handler, so those faults would show up as client timeouts instead.
//! Owning the socket also lets `kill()` reset every open connection.
//!
//! Each connection gets its own thread, so added latency never serialises
//! requests and the client's own concurrency limit is what the in-flight
//! counter measures.

use std::collections::HashMap;
use std::io::{self, BufRead, BufReader, Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream};
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::Duration;

/// What a [`Rule`] makes the server do instead of answering normally.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Action {
    /// Answer with this status and an empty body.
    Status(u16),
    /// Declare the full `Content-Length`, send half the body, close.
    ShortBody,
    /// Declare a `Content-Length` larger than the body, send the body, close.
    WrongLength,
    /// Answer a range request with a consistent 206 one byte shorter than asked.
    TruncatedRange,
    /// Answer `302 Found` pointing at this path (the request's own path makes a loop).
    RedirectTo(String),
    /// Ignore any `Range` header and send the whole file with 200, as servers
    /// without range support do.
    IgnoreRange,
}

/// A fault for requests whose path contains `path_contains`.
#[derive(Clone, Debug)]
pub struct Rule {
    /// Substring of the request path that selects the rule.
    pub path_contains: String,
    /// What to do.
    pub action: Action,
    /// Apply to the first K matching requests only (`None`: always), so
    /// "500 twice, then OK" can be set up.
    pub times: Option<u64>,
}

impl Rule {
    /// A rule that always applies.
    pub fn new(path_contains: &str, action: Action) -> Self {
        Self {
            path_contains: path_contains.to_owned(),
            action,
            times: None,
        }
    }

    /// Limits the rule to the first `k` matching requests.
    pub fn times(mut self, k: u64) -> Self {
        self.times = Some(k);
        self
    }
}

/// The faults in force; changeable while the server runs.
#[derive(Clone, Debug, Default)]
pub struct Faults {
    /// Delay added before answering each request.
    pub latency_ms: u64,
    /// Rules, first match wins.
    pub rules: Vec<Rule>,
    /// Stop answering (close the listener and all connections) once this
    /// many requests have been served.
    pub die_after: Option<u64>,
}

/// One request as the server saw it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Logged {
    /// `GET`, `HEAD`, ...
    pub method: String,
    /// Decoded path without query string.
    pub path: String,
    /// The `Range` header, if any.
    pub range: Option<String>,
}

struct Shared {
    root: PathBuf,
    addr: SocketAddr,
    faults: Mutex<Faults>,
    killed: AtomicBool,
    served: AtomicU64,
    bytes_sent: AtomicU64,
    in_flight: AtomicU64,
    max_in_flight: AtomicU64,
    log: Mutex<Vec<Logged>>,
    conns: Mutex<HashMap<u64, TcpStream>>,
    threads: Mutex<Vec<JoinHandle<()>>>,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A running test server; stops and joins its threads on drop.
pub struct TestServer {
    shared: Arc<Shared>,
    acceptor: Option<JoinHandle<()>>,
}

impl TestServer {
    /// Serves `root` on 127.0.0.1 with an OS-chosen port.
    ///
    /// # Panics
    /// Panics if no port can be bound (this is a test helper).
    pub fn start(root: &Path, faults: Faults) -> Self {
        Self::start_on(root, faults, 0)
    }

    /// [`TestServer::start`] on a given port (0: the OS picks), so that
    /// URLs, and the caches keyed by them, stay the same between runs.
    pub fn start_on(root: &Path, faults: Faults, port: u16) -> Self {
        let listener = TcpListener::bind(("127.0.0.1", port)).expect("bind a port on 127.0.0.1");
        let shared = Arc::new(Shared {
            root: root.canonicalize().unwrap_or_else(|_| root.to_owned()),
            addr: listener.local_addr().expect("local address"),
            faults: Mutex::new(faults),
            killed: AtomicBool::new(false),
            served: AtomicU64::new(0),
            bytes_sent: AtomicU64::new(0),
            in_flight: AtomicU64::new(0),
            max_in_flight: AtomicU64::new(0),
            log: Mutex::new(Vec::new()),
            conns: Mutex::new(HashMap::new()),
            threads: Mutex::new(Vec::new()),
        });
        let s = shared.clone();
        let acceptor = std::thread::spawn(move || accept_loop(&s, listener));
        Self {
            shared,
            acceptor: Some(acceptor),
        }
    }

    /// `http://127.0.0.1:PORT`.
    pub fn url(&self) -> String {
        format!("http://{}", self.shared.addr)
    }

    /// Replaces the faults.
    pub fn set_faults(&self, faults: Faults) {
        *lock(&self.shared.faults) = faults;
    }

    /// Changes the faults in place.
    pub fn update_faults(&self, f: impl FnOnce(&mut Faults)) {
        f(&mut lock(&self.shared.faults));
    }

    /// Closes the listener and resets every open connection: later
    /// connections are refused, requests in progress are cut off.
    pub fn kill(&self) {
        self.shared.kill();
    }

    /// Requests served (the ones that got past a kill).
    pub fn requests(&self) -> u64 {
        self.shared.served.load(Ordering::SeqCst)
    }

    /// Body bytes written.
    pub fn bytes_sent(&self) -> u64 {
        self.shared.bytes_sent.load(Ordering::SeqCst)
    }

    /// The most requests that were being answered at the same moment.
    pub fn max_in_flight(&self) -> u64 {
        self.shared.max_in_flight.load(Ordering::SeqCst)
    }

    /// Every request served so far, in order of arrival.
    pub fn log(&self) -> Vec<Logged> {
        lock(&self.shared.log).clone()
    }
}

impl Drop for TestServer {
    fn drop(&mut self) {
        self.shared.kill();
        if let Some(acceptor) = self.acceptor.take() {
            let _ = acceptor.join();
        }
        let threads = std::mem::take(&mut *lock(&self.shared.threads));
        for thread in threads {
            let _ = thread.join();
        }
    }
}

impl Shared {
    fn kill(&self) {
        if self.killed.swap(true, Ordering::SeqCst) {
            return;
        }
        // Wake the acceptor blocked in accept(); it sees `killed` and exits,
        // dropping (closing) the listener.
        let _ = TcpStream::connect(self.addr);
        for conn in lock(&self.conns).values() {
            let _ = conn.shutdown(Shutdown::Both);
        }
    }
}

fn accept_loop(shared: &Arc<Shared>, listener: TcpListener) {
    let mut next_id = 0u64;
    for stream in listener.incoming() {
        if shared.killed.load(Ordering::SeqCst) {
            break;
        }
        let Ok(stream) = stream else { continue };
        let Ok(registered) = stream.try_clone() else {
            continue;
        };
        next_id += 1;
        let id = next_id;
        lock(&shared.conns).insert(id, registered);
        if shared.killed.load(Ordering::SeqCst) {
            // kill() ran before this connection was registered.
            let _ = stream.shutdown(Shutdown::Both);
        }
        // The head and the body are two writes: without TCP_NODELAY the
        // body waits for the client's delayed ACK of the head (40 ms on
        // Linux) on every keep-alive request, as real servers avoid.
        let _ = stream.set_nodelay(true);
        let s = shared.clone();
        let handle = std::thread::spawn(move || {
            let _ = serve_connection(&s, &stream);
            let _ = stream.shutdown(Shutdown::Both);
            lock(&s.conns).remove(&id);
        });
        lock(&shared.threads).push(handle);
    }
}

struct Request {
    method: String,
    path: String,
    range: Option<String>,
    keep_alive: bool,
}

fn serve_connection(shared: &Shared, stream: &TcpStream) -> io::Result<()> {
    stream.set_read_timeout(Some(Duration::from_secs(10)))?;
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut writer = stream.try_clone()?;
    while let Some(request) = read_request(&mut reader)? {
        if shared.killed.load(Ordering::SeqCst) {
            return Ok(());
        }
        let (latency, die_after) = {
            let faults = lock(&shared.faults);
            (faults.latency_ms, faults.die_after)
        };
        if die_after.is_some_and(|m| shared.served.load(Ordering::SeqCst) >= m) {
            shared.kill();
            return Ok(());
        }
        shared.served.fetch_add(1, Ordering::SeqCst);
        lock(&shared.log).push(Logged {
            method: request.method.clone(),
            path: request.path.clone(),
            range: request.range.clone(),
        });
        let now = shared.in_flight.fetch_add(1, Ordering::SeqCst) + 1;
        shared.max_in_flight.fetch_max(now, Ordering::SeqCst);
        std::thread::sleep(Duration::from_millis(latency));
        let keep = respond(shared, &mut writer, &request);
        shared.in_flight.fetch_sub(1, Ordering::SeqCst);
        if !keep? || !request.keep_alive {
            return Ok(());
        }
    }
    Ok(())
}

/// Reads one request head; `None` when the client closed the connection.
fn read_request(reader: &mut impl BufRead) -> io::Result<Option<Request>> {
    let mut line = String::new();
    if reader.read_line(&mut line)? == 0 {
        return Ok(None);
    }
    let mut parts = line.split_whitespace();
    let (Some(method), Some(target), Some(version)) = (parts.next(), parts.next(), parts.next())
    else {
        return Ok(None);
    };
    let (method, target, version) = (method.to_owned(), target.to_owned(), version.to_owned());
    let mut range = None;
    let mut close = version == "HTTP/1.0";
    let mut body_len = 0u64;
    loop {
        line.clear();
        if reader.read_line(&mut line)? == 0 {
            return Ok(None);
        }
        let header = line.trim_end();
        if header.is_empty() {
            break;
        }
        if let Some((name, value)) = header.split_once(':') {
            let value = value.trim();
            match name.trim().to_ascii_lowercase().as_str() {
                "range" => range = Some(value.to_owned()),
                "connection" => close = value.eq_ignore_ascii_case("close"),
                "content-length" => body_len = value.parse().unwrap_or(0),
                _ => {}
            }
        }
    }
    io::copy(&mut reader.take(body_len), &mut io::sink())?;
    let path = target.split('?').next().unwrap_or_default();
    Ok(Some(Request {
        method,
        path: percent_decode(path),
        range,
        keep_alive: !close,
    }))
}

fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = bytes
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok());
        match (bytes[i], hex.and_then(|h| u8::from_str_radix(h, 16).ok())) {
            (b'%', Some(b)) => {
                out.push(b);
                i += 3;
            }
            (b, _) => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// A response before faults and writing.
struct Reply {
    status: u16,
    headers: Vec<(&'static str, String)>,
    body: Vec<u8>,
    /// The `Content-Length` to declare (normally `body.len()`).
    declared: u64,
    /// Close the connection after writing.
    close: bool,
}

impl Reply {
    fn empty(status: u16) -> Self {
        Self {
            status,
            headers: Vec::new(),
            body: Vec::new(),
            declared: 0,
            close: false,
        }
    }

    fn with_body(status: u16, body: Vec<u8>) -> Self {
        Self {
            declared: body.len() as u64,
            body,
            ..Self::empty(status)
        }
    }
}

/// The matching rule's action, counting down its `times`.
fn take_action(shared: &Shared, path: &str) -> Option<Action> {
    let mut faults = lock(&shared.faults);
    let rule = faults
        .rules
        .iter_mut()
        .find(|r| path.contains(&r.path_contains) && r.times != Some(0))?;
    if let Some(t) = &mut rule.times {
        *t -= 1;
    }
    Some(rule.action.clone())
}

/// Writes the answer to `request`; returns whether the connection stays open.
fn respond(shared: &Shared, out: &mut TcpStream, request: &Request) -> io::Result<bool> {
    let is_head = request.method == "HEAD";
    let mut reply = match take_action(shared, &request.path) {
        Some(Action::Status(code)) => Reply::empty(code),
        Some(Action::RedirectTo(target)) => {
            let mut r = Reply::empty(302);
            r.headers.push(("Location", target));
            r
        }
        Some(Action::IgnoreRange) => file_reply(
            shared,
            &Request {
                method: request.method.clone(),
                path: request.path.clone(),
                range: None,
                keep_alive: request.keep_alive,
            },
        ),
        action => {
            let mut r = file_reply(shared, request);
            match action {
                Some(Action::ShortBody) if !r.body.is_empty() => {
                    r.body.truncate(r.body.len() / 2);
                    r.close = true;
                }
                Some(Action::WrongLength) => {
                    r.declared = r.body.len() as u64 + 16;
                    r.close = true;
                }
                Some(Action::TruncatedRange) if r.status == 206 && !r.body.is_empty() => {
                    r.body.pop();
                    r.declared = r.body.len() as u64;
                    if let Some(h) = r.headers.iter_mut().find(|h| h.0 == "Content-Range") {
                        h.1 = truncate_content_range(&h.1);
                    }
                }
                _ => {}
            }
            r
        }
    };
    if !request.keep_alive {
        reply.close = true;
    }
    let mut head = format!(
        "HTTP/1.1 {} {}\r\nContent-Length: {}\r\nConnection: {}\r\n",
        reply.status,
        reason(reply.status),
        reply.declared,
        if reply.close { "close" } else { "keep-alive" }
    );
    for (name, value) in &reply.headers {
        head.push_str(&format!("{name}: {value}\r\n"));
    }
    head.push_str("\r\n");
    out.write_all(head.as_bytes())?;
    if !is_head {
        out.write_all(&reply.body)?;
        shared
            .bytes_sent
            .fetch_add(reply.body.len() as u64, Ordering::SeqCst);
    }
    out.flush()?;
    Ok(!reply.close)
}

fn truncate_content_range(value: &str) -> String {
    let parse = || {
        let (range, total) = value.strip_prefix("bytes ")?.split_once('/')?;
        let (a, b) = range.split_once('-')?;
        let b: u64 = b.parse().ok()?;
        Some(format!("bytes {a}-{}/{total}", b.checked_sub(1)?))
    };
    parse().unwrap_or_else(|| value.to_owned())
}

/// Maps a request path to a file under the root; `Err(403)` for escapes.
fn resolve(root: &Path, path: &str) -> Result<PathBuf, u16> {
    let mut file = root.to_owned();
    for component in Path::new(path.trim_start_matches('/')).components() {
        match component {
            Component::Normal(part) => file.push(part),
            Component::CurDir => {}
            _ => return Err(403),
        }
    }
    // A symlink inside the root must not lead outside it either.
    match file.canonicalize() {
        Ok(real) if real.starts_with(root) => Ok(real),
        Ok(_) => Err(403),
        Err(_) => Err(404),
    }
}

fn file_reply(shared: &Shared, request: &Request) -> Reply {
    if request.method != "GET" && request.method != "HEAD" {
        let mut r = Reply::empty(405);
        r.headers.push(("Allow", "GET, HEAD".into()));
        return r;
    }
    let file = match resolve(&shared.root, &request.path) {
        Ok(file) if file.is_file() => file,
        Ok(_) => return Reply::empty(404),
        Err(code) => return Reply::empty(code),
    };
    let Ok(data) = std::fs::read(&file) else {
        return Reply::empty(500);
    };
    let len = data.len() as u64;
    let mut reply = match request.range.as_deref().map(|r| parse_range(r, len)) {
        None | Some(RangeSpec::Ignore) => Reply::with_body(200, data),
        Some(RangeSpec::Unsatisfiable) => {
            let mut r = Reply::empty(416);
            r.headers.push(("Content-Range", format!("bytes */{len}")));
            r
        }
        Some(RangeSpec::Bytes(start, end)) => {
            let body = data[start as usize..=end as usize].to_vec();
            let mut r = Reply::with_body(206, body);
            r.headers
                .push(("Content-Range", format!("bytes {start}-{end}/{len}")));
            r
        }
    };
    reply.headers.push(("Accept-Ranges", "bytes".into()));
    reply
        .headers
        .push(("Content-Type", "application/octet-stream".into()));
    reply
}

enum RangeSpec {
    /// Serve the whole file (no usable single range; RFC 9110 allows this).
    Ignore,
    Unsatisfiable,
    /// Inclusive byte positions.
    Bytes(u64, u64),
}

/// Parses `bytes=a-b`, `bytes=a-` and `bytes=-n`. Multi-range requests are
/// answered with the whole file, as many object stores do.
fn parse_range(header: &str, len: u64) -> RangeSpec {
    let Some(spec) = header.trim().strip_prefix("bytes=") else {
        return RangeSpec::Ignore;
    };
    let Some((a, b)) = spec.trim().split_once('-') else {
        return RangeSpec::Ignore;
    };
    if spec.contains(',') {
        return RangeSpec::Ignore;
    }
    let (a, b) = (a.trim(), b.trim());
    if a.is_empty() {
        return match b.parse::<u64>() {
            Ok(0) => RangeSpec::Unsatisfiable,
            Ok(_) if len == 0 => RangeSpec::Unsatisfiable,
            Ok(n) => RangeSpec::Bytes(len.saturating_sub(n), len - 1),
            Err(_) => RangeSpec::Ignore,
        };
    }
    let Ok(start) = a.parse::<u64>() else {
        return RangeSpec::Ignore;
    };
    let end = if b.is_empty() {
        u64::MAX
    } else {
        match b.parse::<u64>() {
            Ok(end) if end >= start => end,
            _ => return RangeSpec::Ignore,
        }
    };
    if start >= len {
        return RangeSpec::Unsatisfiable;
    }
    RangeSpec::Bytes(start, end.min(len - 1))
}

fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        206 => "Partial Content",
        302 => "Found",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        416 => "Range Not Satisfiable",
        429 => "Too Many Requests",
        500 => "Internal Server Error",
        503 => "Service Unavailable",
        _ => "Status",
    }
}

/// A directory under the system temp dir, removed on drop.
pub struct TempDir(PathBuf);

impl TempDir {
    /// Creates a fresh, empty directory.
    pub fn new(tag: &str) -> Self {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let n = COUNTER.fetch_add(1, Ordering::SeqCst);
        let dir = std::env::temp_dir().join(format!("vs-http-{tag}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("create temp dir");
        Self(dir)
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn agent() -> ureq::Agent {
        ureq::Agent::config_builder()
            .http_status_as_error(false)
            .max_redirects(0)
            .build()
            .into()
    }

    fn get(url: &str, range: Option<&str>) -> (u16, Option<String>, Vec<u8>) {
        let mut request = agent().get(url);
        if let Some(range) = range {
            request = request.header("Range", range);
        }
        let mut response = request.call().expect("request");
        let content_range = response
            .headers()
            .get("content-range")
            .and_then(|v| v.to_str().ok())
            .map(str::to_owned);
        let body = response.body_mut().read_to_vec().expect("body");
        (response.status().as_u16(), content_range, body)
    }

    #[test]
    fn serves_files_ranges_head_and_404() {
        let dir = TempDir::new("serve");
        let data: Vec<u8> = (0..100).collect();
        std::fs::create_dir_all(dir.path().join("a")).expect("mkdir");
        std::fs::write(dir.path().join("a/b.bin"), &data).expect("write");
        let server = TestServer::start(dir.path(), Faults::default());
        let url = format!("{}/a/b.bin", server.url());

        assert_eq!(get(&url, None), (200, None, data.clone()));
        let (status, cr, body) = get(&url, Some("bytes=10-19"));
        assert_eq!((status, cr.as_deref()), (206, Some("bytes 10-19/100")));
        assert_eq!(body, data[10..20]);
        let (status, cr, body) = get(&url, Some("bytes=95-"));
        assert_eq!(
            (status, cr.as_deref(), body),
            (206, Some("bytes 95-99/100"), data[95..].to_vec())
        );
        let (status, cr, body) = get(&url, Some("bytes=-7"));
        assert_eq!(
            (status, cr.as_deref(), body),
            (206, Some("bytes 93-99/100"), data[93..].to_vec())
        );
        let (status, cr, _) = get(&url, Some("bytes=100-"));
        assert_eq!((status, cr.as_deref()), (416, Some("bytes */100")));
        assert_eq!(get(&url, Some("bytes=0-1,5-6")).0, 200);

        let head = agent().head(&url).call().expect("head");
        assert_eq!(head.status().as_u16(), 200);
        let length = head
            .headers()
            .get("content-length")
            .and_then(|v| v.to_str().ok());
        assert_eq!(length, Some("100"));

        assert_eq!(get(&format!("{}/a/missing", server.url()), None).0, 404);
        assert_eq!(get(&format!("{}/a", server.url()), None).0, 404);
        assert_eq!(
            get(&format!("{}/a/%2E%2E/a/b.bin", server.url()), None).0,
            403
        );

        let log = server.log();
        assert_eq!(log[1].range.as_deref(), Some("bytes=10-19"));
        assert_eq!(log[6].method, "HEAD");
        assert!(server.bytes_sent() >= 100 + 10 + 5 + 7 + 100);
    }

    #[test]
    fn rules_count_down_and_kill_refuses_connections() {
        let dir = TempDir::new("serve-rules");
        std::fs::write(dir.path().join("x"), b"hello").expect("write");
        let faults = Faults {
            rules: vec![Rule::new("x", Action::Status(500)).times(2)],
            ..Faults::default()
        };
        let server = TestServer::start(dir.path(), faults);
        let url = format!("{}/x", server.url());
        assert_eq!(get(&url, None).0, 500);
        assert_eq!(get(&url, None).0, 500);
        assert_eq!(get(&url, None), (200, None, b"hello".to_vec()));
        server.update_faults(|f| f.rules.push(Rule::new("/x", Action::Status(404)).times(1)));
        assert_eq!(get(&url, None).0, 404);
        server.set_faults(Faults::default());
        assert_eq!(get(&url, None).0, 200);
        server.kill();
        assert!(agent().get(&url).call().is_err());
    }
}
