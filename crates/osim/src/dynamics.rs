//! Spatial joint-coordinate kinematics and recursive Newton–Euler inverse dynamics.
//!
//! Bodies are visited in tree order (parents first). For each joint with parent frame F
//! (fixed on the parent body) and child frame M (fixed on the child body) the relative
//! rotation and translation are functions of the joint's coordinates (see
//! [`crate::model`]). The joint's motion subspace — the partial angular velocity and the
//! partial velocity of M's origin with respect to each coordinate rate — follows from the
//! function derivatives:
//!
//! `ω_FM = Σ_k e_k ṡ_k`, `e₁ = a₁`, `e₂ = R₁a₂`, `e₃ = R₁R₂a₃`; `ṗ_FM = Σ_k b_k ṡ_{3+k}`,
//! with `ṡ_k = f_k'(q) q̇` and `s̈_k = f_k'' q̇² + f_k' q̈`, so a coupled CustomJoint (tibia
//! translations as splines of the knee angle) is handled exactly (the "D matrix" of the
//! projection formulation is the column of function derivatives).
//!
//! Everything is expressed in ground. The inverse dynamics is the recursive Newton–Euler
//! algorithm (Luh, Walker & Paul 1980; Featherstone 2008, ch. 5): outward pass for
//! velocities and accelerations, then an inward pass accumulating, for each joint, the
//! wrench `W = (F, N)` the parent exerts on the child subtree at the origin of the joint's
//! child frame M; the generalized force of coordinate `c` is `τ_c = ω_cᵀN + v_cᵀF` (the
//! transpose of the joint's partial velocities).
//!
//! Units: q in rad or m; q̇ in rad/s or m/s; q̈ in rad/s² or m/s²; τ in N·m or N; wrenches
//! in N and N·m.

use crate::model::{OsimModel, Transform};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// A force (and torque) applied to one body, all in ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AppliedLoad {
    /// Body index.
    pub body: usize,
    /// Force, N, in ground.
    pub force: Vector3<f64>,
    /// Point of application, m, in ground.
    pub point: Vector3<f64>,
    /// Free torque, N·m, in ground.
    pub torque: Vector3<f64>,
}

/// Kinematic state of one body, in ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    /// Orientation of the body frame.
    pub r: Matrix3<f64>,
    /// Origin position, m.
    pub p: Vector3<f64>,
    /// Angular velocity, rad/s.
    pub w: Vector3<f64>,
    /// Origin velocity, m/s.
    pub v: Vector3<f64>,
    /// Angular acceleration, rad/s².
    pub alpha: Vector3<f64>,
    /// Origin acceleration, m/s².
    pub a: Vector3<f64>,
}

impl BodyState {
    fn ground() -> Self {
        BodyState {
            r: Matrix3::identity(),
            p: Vector3::zeros(),
            w: Vector3::zeros(),
            v: Vector3::zeros(),
            alpha: Vector3::zeros(),
            a: Vector3::zeros(),
        }
    }
    /// Position of a body-fixed point given in body coordinates.
    pub fn point(&self, local: &Vector3<f64>) -> Vector3<f64> {
        self.p + self.r * local
    }
}

/// Per-joint quantities, in ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointState {
    /// Origin of the child frame M, m (where reactions are reported).
    pub origin: Vector3<f64>,
    /// Partial angular velocities `∂ω/∂q̇_c` of the joint's coordinates (up to 6).
    pub jw: [Vector3<f64>; 6],
    /// Partial velocities `∂v_M/∂q̇_c` of M's origin relative to the parent.
    pub jv: [Vector3<f64>; 6],
    /// Wrench force the parent exerts on the child at `origin`, N (after ID).
    pub force: Vector3<f64>,
    /// Wrench moment about `origin`, N·m (after ID).
    pub moment: Vector3<f64>,
}

/// Reusable workspace: kinematics and inverse dynamics without allocation per frame.
#[derive(Debug, Clone)]
pub struct Dynamics<'m> {
    model: &'m OsimModel,
    /// Body states (index = body index; 0 = ground).
    pub bodies: Vec<BodyState>,
    /// Joint states (index = joint index).
    pub joints: Vec<JointState>,
    // Per-body net wrench accumulators (about the inboard joint origin).
    f_acc: Vec<Vector3<f64>>,
    n_acc: Vec<Vector3<f64>>,
    inboard: Vec<usize>,
}

#[inline]
fn rot(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    Rotation3::from_axis_angle(&nalgebra::Unit::new_unchecked(*axis), angle).into_inner()
}

