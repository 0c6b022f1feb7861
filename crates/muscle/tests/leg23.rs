//! The leg23 set (23 muscles of Delp 1990 via OpenSim gait2392, for body12's lower limb):
//! transcription from the .osim file (when a copy is given), moment arms vs OpenSim's own
//! (golden file), signs, R = −∂ℓ/∂φ by finite differences, the B-column virtual-power identity,
//! scaling, the bilateral doubling and the lower-trunk / pelvis angle.
#![allow(clippy::needless_range_loop)]
use crate::common;
use common::Rng;
use myodyn_muscle::leg23::{self, leg23_poses, raw_table, N_MUSCLES};
use myodyn_muscle::{leg23 as build, BodyVel, ForceScaling, Leg23Scale, MuscleSet};

const M: usize = N_MUSCLES;

fn model_set() -> MuscleSet {
    build(Leg23Scale::model()).unwrap()
}

/// The model file is not in shared/data: `MYODYN_GAIT2392_OSIM=/tmp/gait2392_millard2012muscle.osim`
/// (a copy of opensim-models' `Models/Gait2392_Simbody/gait2392_millard2012muscle.osim`).
#[test]
fn table_matches_osim_file() {
    let Ok(path) = std::env::var("MYODYN_GAIT2392_OSIM") else {
        println!("SKIPPED (data absent): set MYODYN_GAIT2392_OSIM to a copy of gait2392_millard2012muscle.osim");
        return;
    };
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let doc = roxmltree::Document::parse(&text).unwrap();
    let n_cond = doc
        .descendants()
        .filter(|n| {
            n.has_tag_name("ConditionalPathPoint")
                && leg23::KEPT_CONDITIONAL_POINTS.contains(&n.attribute("name").unwrap_or(""))
        })
        .count();
    assert_eq!(n_cond, 3);
    let table = raw_table();
    assert_eq!(table.len(), 23);
    for (name, params, points) in table {
        let m = common::osim_muscle(&doc, name, params);
        let mut kept = vec![];
        let mut moving = 0;
        for p in m.descendants().filter(|n| {
            n.has_tag_name("PathPoint")
                || n.has_tag_name("ConditionalPathPoint")
                || n.has_tag_name("MovingPathPoint")
        }) {
            if p.has_tag_name("MovingPathPoint") {
                moving += 1;
                let (px, py) = leg23::raw_patella(name)
                    .unwrap_or_else(|| panic!("{name}: moving point not transcribed"));
                for (tag, want) in [("x_location", px), ("y_location", py)] {
                    let s = p.children().find(|c| c.has_tag_name(tag)).unwrap();
                    let sp = s
                        .descendants()
                        .find(|c| c.has_tag_name("SimmSpline"))
                        .unwrap();
                    let xs = common::parse_floats(&common::xml_child(sp, "x").unwrap());
                    let ys = common::parse_floats(&common::xml_child(sp, "y").unwrap());
                    assert_eq!(
                        &xs[..],
                        &leg23::raw_patella_knots()[..],
                        "{name} {tag} knots"
                    );
                    assert_eq!(&ys[..], &want[..], "{name} {tag}");
                }
                continue;
            }
            if p.has_tag_name("ConditionalPathPoint")
                && !leg23::KEPT_CONDITIONAL_POINTS.contains(&p.attribute("name").unwrap())
            {
                continue;
            }
            kept.push(common::osim_point(p));
        }
        assert_eq!(
            moving,
            usize::from(leg23::raw_patella(name).is_some()),
            "{name}"
        );
        common::assert_points_equal(name, &kept, &points);
    }
}

#[test]
fn moment_arm_signs_at_a_standing_pose() {
    let set = model_set();
    assert_eq!(set.len(), 23);
    let poses = leg23_poses(&Leg23Scale::model(), [0.0, 0.9], 0.0, 0.0, -0.3, 0.0);
    // (muscle, hip, knee, ankle); +1 = CCW = hip flexion / knee extension / dorsiflexion,
    // 0 = does not cross, 2 = crosses with either sign (adductors: the hip-flexion moment arm
    // changes sign with the hip angle; sartorius and gracilis near the knee's neutral pose).
    let expect: [(&str, i32, i32, i32); M] = [
        ("glut_max1", -1, 0, 0),
        ("glut_max2", -1, 0, 0),
        ("glut_max3", -1, 0, 0),
        ("iliacus", 1, 0, 0),
        ("psoas", 1, 0, 0),
        ("add_long", 2, 0, 0),
        ("add_mag3", -1, 0, 0),
        ("semimem", -1, -1, 0),
        ("semiten", -1, -1, 0),
        ("bifemlh", -1, -1, 0),
        ("rect_fem", 1, 1, 0),
        ("sar", 1, 2, 0),
        ("grac", 2, -1, 0),
        ("bifemsh", 0, -1, 0),
        ("vas_med", 0, 1, 0),
        ("vas_int", 0, 1, 0),
        ("vas_lat", 0, 1, 0),
        ("med_gas", 0, -1, -1),
        ("lat_gas", 0, -1, -1),
        ("soleus", 0, 0, -1),
        ("tib_ant", 0, 0, 1),
        ("tib_post", 0, 0, -1),
        ("per_long", 0, 0, -1),
    ];
    common::assert_moment_arm_signs(&set, &poses, &expect, 0.002);
}

