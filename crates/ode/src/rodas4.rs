//! RODAS4: the stiffly accurate, L-stable Rosenbrock method of order 4(3) with 6 stages and a
//! 3rd-order continuous extension, for stiff problems such as muscle activation and
//! contraction dynamics.
//!
//! Reference: E. Hairer, G. Wanner, *Solving Ordinary Differential Equations II. Stiff and
//! Differential-Algebraic Problems*, 2nd ed., Springer 1996, Sec. IV.7 (Rosenbrock methods,
//! Table 7.2 "RODAS" and the code RODAS, coefficient set METH = 1). The formulation is the
//! transformed one of Sec. IV.7 (eq. 7.25): with W = I/(γh) − J,
//!
//! W k_i = f(t + c_i h, y + Σ_{j<i} a_ij k_j) + h d_i ∂f/∂t + (1/h) Σ_{j<i} c_ij k_j,
//!
//! y_1 = y + Σ a_6j k_j + k_6 (the method is stiffly accurate, so y_1 is the last stage value),
//! and the error estimate is k_6. The Jacobian J = ∂f/∂y (and ∂f/∂t) is evaluated once per
//! step; one LU decomposition of W per attempt.
//!
//! Step control: h_new = h · clamp(safety · err^(−1/4), fac_min, fac_max), with the predictive
//! (Gustafsson) controller of Hairer's RODAS, eq. IV.8.21, enabled by default.

use crate::common::{
    call_rhs, check_finite, min_step, rms_norm_err, validate_controller, Stats, Tolerance,
};
use crate::driver::{drive, Solution, SolveConfig, Stepper};
use crate::error::OdeError;
use crate::linalg::{lu_factor, lu_solve};
use crate::stepcore::{core_accessors, StepCore};
use crate::system::OdeSystem;

const GAMMA: f64 = 0.25;
/// Nodes c_i.
const CN: [f64; 6] = [0.0, 0.386, 0.21, 0.63, 1.0, 1.0];
/// d_i = Σ_j γ_ij (coefficients of h ∂f/∂t).
const D: [f64; 6] = [0.25, -0.1043, 0.1035, -0.362_000_000_000_002_3e-1, 0.0, 0.0];
/// a_ij in transformed variables (row i = stage i+1).
const A: [[f64; 5]; 6] = [
    [0.0; 5],
    [1.544, 0.0, 0.0, 0.0, 0.0],
    [
        0.946_678_528_081_582_6,
        0.255_701_169_898_328_4,
        0.0,
        0.0,
        0.0,
    ],
    [
        3.314_825_187_068_521,
        2.896_124_015_972_201,
        0.998_641_913_997_781_7,
        0.0,
        0.0,
    ],
    [
        1.221_224_509_226_641,
        6.019_134_481_288_629,
        12.537_083_329_320_87,
        -0.687_886_036_105_895,
        0.0,
    ],
    [
        1.221_224_509_226_641,
        6.019_134_481_288_629,
        12.537_083_329_320_87,
        -0.687_886_036_105_895,
        1.0,
    ],
];
/// c_ij in transformed variables.
const CC: [[f64; 5]; 6] = [
    [0.0; 5],
    [-5.6688, 0.0, 0.0, 0.0, 0.0],
    [
        -2.430_093_356_833_875,
        -0.206_359_915_709_191_5,
        0.0,
        0.0,
        0.0,
    ],
    [
        -0.107_352_905_815_137_5,
        -9.594_562_251_023_355,
        -20.470_286_148_096_16,
        0.0,
        0.0,
    ],
    [
        7.496_443_313_967_647,
        -10.246_804_314_643_52,
        -33.999_903_528_199_05,
        11.708_908_932_061_6,
        0.0,
    ],
    [
        8.083_246_795_921_522,
        -7.981_132_988_064_893,
        -31.521_594_328_743_71,
        16.319_305_431_231_36,
        -6.058_818_238_834_054,
    ],
];
/// Dense output: y(t + s h) = (1 − s) y_0 + s (y_1 + (1 − s)(Σ d2_j k_j + s Σ d3_j k_j)).
const D2: [f64; 5] = [
    10.126_235_083_445_86,
    -7.487_995_877_610_167,
    -34.800_918_615_557_47,
    -7.992_771_707_568_823,
    1.025_137_723_295_662,
];
const D3: [f64; 5] = [
    -0.676_280_339_280_125_3,
    6.087_714_651_680_015,
    16.430_843_208_924_78,
    24.767_225_114_183_86,
    -6.594_389_125_716_872,
];