impl<'m> Dynamics<'m> {
    /// Workspace for `model`.
    pub fn new(model: &'m OsimModel) -> Self {
        let nb = model.bodies.len();
        let nj = model.joints.len();
        let mut inboard = vec![usize::MAX; nb];
        for (j, jt) in model.joints.iter().enumerate() {
            inboard[jt.child_body] = j;
        }
        let z = Vector3::zeros();
        Dynamics {
            model,
            bodies: vec![BodyState::ground(); nb],
            joints: vec![
                JointState {
                    origin: z,
                    jw: [z; 6],
                    jv: [z; 6],
                    force: z,
                    moment: z
                };
                nj
            ],
            f_acc: vec![z; nb],
            n_acc: vec![z; nb],
            inboard,
        }
    }

    /// The model.
    pub fn model(&self) -> &OsimModel {
        self.model
    }

    /// Forward kinematics: positions, velocities and accelerations of every body and the
    /// joint partial velocities. Slices are indexed like [`OsimModel::coordinates`].
    ///
    /// # Panics
    /// If a slice is shorter than the number of coordinates.
    pub fn kinematics(&mut self, q: &[f64], qd: &[f64], qdd: &[f64]) {
        let model = self.model;
        let nc = model.coordinates.len();
        assert!(
            q.len() >= nc && qd.len() >= nc && qdd.len() >= nc,
            "coordinate slices too short"
        );
        self.bodies[0] = BodyState::ground();
        for (ji, jt) in model.joints.iter().enumerate() {
            let par = self.bodies[jt.parent_body];
            // Displacements, rates and accelerations of the six transform axes.
            let mut s = [0.0; 6];
            let mut sd = [0.0; 6];
            let mut sdd = [0.0; 6];
            let mut dfd = [0.0; 6];
            for k in 0..6 {
                let ax = &jt.axes[k];
                match ax.coordinate {
                    Some(c) => {
                        let (f, d1, d2) = ax.function.eval(q[c]);
                        s[k] = f;
                        sd[k] = d1 * qd[c];
                        sdd[k] = d2 * qd[c] * qd[c] + d1 * qdd[c];
                        dfd[k] = d1;
                    }
                    None => s[k] = ax.function.value(0.0),
                }
            }
            let a1 = jt.axes[0].axis;
            let a2 = jt.axes[1].axis;
            let a3 = jt.axes[2].axis;
            let r1 = rot(&a1, s[0]);
            let r2 = rot(&a2, s[1]);
            let r3 = rot(&a3, s[2]);
            let r12 = r1 * r2;
            let r_fm = r12 * r3;
            let e = [a1, r1 * a2, r12 * a3];
            let w_rel = e[0] * sd[0] + e[1] * sd[1] + e[2] * sd[2];
            // Rates of the rotated axes e₂, e₃ as Simbody's FunctionBased mobilizer (the
            // CustomJoint of OpenSim) computes them (MobilizedBodyImpl.h, buildHdot):
            // ė₂ = ω₁ × e₂, ė₃ = ω₂ × e₃ with ω₁ the rotation rate due to the joint's first
            // mobility only and ω₂ that due to its first two (all of them when it has ≤ 2).
            // When rotation k is driven by mobility k (every PinJoint, Universal, Gimbal,
            // hip-like CustomJoint) this is the exact ω₁ = a₁ṡ₁, ω₂ = a₁ṡ₁ + e₂ṡ₂; when one
            // coordinate drives several rotations (Rajagopal's knee and patella splines)
            // Simbody uses the whole joint rate, and so, to agree with OpenSim, does this.
            let nmob = jt.coordinates.len();
            let mut om1 = Vector3::zeros();
            let mut om2 = Vector3::zeros();
            for k in 0..3 {
                if let Some(c) = jt.axes[k].coordinate {
                    let mob = jt.coordinates.iter().position(|&x| x == c).unwrap_or(0);
                    let w = e[k] * sd[k];
                    if mob == 0 {
                        om1 += w;
                    }
                    if nmob <= 2 || mob <= 1 {
                        om2 += w;
                    }
                }
            }
            let ed1 = om1.cross(&e[1]);
            let ed2 = om2.cross(&e[2]);
            let wd_rel = e[0] * sdd[0] + e[1] * sdd[1] + e[2] * sdd[2] + ed1 * sd[1] + ed2 * sd[2];
            let b = [jt.axes[3].axis, jt.axes[4].axis, jt.axes[5].axis];
            let p_fm = b[0] * s[3] + b[1] * s[4] + b[2] * s[5];
            let pd_fm = b[0] * sd[3] + b[1] * sd[4] + b[2] * sd[5];
            let pdd_fm = b[0] * sdd[3] + b[1] * sdd[4] + b[2] * sdd[5];

            // Frame F on the parent.
            let r_gf = par.r * jt.parent_frame.r;
            let rf = par.r * jt.parent_frame.p;
            let o_f = par.p + rf;
            let v_f = par.v + par.w.cross(&rf);
            let a_f = par.a + par.alpha.cross(&rf) + par.w.cross(&par.w.cross(&rf));
            // Frame M.
            let r_gm = r_gf * r_fm;
            let d = r_gf * p_fm;
            let o_m = o_f + d;
            let pd_g = r_gf * pd_fm;
            let w_m = par.w + r_gf * w_rel;
            let alpha_m = par.alpha + r_gf * wd_rel + par.w.cross(&(r_gf * w_rel));
            let v_m = v_f + par.w.cross(&d) + pd_g;
            let a_m = a_f
                + par.alpha.cross(&d)
                + par.w.cross(&par.w.cross(&d))
                + 2.0 * par.w.cross(&pd_g)
                + r_gf * pdd_fm;
            // Child body B: X_GB = X_GM · X_BM⁻¹.
            let x_mb: Transform = jt.child_frame.inverse();
            let r_gb = r_gm * x_mb.r;
            let rb = r_gm * x_mb.p;
            let o_b = o_m + rb;
            self.bodies[jt.child_body] = BodyState {
                r: r_gb,
                p: o_b,
                w: w_m,
                v: v_m + w_m.cross(&rb),
                alpha: alpha_m,
                a: a_m + alpha_m.cross(&rb) + w_m.cross(&w_m.cross(&rb)),
            };
            // Partial velocities of this joint's coordinates.
            let js = &mut self.joints[ji];
            js.origin = o_m;
            for (slot, &c) in jt.coordinates.iter().enumerate().take(6) {
                let mut jw = Vector3::zeros();
                let mut jv = Vector3::zeros();
                for k in 0..6 {
                    if jt.axes[k].coordinate == Some(c) {
                        if k < 3 {
                            jw += e[k] * dfd[k];
                        } else {
                            jv += b[k - 3] * dfd[k];
                        }
                    }
                }
                js.jw[slot] = r_gf * jw;
                js.jv[slot] = r_gf * jv;
            }
        }
    }

