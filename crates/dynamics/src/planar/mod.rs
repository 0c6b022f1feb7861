//! Planar inverse dynamics of a tree of segments ([`myodyn_model::PlanarModel`]).
//!
//! Two independent formulations give the same net joint torques and joint reactions on a rigid
//! motion, which is how each checks the other:
//! - [`natural`]: basic points at the joints as coordinates, constant mass matrices, distance
//!   constraints with Lagrange multipliers, torques as force pairs (Czaplicki 2006, seed 003);
//! - [`projection`]: absolute coordinates `p = [x_C, y_C, θ]` per segment, the null-space matrix
//!   `D = ∂g/∂q` and the open-constraint matrix `E = ∂g/∂z` (Blajer's augmented joint coordinate
//!   method, seed 000 eqs. 1–9, seed 001 eqs. 5–10).
//!
//! # Conventions of every output
//! - `torque[i]`: the net moment (N·m) that the proximal segment (for a root segment with a
//!   prescribed root: the unmodelled platform/pelvis) exerts ON segment `i` at its proximal joint,
//!   counter-clockwise positive with x forward and y up.
//! - `reaction[i]`: the force (N) exerted ON segment `i` at its proximal joint by its parent
//!   (or the platform), in ground axes.

pub mod natural;
pub mod projection;
pub mod rigid;

use myodyn_model::PlanarModel;

/// A point load on a segment: a force applied at a ground point (e.g. the ground reaction at the
/// centre of pressure) plus a free moment, all in ground axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointLoad {
    /// Segment the load acts on.
    pub segment: usize,
    /// Force (N), ground axes.
    pub force: [f64; 2],
    /// Point of application (m), ground; the load acts on the segment's material point there.
    pub point: [f64; 2],
    /// Free moment (N·m, counter-clockwise positive).
    pub moment: f64,
}

/// A contact of a segment with the ground whose reaction is an unknown of inverse dynamics
/// (support phase, seed 000 Fig. 4): the ground holds the segment with a force and a moment
/// about `point` (a ground point, e.g. the ankle for a flat foot, the toe joint on the toes),
/// three unknowns `[R_x, R_y, M]`, returned in [`JointLoads::contact`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Segment in contact.
    pub segment: usize,
    /// Reference point of the reaction (ground coordinates, m).
    pub point: [f64; 2],
}

/// Most contacts one inverse-dynamics call accepts.
pub const MAX_CONTACTS: usize = 2;

/// Kinematics of the model's basic points at one instant (ground, SI): the input of the
/// natural formulation. `r[k]`, `v[k]`, `a[k]` belong to landmark `model.points[k]`.
#[derive(Debug, Clone, PartialEq)]
pub struct PointKinematics {
    /// Positions, m.
    pub r: Vec<[f64; 2]>,
    /// Velocities, m/s.
    pub v: Vec<[f64; 2]>,
    /// Accelerations, m/s².
    pub a: Vec<[f64; 2]>,
}

impl PointKinematics {
    /// Zeroed kinematics for `n` points.
    pub fn zeros(n: usize) -> Self {
        Self { r: vec![[0.0; 2]; n], v: vec![[0.0; 2]; n], a: vec![[0.0; 2]; n] }
    }
}

/// Absolute-coordinate kinematics of every segment at one instant: the input of the projection
/// formulation. For segment `i`: `prox[i]`, `dist[i]` its landmark positions (m; they fix the
/// lever arms), `p[i] = [x_C, y_C, θ]`, and its first and second time derivatives.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentKinematics {
    /// Proximal landmark positions, m.
    pub prox: Vec<[f64; 2]>,
    /// Distal landmark positions, m.
    pub dist: Vec<[f64; 2]>,
    /// `[x_C, y_C, θ]` (m, m, rad; θ counter-clockwise from +x of proximal → distal).
    pub p: Vec<[f64; 3]>,
    /// `ṗ`.
    pub pd: Vec<[f64; 3]>,
    /// `p̈`.
    pub pdd: Vec<[f64; 3]>,
}

impl SegmentKinematics {
    /// Zeroed kinematics for `n` segments.
    pub fn zeros(n: usize) -> Self {
        Self {
            prox: vec![[0.0; 2]; n],
            dist: vec![[0.0; 2]; n],
            p: vec![[0.0; 3]; n],
            pd: vec![[0.0; 3]; n],
            pdd: vec![[0.0; 3]; n],
        }
    }

    /// Exact absolute-coordinate kinematics from the kinematics of the basic points (valid for
    /// any point motion; for a rigid motion it is the motion of the rigid segments):
    /// `θ = atan2(d)`, `θ̇ = (d × ḋ)/|d|²`, `θ̈ = (d × d̈)/|d|² − 2 (d·ḋ)(d × ḋ)/|d|⁴`,
    /// COM by [`myodyn_model::planar::local_to_ground`] and its derivatives.
    pub fn fill_from_points(&mut self, model: &PlanarModel, pk: &PointKinematics) {
        for (i, s) in model.segments.iter().enumerate() {
            let (a, b) = (pk.r[s.prox], pk.r[s.dist]);
            let (va, vb) = (pk.v[s.prox], pk.v[s.dist]);
            let (aa, ab) = (pk.a[s.prox], pk.a[s.dist]);
            let d = sub(b, a);
            let dd = sub(vb, va);
            let ddd = sub(ab, aa);
            let l2 = dot(d, d);
            let th = d[1].atan2(d[0]);
            let w = cross(d, dd) / l2;
            let al = cross(d, ddd) / l2 - 2.0 * dot(d, dd) * cross(d, dd) / (l2 * l2);
            let xi = s.com;
            // r_C = a + ξ d + η R d ; linear in (a, d), so the same map applies to derivatives.
            let map = |o: [f64; 2], e: [f64; 2]| [o[0] + xi[0] * e[0] - xi[1] * e[1], o[1] + xi[0] * e[1] + xi[1] * e[0]];
            let c = map(a, d);
            let vc = map(va, dd);
            let ac = map(aa, ddd);
            self.prox[i] = a;
            self.dist[i] = b;
            self.p[i] = [c[0], c[1], th];
            self.pd[i] = [vc[0], vc[1], w];
            self.pdd[i] = [ac[0], ac[1], al];
        }
    }
}

