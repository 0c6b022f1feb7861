//! Whole-body equivalence (issue 8): for the same motion and the same inertial parameters, the
//! net torques and reactions of the natural-coordinate `body44` (16 segments, 15 joints, 44 DOF)
//! equal those of the equivalent joint-coordinate tree computed by Pinocchio's RNEA, to 1e-8 of
//! each series' largest magnitude, over 41 frames that include straight-knee frames (knee
//! flexion exactly 0: two per knee).
//!
//! Golden files (regenerate with `tools/golden/natural3d_body44.py`; provenance in the CSV
//! header): `tests/golden/body44_tree.json` — the tree parameters written by
//! `cargo run -p myodyn-natural3d --example body44_tree` — and `tests/golden/body44_pinocchio.csv`
//! — per frame the joint coordinates `z, ż, z̈` (so the motion formula lives only in the script),
//! the loads on both feet, Pinocchio's generalised forces and reactions. This test also checks
//! that the JSON still equals the model and that the CSV was computed from that JSON (FNV-1a 64
//! of its bytes), so a change of body44 cannot leave a stale golden silently passing.

use myodyn_natural3d::kinematics::{body_motions, natural_from_motions};
use myodyn_natural3d::samples::{body44_golden, tree_parameters_json};
use myodyn_natural3d::{inverse_dynamics, BodyMotion, Data, ExternalLoad};
use nalgebra::Vector3;
use std::collections::HashMap;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden");

fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

struct Golden {
    header: Vec<String>,
    col: HashMap<String, usize>,
    rows: Vec<Vec<f64>>,
    tree_hash: Option<String>,
}

fn read_golden() -> Golden {
    let path = format!("{DIR}/body44_pinocchio.csv");
    let text = std::fs::read_to_string(&path).expect("golden file is part of the repository");
    let tree_hash = text
        .lines()
        .filter_map(|l| l.strip_prefix("# tree_fnv1a64: "))
        .map(|s| s.trim().to_string())
        .next();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<String> = lines
        .next()
        .expect("header line")
        .split(',')
        .map(String::from)
        .collect();
    let col = header
        .iter()
        .enumerate()
        .map(|(i, h)| (h.clone(), i))
        .collect();
    let rows: Vec<Vec<f64>> = lines
        .enumerate()
        .map(|(i, l)| {
            let r: Vec<f64> = l
                .split(',')
                .map(|v| {
                    v.parse()
                        .unwrap_or_else(|_| panic!("{path}: data line {i}: bad number '{v}'"))
                })
                .collect();
            assert_eq!(r.len(), header.len(), "{path}: data line {i}: column count");
            r
        })
        .collect();
    Golden {
        header,
        col,
        rows,
        tree_hash,
    }
}

#[test]
fn golden_tree_is_this_model_and_the_csv_was_made_from_it() {
    let path = format!("{DIR}/body44_tree.json");
    let raw = std::fs::read(&path).expect("tree file is part of the repository");
    let stored: serde_json::Value = serde_json::from_slice(&raw).expect("valid JSON");
    assert_eq!(
        stored,
        tree_parameters_json(&body44_golden()),
        "{path} differs from samples::body44_golden(): regenerate with tools/golden/natural3d_body44.py"
    );
    let g = read_golden();
    assert_eq!(
        g.tree_hash.as_deref(),
        Some(format!("{:016x}", fnv1a64(&raw)).as_str()),
        "body44_pinocchio.csv was not computed from the current body44_tree.json"
    );
}

