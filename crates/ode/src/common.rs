//! Pieces shared by both integrators: tolerances, error norm, statistics, initial step
//! selection, and step-size clamping.

use crate::error::{OdeError, RhsError};
use crate::system::OdeSystem;

/// Absolute tolerance: one value for all components or one per component.
///
/// Units are those of the state components (e.g. rad for angles, rad/s for rates), so for
/// mixed states a per-component tolerance is often appropriate.
#[derive(Debug, Clone, PartialEq)]
pub enum Tolerance {
    /// The same absolute tolerance for every component.
    Scalar(f64),
    /// One absolute tolerance per component (length n).
    PerComponent(Vec<f64>),
}

impl From<f64> for Tolerance {
    fn from(v: f64) -> Self {
        Tolerance::Scalar(v)
    }
}

impl From<Vec<f64>> for Tolerance {
    fn from(v: Vec<f64>) -> Self {
        Tolerance::PerComponent(v)
    }
}

impl Tolerance {
    /// Expands to a vector of length `n`, validating every entry (finite, ≥ 0).
    pub(crate) fn expand(&self, n: usize) -> Result<Vec<f64>, OdeError> {
        let v = match self {
            Tolerance::Scalar(a) => vec![*a; n],
            Tolerance::PerComponent(v) => {
                if v.len() != n {
                    return Err(OdeError::DimensionMismatch {
                        what: "atol".into(),
                        expected: n,
                        got: v.len(),
                    });
                }
                v.clone()
            }
        };
        for (i, a) in v.iter().enumerate() {
            if !(a.is_finite() && *a >= 0.0) {
                return Err(OdeError::InvalidOption {
                    name: format!("atol[{i}]"),
                    value: format!("{a}"),
                    expected: "a finite value >= 0".into(),
                });
            }
        }
        Ok(v)
    }
}

/// Counters of one integration (cumulative since the last `init`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub accepted_steps: usize,
    /// Rejected step attempts (error test failed, non-finite stage, or singular matrix).
    pub rejected_steps: usize,
    /// Calls of [`OdeSystem::rhs`], including those for initial step selection, finite-difference
    /// Jacobians and derivative refreshes after a state modification.
    pub rhs_evaluations: usize,
    /// Jacobian evaluations (analytic or finite-difference; stiff solver only).
    pub jacobian_evaluations: usize,
    /// LU decompositions of the iteration matrix (stiff solver only).
    pub lu_decompositions: usize,
}

/// Weighted RMS norm used by SciPy's `solve_ivp` and Hairer's codes:
/// ‖e‖ = sqrt( (1/n) Σ (e_i / sc_i)² ), sc_i = atol_i + rtol · max(|y_i|, |ŷ_i|).
#[inline]
pub(crate) fn rms_norm_err(err: &[f64], y: &[f64], y_new: &[f64], rtol: f64, atol: &[f64]) -> f64 {
    let n = err.len();
    if n == 0 {
        return 0.0;
    }
    let mut s = 0.0;
    for i in 0..n {
        let sc = atol[i] + rtol * y[i].abs().max(y_new[i].abs());
        let r = err[i] / sc;
        s += r * r;
    }
    (s / n as f64).sqrt()
}

/// Validates the scalar options common to both methods.
pub(crate) fn validate_common(
    rtol: f64,
    h0: Option<f64>,
    h_max: f64,
    max_steps: usize,
) -> Result<(), OdeError> {
    let min_rtol = 100.0 * f64::EPSILON;
    if !(rtol.is_finite() && rtol >= min_rtol) {
        return Err(OdeError::InvalidOption {
            name: "rtol".into(),
            value: format!("{rtol}"),
            expected: format!("a finite value >= 100*eps = {min_rtol:e}"),
        });
    }
    if let Some(h) = h0 {
        if !(h.is_finite() && h > 0.0) {
            return Err(OdeError::InvalidOption {
                name: "h0".into(),
                value: format!("{h}"),
                expected: "a finite step > 0 (s); the sign is taken from t_end - t0".into(),
            });
        }
    }
    if h_max.is_nan() || h_max <= 0.0 {
        return Err(OdeError::InvalidOption {
            name: "h_max".into(),
            value: format!("{h_max}"),
            expected: "a value > 0 (f64::INFINITY for no limit)".into(),
        });
    }
    if max_steps == 0 {
        return Err(OdeError::InvalidOption {
            name: "max_steps".into(),
            value: "0".into(),
            expected: "at least 1".into(),
        });
    }
    Ok(())
}

/// Validates t0, t_end and y0 for a system of dimension n.
pub(crate) fn validate_start(n: usize, t0: f64, y0: &[f64], t_end: f64) -> Result<(), OdeError> {
    if y0.len() != n {
        return Err(OdeError::DimensionMismatch {
            what: "y0".into(),
            expected: n,
            got: y0.len(),
        });
    }
    for (name, v) in [("t0", t0), ("t_end", t_end)] {
        if !v.is_finite() {
            return Err(OdeError::InvalidOption {
                name: name.into(),
                value: format!("{v}"),
                expected: "a finite time".into(),
            });
        }
    }
    check_finite("y0", t0, y0)
}

