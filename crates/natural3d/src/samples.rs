//! Small test models with every feature of the formulation, shared by the tests, the benches and
//! the golden-file generator (`tools/golden/natural3d_leg.py` builds the identical tree in
//! Pinocchio; keep the numbers in step).
//!
//! [`leg`]: pelvis (root, three points + vector) – thigh (two points + vector) – shank (two
//! points + vector) – foot (three points + vector); spherical hip (y–x–z: flexion, adduction, rotation),
//! revolute knee (y driven; x, z locked at 0.03 and −0.02 rad), universal ankle (y, x driven;
//! z locked at 0). Ground axes x forward, y left, z up; gravity −9.81 m/s² along z.
//!
//! [`body44_golden`]: the body44 instance of the whole-body Pinocchio golden, exported exactly by
//! [`tree_parameters_json`] (`examples/body44_tree.rs`) for `tools/golden/natural3d_body44.py`.

use crate::model::{BodyKind, BodySpec, Inertia, JointSpec, Model};
use crate::rot::{axis_rotation, Sequence};
use nalgebra::{Matrix3, Vector3};

fn inertia(mass: f64, com: [f64; 3], d: [f64; 3], off: [f64; 3]) -> Inertia {
    Inertia {
        mass,
        com: Vector3::from(com),
        inertia: Matrix3::new(
            d[0], off[0], off[1], off[0], d[1], off[2], off[1], off[2], d[2],
        ),
    }
}

fn names(a: &str, b: &str, c: &str) -> [String; 3] {
    [a.to_string(), b.to_string(), c.to_string()]
}

/// The one-leg test model (4 bodies, 6 + 3 + 1 + 2 = 12 DOF).
pub fn leg() -> Model {
    let hip_frame = axis_rotation(2, 0.1) * axis_rotation(0, -0.05);
    let specs = vec![
        BodySpec {
            name: "pelvis".into(),
            kind: BodyKind::ThreePointsOneVector,
            point_j: Vector3::new(0.0, -0.09, -0.07),
            point_k: Vector3::new(0.0, 0.09, -0.07),
            vector_u: Vector3::new(1.0, 0.0, 0.0),
            inertia: inertia(
                10.0,
                [-0.02, 0.0, -0.03],
                [0.08, 0.06, 0.09],
                [0.002, -0.001, 0.0015],
            ),
            joint: JointSpec {
                name: "pelvis".into(),
                parent: None,
                location_in_parent: Vector3::zeros(),
                frame_in_parent: Matrix3::identity(),
                frame_in_child: Matrix3::identity(),
                sequence: Sequence::ZXY,
                driven: [true; 3],
                locked: [0.0; 3],
                axis_names: names("rotation", "obliquity", "tilt"),
            },
        },
        BodySpec {
            name: "thigh".into(),
            kind: BodyKind::TwoPointsOneVector,
            point_j: Vector3::new(0.0, 0.0, -0.42),
            point_k: Vector3::zeros(),
            vector_u: Vector3::new(1.0, 0.0, 0.0),
            inertia: inertia(
                8.0,
                [0.01, 0.005, -0.18],
                [0.12, 0.11, 0.03],
                [0.001, 0.002, -0.003],
            ),
            joint: JointSpec {
                name: "hip".into(),
                parent: Some(0),
                location_in_parent: Vector3::new(0.0, -0.09, -0.07),
                frame_in_parent: hip_frame,
                frame_in_child: hip_frame,
                sequence: Sequence::new([1, 0, 2]).unwrap(),
                driven: [true; 3],
                locked: [0.0; 3],
                axis_names: names("flexion", "adduction", "rotation"),
            },
        },
        BodySpec {
            name: "shank".into(),
            kind: BodyKind::TwoPointsOneVector,
            point_j: Vector3::new(0.0, 0.0, -0.40),
            point_k: Vector3::zeros(),
            vector_u: Vector3::new(1.0, 0.0, 0.0),
            inertia: inertia(
                3.5,
                [0.0, 0.0, -0.17],
                [0.05, 0.05, 0.006],
                [0.0, 0.0005, 0.0],
            ),
            joint: JointSpec {
                name: "knee".into(),
                parent: Some(1),
                location_in_parent: Vector3::new(0.0, 0.0, -0.42),
                frame_in_parent: Matrix3::identity(),
                frame_in_child: Matrix3::identity(),
                sequence: Sequence::new([1, 0, 2]).unwrap(),
                driven: [true, false, false],
                locked: [0.0, 0.03, -0.02],
                axis_names: names("flexion", "adduction", "rotation"),
            },
        },
        BodySpec {
            name: "foot".into(),
            kind: BodyKind::ThreePointsOneVector,
            point_j: Vector3::new(-0.05, 0.0, -0.06),
            point_k: Vector3::new(0.15, 0.01, -0.07),
            vector_u: Vector3::new(0.0, 1.0, 0.0),
            inertia: inertia(
                1.2,
                [0.05, 0.0, -0.04],
                [0.002, 0.008, 0.009],
                [0.0001, 0.0003, 0.0],
            ),
            joint: JointSpec {
                name: "ankle".into(),
                parent: Some(2),
                location_in_parent: Vector3::new(0.0, 0.0, -0.40),
                frame_in_parent: Matrix3::identity(),
                frame_in_child: axis_rotation(2, -0.2),
                sequence: Sequence::new([1, 0, 2]).unwrap(),
                driven: [true, true, false],
                locked: [0.0; 3],
                axis_names: names("flexion", "inversion", "abduction"),
            },
        },
    ];
    Model::new(specs, Vector3::new(0.0, 0.0, -9.81)).expect("the sample leg is valid")
}

