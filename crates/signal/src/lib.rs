//! # myodyn-signal
//!
//! Signal processing for motion-capture and force-plate data:
//!
//! * [`butter_lowpass_sos`] / [`butter_lowpass_ba`]: digital Butterworth low-pass design, computing
//!   what `scipy.signal.butter(order, fc, fs=fs, output='sos' | 'ba')` computes (analog prototype,
//!   frequency pre-warping, bilinear transform, `zpk2sos` with `pairing='nearest'`).
//! * [`sosfiltfilt`], [`filtfilt`], [`lowpass_zero_lag`]: zero-lag (forward–backward) filtering with
//!   odd extension and steady-state initial conditions, like `scipy.signal.sosfiltfilt` / `filtfilt`.
//! * [`residual_analysis`]: Winter's residual analysis for choosing a cut-off frequency
//!   (Winter, *Biomechanics and Motor Control of Human Movement*, 4th ed. 2009, §3.4.4.3).
//! * [`derivative`], [`second_derivative`]: 3- and 5-point finite differences.
//! * [`fill_gaps_spline`], [`resample_linear`], [`resample_cubic`], [`CubicSpline`]: gap filling and
//!   resampling by linear or natural cubic spline interpolation.
//!
//! Units: sampling rates and cut-offs in Hz, times and sampling intervals in seconds; signals are in
//! whatever unit the caller uses (derivatives are in that unit per second, per second squared).
#![warn(missing_docs)]

mod butter;
mod diff;
mod error;
mod filt;
mod interp;
mod linalg;
mod residual;

pub use butter::{butter_lowpass_ba, butter_lowpass_sos, butter_lowpass_zpk, DigitalZpk};
pub use diff::{derivative, second_derivative, DiffScheme};
pub use error::SignalError;
pub use filt::{
    filtfilt, lfilter_zi, lowpass_zero_lag, sosfilt_zi, sosfiltfilt, sosfiltfilt_padlen,
    SosFiltFilt,
};
pub use interp::{fill_gaps_spline, resample_cubic, resample_linear, CubicSpline, GapFill};
pub use residual::{residual_analysis, ResidualAnalysis, ResidualOptions};