#[test]
fn leg23_moment_arms_vs_finite_differences_of_joint_angles() {
    let scale = Leg23Scale {
        thigh: 0.43,
        shank: 0.41,
        foot: 0.15,
        mass_ratio: 1.1,
        bilateral: true,
        ..Leg23Scale::model()
    };
    let worst = common::assert_moment_arms_match_fd(
        &build(scale).unwrap(),
        |h, k, a| leg23_poses(&scale, [0.1, 0.9], 0.1, h, k, a),
        &[
            (0.0, 0.0, 0.0),
            (0.5, -1.2, 0.2),
            (-0.3, -0.6, -0.3),
            (1.4, -1.9, 0.4),
            (0.2, -0.1, -0.7),
        ],
    );
    println!("leg23 worst moment-arm FD error {worst:e} m");
}

/// Seed 000 §3's four-step column of B for each of the 23 forces: its virtual power on any
/// body-velocity field equals −ℓ̇ (the power a unit tension delivers), and, for joint-rotation
/// velocities, the column's generalized force equals the moment arms (Dᵀ B_F = R).
#[test]
fn b_columns_virtual_power_and_joint_projection() {
    let scale = Leg23Scale {
        bilateral: true,
        ..Leg23Scale::model()
    };
    let set = build(scale).unwrap();
    let mut rng = Rng(2323);
    for _ in 0..40 {
        let q = [
            rng.uniform(-0.3, 1.5),
            rng.uniform(-1.9, 0.0),
            rng.uniform(-0.6, 0.4),
        ];
        let pel = rng.uniform(-0.6, 0.6);
        let poses = leg23_poses(
            &scale,
            [rng.uniform(-1.0, 1.0), rng.uniform(0.5, 1.2)],
            pel,
            q[0],
            q[1],
            q[2],
        );
        let coms: Vec<[f64; 2]> = poses
            .iter()
            .map(|p| p.point([rng.uniform(0.0, 0.2), rng.uniform(-0.03, 0.03)]))
            .collect();
        // (a) arbitrary rigid velocities of the four bodies
        let vels: Vec<BodyVel> = (0..4)
            .map(|_| BodyVel {
                origin: [rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)],
                omega: rng.uniform(-8.0, 8.0),
            })
            .collect();
        let mut arms = vec![0.0; 3 * M];
        set.moment_arms(&poses, &mut arms).unwrap();
        for (j, mu) in set.muscles.iter().enumerate() {
            let mut col = [0.0; 12];
            mu.path.b_column(&poses, &coms, &mut col).unwrap();
            let power = |vels: &[BodyVel]| common::virtual_power(&col, &poses, &coms, vels);
            let kin = mu.path.kinematics(&poses, &vels).unwrap();
            assert!(
                (power(&vels) + kin.velocity).abs() < 1e-12 * (1.0 + kin.velocity.abs()),
                "{}",
                mu.name
            );
            // (b) unit rotation of the distal side of joint i about its centre: the generalized
            // force of the column is the moment arm
            for (i, joint) in set.joints.iter().enumerate() {
                let c = poses[joint.centre_body].origin;
                let v: Vec<BodyVel> = (0..4)
                    .map(|b| {
                        if joint.distal.contains(&b) {
                            BodyVel {
                                origin: [-(poses[b].origin[1] - c[1]), poses[b].origin[0] - c[0]],
                                omega: 1.0,
                            }
                        } else {
                            BodyVel::default()
                        }
                    })
                    .collect();
                let p = power(&v);
                assert!(
                    (p - arms[i * M + j]).abs() < 1e-12,
                    "{} joint {i}: {p} vs {}",
                    mu.name,
                    arms[i * M + j]
                );
            }
        }
    }
}

