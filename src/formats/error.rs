//! Loader errors. "Not mine" ([`FormatError::Incompatible`]) is kept apart from
//! "mine, but broken" (every other case), so the registry can try the next
//! loader only when a file is not recognised at all.

use std::path::{Path, PathBuf};

/// What went wrong reading or writing one file. The path is attached once, by
/// the registry, in [`FileError`].
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// The file is not in this loader's format.
    #[error("not a {0} file")]
    Incompatible(&'static str),
    /// An I/O error.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The header or data is malformed; the string says how.
    #[error("{0}")]
    Invalid(String),
    /// A valid file using a feature volscope does not read.
    #[error("{0} is not supported")]
    Unsupported(String),
    /// The header promises more bytes than the file holds.
    #[error("header says {what} = {expected} bytes; file has {actual}")]
    Truncated {
        /// What the header describes ("64x64x64 u16").
        what: String,
        /// Bytes the header calls for.
        expected: u64,
        /// Bytes available.
        actual: u64,
    },
    /// The decoded volume would exceed the memory cap.
    #[error("{what} needs {} but the memory cap is {} (raise it with --max-memory)", human_bytes(*.needed), human_bytes(*.cap))]
    TooLarge {
        /// What the header describes.
        what: String,
        /// Bytes needed.
        needed: u64,
        /// The cap in force.
        cap: u64,
    },
}

impl FormatError {
    /// Shorthand for [`FormatError::Invalid`].
    pub fn invalid(msg: impl Into<String>) -> Self {
        Self::Invalid(msg.into())
    }

    /// Attach the path of the file concerned.
    pub fn at(self, path: &Path) -> FileError {
        FileError {
            path: path.to_path_buf(),
            error: self,
        }
    }
}

/// A [`FormatError`] with the file it concerns. Its message already holds
/// the inner error, so it names no `source` (which would print it twice).
#[derive(Debug, thiserror::Error)]
#[error("{}: {error}", path.display())]
pub struct FileError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong with it.
    pub error: FormatError,
}

impl From<crate::volume::VolumeError> for FormatError {
    fn from(e: crate::volume::VolumeError) -> Self {
        FormatError::Invalid(e.to_string())
    }
}

/// Bytes in the largest binary unit that keeps the number ≥ 1 ("1.0 TiB").
pub fn human_bytes(b: u64) -> String {
    const U: [&str; 6] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB"];
    let mut x = b as f64;
    let mut u = 0;
    while x >= 1024.0 && u < U.len() - 1 {
        x /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{b} B")
    } else {
        format!("{x:.1} {}", U[u])
    }
}

/// Result of a loader.
pub type Result<T> = std::result::Result<T, FormatError>;
