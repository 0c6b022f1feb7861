//! Winter's residual analysis for choosing a low-pass cut-off frequency.
//!
//! Winter, *Biomechanics and Motor Control of Human Movement*, 4th ed. (2009), §3.4.4.3: filter the
//! signal at a range of cut-offs `fc` and compute the residual
//!
//! ```text
//! R(fc) = sqrt( (1/N) Σ_i (x_i − x̂_i(fc))² )
//! ```
//!
//! If the signal were pure white noise, R(fc) would fall along a straight line from the noise rms
//! at fc = 0 towards zero at the Nyquist frequency. Above the signal's bandwidth the residual is
//! dominated by noise, so a straight line `R ≈ a + b·fc` fitted to the high-frequency part of the
//! curve extrapolates, at fc = 0, to the noise rms `a`. The chosen cut-off is where the residual
//! curve falls to `a`: there the signal distortion let through by the filter (below it) balances
//! the noise passed (above it).
//!
//! ## Choices made here (documented because the book leaves them to the reader)
//! * Filter: [`crate::lowpass_zero_lag`] with the given order (default 2, Winter's choice).
//! * Grid: `n_grid` cut-offs evenly spaced on `[f_min, f_max]`; defaults `f_min = fs/500`,
//!   `f_max = 0.4·fs` (80 % of Nyquist, where the bilinear warping is still mild).
//! * High-frequency (noise-dominated) range: the grid points with `fc ≥ fit_from·f_max`;
//!   default `fit_from = 0.5`, i.e. the fit uses `[0.2·fs, 0.4·fs]` — the upper half of the grid,
//!   well above typical human-movement bandwidths (≲ 10 Hz at 100–200 Hz sampling) and below the
//!   part near Nyquist. Callers with a faster signal relative to `fs` should raise `fit_from`.
//!   The line is an ordinary least-squares fit of R against fc over those points.
//! * Chosen cut-off: the lowest grid frequency at which R has fallen to the intercept `a`
//!   (R(fc_i) ≤ a), refined by linear interpolation between that grid point and the one before.

use crate::error::{check_finite, SignalError};
use crate::filt::SosFiltFilt;

/// Options of [`residual_analysis`]. `Default` gives the documented defaults for the given `fs`
/// when the fields are left `None`.
#[derive(Clone, Debug, PartialEq)]
pub struct ResidualOptions {
    /// Butterworth order of each pass (default 2).
    pub order: usize,
    /// Lowest cut-off of the grid (Hz); default `fs/500`.
    pub f_min_hz: Option<f64>,
    /// Highest cut-off of the grid (Hz); default `0.4·fs`. Must be below fs/2.
    pub f_max_hz: Option<f64>,
    /// Number of grid points (≥ 10; default 200).
    pub n_grid: usize,
    /// The line is fitted to grid points with `fc ≥ fit_from · f_max` (0 < fit_from < 1; default 0.5).
    pub fit_from: f64,
}

impl Default for ResidualOptions {
    fn default() -> Self {
        Self {
            order: 2,
            f_min_hz: None,
            f_max_hz: None,
            n_grid: 200,
            fit_from: 0.5,
        }
    }
}

/// Result of [`residual_analysis`]: the whole curve (for plotting) and the choice.
#[derive(Clone, Debug, PartialEq)]
pub struct ResidualAnalysis {
    /// Cut-off grid (Hz), increasing.
    pub cutoffs_hz: Vec<f64>,
    /// Residual R at each cut-off (unit of the signal).
    pub residuals: Vec<f64>,
    /// Frequency range (Hz) of the grid points used for the straight-line fit.
    pub fit_range_hz: (f64, f64),
    /// Intercept `a` of the fitted line at fc = 0: estimate of the noise rms (unit of the signal).
    pub intercept: f64,
    /// Slope `b` of the fitted line (unit of the signal per Hz).
    pub slope: f64,
    /// Chosen cut-off (Hz): where the residual curve falls to `intercept`.
    pub cutoff_hz: f64,
}

