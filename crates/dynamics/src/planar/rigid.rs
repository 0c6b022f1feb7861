//! Kinematics of the rigid model from its joint coordinates: `(r_H, θ) => basic points`.
//!
//! Used to build exactly rigid motions (tests, the demo trial, forward dynamics): each segment's
//! distal point is `r_dist = r_prox + L [cos θ, sin θ]`, with θ the absolute angle of the
//! segment (counter-clockwise from +x) and `r_prox` the already-placed parent landmark.

use super::PointKinematics;
use myodyn_model::PlanarModel;

/// State of the rigid model in joint coordinates: root point motion and absolute segment angles
/// with their first and second time derivatives (m, rad, s).
#[derive(Debug, Clone, PartialEq)]
pub struct RigidState {
    /// Root point position, velocity, acceleration.
    pub root: [[f64; 2]; 3],
    /// Absolute angles θ per segment.
    pub theta: Vec<f64>,
    /// θ̇.
    pub omega: Vec<f64>,
    /// θ̈.
    pub alpha: Vec<f64>,
}

/// `(r_H, θ, θ̇, θ̈) => (r, ṙ, r̈)` of every basic point.
pub fn point_kinematics(model: &PlanarModel, st: &RigidState, out: &mut PointKinematics) {
    out.r[model.root_point] = st.root[0];
    out.v[model.root_point] = st.root[1];
    out.a[model.root_point] = st.root[2];
    for (i, s) in model.segments.iter().enumerate() {
        if let (Some(p), Some(xi)) = (s.parent, s.attach) {
            // attached point: a fixed local point of the (already placed) parent; linear in the
            // parent's landmarks, so the same map applies to velocities and accelerations
            let ps = &model.segments[p];
            let map = |a: [f64; 2], b: [f64; 2]| myodyn_model::planar::local_to_ground(a, b, xi);
            let lin = |a: [f64; 2], b: [f64; 2]| {
                let d = [b[0] - a[0], b[1] - a[1]];
                [a[0] + xi[0] * d[0] - xi[1] * d[1], a[1] + xi[0] * d[1] + xi[1] * d[0]]
            };
            out.r[s.prox] = map(out.r[ps.prox], out.r[ps.dist]);
            out.v[s.prox] = lin(out.v[ps.prox], out.v[ps.dist]);
            out.a[s.prox] = lin(out.a[ps.prox], out.a[ps.dist]);
        }
        let (c, sn) = (st.theta[i].cos(), st.theta[i].sin());
        let (w, al, l) = (st.omega[i], st.alpha[i], s.length);
        let o = out.r[s.prox];
        let vo = out.v[s.prox];
        let ao = out.a[s.prox];
        out.r[s.dist] = [o[0] + l * c, o[1] + l * sn];
        out.v[s.dist] = [vo[0] - l * sn * w, vo[1] + l * c * w];
        out.a[s.dist] = [ao[0] - l * (sn * al + c * w * w), ao[1] + l * (c * al - sn * w * w)];
    }
}