/// Options of [`Rodas4`] / [`solve_rodas4`].
#[derive(Debug, Clone, PartialEq)]
pub struct Rodas4Options {
    /// Relative tolerance (≥ 100 ε). Default 1e-3.
    pub rtol: f64,
    /// Absolute tolerance (units of the state). Default 1e-6.
    pub atol: Tolerance,
    /// Initial step magnitude (s). `None`: automatic selection (as SciPy's, order 3).
    pub h0: Option<f64>,
    /// Maximum step magnitude (s). Default ∞.
    pub h_max: f64,
    /// Maximum number of step attempts. Default 100 000.
    pub max_steps: usize,
    /// Safety factor. Default 0.9.
    pub safety: f64,
    /// Smallest ratio h_new/h. Default 0.2 (Hairer's FAC1).
    pub fac_min: f64,
    /// Largest ratio h_new/h. Default 6 (Hairer's FAC2).
    pub fac_max: f64,
    /// Use the predictive (Gustafsson) step-size controller. Default `true`.
    pub predictive: bool,
}

impl Default for Rodas4Options {
    fn default() -> Self {
        Rodas4Options {
            rtol: 1e-3,
            atol: Tolerance::Scalar(1e-6),
            h0: None,
            h_max: f64::INFINITY,
            max_steps: 100_000,
            safety: 0.9,
            fac_min: 0.2,
            fac_max: 6.0,
            predictive: true,
        }
    }
}

impl Rodas4Options {
    /// Options with the given tolerances and other fields at their defaults.
    pub fn with_tol(rtol: f64, atol: impl Into<Tolerance>) -> Self {
        Rodas4Options {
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
        )
    }
}

/// RODAS4 stepper. Work vectors (including the n × n Jacobian and LU factors) are allocated in
/// [`Rodas4::new`]; `step` does not allocate.
#[derive(Debug, Clone)]
pub struct Rodas4 {
    core: StepCore,
    opts: Rodas4Options,
    h_acc: f64,
    err_acc: f64,
    f_current: bool,
    jac: Vec<f64>,
    dfdt: Vec<f64>,
    jac_current: bool,
    w: Vec<f64>,
    piv: Vec<usize>,
    k: Vec<f64>,
    u: Vec<f64>,
    tmp: Vec<f64>,
    cont3: Vec<f64>,
    cont4: Vec<f64>,
    y_end: Vec<f64>,
}

impl Rodas4 {
    /// Creates a stepper for dimension `n`, validating the options.
    pub fn new(n: usize, opts: Rodas4Options) -> Result<Self, OdeError> {
        opts.validate()?;
        let atol = opts.atol.expand(n)?;
        Ok(Rodas4 {
            core: StepCore::new(n, atol),
            opts,
            h_acc: 0.0,
            err_acc: 1e-2,
            f_current: false,
            jac: vec![0.0; n * n],
            dfdt: vec![0.0; n],
            jac_current: false,
            w: vec![0.0; n * n],
            piv: vec![0; n],
            k: vec![0.0; 6 * n],
            u: vec![0.0; n],
            tmp: vec![0.0; n],
            cont3: vec![0.0; n],
            cont4: vec![0.0; n],
            y_end: vec![0.0; n],
        })
    }

