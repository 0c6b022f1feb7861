//! Every integration test of myodyn-lab in one test binary: one link and one set of
//! monomorphised generics instead of one per file (the build budget, docs/BUILD.md).
//! Each file of tests/ is a module; run one with `cargo test -p myodyn-lab --test all <file>::`.

mod common;
mod all_c3d;
mod checks_real;
mod jump_and_cases;
mod pig_chain;
mod planar_and_markers_only;
mod vicon_walk;
