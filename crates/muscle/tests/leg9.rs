//! The leg9 set: transcription from the .osim file, frame conversion vs OpenSim's own moment
//! arms (golden file), moment-arm signs, finite differences, scaling.
#![allow(clippy::needless_range_loop)]
use crate::common;
use myodyn_muscle::leg9::{self, leg9_poses, raw_table, FOOT, PELVIS, SHANK, THIGH};
use myodyn_muscle::{leg9 as build, ForceScaling, Leg9Scale, MuscleSet};

const OSIM: &str = "opensim-gait10dof18musc/gait10dof18musc.osim";

fn model_set() -> MuscleSet {
    build(Leg9Scale::model()).unwrap()
}

#[test]
fn table_matches_osim_file() {
    let path = common::data_path(OSIM);
    let Ok(text) = std::fs::read_to_string(&path) else {
        println!("SKIPPED (data absent): {path}");
        return;
    };
    let doc = roxmltree::Document::parse(&text).unwrap();
    for (name, params, points) in raw_table() {
        let m = common::osim_muscle(&doc, name, params);
        // File points kept by the documented rule: fixed points, and conditional points whose
        // range contains the reference coordinate value 0.
        let mut kept = vec![];
        for p in m
            .descendants()
            .filter(|n| n.has_tag_name("PathPoint") || n.has_tag_name("ConditionalPathPoint"))
        {
            if p.has_tag_name("ConditionalPathPoint") {
                let r = common::parse_floats(&common::xml_child(p, "range").unwrap());
                if !(r[0] <= 0.0 && 0.0 <= r[1]) {
                    continue;
                }
            }
            kept.push(common::osim_point(p));
        }
        common::assert_points_equal(name, &kept, &points);
    }
}

#[test]
fn moment_arm_signs_at_reference_pose() {
    let set = model_set();
    let poses = leg9_poses(&Leg9Scale::model(), [0.0, 0.9], 0.0, 0.0, -0.3, 0.0);
    // (muscle, hip sign, knee sign, ankle sign); +1 = CCW = hip flexion / knee extension / dorsiflexion.
    let expect: [(&str, i32, i32, i32); 9] = [
        ("iliopsoas", 1, 0, 0),
        ("rectus_femoris", 1, 1, 0),
        ("vasti", 0, 1, 0),
        ("gluteus_maximus", -1, 0, 0),
        ("hamstrings", -1, -1, 0),
        ("biceps_femoris_sh", 0, -1, 0),
        ("gastrocnemius", 0, -1, -1),
        ("soleus", 0, 0, -1),
        ("tibialis_anterior", 0, 0, 1),
    ];
    common::assert_moment_arm_signs(&set, &poses, &expect, 0.005);
    assert_eq!(set.joints[0].distal, vec![THIGH, SHANK, FOOT]);
    assert_eq!(set.joints[2].proximal, SHANK);
    let _ = PELVIS;
}

#[test]
fn leg9_moment_arms_vs_finite_differences_of_joint_angles() {
    let scale = Leg9Scale::model();
    let worst = common::assert_moment_arms_match_fd(
        &model_set(),
        |h, k, a| leg9_poses(&scale, [0.1, 0.9], 0.1, h, k, a),
        &[
            (0.0, 0.0, 0.0),
            (0.5, -1.2, 0.2),
            (-0.3, -0.6, -0.3),
            (1.0, -1.8, 0.4),
        ],
    );
    println!("leg9 worst moment-arm FD error {worst:e} m");
}

#[test]
fn leg9_vs_opensim_golden() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/leg9_opensim.csv");
    let text = std::fs::read_to_string(path).expect("golden file is in the repo");
    let scale = Leg9Scale::model();
    let names = leg9::leg9_names();
    let fit = common::golden_fit(&model_set(), &names, &text, |h, k, a| {
        leg9_poses(&scale, [0.0, 0.0], 0.0, h, k, a)
    });
    assert_eq!(fit.rows, 27 * 9);
    // Planar projection (z dropped), pin knee and fixed effective patellar points: documented
    // tolerances.
    for j in 0..9 {
        for i in 0..3 {
            assert!(
                fit.worst[j][i] < 0.02,
                "{} joint {i}: {}",
                names[j].0,
                fit.worst[j][i]
            );
        }
        assert!(
            fit.worst_len[j] < 0.08,
            "{}: {}",
            names[j].0,
            fit.worst_len[j]
        );
    }
}

#[test]
fn scaling_rules() {
    let m = Leg9Scale::model();
    let s = Leg9Scale {
        thigh: m.thigh * 1.1,
        shank: m.shank * 1.1,
        foot: m.foot * 1.1,
        mass_ratio: 1.331,
        ..m
    };
    common::assert_scaled(&build(m).unwrap(), &build(s).unwrap(), 1.21, 1.1);
    let u = build(Leg9Scale {
        force_scaling: ForceScaling::Unscaled,
        ..s
    })
    .unwrap();
    assert_eq!(u.muscles[0].hill.max_isometric_force, 2342.0);
    assert!(build(Leg9Scale { thigh: -1.0, ..m }).is_err());
    assert!(build(Leg9Scale {
        mass_ratio: f64::NAN,
        ..m
    })
    .is_err());
}

#[test]
fn pelvis_angle_helper() {
    let a = myodyn_muscle::pelvis_angle_from_landmarks([0.0, 1.0], [0.0, 1.5], 0.0);
    assert!(a.abs() < 1e-15);
    let a = myodyn_muscle::pelvis_angle_from_landmarks([0.0, 1.0], [-0.1, 1.1], 0.0);
    assert!((a - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
}
