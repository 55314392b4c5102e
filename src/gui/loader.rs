//! Background loading: one load at a time on a worker thread, its result
//! sent back over a channel. The UI keeps showing the current volume until
//! a load succeeds; a failure comes back as one line of text.
//!
//! A multiscale Zarr image (a folder or a URL) comes coarse to fine: the
//! coarsest level first, so the first image appears after a few small
//! fetches, then each finer level as it arrives, until full resolution. A
//! new request stops the refinement after the level in flight.

use super::document::Document;
use crate::formats::{LoadOptions, RawLayout};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::Arc;
use std::time::Instant;

/// What to load.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadRequest {
    /// File or folder.
    pub path: PathBuf,
    /// Layout for a headerless raw file.
    pub raw: Option<RawLayout>,
    /// A reload of the file on screen (keeps the view).
    pub reload: bool,
    /// Which component of a file with more than 4 per voxel.
    pub component: usize,
}

/// A finished load.
#[derive(Debug)]
pub struct Loaded {
    /// What was asked.
    pub request: LoadRequest,
    /// The document, or the error in words.
    pub result: Result<Document, String>,
    /// A finer level of the same image follows.
    pub more: bool,
}

/// Runs loads on a worker thread, one at a time; a request made while one
/// runs waits (only the latest waits).
pub struct BackgroundLoader {
    tx: Sender<Loaded>,
    rx: Receiver<Loaded>,
    running: Option<(LoadRequest, Instant, u64)>,
    queued: Option<LoadRequest>,
    repaint: Option<egui::Context>,
    /// Files read and files in all, for loads that report it (DICOM series).
    progress: Arc<[AtomicUsize; 2]>,
    /// Set by a new request: the running refinement stops after its level.
    cancel: Arc<AtomicBool>,
}

impl Default for BackgroundLoader {
    fn default() -> Self {
        let (tx, rx) = channel();
        Self {
            tx,
            rx,
            running: None,
            queued: None,
            repaint: None,
            progress: Arc::new([AtomicUsize::new(0), AtomicUsize::new(0)]),
            cancel: Arc::new(AtomicBool::new(false)),
        }
    }
}

impl BackgroundLoader {
    /// A loader that wakes `ctx` when a load finishes.
    pub fn new(ctx: egui::Context) -> Self {
        Self {
            repaint: Some(ctx),
            ..Self::default()
        }
    }

    /// Start (or queue) a load.
    pub fn request(&mut self, req: LoadRequest) {
        if self.running.is_some() {
            self.cancel.store(true, Ordering::Relaxed);
            self.queued = Some(req);
        } else {
            self.spawn(req);
        }
    }

