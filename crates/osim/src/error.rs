//! Error type of the crate.

use std::path::PathBuf;

/// Every failure of reading OpenSim files or running the dynamics.
///
/// Messages name the file, the XML line (1-based) or data frame, the element / column and
/// what was expected, so that a user can find the problem without a debugger.
#[derive(Debug, thiserror::Error)]
pub enum OsimError {
    /// The file could not be read.
    #[error("{path}: cannot read file: {source}")]
    Io {
        /// File that failed.
        path: PathBuf,
        /// Underlying I/O error.
        source: std::io::Error,
    },
    /// The XML is not well formed.
    #[error("{file}: XML syntax error: {message}")]
    Xml {
        /// File (or `<string>`) being parsed.
        file: String,
        /// roxmltree's message, which includes line and column.
        message: String,
    },
    /// An element is present but malformed or semantically invalid.
    #[error("{file}:{line}: <{element}> '{name}': {message}")]
    Invalid {
        /// File (or `<string>`) being parsed.
        file: String,
        /// 1-based XML line of the offending element.
        line: u32,
        /// Element tag.
        element: String,
        /// Value of its `name` attribute (empty if none).
        name: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// An element type that this crate does not model (e.g. a BallJoint).
    #[error("{file}:{line}: <{element}> '{name}' is not supported: {message}")]
    Unsupported {
        /// File (or `<string>`) being parsed.
        file: String,
        /// 1-based XML line.
        line: u32,
        /// Element tag.
        element: String,
        /// Its `name` attribute.
        name: String,
        /// Which types are supported instead.
        message: String,
    },
    /// A data table lacks something the computation needs, or has bad values.
    #[error("{source_name}: {message}")]
    Data {
        /// File or table name.
        source_name: String,
        /// What is wrong (column, frame, expected).
        message: String,
    },
    /// Error from the motion-capture file readers.
    #[error(transparent)]
    Mocap(#[from] myodyn_mocap::MocapError),
}

/// Result alias.
pub type Result<T> = std::result::Result<T, OsimError>;

impl OsimError {
    /// [`OsimError::Invalid`] at node `n` of `doc`: its 1-based line, tag and `name` attribute.
    pub(crate) fn at(doc: &roxmltree::Document, file: &str, n: roxmltree::Node, message: String) -> Self {
        OsimError::Invalid {
            file: file.into(),
            line: doc.text_pos_at(n.range().start).row,
            element: n.tag_name().name().into(),
            name: n.attribute("name").unwrap_or("").into(),
            message,
        }
    }
}

