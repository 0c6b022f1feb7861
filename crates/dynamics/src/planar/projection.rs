//! The projection formulation (Blajer's augmented joint coordinate method; seed 000 eqs. 1–9,
//! seed 001 eqs. 5–10).
//!
//! Absolute coordinates `p = [x_C1, y_C1, θ1, …]` (n = 3N) with the diagonal mass matrix
//! `M = diag(m_i, m_i, J_Ci)`; independent coordinates `q` = the segment angles (prescribed
//! root) or `[x_H, y_H, θ1 … θN]` (free root); open-constraint coordinates `z` = the relative
//! x/y translations opened at every joint with a reaction. With `p = g(q, z) + h(t)`:
//! - `D = ∂g/∂q` (n×k), the orthogonal complement of the constraint Jacobian (seed 000 eq. 5);
//! - `E = ∂g/∂z` (n×2J), a constant 0/1 matrix (seed 000 eq. 6).
//!
//! Projecting `M p̈ = f + B τ + (reactions)` with `Dᵀ` removes the reactions and gives the
//! torques; `Eᵀ` gives each reaction in resolved form, a sum over the segments below the joint,
//! with no matrix inversion (seed 000 eq. 9):
//! `h = Dᵀ (M p̈ − f)`, `Dᵀ B τ = h`, `λ = Eᵀ (M p̈ − f)` (force on the distal segment).
//!
//! `DᵀB` is the signed incidence of the joints on the segment angles, so `τ` follows by one sweep
//! from the leaves to the root. On raw (non-rigid) marker data `D` is built from each frame's own
//! landmark positions, so that the method runs on each segment's own two landmarks (seed 001's
//! data processing): the lever arms are those of the frame.

use super::{cross, Contact, DynamicsError, JointLoads, PointLoad, SegmentKinematics, MAX_CONTACTS};
use crate::dense::{cholesky_in_place, forward_substitute, lstsq_in_place, lu_solve_in_place};
use myodyn_model::{PlanarModel, RootMode};

/// Workspace of the projection formulation for one model (reuse across frames).
#[derive(Debug, Clone)]
pub struct ProjectionData {
    n: usize,
    k: usize,
    /// `D`, n×k, row-major.
    pub d: Vec<f64>,
    /// `E`, n×(2·joints), row-major; joint order = [`PlanarModel::jointed_segments`].
    pub e: Vec<f64>,
    /// `M p̈ − f` (length n).
    pub w: Vec<f64>,
    /// `h = Dᵀ (M p̈ − f)` (length k).
    pub h: Vec<f64>,
    joints: Vec<usize>,
    col_of_angle: usize,
    mbar: Vec<f64>,
    mdiag: Vec<f64>,
    amat: Vec<f64>,
    rhs: Vec<f64>,
}

impl ProjectionData {
    /// Allocate the workspace for `model`.
    pub fn new(model: &PlanarModel) -> Self {
        let n = 3 * model.n_segments();
        let col_of_angle = if model.root == RootMode::Free { 2 } else { 0 };
        let k = model.n_segments() + col_of_angle;
        let joints: Vec<usize> = model.jointed_segments().collect();
        let nz = 2 * joints.len();
        let mut e = vec![0.0; n * nz];
        for (jj, &c) in joints.iter().enumerate() {
            for s in 0..model.n_segments() {
                if model.in_subtree(s, c) {
                    e[(3 * s) * nz + 2 * jj] = 1.0;
                    e[(3 * s + 1) * nz + 2 * jj + 1] = 1.0;
                }
            }
        }
        let max_cols = joints.len() + 3 * MAX_CONTACTS;
        Self {
            n,
            k,
            d: vec![0.0; n * k],
            e,
            w: vec![0.0; n],
            h: vec![0.0; k],
            joints,
            col_of_angle,
            mbar: vec![0.0; k * k],
            mdiag: vec![0.0; n],
            amat: vec![0.0; k * max_cols],
            rhs: vec![0.0; k.max(max_cols)],
        }
    }

    /// Number of independent coordinates k.
    pub fn k(&self) -> usize {
        self.k
    }
    /// Number of absolute coordinates n = 3N.
    pub fn n(&self) -> usize {
        self.n
    }
    /// Column of `D` that belongs to the angle of segment `s`.
    pub fn angle_column(&self, s: usize) -> usize {
        self.col_of_angle + s
    }
}

