//! Every integration test of myodyn-analysis in one test binary: one link and one set of
//! monomorphised generics instead of one per file (the build budget, docs/BUILD.md).
//! Each file of tests/ is a module; run one with `cargo test -p myodyn-analysis --test all <file>::`.

mod common;
mod bad_inputs;
mod c3d_command;
mod convert_opensim;
mod forward_section;
mod gait_runs;
mod in_memory;
mod jump_body12;
mod lab_frame_tables;
mod lab_walk;
mod marker_presets;
mod muscles;
mod osim_scale;
mod osim_study;
mod real_data;
mod result_check;
mod spatial_examples;
mod study_schema;