/// Net joint loads of one frame. Indexed by segment: entry `i` is the proximal joint of segment
/// `i` (see the module conventions); for a free root the root segments' entries are unused (0).
#[derive(Debug, Clone, PartialEq)]
pub struct JointLoads {
    /// Net joint torques, N·m.
    pub torque: Vec<f64>,
    /// Joint reaction forces on the distal segment, N, ground axes.
    pub reaction: Vec<[f64; 2]>,
    /// Free root only: residuals of the three equations no joint torque enters (seed 000 §5):
    /// total external force minus rate of linear momentum (x, y; N) and the corresponding
    /// moment about the root point (N·m). Zero for consistent data; 0 for a prescribed root.
    pub residual: [f64; 3],
    /// Ground reactions of the contacts, in the order given: `[R_x, R_y, M]` (N, N, N·m about the
    /// contact's point), the force and moment the ground exerts ON the segment.
    pub contact: Vec<[f64; 3]>,
}

impl JointLoads {
    /// Zeroed loads for `n` segments.
    pub fn zeros(n: usize) -> Self {
        Self { torque: vec![0.0; n], reaction: vec![[0.0; 2]; n], residual: [0.0; 3], contact: Vec::with_capacity(MAX_CONTACTS) }
    }
}

/// Errors of planar inverse dynamics.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    /// Input sizes do not match the model.
    #[error("{what}: expected {expected} entries for model '{model}', got {got}")]
    Size {
        /// Which input.
        what: &'static str,
        /// Model name.
        model: String,
        /// Expected count.
        expected: usize,
        /// Count given.
        got: usize,
    },
    /// A load names a segment the model does not have.
    #[error("a load acts on segment index {0}, which the model does not have")]
    LoadSegment(usize),
    /// The linear system is singular (degenerate configuration, e.g. two coincident landmarks).
    #[error("singular system in the {formulation} formulation: {source}")]
    Singular {
        /// Formulation name.
        formulation: &'static str,
        /// Details.
        source: crate::dense::Singular,
    },
    /// Non-finite input.
    #[error("non-finite input: {0}")]
    NonFinite(&'static str),
    /// More unknowns than equations (e.g. contacts on a model with a prescribed root).
    #[error("{formulation} formulation: {unknowns} unknowns for {equations} equations; the loads are not determined")]
    Underdetermined {
        /// Formulation name.
        formulation: &'static str,
        /// Unknowns.
        unknowns: usize,
        /// Equations.
        equations: usize,
    },
    /// Too many contacts.
    #[error("{0} contacts given; at most {MAX_CONTACTS} are supported")]
    TooManyContacts(usize),
}

#[inline]
pub(crate) fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}
#[inline]
pub(crate) fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
/// z-component of a × b.
#[inline]
pub(crate) fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Power balance terms of one frame (W), for checking results against the work–energy theorem:
/// `joint + root + external = d(T + V)/dt`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerTerms {
    /// Σ joint torque × (ω_distal − ω_proximal); the platform of a prescribed root does not rotate.
    pub joint: f64,
    /// Root reaction power on the prescribed root point's velocity (0 for a free root).
    pub root: f64,
    /// Power of the point loads at the velocity of the segments' material points under them, plus
    /// free moments × ω.
    pub external: f64,
    /// Kinetic energy, J.
    pub kinetic: f64,
    /// Potential energy (m g y_C summed), J.
    pub potential: f64,
}

/// Compute [`PowerTerms`] for a frame. `sk` gives `ṗ` (velocities) of the segments.
pub fn power_terms(model: &PlanarModel, sk: &SegmentKinematics, loads: &[PointLoad], out: &JointLoads, root_velocity: [f64; 2]) -> PowerTerms {
    let mut joint = 0.0;
    for i in model.jointed_segments() {
        let w_parent = model.segments[i].parent.map_or(0.0, |p| sk.pd[p][2]);
        joint += out.torque[i] * (sk.pd[i][2] - w_parent);
    }
    let mut root = 0.0;
    if model.root == myodyn_model::RootMode::Prescribed {
        for (i, s) in model.segments.iter().enumerate() {
            if s.parent.is_none() {
                root += dot(out.reaction[i], root_velocity);
            }
        }
    }
    let mut external = 0.0;
    for l in loads {
        let c = [sk.p[l.segment][0], sk.p[l.segment][1]];
        let vc = [sk.pd[l.segment][0], sk.pd[l.segment][1]];
        let w = sk.pd[l.segment][2];
        let rel = sub(l.point, c);
        let vp = [vc[0] - w * rel[1], vc[1] + w * rel[0]];
        external += dot(l.force, vp) + l.moment * w;
    }
    let mut kinetic = 0.0;
    let mut potential = 0.0;
    for (i, s) in model.segments.iter().enumerate() {
        let v = sk.pd[i];
        kinetic += 0.5 * s.mass * (v[0] * v[0] + v[1] * v[1]) + 0.5 * s.inertia * v[2] * v[2];
        potential += s.mass * model.gravity * sk.p[i][1];
    }
    PowerTerms { joint, root, external, kinetic, potential }
}
