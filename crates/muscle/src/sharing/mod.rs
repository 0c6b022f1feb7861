//! Load sharing: distribute joint torques over muscles (and optional reserve actuators).
//!
//! # The general per-frame problem
//! ```text
//! minimise   Σ_j w_j x_j^p                       (p > 1; min-max: max_j x_j, see below)
//! subject to A x + G y = b,   lb ≤ x ≤ ub,   y free (no cost)
//! ```
//! `A` is `k×n`, `G` is `k×n_g` (may be empty), both row-major; `0 ≤ lb ≤ ub ≤ +∞`, `w > 0`.
//! This is seed 003's eq. 3 (the multipliers and the hip reaction are the free `y`), and with
//! `G` empty the joint-torque form of seed 001 eqs. 11–12 / OpenSim Static Optimization.
//!
//! # Solvers
//! * [`Workspace::solve_power`] — Newton's method on the concave dual in the `k − n_g`
//!   multipliers ν (after eliminating `y` with a Householder QR of `G`): for fixed multipliers the
//!   minimiser is closed-form, `x_j(v) = clip((v_j/(p w_j))^{1/(p−1)}, lb_j, ub_j)` with
//!   `v = Aᵀμ`; the dual gradient is `b − A x(μ)` and its (generalised) Hessian `−A D Aᵀ`,
//!   `D_j = ∂x_j/∂v_j`. Steps are safeguarded by an Armijo line search on the dual and a tiny
//!   Levenberg term; warm-started from the previous frame's multipliers. A converged point
//!   satisfies every KKT condition by construction except primal feasibility, which is the
//!   stopping test (`‖A x + G y − b‖∞ ≤ tol`).
//! * [`Workspace::solve_minmax`] — minimise the largest `x_j` over the first `n_main` variables
//!   (AnyBody's min/max criterion, with `x` the relative load) plus `Σ w_j x_j` over the rest
//!   (reserves), as an LP: a dense two-phase simplex (Bland's rule) when there are no free
//!   variables, no reserves and zero lower bounds, else (or whenever the simplex cannot settle
//!   the frame) Clarabel; the min/max optimum is generally not unique, so a
//!   second stage picks, among the optimal points, the one minimising `Σ w_j x_j²` (as AnyBody
//!   adds a small quadratic term), solved by the dual Newton method with `ub_j ← t*`.
//! * [`Workspace::solve_pseudo_inverse`] — seed 000 eq. 12: `u = H⁺b`, `H⁺ = Hᵀ(HHᵀ)⁻¹`, with
//!   `H = [A G]`; negative `x_j` are set to zero (their columns removed) and the solve repeated.
//!   A heuristic, not an optimiser; upper bounds are ignored.
//!
//! Whether a frame is feasible is decided by the independent LP [`lp::feasibility`] (Clarabel,
//! `min ‖A x + G y − b‖₁` over the bounds) whenever the fast solver does not converge.

pub(crate) mod dense;
pub mod lp;
mod muscles;
mod simplex;

pub use muscles::{Criterion, FrameResult, LoadSharing, Reserves};

use crate::MuscleError;
use dense::*;

/// One load-sharing problem (see the module docs). All slices are borrowed; nothing is copied
/// into owned storage except the workspace's scratch buffers.
#[derive(Debug, Clone, Copy)]
pub struct Problem<'a> {
    /// Number of equations `k`.
    pub k: usize,
    /// Number of bounded variables `n`.
    pub n: usize,
    /// Number of free variables `n_g` (columns of `G`).
    pub ng: usize,
    /// `A`, `k×n` row-major.
    pub a: &'a [f64],
    /// `G`, `k×n_g` row-major (empty when `n_g = 0`).
    pub g: &'a [f64],
    /// Right-hand side `b`, length `k`.
    pub b: &'a [f64],
    /// Lower bounds (≥ 0), length `n`.
    pub lb: &'a [f64],
    /// Upper bounds (≥ lb, may be +∞), length `n`.
    pub ub: &'a [f64],
    /// Cost weights (> 0), length `n`.
    pub w: &'a [f64],
    /// For min-max: the first `n_main` variables are bounded by the minimised maximum; the
    /// others (reserves) cost `w_j x_j`. Ignored by the other solvers.
    pub n_main: usize,
}

