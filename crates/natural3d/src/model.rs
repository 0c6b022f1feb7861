//! Rigid bodies in spatial natural coordinates and the tree model that joins them.
//!
//! ## Bodies (Jalón & Bayo 1994, ch. 3; seed 002 §2)
//! Each body is described by the global Cartesian coordinates of points and unit vectors fixed
//! in it. Two kinds, as in seed 002:
//!
//! * [`BodyKind::ThreePointsOneVector`]: `q_b = [r_i, r_j, r_k, u]` (12 coordinates). Every body
//!   point is `p = r_i + c1 (r_j − r_i) + c2 (r_k − r_i) + c3 u`, linear in `q_b`, so the mass
//!   matrix is constant (seed 002: hands, feet, head).
//! * [`BodyKind::TwoPointsOneVector`]: `q_b = [r_i, r_j, u]` (9 coordinates). Body points are
//!   `p = r_i + c1 (r_j − r_i) + c2 u + c3 (r_j − r_i) × u`; the cross product makes the mass
//!   matrix depend on `q_b` (seed 002: long bones and trunk).
//!
//! Both are written with four *basis vectors* `x_0 = r_i` and `x_1, x_2, x_3` (the three
//! directions above), so that `p = Σ_a ĉ_a x_a` with `ĉ = [1, c1, c2, c3]` constant for a
//! material point. The inertia enters through the 4 × 4 matrix `M̂ = ∫ ĉ ĉᵀ dm` computed from the
//! mass, the centre of mass and the inertia tensor (`∫ p pᵀ dm = m c cᵀ + ½ tr(I_G) 𝟙 − I_G` in
//! the body frame); the generalised inertia force is `Σ_a (∂x_a/∂q)ᵀ Σ_b M̂_ab ẍ_b`, which for
//! the constant-mass-matrix kind is `M q̈` and for the other kind contains the quadratic velocity
//! terms of `ẍ_3 = ẍ_1 × x_2 + 2 ẋ_1 × ẋ_2 + x_1 × ẍ_2`.
//!
//! ## Constraints (seed 002 Table 1, eq. 3.2)
//! * rigid body: constant scalar products `x_a · x_b` of the direction vectors (constant
//!   distance, unit length, constant angles): 6 for the first kind, 3 for the second;
//! * joint: the distal body's `r_i` coincides with a point of the proximal body (3 equations; a
//!   spherical joint), and three scalar-product equations on the relative orientation, each
//!   either a driver (the angle follows the motion: a degree of freedom) or a constant-angle
//!   constraint (a locked rotation: a revolute joint locks two, a universal joint one). Like seed
//!   002's "additional rigid bodies, points and unit vectors at the joints that are physically
//!   the same but mathematically distinguishable", the joint point and axes are *not* shared
//!   coordinates but coincidence / scalar-product constraints, so every reaction component is a
//!   Lagrange multiplier. See [`crate::rot`] for the regular driver constraints.
//! * the root (pelvis) is joined to the ground by 3 translation drivers and 3 rotation drivers;
//!   their multipliers are the residual force and moment (zero for consistent data).
//!
//! Every constraint is at most quadratic in `q` (bilinear in the orientation equations of a
//! two-point body, where `x_3` is itself a product), so the Jacobian is linear in `q` for the
//! first kind and at most quadratic otherwise.

use crate::error::{Natural3dError, Result};
use crate::rot::Sequence;
use nalgebra::{Matrix3, Matrix4, Vector3};

/// Which natural coordinates describe a body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyKind {
    /// Three points and one unit vector, `[r_i, r_j, r_k, u]`: constant mass matrix.
    ThreePointsOneVector,
    /// Two points and one unit vector, `[r_i, r_j, u]`: mass matrix depends on `q`.
    TwoPointsOneVector,
}

