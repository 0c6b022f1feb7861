//! The muscle stage of `myodyn run` (issue 4, crate::muscles) on Winter's walking trial and on
//! study-file errors. Tests that need ../shared/data print `SKIPPED (data absent): …` and return.

use myodyn_analysis::muscles::{status_word, MuscleFrame, MuscleOptions, MuscleStage};
use myodyn_analysis::planar::{PlanarResult, Processing};
use myodyn_analysis::run::{analyse_leg_study, load_ground, study_spec};
use myodyn_analysis::runner;
use myodyn_analysis::study::Study;
use myodyn_dynamics::planar::{projection, PointLoad};
use myodyn_muscle::leg9::{FOOT, PELVIS, THIGH};
use myodyn_muscle::sharing::lp;
use myodyn_muscle::{BodyPose, Outcome};
use myodyn_signal::DiffScheme;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn winter_study() -> Option<(Study, PathBuf)> {
    let data = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/winter-gait/walk.trc"));
    if !data.exists() {
        println!("SKIPPED (data absent): {}", data.display());
        return None;
    }
    let path = repo().join("examples/winter_muscles/study.toml");
    let mut s = Study::load(&path).unwrap();
    s.output = Some(myodyn_analysis::study::OutputSection { clinical: None, plots: Some(false), muscle_analysis: None, report: None, normal_band: None });
    Some((s, path))
}

/// Everything a per-frame check needs, from the pipeline's own inverse dynamics.
struct Trial {
    r: PlanarResult,
    loads: Vec<Vec<PointLoad>>,
    pelvis_angle: Vec<f64>,
    pelvis_omega: Vec<f64>,
}

fn winter_trial(s: &Study, path: &Path) -> Trial {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let files = runner::run(s, path, &out, None).unwrap().files;
    let r = analyse_leg_study(s, path).unwrap().result;
    // the muscle files are written, and the muscle reactions have joint_reactions.csv's columns
    for f in ["muscle_forces.csv", "muscle_activations.csv", "joint_reactions_muscles.csv", "muscle_status.csv", "muscle_geometry.csv"] {
        assert!(files.iter().any(|p| p.ends_with(f)), "{f} not written");
    }
    let head = |f: &str| std::fs::read_to_string(out.join(f)).unwrap().lines().next().unwrap().to_string();
    assert_eq!(head("joint_reactions.csv"), head("joint_reactions_muscles.csv"));
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["muscles"]["pelvis"]["source"], "landmarks");
    let spec = study_spec(s).unwrap();
    let (g, _) = load_ground(s, &spec, &r.time).unwrap();
    let loads = (0..r.time.len())
        .map(|f| if g.contact[f] { vec![PointLoad { segment: g.segment, force: g.force[f], point: g.cop[f], moment: g.moment[f] }] } else { vec![] })
        .collect();
    let opts = MuscleOptions::from_section(s.muscles.as_ref().unwrap(), path).unwrap();
    let proc_ = Processing { marker_cutoff_hz: Some(6.0), order: 2, scheme: DiffScheme::Central3 };
    let ps = myodyn_analysis::muscles::pelvis_series(s, &opts, &r.time, &proc_, &serde_json::json!("xy")).unwrap();
    Trial { r, loads, pelvis_angle: ps.angle, pelvis_omega: ps.omega }
}

