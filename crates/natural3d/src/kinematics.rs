//! Minimal (joint) coordinates ↔ natural coordinates.
//!
//! The minimal coordinates are `z = [t_x, t_y, t_z, θ1, θ2, θ3 of the root, then the driven
//! angles of every other joint in body order]` (m and rad; [`Model::n_dof`] entries). From
//! `(z, ż, z̈)` this module computes the rigid motion of every body (recursive, like any
//! joint-coordinate tree) and from it the natural coordinates `(q, q̇, q̈)`, which then satisfy the
//! position, velocity and acceleration constraints exactly — the input the inverse dynamics needs
//! (seed 002 §3: "consistent" kinematics).

use crate::model::{basis_from_q, Model};
use nalgebra::{Matrix3, Vector3};

/// Rigid motion of one body, ground axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyMotion {
    /// Orientation: columns are the body-frame axes in ground.
    pub rot: Matrix3<f64>,
    /// Body-frame origin (the proximal joint centre `r_i`), m.
    pub origin: Vector3<f64>,
    /// Angular velocity, rad/s.
    pub omega: Vector3<f64>,
    /// Velocity of the origin, m/s.
    pub vel: Vector3<f64>,
    /// Angular acceleration, rad/s².
    pub alpha: Vector3<f64>,
    /// Acceleration of the origin, m/s².
    pub acc: Vector3<f64>,
}

impl Default for BodyMotion {
    fn default() -> Self {
        BodyMotion {
            rot: Matrix3::identity(),
            origin: Vector3::zeros(),
            omega: Vector3::zeros(),
            vel: Vector3::zeros(),
            alpha: Vector3::zeros(),
            acc: Vector3::zeros(),
        }
    }
}

/// The three angles (rad) of body `b`'s proximal joint: driven ones from `z` (or `zd`, `zdd`
/// for rates), locked ones from the spec (rates zero).
pub fn joint_angles(model: &Model, b: usize, z: &[f64], rate: bool) -> [f64; 3] {
    let body = &model.bodies[b];
    if b == 0 {
        return [z[3], z[4], z[5]];
    }
    let mut out = [0.0; 3];
    let mut k = body.z_offset;
    for a in 0..3 {
        if body.spec.joint.driven[a] {
            out[a] = z[k];
            k += 1;
        } else {
            out[a] = if rate { 0.0 } else { body.spec.joint.locked[a] };
        }
    }
    out
}

/// `(z, ż, z̈) => motions[b]` for every body (recursive forward kinematics).
///
/// Shapes: `z, zd, zdd` have [`Model::n_dof`] entries, `out` one per body.
pub fn body_motions(model: &Model, z: &[f64], zd: &[f64], zdd: &[f64], out: &mut [BodyMotion]) {
    for (b, body) in model.bodies.iter().enumerate() {
        let j = &body.spec.joint;
        let th = joint_angles(model, b, z, false);
        let thd = joint_angles(model, b, zd, true);
        let thdd = joint_angles(model, b, zdd, true);
        let parent = match j.parent {
            Some(p) => out[p],
            None => BodyMotion::default(),
        };
        let rp = parent.rot * j.frame_in_parent;
        let rot = rp * j.sequence.matrix(th) * j.frame_in_child.transpose();
        let axes = j.sequence.axes_in_proximal(th);
        let mut omega = parent.omega;
        let mut alpha = parent.alpha;
        for k in 0..3 {
            let e = rp * axes[k];
            alpha += e * thdd[k] + omega.cross(&e) * thd[k];
            omega += e * thd[k];
        }
        let (origin, vel, acc) = match j.parent {
            None => (
                Vector3::new(z[0], z[1], z[2]),
                Vector3::new(zd[0], zd[1], zd[2]),
                Vector3::new(zdd[0], zdd[1], zdd[2]),
            ),
            Some(_) => {
                let d = parent.rot * j.location_in_parent;
                (
                    parent.origin + d,
                    parent.vel + parent.omega.cross(&d),
                    parent.acc
                        + parent.alpha.cross(&d)
                        + parent.omega.cross(&parent.omega.cross(&d)),
                )
            }
        };
        out[b] = BodyMotion {
            rot,
            origin,
            omega,
            vel,
            alpha,
            acc,
        };
    }
}

/// `motions => (q, q̇, q̈)`: natural coordinates of every body from its rigid motion.
/// `q, qd, qdd` have [`Model::n_q`] entries.
pub fn natural_from_motions(
    model: &Model,
    motions: &[BodyMotion],
    q: &mut [f64],
    qd: &mut [f64],
    qdd: &mut [f64],
) {
    for (b, body) in model.bodies.iter().enumerate() {
        let m = &motions[b];
        let s = &body.spec;
        let mut put = |k: usize, local: &Vector3<f64>, is_point: bool| {
            let p = m.rot * local;
            let (r, v, a) = if is_point {
                (
                    m.origin + p,
                    m.vel + m.omega.cross(&p),
                    m.acc + m.alpha.cross(&p) + m.omega.cross(&m.omega.cross(&p)),
                )
            } else {
                (
                    p,
                    m.omega.cross(&p),
                    m.alpha.cross(&p) + m.omega.cross(&m.omega.cross(&p)),
                )
            };
            let o = body.q_offset + 3 * k;
            q[o..o + 3].copy_from_slice(r.as_slice());
            qd[o..o + 3].copy_from_slice(v.as_slice());
            qdd[o..o + 3].copy_from_slice(a.as_slice());
        };
        let u = s.vector_u.normalize();
        put(0, &Vector3::zeros(), true);
        put(1, &s.point_j, true);
        match s.kind {
            crate::model::BodyKind::ThreePointsOneVector => {
                put(2, &s.point_k, true);
                put(3, &u, false);
            }
            crate::model::BodyKind::TwoPointsOneVector => put(2, &u, false),
        }
    }
}

/// World directions of the joint-frame axes of body `b`'s proximal joint: `(parent side,
/// child side)`, columns = axes, computed from the natural coordinates `q`.
pub fn joint_frames_from_q(model: &Model, b: usize, q: &[f64]) -> (Matrix3<f64>, Matrix3<f64>) {
    let body = &model.bodies[b];
    let nq = body.spec.kind.n_coords();
    let xc = basis_from_q(body.spec.kind, &q[body.q_offset..body.q_offset + nq]);
    let axes = |coef: &Matrix3<f64>, x: &[Vector3<f64>; 4]| {
        Matrix3::from_columns(
            &[0, 1, 2].map(|k| x[1] * coef[(k, 0)] + x[2] * coef[(k, 1)] + x[3] * coef[(k, 2)]),
        )
    };
    let dc = axes(&body.joint_axes_child, &xc);
    let pc = match body.spec.joint.parent {
        None => body.joint_axes_parent.transpose(),
        Some(p) => {
            let pb = &model.bodies[p];
            let np = pb.spec.kind.n_coords();
            let xp = basis_from_q(pb.spec.kind, &q[pb.q_offset..pb.q_offset + np]);
            axes(&body.joint_axes_parent, &xp)
        }
    };
    (pc, dc)
}

/// Joint angles (rad) of body `b`'s proximal joint from the natural coordinates `q`.
pub fn joint_angles_from_q(model: &Model, b: usize, q: &[f64]) -> [f64; 3] {
    let (p, d) = joint_frames_from_q(model, b, q);
    model.bodies[b]
        .spec
        .joint
        .sequence
        .angles(&(p.transpose() * d))
}