impl BodyKind {
    /// Number of natural coordinates (12 or 9).
    pub fn n_coords(self) -> usize {
        match self {
            BodyKind::ThreePointsOneVector => 12,
            BodyKind::TwoPointsOneVector => 9,
        }
    }
    /// Number of rigid-body constraints (6 or 3).
    pub fn n_rigid(self) -> usize {
        match self {
            BodyKind::ThreePointsOneVector => 6,
            BodyKind::TwoPointsOneVector => 3,
        }
    }
}

/// Inertial parameters in the body frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, body-frame axes (kg m²).
    pub inertia: Matrix3<f64>,
}

/// The proximal joint of a body: how it hangs from its parent (or, for the root, from the
/// ground).
#[derive(Clone, Debug, PartialEq)]
pub struct JointSpec {
    /// Joint name, used in output columns (`hip_r`).
    pub name: String,
    /// Parent body index (`None` for the root, which hangs from the ground with 6 DOF).
    pub parent: Option<usize>,
    /// Joint centre in the parent body frame (m); ignored for the root.
    pub location_in_parent: Vector3<f64>,
    /// Joint-frame axes as columns, in the parent body frame (ground for the root).
    pub frame_in_parent: Matrix3<f64>,
    /// Joint-frame axes as columns, in this body's frame (the frames coincide at zero angles).
    pub frame_in_child: Matrix3<f64>,
    /// Cardan sequence of the relative rotation.
    pub sequence: Sequence,
    /// Which of θ1, θ2, θ3 are degrees of freedom (driven); the others are locked. The root must
    /// have all three driven.
    pub driven: [bool; 3],
    /// Values (rad) of the locked angles (ignored for driven ones).
    pub locked: [f64; 3],
    /// Names of the three axes for output columns (`flexion`, `adduction`, `rotation`).
    pub axis_names: [String; 3],
}

/// A body as the user defines it (body frame: origin at the proximal joint centre `r_i`).
#[derive(Clone, Debug, PartialEq)]
pub struct BodySpec {
    /// Body name.
    pub name: String,
    /// Kind of natural coordinates.
    pub kind: BodyKind,
    /// Second point `r_j` in the body frame (m), usually the distal joint centre.
    pub point_j: Vector3<f64>,
    /// Third point `r_k` in the body frame (m); used by [`BodyKind::ThreePointsOneVector`] only.
    pub point_k: Vector3<f64>,
    /// Unit vector `u` in the body frame (normalised on build).
    pub vector_u: Vector3<f64>,
    /// Inertial parameters.
    pub inertia: Inertia,
    /// The proximal joint.
    pub joint: JointSpec,
}

/// A body ready for computation: the spec plus derived constants.
#[derive(Clone, Debug)]
pub struct Body {
    /// The definition.
    pub spec: BodySpec,
    /// Offset of this body's coordinates in `q`.
    pub q_offset: usize,
    /// Offset of this body's driven angles in the minimal coordinates `z` (after the base's 6).
    pub z_offset: usize,
    /// Children (bodies whose parent this is).
    pub children: Vec<usize>,
    /// Inverse of the body-frame basis `[x1 x2 x3]`.
    pub basis_inv: Matrix3<f64>,
    /// `M̂ = ∫ ĉ ĉᵀ dm` (4 × 4, kg / kg m / kg m²).
    pub mhat: Matrix4<f64>,
    /// Reference values of the rigid scalar products (first `n_rigid` used).
    pub rigid_ref: [f64; 6],
    /// ĉ of the joint centre on the parent (`[1, c1, c2, c3]` in the parent's basis).
    pub joint_chat: [f64; 4],
    /// Parent joint axes as coefficients on the parent's `x1..x3` (row k = axis k); for the
    /// root, the ground axes themselves (rows).
    pub joint_axes_parent: Matrix3<f64>,
    /// Own joint axes as coefficients on this body's `x1..x3` (row l = axis l).
    pub joint_axes_child: Matrix3<f64>,
}

/// Rigid-body scalar-product pairs (indices into x1..x3 as 1..3).
pub(crate) const RIGID_PAIRS_A: [(usize, usize); 6] =
    [(1, 1), (1, 2), (1, 3), (2, 2), (2, 3), (3, 3)];