/// `(prox, dist, p) => D`: fill `data.d` for the frame's geometry.
///
/// Column `θ_c`, rows of segment `s` below or at `c`: `∂r_Cs/∂θ_c = k × ρ` with `ρ` from `c`'s
/// proximal joint to the point where the path to `s` leaves `c` (the next joint, or `s`'s COM
/// when `c = s`), and `∂θ_s/∂θ_c = δ_sc`. Free root: `∂r_Cs/∂(x_H, y_H) = I`.
pub fn fill_d(model: &PlanarModel, data: &mut ProjectionData, sk: &SegmentKinematics) {
    let k = data.k;
    data.d.iter_mut().for_each(|v| *v = 0.0);
    for s in 0..model.n_segments() {
        let row = 3 * s;
        if model.root == RootMode::Free {
            data.d[row * k] = 1.0;
            data.d[(row + 1) * k + 1] = 1.0;
        }
        let mut lever = [sk.p[s][0], sk.p[s][1]];
        let mut cur = Some(s);
        while let Some(c) = cur {
            let o = sk.prox[c];
            let col = data.col_of_angle + c;
            data.d[row * k + col] = -(lever[1] - o[1]);
            data.d[(row + 1) * k + col] = lever[0] - o[0];
            if c == s {
                data.d[(row + 2) * k + col] = 1.0;
            }
            lever = o;
            cur = model.segments[c].parent;
        }
    }
}

/// `γ = Ḋ q̇` for a rigid motion, so that `p̈ = D q̈ + γ` (seed 000 eq. 4): for segment `s`,
/// `γ_s = −Σ_c ω_c² ρ_c` over the path, with `ρ_c` as in [`fill_d`]; 0 in the angle rows.
pub fn gamma(model: &PlanarModel, sk: &SegmentKinematics, out: &mut [f64]) {
    for s in 0..model.n_segments() {
        let mut g = [0.0, 0.0];
        let mut lever = [sk.p[s][0], sk.p[s][1]];
        let mut cur = Some(s);
        while let Some(c) = cur {
            let o = sk.prox[c];
            let w2 = sk.pd[c][2] * sk.pd[c][2];
            g[0] -= w2 * (lever[0] - o[0]);
            g[1] -= w2 * (lever[1] - o[1]);
            lever = o;
            cur = model.segments[c].parent;
        }
        out[3 * s] = g[0];
        out[3 * s + 1] = g[1];
        out[3 * s + 2] = 0.0;
    }
}

/// The diagonal of `M = diag(m_i, m_i, J_Ci)` (length n = 3N).
pub fn mass_diagonal(model: &PlanarModel, out: &mut [f64]) {
    for (i, s) in model.segments.iter().enumerate() {
        out[3 * i] = s.mass;
        out[3 * i + 1] = s.mass;
        out[3 * i + 2] = s.inertia;
    }
}

/// `(D, diag M, f) => (M̄ = DᵀMD, Dᵀf)`: the projection of the absolute-coordinate equations onto
/// the independent coordinates (seed 000 eq. 8), `d` n×k row-major. Row by row, skipping the zeros
/// of `D` (a segment's rows touch only its ancestors' columns). `f` may be empty (no `Dᵀf`).
pub fn project_mass_and_force(d: &[f64], n: usize, k: usize, mdiag: &[f64], f: &[f64], mbar: &mut [f64], dtf: &mut [f64]) {
    mbar[..k * k].iter_mut().for_each(|v| *v = 0.0);
    let with_f = !f.is_empty();
    if with_f {
        dtf[..k].iter_mut().for_each(|v| *v = 0.0);
    }
    for i in 0..n {
        let row = &d[i * k..(i + 1) * k];
        for a in 0..k {
            let da = row[a];
            if da == 0.0 {
                continue;
            }
            if with_f {
                dtf[a] += da * f[i];
            }
            let w = mdiag[i] * da;
            for b in 0..=a {
                mbar[a * k + b] += w * row[b];
            }
        }
    }
    for a in 0..k {
        for b in 0..a {
            mbar[b * k + a] = mbar[a * k + b];
        }
    }
}

/// `(p, p̈, loads) => M p̈ − f` per segment: `[m a_x − F_x, m (a_y + g) − F_y, J α − N_C]`, with
/// `N_C` the moment of the point loads about the segment's COM plus their free moments.
pub fn fill_w(model: &PlanarModel, sk: &SegmentKinematics, loads: &[PointLoad], w: &mut [f64]) -> Result<(), DynamicsError> {
    for (i, s) in model.segments.iter().enumerate() {
        let a = sk.pdd[i];
        w[3 * i] = s.mass * a[0];
        w[3 * i + 1] = s.mass * (a[1] + model.gravity);
        w[3 * i + 2] = s.inertia * a[2];
    }
    for l in loads {
        if l.segment >= model.n_segments() {
            return Err(DynamicsError::LoadSegment(l.segment));
        }
        let c = [sk.p[l.segment][0], sk.p[l.segment][1]];
        let rel = [l.point[0] - c[0], l.point[1] - c[1]];
        w[3 * l.segment] -= l.force[0];
        w[3 * l.segment + 1] -= l.force[1];
        w[3 * l.segment + 2] -= cross(rel, l.force) + l.moment;
    }
    Ok(())
}

