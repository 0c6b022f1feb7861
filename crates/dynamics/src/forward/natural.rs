//! Forward dynamics in natural coordinates (Czaplicki 2006, seed 003 §5, its eq. 2).
//!
//! State `y = [q; q̇]`, `q` = ground positions of the model's basic points (2P). Per right-hand
//! side evaluation the augmented system `[M Cᵀ; C 0][q̈; λ] = [Q; ξ]` is solved by the
//! Schur complement on the constant mass matrix (its inverse is computed once):
//! `(C M⁻¹ Cᵀ) λ = C M⁻¹ Q − ξ`, `q̈ = M⁻¹ (Q − Cᵀ λ)`.
//!
//! Constraints: one distance constraint per segment `Φ = d·d − L²` (`C = [−2dᵀ, 2dᵀ]`,
//! `Ċ q̇ = 2 ḋ·ḋ`) and, with a pinned root, `Φ = r_root − r_root(0)`. Baumgarte stabilisation
//! (Baumgarte 1972): `ξ = −Ċ q̇ − 2α Φ̇ − β² Φ`, so that the constraint error obeys
//! `Φ̈ + 2α Φ̇ + β² Φ = 0` instead of `Φ̈ = 0`. The optional projection after every accepted step
//! moves `q` to the nearest (mass-weighted) point with `Φ = 0` by Newton iterations
//! `Δq = −M⁻¹Cᵀ (C M⁻¹ Cᵀ)⁻¹ Φ` and then removes the constraint-violating velocity,
//! `q̇ ← q̇ − M⁻¹Cᵀ (C M⁻¹ Cᵀ)⁻¹ C q̇`.
//!
//! `Q` holds gravity (`[mηg, −m(1−ξ)g, −mηg, −mξg]` per segment in its `(a, b)` coordinates),
//! joint torques as force pairs `±τ R₉₀ d / |d|²` (on segment `i` and, reversed, on its parent),
//! the root force on the root point's coordinates and point loads at their local fractional
//! coordinates `[((1−ξ) I + η R) f ; (ξ I − η R) f]`.

use super::{Baumgarte, Drive, DriveValues, ForwardError, ForwardSystem, InitialState, RootJoint};
use crate::dense::lu_solve_in_place;
use crate::planar::natural::segment_mass_matrix;
use crate::planar::rigid::{point_kinematics, RigidState};
use crate::planar::PointKinematics;
use myodyn_model::planar::ground_to_local;
use myodyn_model::PlanarModel;
use myodyn_ode::{OdeSystem, RhsError};

/// Natural-coordinate forward model (see the module docs). Allocation-free per evaluation.
pub struct NaturalForward<'a> {
    model: &'a PlanarModel,
    drive: &'a Drive,
    dv: DriveValues,
    root: RootJoint,
    r0: [f64; 2],
    np: usize,
    n: usize,
    mc: usize,
    minv: Vec<f64>,
    cidx: Vec<[usize; 4]>,
    cval: Vec<[f64; 4]>,
    phi: Vec<f64>,
    phid: Vec<f64>,
    cdqd: Vec<f64>,
    ymat: Vec<f64>,
    smat: Vec<f64>,
    lam: Vec<f64>,
    gq: Vec<f64>,
    u: Vec<f64>,
    baumgarte: Option<Baumgarte>,
}

