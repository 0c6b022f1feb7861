//! Inverse dynamics in natural coordinates: Lagrange multipliers → net torques and reactions.
//!
//! Seed 002 eq. (3.4): `M q̈ + Φ_qᵀ λ = g`. With the kinematics known, the multipliers solve
//! `Φ_qᵀ λ = f`, `f = g − (generalised inertia force)`. The constraint set has exactly as many
//! equations as coordinates (rigid + 6 per joint, the root's 6 drivers included), so λ is unique.
//!
//! ## A solve that follows the tree, without fill-in
//! Body `b`'s block row of `Φ_qᵀ λ = f` involves only its own constraints (rigid, its proximal
//! joint's 3 point + 3 orientation equations: `n_b` unknowns for `n_b` equations) and the joint
//! constraints of its children, which also depend on `q_b`. Sweeping from the leaves to the root,
//! the children's multipliers are known when body `b` is reached, so each body costs one dense
//! `n_b × n_b` (12 or 9) solve; nothing else is ever formed. This is the natural-coordinate
//! counterpart of the backward pass of recursive Newton–Euler.
//!
//! ## Results and signs
//! For the proximal joint of each body ([`JointResult`]):
//! * `torque[k]` (N·m) = `−ρ λ_k`, the generalised force of the joint angle θ_k: the moment the
//!   proximal segment exerts on the distal one, projected on the rotation axis e_k (e1 proximal,
//!   e2 floating, e3 distal; positive in the positive, right-handed sense of θ_k). For locked
//!   angles it is the constraint (reaction) moment about that axis.
//! * `moment` (N·m, ground axes): the full moment on the distal body about the joint centre,
//!   `eᵢ · moment = torque[i]`.
//! * `force` (N, ground axes): the reaction force on the distal body (= the multiplier of the
//!   point-coincidence constraint `p_parent − r_i = 0`). For the root: the residual force and
//!   moment the ground would have to supply (zero for consistent data and loads).

use crate::error::{Natural3dError, Result};
use crate::kinematics::joint_frames_from_q;
use crate::model::{basis_rates, chain_to_q, BodyKind, Model, RIGID_PAIRS_A};
use nalgebra::{DMatrix, Matrix3, Vector3};

/// An external load on a body (ground axes): a force through a point plus a free moment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExternalLoad {
    /// Body index.
    pub body: usize,
    /// Force (N).
    pub force: Vector3<f64>,
    /// Point of application (m), e.g. the centre of pressure.
    pub point: Vector3<f64>,
    /// Free moment (N·m), e.g. the plate's vertical torque about the centre of pressure.
    pub moment: Vector3<f64>,
}

/// Loads at the proximal joint of one body.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct JointResult {
    /// Joint angles θ1, θ2, θ3 (rad), from the coordinates.
    pub angles: [f64; 3],
    /// Generalised forces of θ1, θ2, θ3 (N·m); see the module docs for the sign.
    pub torque: [f64; 3],
    /// Reaction force on the distal body (N, ground axes); root: residual force.
    pub force: Vector3<f64>,
    /// Moment on the distal body about the joint centre (N·m, ground axes); root: residual
    /// moment about the root origin.
    pub moment: Vector3<f64>,
}

/// Per-frame workspace and results (allocated once per model; per-frame calls allocate nothing).
#[derive(Clone, Debug)]
pub struct Data {
    /// Results per body's proximal joint.
    pub joints: Vec<JointResult>,
    /// Multipliers per body: `[rigid (6 or 3), point (3), orientation (3)]`.
    pub lambda: Vec<[f64; 12]>,
    x: Vec<[Vector3<f64>; 4]>,
    xdd: Vec<[Vector3<f64>; 4]>,
    drv: Vec<DriverTerms>,
    ext: Vec<[Vector3<f64>; 4]>,
    pframe: Vec<Matrix3<f64>>,
    dframe: Vec<Matrix3<f64>>,
}

impl Data {
    /// Workspace for `model`.
    pub fn new(model: &Model) -> Data {
        let n = model.bodies.len();
        Data {
            joints: vec![JointResult::default(); n],
            lambda: vec![[0.0; 12]; n],
            x: vec![[Vector3::zeros(); 4]; n],
            xdd: vec![[Vector3::zeros(); 4]; n],
            drv: vec![[[(0, 0, 0.0); 2]; 3]; n],
            ext: vec![[Vector3::zeros(); 4]; n],
            pframe: vec![Matrix3::identity(); n],
            dframe: vec![Matrix3::identity(); n],
        }
    }
}

