//! The kinematic-consistency step on the real frames of the two body44 examples (issue 19):
//!
//! * per frame: the step exactly as `myodyn run examples/body44_jump/study.toml` (all four
//!   independent groups: pelvis + legs, C7 + head, each arm; 264 frames of
//!   `../shared/data/jump/vertical_jump_sample_jump2.c3d`) and `examples/body44_walk`
//!   (`subject01_walk.trc` of OpenSim's gait example, 17 landmarks) solve it; the problems are
//!   the ones the runs keep in their results (`consistency_problems`), so the bench times the
//!   same inputs, options and tolerance (1e-10 m for the jump);
//! * whole runs at 100, 1,000 and 10,000 frames built from the jump's own measured landmarks
//!   (played forwards, then backwards, and again: a continuous motion of real frames), to show
//!   that the cost per frame is flat.
//!
//! Per-frame cost = the reported time / the element count (criterion's throughput, elements =
//! frames). Needs ../shared/data; prints "SKIPPED (data absent)" and benches nothing without it.
//!
//! `cargo bench -p myodyn-natural3d --features bench --bench consistency_real -- --warm-up-time 1 --measurement-time 3`
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use myodyn_kinematics::ConsistencyProblem;
use myodyn_natural3d::body44::{foot_forces_from_external_loads, run_legs, LegsOptions, Subject};
use myodyn_natural3d::jump::{run_jump, JumpOptions};
use std::hint::black_box;
use std::path::Path;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");

fn jump_problems() -> Option<Vec<ConsistencyProblem<3>>> {
    let p = Path::new(DATA).join("jump/vertical_jump_sample_jump2.c3d");
    if !p.exists() {
        println!("SKIPPED (data absent): {}", p.display());
        return None;
    }
    Some(run_jump(&p, &JumpOptions::default()).expect("the jump example runs").consistency_problems)
}

fn walk_problem() -> Option<ConsistencyProblem<3>> {
    let dir = Path::new(DATA).join("opensim-gait10dof18musc/ExperimentalData");
    let walk = dir.join("subject01_walk.trc");
    if !walk.exists() {
        println!("SKIPPED (data absent): {}", walk.display());
        return None;
    }
    let w = myodyn_mocap::trc::read(&walk).ok()?;
    let s = myodyn_mocap::trc::read(&dir.join("subject01_static.trc")).ok()?;
    let forces = foot_forces_from_external_loads(&dir.join("subject01_walk_grf.xml"), &dir.join("subject01_walk_grf.mot")).ok()?;
    // the example's subject (examples/body44_walk/study.toml)
    let subject = Subject { mass_kg: 72.6, height_m: 1.8 };
    Some(run_legs(&w, &s, &forces, subject, &LegsOptions::default()).expect("the walk example runs").consistency_problem)
}

/// `n` frames of `p`'s own frames, played forwards then backwards (no jumps in the motion).
fn stretched(p: &ConsistencyProblem<3>, n: usize) -> ConsistencyProblem<3> {
    let m = p.frames();
    let period = 2 * (m - 1);
    let frame = |k: usize| {
        let r = k % period;
        if r < m { r } else { period - r }
    };
    ConsistencyProblem { points: p.points.iter().map(|pt| (0..n).map(|k| pt[frame(k)]).collect()).collect(), ..p.clone() }
}

fn per_frame(c: &mut Criterion) {
    let mut g = c.benchmark_group("consistency per frame, real frames");
    g.sample_size(20);
    if let Some(jump) = jump_problems() {
        let nf = jump[0].frames();
        g.throughput(Throughput::Elements(nf as u64));
        g.bench_function(BenchmarkId::new("body44_jump (4 groups)", format!("{nf} frames")), |b| {
            b.iter(|| {
                for p in &jump {
                    black_box(p.solve().unwrap());
                }
            })
        });
    }
    if let Some(walk) = walk_problem() {
        let nf = walk.frames();
        g.throughput(Throughput::Elements(nf as u64));
        g.bench_function(BenchmarkId::new("body44_walk", format!("{nf} frames")), |b| b.iter(|| black_box(walk.solve().unwrap())));
    }
    g.finish();
}

fn whole_runs(c: &mut Criterion) {
    let Some(jump) = jump_problems() else { return };
    let mut g = c.benchmark_group("consistency whole run, jump frames repeated");
    g.sample_size(10);
    for n in [100, 1_000, 10_000] {
        let probs: Vec<ConsistencyProblem<3>> = jump.iter().map(|p| stretched(p, n)).collect();
        g.throughput(Throughput::Elements(n as u64));
        g.bench_function(BenchmarkId::from_parameter(n), |b| {
            b.iter(|| {
                for p in &probs {
                    black_box(p.solve().unwrap());
                }
            })
        });
    }
    g.finish();
}

criterion_group!(benches, per_frame, whole_runs);
criterion_main!(benches);