    fn spawn(&mut self, req: LoadRequest) {
        let bytes = std::fs::metadata(&req.path).map_or(0, |m| m.len());
        self.running = Some((req.clone(), Instant::now(), bytes));
        let tx = self.tx.clone();
        let ctx = self.repaint.clone();
        for p in self.progress.iter() {
            p.store(0, Ordering::Relaxed);
        }
        let progress = Arc::clone(&self.progress);
        self.cancel = Arc::new(AtomicBool::new(false));
        let cancel = Arc::clone(&self.cancel);
        let spawned = std::thread::Builder::new()
            .name("volscope-load".into())
            .spawn(move || {
                let report = |done: usize, total: usize| {
                    progress[0].store(done, Ordering::Relaxed);
                    progress[1].store(total, Ordering::Relaxed);
                };
                let send = |request: LoadRequest, result, more| {
                    let _ = tx.send(Loaded {
                        request,
                        result,
                        more,
                    });
                    if let Some(ctx) = &ctx {
                        ctx.request_repaint();
                    }
                };
                if !multiscale_candidate(&req.path) {
                    let result = load_document_with_progress(&req, &report, 0);
                    send(req, result, false);
                    return;
                }
                // A multiscale over HTTP streams: its coarsest level is the
                // document, and the 3D view fetches the finer levels' bricks
                // as it needs them.
                if let Some(result) = streamed_document(&req) {
                    send(req, result, false);
                    return;
                }
                // Coarsest first; `levels` is how many the image has.
                let first = load_document_with_progress(&req, &report, usize::MAX);
                let (levels, shown) = match &first {
                    Ok(d) => (
                        d.volume.source.contents.len(),
                        d.volume.source.chosen.as_ref().map_or(0, |c| c.0),
                    ),
                    Err(_) => (0, 0),
                };
                let is_levels = first
                    .as_ref()
                    .is_ok_and(|d| d.volume.source.contents_kind == "levels");
                let mut more = is_levels && shown > 0;
                send(req.clone(), first, more);
                let mut level = shown;
                while more && level > 0 && levels > 0 {
                    if cancel.load(Ordering::Relaxed) {
                        break;
                    }
                    level -= 1;
                    let step = LoadRequest {
                        reload: true,
                        ..req.clone()
                    };
                    let result = load_document_with_progress(&step, &report, level);
                    more = result.is_ok() && level > 0;
                    send(step, result, more);
                }
                if more {
                    // Stopped early: tell the UI the load is over.
                    send(req, Err("superseded by a newer request".into()), false);
                }
            });
        if let Err(e) = spawned {
            let req = self.running.take().map(|r| r.0);
            if let Some(request) = req {
                let _ = self.tx.send(Loaded {
                    request,
                    result: Err(format!("could not start a loading thread: {e}")),
                    more: false,
                });
            }
        }
    }

    /// A finished load (or level of one), if any; when the last arrives,
    /// starts the queued request.
    pub fn poll(&mut self) -> Option<Loaded> {
        let done = self.rx.try_recv().ok()?;
        if !done.more {
            self.running = None;
            if let Some(q) = self.queued.take() {
                self.spawn(q);
            }
        }
        Some(done)
    }

    /// The load in progress: its path, seconds so far and file size.
    /// Files read and files in all of the running load, where it reports them.
    pub fn progress(&self) -> Option<(usize, usize)> {
        self.running.as_ref()?;
        let total = self.progress[1].load(Ordering::Relaxed);
        (total > 0).then(|| (self.progress[0].load(Ordering::Relaxed), total))
    }

    pub fn busy(&self) -> Option<(&std::path::Path, f32, u64)> {
        self.running
            .as_ref()
            .map(|(r, t, b)| (r.path.as_path(), t.elapsed().as_secs_f32(), *b))
    }
}

/// Whether `p` may be a multiscale image, loaded coarse to fine: a Zarr
/// store folder or a URL.
fn multiscale_candidate(p: &std::path::Path) -> bool {
    p.to_str().is_some_and(crate::formats::zarr::is_url)
        || crate::formats::zarr::store_dir_of(p).is_some()
}

/// The document of a multiscale store over HTTP(S), streamed
/// ([`crate::formats::zarr::regions::open_streamed`]); None for anything
/// else, which loads level by level.
fn streamed_document(req: &LoadRequest) -> Option<Result<Document, String>> {
    let name = req.path.to_str()?;
    let http = crate::formats::zarr::is_url(name) && !name[..7].eq_ignore_ascii_case("file://");
    if !http {
        return None;
    }
    let t = Instant::now();
    let opts = LoadOptions {
        component: req.component,
        ..LoadOptions::default()
    };
    let v = match crate::formats::zarr::regions::open_streamed(name, &opts) {
        Ok(Some(v)) => v,
        Ok(None) => return None,
        Err(e) => return Some(Err(format!("{name}: {e}"))),
    };
    let mut d = Document::new(v, Some(&req.path), req.raw);
    d.load_secs = t.elapsed().as_secs_f64();
    Some(Ok(d))
}

/// Load synchronously at full resolution.
pub fn load_document(req: &LoadRequest) -> Result<Document, String> {
    load_document_with_progress(req, &|_, _| {}, 0)
}

