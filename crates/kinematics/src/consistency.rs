//! Kinematic consistency: per frame, the positions `r` closest to the measured `r_meas` in the
//! least-squares sense subject to fixed distances,
//!
//! ```text
//! minimise ½ Σ_j |r_j − r_meas,j|²   subject to   c_k(r) = ½(|r_a − r_b|² − L_k²) = 0  for every link k.
//! ```
//!
//! (Seed 002 §4; the same idea as the "kinematically consistent" landmark sets of natural-coordinate
//! formulations, e.g. García de Jalón & Bayo, *Kinematic and Dynamic Simulation of Multibody
//! Systems*, 1994, ch. 3.) Solved by Lagrange–Newton iteration on the KKT conditions
//!
//! ```text
//! [ I + Σ λ_k ∇²c_k   Jᵀ ] [Δr]     [ r − r_meas + Jᵀλ ]
//! [ J                 0  ] [Δλ] = − [ c(r)             ]
//! ```
//!
//! (`J` the constraint Jacobian, `∇²c_k` constant for distance constraints), which converges
//! quadratically. The system is singular when constraints are redundant (all pairwise distances
//! of a rigid body); each step is its minimum-norm (pseudo-inverse) solution. The default route
//! ([`ConsistencySolver::Schur`]) computes that step through the `N × N` Hessian (N points; it is
//! `(I + Ω(λ)) ⊗ I_D`, `Ω` the weighted Laplacian of the constraint graph) and the `M × M` Schur
//! complement on the multipliers with a rank-revealing pivoted Cholesky; the original dense
//! eigen-decomposition of the whole KKT matrix ([`ConsistencySolver::DensePinv`]) is kept as the
//! reference. Both follow the same iterates (equal to rounding: the test suite checks 1e-10 m on
//! both body44 examples and on synthetic noisy frames; they agree to about 1e-15 m). The body44
//! jump's consistency costs some 40–65 µs per frame instead of about 30 ms. Each
//! frame starts from its own measurement with the multipliers of the previous frame (warm start).
//!
//! Rigid bodies are expanded into all pairwise distances of their points. Their lengths come from a
//! template frame — the frame whose pairwise distances are closest (least squares) to the trial
//! means — so that the lengths are those of a realisable shape (trial means of the pairwise
//! distances of a noisy cluster generally are not).

// Dense index arithmetic mirrors the matrix formulas; the negated comparisons reject NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

use crate::error::KinError;
use crate::linalg::{cholesky, cholesky_inverse, psd_pinv_solve, sym_pinv_solve};

/// A rigid link: the distance between points `a` and `b` is fixed to `length` (m), or to the trial
/// mean of the measured distance when `length` is `None`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    /// First point index.
    pub a: usize,
    /// Second point index.
    pub b: usize,
    /// Fixed length (m); `None` = trial mean.
    pub length: Option<f64>,
}

impl Link {
    /// Link with the length taken as the trial mean of the measured distance.
    pub fn new(a: usize, b: usize) -> Self {
        Self { a, b, length: None }
    }
    /// Link with a given length (m).
    pub fn with_length(a: usize, b: usize, length: f64) -> Self {
        Self {
            a,
            b,
            length: Some(length),
        }
    }
}

/// A rigid body: a group of points whose pairwise distances are all fixed (shape from the
/// template frame, see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBody {
    /// Point indices (at least 2).
    pub points: Vec<usize>,
}

/// Iteration controls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConsistencyOptions {
    /// Maximum Newton iterations per frame (default 50).
    pub max_iterations: usize,
    /// Convergence: every | |r_a − r_b| − L | and every component of the Lagrangian gradient below
    /// this (m; default 1e-12).
    pub tolerance: f64,
    /// Linear solver of the Newton step (default [`ConsistencySolver::Schur`]).
    pub solver: ConsistencySolver,
}

impl Default for ConsistencyOptions {
    fn default() -> Self {
        Self {
            max_iterations: 50,
            tolerance: 1e-12,
            solver: ConsistencySolver::Schur,
        }
    }
}

