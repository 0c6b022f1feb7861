//! The `myodyn` command-line tool as a library: the study file, the planar pipeline, outputs and
//! the demo. The binary (`src/main.rs`) only parses arguments.

pub mod cmd_c3d;
pub mod demo;
pub mod forward;
pub mod jump;
pub mod muscles;
pub mod osim_run;
pub mod output;
pub mod planar;
pub mod run;
pub mod spatial;
pub mod study;
