//! The one error type of this crate.
//!
//! Every failure to read or write a lab file is a [`MocapError`] that names the file, where in
//! the file the problem is ([`Location`]) and what was expected, e.g.
//! `walk.trc: line 7, column 'knee X': expected a number, found 'abc'`.

use std::fmt;
use std::path::{Path, PathBuf};

/// Where in a file a problem was found.
///
/// Line numbers are 1-based (the first line of a file is line 1), frame numbers are the 1-based
/// frame index within the file's data (the first frame is frame 1), byte offsets are 0-based.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Location {
    /// The problem concerns the file as a whole (it cannot be opened, it is empty, ...).
    None,
    /// A 1-based line of a text file.
    Line(usize),
    /// A 1-based line of a text file and the label of the column (e.g. `"knee X"`).
    LineColumn {
        /// 1-based line number.
        line: usize,
        /// Column label as the file names it (for TRC files: marker label and axis).
        column: String,
    },
    /// A 0-based byte offset into a binary file.
    ByteOffset(u64),
    /// A 1-based frame of a recording.
    Frame(usize),
    /// A 1-based frame and a marker (point) label.
    FrameMarker {
        /// 1-based frame index.
        frame: usize,
        /// Marker label.
        marker: String,
    },
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::None => Ok(()),
            Location::Line(l) => write!(f, "line {l}"),
            Location::LineColumn { line, column } => write!(f, "line {line}, column '{column}'"),
            Location::ByteOffset(b) => write!(f, "byte offset {b}"),
            Location::Frame(fr) => write!(f, "frame {fr}"),
            Location::FrameMarker { frame, marker } => {
                write!(f, "frame {frame}, marker '{marker}'")
            }
        }
    }
}

/// A failure to read or write a motion-capture or storage file.
///
/// Displayed as `<file>: <location>: <message>` (the location part is omitted for
/// [`Location::None`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", render(.file, .location, .message))]
pub struct MocapError {
    /// The file being read or written, as the caller named it.
    pub file: PathBuf,
    /// Where in the file.
    pub location: Location,
    /// What was wrong and what was expected.
    pub message: String,
}

fn render(file: &Path, location: &Location, message: &str) -> String {
    match location {
        Location::None => format!("{}: {}", file.display(), message),
        loc => format!("{}: {}: {}", file.display(), loc, message),
    }
}

impl MocapError {
    /// Builds an error from its three parts.
    pub fn new(file: impl Into<PathBuf>, location: Location, message: impl Into<String>) -> Self {
        MocapError {
            file: file.into(),
            location,
            message: message.into(),
        }
    }

    /// An error about a whole file (I/O failure, empty file, ...).
    pub fn file(file: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self::new(file, Location::None, message)
    }

    /// An error on a 1-based line.
    pub fn line(file: impl Into<PathBuf>, line: usize, message: impl Into<String>) -> Self {
        Self::new(file, Location::Line(line), message)
    }

    /// An error on a 1-based line in a named column.
    pub fn line_column(
        file: impl Into<PathBuf>,
        line: usize,
        column: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Self::new(
            file,
            Location::LineColumn {
                line,
                column: column.into(),
            },
            message,
        )
    }

    /// An error at a 0-based byte offset of a binary file.
    pub fn byte(file: impl Into<PathBuf>, offset: u64, message: impl Into<String>) -> Self {
        Self::new(file, Location::ByteOffset(offset), message)
    }
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, MocapError>;