    /// Inverse dynamics after [`Dynamics::kinematics`]: writes the generalized force of every
    /// coordinate into `tau` (N·m or N; what an ideal actuator on each coordinate must apply)
    /// and stores each joint's transmitted wrench in [`JointState::force`] / `moment`.
    /// `loads` are external loads (e.g. ground reactions); gravity comes from the model.
    ///
    /// # Panics
    /// If `tau` is shorter than the number of coordinates or a load names a missing body.
    pub fn inverse_dynamics(&mut self, loads: &[AppliedLoad], tau: &mut [f64]) {
        let model = self.model;
        let g = model.gravity;
        assert!(tau.len() >= model.coordinates.len(), "tau too short");
        // Net wrench each body needs, about its inboard joint origin.
        for (bi, body) in model.bodies.iter().enumerate().skip(1) {
            let st = &self.bodies[bi];
            let o = self.joints[self.inboard[bi]].origin;
            let rc = st.r * body.com;
            let c = st.p + rc;
            let a_c = st.a + st.alpha.cross(&rc) + st.w.cross(&st.w.cross(&rc));
            let i_g = st.r * body.inertia * st.r.transpose();
            let f = body.mass * (a_c - g);
            let n_c = i_g * st.alpha + st.w.cross(&(i_g * st.w));
            self.f_acc[bi] = f;
            self.n_acc[bi] = n_c + (c - o).cross(&f);
        }
        for l in loads {
            if l.body == 0 {
                continue;
            }
            let o = self.joints[self.inboard[l.body]].origin;
            self.f_acc[l.body] -= l.force;
            self.n_acc[l.body] -= (l.point - o).cross(&l.force) + l.torque;
        }
        // Inward pass.
        for ji in (0..model.joints.len()).rev() {
            let jt = &model.joints[ji];
            let bi = jt.child_body;
            let f = self.f_acc[bi];
            let n = self.n_acc[bi];
            let js = &mut self.joints[ji];
            js.force = f;
            js.moment = n;
            for (slot, &c) in jt.coordinates.iter().enumerate().take(6) {
                tau[c] = js.jw[slot].dot(&n) + js.jv[slot].dot(&f);
            }
            let o = js.origin;
            let pb = jt.parent_body;
            if pb != 0 {
                let op = self.joints[self.inboard[pb]].origin;
                self.f_acc[pb] += f;
                self.n_acc[pb] += n + (o - op).cross(&f);
            }
        }
    }

    /// Ground position of marker `k` of the model (after kinematics).
    pub fn marker_position(&self, k: usize) -> Vector3<f64> {
        let m = &self.model.markers[k];
        self.bodies[m.body].point(&m.location)
    }
}
