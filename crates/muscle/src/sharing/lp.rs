//! Clarabel-based solvers: the independent feasibility LP, the min-max LP, and a reference
//! solver for the power-cost problem (power cones represent `Σ w x^p` exactly; a QP for p = 2).
//! These build the problem afresh each call (allocating) and are meant for failed frames,
//! min-max, and tests — not for the per-frame hot path.

use super::Problem;
use crate::MuscleError;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// Result of [`feasibility`].
#[derive(Debug, Clone, PartialEq)]
pub struct Feasibility {
    /// Minimal `‖A x + G y − b‖₁` over the bounds.
    pub l1: f64,
    /// Minimiser x (clipped into the bounds).
    pub x: Vec<f64>,
    /// Minimiser y.
    pub y: Vec<f64>,
}

/// LP point of the min-max stage.
#[derive(Debug, Clone, PartialEq)]
pub struct MinMaxPoint {
    /// Optimal maximum t* of the main variables.
    pub t: f64,
    /// x at the LP optimum.
    pub x: Vec<f64>,
    /// y at the LP optimum.
    pub y: Vec<f64>,
    /// Clarabel iterations.
    pub iterations: usize,
}

/// Sparse builder for `A z + s = b, s ∈ K`.
struct Rows {
    ri: Vec<usize>,
    ci: Vec<usize>,
    v: Vec<f64>,
    b: Vec<f64>,
}

impl Rows {
    fn new() -> Self {
        Self {
            ri: vec![],
            ci: vec![],
            v: vec![],
            b: vec![],
        }
    }
    fn row(&mut self, entries: &[(usize, f64)], rhs: f64) {
        let r = self.b.len();
        for &(c, v) in entries {
            if v != 0.0 {
                self.ri.push(r);
                self.ci.push(c);
                self.v.push(v);
            }
        }
        self.b.push(rhs);
    }
    fn matrix(&self, nz: usize) -> CscMatrix<f64> {
        CscMatrix::new_from_triplets(
            self.b.len(),
            nz,
            self.ri.clone(),
            self.ci.clone(),
            self.v.clone(),
        )
    }
}

/// Equality rows `A x + G y = b` for variable layout `[x (n), y (n_g), …]`.
fn equality_rows(prob: &Problem, rows: &mut Rows, extra: impl Fn(usize) -> Vec<(usize, f64)>) {
    for i in 0..prob.k {
        let mut e: Vec<(usize, f64)> = (0..prob.n).map(|j| (j, prob.a[i * prob.n + j])).collect();
        e.extend((0..prob.ng).map(|j| (prob.n + j, prob.g[i * prob.ng + j])));
        e.extend(extra(i));
        rows.row(&e, prob.b[i]);
    }
}

/// Bound rows: `x_j ≥ lb_j` and (finite) `x_j ≤ ub_j`, as nonnegative-cone rows.
fn bound_rows(prob: &Problem, rows: &mut Rows) {
    for j in 0..prob.n {
        rows.row(&[(j, -1.0)], -prob.lb[j]);
        if prob.ub[j].is_finite() {
            rows.row(&[(j, 1.0)], prob.ub[j]);
        }
    }
}

fn run(
    nz: usize,
    p: CscMatrix<f64>,
    q: Vec<f64>,
    rows: &Rows,
    cones: &[SupportedConeT<f64>],
) -> Result<(SolverStatus, Vec<f64>, usize), MuscleError> {
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .tol_gap_abs(1e-13)
        .tol_gap_rel(1e-13)
        .tol_feas(1e-13)
        .tol_ktratio(1e-10)
        .build()
        .map_err(|e| MuscleError::Problem(format!("clarabel settings: {e:?}")))?;
    let a = rows.matrix(nz);
    let mut solver = DefaultSolver::new(&p, &q, &a, &rows.b, cones, settings)
        .map_err(|e| MuscleError::Problem(format!("clarabel setup: {e}")))?;
    solver.solve();
    Ok((
        solver.solution.status,
        solver.solution.x.clone(),
        solver.info.iterations as usize,
    ))
}

fn solved(s: SolverStatus) -> bool {
    matches!(s, SolverStatus::Solved | SolverStatus::AlmostSolved)
}

/// Independent feasibility check: `min Σ(s⁺ + s⁻)` s.t. `A x + G y + s⁺ − s⁻ = b`,
/// `lb ≤ x ≤ ub`, `s± ≥ 0` (Clarabel). Always feasible itself.
///
/// # Errors
/// [`MuscleError::Problem`] if the problem is malformed or Clarabel does not solve the LP.
pub fn feasibility(prob: &Problem) -> Result<Feasibility, MuscleError> {
    prob.validate()?;
    let (k, n, ng) = (prob.k, prob.n, prob.ng);
    let nz = n + ng + 2 * k;
    let sp = n + ng;
    let mut rows = Rows::new();
    equality_rows(prob, &mut rows, |i| vec![(sp + i, 1.0), (sp + k + i, -1.0)]);
    bound_rows(prob, &mut rows);
    for i in 0..2 * k {
        rows.row(&[(sp + i, -1.0)], 0.0);
    }
    let mut q = vec![0.0; nz];
    for v in q.iter_mut().skip(sp) {
        *v = 1.0;
    }
    let n_ineq = rows.b.len() - k;
    let cones = [
        SupportedConeT::ZeroConeT(k),
        SupportedConeT::NonnegativeConeT(n_ineq),
    ];
    let (status, z, _) = run(nz, CscMatrix::zeros((nz, nz)), q, &rows, &cones)?;
    if !solved(status) {
        return Err(MuscleError::Problem(format!(
            "feasibility LP not solved: {status:?}"
        )));
    }
    let x: Vec<f64> = (0..n).map(|j| z[j].clamp(prob.lb[j], prob.ub[j])).collect();
    let y = z[n..n + ng].to_vec();
    let l1 = prob.residual_vector(&x, &y).iter().map(|r| r.abs()).sum();
    Ok(Feasibility { l1, x, y })
}

