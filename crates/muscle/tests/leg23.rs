//! The leg23 set (23 muscles of Delp 1990 via OpenSim gait2392, for body12's lower limb):
//! transcription from the .osim file (when a copy is given), moment arms vs OpenSim's own
//! (golden file), signs, R = −∂ℓ/∂φ by finite differences, the B-column virtual-power identity,
//! scaling, the bilateral doubling and the lower-trunk / pelvis angle.
#![allow(clippy::needless_range_loop)]
mod common;
use common::Rng;
use myodyn_muscle::leg23::{self, leg23_poses, raw_table, N_MUSCLES};
use myodyn_muscle::{leg23 as build, BodyVel, ForceScaling, Leg23Scale, MuscleSet};

const M: usize = N_MUSCLES;

fn model_set() -> MuscleSet {
    build(Leg23Scale::model()).unwrap()
}

fn parse_floats(s: &str) -> Vec<f64> {
    s.split_whitespace().map(|t| t.parse().unwrap()).collect()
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
    let child = |n: roxmltree::Node, tag: &str| -> Option<String> {
        n.children()
            .find(|c| c.has_tag_name(tag))
            .and_then(|c| c.text())
            .map(|s| s.trim().to_string())
    };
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
    for (name, [f_max, l_opt, l_ts, alpha], points) in table {
        let m = doc
            .descendants()
            .find(|n| {
                n.has_tag_name("Millard2012EquilibriumMuscle") && n.attribute("name") == Some(name)
            })
            .unwrap_or_else(|| panic!("{name} not in file"));
        let get = |tag: &str| child(m, tag).unwrap().parse::<f64>().unwrap();
        assert_eq!(get("max_isometric_force"), f_max, "{name}");
        assert_eq!(get("optimal_fiber_length"), l_opt, "{name}");
        assert_eq!(get("tendon_slack_length"), l_ts, "{name}");
        assert!(
            (get("pennation_angle_at_optimal") - alpha).abs() < 1e-8,
            "{name}"
        );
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
                    let xs = parse_floats(&child(sp, "x").unwrap());
                    let ys = parse_floats(&child(sp, "y").unwrap());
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
            let frame = child(p, "socket_parent_frame")
                .unwrap()
                .replace("/bodyset/", "");
            let loc = parse_floats(&child(p, "location").unwrap());
            kept.push((frame, [loc[0], loc[1]]));
        }
        assert_eq!(
            moving,
            usize::from(leg23::raw_patella(name).is_some()),
            "{name}"
        );
        assert_eq!(kept.len(), points.len(), "{name}: {kept:?}");
        for ((f, l), (b, q)) in kept.iter().zip(&points) {
            assert_eq!(f, b, "{name}");
            assert!(l[0] == q[0] && l[1] == q[1], "{name}: {l:?} vs {q:?}");
        }
    }
}

