//! Model descriptions for myodyn: planar segments, joints and landmarks, anthropometric tables
//! with their citations, and the built-in models.
//!
//! A model comes in two stages, after Pinocchio's Model/Data split:
//! - [`planar::PlanarSpec`] is the editable description (what a study file or a built-in gives):
//!   segment names, the landmarks that define each segment, and inertial parameters that may still
//!   be *relative* (mass fraction of the body, radius of gyration as a fraction of the length);
//! - [`planar::PlanarModel`] is the resolved, immutable model used by the algorithms: every
//!   parameter in SI units, segment lengths fixed (from the data or given).
//!
//! Conventions (the whole project): SI units and radians; planar models live in the x–y plane,
//! x forward, y up, angles counter-clockwise from +x, gravity along −y.
#![warn(missing_docs)]

pub mod anthropometry;
pub mod builtin;
pub mod planar;

pub use planar::{ModelError, PlanarModel, PlanarSpec, RootMode, SegmentSpec};
