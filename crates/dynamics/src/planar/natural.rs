//! The natural-coordinate formulation (Czaplicki 2006, seed 003; García de Jalón & Bayo 1994).
//!
//! Coordinates: the ground positions of the model's basic points (landmarks at the joints and
//! segment ends), `q = [r_0, r_1, …]` (2P). A segment with proximal point `a` and distal point
//! `b` carries its material points at `r = a + ξ d + η R₉₀ d` (`d = b − a`), so its mass matrix in
//! `(a, b)` is constant (with `K = I_a / L²`, `I_a` the inertia about `a`):
//! `M_aa = (m − 2mξ_C + K) I`, `M_ab = (mξ_C − K) I + m η_C R₉₀`, `M_bb = K I`.
//! Constraints: one distance constraint per segment, `Φ = d·d − L² = 0`, Jacobian `[−2dᵀ, 2dᵀ]`.
//! Equations of motion (seed 003 eq. 1): `M q̈ = f + B τ + R_root − Cᵀ λ`, where `f` holds gravity
//! and the external loads, `B τ` the joint torques as force pairs (`±τ R₉₀ d / L²` on the two
//! points of each adjacent segment) and `R_root` the reaction at a prescribed root point.
//!
//! Inverse dynamics solves this system, per frame, for the root reaction, the multipliers and the
//! torques (8 unknowns for the 3-segment leg, as in seed 003 §4). Joint reactions then come from
//! the multipliers: segment `c`'s own equations, rows of its proximal point, give the force on `c`
//! there, `M_c q̈_c − f_c − (Bτ)_c + C_cᵀ λ_c`.

use super::{cross, dot, sub, Contact, DynamicsError, JointLoads, PointKinematics, PointLoad, MAX_CONTACTS};
use crate::dense::{cholesky_in_place, forward_substitute, lstsq_in_place, lu_solve_in_place};
use myodyn_model::planar::ground_to_local;
use myodyn_model::{PlanarModel, RootMode};

/// Constant 4×4 mass matrix of one segment in its `(a, b)` point coordinates, row-major.
pub fn segment_mass_matrix(mass: f64, com: [f64; 2], inertia: f64, length: f64) -> [[f64; 4]; 4] {
    let (xi, eta) = (com[0], com[1]);
    let ia = inertia + mass * length * length * (xi * xi + eta * eta);
    let kk = ia / (length * length);
    let aa = mass - 2.0 * mass * xi + kk;
    let ab = mass * xi - kk;
    let me = mass * eta;
    // R₉₀ = [[0, −1], [1, 0]]
    [
        [aa, 0.0, ab, -me],
        [0.0, aa, me, ab],
        [ab, me, kk, 0.0],
        [-me, ab, 0.0, kk],
    ]
}

/// Workspace of the natural formulation for one model.
#[derive(Debug, Clone)]
pub struct NaturalData {
    /// Per-segment constant mass matrices.
    pub mass: Vec<[[f64; 4]; 4]>,
    /// Cholesky factor of the assembled (constant) mass matrix, for the kinetic-energy metric of
    /// overdetermined frames (free root).
    chol: Vec<f64>,
    rows: usize,
    base_cols: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    a0: Vec<f64>,
    b0: Vec<f64>,
    /// Per-segment `M_s q̈_s − f_s` (4 entries: a_x, a_y, b_x, b_y).
    seg_w: Vec<[f64; 4]>,
    /// Regularising diagonal mass of points no segment starts or ends at (attached points), else 0.
    point_reg: Vec<f64>,
    /// `M N` (2P × 3): the mass matrix times the rigid-body velocities of the whole model
    /// (translations x, y and rotation about the root point), the columns that span the residual
    /// of a free-root frame without contacts.
    mn: Vec<[f64; 3]>,
    joints: Vec<usize>,
    attachments: Vec<(usize, usize, [f64; 2])>,
    col_dist: usize,
    col_att: usize,
    col_tau: usize,
}