/// Solver options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SharingOptions {
    /// Iteration limit of the Newton / pseudo-inverse loops.
    pub max_iterations: usize,
    /// Relative equation tolerance: converged when `‖A x + G y − b‖∞ ≤ tolerance·max(1, ‖b‖∞)`
    /// (plus a floor of a few ulps of `Σ|A_ij x_j|`). Default 1e-12.
    pub tolerance: f64,
    /// Feasibility threshold of the LP check: a frame is infeasible when the minimal
    /// `‖A x + G y − b‖₁` exceeds `feasibility_tolerance·max(1, ‖b‖∞)`. Default 1e-7.
    pub feasibility_tolerance: f64,
    /// Warm start from the previous solve's multipliers (same dimensions). Default true.
    pub warm_start: bool,
}

impl Default for SharingOptions {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            tolerance: 1e-12,
            feasibility_tolerance: 1e-7,
            warm_start: true,
        }
    }
}

/// Outcome of one frame. Never a silent wrong answer: anything but `Solved` means the returned
/// `x` does not (or may not) satisfy the equations.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Equations hold to the tolerance, bounds hold; optimal for the criterion.
    Solved {
        /// Iterations used (Newton steps, pseudo-inverse repetitions, or LP + Newton).
        iterations: usize,
    },
    /// The independent LP found no `x` within bounds meeting the equations; `residual_torque` is
    /// `b − A x − G y` (N·m per equation) at the LP's minimal-ℓ1 point, which is what `x` holds.
    Infeasible {
        /// Missing generalised force per equation (N·m).
        residual_torque: Vec<f64>,
    },
    /// The solver hit its iteration limit although the LP says the frame is feasible; `x` holds
    /// the last iterate (within bounds, equations not met).
    MaxIterations,
    /// Pseudo-inverse heuristic: after removing negative forces the equations can no longer be
    /// met (`residual_torque = b − A x − G y`, N·m).
    PseudoInverseFailed {
        /// Residual per equation (N·m).
        residual_torque: Vec<f64>,
    },
}

impl Outcome {
    /// Whether the frame was solved.
    pub fn is_solved(&self) -> bool {
        matches!(self, Outcome::Solved { .. })
    }
}

/// Statistics of the last solve.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Solution {
    /// Criterion value at the returned point (Σ w x^p, or the max for min-max).
    pub cost: f64,
    /// `‖A x + G y − b‖∞` at the returned point.
    pub residual: f64,
    /// Iterations.
    pub iterations: usize,
}

/// Scratch space for per-frame solves; after the first solve of a given size nothing is
/// allocated (except the residual vectors of failure outcomes).
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    qr: Vec<f64>,
    beta: Vec<f64>,
    at: Vec<f64>,
    bt: Vec<f64>,
    nu: Vec<f64>,
    nu_trial: Vec<f64>,
    delta: Vec<f64>,
    resid: Vec<f64>,
    v: Vec<f64>,
    x: Vec<f64>,
    d: Vec<f64>,
    h: Vec<f64>,
    mu: Vec<f64>,
    tmp: Vec<f64>,
    ub2: Vec<f64>,
    active: Vec<bool>,
    simplex: simplex::Simplex,
    xs: Vec<f64>,
    warm: Option<(usize, usize, usize)>,
    last: Solution,
}