#[test]
fn leg23_vs_opensim_golden() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/golden/leg23_opensim.csv"
    );
    let text = std::fs::read_to_string(path).expect("golden file is in the repo");
    let scale = Leg23Scale::model();
    let names = leg23::leg23_names();
    let fit = common::golden_fit(&model_set(), &names, &text, |h, k, a| {
        leg23_poses(&scale, [0.0, 0.0], 0.0, h, k, a)
    });
    assert_eq!(fit.rows, 36 * M);
    // Tolerances (documented in leg23.rs): planar projection (OpenSim's z components and
    // the out-of-plane parts of the hip rotation axes dropped), a pin knee (OpenSim's knee
    // translates by a few mm), the patellar moving points frozen at one knee angle and the
    // deep-flexion conditional via points of the quadriceps dropped.
    for j in 0..M {
        for i in 0..3 {
            assert!(
                fit.worst[j][i] < 0.025,
                "{} joint {i}: {}",
                names[j].0,
                fit.worst[j][i]
            );
        }
        // glut_max3 and add_long span 3–4 cm mediolaterally over short sagittal distances: the
        // dropped z components shorten them by up to 17 % and 12 % (the others ≤ 11 %)
        let tol_len = if matches!(names[j].0, "glut_max3" | "add_long") {
            0.20
        } else {
            0.12
        };
        assert!(
            fit.worst_len[j] < tol_len,
            "{}: {}",
            names[j].0,
            fit.worst_len[j]
        );
    }
    // the per-joint RMS figures reported in leg23.rs
    assert!(fit.rms[0].0 < 0.006 && fit.rms[1].0 < 0.01 && fit.rms[2].0 < 0.004);
}

#[test]
fn scaling_bilateral_and_errors() {
    let m = Leg23Scale::model();
    let s = Leg23Scale {
        thigh: m.thigh * 1.1,
        shank: m.shank * 1.1,
        foot: m.foot * 1.1,
        mass_ratio: 1.331,
        ..m
    };
    let a = build(m).unwrap();
    let b = build(s).unwrap();
    let two = build(Leg23Scale {
        bilateral: true,
        ..s
    })
    .unwrap();
    common::assert_scaled(&a, &b, 1.21, 1.1);
    for (y, z) in b.muscles.iter().zip(&two.muscles) {
        // the pair: twice the force and area, the same geometry and stress limit
        assert_eq!(z.hill.max_isometric_force, 2.0 * y.hill.max_isometric_force);
        assert_eq!(z.pcsa, 2.0 * y.pcsa);
        assert_eq!(z.sigma_max, y.sigma_max);
        assert_eq!(z.path, y.path);
    }
    let u = build(Leg23Scale {
        force_scaling: ForceScaling::Unscaled,
        ..s
    })
    .unwrap();
    assert_eq!(
        u.muscles[u.index_of("soleus").unwrap()]
            .hill
            .max_isometric_force,
        3549.0
    );
    let total: f64 = a.muscles.iter().map(|m| m.hill.max_isometric_force).sum();
    assert_eq!(
        total,
        573.0
            + 819.0
            + 552.0
            + 1073.0
            + 1113.0
            + 627.0
            + 488.0
            + 1288.0
            + 410.0
            + 896.0
            + 1169.0
            + 156.0
            + 162.0
            + 804.0
            + 1294.0
            + 1365.0
            + 1871.0
            + 1558.0
            + 683.0
            + 3549.0
            + 905.0
            + 1588.0
            + 943.0
    );
    assert!(build(Leg23Scale { shank: 0.0, ..m }).is_err());
    assert!(build(Leg23Scale {
        specific_tension: f64::INFINITY,
        ..m
    })
    .is_err());
    // the same joint centres as leg9 (gait2392 and gait10dof18musc share Delp's skeleton)
    assert_eq!(
        leg23::model_segment_lengths(),
        myodyn_muscle::leg9::model_segment_lengths()
    );
}

#[test]
fn lower_trunk_axis_from_the_pelvis_markers() {
    let d = [
        leg23::MID_ASIS_IN_PELVIS[0] - leg23::V_SACRAL_IN_PELVIS[0],
        leg23::MID_ASIS_IN_PELVIS[1] - leg23::V_SACRAL_IN_PELVIS[1],
    ];
    // the jump's lumbar direction: d turned +90°
    let a = d[0].atan2(-d[1]);
    assert!((a - leg23::LOWER_TRUNK_AXIS_IN_PELVIS).abs() < 1e-15, "{a}");
    assert!((a.to_degrees() - (90.0 - 3.1798)).abs() < 1e-3);
    // an upright body12 lower trunk (axis straight up) puts the pelvis 3.18° forward-tilted
    // back to OpenSim's default: pelvis angle = θ − axis
    let p = leg23::pelvis_angle_from_lower_trunk(std::f64::consts::FRAC_PI_2);
    assert!((p - (std::f64::consts::FRAC_PI_2 - a)).abs() < 1e-15 && p > 0.0);
    // and the lumbar landmark of that pelvis lies on its axis: hip + L (cos, sin)(p + axis)
    let poses = leg23_poses(&Leg23Scale::model(), [0.0, 1.0], p, 0.0, 0.0, 0.0);
    let lumbar = poses[0].point([0.1 * a.cos(), 0.1 * a.sin()]);
    assert!(
        lumbar[0].abs() < 1e-15 && (lumbar[1] - 1.1).abs() < 1e-15,
        "{lumbar:?}"
    );
}
