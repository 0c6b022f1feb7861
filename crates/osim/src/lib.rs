//! # myodyn-osim — OpenSim interoperability
//!
//! * [`OsimModel::from_file`] reads OpenSim 4 `.osim` models (bodies, CustomJoint / PinJoint /
//!   WeldJoint / UniversalJoint / GimbalJoint / PlanarJoint / SliderJoint (see [`joints`]),
//!   coordinates with OpenSim's motion types, markers, muscles, the model's
//!   CoordinateActuators and CoordinateCouplerConstraints ([`coupler`]) as data), lists what it
//!   ignores harmlessly in [`OsimModel::warnings`] and what an analysis would need in
//!   [`OsimModel::blockers`] (that analysis then refuses, naming the element).
//! * [`Dynamics`] computes forward kinematics and recursive Newton–Euler inverse dynamics over
//!   the joint-coordinate tree, coupled joints included, with joint reactions.
//! * [`run_id`] runs OpenSim-style inverse dynamics on a coordinates table and external loads,
//!   with OpenSim-compatible processing (padding, IIR low-pass, interpolating quintic
//!   splines; see [`spline`]) or the project's own (zero-lag Butterworth + central
//!   differences).
//!
//! * [`run_ik`] solves inverse kinematics from markers (weighted least squares, OpenSim IK tasks,
//!   couplers and locked coordinates honoured).
//! * [`scale_model`] scales a generic model to a subject as OpenSim's ScaleTool does
//!   (measurements, manual scales, mass scaling, muscle lengths, marker placement; [`scale`]).
//! * [`StaticOptimization`] computes muscle paths, OpenSim-style Static Optimization (Σaᵖ with
//!   reserve/residual actuators) and JointReaction with the muscle forces.
//! * [`PathGeometry`] computes muscle–tendon lengths, speeds and moment arms with wrapping over
//!   `WrapCylinder`, `WrapSphere` and `WrapEllipsoid` as OpenSim 4.6 does ([`wrap`]); [`MuscleAnalysis`] reports them
//!   per frame. [`curves`] builds Millard2012's curves from a muscle's parameters.
//!
//! Units are SI with radians inside; angles in degrees in files are converted on reading.
#![warn(missing_docs)]

pub mod curves;
pub mod coupler;
pub mod dynamics;
pub mod error;
pub mod function;
pub mod id;
pub mod ik;
pub mod joints;
pub mod loads;
pub mod model;
pub mod muscle_analysis;
pub mod scale;
pub mod so;
pub mod spline;
pub mod wrap;
pub mod wrap_ellipsoid;

pub use curves::{BezierCurve, MillardCurves, MillardMuscle};
pub use dynamics::{AppliedLoad, BodyState, Dynamics, JointState};
pub use error::{OsimError, Result};
pub use function::{CubicSpline, Function};
pub use id::{generalized_force_label, half_sample, process_coordinates, window_frames, run_id, run_id_processed, CoordinateTable, IdOptions, IdResult, Processing};
pub use ik::{run_ik, CoordinateTask, IkOptions, IkResult, IkTasks, MarkerTask};
pub use loads::{ExternalForce, ExternalLoads};
pub use coupler::CoordinateCoupler;
pub use model::{
    Analysis, Blocker, Body, Coordinate, Joint, JointKind, Marker, MotionType, Muscle, MuscleKind, OsimModel,
    PathPoint, PathPointKind, Transform, TransformAxis, Warning,
};
pub use wrap::{PathWrap, WrapMethod, WrapObject, WrapShape};
pub use muscle_analysis::MuscleAnalysis;
pub use scale::{
    apply_scale, compute_scale_factors, place_markers, scale_model, update_marker_set, ScaleFactors, ScaleResult,
    ScaleSetup, ScalingStep,
};
pub use so::{
    active_multipliers, rigid_tendon_capacity, Actuator, ActuatorKind, ActuatorSet, MuscleModel, PathGeometry,
    SoOptions, SoResult, StaticOptimization,
};
