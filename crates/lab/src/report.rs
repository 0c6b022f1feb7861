//! Warnings and errors returned as data.

use std::fmt;
use std::path::{Path, PathBuf};

/// A problem that still leaves a usable result: which check, which file, which frames, and a
/// sentence saying what was found and what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct LabWarning {
    /// Short name of the check, e.g. `"heading"`, `"plate-assignment"`.
    pub check: &'static str,
    /// File the data came from.
    pub file: PathBuf,
    /// First and last frame concerned (file frame numbers), if the problem is local in time.
    pub frames: Option<(i64, i64)>,
    /// What was found and what was expected.
    pub message: String,
}

impl LabWarning {
    pub(crate) fn new(
        check: &'static str,
        file: &Path,
        frames: Option<(i64, i64)>,
        message: impl Into<String>,
    ) -> Self {
        LabWarning {
            check,
            file: file.to_path_buf(),
            frames,
            message: message.into(),
        }
    }
}

impl fmt::Display for LabWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.file.display(), self.check)?;
        if let Some((a, b)) = self.frames {
            write!(f, " (frames {a}..{b})")?;
        }
        write!(f, ": {}", self.message)
    }
}

/// A problem that leaves no usable result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {check}{}: {message}", file.display(), frames.map_or(String::new(), |(a, b)| format!(" (frames {a}..{b})")))]
pub struct LabError {
    /// Short name of the check.
    pub check: &'static str,
    /// File the data came from.
    pub file: PathBuf,
    /// Frames concerned, if local in time.
    pub frames: Option<(i64, i64)>,
    /// What was found and what was expected.
    pub message: String,
}

impl LabError {
    pub(crate) fn new(
        check: &'static str,
        file: &Path,
        frames: Option<(i64, i64)>,
        message: impl Into<String>,
    ) -> Self {
        LabError {
            check,
            file: file.to_path_buf(),
            frames,
            message: message.into(),
        }
    }
}
