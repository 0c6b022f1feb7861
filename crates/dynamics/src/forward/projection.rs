//! Forward dynamics by the projection method in independent coordinates (Blajer; seed 000
//! eqs. 4–5): `M̄(q) q̈ = Dᵀ (F − M γ)` with `M̄ = Dᵀ M D`.
//!
//! `q` = the absolute segment angles θ (pinned root) or `[x_root, y_root, θ₁ … θ_N]` (free
//! root); state `y = [q; q̇]`. Absolute coordinates `p = [x_C, y_C, θ]` per segment follow from
//! `q` by the rigid chain ([`crate::planar::rigid`]); `D = ∂p/∂q` is
//! [`crate::planar::projection::fill_d`], `γ = Ḋ q̇` is [`crate::planar::projection::gamma`] and
//! `M = diag(m, m, J_C)`. `F` holds gravity `[0, −m g, 0]`, joint torques (`+τ` on segment `i`,
//! `−τ` on its parent), the root force at the root point on the first root segment (force and
//! its moment about that segment's COM) and point loads (force and moment about the COM plus
//! the free moment). There are no constraints to drift: the coordinates are independent.

use super::{Drive, DriveValues, ForwardError, ForwardSystem, InitialState, RootJoint};
use crate::dense::lu_solve_in_place;
use crate::planar::projection::{fill_d, gamma, mass_diagonal, project_mass_and_force, ProjectionData};
use crate::planar::rigid::{point_kinematics, RigidState};
use crate::planar::{cross, PointKinematics, SegmentKinematics};
use myodyn_model::{PlanarModel, RootMode};
use myodyn_ode::{OdeSystem, RhsError};

/// Projection-method forward model (see the module docs). Allocation-free per evaluation.
pub struct ProjectionForward<'a> {
    model: PlanarModel,
    drive: &'a Drive,
    dv: DriveValues,
    r0: [f64; 2],
    off: usize,
    k: usize,
    n: usize,
    root_segment: usize,
    pd: ProjectionData,
    st: RigidState,
    pk: PointKinematics,
    sk: SegmentKinematics,
    gam: Vec<f64>,
    f: Vec<f64>,
    mdiag: Vec<f64>,
    mbar: Vec<f64>,
    rhs: Vec<f64>,
}

impl<'a> ProjectionForward<'a> {
    /// Build the forward model; `root_position` is the pinned root point (m; ignored when free).
    pub fn new(model: &PlanarModel, drive: &'a Drive, root: RootJoint, root_position: [f64; 2]) -> Result<Self, ForwardError> {
        let mut m = model.clone();
        m.root = match root {
            RootJoint::Pinned => RootMode::Prescribed,
            RootJoint::Free => RootMode::Free,
        };
        let pd = ProjectionData::new(&m);
        let (k, n) = (pd.k(), pd.n());
        let nseg = m.n_segments();
        let off = k - nseg;
        let root_segment = m.segments.iter().position(|s| s.parent.is_none()).ok_or_else(|| ForwardError::Input(format!("model '{}' has no root segment", m.name)))?;
        let mut mdiag = vec![0.0; n];
        mass_diagonal(&m, &mut mdiag);
        let np = m.points.len();
        Ok(Self {
            dv: DriveValues::new(&m, drive)?,
            drive,
            r0: root_position,
            off,
            k,
            n,
            root_segment,
            pd,
            st: RigidState { root: [[0.0; 2]; 3], theta: vec![0.0; nseg], omega: vec![0.0; nseg], alpha: vec![0.0; nseg] },
            pk: PointKinematics::zeros(np),
            sk: SegmentKinematics::zeros(nseg),
            gam: vec![0.0; n],
            f: vec![0.0; n],
            mdiag,
            mbar: vec![0.0; k * k],
            rhs: vec![0.0; k],
            model: m,
        })
    }

    /// Number of independent coordinates.
    pub fn k(&self) -> usize {
        self.k
    }