/// Run `stage` over the trial and check every frame independently:
/// * solved: the joint equations `R F + τ_res = τ` hold to 1e-8 N·m (recomputed here), the
///   bounds hold, and seed 001 eq. 11 in absolute coordinates, `Dᵀ B_s F = Dᵀ (M p̈ − f)`, holds;
///   the improved reactions equal `Eᵀ (M p̈ − f − B_s F)` built here from `E` and `B_s`;
/// * not solved: an independent Clarabel LP confirms the frame is infeasible (never
///   `MaxIterations`); a pseudo-inverse failure is allowed (a heuristic) but must say so.
///
/// Returns the frames.
fn check_all_frames(t: &Trial, stage: &mut MuscleStage, label: &str) -> Vec<MuscleFrame> {
    let model = &t.r.model;
    let mut pd = projection::ProjectionData::new(model);
    let (n, k) = (pd.n(), pd.k());
    let nz = 2 * model.jointed_segments().count();
    let m = stage.set.len();
    let mut frames = Vec::new();
    let mut bcol = vec![0.0; 12];
    let (mut solved, mut worst_eq, mut worst_h) = (0, 0.0f64, 0.0f64);
    for f in 0..t.r.time.len() {
        let sk = &t.r.kin[f];
        let mut out = MuscleFrame::default();
        stage.frame(sk, &t.r.loads[f], t.pelvis_angle[f], t.pelvis_omega[f], &mut out).unwrap();
        assert!(out.geometry_error.is_none(), "{label} frame {f}: {:?}", out.geometry_error);
        if !out.is_solved() {
            match &out.sharing.outcome {
                Outcome::Infeasible { .. } => {
                    let fe = lp::feasibility(&stage.sharing.last_problem(3)).unwrap();
                    assert!(fe.l1 > 1e-7, "{label} frame {f}: reported infeasible but the LP meets the equations (ℓ1 = {})", fe.l1);
                }
                Outcome::PseudoInverseFailed { residual_torque } => assert!(residual_torque.iter().any(|r| r.abs() > 1e-8)),
                o => panic!("{label} frame {f}: feasible frame not solved: {o:?}"),
            }
            assert!(out.reactions[0][0].is_nan(), "unsolved frames must not report reactions");
            frames.push(out);
            continue;
        }
        solved += 1;
        let fr = &out.sharing.forces;
        // joint equations, recomputed from the moment arms and the ID torques
        for i in 0..3 {
            let s: f64 = (0..m).map(|j| out.arms[i * m + j] * fr[j]).sum::<f64>() + out.sharing.reserve_torques[i];
            let tau = t.r.loads[f].torque[stage.segments[i]];
            worst_eq = worst_eq.max((s - tau).abs());
            assert!((s - tau).abs() <= 1e-8, "{label} frame {f} joint {i}: Σ r F = {s}, τ = {tau}");
        }
        for (j, mu) in stage.set.muscles.iter().enumerate() {
            assert!(fr[j] >= -1e-9, "{label} frame {f}: {} force {} < 0", mu.name, fr[j]);
            // bounds: activation (Hill criteria) or F/F_max (cubic stress, min-max) in [0, 1]
            if !matches!(stage.sharing.criterion, myodyn_muscle::Criterion::PseudoInverse) {
                let a = out.sharing.activations[j];
                assert!((-1e-12..=1.0 + 1e-9).contains(&a), "{label} frame {f}: {} activation {a} outside [0, 1]", mu.name);
            }
        }
        // seed 001 eq. 11 in absolute coordinates: Dᵀ B_s F = Dᵀ (M p̈ − f) (+ reserves Dᵀ B_τ τ_r)
        projection::fill_w(model, sk, &t.loads[f], &mut pd.w).unwrap();
        projection::fill_d(model, &mut pd, sk);
        let poses: [BodyPose; 4] = stage.poses(sk, t.pelvis_angle[f]);
        let mut coms = [[0.0; 2]; 4];
        coms[PELVIS] = poses[PELVIS].origin;
        for (b, &s) in (THIGH..=FOOT).zip(&stage.segments) {
            coms[b] = [sk.p[s][0], sk.p[s][1]];
        }
        let mut bf = vec![0.0; n]; // B_s F in the model's absolute coordinates (leg segments only)
        for (j, mu) in stage.set.muscles.iter().enumerate() {
            mu.path.b_column(&poses, &coms, &mut bcol).unwrap();
            for (b, &s) in (THIGH..=FOOT).zip(&stage.segments) {
                for c in 0..3 {
                    bf[3 * s + c] += fr[j] * bcol[3 * b + c];
                }
            }
        }
        for (i, &s) in stage.segments.iter().enumerate() {
            // a reserve torque τ_r acts +τ_r on the distal segment, −τ_r on the proximal one
            bf[3 * s + 2] += out.sharing.reserve_torques[i];
            if let Some(p) = model.segments[s].parent {
                bf[3 * p + 2] -= out.sharing.reserve_torques[i];
            }
        }
        for q in 0..k {
            let lhs: f64 = (0..n).map(|r| pd.d[r * k + q] * bf[r]).sum();
            let h: f64 = (0..n).map(|r| pd.d[r * k + q] * pd.w[r]).sum();
            worst_h = worst_h.max((lhs - h).abs());
            assert!((lhs - h).abs() <= 1e-8, "{label} frame {f} q{q}: DᵀB_sF = {lhs}, h = {h}");
        }
        // improved reactions: Eᵀ (w − B_s F), force on the distal segment
        for (i, &s) in stage.segments.iter().enumerate() {
            let jj = model.jointed_segments().position(|c| c == s).unwrap();
            for c in 0..2 {
                let v: f64 = (0..n).map(|r| pd.e[r * nz + 2 * jj + c] * (pd.w[r] - bf[r])).sum();
                assert!((v - out.reactions[i][c]).abs() <= 1e-9 * (1.0 + v.abs()), "{label} frame {f} joint {i} axis {c}: {v} vs {}", out.reactions[i][c]);
            }
        }
        frames.push(out);
    }
    println!("{label}: {solved}/{} frames solved; max |Σ r F − τ| = {worst_eq:.2e} N·m, max |DᵀB_sF − h| = {worst_h:.2e}", t.r.time.len());
    frames
}

