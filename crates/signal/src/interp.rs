//! Interpolation: linear and natural cubic spline resampling, and gap filling.

use crate::error::{check_finite, SignalError};
use crate::linalg::solve_tridiagonal;

/// Tolerance (s) by which a destination time may leave the source range and still be accepted
/// (it is then clamped to the range).
pub const TIME_TOLERANCE_S: f64 = 1e-9;

fn check_times(what: &'static str, t: &[f64]) -> Result<(), SignalError> {
    check_finite(what, t)?;
    for i in 1..t.len() {
        if !(t[i] > t[i - 1]) {
            return Err(SignalError::NonIncreasingTime {
                what,
                index: i,
                prev: t[i - 1],
                next: t[i],
            });
        }
    }
    Ok(())
}

fn check_source(t_src: &[f64], x: &[f64], min: usize) -> Result<(), SignalError> {
    if x.len() != t_src.len() {
        return Err(SignalError::LengthMismatch {
            what: "x (vs t_src)",
            expected: t_src.len(),
            found: x.len(),
        });
    }
    if t_src.len() < min {
        return Err(SignalError::NotEnoughSamples {
            what: "t_src",
            min,
            found: t_src.len(),
        });
    }
    check_times("t_src", t_src)?;
    check_finite("x", x)
}

/// Validates `t_dst` against the source range; returns each time clamped into the range.
fn clamp_dst(t_src: &[f64], t_dst: &[f64]) -> Result<(), SignalError> {
    let (lo, hi) = (t_src[0], t_src[t_src.len() - 1]);
    for (index, &t) in t_dst.iter().enumerate() {
        if !t.is_finite() {
            return Err(SignalError::NonFiniteSample {
                what: "t_dst",
                index,
                value: t,
            });
        }
        if t < lo - TIME_TOLERANCE_S || t > hi + TIME_TOLERANCE_S {
            return Err(SignalError::OutOfRange { index, t, lo, hi });
        }
    }
    Ok(())
}

/// Index `i` of the interval `[t[i], t[i+1]]` containing `t` (clamped to the valid intervals).
#[inline]
fn interval(t_src: &[f64], t: f64) -> usize {
    let n = t_src.len();
    let k = t_src.partition_point(|&s| s <= t);
    k.saturating_sub(1).min(n - 2)
}

/// Linear interpolation of the samples `(t_src[i], x[i])` at the times `t_dst` (s). `t_src` must be
/// strictly increasing; `t_dst` may be in any order. Times within 1e-9 s outside
/// `[t_src[0], t_src[last]]` are clamped to the range.
///
/// # Errors
/// Length mismatch, empty source, non-increasing or non-finite times, non-finite sample, a
/// destination time further than 1e-9 s outside the source range (its index is named).
pub fn resample_linear(t_src: &[f64], x: &[f64], t_dst: &[f64]) -> Result<Vec<f64>, SignalError> {
    check_source(t_src, x, 1)?;
    clamp_dst(t_src, t_dst)?;
    if t_src.len() == 1 {
        return Ok(vec![x[0]; t_dst.len()]);
    }
    let (lo, hi) = (t_src[0], t_src[t_src.len() - 1]);
    Ok(t_dst
        .iter()
        .map(|&t| {
            let t = t.clamp(lo, hi);
            let i = interval(t_src, t);
            let w = (t - t_src[i]) / (t_src[i + 1] - t_src[i]);
            x[i] + w * (x[i + 1] - x[i])
        })
        .collect())
}

/// Natural cubic spline through `(t[i], y[i])`: piecewise cubic, C² continuous, with zero second
/// derivative at both ends (de Boor, *A Practical Guide to Splines*, ch. IV; the same spline as
/// `scipy.interpolate.CubicSpline(t, y, bc_type='natural')`).
#[derive(Clone, Debug)]
pub struct CubicSpline {
    t: Vec<f64>,
    y: Vec<f64>,
    /// Second derivatives at the knots.
    m: Vec<f64>,
}

impl CubicSpline {
    /// Fits the spline; `t` strictly increasing, at least 2 knots (2 knots give the straight line).
    ///
    /// # Errors
    /// Length mismatch, fewer than 2 knots, non-increasing or non-finite knots, non-finite values.
    pub fn natural(t: &[f64], y: &[f64]) -> Result<Self, SignalError> {
        check_source(t, y, 2)?;
        let n = t.len();
        let mut m = vec![0.0; n];
        if n > 2 {
            let k = n - 2;
            let mut sub = vec![0.0; k];
            let mut diag = vec![0.0; k];
            let mut sup = vec![0.0; k];
            let mut scratch = vec![0.0; k];
            for j in 0..k {
                let i = j + 1;
                let h0 = t[i] - t[i - 1];
                let h1 = t[i + 1] - t[i];
                sub[j] = h0;
                diag[j] = 2.0 * (h0 + h1);
                sup[j] = h1;
                m[i] = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
            }
            solve_tridiagonal(&sub, &diag, &sup, &mut m[1..n - 1], &mut scratch);
        }
        Ok(Self {
            t: t.to_vec(),
            y: y.to_vec(),
            m,
        })
    }

