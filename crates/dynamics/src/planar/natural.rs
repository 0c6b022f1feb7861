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

use super::{cross, dot, sub, DynamicsError, JointLoads, PointKinematics, PointLoad};
use crate::dense::{lstsq_in_place, lu_solve_in_place};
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
    rows: usize,
    cols: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    a0: Vec<f64>,
    b0: Vec<f64>,
    /// Per-segment `M_s q̈_s − f_s` (4 entries: a_x, a_y, b_x, b_y).
    seg_w: Vec<[f64; 4]>,
    joints: Vec<usize>,
    col_lambda: usize,
    col_tau: usize,
}

impl NaturalData {
    /// Allocate the workspace for `model`.
    pub fn new(model: &PlanarModel) -> Self {
        let mass = model.segments.iter().map(|s| segment_mass_matrix(s.mass, s.com, s.inertia, s.length)).collect();
        let rows = 2 * model.points.len();
        let joints: Vec<usize> = model.jointed_segments().collect();
        let col_lambda = if model.root == RootMode::Prescribed { 2 } else { 0 };
        let col_tau = col_lambda + model.n_segments();
        let cols = col_tau + joints.len();
        Self {
            mass,
            rows,
            cols,
            a: vec![0.0; rows * cols],
            b: vec![0.0; rows],
            a0: if rows == cols { Vec::new() } else { vec![0.0; rows * cols] },
            b0: if rows == cols { Vec::new() } else { vec![0.0; rows] },
            seg_w: vec![[0.0; 4]; model.n_segments()],
            joints,
            col_lambda,
            col_tau,
        }
    }
    /// Rows (2P) and columns (unknowns) of the per-frame system.
    pub fn shape(&self) -> (usize, usize) {
        (self.rows, self.cols)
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
        let d = sub(b, a);
        let l2 = dot(d, d);
        let rd = [-d[1] * l.moment / l2, d[0] * l.moment / l2];
        let w = &mut data.seg_w[l.segment];
        w[0] -= q[0] - rd[0];
        w[1] -= q[1] - rd[1];
        w[2] -= q[2] + rd[0];
        w[3] -= q[3] + rd[1];
    }
    Ok(())
}

