//! Zero-lag forward–backward filtering, following `scipy.signal.sosfiltfilt` and
//! `scipy.signal.filtfilt` with their defaults (`padtype='odd'`, default `padlen`,
//! steady-state initial conditions from `sosfilt_zi` / `lfilter_zi`, Gustafsson's method not used).
//!
//! Algorithm (both variants):
//! 1. odd extension by `padlen` samples at each end: `2 x[0] - x[padlen..1]` before,
//!    `2 x[n-1] - x[n-2..n-1-padlen]` after;
//! 2. filter forward with initial state `zi · ext[0]` (the steady state of a step of height ext[0]);
//! 3. filter the reversed result backward with initial state `zi · y[last]`;
//! 4. reverse and drop the padding.
//!
//! The magnitude response of the combination is |H(e^{iω})|², the phase is zero. Each pass uses the
//! transposed direct form II (`lfilter` / `sosfilt`).

use crate::butter::butter_lowpass_sos;
use crate::error::{check_finite, SignalError};
use crate::linalg::solve_dense;

fn validate_sos(sos: &[[f64; 6]]) -> Result<(), SignalError> {
    if sos.is_empty() {
        return Err(SignalError::InvalidCoefficients(
            "no second-order sections given".into(),
        ));
    }
    for (i, s) in sos.iter().enumerate() {
        if let Some(j) = s.iter().position(|c| !c.is_finite()) {
            return Err(SignalError::InvalidCoefficients(format!(
                "sos[{i}][{j}] = {} is not finite",
                s[j]
            )));
        }
        if s[3] != 1.0 {
            return Err(SignalError::InvalidCoefficients(format!(
                "sos[{i}][3] (a0) = {} but must be 1 (sections must be normalised)",
                s[3]
            )));
        }
    }
    Ok(())
}

/// Default padding length used by [`sosfiltfilt`] for these sections (scipy's rule):
/// `3 · (2·n_sections + 1 − min(#{b2 = 0}, #{a2 = 0}))`.
pub fn sosfiltfilt_padlen(sos: &[[f64; 6]]) -> usize {
    let nb2 = sos.iter().filter(|s| s[2] == 0.0).count();
    let na2 = sos.iter().filter(|s| s[5] == 0.0).count();
    let ntaps = 2 * sos.len() + 1 - nb2.min(na2);
    3 * ntaps
}

/// Steady-state initial conditions of `lfilter(b, a, ·)` for a unit step, like
/// `scipy.signal.lfilter_zi(b, a)`: the state `zi` (length `max(len a, len b) − 1`) such that
/// filtering a constant 1 starting from `zi` gives the constant output `H(1)`.
///
/// Solves `(I − Aᵀ) zi = b[1:] − a[1:] b[0]` (companion matrix A of the normalised `a`).
///
/// # Errors
/// Empty or non-finite coefficients, `a[0] = 0` after stripping leading zeros, singular system
/// (a pole at z = 1).
pub fn lfilter_zi(b: &[f64], a: &[f64]) -> Result<Vec<f64>, SignalError> {
    if b.is_empty() || a.is_empty() {
        return Err(SignalError::InvalidCoefficients(
            "b and a must not be empty".into(),
        ));
    }
    if let Some(i) = b.iter().position(|c| !c.is_finite()) {
        return Err(SignalError::InvalidCoefficients(format!(
            "b[{i}] = {} is not finite",
            b[i]
        )));
    }
    if let Some(i) = a.iter().position(|c| !c.is_finite()) {
        return Err(SignalError::InvalidCoefficients(format!(
            "a[{i}] = {} is not finite",
            a[i]
        )));
    }
    let lead = a.iter().take_while(|c| **c == 0.0).count().min(a.len() - 1);
    let a = &a[lead..];
    if a[0] == 0.0 {
        return Err(SignalError::InvalidCoefficients(
            "all denominator coefficients are zero".into(),
        ));
    }
    let n = a.len().max(b.len());
    let mut an = vec![0.0; n];
    let mut bn = vec![0.0; n];
    for (i, c) in a.iter().enumerate() {
        an[i] = c / a[0];
    }
    for (i, c) in b.iter().enumerate() {
        bn[i] = c / a[0];
    }
    let m = n - 1;
    if m == 0 {
        return Ok(Vec::new());
    }
    // I - companion(a).T : first column a[1:], plus identity, -1 on the super-diagonal.
    let mut mat = vec![0.0; m * m];
    for r in 0..m {
        mat[r * m] += an[r + 1];
        mat[r * m + r] += 1.0;
        if r + 1 < m {
            mat[r * m + r + 1] -= 1.0;
        }
    }
    let mut rhs: Vec<f64> = (0..m).map(|i| bn[i + 1] - an[i + 1] * bn[0]).collect();
    solve_dense(&mut mat, &mut rhs, m).ok_or(SignalError::Singular(
        "computing lfilter_zi (the filter has a pole at z = 1)",
    ))?;
    Ok(rhs)
}

