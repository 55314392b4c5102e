//! Crash-safe autosave of the session.
//!
//! eframe saves the session into its storage (`app.ron`) on a clean exit and
//! every 30 seconds, so a crash can lose up to half a minute of work and
//! leaves the storage describing an older state. The autosave writes the
//! session as a `.volscope.ron` file beside eframe's storage, atomically
//! (temporary file, then rename: a crash mid-write leaves the old file
//! whole), at most once per [`INTERVAL_SECS`] and only when the session
//! changed. On the next start the autosave is used when it is newer than
//! eframe's storage, which is only the case when the last run did not end
//! with eframe's own save.

use crate::session::Session;
use anyhow::Result;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// Least time between two writes, seconds.
pub const INTERVAL_SECS: f64 = 1.0;
/// Name of the autosave file in eframe's storage folder.
pub const FILE_NAME: &str = "autosave.volscope.ron";
/// Name of eframe's own storage file in that folder.
pub const STORAGE_FILE_NAME: &str = "app.ron";

/// Where the autosave goes for the app id `volscope` (None: no storage
/// folder on this system).
pub fn default_path() -> Option<PathBuf> {
    eframe::storage_dir("volscope").map(|d| d.join(FILE_NAME))
}

/// The autosave writer: remembers what it last wrote and when.
#[derive(Debug)]
pub struct Autosave {
    path: PathBuf,
    written: Option<Session>,
    last_write: Option<f64>,
}

/// What [`Autosave::tick`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tick {
    /// Nothing to write: the session is what the file holds.
    Unchanged,
    /// The session was written.
    Written,
    /// The session changed but the last write is too recent: call again
    /// after this many seconds.
    Later(f64),
}

impl Autosave {
    /// An autosave to `path`, which is not written until the session
    /// differs from `current` (what was just restored, or the start state).
    pub fn new(path: PathBuf, current: Option<Session>) -> Self {
        Self {
            path,
            written: current,
            last_write: None,
        }
    }

    /// The file written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Write `session` if it changed since the last write and at least
    /// [`INTERVAL_SECS`] passed since then; `now` is in seconds on any
    /// steady clock (egui's input time).
    pub fn tick(&mut self, now: f64, session: &Session) -> Result<Tick> {
        if self.written.as_ref() == Some(session) {
            return Ok(Tick::Unchanged);
        }
        if let Some(t) = self.last_write {
            let wait = t + INTERVAL_SECS - now;
            if wait > 0.0 {
                return Ok(Tick::Later(wait));
            }
        }
        if let Some(dir) = self.path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        // Remember the attempt even when it fails, so a full disk is not
        // retried every frame.
        self.last_write = Some(now);
        session.save(&self.path)?;
        self.written = Some(session.clone());
        Ok(Tick::Written)
    }
}

fn modified(p: &Path) -> Option<SystemTime> {
    std::fs::metadata(p).and_then(|m| m.modified()).ok()
}

/// The session autosaved at `path`, when it is newer than eframe's storage
/// file beside it (or that file does not exist). An unreadable autosave
/// is an error, so the caller can say so and go on without it.
pub fn newer_session(path: &Path) -> Result<Option<Session>> {
    let Some(saved) = modified(path) else {
        return Ok(None);
    };
    let storage = path.with_file_name(STORAGE_FILE_NAME);
    if modified(&storage).is_some_and(|s| s >= saved) {
        return Ok(None);
    }
    Ok(Session::load(path).map(Some)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    fn session(crosshair: u32) -> Session {
        let mut s = Session {
            version: 1,
            file: Some("/data/a.nrrd".into()),
            ..Default::default()
        };
        s.view.crosshair = [crosshair, 2, 3];
        s
    }

    #[test]
    fn writes_only_changes_and_at_most_once_per_interval() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("sub").join(FILE_NAME);
        let mut a = Autosave::new(p.clone(), Some(session(1)));
        assert_eq!(a.tick(0.0, &session(1)).unwrap(), Tick::Unchanged);
        assert!(!p.exists(), "nothing changed, nothing written");
        assert_eq!(a.tick(0.0, &session(2)).unwrap(), Tick::Written);
        assert_eq!(Session::load(&p).unwrap(), session(2));
        // A change 0.25 s later waits for the rest of the interval.
        assert_eq!(
            a.tick(0.25, &session(3)).unwrap(),
            Tick::Later(INTERVAL_SECS - 0.25)
        );
        assert_eq!(Session::load(&p).unwrap(), session(2));
        assert_eq!(a.tick(INTERVAL_SECS, &session(3)).unwrap(), Tick::Written);
        assert_eq!(Session::load(&p).unwrap(), session(3));
        assert_eq!(a.tick(50.0, &session(3)).unwrap(), Tick::Unchanged);
    }

    #[test]
    fn restored_only_when_newer_than_eframes_storage() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join(FILE_NAME);
        assert!(newer_session(&p).unwrap().is_none(), "no autosave yet");
        session(7).save(&p).unwrap();
        // No storage file: the autosave is all there is.
        assert_eq!(newer_session(&p).unwrap(), Some(session(7)));
        let storage = dir.path().join(STORAGE_FILE_NAME);
        std::fs::write(&storage, "(\n)").unwrap();
        let t0 = SystemTime::now();
        let set = |f: &Path, t: SystemTime| {
            std::fs::File::options()
                .write(true)
                .open(f)
                .unwrap()
                .set_modified(t)
                .unwrap()
        };
        // A clean exit saved eframe's storage after the last autosave.
        set(&p, t0 - Duration::from_secs(60));
        set(&storage, t0);
        assert!(newer_session(&p).unwrap().is_none());
        // A crash: the autosave is the newer one.
        set(&storage, t0 - Duration::from_secs(120));
        assert_eq!(newer_session(&p).unwrap(), Some(session(7)));
        std::fs::write(&p, "(version: \"x\"").unwrap();
        assert!(newer_session(&p).is_err(), "a damaged autosave is reported");
    }
}
