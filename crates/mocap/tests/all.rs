//! Every integration test of myodyn-mocap in one test binary: one link and one set of
//! monomorphised generics instead of one per file (the build budget, docs/BUILD.md).
//! Each file of tests/ is a module; run one with `cargo test -p myodyn-mocap --test all <file>::`.

mod c3d_defects;
mod c3d_expected;
mod c3d_synthetic;
mod jump_and_loads;
mod robustness;
mod text_formats;
