//! The study schema: documented keys, errors, old spellings. Unit tests of src/study.rs once; here because the library's
//! own test harness is off (it would compile the crate a second time: docs/BUILD.md).

use myodyn_analysis::study::*;
use std::path::{Path, PathBuf};
const BASE: &str = r#"
[subject]
mass_kg = 56.7
[model]
builtin = "leg3"
[model.segments.thigh]
mass = 5.67
[markers]
file = "walk.trc"
landmarks = { hip = "hip", knee = "knee", ankle = "ankle", toe = "mt5" }
cutoff_hz = 6.0
[forces]
file = "walk_grf.mot"
segment = "foot"
cutoff_hz = "none"
[inverse_dynamics]
formulation = "natural"
"#;
#[test]
fn parses_the_documented_keys_and_resolves_paths() {
    let s = Study::from_str(BASE, Path::new("/data/study.toml")).unwrap();
    assert_eq!(s.markers.file, PathBuf::from("/data/walk.trc"));
    assert_eq!(s.markers.cutoff_hz, Cutoff::Hz(6.0));
    assert_eq!(s.forces.as_ref().unwrap().cutoff_hz, Some(Cutoff::None));
    assert_eq!(s.family, Family::Leg3);
    assert_eq!(s.threshold_n(), DEFAULT_THRESHOLD_N);
    assert_eq!(s.model.segments["thigh"].mass, Some(5.67));
}
#[test]
fn unknown_keys_and_bad_values_are_errors() {
    let e = Study::from_str(&BASE.replace("order = 2", "").replace("cutoff_hz = 6.0", "cutof_hz = 6.0"), Path::new("s.toml")).unwrap_err();
    assert!(e.to_string().contains("cutof_hz"), "{e}");
    let e = Study::from_str(&BASE.replace("\"natural\"", "\"lagrange\""), Path::new("s.toml")).unwrap_err();
    assert!(e.to_string().contains("lagrange"), "{e}");
    let e = Study::from_str(&BASE.replace("cutoff_hz = 6.0", "cutoff_hz = \"auto\""), Path::new("s.toml")).unwrap_err();
    assert!(e.to_string().contains("auto"), "{e}");
}
#[test]
fn old_spellings_name_the_new_key() {
    let p = Path::new("s.toml");
    for (old, new) in [
        (BASE.replace("mass_kg = 56.7", "mass = 56.7"), "[subject] mass_kg"),
        (BASE.replace("cutoff_hz = 6.0", "cutoff_hz = 6.0\nplane = \"xz\""), "[lab] vertical"),
        (BASE.replace("segment = \"foot\"", "segment = \"foot\"\ncontact_threshold_n = 10"), "[forces] threshold_n"),
        (format!("{BASE}[jump]\nfile = \"j.c3d\"\n"), "[markers] file and [forces] file"),
        (format!("{BASE}[processing]\ncutoff_hz = 8\n"), "[markers] cutoff_hz"),
        (BASE.replace("builtin = \"leg3\"", "builtin = \"leg3\"\nmass_kg = 3"), "[subject] mass_kg"),
    ] {
        let e = Study::from_str(&old, p).unwrap_err();
        assert_eq!(e.kind, myodyn_analysis::ErrorKind::Study);
        assert!(e.to_string().contains("old spelling") && e.to_string().contains(new), "{e}");
    }
}
#[test]
fn keys_that_do_not_apply_to_the_model_are_errors() {
    let p = Path::new("s.toml");
    let jump = "[model]\nbuiltin = \"body12\"\n[markers]\nfile = \"j.c3d\"\n[forces]\nfile = \"j.c3d\"\n";
    let s = Study::from_str(jump, p).unwrap();
    assert_eq!(s.family, Family::Body12);
    for (extra, needle) in [
        ("[forward]\n", "[forward]"),
        ("[coordinates]\nfile = \"a.mot\"\n", "[coordinates]"),
        ("[output]\nclinical = true\n", "[output] clinical"),
        ("[time]\nstart = 1.0\n", "[time]"),
    ] {
        let e = Study::from_str(&format!("{jump}{extra}"), p).unwrap_err().to_string();
        assert!(e.contains(needle) && e.contains("does not apply"), "{extra}: {e}");
    }
    let e = Study::from_str(&jump.replace("file = \"j.c3d\"\n[forces]\nfile = \"j.c3d\"", "file = \"j.c3d\"\n[forces]\nfile = \"k.c3d\""), p).unwrap_err().to_string();
    assert!(e.contains("same file"), "{e}");
    let e = Study::from_str(&jump.replace("body12", "body44"), p).unwrap_err().to_string();
    assert!(e.contains("plate_right_foot"), "{e}");
    let e = Study::from_str(&format!("{BASE}[contact]\nheel_rise_m = 0.02\n"), p).unwrap_err().to_string();
    assert!(e.contains("[contact]") && e.contains("leg3"), "{e}");
    let e = Study::from_str(&BASE.replace("cutoff_hz = 6.0", "cutoff_hz = -1.0"), p).unwrap_err().to_string();
    assert!(e.contains("cutoff_hz"), "{e}");
    let e = Study::from_str(&BASE.replace("segment = \"foot\"", "segment = \"foot\"\nthreshold_n = -5"), p).unwrap_err().to_string();
    assert!(e.contains("threshold_n"), "{e}");
}
#[test]
fn events_and_report_keys() {
    let p = Path::new("s.toml");
    let s = Study::from_str(&format!("{BASE}[events]\nsource = \"kinematics\"\npelvis = [\"hip\"]\nheel = \"heel\"\n[output]\nreport = false\n"), p).unwrap();
    assert_eq!(s.event_source(), myodyn_gait::events::SourceChoice::Kinematics);
    assert!(!s.report());
    assert!(Study::from_str(BASE, p).unwrap().report());
    let e = Study::from_str(&format!("{BASE}[events]\nsource = \"force\"\n"), p).unwrap_err().to_string();
    assert!(e.contains("[events] source") && e.contains("kinematics"), "{e}");
    let e = Study::from_str(&format!("{BASE}[events]\npelvis = []\n"), p).unwrap_err().to_string();
    assert!(e.contains("[events] pelvis"), "{e}");
    let e = Study::from_str(&format!("{BASE}[output]\nreport = false\nnormal_band = \"n.csv\"\n"), p).unwrap_err().to_string();
    assert!(e.contains("normal_band") && e.contains("report = false"), "{e}");
    let jump = "[model]\nbuiltin = \"body12\"\n[markers]\nfile = \"j.c3d\"\n[forces]\nfile = \"j.c3d\"\n";
    let e = Study::from_str(&format!("{jump}[events]\nsource = \"c3d\"\n"), p).unwrap_err().to_string();
    assert!(e.contains("[events]") && e.contains("no gait cycles"), "{e}");
    // a normal band path is relative to the study file
    let s = Study::from_str(&format!("{BASE}[output]\nnormal_band = \"n.csv\"\n"), Path::new("/data/study.toml")).unwrap();
    assert_eq!(s.output.unwrap().normal_band.unwrap(), PathBuf::from("/data/n.csv"));
}