pub(crate) const RIGID_PAIRS_B: [(usize, usize); 3] = [(1, 1), (1, 2), (2, 2)];

impl Body {
    /// Rigid pairs of this body's kind.
    pub(crate) fn rigid_pairs(&self) -> &'static [(usize, usize)] {
        match self.spec.kind {
            BodyKind::ThreePointsOneVector => &RIGID_PAIRS_A,
            BodyKind::TwoPointsOneVector => &RIGID_PAIRS_B,
        }
    }
    /// The body-frame basis `[x1 x2 x3]` as columns.
    pub fn local_basis(spec: &BodySpec) -> Matrix3<f64> {
        let u = spec.vector_u.normalize();
        match spec.kind {
            BodyKind::ThreePointsOneVector => {
                Matrix3::from_columns(&[spec.point_j, spec.point_k, u])
            }
            BodyKind::TwoPointsOneVector => {
                Matrix3::from_columns(&[spec.point_j, u, spec.point_j.cross(&u)])
            }
        }
    }
    /// ĉ = `[1, c1, c2, c3]` of a body-frame point `p`.
    pub fn chat(&self, p: &Vector3<f64>) -> [f64; 4] {
        let c = self.basis_inv * p;
        [1.0, c.x, c.y, c.z]
    }
}

/// A tree of bodies in spatial natural coordinates (immutable; see [`crate::inverse::Data`] for
/// the per-frame workspace).
#[derive(Clone, Debug)]
pub struct Model {
    /// Bodies in topological order (body 0 is the root, every parent precedes its children).
    pub bodies: Vec<Body>,
    /// Number of natural coordinates `n = Σ n_b`.
    pub n_q: usize,
    /// Number of degrees of freedom (6 + driven joint angles).
    pub n_dof: usize,
    /// Gravity (m/s², ground axes).
    pub gravity: Vector3<f64>,
}

fn is_rotation(m: &Matrix3<f64>) -> bool {
    (m.transpose() * m - Matrix3::identity()).abs().max() < 1e-9
        && (m.determinant() - 1.0).abs() < 1e-9
}

