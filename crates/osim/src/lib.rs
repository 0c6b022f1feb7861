//! # myodyn-osim — OpenSim interoperability
//!
//! * [`OsimModel::from_file`] reads OpenSim 4 `.osim` models (bodies, CustomJoint / PinJoint /
//!   WeldJoint with their `SpatialTransform` functions, coordinates, markers, muscles as data)
//!   and lists everything it does not model in [`OsimModel::warnings`].
//! * [`Dynamics`] computes forward kinematics and recursive Newton–Euler inverse dynamics over
//!   the joint-coordinate tree, coupled joints included, with joint reactions.
//! * [`run_id`] runs OpenSim-style inverse dynamics on a coordinates table and external loads,
//!   with OpenSim-compatible processing (padding, IIR low-pass, interpolating quintic
//!   splines; see [`spline`]) or the project's own (zero-lag Butterworth + central
//!   differences).
//!
//! Units are SI with radians inside; angles in degrees in files are converted on reading.
#![warn(missing_docs)]

pub mod dynamics;
pub mod error;
pub mod function;
pub mod id;
pub mod loads;
pub mod model;
pub mod spline;

pub use dynamics::{AppliedLoad, BodyState, Dynamics, JointState};
pub use error::{OsimError, Result};
pub use function::{CubicSpline, Function};
pub use id::{run_id, CoordinateTable, IdOptions, IdResult, Processing};
pub use loads::{ExternalForce, ExternalLoads};
pub use model::{
    Body, Coordinate, Joint, JointKind, Marker, MotionType, Muscle, MuscleKind, OsimModel,
    PathPoint, PathPointKind, Transform, TransformAxis, Warning,
};