/// How the Newton step's KKT system is solved. Both routes compute the same step (the
/// minimum-norm solution of the singular KKT system), so they follow the same iterates and stop
/// at the same iteration, up to rounding.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ConsistencySolver {
    /// Elimination of the position step. The Hessian of the Lagrangian is `H = (I + Ω(λ)) ⊗ I_D`
    /// with `Ω` the `N × N` weighted graph Laplacian of the constraints (N points), factorised by
    /// Cholesky; the multiplier step is the minimum-norm solution of the `M × M` Schur complement
    /// system `J H⁻¹ Jᵀ Δλ = J H⁻¹ g + c`, by Cholesky with diagonal pivoting (which finds the
    /// rank: the independent subset of the redundant rigid-body distances). Cost per iteration
    /// O(N³ + M²(D + 1) + M³/3) instead of the O(60 (ND + M)³) of the eigen-decomposition. An
    /// iteration where `I + Ω` is not positive definite (large multipliers of short links far
    /// from the constraint set) is done by the reference route instead; see
    /// [`ConsistencyReport::fallback_frames`].
    #[default]
    Schur,
    /// The whole `(ND + M)`-square KKT matrix solved by a symmetric (cyclic Jacobi)
    /// eigen-decomposition pseudo-inverse: the original route, kept as the reference.
    DensePinv,
}

/// Length statistics of one distance constraint over the trial.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkStats {
    /// First point.
    pub a: usize,
    /// Second point.
    pub b: usize,
    /// The imposed length L (m).
    pub length: f64,
    /// max over frames of | |r_a − r_b| − L | (m).
    pub max_abs_deviation: f64,
    /// max − min over frames of |r_a − r_b| (m).
    pub range: f64,
}

/// How far one point was moved by the correction, over the trial.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointStats {
    /// Largest |r − r_meas| (m).
    pub max: f64,
    /// Root mean square of |r − r_meas| over frames (m).
    pub rms: f64,
}

/// Result of [`make_consistent`].
#[derive(Clone, Debug, PartialEq)]
pub struct ConsistencyReport<const D: usize> {
    /// Corrected positions, layout `[point][frame]` like the input.
    pub points: Vec<Vec<[f64; D]>>,
    /// Constraint statistics of the measured data: user links first (in order), then the pairs of
    /// each rigid body (`(i, j)` with i < j in the body's order).
    pub before: Vec<LinkStats>,
    /// The same statistics after correction.
    pub after: Vec<LinkStats>,
    /// Displacement statistics per point.
    pub displacement: Vec<PointStats>,
    /// Largest number of Newton iterations any frame needed.
    pub max_iterations_used: usize,
    /// Frames where at least one Newton iteration of the [`ConsistencySolver::Schur`] route had
    /// to be done by the dense reference step (0 with [`ConsistencySolver::DensePinv`]).
    pub fallback_frames: usize,
}

fn dist<const D: usize>(p: &[f64; D], q: &[f64; D]) -> f64 {
    p.iter()
        .zip(q)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt()
}

fn stats<const D: usize>(points: &[Vec<[f64; D]>], cons: &[(usize, usize, f64)]) -> Vec<LinkStats> {
    cons.iter()
        .map(|&(a, b, length)| {
            let (mut lo, mut hi, mut dev) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
            for (pa, pb) in points[a].iter().zip(&points[b]) {
                let d = dist(pa, pb);
                lo = lo.min(d);
                hi = hi.max(d);
                dev = dev.max((d - length).abs());
            }
            LinkStats {
                a,
                b,
                length,
                max_abs_deviation: dev,
                range: hi - lo,
            }
        })
        .collect()
}

/// The inputs of one [`make_consistent`] call, kept by the runs that make one (the 3D runs keep
/// theirs in their results) so that the step can be re-run on the same real frames: benches,
/// diagnostics, the comparison of solver routes.
#[derive(Clone, Debug, PartialEq)]
pub struct ConsistencyProblem<const D: usize> {
    /// `points[j][f]`, as [`make_consistent`] takes them (m).
    pub points: Vec<Vec<[f64; D]>>,
    /// Fixed distances.
    pub links: Vec<Link>,
    /// Rigid groups.
    pub bodies: Vec<RigidBody>,
    /// Options of the call.
    pub options: ConsistencyOptions,
}

impl<const D: usize> ConsistencyProblem<D> {
    /// `(the kept inputs) => (the same report the run got)`.
    pub fn solve(&self) -> Result<ConsistencyReport<D>, KinError> {
        make_consistent(&self.points, &self.links, &self.bodies, &self.options)
    }
    /// Frames of the problem.
    pub fn frames(&self) -> usize {
        self.points.first().map_or(0, |p| p.len())
    }
}