/// [`load_document`] of multiscale `level` (0 = full resolution), reporting
/// (files read, files in all) for DICOM series.
pub fn load_document_with_progress(
    req: &LoadRequest,
    progress: &(dyn Fn(usize, usize) + Sync),
    level: usize,
) -> Result<Document, String> {
    let t = Instant::now();
    if !req.path.to_str().is_some_and(crate::formats::zarr::is_url) {
        check_openable(&req.path)?;
    }
    let opts = LoadOptions {
        raw: req.raw,
        component: req.component,
        level,
        ..LoadOptions::default()
    };
    let v = crate::formats::load_with_progress(&req.path, &opts, progress)
        .map_err(|e| format!("{:#}", anyhow::Error::from(e)))?;
    let mut d = Document::new(v, Some(&req.path), req.raw);
    d.load_secs = t.elapsed().as_secs_f64();
    Ok(d)
}

/// Refuse what is neither a regular file nor a folder before opening it:
/// opening a FIFO blocks until something writes to it, which would stall
/// the loader (and every load after it) for good; a device or socket is no
/// volume either.
pub fn check_openable(p: &std::path::Path) -> Result<(), String> {
    let m = std::fs::metadata(p).map_err(|e| format!("{}: {e}", p.display()))?;
    let t = m.file_type();
    if t.is_file() || t.is_dir() {
        return Ok(());
    }
    #[cfg(unix)]
    let kind = {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            "a named pipe (FIFO)"
        } else if t.is_socket() {
            "a socket"
        } else if t.is_block_device() || t.is_char_device() {
            "a device"
        } else {
            "not a regular file"
        }
    };
    #[cfg(not(unix))]
    let kind = "not a regular file";
    Err(format!(
        "{} is {kind}, not a file: volscope opens regular files and folders",
        p.display()
    ))
}

/// True when a path looks like a headerless raw file that needs a layout.
pub fn needs_raw_layout(p: &std::path::Path) -> bool {
    p.is_file()
        && p.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("raw") || e.eq_ignore_ascii_case("bin"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    fn wait(l: &mut BackgroundLoader) -> Loaded {
        for _ in 0..500 {
            if let Some(d) = l.poll() {
                return d;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        panic!("load did not finish");
    }

    #[test]
    fn loads_in_the_background_and_reports_errors() {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("v_2x2x2_uint8.raw");
        std::fs::write(&good, [1u8; 8]).unwrap();
        let bad = dir.path().join("w_4x4x4_uint8.raw");
        std::fs::write(&bad, [1u8; 3]).unwrap();
        let mut l = BackgroundLoader::default();
        l.request(LoadRequest {
            path: bad.clone(),
            raw: None,
            reload: false,
            component: 0,
        });
        l.request(LoadRequest {
            path: good.clone(),
            raw: None,
            reload: false,
            component: 0,
        });
        assert!(l.busy().is_some());
        let first = wait(&mut l);
        let e = first.result.unwrap_err();
        assert!(e.contains("w_4x4x4_uint8.raw"), "{e}");
        let second = wait(&mut l);
        let d = second.result.unwrap();
        assert_eq!(d.name, "v_2x2x2_uint8.raw");
        assert!(l.busy().is_none());
        assert!(needs_raw_layout(&good));
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_is_refused_without_opening_it() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe_2x2x2_uint8.raw");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if !made.as_ref().is_ok_and(|s| s.success()) {
            panic!("mkfifo failed: {made:?}");
        }
        let req = LoadRequest {
            path: fifo,
            raw: None,
            reload: false,
            component: 0,
        };
        // Would block forever if the FIFO were opened.
        let e = load_document(&req).unwrap_err();
        assert!(e.contains("named pipe"), "{e}");
        let gone = dir.path().join("gone.nii");
        let e = check_openable(&gone).unwrap_err();
        assert!(e.contains("gone.nii"), "{e}");
    }
}