#[test]
fn moment_arm_signs_at_a_standing_pose() {
    let set = model_set();
    assert_eq!(set.len(), 23);
    let poses = leg23_poses(&Leg23Scale::model(), [0.0, 0.9], 0.0, 0.0, -0.3, 0.0);
    let mut arms = vec![0.0; 3 * M];
    set.moment_arms(&poses, &mut arms).unwrap();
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
    for (name, h, k, a) in expect {
        let j = set.index_of(name).unwrap_or_else(|| panic!("{name}"));
        for (i, s) in [h, k, a].into_iter().enumerate() {
            let r = arms[i * M + j];
            match s {
                0 => assert_eq!(r, 0.0, "{name} joint {i}"),
                1 => assert!(r > 0.002 && r < 0.12, "{name} joint {i}: {r}"),
                -1 => assert!(r < -0.002 && r > -0.12, "{name} joint {i}: {r}"),
                _ => assert!(r != 0.0 && r.abs() < 0.12, "{name} joint {i}: {r}"),
            }
        }
    }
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
    let set = build(scale).unwrap();
    let mut worst: f64 = 0.0;
    for &(h, k, a) in &[
        (0.0, 0.0, 0.0),
        (0.5, -1.2, 0.2),
        (-0.3, -0.6, -0.3),
        (1.4, -1.9, 0.4),
        (0.2, -0.1, -0.7),
    ] {
        let poses = leg23_poses(&scale, [0.1, 0.9], 0.1, h, k, a);
        let mut arms = vec![0.0; 3 * M];
        set.moment_arms(&poses, &mut arms).unwrap();
        let d = 1e-6;
        for (i, dq) in [[d, 0.0, 0.0], [0.0, d, 0.0], [0.0, 0.0, d]]
            .iter()
            .enumerate()
        {
            let pp = leg23_poses(&scale, [0.1, 0.9], 0.1, h + dq[0], k + dq[1], a + dq[2]);
            let pm = leg23_poses(&scale, [0.1, 0.9], 0.1, h - dq[0], k - dq[1], a - dq[2]);
            for (j, m) in set.muscles.iter().enumerate() {
                let fd = -(m.path.length(&pp).unwrap() - m.path.length(&pm).unwrap()) / (2.0 * d);
                let e = (fd - arms[i * M + j]).abs();
                worst = worst.max(e);
                assert!(
                    e < 1e-7,
                    "{} joint {i}: {} vs fd {fd}",
                    m.name,
                    arms[i * M + j]
                );
            }
        }
    }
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
            let power = |vels: &[BodyVel]| -> f64 {
                (0..4)
                    .map(|i| {
                        let d = [
                            coms[i][0] - poses[i].origin[0],
                            coms[i][1] - poses[i].origin[1],
                        ];
                        let vc = [
                            vels[i].origin[0] - vels[i].omega * d[1],
                            vels[i].origin[1] + vels[i].omega * d[0],
                        ];
                        col[3 * i] * vc[0] + col[3 * i + 1] * vc[1] + col[3 * i + 2] * vels[i].omega
                    })
                    .sum()
            };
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
    let set = model_set();
    let scale = Leg23Scale::model();
    let names = leg23::leg23_names();
    let mut worst = vec![[0.0f64; 3]; M];
    let mut sq = [[0.0f64; 2]; 3]; // per joint: Σ Δr², count (muscles crossing it)
    let mut worst_len = [0.0f64; M];
    let mut rows = 0;
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let j = names
            .iter()
            .position(|n| n.1 == f[0])
            .unwrap_or_else(|| panic!("{}", f[0]));
        let v: Vec<f64> = f[1..].iter().map(|s| s.parse().unwrap()).collect();
        let poses = leg23_poses(&scale, [0.0, 0.0], 0.0, v[0], v[1], v[2]);
        let mut arms = vec![0.0; 3 * M];
        set.moment_arms(&poses, &mut arms).unwrap();
        for i in 0..3 {
            let d = arms[i * M + j] - v[4 + i];
            // a muscle crosses a joint here exactly when OpenSim gives it a moment arm
            assert_eq!(
                set.muscles[j].crosses(&set.joints[i]),
                v[4 + i].abs() > 1e-9,
                "{} joint {i}: {}",
                names[j].0,
                v[4 + i]
            );
            if v[4 + i].abs() > 1e-9 {
                sq[i][0] += d * d;
                sq[i][1] += 1.0;
            }
            worst[j][i] = worst[j][i].max(d.abs());
        }
        let l = set.muscles[j].path.length(&poses).unwrap();
        worst_len[j] = worst_len[j].max(((l - v[3]) / v[3]).abs());
        rows += 1;
    }
    assert_eq!(rows, 36 * M);
    for j in 0..M {
        println!(
            "{:<10} max |Δr| hip {:.4} knee {:.4} ankle {:.4} m; max rel. length diff {:.3}",
            names[j].0, worst[j][0], worst[j][1], worst[j][2], worst_len[j]
        );
    }
    for (i, jn) in ["hip", "knee", "ankle"].iter().enumerate() {
        let max = (0..M).map(|j| worst[j][i]).fold(0.0, f64::max);
        println!(
            "{jn}: RMS |Δr| {:.4} m over {} muscle-poses, max {:.4} m",
            (sq[i][0] / sq[i][1]).sqrt(),
            sq[i][1],
            max
        );
    }
    // Tolerances (documented in leg23.rs): planar projection (OpenSim's z components and
    // the out-of-plane parts of the hip rotation axes dropped), a pin knee (OpenSim's knee
    // translates by a few mm), the patellar moving points frozen at one knee angle and the
    // deep-flexion conditional via points of the quadriceps dropped.
    for j in 0..M {
        for i in 0..3 {
            assert!(
                worst[j][i] < 0.025,
                "{} joint {i}: {}",
                names[j].0,
                worst[j][i]
            );
        }
        // glut_max3 and add_long span 3–4 cm mediolaterally over short sagittal distances: the
        // dropped z components shorten them by up to 17 % and 12 % (the others ≤ 11 %)
        let tol_len = if matches!(names[j].0, "glut_max3" | "add_long") {
            0.20
        } else {
            0.12
        };
        assert!(worst_len[j] < tol_len, "{}: {}", names[j].0, worst_len[j]);
    }
    // the per-joint RMS figures reported in leg23.rs
    assert!(
        (sq[0][0] / sq[0][1]).sqrt() < 0.006
            && (sq[1][0] / sq[1][1]).sqrt() < 0.01
            && (sq[2][0] / sq[2][1]).sqrt() < 0.004
    );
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
    for ((x, y), z) in a.muscles.iter().zip(&b.muscles).zip(&two.muscles) {
        assert!((y.hill.max_isometric_force / x.hill.max_isometric_force - 1.21).abs() < 1e-12);
        assert!((y.hill.optimal_fibre_length / x.hill.optimal_fibre_length - 1.1).abs() < 1e-12);
        assert!((y.hill.tendon_slack_length / x.hill.tendon_slack_length - 1.1).abs() < 1e-12);
        assert!((y.pcsa * 6e5 - y.hill.max_isometric_force).abs() < 1e-9);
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
