//! Forward dynamics benchmark (issue 5): passive leg3 hanging from a fixed hip, released at rest
//! with hip flexion 0.6 rad, knee flexion 0.9 rad, ankle 0.1 rad, 1.2 s, rtol = atol = 1e-6.
//! Peer: SciPy RK45 + Pinocchio ABA, 6 ms and 47 steps (tools/golden/forward_pinocchio.py).
//!
//! Model: thigh 7.5 kg / 0.42 m, shank 3.5 kg / 0.43 m, foot 1.1 kg / 0.2 m; COM at 0.433 /
//! 0.433 / 0.5 of the length from the proximal end and radius of gyration about the COM 0.323 /
//! 0.302 / 0.475 of the length (Dempster via Winter 2009, Table 4.1).
use criterion::{criterion_group, criterion_main, Criterion};
use myodyn_dynamics::forward::{simulate, Drive, ForwardOptions, Formulation, InitialState, RootJoint};
use myodyn_model::planar::MassSpec;
use std::hint::black_box;

fn bench_model() -> myodyn_model::PlanarModel {
    let mut spec = myodyn_model::builtin::leg3_spec();
    for (s, (m, l)) in spec.segments.iter_mut().zip([(7.5, 0.42), (3.5, 0.43), (1.1, 0.2)]) {
        s.mass = MassSpec::Kg(m);
        s.length = Some(l);
    }
    spec.resolve(70.0, &[0.42, 0.43, 0.2]).unwrap()
}

fn release_state() -> InitialState {
    // absolute angles: thigh hanging (−π/2) flexed 0.6 rad forward, knee flexion 0.9 rad
    // (shank turns back), ankle 0.1 rad from the foot's neutral 90° to the shank.
    let th1 = -std::f64::consts::FRAC_PI_2 + 0.6;
    let th2 = th1 - 0.9;
    let th3 = th2 + std::f64::consts::FRAC_PI_2 + 0.1;
    InitialState { root_position: [0.0, 0.0], root_velocity: [0.0, 0.0], theta: vec![th1, th2, th3], omega: vec![0.0; 3] }
}

fn forward(c: &mut Criterion) {
    let model = bench_model();
    let init = release_state();
    let drive = Drive::default();
    for f in [Formulation::Projection, Formulation::Natural] {
        let opts = ForwardOptions {
            formulation: f,
            root: RootJoint::Pinned,
            rtol: 1e-6,
            atol: 1e-6,
            project: f == Formulation::Natural,
            output_times: vec![1.2],
            ..Default::default()
        };
        let r = simulate(&model, &drive, &init, 0.0, 1.2, &opts).unwrap();
        eprintln!("{}: {} steps ({} rejected), {} rhs evaluations", f.name(), r.stats.accepted_steps, r.stats.rejected_steps, r.stats.rhs_evaluations);
        c.bench_function(&format!("passive_leg3_fixed_hip_1.2s_{}", f.name()), |b| b.iter(|| simulate(black_box(&model), &drive, &init, 0.0, 1.2, &opts).unwrap()));
    }
}

criterion_group!(benches, forward);
criterion_main!(benches);
