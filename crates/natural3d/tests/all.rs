//! Every integration test of myodyn-natural3d in one test binary: one link and one set of
//! monomorphised generics instead of one per file (the build budget, docs/BUILD.md).
//! Each file of tests/ is a module; run one with `cargo test -p myodyn-natural3d --test all <file>::`.

mod body44;
mod consistency_routes;
mod formulation;
mod jump;
mod pinocchio_body44;
mod pinocchio_tree;
mod sagittal;
