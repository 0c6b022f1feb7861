//! `[scale]` in an OpenSim study: the Gait2354 pipeline of ../shared/data/opensim-models from
//! the generic model — scaling (setup file or keys), IK of the walk, ID — in one run; the key
//! errors. OpenSim's own numbers for the same scaling: crates/osim/tests/scale_opensim.rs.
use myodyn_analysis::study::Study;
use std::path::{Path, PathBuf};

fn pipeline() -> Option<(PathBuf, PathBuf)> {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/opensim-models");
    let p = d.join("Pipelines/Gait2354_Simbody");
    if !p.exists() {
        println!("SKIPPED (data absent): {}", p.display());
        return None;
    }
    Some((d.join("Models/Gait2354_Simbody/gait2354_simbody.osim"), p))
}

fn run(dir: &Path, text: &str) -> myodyn_analysis::Result<(PathBuf, serde_json::Value)> {
    let study = dir.join("study.toml");
    std::fs::write(&study, text).unwrap();
    let s = Study::load(&study)?;
    let out = dir.join("out");
    let _ = std::fs::remove_dir_all(&out);
    myodyn_analysis::runner::run(&s, &study, &out, None)?;
    let summary = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    Ok((out, summary))
}

/// `body,x,y,z` rows of scale_factors.csv.
fn factors(out: &Path) -> std::collections::BTreeMap<String, [f64; 3]> {
    let t = std::fs::read_to_string(out.join("scale_factors.csv")).unwrap();
    t.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            (v[0].to_string(), [v[1].parse().unwrap(), v[2].parse().unwrap(), v[3].parse().unwrap()])
        })
        .collect()
}

fn golden_measurement(name: &str) -> f64 {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../osim/tests/golden/osim_scale_gait2354.json");
    let g: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    g["measurements"][name]["factor"].as_f64().unwrap()
}

#[test]
fn gait2354_from_the_generic_model_scale_setup_then_ik_and_id() {
    let Some((model, p)) = pipeline() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let head = format!(
        "[model]\nosim = \"{}\"\n[markers]\nfile = \"{}\"\nik_tasks = \"{}\"\n[forces]\nfile = \"{}\"\nloads = \"{}\"\n[time]\nstart = 0.5\nend = 1.0\n",
        model.display(),
        p.join("subject01_walk1.trc").display(),
        p.join("subject01_Setup_IK.xml").display(),
        p.join("subject01_walk1_grf.mot").display(),
        p.join("subject01_walk1_grf.xml").display()
    );
    let (out, s) = run(tmp.path(), &format!("{head}[scale]\nsetup = \"{}\"\n", p.join("subject01_Setup_Scale.xml").display())).unwrap();
    let f = factors(&out);
    // measurements, then manualScale (femur 1.14724 from the ScaleSet replaces the measurement).
    assert_eq!(f["femur_r"], [1.14724; 3]);
    let pelvis = golden_measurement("pelvis");
    assert!(f["pelvis"].iter().all(|&x| (x - pelvis).abs() < 1e-12 * pelvis), "{:?} vs OpenSim {pelvis}", f["pelvis"]);
    let sc = &s["scale"];
    assert!((sc["mass_kg"]["scaled"].as_f64().unwrap() - 72.6).abs() < 1e-9);
    assert_eq!(sc["muscles_rescaled"].as_u64().unwrap(), 54);
    assert!(sc["marker_placement"]["moved"].as_array().unwrap().len() > 10);
    for file in ["scaled_markers.csv", "scaled_bodies.csv", "scaled_muscles.csv", "static_pose.csv", "ik.csv", "joint_moments.csv"] {
        assert!(out.join(file).exists(), "{file}");
    }
    assert_eq!(s["frames"].as_u64().unwrap(), 31);

    // The same measurement from study keys alone gives the same factor.
    // (the setup's pelvis measurement: the one pair R.ASIS–L.ASIS, axes X Y Z)
    let pairs = "[[\"R.ASIS\", \"L.ASIS\"]]";
    let keys = format!(
        "{head}[scale]\nstatic = \"{}\"\nmarker_set = \"{}\"\nmass_kg = 72.6\ntime_range = [1.0, 2.0]\npreserve_mass_distribution = true\nik_tasks = \"{}\"\n[[scale.measurements]]\nname = \"pelvis\"\npairs = {pairs}\nbodies = [\"pelvis\"]\n",
        p.join("subject01_static.trc").display(),
        p.join("gait2354_Scale_MarkerSet.xml").display(),
        p.join("subject01_Setup_Scale.xml").display()
    );
    let (out2, s2) = run(tmp.path(), &keys).unwrap();
    let f2 = factors(&out2);
    let m = &s2["scale"]["measurements"][0];
    println!("keys: pelvis factor {} (setup route {})", f2["pelvis"][0], f["pelvis"][0]);
    assert_eq!(m["pairs"].as_array().unwrap().len(), 1);
    assert!(s2["scale"]["marker_placement"]["moved"].as_array().unwrap().len() > 10);
    assert_eq!(f2["femur_r"], [1.0; 3]);
    assert!((s2["scale"]["mass_kg"]["scaled"].as_f64().unwrap() - 72.6).abs() < 1e-9);
    assert!(f2["pelvis"].iter().all(|&x| (x - pelvis).abs() < 1e-12 * pelvis), "{:?} vs OpenSim {pelvis}", f2["pelvis"]);
}

