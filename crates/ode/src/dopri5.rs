//! Dormand–Prince 5(4) explicit Runge–Kutta method with adaptive steps and the 4th-order
//! continuous extension.
//!
//! References: J. R. Dormand, P. J. Prince, "A family of embedded Runge–Kutta formulae",
//! J. Comput. Appl. Math. 6 (1980) 19–26; E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary
//! Differential Equations I*, 2nd ed., Springer 1993, Sec. II.4–II.6 and the code DOPRI5
//! (dense output CONTD5, Shampine 1986); L. F. Shampine, "Some practical Runge–Kutta formulas",
//! Math. Comp. 46 (1986) 135–150. Step control, initial step and error norm follow SciPy's
//! `solve_ivp(method="RK45")` exactly, so that step sequences coincide.

use crate::common::{
    bad_option, call_rhs, check_finite, min_step, rms_norm_err, validate_controller, Stats,
    Tolerance,
};
use crate::driver::{drive, Solution, SolveConfig, Stepper};
use crate::error::OdeError;
use crate::stepcore::{core_accessors, StepCore};
use crate::system::OdeSystem;

/// Nodes c_i of the Dormand–Prince tableau.
const C: [f64; 6] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0];
/// Coupling coefficients a_ij (row i, j < i).
const A: [[f64; 5]; 6] = [
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
    ],
];
/// 5th-order weights b_i (the 7th stage has weight 0; FSAL).
const B: [f64; 6] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
];
/// Error weights e_i = b_i − b̂_i over the 7 stages (the difference to the 4th-order solution).
const E: [f64; 7] = [
    -71.0 / 57600.0,
    0.0,
    71.0 / 16695.0,
    -71.0 / 1920.0,
    17253.0 / 339200.0,
    -22.0 / 525.0,
    1.0 / 40.0,
];
/// Continuous extension: y(t_old + x h) = y_old + h Σ_j K_j Σ_k P[j][k] x^(k+1) (Shampine 1986;
/// the same polynomial as Hairer's CONTD5 and SciPy's `RK45` dense output).
const P: [[f64; 4]; 7] = [
    [
        1.0,
        -8048581381.0 / 2820520608.0,
        8663915743.0 / 2820520608.0,
        -12715105075.0 / 11282082432.0,
    ],
    [0.0, 0.0, 0.0, 0.0],
    [
        0.0,
        131558114200.0 / 32700410799.0,
        -68118460800.0 / 10900136933.0,
        87487479700.0 / 32700410799.0,
    ],
    [
        0.0,
        -1754552775.0 / 470086768.0,
        14199869525.0 / 1410260304.0,
        -10690763975.0 / 1880347072.0,
    ],
    [
        0.0,
        127303824393.0 / 49829197408.0,
        -318862633887.0 / 49829197408.0,
        701980252875.0 / 199316789632.0,
    ],
    [
        0.0,
        -282668133.0 / 205662961.0,
        2019193451.0 / 616988883.0,
        -1453857185.0 / 822651844.0,
    ],
    [
        0.0,
        40617522.0 / 29380423.0,
        -110615467.0 / 29380423.0,
        69997945.0 / 29380423.0,
    ],
];

/// Options of [`Dopri5`] / [`solve_dopri5`]. Defaults are SciPy's `solve_ivp` defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct Dopri5Options {
    /// Relative tolerance (dimensionless, ≥ 100 ε). Default 1e-3.
    pub rtol: f64,
    /// Absolute tolerance (units of the state). Default 1e-6.
    pub atol: Tolerance,
    /// Initial step magnitude (s). `None`: Hairer's / SciPy's automatic selection.
    pub h0: Option<f64>,
    /// Maximum step magnitude (s). Default ∞.
    pub h_max: f64,
    /// Maximum number of step attempts (accepted + rejected). Default 100 000.
    pub max_steps: usize,
    /// Safety factor of the step controller. Default 0.9.
    pub safety: f64,
    /// Smallest step-size ratio h_new/h after a rejection. Default 0.2.
    pub fac_min: f64,
    /// Largest step-size ratio h_new/h after an acceptance (1 right after a rejection).
    /// Default 10.
    pub fac_max: f64,
    /// PI-controller parameter β (Hairer's DOPRI5 uses 0.04). Default 0: the elementary
    /// controller h_new = h · safety · err^(−1/5) of SciPy. With β > 0:
    /// h_new = h · safety · err^(−(0.2 − 0.75β)) · err_prev^β (Hairer 1993, eq. II.4.13).
    pub beta: f64,
}

impl Default for Dopri5Options {
    fn default() -> Self {
        Dopri5Options {
            rtol: 1e-3,
            atol: Tolerance::Scalar(1e-6),
            h0: None,
            h_max: f64::INFINITY,
            max_steps: 100_000,
            safety: 0.9,
            fac_min: 0.2,
            fac_max: 10.0,
            beta: 0.0,
        }
    }
}