/// Steady-state initial conditions for a cascade of second-order sections, like
/// `scipy.signal.sosfilt_zi(sos)`: section s gets `lfilter_zi(b_s, a_s)` scaled by the DC gain of
/// the sections before it.
///
/// # Errors
/// As [`lfilter_zi`]; sections must have `a0 = 1`.
pub fn sosfilt_zi(sos: &[[f64; 6]]) -> Result<Vec<[f64; 2]>, SignalError> {
    validate_sos(sos)?;
    let mut out = Vec::with_capacity(sos.len());
    let mut scale = 1.0;
    for s in sos {
        let zi = lfilter_zi(&s[..3], &s[3..])?;
        out.push([scale * zi[0], scale * zi[1]]);
        scale *= (s[0] + s[1] + s[2]) / (s[3] + s[4] + s[5]);
    }
    Ok(out)
}

/// A reusable zero-lag SOS filter: designs the initial conditions once and keeps a scratch buffer,
/// so that repeated filtering (residual analysis, many markers) does not re-allocate.
#[derive(Clone, Debug)]
pub struct SosFiltFilt {
    sos: Vec<[f64; 6]>,
    zi: Vec<[f64; 2]>,
    state: Vec<[f64; 2]>,
    padlen: usize,
    ext: Vec<f64>,
}

impl SosFiltFilt {
    /// Prepares forward–backward filtering with these sections (`a0 = 1` each) and scipy's default
    /// padding ([`sosfiltfilt_padlen`]).
    ///
    /// # Errors
    /// Invalid sections or a pole at z = 1.
    pub fn new(sos: &[[f64; 6]]) -> Result<Self, SignalError> {
        let zi = sosfilt_zi(sos)?;
        Ok(Self {
            sos: sos.to_vec(),
            state: vec![[0.0; 2]; sos.len()],
            zi,
            padlen: sosfiltfilt_padlen(sos),
            ext: Vec::new(),
        })
    }

    /// Butterworth low-pass of the given order and cut-off (see [`butter_lowpass_sos`]).
    ///
    /// # Errors
    /// As [`butter_lowpass_sos`].
    pub fn butter_lowpass(order: usize, cutoff_hz: f64, fs_hz: f64) -> Result<Self, SignalError> {
        Self::new(&butter_lowpass_sos(order, cutoff_hz, fs_hz)?)
    }

    /// Edge padding (samples at each end); the signal must be longer than this.
    pub fn padlen(&self) -> usize {
        self.padlen
    }

    /// The sections.
    pub fn sos(&self) -> &[[f64; 6]] {
        &self.sos
    }

    /// Filters `x` forward and backward into `out` (same length as `x`).
    ///
    /// # Errors
    /// Length mismatch, signal not longer than [`Self::padlen`], non-finite sample (index given).
    pub fn apply(&mut self, x: &[f64], out: &mut [f64]) -> Result<(), SignalError> {
        if out.len() != x.len() {
            return Err(SignalError::LengthMismatch {
                what: "output buffer",
                expected: x.len(),
                found: out.len(),
            });
        }
        check_finite("signal", x)?;
        let edge = self.padlen;
        let n = x.len();
        if n <= edge {
            return Err(SignalError::TooShort {
                len: n,
                padlen: edge,
            });
        }
        odd_extend(x, edge, &mut self.ext);
        let x0 = self.ext[0];
        for (st, zi) in self.state.iter_mut().zip(&self.zi) {
            *st = [zi[0] * x0, zi[1] * x0];
        }
        sosfilt_inplace(&self.sos, &mut self.state, self.ext.iter_mut());
        let y0 = *self.ext.last().expect("non-empty");
        for (st, zi) in self.state.iter_mut().zip(&self.zi) {
            *st = [zi[0] * y0, zi[1] * y0];
        }
        sosfilt_inplace(&self.sos, &mut self.state, self.ext.iter_mut().rev());
        out.copy_from_slice(&self.ext[edge..edge + n]);
        Ok(())
    }
}

fn odd_extend(x: &[f64], edge: usize, ext: &mut Vec<f64>) {
    let n = x.len();
    ext.clear();
    ext.reserve(n + 2 * edge);
    let (first, last) = (x[0], x[n - 1]);
    ext.extend((0..edge).map(|j| 2.0 * first - x[edge - j]));
    ext.extend_from_slice(x);
    ext.extend((0..edge).map(|j| 2.0 * last - x[n - 2 - j]));
}

#[inline]
fn sosfilt_inplace<'a>(
    sos: &[[f64; 6]],
    state: &mut [[f64; 2]],
    data: impl Iterator<Item = &'a mut f64>,
) {
    for v in data {
        let mut xc = *v;
        for (s, z) in sos.iter().zip(state.iter_mut()) {
            let y = s[0] * xc + z[0];
            z[0] = s[1] * xc - s[4] * y + z[1];
            z[1] = s[2] * xc - s[5] * y;
            xc = y;
        }
        *v = xc;
    }
}