/// Returns an error naming the first non-finite component of `v`.
pub(crate) fn check_finite(what: &str, t: f64, v: &[f64]) -> Result<(), OdeError> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(OdeError::NonFinite {
            what: what.into(),
            t,
            component: i,
            value: v[i],
        }),
    }
}

/// Calls `sys.rhs` and wraps its error with context.
#[inline]
pub(crate) fn call_rhs<S: OdeSystem>(
    sys: &mut S,
    t: f64,
    y: &[f64],
    dy: &mut [f64],
    stats: &mut Stats,
    context: impl FnOnce() -> String,
) -> Result<(), OdeError> {
    stats.rhs_evaluations += 1;
    sys.rhs(t, y, dy).map_err(|source: RhsError| OdeError::Rhs {
        t,
        context: context(),
        source,
    })
}

/// The next representable number after `t` in direction `dir` (±1).
pub(crate) fn next_toward(t: f64, dir: f64) -> f64 {
    if t == 0.0 {
        return f64::from_bits(1) * dir;
    }
    let b = t.to_bits();
    // Moving away from zero increments the magnitude bits.
    let away = (t > 0.0) == (dir > 0.0);
    f64::from_bits(if away { b + 1 } else { b - 1 })
}

/// Smallest admissible step at t: 10 ulp, as in SciPy's `RK45._step_impl`.
pub(crate) fn min_step(t: f64, dir: f64) -> f64 {
    10.0 * (next_toward(t, dir) - t).abs()
}

/// Initial step size selection of Hairer, Nørsett & Wanner (1993, Sec. II.4, p. 169), in the
/// exact form of SciPy's `select_initial_step` (scipy/integrate/_ivp/common.py).
///
/// `f0` is f(t0, y0); `order` is the order of the error estimator (4 for DOPRI5, 3 for RODAS4);
/// `tmp_y`, `tmp_f` are scratch vectors of length n. Uses one evaluation of `rhs`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn select_initial_step<S: OdeSystem>(
    sys: &mut S,
    t0: f64,
    y0: &[f64],
    f0: &[f64],
    t_bound: f64,
    h_max: f64,
    dir: f64,
    order: f64,
    rtol: f64,
    atol: &[f64],
    tmp_y: &mut [f64],
    tmp_f: &mut [f64],
    stats: &mut Stats,
) -> Result<f64, OdeError> {
    let n = y0.len();
    if n == 0 {
        return Ok(f64::INFINITY);
    }
    let interval = (t_bound - t0).abs();
    if interval == 0.0 {
        return Ok(0.0);
    }
    let rms = |f: &dyn Fn(usize) -> f64| -> f64 {
        let mut s = 0.0;
        for i in 0..n {
            let v = f(i);
            s += v * v;
        }
        (s / n as f64).sqrt()
    };
    let scale = |i: usize| atol[i] + y0[i].abs() * rtol;
    let d0 = rms(&|i| y0[i] / scale(i));
    let d1 = rms(&|i| f0[i] / scale(i));
    let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h0 = h0.min(interval);
    for i in 0..n {
        tmp_y[i] = y0[i] + h0 * dir * f0[i];
    }
    let t1 = t0 + h0 * dir;
    call_rhs(sys, t1, tmp_y, tmp_f, stats, || {
        "initial step selection".into()
    })?;
    let d2 = if tmp_f.iter().all(|v| v.is_finite()) {
        rms(&|i| (tmp_f[i] - f0[i]) / scale(i)) / h0
    } else {
        f64::INFINITY
    };
    let h1 = if !d2.is_finite() {
        // f is not finite after the trial Euler step: start very cautiously.
        h0 * 1e-3
    } else if d1 <= 1e-15 && d2 <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(1.0 / (order + 1.0))
    };
    Ok((100.0 * h0).min(h1).min(interval).min(h_max))
}

/// An [`OdeError::InvalidOption`] for option `name` with value `v`.
pub(crate) fn bad_option(name: &str, v: f64, expected: &str) -> OdeError {
    OdeError::InvalidOption {
        name: name.into(),
        value: format!("{v}"),
        expected: expected.into(),
    }
}

/// Validates the options common to both methods: the scalar ones of [`validate_common`] and
/// the step-size controller's safety factor ∈ (0, 1], fac_min ∈ (0, 1), finite fac_max > 1.
pub(crate) fn validate_controller(
    rtol: f64,
    h0: Option<f64>,
    h_max: f64,
    max_steps: usize,
    safety: f64,
    fac_min: f64,
    fac_max: f64,
) -> Result<(), OdeError> {
    validate_common(rtol, h0, h_max, max_steps)?;
    if !(safety > 0.0 && safety <= 1.0) {
        return Err(bad_option("safety", safety, "a value in (0, 1]"));
    }
    if !(fac_min > 0.0 && fac_min < 1.0) {
        return Err(bad_option("fac_min", fac_min, "a value in (0, 1)"));
    }
    if !(fac_max > 1.0 && fac_max.is_finite()) {
        return Err(bad_option("fac_max", fac_max, "a finite value > 1"));
    }
    Ok(())
}
