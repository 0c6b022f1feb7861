//! Error type of the crate.

use thiserror::Error;

/// Everything that can go wrong in this crate; variants name the point / link / frame / camera.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum KinError {
    /// Input arrays disagree in size.
    #[error("shape mismatch: {0}")]
    Shape(String),
    /// A link or body refers to a point index that does not exist, or to itself.
    #[error("invalid {what} {index}: {reason}")]
    InvalidConstraint {
        /// "link" or "rigid body".
        what: &'static str,
        /// Index in the caller's list.
        index: usize,
        /// Explanation.
        reason: String,
    },
    /// A coordinate is NaN or infinite.
    #[error("non-finite coordinate of point {point} at frame {frame}")]
    NonFinite {
        /// Point (marker/landmark) index.
        point: usize,
        /// Frame index.
        frame: usize,
    },
    /// The constrained least-squares iteration did not converge.
    #[error("kinematic consistency did not converge at frame {frame} after {iterations} iterations (max constraint violation {violation:e} m)")]
    NoConvergence {
        /// Frame index.
        frame: usize,
        /// Iterations done.
        iterations: usize,
        /// Largest |length − L| left (m).
        violation: f64,
    },
    /// Too few control points or cameras.
    #[error("{what}: {found} given, at least {min} needed")]
    TooFew {
        /// What is counted.
        what: &'static str,
        /// Minimum.
        min: usize,
        /// Given.
        found: usize,
    },
    /// The control points or cameras cannot determine the unknowns.
    #[error("degenerate configuration: {0}")]
    Degenerate(String),
    /// A parameter is out of range.
    #[error("invalid parameter {name}: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Explanation.
        reason: String,
    },
}