#[test]
fn winter_cubic_stress_every_frame_solved_and_knee_reaction_enlarged() {
    let Some((s, path)) = winter_study() else { return };
    let t = winter_trial(&s, &path);
    let opts = MuscleOptions::from_section(s.muscles.as_ref().unwrap(), &path).unwrap();
    let mut stage = MuscleStage::new(&t.r.model, s.subject.mass_kg.unwrap(), &opts).unwrap();
    let frames = check_all_frames(&t, &mut stage, "cubic-stress");
    assert!(frames.iter().all(|f| f.is_solved()), "Winter's trial: every frame is feasible and must be solved: {:?}", frames.iter().map(status_word).collect::<Vec<_>>());
    // peak stance reactions, deterministic vs with muscles (seed 001 Fig. 5)
    let stance: Vec<usize> = (0..t.r.time.len()).filter(|&f| t.r.contact[f]).collect();
    assert!(stance.len() > 30);
    for (i, name) in ["hip", "knee", "ankle"].iter().enumerate() {
        let s = stage.segments[i];
        let det = stance.iter().map(|&f| t.r.loads[f].reaction[s][0].hypot(t.r.loads[f].reaction[s][1])).fold(0.0, f64::max);
        let mus = stance.iter().map(|&f| frames[f].reactions[i][0].hypot(frames[f].reactions[i][1])).fold(0.0, f64::max);
        let mean_fx = |v: &dyn Fn(usize) -> f64| stance.iter().map(|&f| v(f)).sum::<f64>() / stance.len() as f64;
        let fx_det = mean_fx(&|f| t.r.loads[f].reaction[s][0]);
        let fx_mus = mean_fx(&|f| frames[f].reactions[i][0]);
        println!("{name}: peak stance |reaction| deterministic {det:.1} N, with muscles {mus:.1} N, ratio {:.3}; mean stance fx {fx_det:.1} N → {fx_mus:.1} N", mus / det);
        if *name == "knee" {
            assert!(mus >= 1.5 * det, "knee: peak stance reaction with muscles {mus} N < 1.5 × deterministic {det} N");
        }
        // compressive: the vertical reaction on the distal segment is more negative with muscles
        let fy_det = mean_fx(&|f| t.r.loads[f].reaction[s][1]);
        let fy_mus = mean_fx(&|f| frames[f].reactions[i][1]);
        assert!(fy_mus < fy_det, "{name}: mean stance fy with muscles {fy_mus} N not below deterministic {fy_det} N");
    }
}

#[test]
fn winter_every_criterion_solves_every_feasible_frame() {
    let Some((s, path)) = winter_study() else { return };
    let t = winter_trial(&s, &path);
    for (criterion, hill, reserves) in [("activation", None, false), ("cubic-stress", Some(true), false), ("pseudo-inverse", None, false), ("min-max", None, false), ("activation", None, true), ("cubic-stress", Some(false), true)] {
        let mut sec = s.muscles.clone().unwrap();
        sec.criterion = criterion.into();
        sec.hill = hill;
        sec.reserves = Some(reserves);
        let opts = MuscleOptions::from_section(&sec, &path).unwrap();
        let mut stage = MuscleStage::new(&t.r.model, s.subject.mass_kg.unwrap(), &opts).unwrap();
        let label = format!("{criterion} hill={hill:?} reserves={reserves}");
        let frames = check_all_frames(&t, &mut stage, &label);
        if reserves {
            assert!(frames.iter().all(|f| f.is_solved()), "{label}: with reserves every frame is feasible");
            let used = frames.iter().map(|f| f.sharing.reserve_torques.iter().fold(0.0f64, |a, b| a.max(b.abs()))).fold(0.0, f64::max);
            println!("{label}: max |reserve torque| {used:.3e} N·m");
        }
    }
}