/// x-space gradients of body `b`'s own constraints with respect to its own basis vectors:
/// `[rigid…, point x3, orientation x3]`; returns the count (`n_b`).
fn own_gradients(
    model: &Model,
    b: usize,
    x: &[Vector3<f64>; 4],
    pframe: &Matrix3<f64>,
    angles: [f64; 3],
    out: &mut [[Vector3<f64>; 4]; 12],
) -> usize {
    let body = &model.bodies[b];
    let z = Vector3::zeros();
    let mut n = 0;
    for &(a, c) in body.rigid_pairs() {
        let mut g = [z; 4];
        g[a] += x[c];
        g[c] += x[a];
        out[n] = g;
        n += 1;
    }
    let sign = if body.spec.joint.parent.is_none() {
        1.0
    } else {
        -1.0
    };
    for d in 0..3 {
        let mut g = [z; 4];
        g[0][d] = sign;
        out[n] = g;
        n += 1;
    }
    let seq = body.spec.joint.sequence;
    let ec = &body.joint_axes_child;
    for k in 0..3 {
        let (terms, _) = seq.driver(k, angles);
        let mut g = [z; 4];
        for &(kk, l, w) in &terms {
            if w != 0.0 {
                let ep = pframe.column(kk).into_owned();
                for bb in 1..4 {
                    g[bb] += ep * (w * ec[(l, bb - 1)]);
                }
            }
        }
        out[n] = g;
        n += 1;
    }
    n
}

/// x-space gradients of body `b`'s 6 joint constraints with respect to the *parent's* basis.
fn parent_gradients(
    model: &Model,
    b: usize,
    dframe: &Matrix3<f64>,
    angles: [f64; 3],
    out: &mut [[Vector3<f64>; 4]; 6],
) {
    let body = &model.bodies[b];
    let z = Vector3::zeros();
    for d in 0..3 {
        let mut g = [z; 4];
        for a in 0..4 {
            g[a][d] = body.joint_chat[a];
        }
        out[d] = g;
    }
    let seq = body.spec.joint.sequence;
    let ep = &body.joint_axes_parent;
    for k in 0..3 {
        let (terms, _) = seq.driver(k, angles);
        let mut g = [z; 4];
        for &(kk, l, w) in &terms {
            if w != 0.0 {
                let ed = dframe.column(l).into_owned();
                for a in 1..4 {
                    g[a] += ed * (w * ep[(kk, a - 1)]);
                }
            }
        }
        out[3 + k] = g;
    }
}

/// Generalised applied-minus-inertia force of body `b` in x-space: `Σ_b M̂_0a g + loads − Σ M̂_ab ẍ_b`.
fn body_force_x(
    model: &Model,
    b: usize,
    xdd: &[Vector3<f64>; 4],
    ext: &[Vector3<f64>; 4],
) -> [Vector3<f64>; 4] {
    let mh = &model.bodies[b].mhat;
    let mut h = [Vector3::zeros(); 4];
    for a in 0..4 {
        let mut v = model.gravity * mh[(0, a)] + ext[a];
        for c in 0..4 {
            v -= xdd[c] * mh[(a, c)];
        }
        h[a] = v;
    }
    h
}

/// Add the x-space generalised force of `load` on a body with current basis `x`.
fn add_load(x: &[Vector3<f64>; 4], load: &ExternalLoad, ext: &mut [Vector3<f64>; 4]) -> bool {
    let basis = Matrix3::from_columns(&[x[1], x[2], x[3]]);
    let Some(inv) = basis.try_inverse() else {
        return false;
    };
    let c = inv * (load.point - x[0]);
    ext[0] += load.force;
    for a in 0..3 {
        ext[a + 1] += load.force * c[a];
        // free moment: forces ½ T × g_a on x_a, g_a the dual basis (rows of B⁻¹): Σ x_a × f_a = T
        let g = inv.row(a).transpose();
        ext[a + 1] += load.moment.cross(&g) * 0.5;
    }
    true
}

fn check_shape(what: &str, got: usize, expected: usize) -> Result<()> {
    if got != expected {
        return Err(Natural3dError::Shape {
            what: what.into(),
            expected,
            got,
        });
    }
    Ok(())
}

