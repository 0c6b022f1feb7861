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
//! quadratically. The system is solved by a symmetric eigen-decomposition pseudo-inverse, so
//! redundant constraints (all pairwise distances of a rigid body) are handled. Each frame starts
//! from its own measurement with the multipliers of the previous frame (warm start).
//!
//! Rigid bodies are expanded into all pairwise distances of their points. Their lengths come from a
//! template frame — the frame whose pairwise distances are closest (least squares) to the trial
//! means — so that the lengths are those of a realisable shape (trial means of the pairwise
//! distances of a noisy cluster generally are not).

use crate::error::KinError;
use crate::linalg::sym_pinv_solve;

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
}

impl Default for ConsistencyOptions {
    fn default() -> Self {
        Self {
            max_iterations: 50,
            tolerance: 1e-12,
        }
    }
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
    let nv = np * D;
    let m = cons.len();
    let n = nv + m;
    let mut kkt = vec![0.0; n * n];
    let mut rhs = vec![0.0; n];
    let mut evec = vec![0.0; n * n];
    let mut tmp = vec![0.0; n];
    let mut r = vec![0.0; nv];
    let mut meas = vec![0.0; nv];
    let mut lam = vec![0.0; m];
    let mut dvec = vec![0.0; m * D];
    let mut max_it = 0;
    for f in 0..nf {
        for j in 0..np {
            for d in 0..D {
                meas[j * D + d] = points[j][f][d];
                r[j * D + d] = points[j][f][d];
            }
        }
        let mut converged = false;
        let mut violation = f64::INFINITY;
        let mut it = 0;
        while it <= opts.max_iterations {
            // residuals and gradient of the Lagrangian
            violation = 0.0;
            for (k, &(a, b, len)) in cons.iter().enumerate() {
                let mut s = 0.0;
                for d in 0..D {
                    let v = r[a * D + d] - r[b * D + d];
                    dvec[k * D + d] = v;
                    s += v * v;
                }
                rhs[nv + k] = -0.5 * (s - len * len);
                violation = violation.max((s.sqrt() - len).abs());
            }
            for i in 0..nv {
                rhs[i] = -(r[i] - meas[i]);
            }
            for (k, &(a, b, _)) in cons.iter().enumerate() {
                for d in 0..D {
                    let g = lam[k] * dvec[k * D + d];
                    rhs[a * D + d] -= g;
                    rhs[b * D + d] += g;
                }
            }
            let stationarity = rhs[..nv].iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
            if violation <= opts.tolerance && stationarity <= opts.tolerance {
                converged = true;
                break;
            }
            if it == opts.max_iterations {
                break;
            }
            // KKT matrix
            kkt.iter_mut().for_each(|v| *v = 0.0);
            for i in 0..nv {
                kkt[i * n + i] = 1.0;
            }
            for (k, &(a, b, _)) in cons.iter().enumerate() {
                let l = lam[k];
                for d in 0..D {
                    let (ia, ib) = (a * D + d, b * D + d);
                    kkt[ia * n + ia] += l;
                    kkt[ib * n + ib] += l;
                    kkt[ia * n + ib] -= l;
                    kkt[ib * n + ia] -= l;
                    let g = dvec[k * D + d];
                    let row = nv + k;
                    kkt[row * n + ia] = g;
                    kkt[ia * n + row] = g;
                    kkt[row * n + ib] = -g;
                    kkt[ib * n + row] = -g;
                }
            }
            sym_pinv_solve(&mut kkt, &mut rhs, &mut evec, &mut tmp, n, 1e-13);
            for i in 0..nv {
                r[i] += rhs[i];
            }
            for k in 0..m {
                lam[k] += rhs[nv + k];
            }
            if !r.iter().all(|v| v.is_finite()) {
                break;
            }
            it += 1;
        }
        if !converged {
            return Err(KinError::NoConvergence {
                frame: f,
                iterations: it,
                violation,
            });
        }
        max_it = max_it.max(it);
        for j in 0..np {
            for d in 0..D {
                out[j][f][d] = r[j * D + d];
            }
        }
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
    })
}