impl Model {
    /// Validate the specs and derive the constants.
    ///
    /// # Errors
    /// [`Natural3dError::Model`] naming the body: root not first / parent after child, frames not
    /// proper rotations, degenerate basis (points collinear, `u` in the plane of the points for
    /// two-point bodies), non-positive mass, inertia not symmetric positive definite or violating
    /// the triangle inequality, non-finite numbers.
    pub fn new(specs: Vec<BodySpec>, gravity: Vector3<f64>) -> Result<Model> {
        if specs.is_empty() {
            return Err(Natural3dError::Model {
                body: "-".into(),
                reason: "no bodies".into(),
            });
        }
        let mut bodies: Vec<Body> = Vec::with_capacity(specs.len());
        let (mut q_off, mut z_off) = (0usize, 6usize);
        for (b, spec) in specs.into_iter().enumerate() {
            let err = |reason: String| Natural3dError::Model {
                body: spec.name.clone(),
                reason,
            };
            match (b, spec.joint.parent) {
                (0, None) => {
                    #[allow(clippy::collapsible_match, reason = "a guard would send a valid root to the `(_, None)` arm")]
                    if spec.joint.driven != [true; 3] {
                        return Err(err("the root's three rotations must all be driven".into()));
                    }
                }
                (0, Some(_)) => return Err(err("body 0 must be the root (parent None)".into())),
                (_, None) => return Err(err("only body 0 may be the root".into())),
                (_, Some(p)) if p >= b => {
                    return Err(err(format!(
                        "parent index {p} must precede the body (index {b})"
                    )))
                }
                _ => {}
            }
            let finite = spec
                .point_j
                .iter()
                .chain(spec.point_k.iter())
                .chain(spec.vector_u.iter())
                .chain(spec.inertia.com.iter())
                .chain(spec.inertia.inertia.iter())
                .chain(spec.joint.location_in_parent.iter())
                .all(|v| v.is_finite())
                && spec.inertia.mass.is_finite();
            if !finite {
                return Err(err("non-finite geometry or inertia".into()));
            }
            if !(spec.inertia.mass > 0.0) {
                return Err(err(format!(
                    "mass must be > 0 kg, got {}",
                    spec.inertia.mass
                )));
            }
            let i = spec.inertia.inertia;
            if (i - i.transpose()).abs().max() > 1e-12 * i.abs().max().max(1e-30) {
                return Err(err("inertia tensor must be symmetric".into()));
            }
            let ev = i.symmetric_eigen().eigenvalues;
            let tol = 1e-9 * ev.abs().max();
            if ev.min() <= 0.0
                || ev[0] > ev[1] + ev[2] + tol
                || ev[1] > ev[0] + ev[2] + tol
                || ev[2] > ev[0] + ev[1] + tol
            {
                return Err(err(format!("inertia principal moments {:?} kg m² must be > 0 and satisfy the triangle inequality", ev.as_slice())));
            }
            if !is_rotation(&spec.joint.frame_in_parent) || !is_rotation(&spec.joint.frame_in_child)
            {
                return Err(err(format!("joint '{}': frame_in_parent and frame_in_child must be proper rotation matrices", spec.joint.name)));
            }
            if spec.vector_u.norm() < 1e-9 {
                return Err(err("vector_u must be non-zero".into()));
            }
            let basis = Body::local_basis(&spec);
            let scale = spec.point_j.norm().max(1e-3);
            if basis.determinant().abs() < 1e-6 * scale * scale * scale {
                return Err(err(format!("degenerate natural-coordinate basis (det {:e}): points collinear or u in their plane", basis.determinant())));
            }
            let basis_inv = basis
                .try_inverse()
                .ok_or_else(|| err("basis not invertible".into()))?;
            // M̂ = ∫ ĉ ĉᵀ dm with ĉ = [1, c], c = B⁻¹ p.
            let m = spec.inertia.mass;
            let com = spec.inertia.com;
            let s = m * com * com.transpose() + Matrix3::identity() * (0.5 * i.trace()) - i;
            let cc = basis_inv * s * basis_inv.transpose();
            let cm = basis_inv * com * m;
            let mut mhat = Matrix4::zeros();
            mhat[(0, 0)] = m;
            for a in 0..3 {
                mhat[(0, a + 1)] = cm[a];
                mhat[(a + 1, 0)] = cm[a];
                for c in 0..3 {
                    mhat[(a + 1, c + 1)] = cc[(a, c)];
                }
            }
            let mut rigid_ref = [0.0; 6];
            let pairs: &[(usize, usize)] = match spec.kind {
                BodyKind::ThreePointsOneVector => &RIGID_PAIRS_A,
                BodyKind::TwoPointsOneVector => &RIGID_PAIRS_B,
            };
            for (r, &(a, c)) in pairs.iter().enumerate() {
                rigid_ref[r] = basis.column(a - 1).dot(&basis.column(c - 1));
            }
            let (joint_chat, joint_axes_parent) = match spec.joint.parent {
                None => ([1.0, 0.0, 0.0, 0.0], spec.joint.frame_in_parent.transpose()),
                Some(p) => {
                    let pb = &bodies[p];
                    let ch = pb.chat(&spec.joint.location_in_parent);
                    (
                        (ch),
                        (pb.basis_inv * spec.joint.frame_in_parent).transpose(),
                    )
                }
            };
            let joint_axes_child = (basis_inv * spec.joint.frame_in_child).transpose();
            let n_driven = if b == 0 {
                0
            } else {
                spec.joint.driven.iter().filter(|d| **d).count()
            };
            let nq = spec.kind.n_coords();
            if let Some(p) = spec.joint.parent {
                bodies[p].children.push(b);
            }
            bodies.push(Body {
                spec,
                q_offset: q_off,
                z_offset: if b == 0 { 0 } else { z_off },
                children: Vec::new(),
                basis_inv,
                mhat,
                rigid_ref,
                joint_chat,
                joint_axes_parent,
                joint_axes_child,
            });
            q_off += nq;
            z_off += n_driven;
        }
        Ok(Model {
            bodies,
            n_q: q_off,
            n_dof: z_off,
            gravity,
        })
    }