impl<'a> NaturalForward<'a> {
    /// Build the forward model. `root_position` is the pinned root point (m; ignored for a free
    /// root). Fails if the assembled mass matrix is singular (a segment without mass/inertia).
    pub fn new(model: &'a PlanarModel, drive: &'a Drive, root: RootJoint, root_position: [f64; 2], baumgarte: Option<Baumgarte>) -> Result<Self, ForwardError> {
        let np = model.points.len();
        let n = 2 * np;
        let mut m = vec![0.0; n * n];
        for s in &model.segments {
            let ms = segment_mass_matrix(s.mass, s.com, s.inertia, s.length);
            let idx = [2 * s.prox, 2 * s.prox + 1, 2 * s.dist, 2 * s.dist + 1];
            for r in 0..4 {
                for c in 0..4 {
                    m[idx[r] * n + idx[c]] += ms[r][c];
                }
            }
        }
        let mut minv = vec![0.0; n * n];
        let mut a = vec![0.0; n * n];
        let mut col = vec![0.0; n];
        for j in 0..n {
            a.copy_from_slice(&m);
            col.iter_mut().enumerate().for_each(|(i, v)| *v = if i == j { 1.0 } else { 0.0 });
            lu_solve_in_place(&mut a, n, &mut col).map_err(|e| ForwardError::Input(format!("model '{}': the natural-coordinate mass matrix is singular ({e}); every segment needs a positive mass and inertia about its proximal point", model.name)))?;
            for i in 0..n {
                minv[i * n + j] = col[i];
            }
        }
        let mc = model.n_segments() + if root == RootJoint::Pinned { 2 } else { 0 };
        Ok(Self {
            model,
            drive,
            dv: DriveValues::new(model, drive)?,
            root,
            r0: root_position,
            np,
            n,
            mc,
            minv,
            cidx: vec![[0; 4]; mc],
            cval: vec![[0.0; 4]; mc],
            phi: vec![0.0; mc],
            phid: vec![0.0; mc],
            cdqd: vec![0.0; mc],
            ymat: vec![0.0; n * mc],
            smat: vec![0.0; mc * mc],
            lam: vec![0.0; mc],
            gq: vec![0.0; n],
            u: vec![0.0; n],
            baumgarte,
        })
    }

    /// Number of constraints (segments, plus 2 for a pinned root).
    pub fn n_constraints(&self) -> usize {
        self.mc
    }

    /// `(q, q̇) => C, Φ, Φ̇, Ċq̇`, then `Y = M⁻¹Cᵀ` and `S = C Y` (row-major).
    fn fill_constraints(&mut self, q: &[f64], qd: &[f64]) {
        let model = self.model;
        for (i, s) in model.segments.iter().enumerate() {
            let (a, b) = (s.prox, s.dist);
            let d = [q[2 * b] - q[2 * a], q[2 * b + 1] - q[2 * a + 1]];
            let dd = [qd[2 * b] - qd[2 * a], qd[2 * b + 1] - qd[2 * a + 1]];
            self.cidx[i] = [2 * a, 2 * a + 1, 2 * b, 2 * b + 1];
            self.cval[i] = [-2.0 * d[0], -2.0 * d[1], 2.0 * d[0], 2.0 * d[1]];
            self.phi[i] = d[0] * d[0] + d[1] * d[1] - s.length * s.length;
            self.phid[i] = 2.0 * (d[0] * dd[0] + d[1] * dd[1]);
            self.cdqd[i] = 2.0 * (dd[0] * dd[0] + dd[1] * dd[1]);
        }
        if self.root == RootJoint::Pinned {
            let k = model.n_segments();
            let r = model.root_point;
            for c in 0..2 {
                self.cidx[k + c] = [2 * r + c, 0, 0, 0];
                self.cval[k + c] = [1.0, 0.0, 0.0, 0.0];
                self.phi[k + c] = q[2 * r + c] - self.r0[c];
                self.phid[k + c] = qd[2 * r + c];
                self.cdqd[k + c] = 0.0;
            }
        }
        let (n, mc) = (self.n, self.mc);
        for j in 0..mc {
            for r in 0..n {
                let mut v = 0.0;
                for e in 0..4 {
                    v += self.cval[j][e] * self.minv[r * n + self.cidx[j][e]];
                }
                self.ymat[r * mc + j] = v;
            }
        }
        for j in 0..mc {
            for k in 0..mc {
                let mut v = 0.0;
                for e in 0..4 {
                    v += self.cval[j][e] * self.ymat[self.cidx[j][e] * mc + k];
                }
                self.smat[j * mc + k] = v;
            }
        }
    }

