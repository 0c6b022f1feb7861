//! Every integration test of myodyn-osim in one test binary: one link and one set of
//! monomorphised generics instead of one per file (the build budget, docs/BUILD.md).
//! Each file of tests/ is a module; run one with `cargo test -p myodyn-osim --test all <file>::`.

mod capacity_opensim;
mod curves_opensim;
mod dynamics;
mod full_body;
mod golden_opensim;
mod ik_reference;
mod model_read;
mod reference_id;
mod scale_opensim;
mod so_gait2354_opensim;
mod so_jr_opensim;
mod so_rajagopal_opensim;
mod so_units;
mod wrap_opensim;
