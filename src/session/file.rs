//! Sessions: which file is open and how it is viewed, saved by eframe's
//! persistence on exit and restored on start, and as `.volscope.ron` files
//! the user can save and open (RON, so they can be read and edited by hand).

use super::state::ViewState;
use crate::formats::FormatError;
use crate::formats::RawLayout;
use crate::volume::{Dims, SampleType};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Key under which eframe stores the last session.
pub const STORAGE_KEY: &str = "volscope-session";
/// Extension of session files.
pub const EXTENSION: &str = "volscope.ron";
/// Most recent files remembered.
pub const MAX_RECENT: usize = 10;

/// Why a session could not be read or written. The cause stays attached
/// (`source`), so the edge shows the whole chain.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    /// RON could not represent the session.
    #[error("cannot serialise the session")]
    Serialise(#[source] ron::Error),
    /// The text is not a session (`path` when it came from a file).
    #[error("{}not a volscope session file", .path.as_ref().map(|p| format!("{}: ", p.display())).unwrap_or_default())]
    NotASession {
        /// The file it was read from.
        path: Option<PathBuf>,
        /// What RON said (boxed: it is large, and rare).
        #[source]
        source: Box<ron::error::SpannedError>,
    },
    /// The file could not be read.
    #[error("cannot read {}", .path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The file could not be written.
    #[error("cannot save {}", .path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: FormatError,
    },
}

/// Serialisable form of a raw layout.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RawSpec {
    /// Dimensions.
    pub dims: Dims,
    /// Sample type.
    pub sample_type: SampleType,
    /// Channels.
    pub channels: u8,
    /// Big-endian.
    pub big_endian: bool,
}

impl From<RawLayout> for RawSpec {
    fn from(l: RawLayout) -> Self {
        Self {
            dims: l.dims,
            sample_type: l.sample_type,
            channels: l.channels,
            big_endian: l.big_endian,
        }
    }
}

impl From<RawSpec> for RawLayout {
    fn from(s: RawSpec) -> Self {
        Self {
            dims: s.dims,
            sample_type: s.sample_type,
            channels: s.channels,
            big_endian: s.big_endian,
        }
    }
}

/// A saved session.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default)]
pub struct Session {
    /// Format version of this file.
    pub version: u32,
    /// The open file (None: the built-in volume).
    pub file: Option<PathBuf>,
    /// Raw layout of the open file, if it is raw.
    pub raw: Option<RawSpec>,
    /// How it is viewed.
    pub view: ViewState,
    /// Recently opened files, newest first.
    pub recent: Vec<PathBuf>,
    /// The file list (dropped together), to step through.
    pub files: Vec<PathBuf>,
}

impl Session {
    /// Serialise as RON.
    pub fn to_ron(&self) -> Result<String, SessionError> {
        ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::default())
            .map_err(SessionError::Serialise)
    }

    /// Parse RON written by [`Session::to_ron`]. Values out of range (a
    /// hand-edited or damaged file) are repaired, see
    /// [`ViewState::sanitise`].
    pub fn from_ron(s: &str) -> Result<Self, SessionError> {
        let mut session: Self = ron::from_str(s).map_err(|source| SessionError::NotASession {
            path: None,
            source: Box::new(source),
        })?;
        session.view.sanitise();
        Ok(session)
    }

    /// Save to a file (atomically: temporary file, then rename).
    pub fn save(&self, path: &Path) -> Result<(), SessionError> {
        write_atomic(path, self.to_ron()?.as_bytes())
    }

    /// Load from a file.
    pub fn load(path: &Path) -> Result<Self, SessionError> {
        let text = std::fs::read_to_string(path).map_err(|source| SessionError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_ron(&text).map_err(|e| match e {
            SessionError::NotASession { source, .. } => SessionError::NotASession {
                path: Some(path.to_path_buf()),
                source,
            },
            e => e,
        })
    }
}

/// Write `bytes` to `path` atomically ([`crate::formats::write_atomic`]:
/// a temporary file in the same folder, then a rename), so a session,
/// a transfer function or a picture is never half written.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SessionError> {
    crate::formats::write_atomic(path, bytes).map_err(|source| SessionError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Where a session's volume `file` is: as written when it exists (absolute,
/// or relative to the current folder), else relative to the session file's
/// folder, so a session kept beside its volume opens from anywhere.
pub fn resolve_file(file: &Path, session: &Path) -> PathBuf {
    if file.is_absolute() || file.exists() {
        return file.to_path_buf();
    }
    match session.parent() {
        Some(dir) if dir.join(file).exists() => dir.join(file),
        _ => file.to_path_buf(),
    }
}

/// True for `*.volscope.ron`.
pub fn is_session_file(p: &Path) -> bool {
    p.file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.to_ascii_lowercase().ends_with(".volscope.ron"))
}

/// Put `p` first in `recent`, without duplicates, at most [`MAX_RECENT`].
pub fn push_recent(recent: &mut Vec<PathBuf>, p: &Path) {
    recent.retain(|r| r != p);
    recent.insert(0, p.to_path_buf());
    recent.truncate(MAX_RECENT);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_through_a_file() {
        let dir = tempfile::tempdir().unwrap();
        let mut s = Session {
            version: 1,
            file: Some("/data/x.nrrd".into()),
            raw: Some(RawSpec {
                dims: Dims::new(2, 3, 4),
                sample_type: SampleType::U16,
                channels: 1,
                big_endian: true,
            }),
            ..Default::default()
        };
        s.view.crosshair = [1, 2, 3];
        s.view.camera.perspective = false;
        let p = dir.path().join("a.volscope.ron");
        s.save(&p).unwrap();
        assert!(is_session_file(&p));
        assert_eq!(Session::load(&p).unwrap(), s);
        std::fs::write(&p, "(version: \"x\"").unwrap();
        assert!(Session::load(&p).is_err());
        // Missing fields take defaults, so old files still open.
        assert_eq!(
            Session::from_ron("(version: 1)").unwrap().view,
            ViewState::default()
        );
    }

    #[test]
    fn recent_list_is_deduplicated_and_capped() {
        let mut r = Vec::new();
        for i in 0..15 {
            push_recent(&mut r, Path::new(&format!("/f{i}")));
        }
        push_recent(&mut r, Path::new("/f10"));
        assert_eq!(r.len(), MAX_RECENT);
        assert_eq!(r[0], PathBuf::from("/f10"));
        assert_eq!(
            r.iter()
                .filter(|p| p.as_path() == Path::new("/f10"))
                .count(),
            1
        );
    }
}