    /// Generalized applied force `Q` at time `t` and positions `q`.
    fn fill_force(&mut self, t: f64, q: &[f64]) {
        let model = self.model;
        self.dv.eval(self.drive, t);
        self.gq.iter_mut().for_each(|v| *v = 0.0);
        let g = model.gravity;
        let pt = |q: &[f64], k: usize| [q[2 * k], q[2 * k + 1]];
        for (i, s) in model.segments.iter().enumerate() {
            let (xi, eta) = (s.com[0], s.com[1]);
            let (a, b) = (s.prox, s.dist);
            self.gq[2 * a] += s.mass * eta * g;
            self.gq[2 * a + 1] -= s.mass * (1.0 - xi) * g;
            self.gq[2 * b] -= s.mass * eta * g;
            self.gq[2 * b + 1] -= s.mass * xi * g;
            let tau = self.dv.torque[i];
            if tau != 0.0 {
                add_couple(&mut self.gq, q, a, b, tau);
                if let Some(p) = s.parent {
                    let ps = &model.segments[p];
                    add_couple(&mut self.gq, q, ps.prox, ps.dist, -tau);
                }
            }
        }
        let r = model.root_point;
        self.gq[2 * r] += self.dv.root_force[0];
        self.gq[2 * r + 1] += self.dv.root_force[1];
        if let Some(l) = self.dv.load {
            let s = &model.segments[l.segment];
            let (a, b) = (pt(q, s.prox), pt(q, s.dist));
            let x = ground_to_local(a, b, l.point);
            let (xi, eta) = (x[0], x[1]);
            let f = l.force;
            let rf = [-f[1], f[0]];
            self.gq[2 * s.prox] += (1.0 - xi) * f[0] + eta * rf[0];
            self.gq[2 * s.prox + 1] += (1.0 - xi) * f[1] + eta * rf[1];
            self.gq[2 * s.dist] += xi * f[0] - eta * rf[0];
            self.gq[2 * s.dist + 1] += xi * f[1] - eta * rf[1];
            if l.moment != 0.0 {
                add_couple(&mut self.gq, q, s.prox, s.dist, l.moment);
            }
        }
    }

    fn solve_s(&mut self) -> Result<(), RhsError> {
        let mc = self.mc;
        lu_solve_in_place(&mut self.smat, mc, &mut self.lam).map_err(|e| RhsError::new(format!("constraint matrix C M⁻¹ Cᵀ is singular ({e}): a segment has collapsed to zero length")))
    }
}

/// Couple `tau` (N·m, CCW) on the segment with points `a`, `b`: force pair `∓τ R₉₀ d / |d|²`.
#[inline]
fn add_couple(gq: &mut [f64], q: &[f64], a: usize, b: usize, tau: f64) {
    let d = [q[2 * b] - q[2 * a], q[2 * b + 1] - q[2 * a + 1]];
    let l2 = d[0] * d[0] + d[1] * d[1];
    let rd = [-d[1] / l2 * tau, d[0] / l2 * tau];
    gq[2 * a] -= rd[0];
    gq[2 * a + 1] -= rd[1];
    gq[2 * b] += rd[0];
    gq[2 * b + 1] += rd[1];
}

