//! Gait analysis on in-memory data: events, cycles, 0–100 % normalisation, the clinical sign
//! conventions and spatiotemporal parameters.
//!
//! - [`events`]: foot strike / foot off from the C3D's own events, from per-foot vertical force
//!   (threshold with hysteresis), or from marker kinematics (Zeni et al. 2008); `events.csv`.
//! - [`cycles`]: foot strike to next foot strike of the same side, every quantity resampled to
//!   0–100 % in 101 points, mean ± SD over cycles; `gait_cycles.csv`, `gait_cycles_mean.csv`.
//! - [`convention`]: planar project convention → Plug-in Gait clinical convention (degrees,
//!   flexion / dorsiflexion positive, internal extensor / plantarflexor moments per kg, powers
//!   per kg, reactions per body weight), with the pinned column names.
//! - [`spatiotemporal`]: speed, cadence, stride / step length, step width, stance, swing and
//!   double support per side and cycle; `spatiotemporal.csv`.
//!
//! Times are the C3D's own: t = (frame − 1) / rate with the file's absolute frame numbers (what
//! `myodyn_mocap`'s `MarkerSet::time` holds), so that they equal the file's event times.
//! Nothing here reads a file; the writers return CSV text.
#![warn(missing_docs)]

pub mod convention;
pub mod cycles;
pub mod events;
pub mod spatiotemporal;

use std::fmt;

/// Errors of the gait functions; they name the input, the index or time, and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GaitError {
    /// An input that is malformed (lengths differ, time not increasing, unknown name, ...).
    #[error("{input}: {message}")]
    Input {
        /// Which input (e.g. `"left heel x"`, `"event 3"`, `"source"`).
        input: String,
        /// What is wrong and what was expected.
        message: String,
    },
}

impl GaitError {
    pub(crate) fn input(input: impl Into<String>, message: impl Into<String>) -> Self {
        GaitError::Input {
            input: input.into(),
            message: message.into(),
        }
    }
}

/// Body side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Side {
    /// Left.
    Left,
    /// Right.
    Right,
}

impl Side {
    /// `"left"` / `"right"` (as written in the CSV files).
    pub fn as_str(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }
    /// The other side.
    pub fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }
    /// Both sides, left first.
    pub const BOTH: [Side; 2] = [Side::Left, Side::Right];
}

impl fmt::Display for Side {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Check that `time` is finite and strictly increasing and that `values` has its length.
pub(crate) fn check_series(name: &str, time: &[f64], values_len: usize) -> Result<(), GaitError> {
    if values_len != time.len() {
        return Err(GaitError::input(
            name,
            format!("has {values_len} samples, the time column {}", time.len()),
        ));
    }
    check_time(name, time)
}

pub(crate) fn check_time(name: &str, time: &[f64]) -> Result<(), GaitError> {
    for (i, w) in time.windows(2).enumerate() {
        if !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]) {
            return Err(GaitError::input(
                name,
                format!(
                    "time must be finite and strictly increasing; sample {} is {} after {}",
                    i + 1,
                    w[1],
                    w[0]
                ),
            ));
        }
    }
    if time.len() == 1 && !time[0].is_finite() {
        return Err(GaitError::input(name, "time sample 0 is not finite"));
    }
    Ok(())
}

/// CSV number: shortest round-trip form, `NaN` for NaN, and never `-0`.
pub(crate) fn num(v: f64) -> String {
    if v == 0.0 {
        "0".to_string()
    } else {
        format!("{v}")
    }
}