    /// Knot range `(t_first, t_last)`.
    pub fn range(&self) -> (f64, f64) {
        (self.t[0], self.t[self.t.len() - 1])
    }

    /// Value at `t` (outside the knot range the end cubic pieces are extended).
    pub fn eval(&self, t: f64) -> f64 {
        let i = interval(&self.t, t);
        let h = self.t[i + 1] - self.t[i];
        let a = (self.t[i + 1] - t) / h;
        let b = 1.0 - a;
        a * self.y[i]
            + b * self.y[i + 1]
            + ((a * a * a - a) * self.m[i] + (b * b * b - b) * self.m[i + 1]) * h * h / 6.0
    }

    /// First derivative at `t` (unit of y per unit of t).
    pub fn eval_derivative(&self, t: f64) -> f64 {
        let i = interval(&self.t, t);
        let h = self.t[i + 1] - self.t[i];
        let a = (self.t[i + 1] - t) / h;
        let b = 1.0 - a;
        (self.y[i + 1] - self.y[i]) / h - (3.0 * a * a - 1.0) / 6.0 * h * self.m[i]
            + (3.0 * b * b - 1.0) / 6.0 * h * self.m[i + 1]
    }
}

/// Natural cubic spline interpolation of `(t_src, x)` at `t_dst` (s); range rules as
/// [`resample_linear`]. Needs at least 2 source samples.
///
/// # Errors
/// As [`resample_linear`], and fewer than 2 source samples.
pub fn resample_cubic(t_src: &[f64], x: &[f64], t_dst: &[f64]) -> Result<Vec<f64>, SignalError> {
    let s = CubicSpline::natural(t_src, x)?;
    clamp_dst(t_src, t_dst)?;
    let (lo, hi) = s.range();
    Ok(t_dst.iter().map(|&t| s.eval(t.clamp(lo, hi))).collect())
}

/// Result of [`fill_gaps_spline`].
#[derive(Clone, Debug, PartialEq)]
pub struct GapFill {
    /// The signal with every gap filled (same length as the input).
    pub values: Vec<f64>,
    /// Filled runs as inclusive index ranges `(first, last)`.
    pub filled: Vec<(usize, usize)>,
}

/// Fills runs of NaN samples of a uniformly sampled signal by a natural cubic spline through all
/// valid samples (abscissa = sample index). Runs of at most `max_gap` samples are filled; the
/// valid samples are returned unchanged.
///
/// # Errors
/// A run longer than `max_gap`, or a run touching the first or last sample (that would be
/// extrapolation), gives [`SignalError::GapNotFillable`] naming the first and last index of the
/// run; infinite samples are rejected; fewer than 2 valid samples.
pub fn fill_gaps_spline(x: &[f64], max_gap: usize) -> Result<GapFill, SignalError> {
    if let Some(index) = x.iter().position(|v| v.is_infinite()) {
        return Err(SignalError::NonFiniteSample {
            what: "signal (infinite, not a gap)",
            index,
            value: x[index],
        });
    }
    let n = x.len();
    let mut runs = Vec::new();
    let mut i = 0;
    while i < n {
        if x[i].is_nan() {
            let start = i;
            while i < n && x[i].is_nan() {
                i += 1;
            }
            runs.push((start, i - 1));
        } else {
            i += 1;
        }
    }
    for &(start, end) in &runs {
        let len = end - start + 1;
        let reason = if start == 0 {
            Some("it starts at the first sample (no valid sample before it)".to_string())
        } else if end == n - 1 {
            Some("it ends at the last sample (no valid sample after it)".to_string())
        } else if len > max_gap {
            Some(format!("longer than the maximum gap of {max_gap} samples"))
        } else {
            None
        };
        if let Some(reason) = reason {
            return Err(SignalError::GapNotFillable {
                start,
                end,
                len,
                reason,
            });
        }
    }
    if runs.is_empty() {
        return Ok(GapFill {
            values: x.to_vec(),
            filled: runs,
        });
    }
    let (t, y): (Vec<f64>, Vec<f64>) = x
        .iter()
        .enumerate()
        .filter(|(_, v)| !v.is_nan())
        .map(|(i, v)| (i as f64, *v))
        .unzip();
    let s = CubicSpline::natural(&t, &y)?;
    let mut values = x.to_vec();
    for &(start, end) in &runs {
        for (k, v) in values.iter_mut().enumerate().take(end + 1).skip(start) {
            *v = s.eval(k as f64);
        }
    }
    Ok(GapFill {
        values,
        filled: runs,
    })
}