fn resize(v: &mut Vec<f64>, n: usize) {
    if v.len() != n {
        v.resize(n, 0.0);
    }
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

impl Problem<'_> {
    /// Check dimensions and values.
    ///
    /// # Errors
    /// [`MuscleError::Problem`] naming the array, index and what was expected.
    pub fn validate(&self) -> Result<(), MuscleError> {
        let (k, n, ng) = (self.k, self.n, self.ng);
        let dims = [
            ("A", self.a.len(), k * n),
            ("G", self.g.len(), k * ng),
            ("b", self.b.len(), k),
            ("lb", self.lb.len(), n),
            ("ub", self.ub.len(), n),
            ("w", self.w.len(), n),
        ];
        for (name, got, want) in dims {
            if got != want {
                return Err(MuscleError::Problem(format!(
                    "{name} has {got} entries, expected {want} (k={k}, n={n}, n_g={ng})"
                )));
            }
        }
        if ng > k {
            return Err(MuscleError::Problem(format!(
                "n_g = {ng} free variables exceed k = {k} equations"
            )));
        }
        if self.n_main > n {
            return Err(MuscleError::Problem(format!(
                "n_main = {} exceeds n = {n}",
                self.n_main
            )));
        }
        for (name, arr) in [("A", self.a), ("G", self.g), ("b", self.b)] {
            if let Some(i) = arr.iter().position(|v| !v.is_finite()) {
                return Err(MuscleError::Problem(format!(
                    "{name}[{i}] = {} is not finite",
                    arr[i]
                )));
            }
        }
        for j in 0..n {
            let (l, u, w) = (self.lb[j], self.ub[j], self.w[j]);
            if !(l >= 0.0 && l.is_finite()) {
                return Err(MuscleError::Problem(format!(
                    "lb[{j}] = {l}; expected finite ≥ 0"
                )));
            }
            if !(u >= l) || u.is_nan() {
                return Err(MuscleError::Problem(format!(
                    "ub[{j}] = {u} < lb[{j}] = {l}"
                )));
            }
            if !(w > 0.0 && w.is_finite()) {
                return Err(MuscleError::Problem(format!(
                    "w[{j}] = {w}; expected finite > 0"
                )));
            }
        }
        Ok(())
    }

    /// `‖A x + G y − b‖∞`.
    pub fn residual(&self, x: &[f64], y: &[f64]) -> f64 {
        let mut m: f64 = 0.0;
        for i in 0..self.k {
            let mut s = -self.b[i];
            for j in 0..self.n {
                s += self.a[i * self.n + j] * x[j];
            }
            for j in 0..self.ng {
                s += self.g[i * self.ng + j] * y[j];
            }
            m = m.max(s.abs());
        }
        m
    }

    /// `b − A x − G y` (allocates; for reporting).
    pub fn residual_vector(&self, x: &[f64], y: &[f64]) -> Vec<f64> {
        (0..self.k)
            .map(|i| {
                let mut s = self.b[i];
                for j in 0..self.n {
                    s -= self.a[i * self.n + j] * x[j];
                }
                for j in 0..self.ng {
                    s -= self.g[i * self.ng + j] * y[j];
                }
                s
            })
            .collect()
    }

    fn tol(&self, opts: &SharingOptions) -> f64 {
        opts.tolerance * inf_norm(self.b).max(1.0)
    }
}

/// Closed-form minimiser of `w x^p − v x` over `[lb, ub]` and its derivative `dx/dv`.
#[inline]
fn x_of_v(v: f64, w: f64, p: f64, lb: f64, ub: f64) -> (f64, f64) {
    if v <= 0.0 {
        return (lb, 0.0);
    }
    let xf = if p == 2.0 {
        v / (2.0 * w)
    } else if p == 3.0 {
        (v / (3.0 * w)).sqrt()
    } else {
        (v / (p * w)).powf(1.0 / (p - 1.0))
    };
    if xf <= lb {
        (lb, 0.0)
    } else if xf >= ub {
        (ub, 0.0)
    } else {
        (xf, xf / ((p - 1.0) * v))
    }
}

#[inline]
fn pow_p(x: f64, p: f64) -> f64 {
    if p == 2.0 {
        x * x
    } else if p == 3.0 {
        x * x * x
    } else {
        x.powf(p)
    }
}

/// Cost `Σ w_j x_j^p`.
pub fn power_cost(w: &[f64], x: &[f64], p: f64) -> f64 {
    w.iter().zip(x).map(|(w, x)| w * pow_p(*x, p)).sum()
}

impl Workspace {
    /// An empty workspace (buffers grow on first use).
    pub fn new() -> Self {
        Self::default()
    }

    /// Statistics of the last solve.
    pub fn last(&self) -> Solution {
        self.last
    }

    /// Lagrange multipliers `μ` (length k) of the equations at the last solved point, in the
    /// sign convention `∇cost(x) − Aᵀμ ∈ −N_[lb,ub](x)`, `Gᵀμ = 0`.
    pub fn multipliers(&self) -> &[f64] {
        &self.mu
    }

    /// Forget the warm start (the next solve starts cold).
    pub fn reset(&mut self) {
        self.warm = None;
    }

