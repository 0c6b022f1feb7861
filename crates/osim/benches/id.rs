//! Benchmarks: per-frame inverse dynamics on the gait model and a whole 151-frame ID run.
use criterion::{criterion_group, criterion_main, Criterion};
use myodyn_osim::{
    run_id, CoordinateTable, Dynamics, ExternalLoads, IdOptions, OsimModel, Processing,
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
    let st = myodyn_mocap::sto::read(&dir.join("reference/IK/subject01_walk_IK.mot")).unwrap();
    let (coords, _) = CoordinateTable::from_storage(&model, &st).unwrap();
    let loads = ExternalLoads::from_file(
        dir.join("ExperimentalData/subject01_walk_grf.xml"),
        None,
        &model,
    )
    .unwrap();
    let nc = model.coordinates.len();
    let q: Vec<f64> = (0..nc).map(|i| coords.values[i][40]).collect();
    let u = vec![0.3; nc];
    let a = vec![-1.0; nc];
    let mut d = Dynamics::new(&model);
    let mut tau = vec![0.0; nc];
    let mut applied = vec![
        myodyn_osim::AppliedLoad {
            body: 0,
            force: Default::default(),
            point: Default::default(),
            torque: Default::default()
        };
        loads.len()
    ];
    c.bench_function("id_per_frame_gait10dof", |b| {
        b.iter(|| {
            d.kinematics(black_box(&q), black_box(&u), black_box(&a));
            loads.evaluate(0.7, &d, &mut applied);
            d.inverse_dynamics(&applied, &mut tau);
            black_box(tau[0])
        })
    });
    for (name, p) in [
        (
            "id_run_151_frames_opensim_processing",
            Processing::OpenSim {
                cutoff_hz: Some(6.0),
            },
        ),
        (
            "id_run_151_frames_project_processing",
            Processing::Project { cutoff_hz: 6.0 },
        ),
    ] {
        c.bench_function(name, |b| {
            b.iter(|| {
                black_box(
                    run_id(&model, &coords, Some(&loads), &IdOptions { processing: p })
                        .unwrap()
                        .columns[0][0],
                )
            })
        });
    }
    c.bench_function("read_model_and_loads", |b| {
        b.iter(|| {
            let m = OsimModel::from_file(dir.join("subject01.osim")).unwrap();
            let l = ExternalLoads::from_file(
                dir.join("ExperimentalData/subject01_walk_grf.xml"),
                None,
                &m,
            )
            .unwrap();
            black_box(l.len())
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
