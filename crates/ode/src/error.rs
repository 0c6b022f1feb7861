//! Error types of the integrators.

use thiserror::Error;

/// Error returned by a right-hand side ([`crate::OdeSystem::rhs`]) or a user Jacobian.
///
/// The integrator wraps it into [`OdeError::Rhs`] together with the time and the stage at which
/// it happened, so the message says where integration failed.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{message}")]
pub struct RhsError {
    /// Human-readable description of what went wrong inside the model (e.g. "singular mass
    /// matrix at frame 12").
    pub message: String,
}

impl RhsError {
    /// Builds an error from any message.
    pub fn new(message: impl Into<String>) -> Self {
        RhsError {
            message: message.into(),
        }
    }
}

/// Everything that can go wrong when setting up or running an integration.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum OdeError {
    /// An option or argument is out of its valid range.
    #[error("invalid option `{name}` = {value}: expected {expected}")]
    InvalidOption {
        /// Name of the option or argument (e.g. `rtol`, `t_eval[3]`).
        name: String,
        /// The offending value, formatted.
        value: String,
        /// What would have been accepted.
        expected: String,
    },
    /// A vector has the wrong length.
    #[error("dimension mismatch in {what}: expected {expected} components, got {got}")]
    DimensionMismatch {
        /// Which vector (e.g. `y0`, `atol`).
        what: String,
        /// Length required by the system ([`crate::OdeSystem::dim`]).
        expected: usize,
        /// Length supplied.
        got: usize,
    },
    /// A value that must be finite is NaN or infinite.
    #[error("non-finite value in {what} at t = {t} s, component {component}: {value}")]
    NonFinite {
        /// Where the value came from (e.g. `y0`, `rhs`, `jacobian`, `event 2`).
        what: String,
        /// Time at which it was produced (s, or the unit of the independent variable).
        t: f64,
        /// Index of the offending component.
        component: usize,
        /// The value itself.
        value: f64,
    },
    /// The right-hand side reported an error.
    #[error("right-hand side failed at t = {t} ({context}): {source}")]
    Rhs {
        /// Time of the failing evaluation.
        t: f64,
        /// Which evaluation failed (e.g. `stage 3 of step 41`).
        context: String,
        /// The error returned by the model.
        #[source]
        source: RhsError,
    },
    /// The step size fell below the resolution of floating point at the current time.
    #[error("step size {h} s at t = {t} s is below the minimum {h_min} s; the problem may be stiff or singular here")]
    StepTooSmall {
        /// Current time.
        t: f64,
        /// Step size that would have been tried.
        h: f64,
        /// Smallest admissible step (10 ulp of t, as SciPy).
        h_min: f64,
    },
    /// More than `max_steps` steps were needed.
    #[error("maximum number of steps ({max_steps}) reached at t = {t} s before t_end = {t_end} s")]
    MaxSteps {
        /// Time reached.
        t: f64,
        /// Requested end time.
        t_end: f64,
        /// The limit.
        max_steps: usize,
    },
    /// The iteration matrix of the implicit method stayed singular after repeated step halving.
    #[error(
        "iteration matrix I/(gamma h) - J singular at t = {t} s (h = {h} s, pivot column {column})"
    )]
    SingularMatrix {
        /// Current time.
        t: f64,
        /// Last step size tried.
        h: f64,
        /// Column in which no non-zero pivot was found.
        column: usize,
    },
    /// A method was used before [`init`](crate::Dopri5::init) or after a failure.
    #[error("integrator not initialised: call init() first")]
    NotInitialised,
}
