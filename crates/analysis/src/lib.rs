//! myodyn's analysis library: the study schema, the trial, the stages and the results.
//!
//! The `myodyn` command line, batch runs and the Python bindings all call this crate with
//! in-memory data or files; it never prints and never exits. Errors are [`Error`] (a kind and a
//! message naming the file, frame, marker or column); warnings come back as data.

#[macro_use]
mod error;
pub use error::{Context, Error, ErrorKind, Result};

pub mod cmd_c3d;
pub mod demo;
pub mod forward;
pub mod gait_stage;
pub mod jump;
pub mod kernels;
pub mod lab_trial;
pub mod marker_map;
pub mod muscles;
pub mod osim_run;
pub mod output;
pub mod planar;
pub mod report_page;
pub mod run;
pub mod runner;
pub mod spatial;
pub mod study;