/// Makes the landmark trajectories kinematically consistent.
///
/// `points[j][f]` is the measured position of point `j` at frame `f` (`D` = 2 or 3 coordinates, m);
/// every point must have the same number of frames and finite coordinates (fill gaps first).
/// `links` fix distances between pairs; `bodies` fix all pairwise distances of groups.
///
/// # Errors
/// Shape mismatch, bad point index, non-finite coordinate (point and frame named), non-positive
/// given length, or no convergence at a frame (e.g. contradictory lengths).
pub fn make_consistent<const D: usize>(
    points: &[Vec<[f64; D]>],
    links: &[Link],
    bodies: &[RigidBody],
    opts: &ConsistencyOptions,
) -> Result<ConsistencyReport<D>, KinError> {
    make_consistent_with_progress(points, links, bodies, opts, &mut |_, _| {})
}

/// [`make_consistent`] that calls `progress(done, total)` after each frame (`total` = number of
/// frames), e.g. to draw a progress bar; the library itself never prints.
///
/// # Errors
/// As [`make_consistent`].
pub fn make_consistent_with_progress<const D: usize>(
    points: &[Vec<[f64; D]>],
    links: &[Link],
    bodies: &[RigidBody],
    opts: &ConsistencyOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<ConsistencyReport<D>, KinError> {
    let np = points.len();
    if np == 0 {
        return Err(KinError::TooFew {
            what: "points",
            min: 1,
            found: 0,
        });
    }
    let nf = points[0].len();
    for (j, p) in points.iter().enumerate() {
        if p.len() != nf {
            return Err(KinError::Shape(format!(
                "point {j} has {} frames, point 0 has {nf}",
                p.len()
            )));
        }
        for (f, r) in p.iter().enumerate() {
            if r.iter().any(|v| !v.is_finite()) {
                return Err(KinError::NonFinite { point: j, frame: f });
            }
        }
    }
    if !(opts.tolerance > 0.0) || opts.max_iterations == 0 {
        return Err(KinError::InvalidParameter {
            name: "ConsistencyOptions",
            reason: "tolerance > 0 and max_iterations ≥ 1 required".into(),
        });
    }
    let check_pair =
        |what: &'static str, index: usize, a: usize, b: usize| -> Result<(), KinError> {
            if a >= np || b >= np {
                return Err(KinError::InvalidConstraint {
                    what,
                    index,
                    reason: format!(
                        "point index {} out of range (there are {np} points)",
                        a.max(b)
                    ),
                });
            }
            if a == b {
                return Err(KinError::InvalidConstraint {
                    what,
                    index,
                    reason: format!("connects point {a} to itself"),
                });
            }
            Ok(())
        };
    let mut cons: Vec<(usize, usize, f64)> = Vec::new();
    for (k, l) in links.iter().enumerate() {
        check_pair("link", k, l.a, l.b)?;
        let length = match l.length {
            Some(len) if len.is_finite() && len > 0.0 => len,
            Some(len) => {
                return Err(KinError::InvalidConstraint {
                    what: "link",
                    index: k,
                    reason: format!("length {len} is not a finite positive number"),
                })
            }
            None => {
                if nf == 0 {
                    return Err(KinError::TooFew {
                        what: "frames (to average a link length)",
                        min: 1,
                        found: 0,
                    });
                }
                points[l.a]
                    .iter()
                    .zip(&points[l.b])
                    .map(|(p, q)| dist(p, q))
                    .sum::<f64>()
                    / nf as f64
            }
        };
        cons.push((l.a, l.b, length));
    }
    for (k, body) in bodies.iter().enumerate() {
        if body.points.len() < 2 {
            return Err(KinError::InvalidConstraint {
                what: "rigid body",
                index: k,
                reason: "needs at least 2 points".into(),
            });
        }
        let mut pairs = Vec::new();
        for (i, &a) in body.points.iter().enumerate() {
            for &b in &body.points[i + 1..] {
                check_pair("rigid body", k, a, b)?;
                pairs.push((a, b));
            }
        }
        if nf == 0 {
            continue;
        }
        let means: Vec<f64> = pairs
            .iter()
            .map(|&(a, b)| {
                points[a]
                    .iter()
                    .zip(&points[b])
                    .map(|(p, q)| dist(p, q))
                    .sum::<f64>()
                    / nf as f64
            })
            .collect();
        let template = (0..nf)
            .min_by(|&f, &g| {
                let e = |f: usize| {
                    pairs
                        .iter()
                        .zip(&means)
                        .map(|(&(a, b), m)| (dist(&points[a][f], &points[b][f]) - m).powi(2))
                        .sum::<f64>()
                };
                e(f).total_cmp(&e(g))
            })
            .expect("nf > 0");
        for &(a, b) in &pairs {
            cons.push((a, b, dist(&points[a][template], &points[b][template])));
        }
    }

    let before = stats(points, &cons);
    let mut out: Vec<Vec<[f64; D]>> = points.to_vec();
    let mut ws = Work::new(np, D, cons.len());
    let mut max_it = 0;
    let mut fallback = 0;
    for f in 0..nf {
        for j in 0..np {
            for d in 0..D {
                ws.meas[j * D + d] = points[j][f][d];
            }
        }
        let res = newton_frame::<D>(&cons, np, &mut ws, opts);
        let it = match res {
            Ok(it) => it,
            Err((iterations, violation)) => {
                return Err(KinError::NoConvergence {
                    frame: f,
                    iterations,
                    violation,
                })
            }
        };
        max_it = max_it.max(it);
        if ws.dense_steps > 0 && opts.solver == ConsistencySolver::Schur {
            fallback += 1;
        }
        for j in 0..np {
            for d in 0..D {
                out[j][f][d] = ws.r[j * D + d];
            }
        }
        progress(f + 1, nf);
    }
    let after = stats(&out, &cons);
    let displacement = (0..np)
        .map(|j| {
            let (mut mx, mut ss) = (0.0f64, 0.0);
            for f in 0..nf {
                let e = dist(&out[j][f], &points[j][f]);
                mx = mx.max(e);
                ss += e * e;
            }
            PointStats {
                max: mx,
                rms: if nf > 0 { (ss / nf as f64).sqrt() } else { 0.0 },
            }
        })
        .collect();
    Ok(ConsistencyReport {
        points: out,
        before,
        after,
        displacement,
        max_iterations_used: max_it,
        fallback_frames: fallback,
    })
}