/// Min-max LP: `min t + Σ_{j ≥ n_main} w_j x_j` s.t. `A x + G y = b`, bounds, `x_j ≤ t` for
/// `j < n_main`. Returns `None` when Clarabel reports the LP infeasible (or does not solve it).
///
/// # Errors
/// [`MuscleError::Problem`] if the problem is malformed.
pub fn minmax(prob: &Problem) -> Result<Option<MinMaxPoint>, MuscleError> {
    prob.validate()?;
    let (k, n, ng) = (prob.k, prob.n, prob.ng);
    let nz = n + ng + 1;
    let t = n + ng;
    let mut rows = Rows::new();
    equality_rows(prob, &mut rows, |_| vec![]);
    bound_rows(prob, &mut rows);
    for j in 0..prob.n_main {
        rows.row(&[(j, 1.0), (t, -1.0)], 0.0);
    }
    let mut q = vec![0.0; nz];
    q[t] = 1.0;
    q[prob.n_main..n].copy_from_slice(&prob.w[prob.n_main..n]);
    let n_ineq = rows.b.len() - k;
    let cones = [
        SupportedConeT::ZeroConeT(k),
        SupportedConeT::NonnegativeConeT(n_ineq),
    ];
    let (status, z, it) = run(nz, CscMatrix::zeros((nz, nz)), q, &rows, &cones)?;
    if !solved(status) {
        return Ok(None);
    }
    let x: Vec<f64> = (0..n).map(|j| z[j].clamp(prob.lb[j], prob.ub[j])).collect();
    Ok(Some(MinMaxPoint {
        t: z[t],
        x,
        y: z[n..n + ng].to_vec(),
        iterations: it,
    }))
}

/// Reference solution `(x, y, cost)`.
pub type Reference = (Vec<f64>, Vec<f64>, f64);

/// Reference solution of `min Σ w_j x_j^p` s.t. `A x + G y = b`, `lb ≤ x ≤ ub` with Clarabel:
/// a QP for p = 2, otherwise epigraph variables `t_j ≥ x_j^p` as power cones
/// `(t_j, 1, x_j) ∈ K_pow(1/p)`. Returns `(x, y, cost)` or `None` if Clarabel does not solve it.
///
/// # Errors
/// [`MuscleError::Problem`] if the problem is malformed or `p ≤ 1`.
pub fn reference_power(prob: &Problem, p: f64) -> Result<Option<Reference>, MuscleError> {
    prob.validate()?;
    if !(p > 1.0) {
        return Err(MuscleError::Problem(format!(
            "exponent p = {p}; expected > 1"
        )));
    }
    let (k, n, ng) = (prob.k, prob.n, prob.ng);
    let mut rows = Rows::new();
    equality_rows(prob, &mut rows, |_| vec![]);
    bound_rows(prob, &mut rows);
    let n_ineq = rows.b.len() - k;
    let (status, z) = if p == 2.0 {
        let nz = n + ng;
        let diag: Vec<f64> = (0..nz)
            .map(|j| if j < n { 2.0 * prob.w[j] } else { 0.0 })
            .collect();
        let pm = CscMatrix::new_from_triplets(nz, nz, (0..nz).collect(), (0..nz).collect(), diag);
        let cones = [
            SupportedConeT::ZeroConeT(k),
            SupportedConeT::NonnegativeConeT(n_ineq),
        ];
        let (s, z, _) = run(nz, pm, vec![0.0; nz], &rows, &cones)?;
        (s, z)
    } else {
        let nz = n + ng + n;
        let t0 = n + ng;
        let mut cones = vec![
            SupportedConeT::ZeroConeT(k),
            SupportedConeT::NonnegativeConeT(n_ineq),
        ];
        for j in 0..n {
            rows.row(&[(t0 + j, -1.0)], 0.0);
            rows.row(&[], 1.0);
            rows.row(&[(j, -1.0)], 0.0);
            cones.push(SupportedConeT::PowerConeT(1.0 / p));
        }
        let mut q = vec![0.0; nz];
        q[t0..t0 + n].copy_from_slice(prob.w);
        let (s, z, _) = run(nz, CscMatrix::zeros((nz, nz)), q, &rows, &cones)?;
        (s, z)
    };
    if !solved(status) {
        return Ok(None);
    }
    let x: Vec<f64> = (0..n).map(|j| z[j].clamp(prob.lb[j], prob.ub[j])).collect();
    let y = z[n..n + ng].to_vec();
    let cost = super::power_cost(prob.w, &x, p);
    Ok(Some((x, y, cost)))
}
