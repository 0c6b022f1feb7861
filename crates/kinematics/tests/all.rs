//! Every integration test of myodyn-kinematics in one test binary: one link and one set of
//! monomorphised generics instead of one per file (the build budget, docs/BUILD.md).
//! Each file of tests/ is a module; run one with `cargo test -p myodyn-kinematics --test all <file>::`.

mod common;
mod consistency;
mod dlt_sagittal;
