//! # myodyn-muscle
//!
//! Muscle-driven analysis for planar models: muscle path geometry and the control-distribution
//! matrix `B` (seed 000 §3), the built-in 9-muscle leg set [`leg9`](leg9::leg9) (Delp 1990 data
//! via OpenSim's gait10dof18musc), the 23-muscle set [`leg23`](leg23::leg23) for body12's lower limb
//! (seed 000 §2; Delp 1990 via OpenSim's gait2392), a four-element Hill-type muscle (seed 003), and load sharing
//! (seed 000 eq. 12 pseudo-inverse, Crowninshield & Brand 1981 cubic stress as in seed 001
//! eqs. 11–12, OpenSim-style Σaᵖ with Hill force–length–velocity as in seed 003 eq. 3, and
//! AnyBody-style min/max), with an independent LP feasibility check for failed frames.
//!
//! Conventions: planar, x forward, y up, angles counter-clockwise from +x, SI units (m, N, N·m,
//! rad, s). Self-contained: small dense linear algebra written here, `clarabel` (reference and
//! feasibility solver) and `thiserror`.
#![warn(missing_docs)]
// `!(x > y)` is used on purpose: it also rejects NaN, which `x <= y` would let through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Dense kernels index several arrays with the same loop variable.
#![allow(clippy::needless_range_loop)]

pub mod hill;
pub mod leg23;
pub mod leg9;
pub mod path;
mod planar_set;
pub mod set;
pub mod sharing;

pub use hill::{HillParams, PassiveJointTorque};
pub use leg23::{leg23, Leg23Scale};
pub use leg9::{leg9, pelvis_angle_from_landmarks, ForceScaling, Leg9Scale};
pub use path::{BodyPose, BodyVel, MusclePath, PathKinematics, PathPoint};
pub use set::{Joint, Muscle, MuscleSet, DEFAULT_SPECIFIC_TENSION};
pub use sharing::{Criterion, Outcome, Problem, SharingOptions, Solution, Workspace};

/// Errors of this crate. Messages name the muscle, segment or field and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MuscleError {
    /// A path definition is unusable.
    #[error("muscle '{muscle}': invalid path: {reason}")]
    InvalidPath {
        /// Muscle name.
        muscle: String,
        /// What is wrong.
        reason: String,
    },
    /// Fewer poses (or velocities / centres of mass) than the path's bodies need.
    #[error("expected poses for at least {needed} bodies, got {got}")]
    PoseCount {
        /// Bodies needed.
        needed: usize,
        /// Entries given.
        got: usize,
    },
    /// Two consecutive path points coincide in the current pose.
    #[error("path segment {segment} has length {length:e} m (consecutive points coincide)")]
    DegeneratePath {
        /// Index of the segment (from point `segment` to `segment + 1`).
        segment: usize,
        /// Its length (m).
        length: f64,
    },
    /// The same error, attributed to a muscle.
    #[error("muscle '{muscle}': {source}")]
    InMuscle {
        /// Muscle name.
        muscle: String,
        /// Underlying error.
        #[source]
        source: Box<MuscleError>,
    },
    /// An output buffer is too short.
    #[error("output buffer holds {got} values, {needed} needed")]
    BufferSize {
        /// Values needed.
        needed: usize,
        /// Buffer length.
        got: usize,
    },
    /// A parameter is out of range or not finite.
    #[error("{muscle}: parameter '{field}' = {value} is out of range or not finite")]
    InvalidParameter {
        /// Muscle (or object) name.
        muscle: String,
        /// Field name.
        field: &'static str,
        /// Offending value.
        value: f64,
    },
    /// The muscle–tendon length does not exceed the tendon slack length (rigid tendon) or the
    /// fibre length is below its pennation height.
    #[error("fibre collapsed: muscle–tendon length {l_mt} m vs tendon slack length {l_ts} m")]
    FibreCollapsed {
        /// Muscle–tendon length (m).
        l_mt: f64,
        /// Tendon slack length (m).
        l_ts: f64,
    },
    /// An iterative computation did not converge.
    #[error("no convergence in {what}")]
    NoConvergence {
        /// Which computation.
        what: &'static str,
    },
    /// A load-sharing problem's dimensions or data are inconsistent.
    #[error("load-sharing problem: {0}")]
    Problem(String),
}

impl MuscleError {
    /// Attribute this error to muscle `name`.
    pub fn in_muscle(self, name: &str) -> MuscleError {
        MuscleError::InMuscle {
            muscle: name.to_string(),
            source: Box::new(self),
        }
    }
}