    /// `(q, q̇) => points, p, ṗ` in the workspace.
    fn kinematics(&mut self, y: &[f64]) {
        let k = self.k;
        if self.off == 2 {
            self.st.root[0] = [y[0], y[1]];
            self.st.root[1] = [y[k], y[k + 1]];
        } else {
            self.st.root[0] = self.r0;
            self.st.root[1] = [0.0; 2];
        }
        for i in 0..self.model.n_segments() {
            self.st.theta[i] = y[self.off + i];
            self.st.omega[i] = y[k + self.off + i];
        }
        point_kinematics(&self.model, &self.st, &mut self.pk);
        self.sk.fill_from_points(&self.model, &self.pk);
    }
}

impl OdeSystem for ProjectionForward<'_> {
    fn dim(&self) -> usize {
        2 * self.k
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        let (k, n) = (self.k, self.n);
        self.kinematics(y);
        fill_d(&self.model, &mut self.pd, &self.sk);
        gamma(&self.model, &self.sk, &mut self.gam);
        self.dv.eval(self.drive, t);
        let g = self.model.gravity;
        for (i, s) in self.model.segments.iter().enumerate() {
            self.f[3 * i] = 0.0;
            self.f[3 * i + 1] = -s.mass * g;
            self.f[3 * i + 2] = 0.0;
        }
        for (i, s) in self.model.segments.iter().enumerate() {
            let tau = self.dv.torque[i];
            self.f[3 * i + 2] += tau;
            if let Some(p) = s.parent {
                self.f[3 * p + 2] -= tau;
            }
        }
        let rs = self.root_segment;
        let rf = self.dv.root_force;
        if rf != [0.0, 0.0] {
            let c = [self.sk.p[rs][0], self.sk.p[rs][1]];
            let r = self.st.root[0];
            self.f[3 * rs] += rf[0];
            self.f[3 * rs + 1] += rf[1];
            self.f[3 * rs + 2] += cross([r[0] - c[0], r[1] - c[1]], rf);
        }
        if let Some(l) = self.dv.load {
            let s = l.segment;
            let c = [self.sk.p[s][0], self.sk.p[s][1]];
            self.f[3 * s] += l.force[0];
            self.f[3 * s + 1] += l.force[1];
            self.f[3 * s + 2] += cross([l.point[0] - c[0], l.point[1] - c[1]], l.force) + l.moment;
        }
        for i in 0..n {
            self.f[i] -= self.mdiag[i] * self.gam[i];
        }
        project_mass_and_force(&self.pd.d, n, k, &self.mdiag, &self.f, &mut self.mbar, &mut self.rhs);
        lu_solve_in_place(&mut self.mbar, k, &mut self.rhs).map_err(|e| RhsError::new(format!("projected mass matrix DᵀMD is singular ({e})")))?;
        dy[..k].copy_from_slice(&y[k..]);
        dy[k..].copy_from_slice(&self.rhs);
        Ok(())
    }
}

impl ForwardSystem for ProjectionForward<'_> {
    fn initial_state(&mut self, init: &InitialState) -> Vec<f64> {
        let k = self.k;
        let mut y = vec![0.0; 2 * k];
        if self.off == 2 {
            y[0] = init.root_position[0];
            y[1] = init.root_position[1];
            y[k] = init.root_velocity[0];
            y[k + 1] = init.root_velocity[1];
        }
        for i in 0..self.model.n_segments() {
            y[self.off + i] = init.theta[i];
            y[k + self.off + i] = init.omega[i];
        }
        y
    }
    fn violation(&self, _y: &[f64]) -> f64 {
        0.0
    }
    fn project(&mut self, _y: &mut [f64]) -> Result<(), ForwardError> {
        Ok(())
    }
    fn points(&mut self, y: &[f64], r: &mut [[f64; 2]], v: &mut [[f64; 2]]) {
        self.kinematics(y);
        r.copy_from_slice(&self.pk.r);
        v.copy_from_slice(&self.pk.v);
    }
    fn supports_projection(&self) -> bool {
        false
    }
}