    /// Starts an integration from (t0, y0) towards t_end (either direction).
    pub fn init<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
    ) -> Result<(), OdeError> {
        self.h_acc = 0.0;
        self.err_acc = 1e-2;
        self.f_current = false;
        self.jac_current = false;
        let o = &self.opts;
        self.core.init(
            sys,
            t0,
            y0,
            t_end,
            o.h0,
            o.h_max,
            3.0,
            o.rtol,
            &mut self.u,
            Some(&mut self.tmp),
        )?;
        // f(t0, y0) has been evaluated by the initialisation.
        self.f_current = true;
        Ok(())
    }

    /// The step size magnitude proposed for the next step (s).
    pub fn next_step_size(&self) -> f64 {
        self.core.h_abs
    }

    /// Evaluates ∂f/∂y and ∂f/∂t at (t, y): analytic if the system provides them, otherwise
    /// forward differences with increments √(ε · max(1e-5, |y_j|)) (as Hairer's codes).
    fn jacobian<S: OdeSystem>(&mut self, sys: &mut S) -> Result<(), OdeError> {
        let c = &mut self.core;
        let n = c.n;
        let t = c.t;
        c.stats.jacobian_evaluations += 1;
        let analytic = sys
            .jacobian(t, &c.y, &mut self.jac, &mut self.dfdt)
            .map_err(|source| OdeError::Rhs {
                t,
                context: "jacobian".into(),
                source,
            })?;
        if !analytic {
            self.u.copy_from_slice(&c.y);
            for j in 0..n {
                let yj = c.y[j];
                let delta = (f64::EPSILON * yj.abs().max(1e-5)).sqrt();
                self.u[j] = yj + delta;
                let delta = self.u[j] - yj;
                call_rhs(sys, t, &self.u, &mut self.tmp, &mut c.stats, || {
                    format!("finite-difference Jacobian, column {j}")
                })?;
                for i in 0..n {
                    self.jac[i * n + j] = (self.tmp[i] - c.f[i]) / delta;
                }
                self.u[j] = yj;
            }
            if sys.is_autonomous() {
                self.dfdt.iter_mut().for_each(|v| *v = 0.0);
            } else {
                let delta = (f64::EPSILON * t.abs().max(1e-5)).sqrt();
                let t1 = t + delta;
                let delta = t1 - t;
                call_rhs(sys, t1, &c.y, &mut self.tmp, &mut c.stats, || {
                    "finite-difference df/dt".into()
                })?;
                for i in 0..n {
                    self.dfdt[i] = (self.tmp[i] - c.f[i]) / delta;
                }
            }
        }
        check_finite("jacobian df/dy", t, &self.jac)?;
        check_finite("jacobian df/dt", t, &self.dfdt)?;
        self.jac_current = true;
        Ok(())
    }

    /// Stages of one attempt of size h; returns the error norm or `Err(column)` if W is
    /// singular.
    fn attempt<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        h: f64,
    ) -> Result<Result<f64, usize>, OdeError> {
        let c = &mut self.core;
        let n = c.n;
        let t = c.t;
        let inv = 1.0 / (GAMMA * h);
        for i in 0..n {
            for j in 0..n {
                self.w[i * n + j] = -self.jac[i * n + j];
            }
            self.w[i * n + i] += inv;
        }
        c.stats.lu_decompositions += 1;
        if let Err(col) = lu_factor(&mut self.w, n, &mut self.piv) {
            return Ok(Err(col));
        }
        let steps = c.stats.accepted_steps;
        for s in 0..6 {
            let (done, rest) = self.k.split_at_mut(s * n);
            let ks = &mut rest[..n];
            // Stage argument and function value.
            if s == 0 {
                ks.copy_from_slice(&c.f);
            } else {
                if s < 5 {
                    for i in 0..n {
                        let mut acc = 0.0;
                        for j in 0..s {
                            acc += A[s][j] * done[j * n + i];
                        }
                        self.u[i] = c.y[i] + acc;
                    }
                } else {
                    // Stage 6: u = (stage-5 argument) + k5.
                    for i in 0..n {
                        self.u[i] += done[4 * n + i];
                    }
                }
                call_rhs(sys, t + CN[s] * h, &self.u, ks, &mut c.stats, || {
                    format!("stage {} of step {}", s + 1, steps + 1)
                })?;
            }
            for i in 0..n {
                let mut acc = 0.0;
                for j in 0..s {
                    acc += CC[s][j] * done[j * n + i];
                }
                ks[i] += acc / h + h * D[s] * self.dfdt[i];
            }
            lu_solve(&self.w, n, &self.piv, ks);
        }
        for i in 0..n {
            c.y_new[i] = self.u[i] + self.k[5 * n + i];
        }
        let err = &self.k[5 * n..];
        let norm = rms_norm_err(err, &c.y, &c.y_new, self.opts.rtol, &c.atol);
        Ok(Ok(
            if norm.is_finite() && c.y_new.iter().all(|v| v.is_finite()) {
                norm
            } else {
                f64::INFINITY
            },
        ))
    }
}

impl Stepper for Rodas4 {
    core_accessors!();

