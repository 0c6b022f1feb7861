//! Runs both spatial (seed-002, body44) example studies through `myodyn spatial`'s library entry
//! point and checks the outputs: tables present, summary.json with constant segment lengths.
use std::path::Path;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");
const EXAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples");

fn run_example(name: &str) {
    let data = Path::new(DATA);
    if !data.exists() {
        println!("SKIPPED (data absent): {}", data.display());
        return;
    }
    let study = Path::new(EXAMPLES).join(name).join("study.toml");
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let s = myodyn_analysis::study::Study::load(&study).unwrap();
    let r = myodyn_analysis::runner::run(&s, &study, &out, None).unwrap_or_else(|e| panic!("{name}: {e:#}"));
    println!("{}", r.report);
    for f in [
        "joint_moments.csv",
        "joint_moments_per_kg.csv",
        "joint_reactions.csv",
        "joint_angles.csv",
        "summary.json",
    ] {
        assert!(out.join(f).is_file(), "{name}: {f} missing");
    }
    let moments = std::fs::read_to_string(out.join("joint_moments.csv")).unwrap();
    let header = moments.lines().next().unwrap();
    assert!(
        header.starts_with("time,") && header.contains("knee"),
        "{name}: header {header}"
    );
    assert!(moments.lines().count() > 10, "{name}: too few rows");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let v = &summary["segment_length_variation_m"];
    let (before, after) = (v["before"].as_f64().unwrap(), v["after"].as_f64().unwrap());
    println!("{name}: segment length variation before {before:.4e} m, after {after:.3e} m");
    assert!(after < 1e-9, "{name}: after = {after}");
    assert!(
        before > 1e-3,
        "{name}: markers should not be rigid: before = {before}"
    );
    // report.html with the 3D stick figure of the consistent landmarks
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let data = &html[html.find("id=\"report-data\"").expect("report data")..];
    assert!(data.contains("\"dims\":3") && data.contains("\"RKJC\"") && data.contains("\"LAJC\""), "{name}: no 3D stick figure in report.html");
    // no staging folder left behind
    let left: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(".myodyn"))
        .collect();
    assert!(
        left.is_empty(),
        "{name}: staging folder left in {}",
        out.display()
    );
}

#[test]
fn body44_jump_example_runs() {
    run_example("body44_jump");
}

#[test]
fn body44_walk_example_runs() {
    run_example("body44_walk");
}

fn run_study(study: &Path, out: &Path) -> myodyn_analysis::Result<myodyn_analysis::runner::RunOutcome> {
    let s = myodyn_analysis::study::Study::load(study)?;
    myodyn_analysis::runner::run(&s, study, out, None)
}

#[test]
fn unknown_key_is_an_error_naming_it_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let study = tmp.path().join("study.toml");
    std::fs::write(
        &study,
        "[model]\nbuiltin = \"body44\"\nfoo_bar = 1\n[markers]\nfile = \"x.c3d\"\n[forces]\nfile = \"x.c3d\"\nplate_right_foot = 2\nplate_left_foot = 1\n",
    )
    .unwrap();
    let out = tmp.path().join("out");
    let e = run_study(&study, &out).unwrap_err();
    assert!(format!("{e:#}").contains("foo_bar"), "{e:#}");
    assert!(!out.exists());
}

#[test]
fn failing_run_leaves_output_folder_untouched() {
    let tmp = tempfile::tempdir().unwrap();
    let study = tmp.path().join("study.toml");
    std::fs::write(
        &study,
        "[model]\nbuiltin = \"body44\"\n[markers]\nfile = \"missing.c3d\"\n[forces]\nfile = \"missing.c3d\"\nplate_right_foot = 2\nplate_left_foot = 1\n",
    )
    .unwrap();
    let out = tmp.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("keep.txt"), "x").unwrap();
    let e = run_study(&study, &out).unwrap_err();
    assert!(format!("{e:#}").contains("missing.c3d"), "{e:#}");
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, vec!["keep.txt".to_string()]);
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 2, "no staging folder left beside the output");
}