/// Inverse dynamics of one frame: `(q, q̈, loads) => (R_root, λ, τ) => reactions`.
///
/// Prescribed root: a square system (2P equations; 2 + N + N unknowns for a chain) solved by
/// LU. Free root: three more equations than unknowns (no joint acts on the whole body), solved
/// in the least-squares sense; the residual force and moment about the root point are returned
/// in `out.residual` (zero for consistent data).
pub fn inverse_dynamics(
    model: &PlanarModel,
    data: &mut NaturalData,
    pk: &PointKinematics,
    loads: &[PointLoad],
    out: &mut JointLoads,
) -> Result<(), DynamicsError> {
    let np = model.points.len();
    if pk.r.len() != np || pk.a.len() != np {
        return Err(DynamicsError::Size { what: "point kinematics", model: model.name.clone(), expected: np, got: pk.r.len() });
    }
    if out.torque.len() != model.n_segments() {
        return Err(DynamicsError::Size { what: "output joint loads", model: model.name.clone(), expected: model.n_segments(), got: out.torque.len() });
    }
    fill_segment_w(model, data, pk, loads)?;
    let (rows, cols) = (data.rows, data.cols);
    data.a.iter_mut().for_each(|v| *v = 0.0);
    data.b.iter_mut().for_each(|v| *v = 0.0);
    for (i, s) in model.segments.iter().enumerate() {
        let w = data.seg_w[i];
        data.b[2 * s.prox] += w[0];
        data.b[2 * s.prox + 1] += w[1];
        data.b[2 * s.dist] += w[2];
        data.b[2 * s.dist + 1] += w[3];
    }
    // Unknown columns. Equation: M q̈ − f = R_root + B τ − Cᵀ λ.
    if model.root == RootMode::Prescribed {
        data.a[(2 * model.root_point) * cols] = 1.0;
        data.a[(2 * model.root_point + 1) * cols + 1] = 1.0;
    }
    for (i, s) in model.segments.iter().enumerate() {
        let d = sub(pk.r[s.dist], pk.r[s.prox]);
        let col = data.col_lambda + i;
        // −Cᵀ: C = [−2dᵀ, 2dᵀ]
        data.a[(2 * s.prox) * cols + col] = 2.0 * d[0];
        data.a[(2 * s.prox + 1) * cols + col] = 2.0 * d[1];
        data.a[(2 * s.dist) * cols + col] = -2.0 * d[0];
        data.a[(2 * s.dist + 1) * cols + col] = -2.0 * d[1];
    }
    for (jj, &c) in data.joints.iter().enumerate() {
        let col = data.col_tau + jj;
        let add_couple = |seg: usize, sign: f64, a: &mut Vec<f64>| {
            let s = &model.segments[seg];
            let d = sub(pk.r[s.dist], pk.r[s.prox]);
            let l2 = dot(d, d);
            let rd = [-d[1] / l2 * sign, d[0] / l2 * sign];
            a[(2 * s.prox) * cols + col] -= rd[0];
            a[(2 * s.prox + 1) * cols + col] -= rd[1];
            a[(2 * s.dist) * cols + col] += rd[0];
            a[(2 * s.dist + 1) * cols + col] += rd[1];
        };
        add_couple(c, 1.0, &mut data.a);
        if let Some(p) = model.segments[c].parent {
            add_couple(p, -1.0, &mut data.a);
        }
    }
    out.residual = [0.0; 3];
    if rows == cols {
        lu_solve_in_place(&mut data.a, rows, &mut data.b).map_err(|source| DynamicsError::Singular { formulation: "natural", source })?;
    } else {
        data.a0.copy_from_slice(&data.a);
        data.b0.copy_from_slice(&data.b);
        lstsq_in_place(&mut data.a, rows, cols, &mut data.b).map_err(|source| DynamicsError::Singular { formulation: "natural", source })?;
    }
    // Unpack torques.
    for v in out.torque.iter_mut() {
        *v = 0.0;
    }
    for (jj, &c) in data.joints.iter().enumerate() {
        out.torque[c] = data.b[data.col_tau + jj];
    }
    // Reactions from the multipliers: per-segment force at each of its points.
    // F_s(point) = (M_s q̈_s − f_s) − (B τ)_s + C_sᵀ λ_s.
    for i in (0..model.n_segments()).rev() {
        let s = &model.segments[i];
        if model.root == RootMode::Free && s.parent.is_none() {
            out.reaction[i] = [0.0, 0.0];
            continue;
        }
        let d = sub(pk.r[s.dist], pk.r[s.prox]);
        let l2 = dot(d, d);
        let lam = data.b[data.col_lambda + i];
        // net couple on segment i: its own joint torque minus its children's
        let mut couple = out.torque[i];
        for &c in &model.children[i] {
            couple -= out.torque[c];
        }
        let w = data.seg_w[i];
        let mut r = [w[0] - d[1] / l2 * couple - 2.0 * d[0] * lam, w[1] + d[0] / l2 * couple - 2.0 * d[1] * lam];
        // Children attached at this same point take their reaction from segment i: what the
        // parent gives segment i is the force at the point plus those reactions.
        for &c in &model.children[i] {
            if model.segments[c].prox == s.prox {
                r[0] += out.reaction[c][0];
                r[1] += out.reaction[c][1];
            }
        }
        out.reaction[i] = r;
    }
    if model.root == RootMode::Free {
        // residual generalized force res = b − A x; Σ res = rate of momentum − external force.
        let root_r = pk.r[model.root_point];
        let mut res = [0.0f64; 3];
        for k in 0..np {
            let mut e = [data.b0[2 * k], data.b0[2 * k + 1]];
            for j in 0..cols {
                e[0] -= data.a0[(2 * k) * cols + j] * data.b[j];
                e[1] -= data.a0[(2 * k + 1) * cols + j] * data.b[j];
            }
            res[0] -= e[0];
            res[1] -= e[1];
            res[2] -= cross(sub(pk.r[k], root_r), e);
        }
        out.residual = res;
    }
    Ok(())
}