#[test]
fn scale_key_errors_are_clear() {
    let tmp = tempfile::tempdir().unwrap();
    let e = run(tmp.path(), "[model]\nbuiltin = \"leg3\"\n[scale]\nstatic = \"s.trc\"\n").unwrap_err().to_string();
    assert!(e.contains("[scale] does not apply"), "{e}");
    let Some((model, p)) = pipeline() else { return };
    let base = format!("[model]\nosim = \"{}\"\n[coordinates]\nfile = \"{}\"\n", model.display(), p.join("subject01_walk1_ik.mot").display());
    let e = run(tmp.path(), &format!("{base}[scale]\nmass_kg = 70\n")).unwrap_err().to_string();
    assert!(e.contains("[scale] needs setup") && e.contains("static"), "{e}");
    let e = run(tmp.path(), &format!("{base}[scale]\nstatic = \"{}\"\nmass_kg = -3\n", p.join("subject01_static.trc").display())).unwrap_err().to_string();
    assert!(e.contains("mass_kg = -3"), "{e}");
    let e = run(tmp.path(), &format!("{base}[scale]\nstatic = \"{}\"\nscaling_order = [\"measure\"]\n", p.join("subject01_static.trc").display())).unwrap_err().to_string();
    assert!(e.contains("'measure'") && e.contains("manualScale"), "{e}");
    let e = run(tmp.path(), &format!("{base}[scale]\nstatic = \"{}\"\n[[scale.measurements]]\nname = \"x\"\npairs = [[\"R.ASIS\", \"NOPE\"]]\nbodies = [\"pelvis\"]\naxes = \"Q\"\n", p.join("subject01_static.trc").display())).unwrap_err().to_string();
    assert!(e.contains("axes = \"Q\""), "{e}");
    let ms = p.join("gait2354_Scale_MarkerSet.xml").display().to_string();
    // A measurement naming a marker the model lacks: an error naming the measurement and the
    // marker (OpenSim warns and leaves the pelvis unscaled).
    let e = run(tmp.path(), &format!("{base}[scale]\nstatic = \"{}\"\nmarker_set = \"{ms}\"\n[[scale.measurements]]\nname = \"pelvis\"\npairs = [[\"R.ASIS\", \"NOPE\"]]\nbodies = [\"pelvis\"]\n", p.join("subject01_static.trc").display())).unwrap_err().to_string();
    assert!(e.contains("measurement 'pelvis'") && e.contains("marker 'NOPE' is not in the model"), "{e}");
    // …or that the static trial lacks (the walking trial has no knee markers).
    let e = run(tmp.path(), &format!("{base}[scale]\nstatic = \"{}\"\nmarker_set = \"{ms}\"\n[[scale.measurements]]\nname = \"shank\"\npairs = [[\"R.Knee.Lat\", \"R.Heel\"]]\nbodies = [\"tibia_r\"]\n", p.join("subject01_walk1.trc").display())).unwrap_err().to_string();
    assert!(e.contains("measurement 'shank'") && e.contains("marker 'R.Knee.Lat' is not in the static trial") && e.contains("subject01_walk1.trc"), "{e}");
    // A setup whose <mass> is zero (-1 is OpenSim's "not given").
    let xml = tmp.path().join("bad_mass.xml");
    std::fs::write(&xml, "<OpenSimDocument Version=\"40000\">\n<ScaleTool name=\"s\">\n<mass>0</mass>\n</ScaleTool>\n</OpenSimDocument>\n").unwrap();
    let e = run(tmp.path(), &format!("{base}[scale]\nsetup = \"{}\"\nstatic = \"{}\"\n", xml.display(), p.join("subject01_static.trc").display())).unwrap_err().to_string();
    assert!(e.contains("bad_mass.xml:3: <mass>") && e.contains("0: expected the subject's mass"), "{e}");
    // A static trial that does not exist.
    let e = run(tmp.path(), &format!("{base}[scale]\nstatic = \"{}\"\n", p.join("no_such_static.trc").display())).unwrap_err().to_string();
    assert!(e.contains("no_such_static.trc"), "{e}");
}