/// Inverse dynamics of one frame without contacts; see [`inverse_dynamics_with_contacts`].
pub fn inverse_dynamics(
    model: &PlanarModel,
    data: &mut ProjectionData,
    sk: &SegmentKinematics,
    loads: &[PointLoad],
    out: &mut JointLoads,
) -> Result<(), DynamicsError> {
    inverse_dynamics_with_contacts(model, data, sk, loads, &[], out)
}

/// Inverse dynamics of one frame: `(p, ṗ, p̈, loads, contacts) => (τ, λ*, λ)`.
///
/// Stages: `fill_w` (M p̈ − f) → `fill_d` (D) → `h = Dᵀ w` → controls → `λ = Eᵀ w`.
/// - Prescribed root: `Dᵀ B τ = h` is triangular; `τ` by one sweep from the leaves to the root.
/// - Free root (flight, seed 000 §5): `k = N + 2` equations, `N − 1` torques; the torques follow
///   from the projection into the controlled subspace, seed 000 eq. 10,
///   `(B̄ᵀ M̄⁻¹ B̄) u = B̄ᵀ M̄⁻¹ h` with `B̄ = DᵀB`, `M̄ = DᵀMD`, and the three equations no torque
///   enters (`x_H`, `y_H` rows, sum of the angle rows: linear momentum and angular momentum about
///   the root point) are returned as `out.residual`.
/// - Free root with contacts (support, seed 000 Fig. 4): three more unknowns `[R_x, R_y, M]` per
///   contact, columns `Dᵀ W`; with one contact the system is square.
pub fn inverse_dynamics_with_contacts(
    model: &PlanarModel,
    data: &mut ProjectionData,
    sk: &SegmentKinematics,
    loads: &[PointLoad],
    contacts: &[Contact],
    out: &mut JointLoads,
) -> Result<(), DynamicsError> {
    let nseg = model.n_segments();
    if sk.p.len() != nseg || sk.pdd.len() != nseg || sk.prox.len() != nseg {
        return Err(DynamicsError::Size { what: "segment kinematics", model: model.name.clone(), expected: nseg, got: sk.p.len() });
    }
    if out.torque.len() != nseg {
        return Err(DynamicsError::Size { what: "output joint loads", model: model.name.clone(), expected: nseg, got: out.torque.len() });
    }
    if contacts.len() > MAX_CONTACTS {
        return Err(DynamicsError::TooManyContacts(contacts.len()));
    }
    for c in contacts {
        if c.segment >= nseg {
            return Err(DynamicsError::LoadSegment(c.segment));
        }
    }
    fill_w(model, sk, loads, &mut data.w)?;
    fill_d(model, data, sk);
    let (n, k) = (data.n, data.k);
    data.h.iter_mut().for_each(|v| *v = 0.0);
    for i in 0..n {
        let wi = data.w[i];
        for (h, d) in data.h.iter_mut().zip(&data.d[i * k..(i + 1) * k]) {
            *h += d * wi;
        }
    }
    for v in out.torque.iter_mut() {
        *v = 0.0;
    }
    out.contact.clear();
    if model.root == RootMode::Prescribed {
        if !contacts.is_empty() {
            return Err(DynamicsError::Underdetermined { formulation: "projection", unknowns: nseg + 3 * contacts.len(), equations: k });
        }
        // Dᵀ B τ = h, row θ_s: τ_s − Σ_children τ_c = h_θs.
        for s in (0..nseg).rev() {
            let mut t = data.h[data.col_of_angle + s];
            for &c in &model.children[s] {
                t += out.torque[c];
            }
            out.torque[s] = t;
        }
    } else {
        solve_free_root(model, data, sk, contacts, out)?;
        // contacts are external forces: include them in w before resolving the reactions
        for (kk, ct) in contacts.iter().enumerate() {
            let r = out.contact[kk];
            let c = [sk.p[ct.segment][0], sk.p[ct.segment][1]];
            let rel = [ct.point[0] - c[0], ct.point[1] - c[1]];
            data.w[3 * ct.segment] -= r[0];
            data.w[3 * ct.segment + 1] -= r[1];
            data.w[3 * ct.segment + 2] -= r[2] + cross(rel, [r[0], r[1]]);
        }
        // residuals of the uncontrolled equations (independent of the torques)
        let mut h = [0.0f64; 3];
        for i in 0..n {
            h[0] += data.d[i * k] * data.w[i];
            h[1] += data.d[i * k + 1] * data.w[i];
            for sgm in 0..nseg {
                h[2] += data.d[i * k + data.col_of_angle + sgm] * data.w[i];
            }
        }
        out.residual = [-h[0], -h[1], -h[2]];
    }
    if model.root == RootMode::Prescribed {
        out.residual = [0.0; 3];
    }
    // λ = Eᵀ w: the force on the distal segment at each opened joint.
    let nz = 2 * data.joints.len();
    for i in 0..nseg {
        out.reaction[i] = [0.0, 0.0];
    }
    for (jj, &c) in data.joints.iter().enumerate() {
        let (mut fx, mut fy) = (0.0, 0.0);
        // E is 0/1: only the x and y rows of the segments below the joint contribute
        for s in 0..nseg {
            let i = 3 * s;
            if data.e[i * nz + 2 * jj] != 0.0 {
                fx += data.w[i];
                fy += data.w[i + 1];
            }
        }
        out.reaction[c] = [fx, fy];
    }
    Ok(())
}