/// The files a ScaleTool setup names (the static trial, the marker set) are inputs of the study:
/// provenance hashes them, so a batch does not reuse a trial's results after they change.
#[test]
fn a_scale_setups_own_files_are_inputs() {
    let study = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/opensim_rajagopal/study_scale.toml");
    let s = Study::load(&study).unwrap();
    let setup_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/opensim-models/Pipelines/Rajagopal/Scale");
    if !setup_dir.join("scale_setup_walk_scaleOnly.xml").exists() {
        println!("SKIPPED (data absent): {}", setup_dir.display());
        return;
    }
    let names: Vec<String> = s.input_files().iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    for f in ["scale_setup_walk_scaleOnly.xml", "static_walk_1.trc", "markerset_walk_preScale.xml", "Rajagopal2016.osim"] {
        assert_eq!(names.iter().filter(|n| *n == f).count(), 1, "{f} once in {names:?}");
    }
    // the study's own static trial replaces the setup's
    let text = std::fs::read_to_string(&study).unwrap().replace("[scale]\n", "[scale]\nstatic = \"../../../shared/data/opensim-models/Pipelines/Rajagopal/ExpData/motion_capture_walk.trc\"\n");
    let s = Study::from_str(&text, &study).unwrap();
    let names: Vec<String> = s.input_files().iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert!(!names.iter().any(|n| n == "static_walk_1.trc"), "{names:?}");
}

/// `[subject] height_m` is refused where nothing uses it (leg3: the segment lengths come from
/// the markers), as every key that does not apply.
#[test]
fn height_is_refused_where_unused() {
    let text = BASE.replace("mass_kg = 56.7\n", "mass_kg = 56.7\nheight_m = 1.7\n");
    let e = Study::from_str(&text, Path::new("/data/study.toml")).unwrap_err().to_string();
    assert!(e.contains("height_m") && e.contains("does not apply"), "{e}");
}

/// `[muscles] exponent` is the activation criterion's; with another criterion it is refused
/// (cubic-stress ran with it ignored).
#[test]
fn exponent_applies_to_the_activation_criterion_only() {
    let with = |c: &str, e: &str| BASE.to_string() + &format!("[muscles]\nset = \"leg9\"\ncriterion = \"{c}\"\n{e}");
    let p = Path::new("/data/study.toml");
    let e = Study::from_str(&with("cubic-stress", "exponent = 5\n"), p).unwrap_err().to_string();
    assert!(e.contains("exponent = 5") && e.contains("activation"), "{e}");
    Study::from_str(&with("activation", "exponent = 5\n"), p).unwrap();
    Study::from_str(&with("cubic-stress", ""), p).unwrap();
}

/// An OpenSim study given a C3D as its marker file is told to convert it (it was read as a TRC
/// and the error quoted the file's binary bytes).
#[test]
fn an_osim_study_with_a_c3d_marker_file_is_told_to_convert_it() {
    let text = "[model]\nosim = \"m.osim\"\n[markers]\nfile = \"walk.c3d\"\n";
    let e = Study::from_str(text, Path::new("/data/study.toml")).unwrap_err().to_string();
    assert!(e.contains("walk.c3d") && e.contains("myodyn convert") && e.contains(".trc"), "{e}");
}
