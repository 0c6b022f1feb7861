//! Errors of the spatial natural-coordinate model and its pipeline.

use std::path::PathBuf;
use thiserror::Error;

/// Everything that can go wrong, with the place it went wrong.
#[derive(Debug, Error)]
pub enum Natural3dError {
    /// The model definition is not usable (body named, reason given).
    #[error("model: body '{body}': {reason}")]
    Model {
        /// Body (or joint) concerned.
        body: String,
        /// What is wrong and what was expected.
        reason: String,
    },
    /// An input array has the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    Shape {
        /// Which argument.
        what: String,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A per-body block of the constraint Jacobian is singular (near a Cardan gimbal lock,
    /// θ2 = ±90°, or a degenerate body).
    #[error("frame {frame}: singular constraint block at body '{body}' (pivot {pivot:e}); joint angles {angles_deg:?} deg")]
    Singular {
        /// Frame index (0-based) or `usize::MAX` when not in a trial.
        frame: usize,
        /// Body whose block failed.
        body: String,
        /// Smallest pivot met.
        pivot: f64,
        /// Angles of the body's proximal joint, degrees.
        angles_deg: [f64; 3],
    },
    /// Non-finite input value.
    #[error("frame {frame}: non-finite {what}")]
    NonFinite {
        /// Frame index (0-based).
        frame: usize,
        /// Which quantity (coordinate index, marker name...).
        what: String,
    },
    /// Marker data problem (file, marker, frame, what was expected).
    #[error("{file}: marker '{marker}', frame {frame}: {reason}")]
    Marker {
        /// Source file.
        file: PathBuf,
        /// Marker label.
        marker: String,
        /// Frame index (0-based) or `usize::MAX` for the whole trial.
        frame: usize,
        /// What is wrong.
        reason: String,
    },
    /// Ground-reaction data problem.
    #[error("{file}: {reason}")]
    Loads {
        /// Source file.
        file: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// Error from the lab-file readers.
    #[error(transparent)]
    Mocap(#[from] myodyn_mocap::MocapError),
    /// Error from filtering / differentiation.
    #[error("signal processing of '{what}': {source}")]
    Signal {
        /// The signal concerned.
        what: String,
        /// Underlying error.
        source: myodyn_signal::SignalError,
    },
    /// Error from the kinematic-consistency step.
    #[error("kinematic consistency: {0}")]
    Kinematics(#[from] myodyn_kinematics::KinError),
    /// Writing outputs failed.
    #[error("writing {path}: {source}")]
    Io {
        /// File being written.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
}

/// Result alias.
pub type Result<T> = std::result::Result<T, Natural3dError>;
