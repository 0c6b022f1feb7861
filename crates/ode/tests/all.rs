//! Every integration test of myodyn-ode in one test binary: one link and one set of
//! monomorphised generics instead of one per file (the build budget, docs/BUILD.md).
//! Each file of tests/ is a module; run one with `cargo test -p myodyn-ode --test all <file>::`.

mod common;
mod dopri5;
mod no_alloc;
mod rodas4;
