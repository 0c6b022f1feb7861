//! # myodyn-kinematics
//!
//! Geometry between raw marker data and the dynamics:
//!
//! * [`make_consistent`]: kinematic consistency — per frame, the landmark positions closest (least
//!   squares) to the measured ones that satisfy fixed link lengths and rigid-body shapes exactly
//!   (Lagrange–Newton iteration on the KKT system, warm-started from the previous frame).
//! * [`Dlt3`], [`Dlt2`], [`reconstruct`]: direct linear transformation camera calibration
//!   (Abdel-Aziz & Karara 1971; 11 parameters, and the 8-parameter planar form) and linear
//!   least-squares 3D reconstruction from ≥ 2 cameras.
//! * [`sagittal_projection`]: projection of 3D marker trajectories onto the plane of progression.
//!
//! Units: metres for positions (any consistent length unit works), image coordinates in whatever
//! unit the digitiser uses (pixels, or metres on the image plane).
#![warn(missing_docs)]

mod consistency;
mod dlt;
mod error;
mod linalg;
mod sagittal;

pub use consistency::{
    make_consistent, make_consistent_with_progress, ConsistencyOptions, ConsistencyProblem,
    ConsistencyReport,
    ConsistencySolver, Link, LinkStats, PointStats, RigidBody,
};
pub use dlt::{reconstruct, Dlt2, Dlt3, Reconstruction};
pub use error::KinError;
pub use sagittal::{sagittal_projection, sagittal_projection_with_basis, SagittalProjection};
