//! The fast (Schur + pivoted Cholesky) kinematic-consistency route against the dense
//! eigen-decomposition pseudo-inverse reference route on the real frames of both body44 examples
//! (the vertical jump and the OpenSim walk): consistent landmarks equal to 1e-10 m, no frame
//! falling back to the reference, and every output table equal to 1e-6 relative + 1e-9 absolute.
//! Skipped if ../shared/data is absent.

use myodyn_kinematics::ConsistencySolver;
use myodyn_natural3d::body44::{foot_forces_from_external_loads, run_legs, LegsOptions, Subject};
use myodyn_natural3d::jump::{run_jump, JumpOptions};
use std::path::{Path, PathBuf};
use std::time::Instant;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");

fn max_point_diff(a: &[Vec<[f64; 3]>], b: &[Vec<[f64; 3]>]) -> f64 {
    assert_eq!(a.len(), b.len());
    let mut worst = 0.0f64;
    for (pa, pb) in a.iter().zip(b) {
        assert_eq!(pa.len(), pb.len());
        for (x, y) in pa.iter().zip(pb) {
            let d = ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)).sqrt();
            worst = worst.max(d);
        }
    }
    worst
}

/// Worst |new − ref| / (1e-6 |ref| + 1e-9) over a table (≤ 1 passes).
fn table_ratio(what: &str, new: &[Vec<f64>], reference: &[Vec<f64>]) -> f64 {
    assert_eq!(new.len(), reference.len(), "{what}: column count");
    let (mut worst, mut at, mut dmax) = (0.0f64, (0, 0, 0.0, 0.0), 0.0f64);
    for (c, (cn, cr)) in new.iter().zip(reference).enumerate() {
        assert_eq!(cn.len(), cr.len(), "{what}: frame count");
        for (f, (x, y)) in cn.iter().zip(cr).enumerate() {
            let r = (x - y).abs() / (1e-6 * y.abs() + 1e-9);
            dmax = dmax.max((x - y).abs());
            if r > worst {
                worst = r;
                at = (c, f, *x, *y);
            }
        }
    }
    println!(
        "{what}: max |diff| {dmax:.3e}, worst |diff| / (1e-6 |ref| + 1e-9) = {worst:.3e} (column {}, frame {}: {:e} vs {:e})",
        at.0, at.1, at.2, at.3
    );
    worst
}

#[test]
fn jump_fast_consistency_equals_reference() {
    let p = PathBuf::from(format!("{DATA}/jump/vertical_jump_sample_jump2.c3d"));
    if !p.exists() {
        println!("SKIPPED (data absent): {}", p.display());
        return;
    }
    let t = Instant::now();
    let fast = run_jump(&p, &JumpOptions::default()).unwrap();
    let t_fast = t.elapsed();
    let t = Instant::now();
    let reference = run_jump(
        &p,
        &JumpOptions {
            consistency_solver: ConsistencySolver::DensePinv,
            ..JumpOptions::default()
        },
    )
    .unwrap();
    let t_ref = t.elapsed();
    let d = max_point_diff(&fast.consistent_landmarks, &reference.consistent_landmarks);
    println!(
        "jump: {} frames; run {:.3} s (fast) vs {:.3} s (reference); max landmark difference {d:.3e} m",
        fast.time.len(),
        t_fast.as_secs_f64(),
        t_ref.as_secs_f64()
    );
    assert_eq!(fast.consistency_fallback_frames, 0);
    assert!(d <= 1e-10, "{d:e} m");
    // the problems the run keeps (what benches/consistency_real.rs times) are the ones it
    // solved: four groups over every frame, re-solved without a fallback
    assert_eq!(fast.consistency_problems.len(), 4);
    for p in &fast.consistency_problems {
        assert_eq!(p.frames(), fast.time.len());
        assert_eq!(p.solve().unwrap().fallback_frames, 0);
    }
    assert!(table_ratio("jump moments", &fast.moments, &reference.moments) <= 1.0);
    assert!(table_ratio("jump reactions", &fast.reactions, &reference.reactions) <= 1.0);
    assert!(table_ratio("jump angles", &fast.angles, &reference.angles) <= 1.0);
    assert!((fast.mass_kg - reference.mass_kg).abs() <= 1e-9 * reference.mass_kg);
}

#[test]
fn walk_fast_consistency_equals_reference() {
    let dir = Path::new(DATA).join("opensim-gait10dof18musc/ExperimentalData");
    let walk = dir.join("subject01_walk.trc");
    if !walk.exists() {
        println!("SKIPPED (data absent): {}", walk.display());
        return;
    }
    let w = myodyn_mocap::trc::read(&walk).unwrap();
    let s = myodyn_mocap::trc::read(&dir.join("subject01_static.trc")).unwrap();
    let forces = foot_forces_from_external_loads(
        &dir.join("subject01_walk_grf.xml"),
        &dir.join("subject01_walk_grf.mot"),
    )
    .unwrap();
    // the example's subject (examples/body44_walk/study.toml)
    let subject = Subject {
        mass_kg: 72.6,
        height_m: 1.8,
    };
    let t = Instant::now();
    let fast = run_legs(&w, &s, &forces, subject, &LegsOptions::default()).unwrap();
    let t_fast = t.elapsed();
    let t = Instant::now();
    let reference = run_legs(
        &w,
        &s,
        &forces,
        subject,
        &LegsOptions {
            consistency_solver: ConsistencySolver::DensePinv,
            ..LegsOptions::default()
        },
    )
    .unwrap();
    let t_ref = t.elapsed();
    let d = max_point_diff(&fast.consistent_landmarks, &reference.consistent_landmarks);
    println!(
        "walk: {} frames; run {:.3} s (fast) vs {:.3} s (reference); max landmark difference {d:.3e} m",
        fast.time.len(),
        t_fast.as_secs_f64(),
        t_ref.as_secs_f64()
    );
    assert_eq!(fast.consistency_fallback_frames, 0);
    assert!(d <= 1e-10, "{d:e} m");
    // the problem the run keeps (what benches/consistency_real.rs times) is the one it solved
    assert_eq!(fast.consistency_problem.solve().unwrap().points, fast.consistent_landmarks);
    assert!(table_ratio("walk moments", &fast.moments, &reference.moments) <= 1.0);
    assert!(table_ratio("walk reactions", &fast.reactions, &reference.reactions) <= 1.0);
    assert!(table_ratio("walk angles", &fast.angles, &reference.angles) <= 1.0);
}
