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
}