    fn prepare(&mut self, prob: &Problem) -> Result<usize, MuscleError> {
        let (k, n, ng) = (prob.k, prob.n, prob.ng);
        resize(&mut self.qr, k * ng);
        resize(&mut self.beta, ng);
        resize(&mut self.at, k * (n + 1));
        resize(&mut self.bt, k);
        resize(&mut self.v, n);
        resize(&mut self.x, n);
        resize(&mut self.d, n);
        resize(&mut self.tmp, k.max(n));
        if self.mu.len() != k {
            self.mu.clear();
            self.mu.resize(k, 0.0);
            self.warm = None;
        }
        let kr = k - ng;
        resize(&mut self.nu, kr);
        resize(&mut self.nu_trial, kr);
        resize(&mut self.delta, kr);
        resize(&mut self.resid, kr);
        resize(&mut self.h, kr * kr);
        // [A | b] → Qᵀ [A | b]; stored as k×(n+1).
        for i in 0..k {
            self.at[i * (n + 1)..i * (n + 1) + n].copy_from_slice(&prob.a[i * n..(i + 1) * n]);
            self.at[i * (n + 1) + n] = prob.b[i];
        }
        if ng > 0 {
            self.qr.copy_from_slice(prob.g);
            let rel = householder_qr(&mut self.qr, k, ng, &mut self.beta);
            if !(rel > 1e-12) {
                return Err(MuscleError::Problem(format!(
                    "G (k={k}×n_g={ng}) is rank deficient (relative pivot {rel:e})"
                )));
            }
            apply_qt(&self.qr, k, ng, &self.beta, &mut self.at, n + 1);
        }
        for i in 0..k {
            self.bt[i] = self.at[i * (n + 1) + n];
        }
        Ok(kr)
    }

    /// Dual value and residual at `nu` (reduced rows), filling `v`, `x`, `d`, `resid`.
    fn eval(&mut self, prob: &Problem, p: f64, ng: usize, use_trial: bool) -> (f64, f64, f64) {
        let (k, n) = (prob.k, prob.n);
        let nu = if use_trial { &self.nu_trial } else { &self.nu };
        let mut g = 0.0;
        for (r, i) in (ng..k).enumerate() {
            g += nu[r] * self.bt[i];
        }
        let mut floor: f64 = 0.0;
        for j in 0..n {
            let mut v = 0.0;
            for (r, i) in (ng..k).enumerate() {
                v += self.at[i * (n + 1) + j] * nu[r];
            }
            let (x, d) = x_of_v(v, prob.w[j], p, prob.lb[j], prob.ub[j]);
            self.v[j] = v;
            self.x[j] = x;
            self.d[j] = d;
            g += prob.w[j] * pow_p(x, p) - v * x;
        }
        let mut rn: f64 = 0.0;
        for (r, i) in (ng..k).enumerate() {
            let mut s = self.bt[i];
            let mut mag = self.bt[i].abs();
            for j in 0..n {
                let t = self.at[i * (n + 1) + j] * self.x[j];
                s -= t;
                mag += t.abs();
            }
            self.resid[r] = s;
            rn = rn.max(s.abs());
            floor = floor.max(mag);
        }
        (g, rn, floor * 16.0 * f64::EPSILON)
    }

