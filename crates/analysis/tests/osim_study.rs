//! `myodyn run` on the OpenSim example studies (examples/opensim_gait), end to end.
fn run_any(study: &Path, out: &Path) -> myodyn_analysis::Result<String> {
    let s = Study::load(study)?;
    Ok(myodyn_analysis::runner::run(&s, study, out, None)?.report)
}
use myodyn_analysis::study::Study;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn data() -> Option<PathBuf> {
    let p = repo().join("../shared/data/opensim-gait10dof18musc");
    if !p.exists() {
        println!("SKIPPED (data absent): {}", p.display());
        return None;
    }
    Some(p)
}

/// CSV into (header, columns).
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols = vec![Vec::new(); header.len()];
    for l in lines {
        for (i, v) in l.split(',').enumerate() {
            cols[i].push(v.parse::<f64>().unwrap());
        }
    }
    (header, cols)
}

/// Worst per-column RMS difference of joint_moments.csv against OpenSim's reference ID
/// (rotational, translational), rows matched by index.
fn vs_reference_id(dir: &Path, out: &Path) -> (f64, f64) {
    let (h, c) = csv(&out.join("joint_moments.csv"));
    let reference = myodyn_mocap::sto::read(&dir.join("reference/ID/Results/subject01_walk_ID.sto")).unwrap();
    assert_eq!(c[0].len(), reference.time.len());
    let (mut rot, mut tr) = (0.0f64, 0.0f64);
    for (ri, label) in reference.labels.iter().enumerate() {
        let k = h.iter().position(|x| x == label).unwrap_or_else(|| panic!("joint_moments.csv lacks {label}"));
        let rms = (c[k].iter().zip(&reference.columns[ri]).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / c[k].len() as f64).sqrt();
        if label.ends_with("_force") {
            tr = tr.max(rms);
        } else {
            rot = rot.max(rms);
        }
    }
    (rot, tr)
}

#[test]
fn opensim_study_from_coordinates_writes_opensim_named_results() {
    let Some(dir) = data() else { return };
    let out = tempfile::tempdir().unwrap();
    let report = run_any(&repo().join("examples/opensim_gait/study.toml"), out.path()).unwrap();
    println!("{report}");
    assert!(report.starts_with("151 frames"), "{report}");
    for f in [
        "joint_moments", "kinematics", "joint_reactions", "muscle_forces", "activations", "joint_reactions_muscles",
    ] {
        assert!(out.path().join(format!("{f}.csv")).exists(), "{f}.csv");
        let sto = myodyn_mocap::sto::read(&out.path().join(format!("{f}.sto"))).unwrap();
        assert_eq!(sto.time.len(), 151, "{f}.sto rows");
    }
    let (rot, tr) = vs_reference_id(&dir, out.path());
    println!("vs reference ID: worst RMS {rot:.2e} N·m, {tr:.2e} N");
    assert!(rot <= 0.05 && tr <= 0.2, "{rot} N·m, {tr} N");
    let (h, _) = csv(&out.path().join("kinematics.csv"));
    assert_eq!(&h[1..4], &["pelvis_tilt", "pelvis_tilt_u", "pelvis_tilt_udot"]);
    let (h, _) = csv(&out.path().join("joint_reactions.csv"));
    assert!(h.contains(&"hip_r_on_femur_r_in_ground_fx".to_string()) && h.contains(&"hip_r_on_femur_r_in_ground_mz".to_string()));
    let (h, mf) = csv(&out.path().join("muscle_forces.csv"));
    assert_eq!(h[1], "hamstrings_r");
    assert!(h.contains(&"lumbar_extension_reserve".to_string()));
    // Every muscle force within [0.01, 1]·capacity implies ≥ 0; vasti carry the stance knee.
    let vasti = h.iter().position(|x| x == "vasti_r").unwrap();
    assert!(mf[vasti].iter().all(|v| *v >= 0.0) && mf[vasti].iter().cloned().fold(0.0, f64::max) > 500.0);
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.path().join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["static_optimization"]["frames_solved"], 151);
    assert_eq!(s["frames"], 151);
}

#[test]
fn opensim_study_from_markers_runs_ik_first() {
    let Some(dir) = data() else { return };
    let out = tempfile::tempdir().unwrap();
    let report = run_any(&repo().join("examples/opensim_gait/study_markers.toml"), out.path()).unwrap();
    assert!(report.starts_with("151 frames"), "{report}");
    let (h, ik) = csv(&out.path().join("ik.csv"));
    let reference = myodyn_mocap::sto::read(&dir.join("reference/IK/subject01_walk_IK.mot")).unwrap();
    let k = h.iter().position(|x| x == "knee_angle_r").unwrap();
    let r = reference.column("knee_angle_r").unwrap();
    let rms = (ik[k].iter().zip(r).map(|(a, b)| (a.to_degrees() - b).powi(2)).sum::<f64>() / r.len() as f64).sqrt();
    assert!(rms < 0.2, "knee_angle_r IK RMS {rms} deg");
    // Project processing on our own IK: within the project-processing targets of the issue.
    let (rot, tr) = vs_reference_id(&dir, out.path());
    println!("IK → ID vs reference ID: worst RMS {rot:.2} N·m, {tr:.2} N");
    assert!(rot <= 3.0 && tr <= 15.0, "{rot} N·m, {tr} N");
}

