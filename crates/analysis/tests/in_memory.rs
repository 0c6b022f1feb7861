//! A whole analysis from in-memory data through the public API: no file is read or written.
//! The trial is seed 003's leg raise generated from an analytic motion (exactly rigid), with a
//! ground reaction invented here and held in memory as an OpenSim-style GRF table; the study is
//! text. The torques must equal the exact inverse dynamics of the generating motion (computed
//! from its analytic derivatives, with the same external load) to the differencing error.
use myodyn_analysis::demo::{demo_model, demo_trial, exact_loads, leg_raise, DEMO_LENGTHS};
use myodyn_analysis::run::analyse_leg;
use myodyn_analysis::study::Study;
use myodyn_dynamics::planar::rigid::point_kinematics;
use myodyn_dynamics::planar::{projection, JointLoads, PointKinematics, PointLoad, SegmentKinematics};
use myodyn_mocap::{MarkerSet, Storage};
use std::path::{Path, PathBuf};

fn study_text(with_forces: bool) -> String {
    format!(
        r#"
[subject]
mass_kg = 70.0
[model]
builtin = "leg3"
[model.segments.thigh]
length = {}
[model.segments.shank]
length = {}
[model.segments.foot]
length = {}
[markers]
file = "in-memory"
landmarks = {{ hip = "hip", knee = "knee", ankle = "ankle", toe = "toe" }}
cutoff_hz = "none"
[inverse_dynamics]
formulation = "projection"
differences = "central5"
{}
"#,
        DEMO_LENGTHS[0],
        DEMO_LENGTHS[1],
        DEMO_LENGTHS[2],
        if with_forces { "[forces]\nfile = \"in-memory\"\nsegment = \"foot\"\ncutoff_hz = \"none\"\nthreshold_n = 0.0\n" } else { "" }
    )
}

/// A push on the foot (N) at a point along it, smooth in time.
fn push(t: f64) -> ([f64; 2], f64) {
    ([40.0 * (3.0 * t).sin(), 120.0 + 30.0 * (2.0 * t).cos()], 0.05 * (t).sin())
}

#[test]
fn leg_raise_from_memory_equals_the_exact_inverse_dynamics() {
    let model = demo_model().unwrap();
    let trial = demo_trial(&model);
    let n = trial.time.len();
    let markers = MarkerSet {
        source: PathBuf::from("in-memory"),
        rate_hz: trial.rate_hz,
        frame_numbers: (1..=n as i64).collect(),
        time: trial.time.clone(),
        labels: trial.labels.clone(),
        positions: trial.landmarks.iter().map(|v| v.iter().map(|p| [p[0], p[1], 0.0]).collect()).collect(),
        file_units: "m".into(),
    };
    // the point of application moves with the foot: its landmark-based CoP, 40 % along it
    let mut pk = PointKinematics::zeros(model.points.len());
    let mut cop = Vec::with_capacity(n);
    for &t in &trial.time {
        point_kinematics(&model, &leg_raise(t), &mut pk);
        let (a, b) = (pk.r[2], pk.r[3]);
        cop.push([a[0] + 0.4 * (b[0] - a[0]), a[1] + 0.4 * (b[1] - a[1])]);
    }
    let grf = Storage {
        source: PathBuf::from("in-memory"),
        name: "push".into(),
        in_degrees: Some(false),
        header: Vec::new(),
        labels: ["ground_force_vx", "ground_force_vy", "ground_force_px", "ground_force_py"].iter().map(|s| s.to_string()).collect(),
        time: trial.time.clone(),
        columns: vec![
            trial.time.iter().map(|&t| push(t).0[0]).collect(),
            trial.time.iter().map(|&t| push(t).0[1]).collect(),
            cop.iter().map(|c| c[0]).collect(),
            cop.iter().map(|c| c[1]).collect(),
        ],
    };
    let mut torques: Vec<Vec<[f64; 3]>> = Vec::new();
    for with_forces in [false, true] {
        let study = Study::from_str(&study_text(with_forces), Path::new("in-memory.toml")).unwrap();
        let run = analyse_leg(&study, Path::new("in-memory.toml"), &markers, with_forces.then_some(&grf)).unwrap();
        let r = &run.result;
        assert_eq!(r.time.len(), n);
        // the exact loads of the generating motion with the same external load
        let exact: Vec<JointLoads> = if with_forces {
            let mut data = projection::ProjectionData::new(&model);
            let mut sk = SegmentKinematics::zeros(model.n_segments());
            trial
                .time
                .iter()
                .enumerate()
                .map(|(f, &t)| {
                    point_kinematics(&model, &leg_raise(t), &mut pk);
                    sk.fill_from_points(&model, &pk);
                    let mut l = JointLoads::zeros(model.n_segments());
                    let load = PointLoad { segment: 2, force: push(t).0, point: cop[f], moment: 0.0 };
                    projection::inverse_dynamics(&model, &mut data, &sk, &[load], &mut l).unwrap();
                    l
                })
                .collect()
        } else {
            exact_loads(&model, &trial.time).unwrap()
        };
        let mut worst: f64 = 0.0;
        for f in 2..n - 2 {
            for j in 0..3 {
                worst = worst.max((r.loads[f].torque[j] - exact[f].torque[j]).abs());
            }
        }
        println!("forces {with_forces}: worst |τ − τ_exact| = {worst:.2e} N·m over the interior frames");
        // 5-point differences of a 100 Hz smooth motion: well below a millinewton-metre
        assert!(worst < 1e-3, "{worst}");
        assert_eq!(run.ground.is_some(), with_forces);
        torques.push(r.loads.iter().map(|l| [l.torque[0], l.torque[1], l.torque[2]]).collect());
    }
    // the push changes the torques by newton-metres: the ground reaction was applied
    let change = torques[0].iter().zip(&torques[1]).flat_map(|(a, b)| (0..3).map(move |j| (a[j] - b[j]).abs())).fold(0.0, f64::max);
    assert!(change > 5.0, "{change}");
}