    /// Solve `min Σ w_j x_j^p` (p > 1) subject to `A x + G y = b`, `lb ≤ x ≤ ub`. Writes `x`
    /// (length n) and `y` (length n_g). See [`Outcome`] for what they hold on failure.
    ///
    /// # Errors
    /// [`MuscleError::Problem`] for inconsistent dimensions, invalid values, `p ≤ 1`, a
    /// rank-deficient `G`, or output slices of the wrong length.
    pub fn solve_power(
        &mut self,
        prob: &Problem,
        p: f64,
        opts: &SharingOptions,
        x: &mut [f64],
        y: &mut [f64],
    ) -> Result<Outcome, MuscleError> {
        prob.validate()?;
        if !(p > 1.0 && p.is_finite()) {
            return Err(MuscleError::Problem(format!(
                "exponent p = {p}; expected finite > 1"
            )));
        }
        check_out(prob, x, y)?;
        let (k, n, ng) = (prob.k, prob.n, prob.ng);
        let kr = self.prepare(prob)?;
        let tol = prob.tol(opts);
        let dims = (k, n, ng);
        // Initial multipliers.
        if opts.warm_start && self.warm == Some(dims) {
            self.tmp[..k].copy_from_slice(&self.mu);
            if ng > 0 {
                apply_qt(&self.qr, k, ng, &self.beta, &mut self.tmp[..k], 1);
            }
            self.nu.copy_from_slice(&self.tmp[ng..k]);
        } else {
            // Cold: multipliers of the unbounded quadratic model, Ã diag(1/(p w)) Ãᵀ ν = b̃.
            for r in 0..kr {
                for c in 0..=r {
                    let (ir, ic) = (ng + r, ng + c);
                    let mut s = 0.0;
                    for j in 0..n {
                        s +=
                            self.at[ir * (n + 1) + j] * self.at[ic * (n + 1) + j] / (p * prob.w[j]);
                    }
                    self.h[r * kr + c] = s;
                    self.h[c * kr + r] = s;
                }
            }
            let tr: f64 = (0..kr)
                .map(|r| self.h[r * kr + r])
                .sum::<f64>()
                .max(f64::MIN_POSITIVE);
            for r in 0..kr {
                self.h[r * kr + r] += 1e-10 * tr / kr as f64;
            }
            self.nu.copy_from_slice(&self.bt[ng..k]);
            if cholesky(&mut self.h, kr) {
                cholesky_solve(&self.h, kr, &mut self.nu);
            } else {
                self.nu.fill(0.0);
            }
        }
        // Levenberg scale.
        let mut lev = 0.0;
        for j in 0..n {
            let mut s = 0.0;
            for i in ng..k {
                s += self.at[i * (n + 1) + j].powi(2);
            }
            lev += s / (p * prob.w[j]);
        }
        let lev = 1e-12 * lev.max(f64::MIN_POSITIVE) / kr.max(1) as f64;

        let mut iterations = 0;
        let (mut gval, mut rn, mut floor) = self.eval(prob, p, ng, false);
        let mut converged = kr == 0 || rn <= tol.max(floor);
        while !converged && iterations < opts.max_iterations {
            iterations += 1;
            // H = Ã D Ãᵀ + λ I.
            for r in 0..kr {
                for c in 0..=r {
                    let (ir, ic) = (ng + r, ng + c);
                    let mut s = 0.0;
                    for j in 0..n {
                        let d = self.d[j];
                        if d != 0.0 {
                            s += self.at[ir * (n + 1) + j] * self.at[ic * (n + 1) + j] * d;
                        }
                    }
                    self.h[r * kr + c] = s;
                    self.h[c * kr + r] = s;
                }
            }
            let tr: f64 = (0..kr).map(|r| self.h[r * kr + r]).sum();
            let lam = lev + 1e-13 * tr / kr as f64;
            for r in 0..kr {
                self.h[r * kr + r] += lam;
            }
            self.delta.copy_from_slice(&self.resid);
            if !cholesky(&mut self.h, kr) {
                break;
            }
            cholesky_solve(&self.h, kr, &mut self.delta);
            let slope: f64 = self.delta.iter().zip(&self.resid).map(|(a, b)| a * b).sum();
            let mut t = 1.0;
            let mut accepted = false;
            for _ in 0..60 {
                for r in 0..kr {
                    self.nu_trial[r] = self.nu[r] + t * self.delta[r];
                }
                let (g1, rn1, fl1) = self.eval(prob, p, ng, true);
                let armijo = g1 >= gval + 1e-4 * t * slope;
                let flat = g1 >= gval - 1e-13 * gval.abs().max(1.0) && rn1 < rn;
                if armijo || flat {
                    std::mem::swap(&mut self.nu, &mut self.nu_trial);
                    gval = g1;
                    rn = rn1;
                    floor = fl1;
                    accepted = true;
                    break;
                }
                t *= 0.5;
            }
            if !accepted {
                // Restore buffers for the current ν and stop.
                let _ = self.eval(prob, p, ng, false);
                break;
            }
            if !self.nu.iter().all(|v| v.is_finite()) || inf_norm(&self.nu) > 1e200 {
                break;
            }
            converged = rn <= tol.max(floor);
        }
        let _ = gval;
        x.copy_from_slice(&self.x);
        self.finish_y(prob, x, y);
        if converged {
            // Multipliers in original coordinates: μ = Q [0; ν].
            self.mu[..ng].fill(0.0);
            self.mu[ng..].copy_from_slice(&self.nu);
            if ng > 0 {
                apply_q(&self.qr, k, ng, &self.beta, &mut self.mu);
            }
            self.warm = Some(dims);
            self.last = Solution {
                cost: power_cost(prob.w, x, p),
                residual: prob.residual(x, y),
                iterations,
            };
            return Ok(Outcome::Solved { iterations });
        }
        self.warm = None;
        self.last = Solution {
            cost: power_cost(prob.w, x, p),
            residual: prob.residual(x, y),
            iterations,
        };
        self.decide_failure(prob, opts, x, y)
    }