/// Scratch of the per-frame iteration, allocated once per call (the frame loop allocates nothing).
struct Work {
    /// Measured and current positions, `[point * D + d]`.
    meas: Vec<f64>,
    r: Vec<f64>,
    /// Multipliers, warm-started from the previous frame.
    lam: Vec<f64>,
    /// `r_a − r_b` per constraint, `[k * D + d]`.
    dvec: Vec<f64>,
    /// Negative Lagrangian gradient (`nv`) then `−c` (`m`).
    rhs: Vec<f64>,
    // dense reference route
    kkt: Vec<f64>,
    evec: Vec<f64>,
    tmp: Vec<f64>,
    // Schur route
    hs: Vec<f64>,
    ginv: Vec<f64>,
    col: Vec<f64>,
    u: Vec<f64>,
    w: Vec<f64>,
    schur: Vec<f64>,
    bs: Vec<f64>,
    perm: Vec<usize>,
    mtmp: Vec<f64>,
    gram: Vec<f64>,
    /// `G[a_k, ·] − G[b_k, ·]` per constraint (`M × N`).
    wk: Vec<f64>,
    /// Iterations of the current frame done by the dense route.
    dense_steps: usize,
}

impl Work {
    fn new(np: usize, dim: usize, m: usize) -> Work {
        let nv = np * dim;
        let n = nv + m;
        // the dense matrices serve the reference route and the fallback step of the Schur route
        // (allocated here so that the frame loop never allocates)
        Work {
            meas: vec![0.0; nv],
            r: vec![0.0; nv],
            lam: vec![0.0; m],
            dvec: vec![0.0; m * dim],
            rhs: vec![0.0; n],
            kkt: vec![0.0; n * n],
            evec: vec![0.0; n * n],
            tmp: vec![0.0; n],
            hs: vec![0.0; np * np],
            ginv: vec![0.0; np * np],
            col: vec![0.0; np],
            u: vec![0.0; nv],
            w: vec![0.0; nv],
            schur: vec![0.0; m * m],
            bs: vec![0.0; m],
            perm: vec![0; m],
            mtmp: vec![0.0; m],
            gram: vec![0.0; m * m],
            wk: vec![0.0; m * np],
            dense_steps: 0,
        }
    }
}