/// The planar body12 and 3D body44 studies of one jump report the same body mass and the same
/// phases: both come from the one trial stage (`jump::trial_jump`).
#[test]
fn body12_and_body44_of_one_jump_share_mass_and_phases() {
    if !Path::new(DATA).exists() {
        println!("SKIPPED (data absent): {DATA}");
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let mut summaries = Vec::new();
    for name in ["jump", "body44_jump"] {
        let study = Path::new(EXAMPLES).join(name).join("study.toml");
        let out = tmp.path().join(name);
        run_study(&study, &out).unwrap();
        let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        summaries.push(s);
    }
    let (a, b) = (&summaries[0], &summaries[1]);
    assert_eq!(a["body_mass_kg"], b["body_mass_kg"]);
    assert_eq!(a["body_mass_source"], b["body_mass_source"]);
    let m = a["body_mass_kg"].as_f64().unwrap();
    assert!((m - 62.88).abs() < 0.01, "{m}");
    assert_eq!(a["phases"], b["phases"]);
    let ph = a["phases"].as_array().unwrap();
    assert_eq!(ph.iter().map(|p| p["kind"].as_str().unwrap()).collect::<Vec<_>>(), ["support", "flight", "support"]);
    for s in &summaries {
        assert!(s["warnings"].as_array().unwrap().iter().any(|w| w.as_str().unwrap().contains("right foot markers")), "{}", s["warnings"]);
    }
}

/// An example's study path and study, or None (said) when its data are absent.
fn example_study(name: &str) -> Option<(std::path::PathBuf, myodyn_analysis::study::Study)> {
    let study = Path::new(EXAMPLES).join(name).join("study.toml");
    let s = myodyn_analysis::study::Study::load(&study).unwrap();
    if let Some(p) = s.input_files().iter().find(|p| !p.exists()) {
        println!("SKIPPED (data absent): {}", p.display());
        return None;
    }
    Some((study, s))
}

/// `[output] plots = false` turns the body44 jump's SVG plots off (they were written regardless).
#[test]
fn body44_jump_without_plots_writes_no_svg() {
    let Some((study, _)) = example_study("body44_jump") else { return };
    let text = std::fs::read_to_string(&study).unwrap() + "\n[output]\nplots = false\n";
    let s = myodyn_analysis::study::Study::from_str(&text, &study).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let r = myodyn_analysis::runner::run(&s, &study, &out, None).unwrap();
    let svgs: Vec<_> = r.files.iter().filter(|f| f.extension().is_some_and(|e| e == "svg")).collect();
    assert!(svgs.is_empty(), "{svgs:?}");
    assert!(std::fs::read_dir(&out).unwrap().all(|e| !e.unwrap().file_name().to_string_lossy().ends_with(".svg")));
    assert!(out.join("joint_moments.csv").exists());
}

/// A `[subject] mass_kg` that the plates contradict (70 kg against their 62.9 ± 0.2 kg) is
/// used, and said; the estimated mass raises nothing.
#[test]
fn jump_study_mass_against_the_plates_is_said() {
    let Some((study, s)) = example_study("jump") else { return };
    let tmp = tempfile::tempdir().unwrap();
    let r = myodyn_analysis::runner::run(&s, &study, &tmp.path().join("a"), None).unwrap();
    assert!(!r.warnings.iter().any(|w| w.starts_with("body mass")), "{:?}", r.warnings);
    let text = std::fs::read_to_string(&study).unwrap().replace("# mass_kg = 70.0", "mass_kg = 70.0");
    assert!(text.contains("\nmass_kg = 70.0"));
    let s = myodyn_analysis::study::Study::from_str(&text, &study).unwrap();
    let r = myodyn_analysis::runner::run(&s, &study, &tmp.path().join("b"), None).unwrap();
    assert_eq!(r.body_mass.as_ref().unwrap().0, 70.0);
    assert!(r.warnings.iter().any(|w| w.starts_with("body mass: [subject] mass_kg = 70 kg") && w.contains("62.")), "{:?}", r.warnings);
}
