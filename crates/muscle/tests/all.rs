//! Every integration test of myodyn-muscle in one test binary: one link and one set of
//! monomorphised generics instead of one per file (the build budget, docs/BUILD.md).
//! Each file of tests/ is a module; run one with `cargo test -p myodyn-muscle --test all <file>::`.

mod common;
mod hill;
mod leg23;
mod leg9;
mod path;
mod sharing;