/// Driver terms `(row, col, w)` of the three orientation constraints of one joint (see
/// [`crate::rot::Sequence::driver`]), evaluated once per frame.
type DriverTerms = [[(usize, usize, f64); 2]; 3];

/// World directions of the joint-frame axes (columns) from a body's basis `x` and the axis
/// coefficients `coef` (row k = axis k on `x1..x3`).
#[inline]
fn axes_from_basis(coef: &Matrix3<f64>, x: &[Vector3<f64>; 4]) -> Matrix3<f64> {
    Matrix3::from_columns(
        &[0, 1, 2].map(|k| x[1] * coef[(k, 0)] + x[2] * coef[(k, 1)] + x[3] * coef[(k, 2)]),
    )
}

/// `|det m| / Π |columns|` (1 for orthogonal columns, 0 when singular): the conditioning
/// measure reported in [`Natural3dError::Singular`].
#[inline]
fn normalised_det(m: &Matrix3<f64>) -> f64 {
    let p = m.column(0).norm() * m.column(1).norm() * m.column(2).norm();
    if p > 0.0 {
        m.determinant().abs() / p
    } else {
        0.0
    }
}

/// Smallest normalised determinant accepted for a body's blocks.
const MIN_NORMALISED_DET: f64 = 1e-10;

/// Inverse dynamics of one frame from consistent natural coordinates.
///
/// `(q, q̇, q̈, loads) => data.joints, data.lambda`. `q, qd, qdd` have [`Model::n_q`] entries
/// (m, m/s, m/s² for points; 1, 1/s, 1/s² for unit vectors) and must satisfy the position,
/// velocity and acceleration constraints (e.g. from [`crate::kinematics`]). `frame` is only
/// used in error messages.
///
/// ## The per-body solve (no fill-in, no 12 × 12 factorisation)
/// Body `b`'s block of `Φ_qᵀ λ = f` is solved in closed form from the structure of its own
/// constraint gradients, written in x-space (forces `h_0..h_3` conjugate to the basis vectors
/// `x_0..x_3`, children's joint multipliers already subtracted):
/// 1. only the joint-point constraint acts on `x_0` (the rigid and orientation constraints
///    involve `x_1..x_3` only, and the chain rule to `q_b` preserves the sum of the point rows),
///    so the reaction multiplier is `λ_p = ±h_0` — the force balance;
/// 2. the rigid constraints `x_a·x_c = const` exert no moment (`Σ_a x_a × g_a = 0` for their
///    symmetric gradients), so `m = Σ_a x_a × h_a` (which depends on `h` only through its chained
///    value, for both body kinds) equals `Σ_k λ_k Σ_terms w (e_lᴰ × e_kᴾ)` — a 3 × 3 system for
///    the three orientation multipliers: the moment balance about the joint;
/// 3. what remains on `x_1..x_3` is `X T` with `T` symmetric (`T_aa = 2λ_aa`, `T_ac = λ_ac`):
///    `T = X⁻¹ R` for three-point bodies, a 2 × 2 Gram solve for two-point bodies.
///
/// This gives the same multipliers as the dense solve (tests `tree = dense` to 1e-9 of the
/// largest multiplier) at a fraction of the cost.
///
/// # Errors
/// Shape mismatch, non-finite input, a load on a body that does not exist, or a singular block
/// ([`Natural3dError::Singular`], e.g. a Cardan gimbal lock: the normalised determinant of the
/// 3 × 3 orientation block, or of the body's basis, below 1e-10).
pub fn inverse_dynamics(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    loads: &[ExternalLoad],
    frame: usize,
) -> Result<()> {
    check_shape("q", q.len(), model.n_q)?;
    check_shape("qd", qd.len(), model.n_q)?;
    check_shape("qdd", qdd.len(), model.n_q)?;
    check_shape("data.joints", data.joints.len(), model.bodies.len())?;
    if let Some(i) = q.iter().chain(qd).chain(qdd).position(|v| !v.is_finite()) {
        return Err(Natural3dError::NonFinite {
            frame,
            what: format!("natural coordinate/rate index {}", i % model.n_q),
        });
    }
    // pass 1 (root → leaves): bases and their accelerations, joint frames, angles, driver terms
    for (b, body) in model.bodies.iter().enumerate() {
        let o = body.q_offset;
        let kind = body.spec.kind;
        let n = kind.n_coords();
        let (x, _xd, xdd) = basis_rates(kind, &q[o..o + n], &qd[o..o + n], &qdd[o..o + n]);
        data.x[b] = x;
        data.xdd[b] = xdd;
        let d = axes_from_basis(&body.joint_axes_child, &x);
        let p = match body.spec.joint.parent {
            None => body.joint_axes_parent.transpose(),
            Some(pa) => axes_from_basis(&body.joint_axes_parent, &data.x[pa]),
        };
        data.pframe[b] = p;
        data.dframe[b] = d;
        let seq = body.spec.joint.sequence;
        let th = seq.angles(&(p.transpose() * d));
        data.joints[b].angles = th;
        data.drv[b] = [0, 1, 2].map(|k| seq.driver(k, th).0);
        data.ext[b] = [Vector3::zeros(); 4];
    }
    for load in loads {
        if load.body >= model.bodies.len() {
            return Err(Natural3dError::Shape {
                what: "load body index".into(),
                expected: model.bodies.len(),
                got: load.body,
            });
        }
        if !(load
            .force
            .iter()
            .chain(load.point.iter())
            .chain(load.moment.iter())
            .all(|v| v.is_finite()))
        {
            return Err(Natural3dError::NonFinite {
                frame,
                what: format!(
                    "external load on body '{}'",
                    model.bodies[load.body].spec.name
                ),
            });
        }
        let x = data.x[load.body];
        add_load(&x, load, &mut data.ext[load.body]);
    }
    // pass 2: leaves → root
    for b in (0..model.bodies.len()).rev() {
        let body = &model.bodies[b];
        let kind = body.spec.kind;
        let x = data.x[b];
        let mut h = body_force_x(model, b, &data.xdd[b], &data.ext[b]);
        for &c in &body.children {
            let cb = &model.bodies[c];
            let nr = cb.spec.kind.n_rigid();
            let lam = &data.lambda[c];
            // point coincidence p_parent(ĉ) − r_i,child = 0: gradient ĉ_a 𝟙 on the parent's x_a
            let lp = Vector3::new(lam[nr], lam[nr + 1], lam[nr + 2]);
            for a in 0..4 {
                h[a] -= lp * cb.joint_chat[a];
            }
            // orientation: Σ w e_kᴾ·e_lᴰ, e_kᴾ = Σ_a ep[k, a−1] x_a
            let ed = &data.dframe[c];
            let ep = &cb.joint_axes_parent;
            for k in 0..3 {
                let lk = lam[nr + 3 + k];
                for &(kk, l, w) in &data.drv[c][k] {
                    if w != 0.0 {
                        let v = ed.column(l) * (w * lk);
                        for a in 1..4 {
                            h[a] -= v * ep[(kk, a - 1)];
                        }
                    }
                }
            }
        }
        let nr = kind.n_rigid();
        let sign = if body.spec.joint.parent.is_none() {
            1.0
        } else {
            -1.0
        };
        let mut lam = [0.0f64; 12];
        // 1. force balance
        for d in 0..3 {
            lam[nr + d] = sign * h[0][d];
        }
        // 2. moment balance: 3 × 3 system for the orientation multipliers
        let pf = &data.pframe[b];
        let df = &data.dframe[b];
        let drv = &data.drv[b];
        let m = x[1].cross(&h[1]) + x[2].cross(&h[2]) + x[3].cross(&h[3]);
        let mut a3 = Matrix3::zeros();
        for k in 0..3 {
            let mut col = Vector3::zeros();
            for &(kk, l, w) in &drv[k] {
                if w != 0.0 {
                    col += df.column(l).cross(&pf.column(kk)) * w;
                }
            }
            a3.set_column(k, &col);
        }
        let det_o = normalised_det(&a3);
        let lo = a3.try_inverse().map(|inv| inv * m);
        // 3. rigid multipliers from the remaining x-space force
        let ec = &body.joint_axes_child;
        let (det_b, rigid_ok) = match lo {
            None => (0.0, false),
            Some(lo) => {
                let mut r = [h[1], h[2], h[3]];
                for k in 0..3 {
                    lam[nr + 3 + k] = lo[k];
                    for &(kk, l, w) in &drv[k] {
                        if w != 0.0 {
                            let v = pf.column(kk) * (w * lo[k]);
                            for (a, ra) in r.iter_mut().enumerate() {
                                *ra -= v * ec[(l, a)];
                            }
                        }
                    }
                }
                match kind {
                    BodyKind::ThreePointsOneVector => {
                        let xm = Matrix3::from_columns(&[x[1], x[2], x[3]]);
                        let det = normalised_det(&xm);
                        match xm.try_inverse() {
                            Some(inv) => {
                                let t = inv * Matrix3::from_columns(&r);
                                for (i, &(a, c)) in RIGID_PAIRS_A.iter().enumerate() {
                                    lam[i] = if a == c {
                                        0.5 * t[(a - 1, a - 1)]
                                    } else {
                                        0.5 * (t[(a - 1, c - 1)] + t[(c - 1, a - 1)])
                                    };
                                }
                                (det, true)
                            }
                            None => (0.0, false),
                        }
                    }
                    BodyKind::TwoPointsOneVector => {
                        // chained residual on r_j − r_i and u, then r_a = T_1a x1 + T_2a x2
                        let r1 = r[0] + x[2].cross(&r[2]);
                        let r2 = r[1] + r[2].cross(&x[1]);
                        let (g11, g12, g22) = (x[1].dot(&x[1]), x[1].dot(&x[2]), x[2].dot(&x[2]));
                        let gdet = g11 * g22 - g12 * g12;
                        let det = if g11 > 0.0 && g22 > 0.0 {
                            (gdet / (g11 * g22)).max(0.0).sqrt()
                        } else {
                            0.0
                        };
                        if gdet > 0.0 {
                            let solve = |v: Vector3<f64>| {
                                let (b1, b2) = (x[1].dot(&v), x[2].dot(&v));
                                ((g22 * b1 - g12 * b2) / gdet, (g11 * b2 - g12 * b1) / gdet)
                            };
                            let (t11, t21) = solve(r1);
                            let (t12, t22) = solve(r2);
                            lam[0] = 0.5 * t11;
                            lam[1] = 0.5 * (t21 + t12);
                            lam[2] = 0.5 * t22;
                            (det, true)
                        } else {
                            (0.0, false)
                        }
                    }
                }
            }
        };
        let piv = det_o.min(det_b);
        if !rigid_ok || !(piv > MIN_NORMALISED_DET) || lam.iter().any(|v| !v.is_finite()) {
            return Err(Natural3dError::Singular {
                frame,
                body: body.spec.name.clone(),
                pivot: piv,
                angles_deg: data.joints[b].angles.map(f64::to_degrees),
            });
        }
        data.lambda[b] = lam;
        // results
        let th = data.joints[b].angles;
        let rho = crate::rot::Sequence::driver_gain(th);
        let torque = [0, 1, 2].map(|k| -rho * lam[nr + 3 + k]);
        let lp = Vector3::new(lam[nr], lam[nr + 1], lam[nr + 2]);
        let force = if body.spec.joint.parent.is_none() {
            -lp
        } else {
            lp
        };
        let ax = body.spec.joint.sequence.axes_in_proximal(th);
        let e = Matrix3::from_columns(&ax.map(|v| pf * v));
        let moment = e
            .transpose()
            .try_inverse()
            .map(|m| m * Vector3::from(torque))
            .unwrap_or(Vector3::repeat(f64::NAN));
        let jr = &mut data.joints[b];
        jr.torque = torque;
        jr.force = force;
        jr.moment = moment;
    }
    Ok(())
}

