//! # myodyn-natural3d: the seed-002 spatial model in natural coordinates
//!
//! Czaplicki, Silva & Ambrósio (2004), *Biomechanical modelling for whole body motion using
//! natural coordinates* (seed 002), describe the human body with the global Cartesian
//! coordinates of points and unit vectors (Jalón & Bayo 1994), join the bodies by shared points
//! and vectors, drive every joint rotation with a scalar-product constraint and read the net
//! joint torques and reactions from the Lagrange multipliers of `M q̈ + Φ_qᵀ λ = g`.
//!
//! * [`model`]: rigid bodies of two points + one unit vector (non-constant mass matrix) or three
//!   points + one unit vector (constant mass matrix), their mass matrices from mass, centre of mass
//!   and inertia tensor, rigid-body and joint constraints (spherical, universal, revolute as
//!   Cardan joints with 3, 2, 1 driven angles).
//! * [`rot`]: Cardan sequences and the **regular driver constraints** used instead of seed 002's
//!   `vᵀu − L_v L_u cos φ` (singular at φ = 0, π and blind to the sign of φ).
//! * [`kinematics`]: minimal coordinates (root pose + joint angles) → consistent natural
//!   coordinates, velocities and accelerations.
//! * [`inverse`]: per-frame inverse dynamics by a leaves-to-root sweep of per-body 12 × 12 (or
//!   9 × 9) solves, no fill-in; dense Φ, Φ_q and f for checks.
//! * [`anthropometry`]: de Leva (1996) segment parameters scaled by height and mass.
//! * [`body44`]: the whole-body model (16 segments, 15 joints, 44 DOF) and
//!   [`body44::run_legs`], the marker + ground-reaction pipeline writing `joint_moments.csv`,
//!   `joint_reactions.csv` and `summary.json`.
//!
//! * [`jump`]: the whole-body pipeline on a full-body C3D trial with two force plates
//!   ([`jump::run_jump`], [`jump::write_outputs`]): the vertical jump of the data set.
//!
//! Units: SI (m, kg, s, N, N·m) and radians inside; angles in degrees only in output files whose
//! column names say so.
#![warn(missing_docs)]

pub mod anthropometry;
pub mod body44;
pub mod error;
pub mod inverse;
pub mod jump;
pub mod kinematics;
pub mod model;
mod pipeline;
pub mod rot;
pub mod samples;

pub use error::{Natural3dError, Result};
pub use inverse::{inverse_dynamics, Data, ExternalLoad, JointResult};
pub use kinematics::{body_motions, natural_from_motions, BodyMotion};
pub use model::{BodyKind, BodySpec, Inertia, JointSpec, Model};
pub use rot::Sequence;