impl NaturalData {
    /// Allocate the workspace for `model`.
    pub fn new(model: &PlanarModel) -> Self {
        let mass: Vec<[[f64; 4]; 4]> = model.segments.iter().map(|s| segment_mass_matrix(s.mass, s.com, s.inertia, s.length)).collect();
        let np = model.points.len();
        let rows = 2 * np;
        let joints: Vec<usize> = model.jointed_segments().collect();
        let attachments = model.attachments();
        let col_dist = if model.root == RootMode::Prescribed { 2 } else { 0 };
        let col_att = col_dist + model.n_segments();
        let col_tau = col_att + 2 * attachments.len();
        let base_cols = col_tau + joints.len();
        let max_cols = base_cols + 3 * MAX_CONTACTS;
        // assembled mass matrix (constant) and its Cholesky factor
        let mut m = vec![0.0; rows * rows];
        for (i, s) in model.segments.iter().enumerate() {
            let idx = [2 * s.prox, 2 * s.prox + 1, 2 * s.dist, 2 * s.dist + 1];
            for r in 0..4 {
                for c in 0..4 {
                    m[idx[r] * rows + idx[c]] += mass[i][r][c];
                }
            }
        }
        // attached points carry no mass of their own when no segment starts there; give them a
        // tiny regularising weight so the metric stays defined (they enter only through their
        // attachment constraint)
        let mut point_reg = vec![0.0; np];
        for k in 0..np {
            if m[2 * k * rows + 2 * k] == 0.0 {
                m[2 * k * rows + 2 * k] = 1e-9;
                m[(2 * k + 1) * rows + 2 * k + 1] = 1e-9;
                point_reg[k] = 1e-9;
            }
        }
        let chol = if cholesky_in_place(&mut m, rows).is_ok() { m } else { Vec::new() };
        Self {
            mass,
            chol,
            rows,
            base_cols,
            a: vec![0.0; rows * max_cols],
            b: vec![0.0; rows.max(max_cols)],
            a0: vec![0.0; rows * max_cols],
            b0: vec![0.0; rows],
            seg_w: vec![[0.0; 4]; model.n_segments()],
            point_reg,
            mn: vec![[0.0; 3]; rows],
            joints,
            attachments,
            col_dist,
            col_att,
            col_tau,
        }
    }
    /// Rows (2P) and columns (unknowns, without contacts) of the per-frame system.
    pub fn shape(&self) -> (usize, usize) {
        (self.rows, self.base_cols)
    }
}

/// Generalized gravity force on a segment's `(a, b)` coordinates.
#[inline]
fn gravity_force(mass: f64, com: [f64; 2], g: f64) -> [f64; 4] {
    let (xi, eta) = (com[0], com[1]);
    [mass * eta * g, -mass * (1.0 - xi) * g, -mass * eta * g, -mass * xi * g]
}

/// Generalized force of a ground-axes force `f` at local fractional point `x = [ξ, η]`:
/// `[((1−ξ) I + η R) f ; (ξ I − η R) f]`.
#[inline]
fn point_force(x: [f64; 2], f: [f64; 2]) -> [f64; 4] {
    let (xi, eta) = (x[0], x[1]);
    let rf = [-f[1], f[0]];
    [
        (1.0 - xi) * f[0] + eta * rf[0],
        (1.0 - xi) * f[1] + eta * rf[1],
        xi * f[0] - eta * rf[0],
        xi * f[1] - eta * rf[1],
    ]
}

/// Generalized force of a pure moment `m` on a segment with `d = b − a`: `∓ m R d / |d|²`.
#[inline]
fn couple_force(d: [f64; 2], m: f64) -> [f64; 4] {
    let l2 = dot(d, d);
    let r = [-d[1] * m / l2, d[0] * m / l2];
    [-r[0], -r[1], r[0], r[1]]
}

/// `(q, q̈, loads) => (M q̈ − f)` per segment, in `data.seg_w`.
fn fill_segment_w(model: &PlanarModel, data: &mut NaturalData, pk: &PointKinematics, loads: &[PointLoad]) -> Result<(), DynamicsError> {
    for (i, s) in model.segments.iter().enumerate() {
        let qdd = [pk.a[s.prox][0], pk.a[s.prox][1], pk.a[s.dist][0], pk.a[s.dist][1]];
        let m = &data.mass[i];
        let g = gravity_force(s.mass, s.com, model.gravity);
        for r in 0..4 {
            data.seg_w[i][r] = m[r][0] * qdd[0] + m[r][1] * qdd[1] + m[r][2] * qdd[2] + m[r][3] * qdd[3] - g[r];
        }
    }
    for l in loads {
        let Some(s) = model.segments.get(l.segment) else {
            return Err(DynamicsError::LoadSegment(l.segment));
        };
        let (a, b) = (pk.r[s.prox], pk.r[s.dist]);
        let q = point_force(ground_to_local(a, b, l.point), l.force);
        let c = couple_force(sub(b, a), l.moment);
        let w = &mut data.seg_w[l.segment];
        for r in 0..4 {
            w[r] -= q[r] + c[r];
        }
    }
    Ok(())
}