impl OdeSystem for NaturalForward<'_> {
    fn dim(&self) -> usize {
        2 * self.n
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        let n = self.n;
        let (q, qd) = y.split_at(n);
        self.fill_force(t, q);
        self.fill_constraints(q, qd);
        for r in 0..n {
            let mut v = 0.0;
            for c in 0..n {
                v += self.minv[r * n + c] * self.gq[c];
            }
            self.u[r] = v;
        }
        let (al, be) = self.baumgarte.map_or((0.0, 0.0), |b| (b.alpha, b.beta));
        for j in 0..self.mc {
            let mut cu = 0.0;
            for e in 0..4 {
                cu += self.cval[j][e] * self.u[self.cidx[j][e]];
            }
            let xi = -self.cdqd[j] - 2.0 * al * self.phid[j] - be * be * self.phi[j];
            self.lam[j] = cu - xi;
        }
        self.solve_s()?;
        dy[..n].copy_from_slice(qd);
        let mc = self.mc;
        for r in 0..n {
            let mut v = self.u[r];
            for j in 0..mc {
                v -= self.ymat[r * mc + j] * self.lam[j];
            }
            dy[n + r] = v;
        }
        Ok(())
    }
}

impl ForwardSystem for NaturalForward<'_> {
    fn initial_state(&mut self, init: &InitialState) -> Vec<f64> {
        let nseg = self.model.n_segments();
        let st = RigidState { root: [init.root_position, init.root_velocity, [0.0; 2]], theta: init.theta.clone(), omega: init.omega.clone(), alpha: vec![0.0; nseg] };
        let mut pk = PointKinematics::zeros(self.np);
        point_kinematics(self.model, &st, &mut pk);
        let mut y = vec![0.0; 2 * self.n];
        for k in 0..self.np {
            y[2 * k] = pk.r[k][0];
            y[2 * k + 1] = pk.r[k][1];
            y[self.n + 2 * k] = pk.v[k][0];
            y[self.n + 2 * k + 1] = pk.v[k][1];
        }
        y
    }

    fn violation(&self, y: &[f64]) -> f64 {
        let mut worst: f64 = 0.0;
        for s in &self.model.segments {
            let d = [y[2 * s.dist] - y[2 * s.prox], y[2 * s.dist + 1] - y[2 * s.prox + 1]];
            worst = worst.max(((d[0] * d[0] + d[1] * d[1]).sqrt() - s.length).abs());
        }
        if self.root == RootJoint::Pinned {
            let r = self.model.root_point;
            worst = worst.max((y[2 * r] - self.r0[0]).hypot(y[2 * r + 1] - self.r0[1]));
        }
        worst
    }

    fn project(&mut self, y: &mut [f64]) -> Result<(), ForwardError> {
        let (n, mc) = (self.n, self.mc);
        let scale: f64 = self.model.segments.iter().map(|s| s.length * s.length).fold(0.0, f64::max);
        for _ in 0..8 {
            {
                let (q, qd) = y.split_at(n);
                self.fill_constraints(q, qd);
            }
            if self.phi.iter().all(|p| p.abs() <= 1e-15 * scale) {
                break;
            }
            self.lam.copy_from_slice(&self.phi);
            self.solve_s().map_err(|e| ForwardError::Input(format!("projection onto the constraints: {e}")))?;
            for r in 0..n {
                let mut v = 0.0;
                for j in 0..mc {
                    v += self.ymat[r * mc + j] * self.lam[j];
                }
                y[r] -= v;
            }
        }
        {
            let (q, qd) = y.split_at(n);
            self.fill_constraints(q, qd);
        }
        for j in 0..mc {
            let mut v = 0.0;
            for e in 0..4 {
                v += self.cval[j][e] * y[n + self.cidx[j][e]];
            }
            self.lam[j] = v;
        }
        self.solve_s().map_err(|e| ForwardError::Input(format!("velocity projection: {e}")))?;
        for r in 0..n {
            let mut v = 0.0;
            for j in 0..mc {
                v += self.ymat[r * mc + j] * self.lam[j];
            }
            y[n + r] -= v;
        }
        Ok(())
    }

    fn points(&mut self, y: &[f64], r: &mut [[f64; 2]], v: &mut [[f64; 2]]) {
        for k in 0..self.np {
            r[k] = [y[2 * k], y[2 * k + 1]];
            v[k] = [y[self.n + 2 * k], y[self.n + 2 * k + 1]];
        }
    }

    fn supports_projection(&self) -> bool {
        true
    }
}