    /// y from `R y = (Qᵀb − QᵀA x)[..n_g]`.
    fn finish_y(&mut self, prob: &Problem, x: &[f64], y: &mut [f64]) {
        let (n, ng) = (prob.n, prob.ng);
        for (i, yi) in y.iter_mut().enumerate().take(ng) {
            let mut s = self.bt[i];
            for j in 0..n {
                s -= self.at[i * (n + 1) + j] * x[j];
            }
            *yi = s;
        }
        if ng > 0 {
            solve_r(&self.qr, ng, y);
        }
    }

    /// After a failed solve: the LP decides feasible (MaxIterations) vs infeasible.
    fn decide_failure(
        &mut self,
        prob: &Problem,
        opts: &SharingOptions,
        x: &mut [f64],
        y: &mut [f64],
    ) -> Result<Outcome, MuscleError> {
        let f = lp::feasibility(prob)?;
        let thr = opts.feasibility_tolerance * inf_norm(prob.b).max(1.0);
        if f.l1 > thr {
            x.copy_from_slice(&f.x);
            y.copy_from_slice(&f.y);
            Ok(Outcome::Infeasible {
                residual_torque: prob.residual_vector(x, y),
            })
        } else {
            Ok(Outcome::MaxIterations)
        }
    }

    /// Min-max (see the module docs). Writes `x`, `y`.
    ///
    /// # Errors
    /// As [`Workspace::solve_power`].
    pub fn solve_minmax(
        &mut self,
        prob: &Problem,
        opts: &SharingOptions,
        x: &mut [f64],
        y: &mut [f64],
    ) -> Result<Outcome, MuscleError> {
        prob.validate()?;
        check_out(prob, x, y)?;
        // Fast path: dense simplex when the LP has the plain min-max form and its optimum
        // respects the upper bounds (then it is optimal for the bounded problem too).
        let mut fast = None;
        if prob.ng == 0 && prob.n_main == prob.n && prob.lb.iter().all(|l| *l == 0.0) {
            let mut xs = std::mem::take(&mut self.xs);
            xs.resize(prob.n, 0.0);
            if let Some((t, piv)) = self.simplex.minmax(prob.k, prob.n, prob.a, prob.b, &mut xs) {
                if xs.iter().zip(prob.ub).all(|(x, u)| x <= u)
                    && prob.residual(&xs, &[]) <= 1e-6 * inf_norm(prob.b).max(1.0)
                {
                    fast = Some((t, piv));
                }
            }
            self.xs = xs;
        }
        let stage1 = match fast {
            Some((t, iterations)) => lp::MinMaxPoint {
                t,
                x: Vec::new(),
                y: Vec::new(),
                iterations,
            },
            None => match lp::minmax(prob)? {
                Some(s) => s,
                None => {
                    self.warm = None;
                    return self.decide_failure(prob, opts, x, y);
                }
            },
        };
        let from_simplex = fast.is_some();
        // Stage 2: among optimal points, minimise Σ w x² with x_j ≤ t* on the main variables.
        let mut ub2 = std::mem::take(&mut self.ub2);
        ub2.clear();
        ub2.extend_from_slice(prob.ub);
        let tcap = stage1.t * (1.0 + 1e-9) + 1e-12;
        for u in ub2.iter_mut().take(prob.n_main) {
            *u = u.min(tcap).max(0.0);
        }
        // Reserves: cap at stage-1 use so the tie-break cannot trade muscles for reserves.
        // (The simplex path has no reserves: n_main = n.)
        for j in prob.n_main..prob.n {
            ub2[j] = ub2[j].min(stage1.x[j] * (1.0 + 1e-9) + 1e-12);
        }
        for j in 0..prob.n {
            ub2[j] = ub2[j].max(prob.lb[j]);
        }
        let p2 = Problem { ub: &ub2, ..*prob };
        let out = self.solve_power(&p2, 2.0, opts, x, y);
        self.ub2 = ub2;
        match out? {
            Outcome::Solved { iterations } => {
                let t = x[..prob.n_main].iter().fold(0.0f64, |m, v| m.max(*v));
                self.last.cost = t;
                Ok(Outcome::Solved {
                    iterations: iterations + stage1.iterations,
                })
            }
            _ => {
                // Fall back to the LP point itself.
                if from_simplex {
                    x.copy_from_slice(&self.xs);
                } else {
                    x.copy_from_slice(&stage1.x);
                    y.copy_from_slice(&stage1.y);
                }
                let res = prob.residual(x, y);
                self.last = Solution {
                    cost: stage1.t,
                    residual: res,
                    iterations: stage1.iterations,
                };
                if res <= 1e3 * prob.tol(opts) {
                    Ok(Outcome::Solved {
                        iterations: stage1.iterations,
                    })
                } else {
                    Ok(Outcome::MaxIterations)
                }
            }
        }
    }

