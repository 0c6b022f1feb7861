//! Every integration test of myodyn-gait in one test binary: one link and one set of
//! monomorphised generics instead of one per file (the build budget, docs/BUILD.md).
//! Each file of tests/ is a module; run one with `cargo test -p myodyn-gait --test all <file>::`.

mod synthetic;
mod vicon_walk;