    fn step<S: OdeSystem>(&mut self, sys: &mut S) -> Result<bool, OdeError> {
        if let Some(done) = self.core.step_guard() {
            return done;
        }
        let t = self.core.t;
        if !self.f_current {
            let c = &mut self.core;
            call_rhs(sys, t, &c.y, &mut c.f, &mut c.stats, || {
                "derivative at step start".into()
            })?;
            check_finite("rhs at an accepted state", t, &c.f)?;
            self.f_current = true;
        }
        if !self.jac_current {
            self.jacobian(sys)?;
        }
        let (safety, fac_min, fac_max) = (self.opts.safety, self.opts.fac_min, self.opts.fac_max);
        let hmin = min_step(t, self.core.dir);
        let mut h_abs = self.core.h_abs.min(self.opts.h_max).max(hmin);
        let mut rejected = false;
        let mut singular = 0usize;
        loop {
            let (t_new, h) = self.core.trial(&mut h_abs, hmin, self.opts.max_steps)?;
            let err = match self.attempt(sys, h)? {
                Ok(e) => e,
                Err(column) => {
                    singular += 1;
                    self.core.stats.rejected_steps += 1;
                    if singular > 5 {
                        return Err(OdeError::SingularMatrix { t, h, column });
                    }
                    h_abs *= 0.5;
                    rejected = true;
                    continue;
                }
            };
            // fac = 1/(h_new/h), bounded so that h_new/h ∈ [fac_min, fac_max].
            let mut fac = (err.powf(0.25) / safety).clamp(1.0 / fac_max, 1.0 / fac_min);
            if err <= 1.0 {
                if self.opts.predictive && self.core.stats.accepted_steps > 0 {
                    let facgus = ((self.h_acc / h_abs) * (err * err / self.err_acc).powf(0.25)
                        / safety)
                        .clamp(1.0 / fac_max, 1.0 / fac_min);
                    fac = fac.max(facgus);
                }
                self.h_acc = h_abs;
                self.err_acc = err.max(1e-2);
                let mut h_next = h_abs / fac;
                if rejected {
                    h_next = h_next.min(h_abs);
                }
                // Accept.
                let n = self.core.n;
                for i in 0..n {
                    let mut c3 = 0.0;
                    let mut c4 = 0.0;
                    for j in 0..5 {
                        c3 += D2[j] * self.k[j * n + i];
                        c4 += D3[j] * self.k[j * n + i];
                    }
                    self.cont3[i] = c3;
                    self.cont4[i] = c4;
                }
                let finished = self.core.accept(t_new, h, h_next);
                self.y_end.copy_from_slice(&self.core.y);
                self.f_current = false;
                self.jac_current = false;
                return Ok(finished);
            }
            self.core.stats.rejected_steps += 1;
            h_abs = if !err.is_finite() {
                h_abs * fac_min
            } else if self.core.stats.accepted_steps == 0 && !rejected {
                // First step rejected: the initial guess was poor (Hairer's RODAS: h ← h/10).
                h_abs * 0.1
            } else {
                h_abs / fac
            };
            rejected = true;
        }
    }

    fn dense_eval(&self, t: f64, out: &mut [f64]) {
        let c = &self.core;
        if c.dense_is_constant() {
            out.copy_from_slice(&c.y);
            return;
        }
        let s = (t - c.t_old) / c.h_prev;
        let s1 = 1.0 - s;
        for (i, o) in out.iter_mut().enumerate() {
            *o = s1 * c.y_old[i] + s * (self.y_end[i] + s1 * (self.cont3[i] + s * self.cont4[i]));
        }
    }

    fn dense_coefficients(&self, c: &mut [f64]) -> f64 {
        let core = &self.core;
        let n = core.n;
        if !core.has_step {
            c[..n].copy_from_slice(&core.y);
            c[n..5 * n].iter_mut().for_each(|v| *v = 0.0);
            return 0.0;
        }
        // (1-s) y0 + s y1 + s(1-s) c3 + s²(1-s) c4
        //   = y0 + s (y1 - y0 + c3) + s² (c4 - c3) - s³ c4.
        for i in 0..n {
            c[i] = core.y_old[i];
            c[n + i] = self.y_end[i] - core.y_old[i] + self.cont3[i];
            c[2 * n + i] = self.cont4[i] - self.cont3[i];
            c[3 * n + i] = -self.cont4[i];
            c[4 * n + i] = 0.0;
        }
        core.h_prev
    }

    fn set_state<S: OdeSystem>(&mut self, sys: &mut S, y_new: &[f64]) -> Result<(), OdeError> {
        let _ = sys;
        self.core.replace_state(y_new)?;
        // f and the Jacobian are re-evaluated at the start of the next step.
        self.f_current = false;
        self.jac_current = false;
        Ok(())
    }
}

/// Integrates a (possibly stiff) system from (t0, y0) to t_end with RODAS4. Same output and
/// event handling as [`crate::solve_dopri5`].
pub fn solve_rodas4<S: OdeSystem>(
    sys: &mut S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    opts: &Rodas4Options,
    cfg: &mut SolveConfig<'_>,
) -> Result<Solution, OdeError> {
    let mut st = Rodas4::new(sys.dim(), opts.clone())?;
    st.init(sys, t0, y0, t_end)?;
    drive(&mut st, sys, t_end, cfg)
}