    /// Pseudo-inverse heuristic (seed 000 eq. 12, see the module docs). Writes `x`, `y`.
    ///
    /// # Errors
    /// [`MuscleError::Problem`] for inconsistent dimensions or output lengths.
    pub fn solve_pseudo_inverse(
        &mut self,
        prob: &Problem,
        opts: &SharingOptions,
        x: &mut [f64],
        y: &mut [f64],
    ) -> Result<Outcome, MuscleError> {
        prob.validate()?;
        check_out(prob, x, y)?;
        let (k, n, ng) = (prob.k, prob.n, prob.ng);
        self.active.clear();
        self.active.resize(n, true);
        resize(&mut self.h, k * k);
        resize(&mut self.tmp, k);
        let tol = prob.tol(opts).max(1e-10 * inf_norm(prob.b).max(1.0));
        let mut iterations = 0;
        loop {
            iterations += 1;
            for r in 0..k {
                for c in 0..=r {
                    let mut s = 0.0;
                    for j in 0..n {
                        if self.active[j] {
                            s += prob.a[r * n + j] * prob.a[c * n + j];
                        }
                    }
                    for j in 0..ng {
                        s += prob.g[r * ng + j] * prob.g[c * ng + j];
                    }
                    self.h[r * k + c] = s;
                    self.h[c * k + r] = s;
                }
            }
            let tr: f64 = (0..k).map(|r| self.h[r * k + r]).sum::<f64>();
            self.d.clear();
            self.d.extend_from_slice(&self.h);
            let mut ok = cholesky(&mut self.d, k);
            if !ok {
                // Rank deficient: regularised least squares (its residual then reports failure).
                for r in 0..k {
                    for c in 0..k {
                        self.d[r * k + c] = self.h[r * k + c];
                    }
                    self.d[r * k + r] += 1e-12 * tr.max(f64::MIN_POSITIVE);
                }
                ok = cholesky(&mut self.d, k);
            }
            self.tmp[..k].copy_from_slice(prob.b);
            if ok {
                cholesky_solve(&self.d, k, &mut self.tmp[..k]);
            } else {
                self.tmp[..k].fill(0.0);
            }
            let mut any_neg = false;
            for j in 0..n {
                x[j] = if self.active[j] {
                    (0..k).map(|i| prob.a[i * n + j] * self.tmp[i]).sum()
                } else {
                    0.0
                };
                if x[j] < 0.0 {
                    any_neg = true;
                }
            }
            for (j, yj) in y.iter_mut().enumerate() {
                *yj = (0..k).map(|i| prob.g[i * ng + j] * self.tmp[i]).sum();
            }
            if !any_neg || iterations >= opts.max_iterations.max(n + 1) {
                break;
            }
            for j in 0..n {
                if x[j] < 0.0 {
                    self.active[j] = false;
                    x[j] = 0.0;
                }
            }
        }
        for v in x.iter_mut() {
            if *v < 0.0 {
                *v = 0.0;
            }
        }
        let res = prob.residual(x, y);
        self.last = Solution {
            cost: 0.0,
            residual: res,
            iterations,
        };
        if res <= tol {
            Ok(Outcome::Solved { iterations })
        } else {
            Ok(Outcome::PseudoInverseFailed {
                residual_torque: prob.residual_vector(x, y),
            })
        }
    }
}

fn check_out(prob: &Problem, x: &[f64], y: &[f64]) -> Result<(), MuscleError> {
    if x.len() != prob.n || y.len() != prob.ng {
        return Err(MuscleError::Problem(format!(
            "output slices have lengths x={}, y={}; expected n={}, n_g={}",
            x.len(),
            y.len(),
            prob.n,
            prob.ng
        )));
    }
    Ok(())
}