/// The judged route on Rajagopal 2016: generic model + static trial + walking trial → scale →
/// IK → ID → SO → JR in one run (the example study examples/opensim_rajagopal/study_scale.toml
/// on a short window).
#[test]
fn rajagopal_generic_model_to_joint_reactions_in_one_run() {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/opensim-models");
    let p = d.join("Pipelines/Rajagopal");
    if !p.exists() {
        println!("SKIPPED (data absent): {}", p.display());
        return;
    }
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/opensim_rajagopal/study_scale.toml");
    let text = std::fs::read_to_string(&example).unwrap();
    // The example's relative paths, anchored at its folder; a 0.1 s window.
    let dir = example.parent().unwrap().canonicalize().unwrap();
    let text = text.replace("\"../../../shared", &format!("\"{}/../../../shared", dir.display()));
    let text = text.replace("start = 0.45", "start = 0.6").replace("end = 1.8", "end = 0.7");
    let tmp = tempfile::tempdir().unwrap();
    let (out, s) = run(tmp.path(), &text).unwrap();
    let sc = &s["scale"];
    // The setup's 6 measurements, each with OpenSim's factor (its log, full precision).
    let g: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../osim/tests/golden/osim_scale_rajagopal.json")).unwrap(),
    )
    .unwrap();
    let ms = sc["measurements"].as_array().unwrap();
    assert_eq!(ms.len(), g["measurements"].as_object().unwrap().len());
    for m in ms {
        let want = g["measurements"][m["name"].as_str().unwrap()]["factor"].as_f64().unwrap();
        let got = m["factor"].as_f64().unwrap();
        assert!((got - want).abs() <= 1e-12 * want, "{}: {got} vs OpenSim {want}", m["name"]);
    }
    assert!((sc["mass_kg"]["scaled"].as_f64().unwrap() - 85.0668).abs() < 1e-9);
    assert_eq!(sc["muscles_rescaled"].as_u64().unwrap(), 80);
    // OpenSim's scaled model keeps the static trial's 64 markers, 28 of them not fixed (moved).
    let gm = g["scaled"]["markers"].as_object().unwrap();
    let moved = sc["marker_placement"]["moved"].as_array().unwrap();
    assert_eq!(moved.len(), gm.values().filter(|m| !m["fixed"].as_bool().unwrap()).count(), "{}", sc["marker_placement"]);
    assert!(moved.iter().all(|m| !gm[m.as_str().unwrap()]["fixed"].as_bool().unwrap()));
    assert_eq!(std::fs::read_to_string(out.join("scaled_markers.csv")).unwrap().lines().count() - 1, gm.len());
    assert!(sc["marker_placement"]["weighted_rms_error_m"].as_f64().unwrap() < 0.02);
    // Every stage wrote its tables; 11 frames at 100 Hz, all solved.
    for f in [
        "scale_factors.csv", "scaled_markers.csv", "scaled_bodies.csv", "scaled_muscles.csv", "static_pose.csv", "ik.csv", "ik_marker_errors.csv",
        "joint_moments.csv", "muscle_forces.csv", "activations.csv", "joint_reactions.csv", "summary.json",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    assert_eq!(s["frames"].as_u64().unwrap(), 11);
    // the body mass is the scaled model's, and its source says so
    assert!((s["body_mass_kg"].as_f64().unwrap() - 85.0668).abs() < 1e-3, "{}", s["body_mass_kg"]);
    assert!(s["body_mass_source"].as_str().unwrap().contains("scaled"), "{}", s["body_mass_source"]);
    let so = &s["static_optimization"];
    assert_eq!(so["failures"].as_array().map(|v| v.len()).unwrap_or(0), 0, "{so}");
    // The IK fits the markers (weighted RMS below 4 cm in every frame; OpenSim's own IK on its
    // scaled model: 2.1–2.6 cm RMS on this trial, bench/opensim/scale_ik.py).
    let e = std::fs::read_to_string(out.join("ik_marker_errors.csv")).unwrap();
    for l in e.lines().skip(1) {
        let rms: f64 = l.split(',').nth(1).unwrap().parse().unwrap();
        assert!(rms < 0.04, "{l}");
    }
    println!("warnings: {:#?}", s["warnings"]);
}