impl Dopri5Options {
    /// Options with the given tolerances and other fields at their defaults.
    pub fn with_tol(rtol: f64, atol: impl Into<Tolerance>) -> Self {
        Dopri5Options {
            rtol,
            atol: atol.into(),
            ..Default::default()
        }
    }

    fn validate(&self) -> Result<(), OdeError> {
        validate_controller(
            self.rtol,
            self.h0,
            self.h_max,
            self.max_steps,
            self.safety,
            self.fac_min,
            self.fac_max,
        )?;
        if !(0.0..=0.2).contains(&self.beta) {
            return Err(bad_option("beta", self.beta, "a value in [0, 0.2]"));
        }
        Ok(())
    }
}

/// Dormand–Prince 5(4) stepper. All work vectors are allocated in [`Dopri5::new`]; `step`
/// does not allocate.
///
/// ```
/// use myodyn_ode::{Dopri5, Dopri5Options, FnSystem, Stepper};
/// let mut sys = FnSystem::new(1, |_t: f64, y: &[f64], dy: &mut [f64]| { dy[0] = -y[0]; Ok(()) });
/// let mut st = Dopri5::new(1, Dopri5Options::with_tol(1e-8, 1e-10)).unwrap();
/// st.init(&mut sys, 0.0, &[1.0], 1.0).unwrap();
/// while !st.step(&mut sys).unwrap() {}
/// assert!((st.y()[0] - (-1.0f64).exp()).abs() < 1e-8);
/// ```
#[derive(Debug, Clone)]
pub struct Dopri5 {
    core: StepCore,
    opts: Dopri5Options,
    err_prev: f64,
    ytmp: Vec<f64>,
    err: Vec<f64>,
    k: Vec<f64>,
}

impl Dopri5 {
    /// Creates a stepper for dimension `n`, validating the options.
    pub fn new(n: usize, opts: Dopri5Options) -> Result<Self, OdeError> {
        opts.validate()?;
        let atol = opts.atol.expand(n)?;
        Ok(Dopri5 {
            core: StepCore::new(n, atol),
            opts,
            err_prev: 1e-4,
            ytmp: vec![0.0; n],
            err: vec![0.0; n],
            k: vec![0.0; 7 * n],
        })
    }

    /// Starts an integration from (t0, y0) towards t_end (either direction). Evaluates f(t0, y0)
    /// and, unless `h0` is given, selects the initial step (one more `rhs` call). Resets the
    /// statistics.
    pub fn init<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
    ) -> Result<(), OdeError> {
        self.err_prev = 1e-4;
        let o = &self.opts;
        self.core.init(
            sys,
            t0,
            y0,
            t_end,
            o.h0,
            o.h_max,
            4.0,
            o.rtol,
            &mut self.ytmp,
            None,
        )
    }

    /// The step size magnitude proposed for the next step (s).
    pub fn next_step_size(&self) -> f64 {
        self.core.h_abs
    }

    /// The derivative f(t, y) at the current point (the FSAL stage), length n.
    pub fn derivative(&self) -> &[f64] {
        &self.core.f
    }

    /// Computes the stages of a step of size h from (t, y) into `k`, `y_new`; returns the
    /// error norm (NaN/∞ if a stage was not finite).
    fn attempt<S: OdeSystem>(&mut self, sys: &mut S, h: f64) -> Result<f64, OdeError> {
        let c = &mut self.core;
        let n = c.n;
        let t = c.t;
        self.k[..n].copy_from_slice(&c.f);
        for s in 1..6 {
            let (done, rest) = self.k.split_at_mut(s * n);
            for i in 0..n {
                let mut acc = 0.0;
                for (j, a) in A[s][..s].iter().enumerate() {
                    acc += a * done[j * n + i];
                }
                self.ytmp[i] = c.y[i] + h * acc;
            }
            let steps = c.stats.accepted_steps;
            call_rhs(
                sys,
                t + C[s] * h,
                &self.ytmp,
                &mut rest[..n],
                &mut c.stats,
                || format!("stage {} of step {}", s + 1, steps + 1),
            )?;
        }
        for i in 0..n {
            let mut acc = 0.0;
            for (j, b) in B.iter().enumerate() {
                acc += b * self.k[j * n + i];
            }
            c.y_new[i] = c.y[i] + h * acc;
        }
        let steps = c.stats.accepted_steps;
        let (head, k7) = self.k.split_at_mut(6 * n);
        let _ = head;
        call_rhs(sys, t + h, &c.y_new, &mut k7[..n], &mut c.stats, || {
            format!("stage 7 (FSAL) of step {}", steps + 1)
        })?;
        for i in 0..n {
            let mut acc = 0.0;
            for (j, e) in E.iter().enumerate() {
                acc += e * self.k[j * n + i];
            }
            self.err[i] = h * acc;
        }
        let norm = rms_norm_err(&self.err, &c.y, &c.y_new, self.opts.rtol, &c.atol);
        if norm.is_finite() && c.y_new.iter().all(|v| v.is_finite()) {
            Ok(norm)
        } else {
            Ok(f64::INFINITY)
        }
    }
}

