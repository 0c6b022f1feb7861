//! Issue 13's list of inputs that used to run to exit 0 with meaningless results: each now gives
//! an error (nothing written) or a warning (in summary.json → warnings) that names the problem.
use crate::common;
use common::data;
use myodyn_analysis::runner;
use myodyn_analysis::study::Study;
use std::path::{Path, PathBuf};



fn winter_study(trc: &Path, mot: &Path, extra_forces: &str, extra: &str) -> String {
    format!(
        r#"
[subject]
mass_kg = 56.7
[model]
builtin = "leg3"
[markers]
file = "{}"
landmarks = {{ hip = "hip", knee = "knee", ankle = "ankle", toe = "mt5" }}
cutoff_hz = 6.0
[forces]
file = "{}"
segment = "foot"
cutoff_hz = "none"
threshold_n = 10.0
{extra_forces}
{extra}
"#,
        trc.display(),
        mot.display()
    )
}

/// Run a study text in a fresh folder: Ok(warnings) or Err(message); on error nothing is written.
fn run(dir: &Path, text: &str) -> Result<Vec<String>, String> {
    let p = dir.join("study.toml");
    std::fs::write(&p, text).unwrap();
    let out = dir.join("out");
    let _ = std::fs::remove_dir_all(&out);
    let r = Study::load(&p).and_then(|s| runner::run(&s, &p, &out, None));
    match r {
        Ok(o) => {
            let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
            assert_eq!(s["warnings"].as_array().unwrap().len(), o.warnings.len());
            Ok(o.warnings)
        }
        Err(e) => {
            assert!(!out.exists(), "an error must write nothing: {e}");
            Err(e.to_string())
        }
    }
}

