//! Per-frame inverse dynamics (all net torques and reactions) of body44 (16 bodies, 44 DOF) and
//! of the sample leg; the natural-coordinate solve alone and with the minimal → natural kinematics.
use criterion::{criterion_group, criterion_main, Criterion};
use myodyn_natural3d::body44::{body44_model, Subject};
use myodyn_natural3d::kinematics::{body_motions, natural_from_motions};
use myodyn_natural3d::samples::leg;
use myodyn_natural3d::{inverse_dynamics, BodyMotion, Data, ExternalLoad, Model};
use nalgebra::Vector3;
use std::hint::black_box;

fn setup(model: &Model) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = model.n_dof;
    let z: Vec<f64> = (0..n).map(|i| 0.2 * ((i as f64) * 0.7).sin()).collect();
    let zd: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.3).cos()).collect();
    let zdd: Vec<f64> = (0..n).map(|i| 3.0 * ((i as f64) * 1.1).sin()).collect();
    (z, zd, zdd)
}

fn bench(c: &mut Criterion) {
    for (name, model) in [
        (
            "body44",
            body44_model(Subject {
                mass_kg: 68.0,
                height_m: 1.68,
            })
            .unwrap(),
        ),
        ("leg", leg()),
    ] {
        let (z, zd, zdd) = setup(&model);
        let mut motions = vec![BodyMotion::default(); model.bodies.len()];
        let (mut q, mut qd, mut qdd) = (
            vec![0.0; model.n_q],
            vec![0.0; model.n_q],
            vec![0.0; model.n_q],
        );
        body_motions(&model, &z, &zd, &zdd, &mut motions);
        natural_from_motions(&model, &motions, &mut q, &mut qd, &mut qdd);
        let foot = model.bodies.len() - 1;
        let loads = [ExternalLoad {
            body: foot,
            force: Vector3::new(50.0, 20.0, 700.0),
            point: Vector3::new(0.3, 0.0, 0.1),
            moment: Vector3::new(0.0, 0.0, 3.0),
        }];
        let mut data = Data::new(&model);
        c.bench_function(&format!("{name}_inverse_dynamics_natural"), |b| {
            b.iter(|| {
                inverse_dynamics(
                    &model,
                    &mut data,
                    black_box(&q),
                    black_box(&qd),
                    black_box(&qdd),
                    &loads,
                    0,
                )
                .unwrap()
            })
        });
        c.bench_function(&format!("{name}_kinematics_plus_inverse_dynamics"), |b| {
            b.iter(|| {
                body_motions(
                    &model,
                    black_box(&z),
                    black_box(&zd),
                    black_box(&zdd),
                    &mut motions,
                );
                natural_from_motions(&model, &motions, &mut q, &mut qd, &mut qdd);
                inverse_dynamics(&model, &mut data, &q, &qd, &qdd, &loads, 0).unwrap()
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