impl Stepper for Dopri5 {
    core_accessors!();

    fn step<S: OdeSystem>(&mut self, sys: &mut S) -> Result<bool, OdeError> {
        if let Some(done) = self.core.step_guard() {
            return done;
        }
        let o = &self.opts;
        let (safety, fac_min, fac_max, beta) = (o.safety, o.fac_min, o.fac_max, o.beta);
        let expo = 0.2 - 0.75 * beta;
        let t = self.core.t;
        let hmin = min_step(t, self.core.dir);
        let mut h_abs = if self.core.h_abs > self.opts.h_max {
            self.opts.h_max
        } else if self.core.h_abs < hmin {
            hmin
        } else {
            self.core.h_abs
        };
        let mut rejected = false;
        let mut nonfinite = false;
        loop {
            if nonfinite && h_abs < hmin {
                // Report the offending component rather than a bare step-size failure.
                let (what, v) = match self.k.iter().position(|v| !v.is_finite()) {
                    Some(p) => ("rhs (trial stage)", self.k[p]),
                    None => ("trial state", f64::NAN),
                };
                let comp = self
                    .k
                    .iter()
                    .position(|v| !v.is_finite())
                    .map_or(0, |p| p % self.core.n);
                return Err(OdeError::NonFinite {
                    what: what.into(),
                    t,
                    component: comp,
                    value: v,
                });
            }
            let (t_new, h) = self.core.trial(&mut h_abs, hmin, self.opts.max_steps)?;
            let err = self.attempt(sys, h)?;
            if err < 1.0 {
                let mut factor = if err == 0.0 {
                    fac_max
                } else {
                    (safety * err.powf(-expo) * self.err_prev.powf(beta)).min(fac_max)
                };
                if rejected {
                    factor = factor.min(1.0);
                }
                if beta > 0.0 {
                    self.err_prev = err.max(1e-4);
                }
                h_abs *= factor;
                let finished = self.core.accept(t_new, h, h_abs);
                self.core.f.copy_from_slice(&self.k[6 * self.core.n..]);
                return Ok(finished);
            }
            nonfinite = !err.is_finite();
            let f = if nonfinite {
                fac_min
            } else {
                (safety * err.powf(-expo)).max(fac_min)
            };
            h_abs *= f;
            rejected = true;
            self.core.stats.rejected_steps += 1;
        }
    }

    fn dense_eval(&self, t: f64, out: &mut [f64]) {
        let c = &self.core;
        if c.dense_is_constant() {
            out.copy_from_slice(&c.y);
            return;
        }
        let n = c.n;
        let h = c.h_prev;
        let x = (t - c.t_old) / h;
        let xp = [x, x * x, x * x * x, x * x * x * x];
        let mut w = [0.0; 7];
        for (j, row) in P.iter().enumerate() {
            w[j] = h * (row[0] * xp[0] + row[1] * xp[1] + row[2] * xp[2] + row[3] * xp[3]);
        }
        for (i, o) in out.iter_mut().enumerate() {
            let mut acc = 0.0;
            for (j, wj) in w.iter().enumerate() {
                acc += wj * self.k[j * n + i];
            }
            *o = c.y_old[i] + acc;
        }
    }

    fn dense_coefficients(&self, c: &mut [f64]) -> f64 {
        let core = &self.core;
        let n = core.n;
        c[..n].copy_from_slice(if core.has_step { &core.y_old } else { &core.y });
        for kk in 0..4 {
            for i in 0..n {
                let mut acc = 0.0;
                if core.has_step {
                    for (j, row) in P.iter().enumerate() {
                        acc += row[kk] * self.k[j * n + i];
                    }
                }
                c[(kk + 1) * n + i] = core.h_prev * acc;
            }
        }
        core.h_prev
    }

    fn set_state<S: OdeSystem>(&mut self, sys: &mut S, y_new: &[f64]) -> Result<(), OdeError> {
        let c = &mut self.core;
        c.replace_state(y_new)?;
        call_rhs(sys, c.t, &c.y, &mut c.f, &mut c.stats, || {
            "derivative refresh after set_state".into()
        })?;
        check_finite("rhs after set_state", c.t, &c.f)
    }
}

/// Integrates y' = f(t, y) from (t0, y0) to t_end with DOPRI5 (SciPy's `RK45`).
///
/// Outputs, events, the per-step hook and dense output are configured by `cfg` (use
/// `&mut SolveConfig::default()` for plain step output). Returns the [`Solution`]; a terminal
/// event ends the integration early (see [`crate::Status`]).
pub fn solve_dopri5<S: OdeSystem>(
    sys: &mut S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    opts: &Dopri5Options,
    cfg: &mut SolveConfig<'_>,
) -> Result<Solution, OdeError> {
    let mut st = Dopri5::new(sys.dim(), opts.clone())?;
    st.init(sys, t0, y0, t_end)?;
    drive(&mut st, sys, t_end, cfg)
}