/// One frame of Lagrange–Newton iteration from `r = meas` and the multipliers in `ws.lam`.
///
/// (measured positions, constraints, warm multipliers) => (consistent positions in `ws.r`,
/// multipliers in `ws.lam`); `Ok(iterations)` or `Err((iterations, max violation))`.
fn newton_frame<const D: usize>(
    cons: &[(usize, usize, f64)],
    np: usize,
    ws: &mut Work,
    opts: &ConsistencyOptions,
) -> Result<usize, (usize, f64)> {
    let nv = np * D;
    let m = cons.len();
    ws.r.copy_from_slice(&ws.meas);
    ws.dense_steps = 0;
    let mut violation;
    let mut it = 0;
    loop {
        // (r, λ) => (r_a − r_b, −c, −∇L, violation, stationarity)
        violation = 0.0f64;
        for (k, &(a, b, len)) in cons.iter().enumerate() {
            let mut s = 0.0;
            for d in 0..D {
                let v = ws.r[a * D + d] - ws.r[b * D + d];
                ws.dvec[k * D + d] = v;
                s += v * v;
            }
            ws.rhs[nv + k] = -0.5 * (s - len * len);
            violation = violation.max((s.sqrt() - len).abs());
        }
        for i in 0..nv {
            ws.rhs[i] = -(ws.r[i] - ws.meas[i]);
        }
        for (k, &(a, b, _)) in cons.iter().enumerate() {
            for d in 0..D {
                let g = ws.lam[k] * ws.dvec[k * D + d];
                ws.rhs[a * D + d] -= g;
                ws.rhs[b * D + d] += g;
            }
        }
        let stationarity = ws.rhs[..nv].iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
        if violation <= opts.tolerance && stationarity <= opts.tolerance {
            return Ok(it);
        }
        if it == opts.max_iterations || violation.is_nan() || stationarity.is_nan() {
            return Err((it, violation));
        }
        // (r, λ, −∇L, −c) => (Δr, Δλ) in rhs: the same minimum-norm Newton step by either route
        if opts.solver == ConsistencySolver::DensePinv || !schur_step::<D>(cons, np, ws) {
            dense_step::<D>(cons, nv, ws);
            ws.dense_steps += 1;
        }
        // the step is in rhs: Δr then Δλ
        for i in 0..nv {
            ws.r[i] += ws.rhs[i];
        }
        for k in 0..m {
            ws.lam[k] += ws.rhs[nv + k];
        }
        it += 1;
        if !ws.r.iter().all(|v| v.is_finite()) {
            return Err((it, violation));
        }
    }
}

/// Reference step: (dense KKT matrix of r, λ; right-hand side) => (minimum-norm step in
/// `ws.rhs`) by eigen-decomposition pseudo-inverse.
fn dense_step<const D: usize>(cons: &[(usize, usize, f64)], nv: usize, ws: &mut Work) {
    let n = nv + cons.len();
    let kkt = &mut ws.kkt;
    kkt.iter_mut().for_each(|v| *v = 0.0);
    for i in 0..nv {
        kkt[i * n + i] = 1.0;
    }
    for (k, &(a, b, _)) in cons.iter().enumerate() {
        let l = ws.lam[k];
        for d in 0..D {
            let (ia, ib) = (a * D + d, b * D + d);
            kkt[ia * n + ia] += l;
            kkt[ib * n + ib] += l;
            kkt[ia * n + ib] -= l;
            kkt[ib * n + ia] -= l;
            let g = ws.dvec[k * D + d];
            let row = nv + k;
            kkt[row * n + ia] = g;
            kkt[ia * n + row] = g;
            kkt[row * n + ib] = -g;
            kkt[ib * n + row] = -g;
        }
    }
    sym_pinv_solve(kkt, &mut ws.rhs, &mut ws.evec, &mut ws.tmp, n, 1e-13);
}