/// Runs Winter's residual analysis on `x` sampled at `fs_hz` (see the module docs for every rule).
///
/// # Errors
/// Invalid options, non-finite samples, a signal too short for the filter's padding, or a curve
/// that never falls to the intercept on the grid (no cut-off can be chosen; widen the grid).
pub fn residual_analysis(
    x: &[f64],
    fs_hz: f64,
    opts: &ResidualOptions,
) -> Result<ResidualAnalysis, SignalError> {
    if !(fs_hz.is_finite() && fs_hz > 0.0) {
        return Err(SignalError::InvalidSamplingRate { fs_hz });
    }
    check_finite("signal", x)?;
    let f_min = opts.f_min_hz.unwrap_or(fs_hz / 500.0);
    let f_max = opts.f_max_hz.unwrap_or(0.4 * fs_hz);
    if !(f_min.is_finite() && f_min > 0.0 && f_max > f_min) {
        return Err(SignalError::InvalidParameter {
            name: "f_min_hz/f_max_hz",
            value: format!("{f_min}/{f_max}"),
            expected: "0 < f_min < f_max < fs/2",
        });
    }
    if opts.n_grid < 10 {
        return Err(SignalError::InvalidParameter {
            name: "n_grid",
            value: opts.n_grid.to_string(),
            expected: "at least 10",
        });
    }
    if !(opts.fit_from > 0.0 && opts.fit_from < 1.0) {
        return Err(SignalError::InvalidParameter {
            name: "fit_from",
            value: opts.fit_from.to_string(),
            expected: "0 < fit_from < 1",
        });
    }
    let n = opts.n_grid;
    let cutoffs: Vec<f64> = (0..n)
        .map(|i| f_min + (f_max - f_min) * i as f64 / (n - 1) as f64)
        .collect();
    let mut residuals = Vec::with_capacity(n);
    let mut y = vec![0.0; x.len()];
    for &fc in &cutoffs {
        let mut f = SosFiltFilt::butter_lowpass(opts.order, fc, fs_hz)?;
        f.apply(x, &mut y)?;
        let ss: f64 = x.iter().zip(&y).map(|(a, b)| (a - b) * (a - b)).sum();
        residuals.push((ss / x.len() as f64).sqrt());
    }
    let lo = opts.fit_from * f_max;
    let idx: Vec<usize> = (0..n).filter(|&i| cutoffs[i] >= lo).collect();
    if idx.len() < 2 {
        return Err(SignalError::InvalidParameter {
            name: "fit_from",
            value: opts.fit_from.to_string(),
            expected: "a value leaving at least 2 grid points in the fit range",
        });
    }
    let m = idx.len() as f64;
    let mf = idx.iter().map(|&i| cutoffs[i]).sum::<f64>() / m;
    let mr = idx.iter().map(|&i| residuals[i]).sum::<f64>() / m;
    let sff: f64 = idx.iter().map(|&i| (cutoffs[i] - mf).powi(2)).sum();
    let sfr: f64 = idx
        .iter()
        .map(|&i| (cutoffs[i] - mf) * (residuals[i] - mr))
        .sum();
    let slope = sfr / sff;
    let intercept = mr - slope * mf;
    let k =
        residuals
            .iter()
            .position(|&r| r <= intercept)
            .ok_or(SignalError::InvalidParameter {
                name: "cut-off grid",
                value: format!("[{f_min}, {f_max}] Hz"),
                expected: "a grid on which the residual falls to the fitted intercept (widen it)",
            })?;
    let cutoff_hz = if k == 0 {
        cutoffs[0]
    } else {
        let (r0, r1) = (residuals[k - 1], residuals[k]);
        let w = if r0 != r1 {
            (r0 - intercept) / (r0 - r1)
        } else {
            1.0
        };
        cutoffs[k - 1] + w * (cutoffs[k] - cutoffs[k - 1])
    };
    Ok(ResidualAnalysis {
        fit_range_hz: (cutoffs[idx[0]], cutoffs[idx[idx.len() - 1]]),
        cutoffs_hz: cutoffs,
        residuals,
        intercept,
        slope,
        cutoff_hz,
    })
}
