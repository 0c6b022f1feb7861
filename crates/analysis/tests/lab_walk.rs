//! Issue 13 end to end: a lab's own Vicon walk (Z up, walking along −Y, one plate struck by the
//! left foot) straight from its C3D into the pinned planar-leg study. The sagittal moments per
//! kg over the left stance on the plate follow Plug-in Gait's moments stored in the same file.
use crate::common;
use common::run_text as run;
use myodyn_lab::agreement::{pig_agreement, point_component, stance_mask, ISSUE13_THRESHOLDS};
use std::path::{Path, PathBuf};

fn walk() -> Option<PathBuf> {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/c3d/c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d"));
    if p.exists() {
        Some(p)
    } else {
        println!("SKIPPED (data absent): {}", p.display());
        None
    }
}

fn study(c3d: &Path, mass: bool) -> String {
    format!(
        r#"
[subject]
{}
[model]
builtin = "leg3"
side = "left"
[markers]
file = "{f}"
landmarks = {{ hip = "LHJC_CGM_2.4", knee = "LKJC_CGM_2.4", ankle = "LAJC_CGM_2.4", toe = "LTOE" }}
cutoff_hz = 6.0
[forces]
file = "{f}"
"#,
        if mass { "mass_kg = 77.625" } else { "" },
        f = c3d.display()
    )
}


fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut l = csv.lines();
    let h: Vec<&str> = l.next().unwrap().split(',').collect();
    let k = h.iter().position(|c| *c == name).unwrap_or_else(|| panic!("{name}"));
    l.map(|r| r.split(',').nth(k).unwrap().parse().unwrap()).collect()
}

#[test]
fn vicon_walk_from_c3d_follows_plug_in_gait() {
    let Some(c3d) = walk() else { return };
    // mass omitted: the file's PROCESSING:Bodymass
    let (dir, r) = run(&study(&c3d, false));
    let (m, src) = r.body_mass.clone().unwrap();
    assert_eq!(m, 77.625, "{src}");
    assert!(src.contains("Bodymass"), "{src}");
    let out = dir.path().join("out");
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["body_mass_kg"], 77.625);
    assert!(summary["warnings"].is_array());
    assert!(summary["lab_frame"]["description"].as_str().unwrap().starts_with("forward -y"), "{}", summary["lab_frame"]);
    let contacts = summary["plates_to_feet"].as_array().unwrap();
    assert!(contacts.iter().any(|c| c["side"] == "left" && c["used"] == true), "{contacts:?}");
    let jm = std::fs::read_to_string(out.join("joint_moments.csv")).unwrap();
    let time = column(&jm, "time");
    // the moments' frames are the file's: t = (frame − 1) / rate, first frame 63 at 100 Hz
    assert!((time[0] - 0.62).abs() < 1e-9, "{}", time[0]);
    // the stance on the plate: the analysed foot's vertical force at the frames (kinematics.csv
    // has no force; take it from the plate through the library's own stage)
    let c = myodyn_mocap::c3d::read(&c3d).unwrap();
    let n = time.len();
    let grf = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(grf.contains("plates_to_feet"));
    let fz = plate_vertical_at_frames(&c, &time);
    let stance = stance_mask(&fz, m);
    assert!(stance.iter().filter(|&&s| s).count() > 40);
    let rate = 100.0;
    let mut report = String::new();
    for ((joint, sign, rmin, rmsmax), label) in ISSUE13_THRESHOLDS.iter().zip(["LAnkleMoment", "LKneeMoment", "LHipMoment"]) {
        let ours = column(&jm, &format!("{joint}_moment"));
        assert_eq!(ours.len(), n);
        let pig = point_component(&c, label, 0).unwrap();
        let a = pig_agreement(rate, &ours, &pig, *sign, m, &stance, 6.0).unwrap();
        report.push_str(&format!("{joint}: r = {:.3}, RMS = {:.3} N·m/kg ({} frames); ", a.r, a.rms, a.n));
        assert!(a.r >= *rmin && a.rms <= *rmsmax, "{joint}: {a:?}");
    }
    println!("{report}");
    // the contact edges: the filtered plate force leaks into the frames around heel strike and
    // toe-off, where the plate has no CoP; acting through the nearest CoP (force and moment about
    // the origin filtered alike) it gives no spike there (acting at the origin it gave -100 N·m
    // at the ankle 3 frames after heel strike, then a jump of 107 N·m in one frame)
    for j in ["ankle", "knee", "hip"] {
        let v = column(&jm, &format!("{j}_moment"));
        let step = v.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0, f64::max) / m;
        assert!(step < 0.3, "{j}: a step of {step:.3} N·m/kg between frames");
    }
    let ankle = column(&jm, "ankle_moment");
    let strike = stance.iter().position(|&s| s).unwrap();
    let edge = ankle[strike.saturating_sub(3)..strike + 3].iter().map(|a| a.abs() / m).fold(0.0, f64::max);
    assert!(edge < 0.1, "ankle moment around heel strike up to {edge:.3} N·m/kg");
    // the same with the mass given
    let (_d2, r2) = run(&study(&c3d, true));
    assert_eq!(r2.body_mass.unwrap().1, "study ([subject] mass_kg)");
    // the right leg never stood on the plate: a warning that says so, no ground reaction
    let right = study(&c3d, true).replace("side = \"left\"", "side = \"right\"").replace("= \"L", "= \"R");
    let (_d3, r3) = run(&right);
    assert!(r3.warnings.iter().any(|w| w.contains("no plate contact of the right foot")), "{:?}", r3.warnings);
}

