//! The in-app log: every load, error and export, kept for the log panel so
//! an error that flashed by in a toast can still be read.

use std::time::SystemTime;

/// Severity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Something happened.
    Info,
    /// Not an error, but worth a look.
    Warning,
    /// Something failed.
    Error,
}

/// One entry.
#[derive(Debug, Clone)]
pub struct Entry {
    /// When.
    pub at: SystemTime,
    /// How bad.
    pub level: Level,
    /// What.
    pub text: String,
}

/// The log, newest last, capped.
#[derive(Debug, Default)]
pub struct Log {
    entries: Vec<Entry>,
}

const CAP: usize = 500;

impl Log {
    /// Add an entry (also sent to the `log` crate).
    pub fn push(&mut self, level: Level, text: impl Into<String>) {
        let text = text.into();
        match level {
            Level::Info => log::info!("{text}"),
            Level::Warning => log::warn!("{text}"),
            Level::Error => log::error!("{text}"),
        }
        self.entries.push(Entry {
            at: SystemTime::now(),
            level,
            text,
        });
        if self.entries.len() > CAP {
            self.entries.remove(0);
        }
    }

    /// All entries, oldest first.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// Number of errors.
    pub fn errors(&self) -> usize {
        self.entries
            .iter()
            .filter(|e| e.level == Level::Error)
            .count()
    }
}
