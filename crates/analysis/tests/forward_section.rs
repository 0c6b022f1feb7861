//! The [forward] stage: round trips and its study section. Unit tests of src/forward.rs once; here because the library's
//! own test harness is off (it would compile the crate a second time: docs/BUILD.md).

use myodyn_analysis::forward::*;
use std::path::Path;
use myodyn_analysis::planar::{analyse, Formulation as IdFormulation, Processing};

#[test]
fn demo_round_trip_exact_and_numerical() {
    let model = myodyn_analysis::demo::demo_model().unwrap();
    let trial = myodyn_analysis::demo::demo_trial(&model);
    let exact = myodyn_analysis::demo::exact_loads(&model, &trial.time).unwrap();
    let mut spec = myodyn_model::builtin::leg3_spec();
    for (seg, l) in spec.segments.iter_mut().zip(myodyn_analysis::demo::DEMO_LENGTHS) {
        seg.length = Some(l);
    }
    let proc_ = Processing { marker_cutoff_hz: None, order: 2, scheme: myodyn_signal::DiffScheme::Central5 };
    let r = analyse(&spec, myodyn_analysis::demo::DEMO_MASS, &trial, None, IdFormulation::Projection, &proc_).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let text = demo_round_trip(&model, &trial, &exact, std::slice::from_ref(&r), dir.path()).unwrap();
    println!("{text}");
    let d: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("forward_exact/forward_drift.json")).unwrap()).unwrap();
    let fin = d["final_landmark_drift_m"]["overall"].as_f64().unwrap();
    assert!(fin <= 1e-4, "exact round trip final drift {fin} m");
    assert!(d["steps"].as_u64().unwrap() > 10 && d["rhs_evaluations"].as_u64().unwrap() > 60);
    assert!(d["max_constraint_violation"].as_f64().unwrap() < 1e-9);
    assert!(dir.path().join("forward_projection/forward_hip.svg").exists());
    let csv = std::fs::read_to_string(dir.path().join("forward_exact/forward_trajectory.csv")).unwrap();
    assert!(csv.lines().next().unwrap().contains("hip_x") && csv.lines().count() == trial.time.len() + 1);
}

#[test]
fn section_errors_name_the_key() {
    let s = ForwardSection { drive: "muscles".into(), ..Default::default() };
    assert!(s.validate().unwrap_err().to_string().contains("drive = \"muscles\""));
    let s = ForwardSection { rtol: 0.0, ..Default::default() };
    assert!(s.validate().unwrap_err().to_string().contains("rtol"));
}

#[test]
fn winter_swing_round_trip() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let data = repo.join("../shared/data/winter-gait/walk.trc");
    if !data.exists() {
        println!("SKIPPED (data absent): {}", data.display());
        return;
    }
    let path = repo.join("examples/winter/study.toml");
    for (id, fwd) in [("natural", "natural"), ("projection", "projection")] {
        let mut study = myodyn_analysis::study::Study::load(&path).unwrap();
        study.inverse_dynamics.get_or_insert_with(Default::default).formulation = id.into();
        study.output = Some(myodyn_analysis::study::OutputSection { clinical: None, plots: Some(false), muscle_analysis: None, report: None, normal_band: None });
        // right toe-off at frame 70 to heel contact at frame 97 (69.9 Hz, frame 1 at t = 0)
        let rate = 69.9;
        study.forward = Some(ForwardSection { start: Some(69.0 / rate), end: Some(96.0 / rate), formulation: fwd.into(), ..Default::default() });
        let dir = tempfile::tempdir().unwrap();
        let files = myodyn_analysis::runner::run(&study, &path, dir.path(), None).unwrap().files;
        assert!(files.iter().any(|f| f.ends_with("forward_drift.json")));
        let d: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("forward_drift.json")).unwrap()).unwrap();
        let f = &d["final_landmark_drift_m"];
        println!(
            "Winter swing (frames 70–97, {:.3}–{:.3} s), ID {id}, forward {fwd}, free hip: final drift hip {:.1} mm, knee {:.1} mm, ankle {:.1} mm, toe {:.1} mm; initial offset max {:.2} mm; {} steps, {} rhs",
            d["start_s"].as_f64().unwrap(),
            d["end_s"].as_f64().unwrap(),
            1e3 * f["hip"].as_f64().unwrap(),
            1e3 * f["knee"].as_f64().unwrap(),
            1e3 * f["ankle"].as_f64().unwrap(),
            1e3 * f["toe"].as_f64().unwrap(),
            1e3 * d["initial_landmark_offset_m"]["overall"].as_f64().unwrap(),
            d["steps"],
            d["rhs_evaluations"]
        );
        assert_eq!(d["frames"].as_u64().unwrap(), 28);
        // a real round trip on filtered, numerically differentiated data: centimetres, not metres
        let overall = f["overall"].as_f64().unwrap();
        assert!(overall.is_finite() && overall < 0.10, "{overall}");
    }
}

mod study_section {
    const STUDY: &str = r#"
    [subject]
    mass_kg = 56.7
    [model]
    builtin = "leg3"
    [markers]
    file = "walk.trc"
    landmarks = { hip = "hip", knee = "knee", ankle = "ankle", toe = "mt5" }
    [forward]
    drive = "inverse"
    formulation = "projection"
    rtol = 1e-7
    start = 0.987
    "#;
    #[test]
    fn forward_section_parses_and_rejects_unknown_keys() {
        let s = myodyn_analysis::study::Study::from_str(STUDY, std::path::Path::new("/d/s.toml")).unwrap();
        let f = s.forward.unwrap();
        assert_eq!((f.formulation.as_str(), f.rtol, f.atol, f.start, f.root.as_str()), ("projection", 1e-7, 1e-10, Some(0.987), "free"));
        let e = myodyn_analysis::study::Study::from_str(&STUDY.replace("rtol = 1e-7", "rtoll = 1e-7"), std::path::Path::new("s.toml")).unwrap_err();
        assert!(e.to_string().contains("rtoll"), "{e}");
        let e = myodyn_analysis::study::Study::from_str(&STUDY.replace("\"projection\"", "\"lagrange\""), std::path::Path::new("s.toml")).unwrap_err();
        assert!(e.to_string().contains("[forward] formulation = \"lagrange\""), "{e}");
    }
}

/// `demo --out`: a new folder, or its own previous output (replaced); never a file or a folder
/// with other files in it (it wrote into any folder).
#[test]
fn demo_output_folder_is_protected() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("demo");
    myodyn_analysis::demo::run(&out).unwrap();
    myodyn_analysis::demo::run(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let e = myodyn_analysis::demo::run(&out).unwrap_err().to_string();
    assert!(e.contains("notes.txt") && e.contains("not a previous demo"), "{e}");
    assert_eq!(std::fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");
    let file = tmp.path().join("afile");
    std::fs::write(&file, "x").unwrap();
    let e = myodyn_analysis::demo::run(&file).unwrap_err().to_string();
    assert!(e.contains("afile") && e.contains("not a folder"), "{e}");
}