#[test]
fn winter_bad_inputs_are_named() {
    let (Some(trc), Some(mot)) = (data("winter-gait/walk.trc"), data("winter-gait/walk_grf.mot")) else { return };
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    // the example itself: no error; skin markers make the shank and foot lengths vary by more
    // than 5 % (7.6 % and 9.5 %), which is said
    let w = run(d, &winter_study(&trc, &mot, "", "")).unwrap();
    assert!(w.iter().all(|w| w.contains("rigid-segment")) && w.iter().any(|w| w.contains("foot length")), "{w:?}");
    // markers in metres in a TRC whose header says mm
    let text = std::fs::read_to_string(&trc).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for l in lines.iter_mut().skip(6) {
        let f: Vec<String> = l.split('\t').enumerate().map(|(i, v)| if i >= 2 { v.parse::<f64>().map(|x| format!("{}", x / 1000.0)).unwrap_or_else(|_| v.to_string()) } else { v.to_string() }).collect();
        *l = f.join("\t");
    }
    let metres = d.join("metres.trc");
    std::fs::write(&metres, lines.join("\n") + "\n").unwrap();
    let e = run(d, &winter_study(&metres, &mot, "", "")).unwrap_err();
    assert!(e.contains("thigh") && e.contains("units"), "{e}");
    // a landmark with no data (zero-filled in every frame)
    let trc_text = std::fs::read_to_string(&trc).unwrap();
    let head: Vec<&str> = trc_text.lines().nth(3).unwrap().split('\t').collect();
    let k = head.iter().position(|h| h.trim() == "knee").expect("a knee column");
    let mut zl: Vec<String> = trc_text.lines().map(str::to_string).collect();
    for l in zl.iter_mut().skip(6) {
        let mut f: Vec<String> = l.split('\t').map(str::to_string).collect();
        if f.len() > k + 2 {
            for c in &mut f[k..k + 3] {
                *c = "0".into();
            }
        }
        *l = f.join("\t");
    }
    let zeroed = d.join("zero_knee.trc");
    std::fs::write(&zeroed, zl.join("\n") + "\n").unwrap();
    let e = run(d, &winter_study(&zeroed, &mot, "", "")).unwrap_err();
    assert!(e.contains("'knee'") && e.contains("(0, 0, 0)"), "{e}");
    // three frames of the knee at (0, 0, 0) inside the trial: a gap the exporter wrote as zeros,
    // not positions (they gave hip moments of 9.9 N·m/kg); an error naming the frame, or with
    // max_gap filled and said
    let mut zl: Vec<String> = trc_text.lines().map(str::to_string).collect();
    for l in zl.iter_mut().skip(6) {
        let mut f: Vec<String> = l.split('\t').map(str::to_string).collect();
        if f.len() > k + 2 && ["50", "51", "52"].contains(&f[0].as_str()) {
            for c in &mut f[k..k + 3] {
                *c = "0.000000".into();
            }
        }
        *l = f.join("\t");
    }
    let z3 = d.join("zero3_knee.trc");
    std::fs::write(&z3, zl.join("\n") + "\n").unwrap();
    let e = run(d, &winter_study(&z3, &mot, "", "")).unwrap_err();
    assert!(e.contains("'knee'") && e.contains("missing at frame 50"), "{e}");
    let w = run(d, &winter_study(&z3, &mot, "", "").replace("cutoff_hz = 6.0", "cutoff_hz = 6.0\nmax_gap = 5")).unwrap();
    assert!(w.iter().any(|w| w.contains("'knee'") && w.contains("(0, 0, 0) in 3 of 106 frames (first at frame 50)")), "{w:?}");
    // a gap longer than max_gap: named by the file's frame numbers
    let e = run(d, &winter_study(&z3, &mot, "", "").replace("cutoff_hz = 6.0", "cutoff_hz = 6.0\nmax_gap = 2")).unwrap_err();
    assert!(e.contains("'knee'") && e.contains("frames 50 to 52"), "{e}");
    // a plate that never exceeds the threshold
    let e = run(d, &winter_study(&trc, &mot, "", "").replace("threshold_n = 10.0", "threshold_n = 5000.0")).unwrap_err();
    assert!(e.contains("never exceeds") && e.contains("5000"), "{e}");
    // markers and forces whose time ranges do not overlap
    let grf = myodyn_mocap::sto::read(&mot).unwrap();
    let shifted = d.join("late_grf.mot");
    let mut s = String::from("late\nversion=1\nnRows=");
    s += &format!("{}\nnColumns={}\ninDegrees=no\nendheader\ntime\t{}\n", grf.time.len(), grf.labels.len() + 1, grf.labels.join("\t"));
    for (i, t) in grf.time.iter().enumerate() {
        s += &format!("{}", t + 100.0);
        for c in &grf.columns {
            s += &format!("\t{}", c[i]);
        }
        s += "\n";
    }
    std::fs::write(&shifted, s).unwrap();
    let e = run(d, &winter_study(&trc, &shifted, "", "")).unwrap_err();
    assert!(e.contains("do not overlap"), "{e}");
    // the centre of pressure in cm read as m: 100× too far, off the foot (it gave hip moments
    // of 1550 N·m/kg with warnings only)
    let cm = d.join("cop_cm.mot");
    let mut s = String::from("cop_cm\nversion=1\nnRows=");
    s += &format!("{}\nnColumns={}\ninDegrees=no\nendheader\ntime\t{}\n", grf.time.len(), grf.labels.len() + 1, grf.labels.join("\t"));
    for (i, t) in grf.time.iter().enumerate() {
        s += &format!("{t}");
        for (l, c) in grf.labels.iter().zip(&grf.columns) {
            s += &format!("\t{}", if l.ends_with("_px") || l.ends_with("_pz") { c[i] * 100.0 } else { c[i] });
        }
        s += "\n";
    }
    std::fs::write(&cm, s).unwrap();
    let e = run(d, &winter_study(&trc, &cm, "", "")).unwrap_err();
    assert!(e.contains("centre of pressure") && e.contains("ground_force_px") && e.contains("unit"), "{e}");
    // study values
    for (extra, needle) in [
        ("[model.segments.thigh]\ncom = 7.0\n", "com = 7"),
        ("[model.segments.thigh]\nmass = -2.0\n", "mass = -2"),
    ] {
        let e = run(d, &winter_study(&trc, &mot, "", "").replace("[markers]", &format!("{extra}[markers]"))).unwrap_err();
        assert!(e.contains(needle), "{extra}: {e}");
    }
    let e = run(d, &winter_study(&trc, &mot, "", "").replace("threshold_n = 10.0", "threshold_n = -10.0")).unwrap_err();
    assert!(e.contains("threshold_n = -10"), "{e}");
    let e = run(d, &winter_study(&trc, &mot, "", "").replace("cutoff_hz = 6.0", "cutoff_hz = 0.0001")).unwrap_err();
    assert!(e.contains("0.0001") && e.contains("0.5 Hz"), "{e}");
    let e = run(d, &winter_study(&trc, &mot, "", "").replace("cutoff_hz = 6.0", "cutoff_hz = 40.0")).unwrap_err();
    assert!(e.contains("Nyquist"), "{e}");
    // the old `plane = "xz"` on a Y-up file: [lab] vertical = "+z"
    let e = run(d, &winter_study(&trc, &mot, "", "[lab]\nvertical = \"+z\"\n")).unwrap_err();
    assert!(e.contains("vertical") && e.contains("+y"), "{e}");
}