/// Inverse dynamics of one frame without contacts; see [`inverse_dynamics_with_contacts`].
pub fn inverse_dynamics(
    model: &PlanarModel,
    data: &mut NaturalData,
    pk: &PointKinematics,
    loads: &[PointLoad],
    out: &mut JointLoads,
) -> Result<(), DynamicsError> {
    inverse_dynamics_with_contacts(model, data, pk, loads, &[], out)
}

/// Inverse dynamics of one frame: `(q, q̈, loads, contacts) => (R_root, λ, τ, λ*) => reactions`.
///
/// Unknowns: the root reaction (prescribed root), one multiplier per distance constraint, two per
/// attached point, the joint torques, and three per contact (`[R_x, R_y, M]`). A square system
/// (prescribed root; free root with one contact) is solved by LU. A free root without contacts has
/// three more equations than unknowns (no joint acts on the whole body, seed 000 §5): it is solved
/// in the least-squares sense in the kinetic-energy metric (weights `M⁻¹`), the metric of seed 000
/// eq. 10, so that the torques equal the projection formulation's; the residual force and moment
/// about the root point are returned in `out.residual` (zero for consistent data). That residual
/// lies in the span of `M N` (N = the three rigid-body velocities of the whole model), so the
/// least-squares problem is solved exactly as the square system `[A, M N] [x; y] = b` (one LU,
/// no QR); any other overdetermined shape falls back to a whitened QR least squares.
pub fn inverse_dynamics_with_contacts(
    model: &PlanarModel,
    data: &mut NaturalData,
    pk: &PointKinematics,
    loads: &[PointLoad],
    contacts: &[Contact],
    out: &mut JointLoads,
) -> Result<(), DynamicsError> {
    let np = model.points.len();
    if pk.r.len() != np || pk.a.len() != np {
        return Err(DynamicsError::Size { what: "point kinematics", model: model.name.clone(), expected: np, got: pk.r.len() });
    }
    if out.torque.len() != model.n_segments() {
        return Err(DynamicsError::Size { what: "output joint loads", model: model.name.clone(), expected: model.n_segments(), got: out.torque.len() });
    }
    if contacts.len() > MAX_CONTACTS {
        return Err(DynamicsError::TooManyContacts(contacts.len()));
    }
    for c in contacts {
        if c.segment >= model.n_segments() {
            return Err(DynamicsError::LoadSegment(c.segment));
        }
    }
    fill_segment_w(model, data, pk, loads)?;
    let rows = data.rows;
    let cols = data.base_cols + 3 * contacts.len();
    if cols > rows {
        return Err(DynamicsError::Underdetermined { formulation: "natural", unknowns: cols, equations: rows });
    }
    // A free root without contacts has 3 equations more than unknowns: the residual e of the
    // weighted least squares (min eᵀM⁻¹e, e = b − A x) satisfies Aᵀ M⁻¹ e = 0, i.e. e = M N y with
    // N the rigid-body velocities (the left null space of A: no constraint force or joint torque
    // does work on a rigid motion of the whole model). Appending the three columns M N makes the
    // system square, [A, M N] [x; y] = b, solved by LU at the cost of a contact frame.
    let rigid = model.root == RootMode::Free && rows == cols + 3;
    let stride = if rigid { rows } else { cols };
    let a = &mut data.a[..rows * stride];
    a.iter_mut().for_each(|v| *v = 0.0);
    let b = &mut data.b[..rows];
    b.iter_mut().for_each(|v| *v = 0.0);
    for (i, s) in model.segments.iter().enumerate() {
        let w = data.seg_w[i];
        b[2 * s.prox] += w[0];
        b[2 * s.prox + 1] += w[1];
        b[2 * s.dist] += w[2];
        b[2 * s.dist + 1] += w[3];
    }
    // scatter a segment's 4-vector into column `col`
    let put = |a: &mut [f64], seg: usize, col: usize, v: [f64; 4]| {
        let s = &model.segments[seg];
        a[(2 * s.prox) * stride + col] += v[0];
        a[(2 * s.prox + 1) * stride + col] += v[1];
        a[(2 * s.dist) * stride + col] += v[2];
        a[(2 * s.dist + 1) * stride + col] += v[3];
    };
    // Unknown columns. Equation: M q̈ − f = R_root + B τ − Cᵀ λ + G λ*.
    if model.root == RootMode::Prescribed {
        a[(2 * model.root_point) * stride] = 1.0;
        a[(2 * model.root_point + 1) * stride + 1] = 1.0;
    }
    for (i, s) in model.segments.iter().enumerate() {
        let d = sub(pk.r[s.dist], pk.r[s.prox]);
        // −Cᵀ with C = [−2dᵀ, 2dᵀ]
        put(a, i, data.col_dist + i, [2.0 * d[0], 2.0 * d[1], -2.0 * d[0], -2.0 * d[1]]);
    }
    for (k, &(p, seg, xi)) in data.attachments.iter().enumerate() {
        // Φ = r_p − N(ξ, η) q_seg = 0; −Cᵀ e = [Nᵀ e on the segment; −e on p]
        for (c, e) in [[1.0, 0.0], [0.0, 1.0]].iter().enumerate() {
            let col = data.col_att + 2 * k + c;
            put(a, seg, col, point_force(xi, *e));
            a[(2 * p) * stride + col] -= e[0];
            a[(2 * p + 1) * stride + col] -= e[1];
        }
    }
    for (jj, &c) in data.joints.iter().enumerate() {
        let col = data.col_tau + jj;
        let s = &model.segments[c];
        put(a, c, col, couple_force(sub(pk.r[s.dist], pk.r[s.prox]), 1.0));
        if let Some(p) = s.parent {
            let ps = &model.segments[p];
            put(a, p, col, couple_force(sub(pk.r[ps.dist], pk.r[ps.prox]), -1.0));
        }
    }
    for (k, ct) in contacts.iter().enumerate() {
        let s = &model.segments[ct.segment];
        let (pa, pb) = (pk.r[s.prox], pk.r[s.dist]);
        let xi = ground_to_local(pa, pb, ct.point);
        let col = data.base_cols + 3 * k;
        put(a, ct.segment, col, point_force(xi, [1.0, 0.0]));
        put(a, ct.segment, col + 1, point_force(xi, [0.0, 1.0]));
        put(a, ct.segment, col + 2, couple_force(sub(pb, pa), 1.0));
    }
    let overdetermined = rows > cols;
    if rigid {
        let r0 = pk.r[model.root_point];
        data.mn.iter_mut().for_each(|v| *v = [0.0; 3]);
        for (i, s) in model.segments.iter().enumerate() {
            let idx = [2 * s.prox, 2 * s.prox + 1, 2 * s.dist, 2 * s.dist + 1];
            let (ra, rb) = (sub(pk.r[s.prox], r0), sub(pk.r[s.dist], r0));
            let n = [[1.0, 0.0, -ra[1]], [0.0, 1.0, ra[0]], [1.0, 0.0, -rb[1]], [0.0, 1.0, rb[0]]];
            let m = &data.mass[i];
            for r in 0..4 {
                for c in 0..3 {
                    data.mn[idx[r]][c] += m[r][0] * n[0][c] + m[r][1] * n[1][c] + m[r][2] * n[2][c] + m[r][3] * n[3][c];
                }
            }
        }
        for (k, &w) in data.point_reg.iter().enumerate() {
            if w != 0.0 {
                let rk = sub(pk.r[k], r0);
                data.mn[2 * k][0] += w;
                data.mn[2 * k][2] -= w * rk[1];
                data.mn[2 * k + 1][1] += w;
                data.mn[2 * k + 1][2] += w * rk[0];
            }
        }
        for (row, v) in data.mn.iter().enumerate() {
            a[row * stride + cols..row * stride + cols + 3].copy_from_slice(v);
        }
        lu_solve_in_place(a, rows, b).map_err(|source| DynamicsError::Singular { formulation: "natural", source })?;
    } else if overdetermined {
        if data.chol.is_empty() {
            return Err(DynamicsError::Singular { formulation: "natural", source: crate::dense::Singular { step: 0, pivot: 0.0 } });
        }
        data.a0[..rows * cols].copy_from_slice(a);
        data.b0[..rows].copy_from_slice(b);
        forward_substitute(&data.chol, rows, a, cols);
        forward_substitute(&data.chol, rows, b, 1);
        lstsq_in_place(a, rows, cols, b).map_err(|source| DynamicsError::Singular { formulation: "natural", source })?;
    } else {
        lu_solve_in_place(a, rows, b).map_err(|source| DynamicsError::Singular { formulation: "natural", source })?;
    }
    let x = &data.b[..cols];
    // Unpack torques and contact reactions.
    for v in out.torque.iter_mut() {
        *v = 0.0;
    }
    for (jj, &c) in data.joints.iter().enumerate() {
        out.torque[c] = x[data.col_tau + jj];
    }
    out.contact.clear();
    for k in 0..contacts.len() {
        let c = data.base_cols + 3 * k;
        out.contact.push([x[c], x[c + 1], x[c + 2]]);
    }
    // Reactions from the multipliers: segment i's own equation gives the force it receives at its
    // proximal point: F = (M_i q̈_i − f_i) − (B τ)_i + C_iᵀ λ_i − (attachment and contact forces on i).
    for i in (0..model.n_segments()).rev() {
        let s = &model.segments[i];
        if model.root == RootMode::Free && s.parent.is_none() {
            out.reaction[i] = [0.0, 0.0];
            continue;
        }
        let d = sub(pk.r[s.dist], pk.r[s.prox]);
        let lam = x[data.col_dist + i];
        let mut couple = out.torque[i];
        for &c in &model.children[i] {
            couple -= out.torque[c];
        }
        let cf = couple_force(d, couple);
        let w = data.seg_w[i];
        let mut f = [w[0] - cf[0] - 2.0 * d[0] * lam, w[1] - cf[1] - 2.0 * d[1] * lam];
        for (k, &(_, seg, xi)) in data.attachments.iter().enumerate() {
            if seg == i {
                let pf = point_force(xi, [x[data.col_att + 2 * k], x[data.col_att + 2 * k + 1]]);
                f[0] -= pf[0];
                f[1] -= pf[1];
            }
        }
        for (k, ct) in contacts.iter().enumerate() {
            if ct.segment == i {
                let xi = ground_to_local(pk.r[s.prox], pk.r[s.dist], ct.point);
                let r = out.contact[k];
                let pf = point_force(xi, [r[0], r[1]]);
                let mf = couple_force(d, r[2]);
                f[0] -= pf[0] + mf[0];
                f[1] -= pf[1] + mf[1];
            }
        }
        // Children attached at this same point take their reaction from segment i: what the
        // parent gives segment i is the force at the point plus those reactions.
        for &c in &model.children[i] {
            if model.segments[c].prox == s.prox {
                f[0] += out.reaction[c][0];
                f[1] += out.reaction[c][1];
            }
        }
        out.reaction[i] = f;
    }
    out.residual = [0.0; 3];
    if rigid {
        // e = M N y: Σ e = rate of momentum − external force, likewise for the moment about the root.
        let root_r = pk.r[model.root_point];
        let y = [data.b[cols], data.b[cols + 1], data.b[cols + 2]];
        let mut res = [0.0f64; 3];
        for k in 0..np {
            let (u, v) = (data.mn[2 * k], data.mn[2 * k + 1]);
            let e = [u[0] * y[0] + u[1] * y[1] + u[2] * y[2], v[0] * y[0] + v[1] * y[1] + v[2] * y[2]];
            res[0] -= e[0];
            res[1] -= e[1];
            res[2] -= cross(sub(pk.r[k], root_r), e);
        }
        out.residual = res;
    } else if overdetermined {
        // residual generalized force e = b − A x (unweighted); Σ e = rate of momentum − external
        // force, and likewise for the moment about the root point.
        let root_r = pk.r[model.root_point];
        let mut res = [0.0f64; 3];
        for k in 0..np {
            let mut e = [data.b0[2 * k], data.b0[2 * k + 1]];
            for j in 0..cols {
                e[0] -= data.a0[(2 * k) * cols + j] * x[j];
                e[1] -= data.a0[(2 * k + 1) * cols + j] * x[j];
            }
            res[0] -= e[0];
            res[1] -= e[1];
            res[2] -= cross(sub(pk.r[k], root_r), e);
        }
        out.residual = res;
    }
    Ok(())
}