#[test]
fn winter_moment_arms_in_the_pipeline_are_minus_dl_dphi() {
    let Some((s, path)) = winter_study() else { return };
    let t = winter_trial(&s, &path);
    let opts = MuscleOptions::from_section(s.muscles.as_ref().unwrap(), &path).unwrap();
    let mut stage = MuscleStage::new(&t.r.model, s.subject.mass_kg.unwrap(), &opts).unwrap();
    let m = stage.set.len();
    let mut worst = 0.0f64;
    for f in [5, 40, 60, 90] {
        let mut out = MuscleFrame::default();
        stage.frame(&t.r.kin[f], &t.r.loads[f], t.pelvis_angle[f], t.pelvis_omega[f], &mut out).unwrap();
        let poses = stage.poses(&t.r.kin[f], t.pelvis_angle[f]);
        for (i, joint) in stage.set.joints.iter().enumerate() {
            let c = poses[joint.centre_body].origin;
            let h = 1e-6;
            let rot = |phi: f64| -> Vec<BodyPose> { poses.iter().enumerate().map(|(b, p)| if joint.distal.contains(&b) { p.rotated_about(c, phi) } else { *p }).collect() };
            for (j, mu) in stage.set.muscles.iter().enumerate() {
                let fd = -(mu.path.length(&rot(h)).unwrap() - mu.path.length(&rot(-h)).unwrap()) / (2.0 * h);
                let fd = if mu.crosses(joint) { fd } else { 0.0 };
                worst = worst.max((fd - out.arms[i * m + j]).abs());
                assert!((fd - out.arms[i * m + j]).abs() < 1e-7, "frame {f} {} about {}: {} vs FD {fd}", mu.name, joint.name, out.arms[i * m + j]);
            }
        }
    }
    println!("moment arms vs −∂ℓ/∂φ (central differences, h = 1e-6 rad): max difference {worst:.2e} m");
}

const BASE: &str = r#"
[subject]
mass_kg = 56.7
[model]
builtin = "leg3"
[markers]
file = "walk.trc"
landmarks = { hip = "hip", knee = "knee", ankle = "ankle", toe = "mt5" }
[muscles]
set = "leg9"
criterion = "cubic-stress"
"#;

#[test]
fn muscles_section_keys_are_checked() {
    let p = Path::new("/x/study.toml");
    let ok = Study::from_str(BASE, p).unwrap();
    let o = MuscleOptions::from_section(ok.muscles.as_ref().unwrap(), p).unwrap();
    assert_eq!(o.criterion, myodyn_muscle::Criterion::CubicStress { hill: false });
    assert!(matches!(o.pelvis, myodyn_analysis::muscles::PelvisSource::Fixed { angle } if angle == 0.0));
    let s = Study::from_str(&format!("{BASE}pelvis = {{ from = \"hip\", to = \"rib\", offset_deg = 10 }}\nreserves = true\nreserve_weight = 5\n"), p).unwrap();
    let o = MuscleOptions::from_section(s.muscles.as_ref().unwrap(), p).unwrap();
    assert!(matches!(&o.pelvis, myodyn_analysis::muscles::PelvisSource::Landmarks { from, to, offset } if from == "hip" && to == "rib" && (offset - 10f64.to_radians()).abs() < 1e-15));
    assert_eq!(o.reserves.unwrap().weight, 5.0);
    let err = |extra: &str, base: &str| Study::from_str(&base.replace("criterion = \"cubic-stress\"", extra), p).unwrap_err().to_string();
    for (extra, needle) in [
        ("criterion = \"least-squares\"", "least-squares"),
        ("criterion = \"activation\"\nexponent = 1.0", "exponent"),
        ("criterion = \"activation\"\nhill = true", "hill"),
        ("criterion = \"cubic-stress\"\npelvis = { from = \"hip\" }", "pelvis"),
        ("criterion = \"cubic-stress\"\npelvis = { angel_deg = 3 }", "angel_deg"),
        ("criterion = \"cubic-stress\"\nreserve_weight = 2", "reserves = true"),
        ("criterion = \"cubic-stress\"\nreserves = true\nreserve_weight = -1", "reserve_weight"),
        ("criterion = \"cubic-stress\"\nspecific_tension = 0", "specific_tension"),
        ("criterion = \"cubic-stress\"\nsett = \"leg9\"", "sett"),
    ] {
        let e = err(extra, BASE);
        assert!(e.contains(needle), "{extra}: {e}");
    }
    let e = Study::from_str(&BASE.replace("set = \"leg9\"", "set = \"leg18\""), p).unwrap_err().to_string();
    assert!(e.contains("leg18") && e.contains("leg9"), "{e}");
    let e = Study::from_str(&BASE.replace("set = \"leg9\"\n", ""), p).unwrap_err().to_string();
    assert!(e.contains("set"), "{e}");
    // OpenSim studies take their muscles from the .osim: the built-in keys are errors there
    let osim = "[model]\nosim = \"m.osim\"\n[coordinates]\nfile = \"ik.mot\"\n[muscles]\nset = \"leg9\"\n";
    let e = Study::from_str(osim, p).unwrap_err().to_string();
    assert!(e.contains("set") && e.contains("built-in"), "{e}");
}
