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
use crate::model::{basis_rates, chain_to_q, Model};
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

/// Solve `a y = r` (n ≤ 12) in place by Gaussian elimination with partial pivoting; returns the
/// smallest relative pivot.
fn solve_small(a: &mut [[f64; 12]; 12], r: &mut [f64; 12], n: usize) -> f64 {
    let mut scale = 0.0f64;
    for i in 0..n {
        for j in 0..n {
            scale = scale.max(a[i][j].abs());
        }
    }
    let mut minpiv = f64::INFINITY;
    for col in 0..n {
        let mut p = col;
        for i in col + 1..n {
            if a[i][col].abs() > a[p][col].abs() {
                p = i;
            }
        }
        a.swap(col, p);
        r.swap(col, p);
        let piv = a[col][col];
        minpiv = minpiv.min(piv.abs() / scale);
        if piv == 0.0 {
            return 0.0;
        }
        for i in col + 1..n {
            let f = a[i][col] / piv;
            if f != 0.0 {
                for j in col..n {
                    a[i][j] -= f * a[col][j];
                }
                r[i] -= f * r[col];
            }
        }
    }
    for col in (0..n).rev() {
        let mut s = r[col];
        for j in col + 1..n {
            s -= a[col][j] * r[j];
        }
        r[col] = s / a[col][col];
    }
    minpiv
}

/// Inverse dynamics of one frame from consistent natural coordinates.
///
/// `(q, q̇, q̈, loads) => data.joints, data.lambda`. `q, qd, qdd` have [`Model::n_q`] entries
/// (m, m/s, m/s² for points; 1, 1/s, 1/s² for unit vectors) and must satisfy the position,
/// velocity and acceleration constraints (e.g. from [`crate::kinematics`]). `frame` is only
/// used in error messages.
///
/// # Errors
/// Shape mismatch, non-finite input, a load on a body that does not exist, or a singular block
/// ([`Natural3dError::Singular`], e.g. a Cardan gimbal lock).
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
    // pass 1: bases, joint frames, angles
    for (b, body) in model.bodies.iter().enumerate() {
        let o = body.q_offset;
        let n = body.spec.kind.n_coords();
        data.x[b] = crate::model::basis_from_q(body.spec.kind, &q[o..o + n]);
        let (p, d) = joint_frames_from_q(model, b, q);
        data.pframe[b] = p;
        data.dframe[b] = d;
        data.joints[b].angles = body.spec.joint.sequence.angles(&(p.transpose() * d));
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
    let mut grads = [[Vector3::zeros(); 4]; 12];
    let mut pg = [[Vector3::zeros(); 4]; 6];
    let mut col = [0.0f64; 12];
    for b in (0..model.bodies.len()).rev() {
        let body = &model.bodies[b];
        let kind = body.spec.kind;
        let o = body.q_offset;
        let n = kind.n_coords();
        let (x, _xd, xdd) = basis_rates(kind, &q[o..o + n], &qd[o..o + n], &qdd[o..o + n]);
        let mut h = body_force_x(model, b, &xdd, &data.ext[b]);
        for &c in &body.children {
            parent_gradients(model, c, &data.dframe[c], data.joints[c].angles, &mut pg);
            let nr = model.bodies[c].spec.kind.n_rigid();
            let lam = &data.lambda[c];
            for e in 0..6 {
                let l = lam[nr + e];
                for a in 0..4 {
                    h[a] -= pg[e][a] * l;
                }
            }
        }
        let mut rhs = [0.0f64; 12];
        chain_to_q(kind, &x, &h, &mut rhs[..n]);
        let ng = own_gradients(
            model,
            b,
            &x,
            &data.pframe[b],
            data.joints[b].angles,
            &mut grads,
        );
        debug_assert_eq!(ng, n);
        let mut a = [[0.0f64; 12]; 12];
        for (j, g) in grads.iter().take(n).enumerate() {
            chain_to_q(kind, &x, g, &mut col[..n]);
            for i in 0..n {
                a[i][j] = col[i];
            }
        }
        let piv = solve_small(&mut a, &mut rhs, n);
        if !(piv > 1e-11) || rhs[..n].iter().any(|v| !v.is_finite()) {
            return Err(Natural3dError::Singular {
                frame,
                body: body.spec.name.clone(),
                pivot: piv,
                angles_deg: data.joints[b].angles.map(f64::to_degrees),
            });
        }
        data.lambda[b] = rhs;
        // results
        let nr = kind.n_rigid();
        let th = data.joints[b].angles;
        let rho = crate::rot::Sequence::driver_gain(th);
        let torque = [0, 1, 2].map(|k| -rho * rhs[nr + 3 + k]);
        let lp = Vector3::new(rhs[nr], rhs[nr + 1], rhs[nr + 2]);
        let force = if body.spec.joint.parent.is_none() {
            -lp
        } else {
            lp
        };
        let ax = body.spec.joint.sequence.axes_in_proximal(th);
        let e = Matrix3::from_columns(&ax.map(|v| data.pframe[b] * v));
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
