//! The leg9 set: transcription from the .osim file, frame conversion vs OpenSim's own moment
//! arms (golden file), moment-arm signs, finite differences, scaling.
#![allow(clippy::needless_range_loop)]
mod common;
use myodyn_muscle::leg9::{self, leg9_poses, raw_table, FOOT, PELVIS, SHANK, THIGH};
use myodyn_muscle::{leg9 as build, ForceScaling, Leg9Scale, MuscleSet};

const OSIM: &str = "opensim-gait10dof18musc/gait10dof18musc.osim";

fn model_set() -> MuscleSet {
    build(Leg9Scale::model()).unwrap()
}

fn parse_floats(s: &str) -> Vec<f64> {
    s.split_whitespace().map(|t| t.parse().unwrap()).collect()
}

#[test]
fn table_matches_osim_file() {
    let path = common::data_path(OSIM);
    let Ok(text) = std::fs::read_to_string(&path) else {
        println!("SKIPPED (data absent): {path}");
        return;
    };
    let doc = roxmltree::Document::parse(&text).unwrap();
    let child = |n: roxmltree::Node, tag: &str| -> Option<String> {
        n.children()
            .find(|c| c.has_tag_name(tag))
            .and_then(|c| c.text())
            .map(|s| s.trim().to_string())
    };
    for (name, [f_max, l_opt, l_ts, alpha], points) in raw_table() {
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
        // File points kept by the documented rule: fixed points, and conditional points whose
        // range contains the reference coordinate value 0.
        let mut kept = vec![];
        for p in m
            .descendants()
            .filter(|n| n.has_tag_name("PathPoint") || n.has_tag_name("ConditionalPathPoint"))
        {
            if p.has_tag_name("ConditionalPathPoint") {
                let r = parse_floats(&child(p, "range").unwrap());
                if !(r[0] <= 0.0 && 0.0 <= r[1]) {
                    continue;
                }
            }
            let frame = child(p, "socket_parent_frame")
                .unwrap()
                .replace("/bodyset/", "");
            let loc = parse_floats(&child(p, "location").unwrap());
            kept.push((frame, [loc[0], loc[1]]));
        }
        assert_eq!(kept.len(), points.len(), "{name}: {kept:?}");
        for ((f, l), (b, q)) in kept.iter().zip(&points) {
            assert_eq!(f, b, "{name}");
            assert!(
                (l[0] - q[0]).abs() < 1e-12 && (l[1] - q[1]).abs() < 1e-12,
                "{name}: {l:?} vs {q:?}"
            );
        }
    }
}

#[test]
fn moment_arm_signs_at_reference_pose() {
    let set = model_set();
    let poses = leg9_poses(&Leg9Scale::model(), [0.0, 0.9], 0.0, 0.0, -0.3, 0.0);
    let mut arms = vec![0.0; 27];
    set.moment_arms(&poses, &mut arms).unwrap();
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
    for (name, h, k, a) in expect {
        let j = set.index_of(name).unwrap();
        for (i, s) in [h, k, a].into_iter().enumerate() {
            let r = arms[i * 9 + j];
            match s {
                0 => assert_eq!(r, 0.0, "{name} joint {i}"),
                1 => assert!(r > 0.005 && r < 0.12, "{name} joint {i}: {r}"),
                _ => assert!(r < -0.005 && r > -0.12, "{name} joint {i}: {r}"),
            }
        }
    }
    assert_eq!(set.joints[0].distal, vec![THIGH, SHANK, FOOT]);
    assert_eq!(set.joints[2].proximal, SHANK);
    let _ = PELVIS;
}

#[test]
fn leg9_moment_arms_vs_finite_differences_of_joint_angles() {
    let scale = Leg9Scale::model();
    let set = model_set();
    let mut worst: f64 = 0.0;
    for &(h, k, a) in &[
        (0.0, 0.0, 0.0),
        (0.5, -1.2, 0.2),
        (-0.3, -0.6, -0.3),
        (1.0, -1.8, 0.4),
    ] {
        let poses = leg9_poses(&scale, [0.1, 0.9], 0.1, h, k, a);
        let mut arms = vec![0.0; 27];
        set.moment_arms(&poses, &mut arms).unwrap();
        let d = 1e-6;
        for (i, dq) in [[d, 0.0, 0.0], [0.0, d, 0.0], [0.0, 0.0, d]]
            .iter()
            .enumerate()
        {
            let pp = leg9_poses(&scale, [0.1, 0.9], 0.1, h + dq[0], k + dq[1], a + dq[2]);
            let pm = leg9_poses(&scale, [0.1, 0.9], 0.1, h - dq[0], k - dq[1], a - dq[2]);
            for (j, m) in set.muscles.iter().enumerate() {
                let fd = -(m.path.length(&pp).unwrap() - m.path.length(&pm).unwrap()) / (2.0 * d);
                let e = (fd - arms[i * 9 + j]).abs();
                worst = worst.max(e);
                assert!(
                    e < 1e-7,
                    "{} joint {i}: {} vs fd {fd}",
                    m.name,
                    arms[i * 9 + j]
                );
            }
        }
    }
    println!("leg9 worst moment-arm FD error {worst:e} m");
}

#[test]
fn leg9_vs_opensim_golden() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/leg9_opensim.csv");
    let text = std::fs::read_to_string(path).expect("golden file is in the repo");
    let set = model_set();
    let scale = Leg9Scale::model();
    let names = leg9::leg9_names();
    let mut worst = vec![[0.0f64; 3]; 9];
    let mut worst_len = [0.0f64; 9];
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let j = names.iter().position(|n| n.1 == f[0]).unwrap();
        let v: Vec<f64> = f[1..].iter().map(|s| s.parse().unwrap()).collect();
        let poses = leg9_poses(&scale, [0.0, 0.0], 0.0, v[0], v[1], v[2]);
        let mut arms = vec![0.0; 27];
        set.moment_arms(&poses, &mut arms).unwrap();
        for i in 0..3 {
            worst[j][i] = worst[j][i].max((arms[i * 9 + j] - v[4 + i]).abs());
        }
        let l = set.muscles[j].path.length(&poses).unwrap();
        worst_len[j] = worst_len[j].max(((l - v[3]) / v[3]).abs());
    }
    for j in 0..9 {
        println!(
            "{:<18} max |Δr| hip {:.4} knee {:.4} ankle {:.4} m; max rel. length diff {:.3}",
            names[j].0, worst[j][0], worst[j][1], worst[j][2], worst_len[j]
        );
    }
    // Planar projection (z dropped), pin knee and fixed effective patellar points: documented
    // tolerances.
    for j in 0..9 {
        for i in 0..3 {
            assert!(
                worst[j][i] < 0.02,
                "{} joint {i}: {}",
                names[j].0,
                worst[j][i]
            );
        }
        assert!(worst_len[j] < 0.08, "{}: {}", names[j].0, worst_len[j]);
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
    let a = build(m).unwrap();
    let b = build(s).unwrap();
    for (x, y) in a.muscles.iter().zip(&b.muscles) {
        assert!((y.hill.max_isometric_force / x.hill.max_isometric_force - 1.21).abs() < 1e-12);
        assert!((y.hill.optimal_fibre_length / x.hill.optimal_fibre_length - 1.1).abs() < 1e-12);
        assert!((y.hill.tendon_slack_length / x.hill.tendon_slack_length - 1.1).abs() < 1e-12);
        assert!((y.pcsa * 6e5 - y.hill.max_isometric_force).abs() < 1e-9);
        assert!((y.sigma_max - 6e5).abs() < 1e-6);
    }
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