    /// Index of a body by name.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.spec.name == name)
    }

    /// Number of constraint equations (rigid + 6 per joint incl. the root's drivers) — equals
    /// `n_q`, so the multipliers are unique.
    pub fn n_constraints(&self) -> usize {
        self.bodies.iter().map(|b| b.spec.kind.n_rigid() + 6).sum()
    }
}

/// Basis vectors `x_0..x_3` of body `b` from its block of `q` (ground axes).
#[inline]
pub(crate) fn basis_from_q(kind: BodyKind, qb: &[f64]) -> [Vector3<f64>; 4] {
    let v = |k: usize| Vector3::new(qb[3 * k], qb[3 * k + 1], qb[3 * k + 2]);
    match kind {
        BodyKind::ThreePointsOneVector => {
            let (ri, rj, rk, u) = (v(0), v(1), v(2), v(3));
            [ri, rj - ri, rk - ri, u]
        }
        BodyKind::TwoPointsOneVector => {
            let (ri, rj, u) = (v(0), v(1), v(2));
            let d = rj - ri;
            [ri, d, u, d.cross(&u)]
        }
    }
}

/// First and second time derivatives of the basis vectors from `q, q̇, q̈` blocks.
#[inline]
pub(crate) fn basis_rates(
    kind: BodyKind,
    qb: &[f64],
    qdb: &[f64],
    qddb: &[f64],
) -> ([Vector3<f64>; 4], [Vector3<f64>; 4], [Vector3<f64>; 4]) {
    match kind {
        BodyKind::ThreePointsOneVector => (
            basis_from_q(kind, qb),
            basis_from_q(kind, qdb),
            basis_from_q(kind, qddb),
        ),
        BodyKind::TwoPointsOneVector => {
            let x = basis_from_q(kind, qb);
            let lin = |s: &[f64]| {
                let v = |k: usize| Vector3::new(s[3 * k], s[3 * k + 1], s[3 * k + 2]);
                (v(0), v(1) - v(0), v(2))
            };
            let (a0, a1, a2) = lin(qdb);
            let (b0, b1, b2) = lin(qddb);
            let xd3 = a1.cross(&x[2]) + x[1].cross(&a2);
            let xdd3 = b1.cross(&x[2]) + 2.0 * a1.cross(&a2) + x[1].cross(&b2);
            (x, [a0, a1, a2, xd3], [b0, b1, b2, xdd3])
        }
    }
}

/// Chain an x-space gradient/force `g[0..4]` (conjugate to `x_0..x_3`) to the body's `q` block
/// (`out.len() == n_coords`): `out = (∂x/∂q_b)ᵀ g`.
#[inline]
pub(crate) fn chain_to_q(
    kind: BodyKind,
    x: &[Vector3<f64>; 4],
    g: &[Vector3<f64>; 4],
    out: &mut [f64],
) {
    let put = |out: &mut [f64], k: usize, v: Vector3<f64>| {
        out[3 * k] = v.x;
        out[3 * k + 1] = v.y;
        out[3 * k + 2] = v.z;
    };
    match kind {
        BodyKind::ThreePointsOneVector => {
            put(out, 0, g[0] - g[1] - g[2]);
            put(out, 1, g[1]);
            put(out, 2, g[2]);
            put(out, 3, g[3]);
        }
        BodyKind::TwoPointsOneVector => {
            let g1 = g[1] + x[2].cross(&g[3]);
            let g2 = g[2] + g[3].cross(&x[1]);
            put(out, 0, g[0] - g1);
            put(out, 1, g1);
            put(out, 2, g2);
        }
    }
}
