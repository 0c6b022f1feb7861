//! Error type of the crate.

use thiserror::Error;

/// Everything that can go wrong in this crate. Every variant says what was expected and, where it
/// applies, at which sample index.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SignalError {
    /// Filter order outside the supported range.
    #[error("filter order {order} is not supported (expected 1..={max})")]
    InvalidOrder {
        /// Requested order.
        order: usize,
        /// Largest supported order.
        max: usize,
    },
    /// Sampling frequency not finite and positive.
    #[error("sampling frequency {fs_hz} Hz is not a finite positive number")]
    InvalidSamplingRate {
        /// Offending value (Hz).
        fs_hz: f64,
    },
    /// Cut-off not finite and positive.
    #[error("cut-off {cutoff_hz} Hz is not a finite positive number")]
    InvalidCutoff {
        /// Offending value (Hz).
        cutoff_hz: f64,
    },
    /// Cut-off at or above the Nyquist frequency.
    #[error("cut-off {cutoff_hz} Hz is not below the Nyquist frequency {nyquist_hz} Hz")]
    CutoffNotBelowNyquist {
        /// Requested cut-off (Hz).
        cutoff_hz: f64,
        /// fs/2 (Hz).
        nyquist_hz: f64,
    },
    /// Signal not longer than the edge padding needed by forward–backward filtering.
    #[error("signal of {len} samples is shorter than the filter's padding ({padlen} samples); it needs at least {} samples", padlen + 1)]
    TooShort {
        /// Number of samples given.
        len: usize,
        /// Padding length on each side (samples).
        padlen: usize,
    },
    /// A signal sample is NaN or infinite.
    #[error("{what}: non-finite sample {value} at index {index}")]
    NonFiniteSample {
        /// Which input (e.g. "signal", "t_src").
        what: &'static str,
        /// Sample index (0-based).
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// Filter coefficients are unusable.
    #[error("invalid filter coefficients: {0}")]
    InvalidCoefficients(String),
    /// Two inputs that must have equal length do not.
    #[error("length mismatch: {what} has {found} elements, expected {expected}")]
    LengthMismatch {
        /// What is being compared.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        found: usize,
    },
    /// An input is empty or too short for the operation.
    #[error("{what}: {found} samples given, at least {min} needed")]
    NotEnoughSamples {
        /// Which input.
        what: &'static str,
        /// Minimum required.
        min: usize,
        /// Number given.
        found: usize,
    },
    /// Time stamps not strictly increasing.
    #[error(
        "{what}: time stamps are not strictly increasing at index {index} ({prev} s then {next} s)"
    )]
    NonIncreasingTime {
        /// Which input.
        what: &'static str,
        /// Index of the offending (second) sample.
        index: usize,
        /// Previous time (s).
        prev: f64,
        /// Time at `index` (s).
        next: f64,
    },
    /// A requested time lies outside the source time range.
    #[error(
        "t_dst[{index}] = {t} s lies outside the source range [{lo}, {hi}] s (tolerance 1e-9 s)"
    )]
    OutOfRange {
        /// Index into `t_dst`.
        index: usize,
        /// Requested time (s).
        t: f64,
        /// First source time (s).
        lo: f64,
        /// Last source time (s).
        hi: f64,
    },
    /// A run of missing samples is longer than allowed, or touches an end of the signal.
    #[error("gap of {len} missing samples at indices {start}..={end} cannot be filled: {reason}")]
    GapNotFillable {
        /// First missing index.
        start: usize,
        /// Last missing index (inclusive).
        end: usize,
        /// Number of missing samples.
        len: usize,
        /// Why (too long / at the start / at the end).
        reason: String,
    },
    /// A numeric parameter is invalid.
    #[error("invalid parameter {name} = {value}: {expected}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Value given (formatted).
        value: String,
        /// What was expected.
        expected: &'static str,
    },
    /// A linear system that should be regular is singular.
    #[error("singular linear system while {0}")]
    Singular(&'static str),
}

/// Checks every sample is finite; reports the first that is not.
pub(crate) fn check_finite(what: &'static str, x: &[f64]) -> Result<(), SignalError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SignalError::NonFiniteSample {
            what,
            index,
            value: x[index],
        }),
        None => Ok(()),
    }
}
