//! Every integration test of myodyn-signal in one test binary: one link and one set of
//! monomorphised generics instead of one per file (the build budget, docs/BUILD.md).
//! Each file of tests/ is a module; run one with `cargo test -p myodyn-signal --test all <file>::`.

mod basic;
mod residual;
mod scipy_golden;