/// Zero-lag filtering with second-order sections, as `scipy.signal.sosfiltfilt(sos, x)` with its
/// defaults: odd extension by [`sosfiltfilt_padlen`] samples, initial states from
/// [`sosfilt_zi`]. Output has the length of `x`.
///
/// # Errors
/// Invalid sections (`a0 ≠ 1`, non-finite), signal not longer than the padding, non-finite sample.
pub fn sosfiltfilt(sos: &[[f64; 6]], x: &[f64]) -> Result<Vec<f64>, SignalError> {
    let mut f = SosFiltFilt::new(sos)?;
    let mut out = vec![0.0; x.len()];
    f.apply(x, &mut out)?;
    Ok(out)
}

/// Zero-lag filtering with a transfer function, as `scipy.signal.filtfilt(b, a, x)` with its
/// defaults: odd extension by `3 · max(len a, len b)` samples, initial state from [`lfilter_zi`],
/// both passes by the transposed direct form II normalised by `a[0]`.
///
/// # Errors
/// Empty/non-finite coefficients, `a[0] = 0`, signal not longer than the padding, non-finite sample.
pub fn filtfilt(b: &[f64], a: &[f64], x: &[f64]) -> Result<Vec<f64>, SignalError> {
    if b.is_empty() || a.is_empty() {
        return Err(SignalError::InvalidCoefficients(
            "b and a must not be empty".into(),
        ));
    }
    if a[0] == 0.0 {
        return Err(SignalError::InvalidCoefficients(
            "a[0] must not be zero".into(),
        ));
    }
    let zi = lfilter_zi(b, a)?;
    check_finite("signal", x)?;
    let edge = 3 * a.len().max(b.len());
    let n = x.len();
    if n <= edge {
        return Err(SignalError::TooShort {
            len: n,
            padlen: edge,
        });
    }
    let m = a.len().max(b.len());
    let mut an = vec![0.0; m];
    let mut bn = vec![0.0; m];
    for (i, c) in a.iter().enumerate() {
        an[i] = c / a[0];
    }
    for (i, c) in b.iter().enumerate() {
        bn[i] = c / a[0];
    }
    let mut ext = Vec::new();
    odd_extend(x, edge, &mut ext);
    let mut z = vec![0.0; m - 1];
    let x0 = ext[0];
    for (zs, zi) in z.iter_mut().zip(&zi) {
        *zs = zi * x0;
    }
    lfilter_inplace(&bn, &an, &mut z, ext.iter_mut());
    let y0 = *ext.last().expect("non-empty");
    for (zs, zi) in z.iter_mut().zip(&zi) {
        *zs = zi * y0;
    }
    lfilter_inplace(&bn, &an, &mut z, ext.iter_mut().rev());
    Ok(ext[edge..edge + n].to_vec())
}

fn lfilter_inplace<'a>(
    b: &[f64],
    a: &[f64],
    z: &mut [f64],
    data: impl Iterator<Item = &'a mut f64>,
) {
    let k = z.len();
    for v in data {
        let xc = *v;
        if k == 0 {
            *v = b[0] * xc;
            continue;
        }
        let y = b[0] * xc + z[0];
        for i in 0..k - 1 {
            z[i] = b[i + 1] * xc + z[i + 1] - a[i + 1] * y;
        }
        z[k - 1] = b[k] * xc - a[k] * y;
        *v = y;
    }
}

/// The project's zero-lag low-pass: an `order`-th order digital Butterworth low-pass with cut-off
/// `cutoff_hz` run forward and backward, i.e. what
/// `scipy.signal.filtfilt(*scipy.signal.butter(order, cutoff_hz, fs=fs_hz), x)` computes, but
/// evaluated with second-order sections ([`sosfiltfilt`]) so that it stays accurate at high
/// order or small `cutoff_hz / fs_hz` (both use the same padding, `3·(order+1)` samples).
///
/// Note on the cut-off: the double pass squares the magnitude response, so the −3 dB point of the
/// combination is *below* `cutoff_hz` (|H(fc)|² = 1/2, i.e. −6 dB at `cutoff_hz`). No correction
/// (Winter 2009, §3.4.4.2) is applied here; the caller decides.
///
/// `x` is in any unit, `fs_hz` and `cutoff_hz` in Hz.
///
/// # Errors
/// Invalid design (order, rates, cut-off not below fs/2), signal not longer than `3·(order+1)`
/// samples, non-finite sample (index given).
pub fn lowpass_zero_lag(
    x: &[f64],
    fs_hz: f64,
    cutoff_hz: f64,
    order: usize,
) -> Result<Vec<f64>, SignalError> {
    let sos = butter_lowpass_sos(order, cutoff_hz, fs_hz)?;
    sosfiltfilt(&sos, x)
}