#[test]
fn whole_body_torques_and_reactions_equal_pinocchio_rnea() {
    let g = read_golden();
    assert_eq!(g.rows.len(), 41);
    let model = body44_golden();
    assert_eq!((model.bodies.len(), model.n_dof), (16, 44));
    let c = |name: &str| -> usize {
        *g.col
            .get(name)
            .unwrap_or_else(|| panic!("golden column '{name}' missing"))
    };
    // minimal-coordinate columns in z order: z_* then zd_* then zdd_*, 44 each
    let zc = c("z_root_tx");
    assert_eq!(g.header[zc + 44], "zd_root_tx");
    assert_eq!(g.header[zc + 88], "zdd_root_tx");
    // straight-knee frames: flexion exactly zero
    let straight: Vec<usize> = ["z_knee_r_flexion", "z_knee_l_flexion"]
        .iter()
        .map(|n| g.rows.iter().filter(|r| r[c(n)] == 0.0).count())
        .collect();
    assert!(
        straight.iter().all(|&n| n >= 2),
        "straight-knee frames per knee: {straight:?}"
    );
    // column of every result series, as (golden column, body, kind, component)
    let mut series: Vec<(usize, usize, u8, usize)> = Vec::new();
    for (b, body) in model.bodies.iter().enumerate() {
        let j = &body.spec.joint;
        for (k, ax) in j.axis_names.iter().enumerate() {
            series.push((c(&format!("{}_tau_{ax}", j.name)), b, 0, k));
        }
        for (k, s) in ["fx", "fy", "fz"].iter().enumerate() {
            series.push((c(&format!("{}_{s}", j.name)), b, 1, k));
        }
        for (k, s) in ["mx", "my", "mz"].iter().enumerate() {
            series.push((c(&format!("{}_{s}", j.name)), b, 2, k));
        }
    }
    for (k, s) in ["tx", "ty", "tz"].iter().enumerate() {
        series.push((c(&format!("root_translation_{s}")), 0, 1, k));
    }
    let mut data = Data::new(&model);
    let mut motions = vec![BodyMotion::default(); model.bodies.len()];
    let n = model.n_q;
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut mine = vec![vec![0.0; g.rows.len()]; series.len()];
    for (f, r) in g.rows.iter().enumerate() {
        let z = &r[zc..zc + 44];
        let zd = &r[zc + 44..zc + 88];
        let zdd = &r[zc + 88..zc + 132];
        body_motions(&model, z, zd, zdd, &mut motions);
        natural_from_motions(&model, &motions, &mut q, &mut qd, &mut qdd);
        let load = |s: &str| {
            let v = |k: &str| r[c(&format!("load_{s}_{k}"))];
            ExternalLoad {
                body: v("body") as usize,
                force: Vector3::new(v("fx"), v("fy"), v("fz")),
                point: Vector3::new(v("px"), v("py"), v("pz")),
                moment: Vector3::new(v("mx"), v("my"), v("mz")),
            }
        };
        let loads = [load("r"), load("l")];
        assert_eq!(
            [loads[0].body, loads[1].body],
            [
                model.body_index("foot_r").unwrap(),
                model.body_index("foot_l").unwrap()
            ]
        );
        inverse_dynamics(&model, &mut data, &q, &qd, &qdd, &loads, f).unwrap();
        for (s, &(_, b, kind, k)) in series.iter().enumerate() {
            let jr = &data.joints[b];
            mine[s][f] = match kind {
                0 => jr.torque[k],
                1 => jr.force[k],
                _ => jr.moment[k],
            };
        }
    }
    // worst relative error per group (torques / forces / moments) for the report, then the bound
    let mut worst: [(f64, String); 3] = std::array::from_fn(|_| (0.0, String::new()));
    let mut failures = Vec::new();
    for (s, &(gc, _, kind, _)) in series.iter().enumerate() {
        let max = g.rows.iter().map(|r| r[gc].abs()).fold(0.0, f64::max);
        let err = g
            .rows
            .iter()
            .zip(&mine[s])
            .map(|(r, m)| (r[gc] - m).abs())
            .fold(0.0, f64::max);
        let name = &g.header[gc];
        assert!(max > 0.0, "{name}: series is identically zero");
        let rel = err / max;
        if rel > worst[kind as usize].0 {
            worst[kind as usize] = (rel, name.clone());
        }
        if err > 1e-8 * max {
            failures.push(format!(
                "{name}: max |natural − pinocchio| = {err:e}, series max {max:e} (rel {rel:e})"
            ));
        }
    }
    for (w, what) in worst.iter().zip(["torques", "forces", "moments"]) {
        println!("{what}: worst relative error {:e} ({})", w.0, w.1);
    }
    assert!(
        failures.is_empty(),
        "{} of {} series exceed 1e-8 of their max:\n{}",
        failures.len(),
        series.len(),
        failures.join("\n")
    );
}