/// Constraint values `Φ(q)` (dense, for checks), for prescribed angles `phi[b]` of every joint
/// and the root translation `base_translation`. Order per body: rigid, point (3), orientation (3).
pub fn constraint_values(
    model: &Model,
    q: &[f64],
    phi: &[[f64; 3]],
    base_translation: Vector3<f64>,
) -> Vec<f64> {
    let mut out = Vec::with_capacity(model.n_constraints());
    for (b, body) in model.bodies.iter().enumerate() {
        let o = body.q_offset;
        let n = body.spec.kind.n_coords();
        let x = crate::model::basis_from_q(body.spec.kind, &q[o..o + n]);
        for (r, &(a, c)) in body.rigid_pairs().iter().enumerate() {
            out.push(x[a].dot(&x[c]) - body.rigid_ref[r]);
        }
        let pnt = match body.spec.joint.parent {
            None => x[0] - base_translation,
            Some(p) => {
                let pb = &model.bodies[p];
                let xp = crate::model::basis_from_q(
                    pb.spec.kind,
                    &q[pb.q_offset..pb.q_offset + pb.spec.kind.n_coords()],
                );
                (0..4)
                    .map(|a| xp[a] * body.joint_chat[a])
                    .sum::<Vector3<f64>>()
                    - x[0]
            }
        };
        out.extend_from_slice(pnt.as_slice());
        let (pf, df) = joint_frames_from_q(model, b, q);
        let r = pf.transpose() * df;
        for k in 0..3 {
            let (terms, c) = body.spec.joint.sequence.driver(k, phi[b]);
            out.push(terms.iter().map(|&(i, j, w)| w * r[(i, j)]).sum::<f64>() + c);
        }
    }
    out
}

