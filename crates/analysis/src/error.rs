//! The library's one error type: a kind (what went wrong, for programs) and a message (what a
//! person reads: it names the file, the line or frame, the marker or column, and what was
//! expected). Context added on the way up is prepended, `"context: cause"`.

use std::fmt;

/// What kind of failure an [`Error`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorKind {
    /// The study (its keys, values or combination) is wrong; nothing was read or run.
    Study,
    /// An input file is missing, unreadable or not what it should be.
    Input,
    /// A plausibility check refused the data or the result (see the message).
    Check,
    /// The analysis itself could not be carried out (too few frames, a singular system, …).
    Analysis,
    /// Writing the outputs failed; nothing was left in the output folder.
    Output,
}

/// An error of the analysis library.
#[derive(Debug, Clone, PartialEq)]
pub struct Error {
    /// Kind.
    pub kind: ErrorKind,
    message: String,
}

impl Error {
    /// An error of `kind` with `message`.
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        Self { kind, message: message.into() }
    }
    /// An analysis error (the default of [`bail!`](crate::bail) and [`err!`](crate::err)).
    pub fn msg(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::Analysis, message)
    }
    /// A study error.
    pub fn study(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::Study, message)
    }
    /// An input error.
    pub fn input(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::Input, message)
    }
    /// A plausibility-check error.
    pub fn check(message: impl Into<String>) -> Self {
        Self::new(ErrorKind::Check, message)
    }
    /// The message.
    pub fn message(&self) -> &str {
        &self.message
    }
    /// The same error with `context` in front (`"context: message"`), kind kept.
    pub fn context(self, context: impl fmt::Display) -> Self {
        Self { kind: self.kind, message: format!("{context}: {}", self.message) }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Error {}

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

macro_rules! from_error {
    ($($t:ty => $kind:ident),* $(,)?) => {$(
        impl From<$t> for Error {
            fn from(e: $t) -> Self {
                Error::new(ErrorKind::$kind, e.to_string())
            }
        }
    )*};
}

from_error! {
    myodyn_mocap::MocapError => Input,
    myodyn_osim::OsimError => Input,
    myodyn_natural3d::Natural3dError => Analysis,
    myodyn_report::ReportError => Output,
    myodyn_model::ModelError => Study,
    myodyn_muscle::MuscleError => Analysis,
    myodyn_dynamics::planar::DynamicsError => Analysis,
    myodyn_signal::SignalError => Analysis,
    myodyn_kinematics::KinError => Analysis,
    std::io::Error => Input,
    serde_json::Error => Output,
    std::fmt::Error => Output,
}

/// Context for results and options, like `anyhow::Context`: the message of the cause is kept
/// after the context.
pub trait Context<T> {
    /// Prepend `context` to the error.
    fn context<C: fmt::Display>(self, context: C) -> Result<T>;
    /// Prepend the context that `f` makes (only on error).
    fn with_context<C: fmt::Display, F: FnOnce() -> C>(self, f: F) -> Result<T>;
}

impl<T, E: Into<Error>> Context<T> for std::result::Result<T, E> {
    fn context<C: fmt::Display>(self, context: C) -> Result<T> {
        self.map_err(|e| e.into().context(context))
    }
    fn with_context<C: fmt::Display, F: FnOnce() -> C>(self, f: F) -> Result<T> {
        self.map_err(|e| e.into().context(f()))
    }
}

impl<T> Context<T> for Option<T> {
    fn context<C: fmt::Display>(self, context: C) -> Result<T> {
        self.ok_or_else(|| Error::msg(context.to_string()))
    }
    fn with_context<C: fmt::Display, F: FnOnce() -> C>(self, f: F) -> Result<T> {
        self.ok_or_else(|| Error::msg(f().to_string()))
    }
}

/// An [`Error`] from a format string (kind `Analysis`, or the kind given first:
/// `err!(Study, "…")`).
#[macro_export]
macro_rules! err {
    (Study, $($arg:tt)*) => { $crate::Error::study(format!($($arg)*)) };
    (Input, $($arg:tt)*) => { $crate::Error::input(format!($($arg)*)) };
    (Check, $($arg:tt)*) => { $crate::Error::check(format!($($arg)*)) };
    ($($arg:tt)*) => { $crate::Error::msg(format!($($arg)*)) };
}

/// Return an [`Error`] from a format string (see [`err!`](crate::err)).
#[macro_export]
macro_rules! bail {
    ($($arg:tt)*) => { return Err($crate::err!($($arg)*)) };
}