#[test]
fn opensim_study_key_errors_are_clear() {
    let p = Path::new("/x/study.toml");
    let base = "[model]\nosim = \"m.osim\"\n[coordinates]\nfile = \"ik.mot\"\n";
    assert!(Study::from_str(base, p).is_ok());
    let e = Study::from_str(&base.replace("[model]\n", "[model]\nbuiltin = \"leg3\"\n"), p).unwrap_err().to_string();
    assert!(e.contains("both builtin"), "{e}");
    let e = Study::from_str(&format!("{base}[markers]\nfile = \"w.trc\"\n"), p).unwrap_err().to_string();
    assert!(e.contains("either [coordinates]"), "{e}");
    let e = Study::from_str(&format!("{base}[forces]\nfile = \"grf.mot\"\n"), p).unwrap_err().to_string();
    assert!(e.contains("loads"), "{e}");
    let e = Study::from_str(&base.replace("ik.mot\"", "ik.mot\"\nprocessing = \"fast\""), p).unwrap_err().to_string();
    assert!(e.contains("fast"), "{e}");
    let e = Study::from_str(&format!("{base}[muscles]\nexponent = 1\n"), p).unwrap_err().to_string();
    assert!(e.contains("exponent"), "{e}");
    let e = Study::from_str(&format!("{base}[muscles]\nexponant = 2\n"), p).unwrap_err().to_string();
    assert!(e.contains("exponant"), "{e}");
    // Built-in studies: the new keys are rejected, the old ones still required.
    let e = Study::from_str("[subject]\nmass_kg = 70\n[model]\nbuiltin = \"leg3\"\n[markers]\nfile = \"w.trc\"\n[coordinates]\nfile = \"a.mot\"\n", p).unwrap_err().to_string();
    assert!(e.contains("[coordinates] does not apply"), "{e}");
    let e = Study::from_str("[model]\nbuiltin = \"leg3\"\n[markers]\nfile = \"w.trc\"\n", p).unwrap_err().to_string();
    assert!(e.contains("mass"), "{e}");
    let e = Study::from_str("[subject]\nmass_kg = 70\n[model]\n", p).unwrap_err().to_string();
    assert!(e.contains("builtin") && e.contains("osim"), "{e}");
}

/// A `[time]` window reaching beyond the coordinates is cut to them, and said (it was cut
/// silently).
#[test]
fn opensim_time_window_beyond_the_data_is_said() {
    let Some(_) = data() else { return };
    let study = repo().join("examples/opensim_gait/study.toml");
    let text = std::fs::read_to_string(&study).unwrap() + "\n[time]\nstart = 0.0\nend = 30.0\n";
    let s = Study::from_str(&text, &study).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let r = myodyn_analysis::runner::run(&s, &study, &tmp.path().join("o"), None).unwrap();
    assert!(r.warnings.iter().any(|w| w.starts_with("[time] start = 0, end = 30 reaches beyond")), "{:?}", r.warnings);
    let text = std::fs::read_to_string(&study).unwrap() + "\n[time]\nstart = 0.6\nend = 1.2\n";
    let s = Study::from_str(&text, &study).unwrap();
    let r = myodyn_analysis::runner::run(&s, &study, &tmp.path().join("p"), None).unwrap();
    assert!(!r.warnings.iter().any(|w| w.starts_with("[time]")), "{:?}", r.warnings);
}

/// Degrees in a coordinates file whose header does not say inDegrees are read as radians (as
/// OpenSim does), and said: a knee at 69 rad is not an angle.
#[test]
fn opensim_degrees_read_as_radians_are_said() {
    let Some(d) = data() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let ik = std::fs::read_to_string(d.join("reference/IK/subject01_walk_IK.mot")).unwrap();
    let no_flag: String = ik.lines().filter(|l| !l.starts_with("inDegrees")).map(|l| format!("{l}\n")).collect();
    let mot = tmp.path().join("ik.mot");
    std::fs::write(&mot, no_flag).unwrap();
    let study = repo().join("examples/opensim_gait/study.toml");
    let text = std::fs::read_to_string(&study).unwrap().replace("../../../shared/data/opensim-gait10dof18musc/reference/IK/subject01_walk_IK.mot", &mot.display().to_string());
    let s = Study::from_str(&text, &study).unwrap();
    let r = myodyn_analysis::runner::run(&s, &study, &tmp.path().join("o"), None).unwrap();
    assert!(r.warnings.iter().any(|w| w.contains("beyond a full turn") && w.contains("knee_angle_r") && w.contains("inDegrees=yes")), "{:?}", r.warnings);
}