/// A smooth test motion of the [`leg`] (`z, ż, z̈` at time `t` s). The knee flexion
/// `0.6 sin(2π·0.8 t)` crosses zero (straight knee) twice per cycle; the same formulas are in
/// `tools/golden/natural3d_leg.py`.
pub fn leg_motion(t: f64) -> ([f64; 12], [f64; 12], [f64; 12]) {
    // each coordinate: a + b sin(w t + c)
    let p: [[f64; 4]; 12] = [
        [0.1, 0.05, 2.0, 0.0],
        [0.0, 0.02, 3.0, 0.5],
        [0.95, 0.03, 4.0, 1.0],
        [0.1, 0.2, 1.5, 0.3],
        [0.0, 0.1, 2.5, 0.2],
        [0.05, 0.15, 2.0, 1.1],
        [-0.3, 0.6, 3.0, 0.0],
        [0.05, 0.2, 2.2, 0.4],
        [0.0, 0.3, 1.7, 0.9],
        [0.0, 0.6, 2.0 * std::f64::consts::PI * 0.8, 0.0],
        [0.1, 0.3, 2.7, 0.6],
        [0.0, 0.25, 3.3, 1.3],
    ];
    let mut z = [0.0; 12];
    let mut zd = [0.0; 12];
    let mut zdd = [0.0; 12];
    for (i, [a, b, w, c]) in p.iter().copied().enumerate() {
        let (s, co) = (w * t + c).sin_cos();
        z[i] = a + b * s;
        zd[i] = b * w * co;
        zdd[i] = -b * w * w * s;
    }
    (z, zd, zdd)
}

/// The body44 instance of the whole-body Pinocchio golden (`tests/pinocchio_body44.rs`,
/// `tools/golden/natural3d_body44.py`): 75 kg, 1.78 m, de Leva lengths
/// ([`crate::body44::Body44Geometry::scaled`]) and non-zero locked angles, so that the locked
/// rotations are exercised away from zero: T12–L1 axial rotation 0.02 rad, knees
/// (ab/adduction, rotation) = (0.04, −0.03) right and (−0.035, 0.025) left, ankle rotation
/// 0.05 right and −0.045 left.
pub fn body44_golden() -> Model {
    use crate::body44::{body44_with_geometry, Body44Geometry};
    let mut g = Body44Geometry::scaled(1.78);
    g.t12l1_locked = [0.0, 0.0, 0.02];
    g.knee_locked = [[0.0, 0.04, -0.03], [0.0, -0.035, 0.025]];
    g.ankle_locked = [[0.0, 0.0, 0.05], [0.0, 0.0, -0.045]];
    body44_with_geometry(75.0, &g).expect("the golden body44 is valid")
}

/// The joint-coordinate tree of a model, exactly (every number as the shortest decimal that
/// round-trips the `f64`), for building the equivalent tree in another tool:
/// `{"gravity": [3], "n_q", "n_dof", "n_constraints", "bodies": [{"name", "parent" (index or
/// null), "parent_name", "joint", "kind", "location_in_parent" [3] (m, parent body frame),
/// "frame_in_parent" / "frame_in_child" (3 × 3, row-major, columns = joint axes in the parent /
/// this body's frame), "sequence" [a1, a2, a3] (0 = x, 1 = y, 2 = z), "driven" [3], "locked"
/// [3] (rad), "z_offset", "mass" (kg), "com" [3] (m, body frame), "inertia" (3 × 3 row-major,
/// kg m², about the COM, body axes), "point_j", "point_k", "vector_u" (body frame)}]}`.
/// Body frame: origin at the proximal joint centre; body orientation in ground
/// `R_parent · frame_in_parent · R_seq(θ) · frame_in_childᵀ` ([`crate::kinematics::body_motions`]).
pub fn tree_parameters_json(model: &Model) -> serde_json::Value {
    use serde_json::json;
    let v3 = |v: &Vector3<f64>| json!([v.x, v.y, v.z]);
    let m3 = |m: &Matrix3<f64>| {
        json!([
            [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
            [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
            [m[(2, 0)], m[(2, 1)], m[(2, 2)]]
        ])
    };
    let bodies: Vec<serde_json::Value> = model
        .bodies
        .iter()
        .map(|b| {
            let s = &b.spec;
            let j = &s.joint;
            json!({
                "name": s.name,
                "parent": j.parent,
                "parent_name": j.parent.map(|p| model.bodies[p].spec.name.clone()),
                "joint": j.name,
                "kind": match s.kind {
                    BodyKind::ThreePointsOneVector => "three_points_one_vector",
                    BodyKind::TwoPointsOneVector => "two_points_one_vector",
                },
                "location_in_parent": v3(&j.location_in_parent),
                "frame_in_parent": m3(&j.frame_in_parent),
                "frame_in_child": m3(&j.frame_in_child),
                "sequence": j.sequence.axes,
                "driven": j.driven,
                "locked": j.locked,
                "axis_names": j.axis_names,
                "z_offset": b.z_offset,
                "mass": s.inertia.mass,
                "com": v3(&s.inertia.com),
                "inertia": m3(&s.inertia.inertia),
                "point_j": v3(&s.point_j),
                "point_k": v3(&s.point_k),
                "vector_u": v3(&s.vector_u),
            })
        })
        .collect();
    json!({
        "gravity": v3(&model.gravity),
        "n_q": model.n_q,
        "n_dof": model.n_dof,
        "n_constraints": model.n_constraints(),
        "bodies": bodies,
    })
}