#[test]
fn opensim_coordinates_missing_or_out_of_time_are_named() {
    let Some(dir) = data("opensim-gait10dof18musc") else { return };
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let ik = myodyn_mocap::sto::read(&dir.join("reference/IK/subject01_walk_IK.mot")).unwrap();
    let write_mot = |name: &str, shift: f64, drop: &str| -> PathBuf {
        let keep: Vec<usize> = (0..ik.labels.len()).filter(|&k| ik.labels[k] != drop).collect();
        let mut s = format!("ik\nversion=1\nnRows={}\nnColumns={}\ninDegrees=yes\nendheader\ntime", ik.time.len(), keep.len() + 1);
        for &k in &keep {
            s += &format!("\t{}", ik.labels[k]);
        }
        s += "\n";
        for (i, t) in ik.time.iter().enumerate() {
            s += &format!("{}", t + shift);
            for &k in &keep {
                s += &format!("\t{}", ik.columns[k][i]);
            }
            s += "\n";
        }
        let p = d.join(name);
        std::fs::write(&p, s).unwrap();
        p
    };
    let study = |coords: &Path| {
        format!(
            "[model]\nosim = \"{}\"\n[coordinates]\nfile = \"{}\"\ncutoff_hz = 6.0\n[forces]\nfile = \"{}\"\nloads = \"{}\"\n",
            dir.join("subject01.osim").display(),
            coords.display(),
            dir.join("ExperimentalData/subject01_walk_grf.mot").display(),
            dir.join("ExperimentalData/subject01_walk_grf.xml").display()
        )
    };
    let w = run(d, &study(&write_mot("missing.mot", 0.0, "lumbar_extension"))).unwrap();
    assert!(w.iter().any(|w| w.contains("lumbar_extension") && w.contains("default")), "{w:?}");
    let e = run(d, &study(&write_mot("late.mot", 100.0, ""))).unwrap_err();
    assert!(e.contains("do not overlap"), "{e}");
}

/// The lab C3D walk (Z up) with `[lab] vertical = "+y"`: the error names the file's up axis; a
/// `[time]` window outside the trial says where the markers are.
#[test]
fn c3d_walk_wrong_vertical_and_window_are_named() {
    let Some(c3d) = data("c3d/c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d") else { return };
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let study = |extra: &str| {
        format!(
            "[subject]\nmass_kg = 77.625\n[model]\nbuiltin = \"leg3\"\nside = \"left\"\n{extra}\n[markers]\nfile = \"{f}\"\nlandmarks = {{ hip = \"LHJC_CGM_2.4\", knee = \"LKJC_CGM_2.4\", ankle = \"LAJC_CGM_2.4\", toe = \"LTOE\" }}\ncutoff_hz = 6.0\n[forces]\nfile = \"{f}\"\n",
            f = c3d.display()
        )
    };
    let e = run(d, &study("[lab]\nvertical = \"+y\"")).unwrap_err();
    assert!(e.contains("along +y") && e.contains("probably +z"), "{e}");
    // the body mass in pounds (171 lb): the stance carries 0.5 "body weights", which is said
    let w = run(d, &study("").replace("mass_kg = 77.625", "mass_kg = 171.1")).unwrap();
    assert!(w.iter().any(|w| w.contains("body weights") && w.contains("lb")), "{w:?}");
    let w = run(d, &study("")).unwrap();
    assert!(!w.iter().any(|w| w.contains("body weights")), "{w:?}");
    let e = run(d, &study("[time]\nstart = 100.0")).unwrap_err();
    assert!(e.contains("start = 100") && e.contains("0.62 to 5.54"), "{e}");
}

/// The 3D walk (body44_legs) with forces whose time range misses the markers': an error, not a
/// run without forces.
#[test]
fn body44_walk_forces_out_of_time_are_named() {
    let (Some(ex), Some(mot)) = (data("opensim-gait10dof18musc"), data("opensim-gait10dof18musc/ExperimentalData/subject01_walk_grf.mot")) else { return };
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let grf = myodyn_mocap::sto::read(&mot).unwrap();
    let mut s = format!("late\nversion=1\nnRows={}\nnColumns={}\ninDegrees=no\nendheader\ntime\t{}\n", grf.time.len(), grf.labels.len() + 1, grf.labels.join("\t"));
    for (i, t) in grf.time.iter().enumerate() {
        s += &format!("{}", t + 100.0);
        for c in &grf.columns {
            s += &format!("\t{}", c[i]);
        }
        s += "\n";
    }
    let late = d.join("late_grf.mot");
    std::fs::write(&late, s).unwrap();
    let example = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/body44_walk/study.toml")).unwrap();
    let text = example
        .replace("\"../../../shared/data/opensim-gait10dof18musc/ExperimentalData/subject01_walk_grf.mot\"", &format!("\"{}\"", late.display()))
        .replace("\"../../../shared/data/opensim-gait10dof18musc", &format!("\"{}", ex.display()));
    assert!(text.contains("late_grf.mot"), "the example names its GRF file");
    let e = run(d, &text).unwrap_err();
    assert!(e.contains("do not overlap") && e.contains("late_grf.mot"), "{e}");
}
