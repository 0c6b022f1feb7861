//! The planar pipeline on the real trials in ../shared/data (Winter's walking trial, the ISB
//! running benchmark). Each test says so and passes vacuously when the data folder is absent.

use myodyn_analysis::planar::PlanarResult;
use myodyn_analysis::run::analyse_leg_study;
use myodyn_analysis::runner;
use myodyn_analysis::study::Study;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn data_present(rel: &str) -> bool {
    let p = repo().join("../shared/data").join(rel);
    if !p.exists() {
        println!("SKIPPED (data absent): {}", p.display());
        return false;
    }
    true
}

fn run(example: &str, formulation: &str) -> PlanarResult {
    let path = repo().join("examples").join(example).join("study.toml");
    let mut s = Study::load(&path).unwrap();
    s.inverse_dynamics.get_or_insert_with(Default::default).formulation = formulation.into();
    analyse_leg_study(&s, &path).unwrap().result
}

fn rms_diff(a: &PlanarResult, b: &PlanarResult, joint: usize) -> f64 {
    let n = a.time.len();
    ((0..n).map(|f| (a.loads[f].torque[joint] - b.loads[f].torque[joint]).powi(2)).sum::<f64>() / n as f64).sqrt()
}

#[test]
fn isb_benchmark_formulations_agree_within_0_05_nm() {
    if !data_present("isb-running/all.kin") {
        return;
    }
    let p = run("isb", "projection");
    let n = run("isb", "natural");
    assert_eq!(p.time.len(), 6001);
    for j in 0..3 {
        let d = rms_diff(&p, &n, j);
        println!("ISB joint {j}: RMS(natural − projection) = {d:.2e} N·m");
        // On the benchmark's published 10-digit coordinates (all.kin) the two formulations
        // agree to ~0.008 N·m at the hip. (On the converted running.trc, mm with 6 decimals, the
        // 1 nm rounding twice differentiated at 10 kHz makes it ~0.08: the natural formulation's
        // rigid kinematics drop the noise along each segment, the projection keeps it.)
        assert!(d < 0.05, "joint {j}: {d}");
    }
    // stance (heel strike at row 3001): large extensor loads at the knee, finite everywhere
    assert!(p.loads.iter().all(|l| l.torque.iter().all(|t| t.is_finite())));
    let knee_peak = p.loads.iter().map(|l| l.torque[1].abs()).fold(0.0, f64::max);
    assert!(knee_peak > 50.0 && knee_peak < 1000.0, "knee peak {knee_peak}");
}

#[test]
fn winter_walk_runs_with_both_formulations_and_they_are_close() {
    if !data_present("winter-gait/walk.trc") {
        return;
    }
    let p = run("winter", "projection");
    let n = run("winter", "natural");
    assert_eq!(p.time.len(), 106);
    // the foot is on the plate for frames 28..69 (1-based)
    assert!(p.contact[30] && !p.contact[10] && !p.contact[80]);
    for j in 0..3 {
        let d = rms_diff(&p, &n, j);
        println!("Winter joint {j}: RMS(natural − projection) = {d:.3} N·m");
        // the natural formulation runs on landmarks moved to constant lengths (knee–ankle
        // varies by 4 cm in this trial), so the two differ by a few N·m at most
        assert!(d < 5.0, "joint {j}: {d}");
    }
    // swing (no ground load): small moments; stance: a substantial knee and ankle moment
    let peak = |j: usize, r: std::ops::Range<usize>| r.map(|f| p.loads[f].torque[j].abs()).fold(0.0, f64::max);
    assert!(peak(2, 75..95) < 10.0, "ankle in swing {}", peak(2, 75..95));
    assert!(peak(2, 30..68) > 60.0, "ankle in stance {}", peak(2, 30..68));
}

#[test]
fn bad_inputs_give_clear_errors_and_write_nothing() {
    if !data_present("winter-gait/walk.trc") {
        return;
    }
    let path = repo().join("examples/winter/study.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let out = tempfile::tempdir().unwrap();
    let try_text = |t: String| {
        let s = Study::from_str(&t, &path).unwrap();
        let e = runner::run(&s, &path, &out.path().join("run"), None).unwrap_err();
        assert_eq!(std::fs::read_dir(out.path()).unwrap().count(), 0, "nothing may be written on error");
        format!("{e:#}")
    };
    let e = try_text(text.replace("toe = \"mt5\"", "toe = \"mt6\""));
    assert!(e.contains("mt6") && e.contains("mt5") && e.contains("heel"), "{e}");
    let e = try_text(text.replace("segment = \"foot\"", "segment = \"toes\""));
    assert!(e.contains("toes") && e.contains("shank"), "{e}");
    let e = try_text(text.replace("[inverse_dynamics]", "[time]\nstart = 5.0\n[inverse_dynamics]"));
    assert!(e.contains("no frame"), "{e}");
}

/// A `[time]` window selects results, it does not change them: the leg is filtered and
/// differentiated over the window and the complete frames around it, so that inside the window
/// the moments equal the whole trial's (they differed by up to 21 N·m at the window's edge when
/// only the window was filtered); the ground reaction likewise.
#[test]
fn winter_time_window_gives_the_whole_trials_results() {
    if !data_present("winter-gait/walk.trc") {
        return;
    }
    let path = repo().join("examples/winter/study.toml");
    for formulation in ["natural", "projection"] {
        let mut s = Study::load(&path).unwrap();
        s.inverse_dynamics.get_or_insert_with(Default::default).formulation = formulation.into();
        let whole = analyse_leg_study(&s, &path).unwrap();
        s.time = Some(toml::from_str("start = 0.3\nend = 1.0").unwrap());
        let win = analyse_leg_study(&s, &path).unwrap();
        let (w, r) = (&whole.result, &win.result);
        assert!((r.time[0] - 0.3).abs() < 0.015 && (r.time[r.time.len() - 1] - 1.0).abs() < 0.015, "{:?}", (r.time[0], r.time.last()));
        let k0 = w.time.iter().position(|&t| t == r.time[0]).unwrap();
        assert_eq!(r.time[..], w.time[k0..k0 + r.time.len()]);
        let mut worst: f64 = 0.0;
        for (f, l) in r.loads.iter().enumerate() {
            for j in 0..l.torque.len() {
                worst = worst.max((l.torque[j] - w.loads[k0 + f].torque[j]).abs());
            }
        }
        assert!(worst < 1e-9, "{formulation}: window vs whole trial {worst:e} N·m");
        let (gw, gr) = (whole.ground.as_ref().unwrap(), win.ground.as_ref().unwrap());
        assert_eq!(gr.force[..], gw.force[k0..k0 + r.time.len()]);
        assert_eq!(win.facts["markers"]["time_window"]["padding_frames"][1].as_u64().unwrap() as usize, w.time.len() - k0 - r.time.len());
    }
}
