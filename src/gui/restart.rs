//! Starting again after the window's own GPU device is lost.
//!
//! eframe 0.37 and egui-wgpu 0.37 register no device-lost callback and never
//! rebuild their `RenderState`: once the window's device is lost (a driver
//! reset, the GPU removed), egui's painter keeps submitting to the dead
//! device and the window can no longer be drawn, whatever the 3D renderer
//! does. So the app writes its session (volume, transfer function, camera,
//! view and render settings) to a file and replaces its process with a
//! fresh volscope on that session (`exec`, same process id): a new window,
//! a new device, the same volume and settings. A count in the environment
//! stops a device that is lost at every start from restarting forever.

use super::app::VolscopeApp;
use crate::session::Session;
use anyhow::{Context as _, Result};
use std::path::{Path, PathBuf};

/// Restarts so far in this chain of processes (the environment carries it).
pub const ENV_RESTARTS: &str = "VOLSCOPE_RESTARTS";
/// Why the last process restarted, for the new one's log.
pub const ENV_REASON: &str = "VOLSCOPE_RESTART_REASON";
/// The session file the new process was started on, to delete once read.
pub const ENV_SESSION: &str = "VOLSCOPE_RESTART_SESSION";
/// Test hook: destroy the window's device (`wgpu::Device::destroy`, what a
/// driver reset looks like to wgpu) after this many frames. Not passed on
/// to the restarted process.
pub const ENV_DESTROY_AFTER: &str = "VOLSCOPE_TEST_DESTROY_DEVICE_AFTER";
/// Restarts allowed before the app gives up and says so.
pub const MAX_RESTARTS: u32 = 3;

/// What the app does when the window's device is lost.
#[derive(Debug, Default)]
pub enum Restarter {
    /// Replace the process with a fresh volscope on the saved session.
    #[default]
    Exec,
    /// Only note the session file (tests: the harness keeps running).
    Record(Vec<PathBuf>),
}

/// Restarts made before this process started.
pub fn restarts_so_far() -> u32 {
    std::env::var(ENV_RESTARTS)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}

/// Frames after which the test hook destroys the window's device, if set.
pub fn destroy_after() -> Option<u64> {
    std::env::var(ENV_DESTROY_AFTER).ok()?.parse().ok()
}

/// Where the session for the restarted process is written: beside the
/// autosave when there is a storage folder, else in the temporary folder.
pub fn session_path() -> PathBuf {
    let name = format!("restart-{}.volscope.ron", std::process::id());
    super::autosave::default_path()
        .and_then(|p| p.parent().map(|d| d.join(&name)))
        .unwrap_or_else(|| std::env::temp_dir().join(name))
}

/// Write `session` to `path` (atomically, as every session save is).
pub fn save(session: &Session, path: &Path) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    Ok(session.save(path)?)
}

/// Replace this process with volscope on `session`; returns only when
/// that failed.
pub fn exec(session: &Path, why: &str) -> anyhow::Error {
    let exe = match std::env::current_exe() {
        Ok(e) => e,
        Err(e) => return anyhow::anyhow!("cannot find the volscope executable: {e}"),
    };
    let mut cmd = std::process::Command::new(&exe);
    cmd.arg(session)
        .env(ENV_RESTARTS, (restarts_so_far() + 1).to_string())
        .env(ENV_REASON, why)
        .env(ENV_SESSION, session)
        .env_remove(ENV_DESTROY_AFTER);
    #[cfg(unix)]
    let err = {
        use std::os::unix::process::CommandExt;
        cmd.exec()
    };
    #[cfg(not(unix))]
    let err = match cmd.spawn() {
        Ok(_) => std::process::exit(0),
        Err(e) => e,
    };
    anyhow::anyhow!("cannot start {} again: {err}", exe.display())
}

impl VolscopeApp {
    /// Say so when this process was started again after a device loss,
    /// and delete the session file it was started on (read by now).
    pub(super) fn note_restart(&mut self) {
        let Ok(why) = std::env::var(ENV_REASON) else {
            return;
        };
        if let Some(p) = std::env::var_os(ENV_SESSION) {
            let _ = std::fs::remove_file(p);
        }
        let msg = format!(
            "restarted after the window's GPU device was lost ({why}); \
             the volume and settings were kept (restart {} of at most {})",
            restarts_so_far(),
            MAX_RESTARTS
        );
        log::warn!("{msg}");
        self.chrome.warn(msg);
    }

    /// The window's device is lost: save the session and start again on
    /// it (see the module docs); after [`MAX_RESTARTS`] say so instead.
    pub(super) fn restart_after_device_loss(&mut self, why: &str) {
        if self.lifecycle.restart_tried {
            return;
        }
        self.lifecycle.restart_tried = true;
        log::error!("the window's GPU device was lost: {why}");
        if restarts_so_far() >= MAX_RESTARTS {
            self.chrome.error(format!(
                "the window's GPU device was lost ({why}) after {} restarts; \
                 not restarting again: save the session (Ctrl+S) and restart volscope",
                MAX_RESTARTS
            ));
            return;
        }
        let path = session_path();
        let session = self.session();
        if let Err(e) = save(&session, &path) {
            self.chrome.error(format!(
                "the window's GPU device was lost ({why}) and the session could not be saved \
                 for a restart: {e:#}"
            ));
            return;
        }
        self.chrome.warn(format!(
            "the window's GPU device was lost ({why}): restarting on the session {}",
            path.display()
        ));
        match &mut self.lifecycle.restarter {
            Restarter::Exec => {
                let e = exec(&path, why);
                self.chrome.error(format!("{e:#}"));
            }
            Restarter::Record(paths) => paths.push(path),
        }
    }
}
