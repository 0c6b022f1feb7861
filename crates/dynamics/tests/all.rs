//! Every integration test of myodyn-dynamics in one test binary: one link and one set of
//! monomorphised generics instead of one per file (the build budget, docs/BUILD.md).
//! Each file of tests/ is a module; run one with `cargo test -p myodyn-dynamics --test all <file>::`.

mod forward;
mod forward_muscles;
mod planar_analytic;
mod planar_tree;
