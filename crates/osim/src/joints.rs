//! OpenSim joint types as six-axis `CustomJoint` transforms, and OpenSim's coordinate
//! motion-type rule.
//!
//! Each supported joint is written as three rotations (body-fixed sequence, each axis in the
//! frame produced by the preceding rotations) and three translations in the parent joint
//! frame F, every active axis a `LinearFunction` of slope 1 of one coordinate, so q̇ = u
//! exactly as in the Simbody mobilizer OpenSim builds for it:
//!
//! | joint | Simbody mobilizer | coordinates → axes |
//! |---|---|---|
//! | `PinJoint` | Pin | rz → rotation about F z |
//! | `SliderJoint` | Slider | tx → translation along F x |
//! | `UniversalJoint` | Universal | rx → rotation about F x, ry → about the rotated y |
//! | `GimbalJoint` | Gimbal (body-fixed 1-2-3, q̇ = u) | rx, ry, rz → x, rotated y, rotated z |
//! | `PlanarJoint` | Planar | rz → rotation about F z, tx, ty → translation along F x, y |
//! | `WeldJoint` | Weld | none |
//!
//! Refused by name: `BallJoint` and `FreeJoint` (Simbody Ball/Free mobilizers: their
//! generalized speeds are angular-velocity components, not Euler-angle rates, so their
//! generalized forces are not what a per-coordinate formulation gives), `EllipsoidJoint`
//! (the Ellipsoid mobilizer's translation follows the ellipsoid surface), and every other
//! joint tag.

use crate::model::{JointKind, MotionType, TransformAxis};
use crate::Function;
use nalgebra::Vector3;

/// The kind of a joint element tag, or why it is refused.
pub fn joint_kind(tag: &str) -> std::result::Result<JointKind, String> {
    Ok(match tag {
        "CustomJoint" => JointKind::Custom,
        "PinJoint" => JointKind::Pin,
        "WeldJoint" => JointKind::Weld,
        "UniversalJoint" => JointKind::Universal,
        "GimbalJoint" => JointKind::Gimbal,
        "PlanarJoint" => JointKind::Planar,
        "SliderJoint" => JointKind::Slider,
        "BallJoint" | "FreeJoint" => {
            return Err("its Simbody mobilizer's generalized speeds are \
                 angular-velocity components, not rates of its Euler-angle coordinates, so \
                 per-coordinate generalized forces would differ from OpenSim's; replace it \
                 with a CustomJoint (or GimbalJoint) of the same rotation sequence".into())
        }
        "EllipsoidJoint" => {
            return Err("the Ellipsoid mobilizer's \
                        translation along the ellipsoid surface is not modelled"
                .into())
        }
        _ => {
            return Err("(supported joints: CustomJoint, PinJoint, \
                 WeldJoint, UniversalJoint, GimbalJoint, PlanarJoint, SliderJoint)".into())
        }
    })
}

/// For the fixed-form joints (Universal, Gimbal, Planar, Slider): the transform slot
/// (0..3 rotations, 3..6 translations) and axis of each coordinate, in the joint's
/// coordinate order. Pin, Weld and Custom are built by the model reader itself.
pub fn axis_slots(kind: JointKind) -> &'static [(usize, Vector3<f64>)] {
    const X: Vector3<f64> = Vector3::new(1.0, 0.0, 0.0);
    const Y: Vector3<f64> = Vector3::new(0.0, 1.0, 0.0);
    const Z: Vector3<f64> = Vector3::new(0.0, 0.0, 1.0);
    match kind {
        JointKind::Universal => &[(0, X), (1, Y)],
        JointKind::Gimbal => &[(0, X), (1, Y), (2, Z)],
        // Rotation about z first; the translations are in F (slots 3, 4).
        JointKind::Planar => &[(0, Z), (3, X), (4, Y)],
        JointKind::Slider => &[(3, X)],
        JointKind::Custom | JointKind::Pin | JointKind::Weld => &[],
    }
}

/// OpenSim's motion type of coordinate `c` from the joint's six axes
/// (`CustomJoint::constructCoordinates`): scanning rotation1..translation3, an axis that is
/// a `LinearFunction` of slope ±1 of `c` sets Rotational (rotation axis) or Translational;
/// any other function of `c` sets Coupled unless a type is already set. A coordinate on no
/// axis (OpenSim: Undefined) is reported Translational.
pub fn motion_type(axes: &[TransformAxis; 6], c: usize) -> MotionType {
    let mut mt: Option<MotionType> = None;
    for (k, ax) in axes.iter().enumerate() {
        if ax.coordinate != Some(c) {
            continue;
        }
        match ax.function {
            Function::Linear { slope, .. } if slope == 1.0 || slope == -1.0 => {
                mt = Some(if k < 3 {
                    MotionType::Rotational
                } else {
                    MotionType::Translational
                });
            }
            _ => {
                if mt.is_none() {
                    mt = Some(MotionType::Coupled);
                }
            }
        }
    }
    mt.unwrap_or(MotionType::Translational)
}