/// Constraint Jacobian `Φ_q` (dense `n_constraints × n_q`, rows as in [`constraint_values`]),
/// assembled from the same per-body gradients the tree solve uses.
pub fn constraint_jacobian(model: &Model, q: &[f64], phi: &[[f64; 3]]) -> DMatrix<f64> {
    let mut jac = DMatrix::zeros(model.n_constraints(), model.n_q);
    let mut grads = [[Vector3::zeros(); 4]; 12];
    let mut pg = [[Vector3::zeros(); 4]; 6];
    let mut col = [0.0f64; 12];
    let mut row0 = 0;
    for (b, body) in model.bodies.iter().enumerate() {
        let o = body.q_offset;
        let n = body.spec.kind.n_coords();
        let x = crate::model::basis_from_q(body.spec.kind, &q[o..o + n]);
        let (pf, df) = joint_frames_from_q(model, b, q);
        let ng = own_gradients(model, b, &x, &pf, phi[b], &mut grads);
        for (r, g) in grads.iter().take(ng).enumerate() {
            chain_to_q(body.spec.kind, &x, g, &mut col[..n]);
            for i in 0..n {
                jac[(row0 + r, o + i)] = col[i];
            }
        }
        if let Some(p) = body.spec.joint.parent {
            let pb = &model.bodies[p];
            let np = pb.spec.kind.n_coords();
            let xp = crate::model::basis_from_q(pb.spec.kind, &q[pb.q_offset..pb.q_offset + np]);
            parent_gradients(model, b, &df, phi[b], &mut pg);
            let nr = body.spec.kind.n_rigid();
            for (e, g) in pg.iter().enumerate() {
                chain_to_q(pb.spec.kind, &xp, g, &mut col[..np]);
                for i in 0..np {
                    jac[(row0 + nr + e, pb.q_offset + i)] = col[i];
                }
            }
        }
        row0 += ng;
    }
    jac
}

