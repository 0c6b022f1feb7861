//! Rigid-body dynamics for myodyn: inverse dynamics with joint reactions in two independent
//! formulations (natural coordinates, seed 003; Blajer's projection method, seeds 000/001).
//!
//! Stage comments follow MuJoCo's style: each algorithm states `(inputs) => (outputs)`.
//! Every per-frame algorithm works in a preallocated `Data`/workspace struct and allocates nothing.
#![warn(missing_docs)]

pub mod dense;
pub mod forward;
pub mod planar;
