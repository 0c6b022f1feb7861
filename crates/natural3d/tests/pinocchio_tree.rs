//! Net torques and reactions of the natural-coordinate model equal those of the equivalent
//! joint-coordinate tree computed by Pinocchio's RNEA (golden file, provenance in its header;
//! regenerate with `tools/golden/natural3d_leg.py`), to 1e-8 of each series' largest magnitude,
//! including frames with a straight knee (t = 0 and t = 1.25 s: knee flexion exactly 0).

use myodyn_natural3d::kinematics::{body_motions, natural_from_motions};
use myodyn_natural3d::samples::{leg, leg_motion};
use myodyn_natural3d::{inverse_dynamics, BodyMotion, Data, ExternalLoad};
use nalgebra::Vector3;

const GOLDEN: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/golden/leg_pinocchio.csv"
);

#[test]
fn torques_and_reactions_equal_pinocchio_rnea() {
    let text = std::fs::read_to_string(GOLDEN).expect("golden file is part of the repository");
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 41);
    let model = leg();
    let mut data = Data::new(&model);
    let mut mine: Vec<Vec<f64>> = Vec::new();
    let mut straight = 0;
    for r in &rows {
        let t = r[0];
        let (z, zd, zdd) = leg_motion(t);
        if z[9].abs() < 1e-12 {
            straight += 1;
        }
        let mut m = vec![BodyMotion::default(); 4];
        body_motions(&model, &z, &zd, &zdd, &mut m);
        let (mut q, mut qd, mut qdd) = (
            vec![0.0; model.n_q],
            vec![0.0; model.n_q],
            vec![0.0; model.n_q],
        );
        natural_from_motions(&model, &m, &mut q, &mut qd, &mut qdd);
        let load = ExternalLoad {
            body: 3,
            force: Vector3::new(80.0 * t.sin(), -30.0, 600.0 + 100.0 * t.cos()),
            point: Vector3::new(0.12, -0.1, 0.0),
            moment: Vector3::new(0.0, 0.0, 4.0),
        };
        inverse_dynamics(&model, &mut data, &q, &qd, &qdd, &[load], 0).unwrap();
        let mut row = vec![t];
        for j in &data.joints {
            row.extend_from_slice(&j.torque);
            row.extend_from_slice(j.force.as_slice());
            row.extend_from_slice(j.moment.as_slice());
        }
        row.extend_from_slice(data.joints[0].force.as_slice());
        mine.push(row);
    }
    assert_eq!(straight, 2, "two straight-knee frames in the golden set");
    for (c, name) in header.iter().enumerate().skip(1) {
        let max = rows.iter().map(|r| r[c].abs()).fold(0.0, f64::max);
        let err = rows
            .iter()
            .zip(&mine)
            .map(|(a, b)| (a[c] - b[c]).abs())
            .fold(0.0, f64::max);
        assert!(max > 0.0);
        assert!(
            err <= 1e-8 * max,
            "{name}: max |natural − pinocchio| = {err:e}, series max {max:e}"
        );
    }
}
