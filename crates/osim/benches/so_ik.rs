//! Benchmarks: inverse kinematics (151 frames from the .trc), muscle path geometry per frame,
//! and Static Optimization + JointReaction over the 151-frame trial.
use criterion::{criterion_group, criterion_main, Criterion};
use myodyn_osim::{
    run_id, run_ik, ActuatorSet, CoordinateTable, Dynamics, ExternalLoads, IdOptions, IkOptions,
    IkTasks, OsimModel, PathGeometry, Processing, SoOptions, StaticOptimization,
};
use std::hint::black_box;
use std::path::Path;

const DATA: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/opensim-gait10dof18musc"
);

fn bench(c: &mut Criterion) {
    let dir = Path::new(DATA);
    if !dir.exists() {
        eprintln!("SKIPPED (data absent): {}", dir.display());
        return;
    }
    let model = OsimModel::from_file(dir.join("subject01.osim")).unwrap();
    let trc = myodyn_mocap::trc::read(&dir.join("ExperimentalData/subject01_walk.trc")).unwrap();
    let tasks = IkTasks::from_file(dir.join("IK/walk_Setup_IK.xml"), &model).unwrap();
    c.bench_function("ik_151_frames", |b| {
        b.iter(|| black_box(run_ik(&model, &trc, &tasks, &IkOptions::default()).unwrap()))
    });
    let st = myodyn_mocap::sto::read(&dir.join("reference/IK/subject01_walk_IK.mot")).unwrap();
    let (coords, _) = CoordinateTable::from_storage(&model, &st).unwrap();
    let loads = ExternalLoads::from_file(
        dir.join("ExperimentalData/subject01_walk_grf.xml"),
        None,
        &model,
    )
    .unwrap();
    let id = run_id(
        &model,
        &coords,
        Some(&loads),
        &IdOptions {
            processing: Processing::OpenSim {
                cutoff_hz: Some(6.0),
            },
        },
    )
    .unwrap();
    let nc = model.coordinates.len();
    let q: Vec<f64> = (0..nc).map(|i| id.q[i][40]).collect();
    let u: Vec<f64> = (0..nc).map(|i| id.u[i][40]).collect();
    let mut d = Dynamics::new(&model);
    d.kinematics(&q, &u, &vec![0.0; nc]);
    let mut g = PathGeometry::new(&model);
    c.bench_function("muscle_paths_18_one_frame", |b| {
        b.iter(|| {
            g.update(&d, black_box(&q), &u).unwrap();
            black_box(g.moment_arm[0][3])
        })
    });
    let acts = ActuatorSet::from_file(dir.join("gait10dof_Reserve_Actuators.xml"), &model).unwrap();
    let so = StaticOptimization::new(&model, &acts);
    c.bench_function("so_jr_151_frames", |b| {
        b.iter(|| black_box(so.run(&id, Some(&loads), &SoOptions::default()).unwrap()))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