/// Schur-complement step. With `g` = −∇ₓL and `c` the constraint values, the KKT system
/// `H Δr + Jᵀ Δλ = g`, `J Δr = −c` with `H = (I + Ω) ⊗ I_D` is solved as
///
/// ```text
/// (Ω, λ) => G = (I + Ω)⁻¹            N × N Cholesky, then the inverse
/// (G, J, g, c) => S = J H⁻¹ Jᵀ,  s = J H⁻¹ g + c
/// (S, s) => Δλ = S⁺ s                 pivoted Cholesky, minimum-norm solution
/// (G, g, J, Δλ) => Δr = H⁻¹ (g − Jᵀ Δλ)
/// ```
///
/// This is the reference's step: with `H` positive definite the null space of the KKT matrix is
/// `{(0, μ) : Jᵀ μ = 0}`, so its pseudo-inverse solution replaces `c` by its projection on
/// range(J) and takes `Δλ ∈ range(J)` = range(S), which is `S⁺ s` (the part of `c` outside
/// range(J) is annihilated by `S⁺` too). Returns `false` (no step) when `I + Ω` is not positive
/// definite or `S` not semi-definite.
fn schur_step<const D: usize>(cons: &[(usize, usize, f64)], np: usize, ws: &mut Work) -> bool {
    let nv = np * D;
    let m = cons.len();
    let hs = &mut ws.hs;
    hs.iter_mut().for_each(|v| *v = 0.0);
    for i in 0..np {
        hs[i * np + i] = 1.0;
    }
    for (k, &(a, b, _)) in cons.iter().enumerate() {
        let l = ws.lam[k];
        hs[a * np + a] += l;
        hs[b * np + b] += l;
        hs[a * np + b] -= l;
        hs[b * np + a] -= l;
    }
    if !cholesky(hs, np) {
        return false;
    }
    cholesky_inverse(hs, &mut ws.ginv, &mut ws.col, np);
    let g = &ws.ginv;
    // u = H⁻¹ (−∇L)
    for i in 0..np {
        let mut acc = [0.0; D];
        for (j, &gij) in g[i * np..i * np + np].iter().enumerate() {
            for d in 0..D {
                acc[d] += gij * ws.rhs[j * D + d];
            }
        }
        ws.u[i * D..i * D + D].copy_from_slice(&acc);
    }
    // rows of G for each constraint, W_k = G[a_k, ·] − G[b_k, ·]
    for (k, &(a, b, _)) in cons.iter().enumerate() {
        let (ga, gb) = (&g[a * np..a * np + np], &g[b * np..b * np + np]);
        for ((w, &x), &y) in ws.wk[k * np..k * np + np].iter_mut().zip(ga).zip(gb) {
            *w = x - y;
        }
    }
    for (k, &(a, b, _)) in cons.iter().enumerate() {
        let dk = &ws.dvec[k * D..k * D + D];
        let mut s = 0.0;
        for d in 0..D {
            s += dk[d] * (ws.u[a * D + d] - ws.u[b * D + d]);
        }
        // J H⁻¹ g + c, and rhs holds −c
        ws.bs[k] = s - ws.rhs[nv + k];
        // lower triangle of S (all psd_pinv_solve reads)
        let wk = &ws.wk[k * np..k * np + np];
        for (l, &(al, bl, _)) in cons.iter().enumerate().take(k + 1) {
            let dl = &ws.dvec[l * D..l * D + D];
            let mut dot = 0.0;
            for d in 0..D {
                dot += dk[d] * dl[d];
            }
            ws.schur[k * m + l] = dot * (wk[al] - wk[bl]);
        }
    }
    if psd_pinv_solve(
        &mut ws.schur,
        &mut ws.bs,
        &mut ws.perm,
        &mut ws.mtmp,
        &mut ws.gram,
        m,
        1e-12,
    )
    .is_none()
    {
        return false;
    }
    // w = g − Jᵀ Δλ, Δr = H⁻¹ w
    ws.w.copy_from_slice(&ws.rhs[..nv]);
    for (k, &(a, b, _)) in cons.iter().enumerate() {
        for d in 0..D {
            let v = ws.bs[k] * ws.dvec[k * D + d];
            ws.w[a * D + d] -= v;
            ws.w[b * D + d] += v;
        }
    }
    for i in 0..np {
        let mut acc = [0.0; D];
        for (j, &gij) in g[i * np..i * np + np].iter().enumerate() {
            for d in 0..D {
                acc[d] += gij * ws.w[j * D + d];
            }
        }
        ws.rhs[i * D..i * D + D].copy_from_slice(&acc);
    }
    ws.rhs[nv..nv + m].copy_from_slice(&ws.bs[..m]);
    true
}