/// Free root: torques (and contact reactions) by seed 000 eq. 10 in the `M̄⁻¹` metric.
fn solve_free_root(model: &PlanarModel, data: &mut ProjectionData, sk: &SegmentKinematics, contacts: &[Contact], out: &mut JointLoads) -> Result<(), DynamicsError> {
    let (n, k) = (data.n, data.k);
    let nj = data.joints.len();
    let cols = nj + 3 * contacts.len();
    if cols > k {
        return Err(DynamicsError::Underdetermined { formulation: "projection", unknowns: cols, equations: k });
    }
    // M̄ = Dᵀ M D (M diagonal)
    mass_diagonal(model, &mut data.mdiag);
    project_mass_and_force(&data.d, n, k, &data.mdiag, &[], &mut data.mbar, &mut []);
    cholesky_in_place(&mut data.mbar, k).map_err(|source| DynamicsError::Singular { formulation: "projection", source })?;
    // A = [DᵀB_τ | DᵀW], rows = q
    let a = &mut data.amat[..k * cols];
    a.iter_mut().for_each(|v| *v = 0.0);
    for (jj, &c) in data.joints.iter().enumerate() {
        a[(data.col_of_angle + c) * cols + jj] += 1.0;
        if let Some(p) = model.segments[c].parent {
            a[(data.col_of_angle + p) * cols + jj] -= 1.0;
        }
    }
    for (kk, ct) in contacts.iter().enumerate() {
        let s = ct.segment;
        let c = [sk.p[s][0], sk.p[s][1]];
        let rel = [ct.point[0] - c[0], ct.point[1] - c[1]];
        // W columns in p (rows of segment s): Rx → [1, 0, −rel_y], Ry → [0, 1, rel_x], M → [0, 0, 1]
        let wcols = [[1.0, 0.0, -rel[1]], [0.0, 1.0, rel[0]], [0.0, 0.0, 1.0]];
        for (m, wc) in wcols.iter().enumerate() {
            for q in 0..k {
                let v = data.d[(3 * s) * k + q] * wc[0] + data.d[(3 * s + 1) * k + q] * wc[1] + data.d[(3 * s + 2) * k + q] * wc[2];
                a[q * cols + nj + 3 * kk + m] = v;
            }
        }
    }
    let rhs = &mut data.rhs[..k];
    rhs.copy_from_slice(&data.h);
    if cols == k {
        lu_solve_in_place(a, k, rhs).map_err(|source| DynamicsError::Singular { formulation: "projection", source })?;
    } else {
        forward_substitute(&data.mbar, k, a, cols);
        forward_substitute(&data.mbar, k, rhs, 1);
        lstsq_in_place(a, k, cols, rhs).map_err(|source| DynamicsError::Singular { formulation: "projection", source })?;
    }
    for (jj, &c) in data.joints.iter().enumerate() {
        out.torque[c] = data.rhs[jj];
    }
    for kk in 0..contacts.len() {
        out.contact.push([data.rhs[nj + 3 * kk], data.rhs[nj + 3 * kk + 1], data.rhs[nj + 3 * kk + 2]]);
    }
    Ok(())
}