/// The right-hand side `f = g − (generalised inertia force)` of `Φ_qᵀ λ = f` (dense, for checks).
pub fn generalized_forces(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    loads: &[ExternalLoad],
) -> Vec<f64> {
    let mut f = vec![0.0; model.n_q];
    for (b, body) in model.bodies.iter().enumerate() {
        let o = body.q_offset;
        let n = body.spec.kind.n_coords();
        let (x, _, xdd) = basis_rates(body.spec.kind, &q[o..o + n], &qd[o..o + n], &qdd[o..o + n]);
        let mut ext = [Vector3::zeros(); 4];
        for l in loads.iter().filter(|l| l.body == b) {
            add_load(&x, l, &mut ext);
        }
        let h = body_force_x(model, b, &xdd, &ext);
        chain_to_q(body.spec.kind, &x, &h, &mut f[o..o + n]);
    }
    f
}

/// Kinetic energy `½ Σ ∫ |ṗ|² dm` (J) from natural coordinates and rates (for checks).
pub fn kinetic_energy(model: &Model, q: &[f64], qd: &[f64]) -> f64 {
    let mut t = 0.0;
    for body in &model.bodies {
        let o = body.q_offset;
        let n = body.spec.kind.n_coords();
        let (_, xd, _) = basis_rates(body.spec.kind, &q[o..o + n], &qd[o..o + n], &qd[o..o + n]);
        for a in 0..4 {
            for c in 0..4 {
                t += 0.5 * body.mhat[(a, c)] * xd[a].dot(&xd[c]);
            }
        }
    }
    t
}