/// Vertical force (N, +Z on the subject) of the file's one plate, at the marker times.
fn plate_vertical_at_frames(c: &myodyn_mocap::c3d::C3d, time: &[f64]) -> Vec<f64> {
    let pf = c.force_platforms().unwrap();
    let d = pf[0].data(c, &Default::default()).unwrap();
    time.iter()
        .map(|&t| {
            let i = d.time.partition_point(|&x| x < t - 1e-9).min(d.time.len() - 1);
            d.force[i][2]
        })
        .collect()
}

/// A second Vicon lab (c3d.org sample 3, a Vicon 370 at 50 Hz, DEC integer file, walking along
/// +X, two plates): the Plug-in Gait joint centres given without the subject prefix the file
/// writes (`LFEP` for `A22:LFEP`), the model outputs missing at the end of the trial (the
/// analysed window is trimmed, with a warning). The file stores no body mass: 64.5 kg is what
/// bench/lab_walk/heldout.py derives from Plug-in Gait's normalised ankle force against the
/// plate (64.7 kg left, 64.4 kg right).
#[test]
fn vicon370_walk_with_subject_prefixes_follows_plug_in_gait() {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/c3d/c3dorg_sample03_gait-pig.c3d"));
    if !p.exists() {
        println!("SKIPPED (data absent): {}", p.display());
        return;
    }
    let text = study(&p, false)
        .replace("[subject]\n", "[subject]\nmass_kg = 64.5\n")
        .replace("hip = \"LHJC_CGM_2.4\", knee = \"LKJC_CGM_2.4\", ankle = \"LAJC_CGM_2.4\"", "hip = \"LFEP\", knee = \"LFEO\", ankle = \"LTIO\"");
    let (dir, r) = run(&text);
    assert!(r.warnings.iter().any(|w| w.contains("analysed window is frames 1..114")), "{:?}", r.warnings);
    let out = dir.path().join("out");
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["landmark_labels"]["hip"]["file_label"], "A22:LFEP", "{}", summary["landmark_labels"]);
    assert!(summary["lab_frame"]["description"].as_str().unwrap().contains("up +z"), "{}", summary["lab_frame"]);
    let jm = std::fs::read_to_string(out.join("joint_moments.csv")).unwrap();
    let time = column(&jm, "time");
    let c = myodyn_mocap::c3d::read(&p).unwrap();
    let fz = plate_vertical_at_frames(&c, &time);
    let stance = stance_mask(&fz, 64.5);
    assert!(stance.iter().filter(|&&s| s).count() > 20);
    let pig_frame0 = c.to_marker_set().unwrap().time.iter().position(|&t| (t - time[0]).abs() < 1e-9).unwrap();
    let mut report = String::new();
    for ((joint, sign, rmin, rmsmax), label) in ISSUE13_THRESHOLDS.iter().zip(["LAnkleMoment", "LKneeMoment", "LHipMoment"]) {
        let ours = column(&jm, &format!("{joint}_moment"));
        let pig = point_component(&c, label, 0).unwrap();
        let pig = &pig[pig_frame0..pig_frame0 + ours.len()];
        let a = pig_agreement(50.0, &ours, pig, *sign, 64.5, &stance, 6.0).unwrap();
        report.push_str(&format!("{joint}: r = {:.3}, RMS = {:.3} N·m/kg ({} frames); ", a.r, a.rms, a.n));
        assert!(a.r >= *rmin && a.rms <= *rmsmax, "{joint}: {a:?}");
    }
    println!("{report}");
    // with mass_kg omitted: the file stores no mass, so Plug-in Gait's normalised ankle force
    // against the plate gives it (an estimate, with a warning)
    let (_d2, r2) = run(&text.replace("mass_kg = 64.5\n", ""));
    let (m2, src2) = r2.body_mass.clone().unwrap();
    println!("sample 3 body mass from the file: {m2:.2} kg ({src2})");
    assert!(src2.contains("AnkleForce") && (m2 - 64.5).abs() / 64.5 < 0.03, "{m2} {src2}");
    assert!(r2.warnings.iter().any(|w| w.contains("estimated") && w.contains("mass_kg")), "{:?}", r2.warnings);
}
