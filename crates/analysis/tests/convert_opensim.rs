//! `myodyn convert TRIAL.c3d --opensim DIR` (issue 14, second part) on the jump and the Vicon
//! walk: one proper rotation into OpenSim's axes (X progression, Y up, Z right), the walk
//! progressing along +X, its plate on the left foot, the vertical force along +Y, the per-foot
//! columns and the ExternalLoads file as OpenSim's ID tool reads them, nothing written on error.
//! The files are checked against OpenSim 4.6 itself by bench/opensim/convert_check.py.
use crate::common;
use common::data;
use myodyn_analysis::cmd_c3d::{convert as convert_lab, convert_opensim, opensim_foot_columns, OpenSimOptions};
use myodyn_mocap::{c3d, sto, trc};
use std::path::Path;


fn proper_rotation(r: &[[f64; 3]; 3]) {
    for i in 0..3 {
        for j in 0..3 {
            let d: f64 = (0..3).map(|k| r[i][k] * r[j][k]).sum();
            assert!((d - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12, "R Rᵀ [{i}][{j}] = {d}");
        }
    }
    let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0]) + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
    assert!((det - 1.0).abs() < 1e-12, "det R = {det}");
}

fn rot(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
}

/// The .mot's columns are exactly the per-foot names, right then left.
fn expected_labels() -> Vec<String> {
    let mut v: Vec<String> = opensim_foot_columns("r").to_vec();
    v.extend(opensim_foot_columns("l"));
    v
}

#[test]
fn column_names_are_opensims() {
    assert_eq!(
        expected_labels(),
        [
            "ground_force_r_vx", "ground_force_r_vy", "ground_force_r_vz", "ground_force_r_px", "ground_force_r_py", "ground_force_r_pz", "ground_torque_r_x", "ground_torque_r_y", "ground_torque_r_z",
            "ground_force_l_vx", "ground_force_l_vy", "ground_force_l_vz", "ground_force_l_px", "ground_force_l_py", "ground_force_l_pz", "ground_torque_l_x", "ground_torque_l_y", "ground_torque_l_z",
        ]
    );
}

struct Out {
    dir: tempfile::TempDir,
    trial: String,
    rotation: [[f64; 3]; 3],
    summary: serde_json::Value,
}

fn convert(c3d_path: &Path, opts: &OpenSimOptions) -> Out {
    let dir = tempfile::tempdir().unwrap();
    let r = convert_opensim(c3d_path, &dir.path().join("os"), opts).unwrap();
    let trial = c3d_path.file_stem().unwrap().to_string_lossy().into_owned();
    let names: Vec<String> = r.files.iter().map(|f| f.file_name().unwrap().to_string_lossy().into_owned()).collect();
    for n in [format!("{trial}.trc"), format!("{trial}_grf.mot"), format!("{trial}_grf.xml"), "summary.json".into()] {
        assert!(names.contains(&n), "{n} not in {names:?}");
        assert!(dir.path().join("os").join(&n).is_file(), "{n}");
    }
    proper_rotation(&r.rotation);
    Out { dir, trial, rotation: r.rotation, summary: r.summary }
}

/// Common checks of the files: the markers are the C3D's rotated by R (mm in the file),
/// the .mot columns, the XML's bodies and identifiers, zero load where a foot is unloaded.
fn check_files(o: &Out, c3d_path: &Path, right_body: &str, left_body: &str) -> (myodyn_mocap::MarkerSet, myodyn_mocap::Storage) {
    let os = o.dir.path().join("os");
    let trc_path = os.join(format!("{}.trc", o.trial));
    let trc_text = std::fs::read_to_string(&trc_path).unwrap();
    assert!(trc_text.lines().nth(2).unwrap().split('\t').any(|f| f == "mm"), "TRC units: {}", trc_text.lines().nth(2).unwrap());
    let m = trc::read(&trc_path).unwrap();
    let c = c3d::read(c3d_path).unwrap();
    // the markers, not the model outputs some C3Ds hold as points (Plug-in Gait's angles,
    // moments, powers: POINT:ANGLES, MOMENTS, …)
    let (lab, n_outputs) = c.to_marker_set_markers_only().unwrap();
    assert_eq!(m.labels, lab.labels);
    assert_eq!(o.summary["model_outputs_left_out"].as_u64().unwrap() as usize, n_outputs);
    let outputs = c.point_is_model_output();
    let all = c.to_marker_set().unwrap();
    for (l, out) in all.labels.iter().zip(&outputs) {
        assert_eq!(m.labels.contains(l), !out, "{l}");
    }
    if let Some(k) = all.labels.iter().position(|l| l == "LKneeAngles") {
        assert!(outputs[k] && n_outputs > 0, "Plug-in Gait's LKneeAngles is a model output");
    }
    for (k, traj) in lab.positions.iter().enumerate() {
        for f in (0..traj.len()).step_by(11) {
            if traj[f][0].is_nan() {
                assert!(m.positions[k][f][0].is_nan());
                continue;
            }
            let want = rot(&o.rotation, traj[f]);
            for j in 0..3 {
                assert!((m.positions[k][f][j] - want[j]).abs() < 1e-9, "{} frame {f}: {:?} vs {want:?}", m.labels[k], m.positions[k][f]);
            }
        }
    }
    let g = sto::read(&os.join(format!("{}_grf.mot", o.trial))).unwrap();
    assert_eq!(g.labels, expected_labels());
    assert!(g.columns.iter().flatten().all(|v| v.is_finite()));
    for side in ["r", "l"] {
        let cols: Vec<&[f64]> = opensim_foot_columns(side).iter().map(|n| g.column(n).unwrap()).collect();
        for k in 0..g.n_rows() {
            if cols[..3].iter().all(|c| c[k] == 0.0) {
                assert!(cols.iter().all(|c| c[k] == 0.0), "{side} row {k}: no force but a point or torque");
            }
        }
    }
    let xml = std::fs::read_to_string(os.join(format!("{}_grf.xml", o.trial))).unwrap();
    for s in [
        "<ExternalLoads".to_string(),
        "<ExternalForce name=\"right\">".into(),
        "<ExternalForce name=\"left\">".into(),
        format!("<applied_to_body>{right_body}</applied_to_body>"),
        format!("<applied_to_body>{left_body}</applied_to_body>"),
        "<force_identifier>ground_force_r_v</force_identifier>".into(),
        "<point_identifier>ground_force_r_p</point_identifier>".into(),
        "<torque_identifier>ground_torque_r_</torque_identifier>".into(),
        "<force_identifier>ground_force_l_v</force_identifier>".into(),
        "<point_identifier>ground_force_l_p</point_identifier>".into(),
        "<torque_identifier>ground_torque_l_</torque_identifier>".into(),
        format!("<datafile>{}_grf.mot</datafile>", o.trial),
    ] {
        assert!(xml.contains(&s), "{s} not in\n{xml}");
    }
    assert_eq!(xml.matches("<force_expressed_in_body>ground</force_expressed_in_body>").count(), 2);
    assert_eq!(xml.matches("<point_expressed_in_body>ground</point_expressed_in_body>").count(), 2);
    // the right foot's ExternalForce reads _r_ columns and is applied to the right body
    let right = &xml[xml.find("name=\"right\"").unwrap()..xml.find("name=\"left\"").unwrap()];
    assert!(right.contains(right_body) && right.contains("ground_force_r_v") && !right.contains("_l_"));
    (m, g)
}

fn mean_x(m: &myodyn_mocap::MarkerSet, label: &str, frames: std::ops::Range<usize>) -> f64 {
    let t = m.marker(label).unwrap();
    let v: Vec<f64> = t[frames].iter().map(|p| p[0]).filter(|x| x.is_finite()).collect();
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn vicon_walk_to_opensim() {
    let Some(p) = data("c3d/c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d") else { return };
    let o = convert(&p, &OpenSimOptions::default());
    // the lab walks along −Y with Z up: R maps lab −Y to +X, +Z to +Y, −X to +Z
    let r = o.rotation;
    assert!((rot(&r, [0.0, -1.0, 0.0])[0] - 1.0).abs() < 1e-12 && (rot(&r, [0.0, 0.0, 1.0])[1] - 1.0).abs() < 1e-12, "{r:?}");
    let (m, g) = check_files(&o, &p, "calcn_r", "calcn_l");
    // progression along +X after conversion; right markers on +Z
    let n = m.n_frames();
    let (x0, x1) = (mean_x(&m, "LASI", 0..20), mean_x(&m, "LASI", n - 20..n));
    assert!(x1 - x0 > 1.0, "the walk must progress along +X: LASI x {x0:.3} → {x1:.3} m");
    let z = |l: &str| m.marker(l).unwrap().iter().map(|p| p[2]).filter(|v| v.is_finite()).sum::<f64>();
    assert!(z("RASI") > z("LASI"), "+Z must be the subject's right");
    // the plate is struck by the left foot only; its vertical force is along +Y
    let fc = &o.summary["feet_contacts"];
    assert_eq!(fc[0]["foot"], "right");
    assert_eq!(fc[0]["plates"], serde_json::json!([]));
    assert_eq!(fc[1]["foot"], "left");
    assert_eq!(fc[1]["plates"], serde_json::json!([1]));
    let (fy, fx, fz) = (g.column("ground_force_l_vy").unwrap(), g.column("ground_force_l_vx").unwrap(), g.column("ground_force_l_vz").unwrap());
    let peak = fy.iter().cloned().fold(f64::MIN, f64::max);
    assert!(peak > 600.0, "left vertical peak {peak}");
    let k = fy.iter().position(|&v| v == peak).unwrap();
    assert!(fx[k].abs() < 0.3 * peak && fz[k].abs() < 0.3 * peak);
    assert!(fy.iter().all(|&v| v > -1e-9), "vertical force must not pull down (+Y up)");
    assert!(g.column("ground_force_r_vy").unwrap().iter().all(|&v| v == 0.0));
    // the CoP of the loaded left foot lies on the floor (Y ≈ 0 of the plate surface) and under the foot
    let py = g.column("ground_force_l_py").unwrap();
    let px = g.column("ground_force_l_px").unwrap();
    let heel = m.marker("LHEE").unwrap();
    let f = ((g.time[k] - m.time[0]) * m.rate_hz).round() as usize;
    assert!(py[k].abs() < 0.05, "CoP height {}", py[k]);
    assert!((px[k] - heel[f][0]).abs() < 0.3, "CoP x {} vs LHEE x {}", px[k], heel[f][0]);
}

#[test]
fn jump_to_opensim_with_named_bodies() {
    let Some(p) = data("jump/vertical_jump_sample_jump2.c3d") else { return };
    let opts = OpenSimOptions { right_body: "foot_r".into(), left_body: "foot_l".into(), ..OpenSimOptions::default() };
    let o = convert(&p, &opts);
    let (_m, g) = check_files(&o, &p, "foot_r", "foot_l");
    // both feet on their own plate; standing weight along +Y on each
    for side in ["r", "l"] {
        let fy = g.column(&format!("ground_force_{side}_vy")).unwrap();
        let peak = fy.iter().cloned().fold(f64::MIN, f64::max);
        assert!(peak > 500.0, "{side}: {peak}");
        assert!(fy.iter().all(|&v| v > -1e-9), "{side}: a downward vertical force");
    }
    // an explicit vertical that agrees with the data gives the same rotation's up row
    let o2 = convert(&p, &OpenSimOptions { vertical: Some("+z".into()), ..OpenSimOptions::default() });
    assert_eq!(o2.rotation[1], [0.0, 0.0, 1.0]);
    assert_eq!(o.rotation[1], [0.0, 0.0, 1.0]);
}

/// A minimal Intel float C3D with 2 markers x 3 frames and no FORCE_PLATFORM group.
fn no_plates_c3d() -> Vec<u8> {
    let mut p: Vec<u8> = vec![1, 0x50, 1, 84];
    let item = |p: &mut Vec<u8>, gid: i8, name: &str, body: &[u8]| {
        p.push(name.len() as u8);
        p.push(gid as u8);
        p.extend(name.as_bytes());
        p.extend(((2 + body.len()) as i16).to_le_bytes());
        p.extend(body);
    };
    item(&mut p, -1, "POINT", &[0]);
    item(&mut p, 1, "USED", &[2, 0, 2, 0, 0]);
    item(&mut p, 1, "SCALE", &[4, 0, 0, 0, 0x80, 0xbf, 0]);
    item(&mut p, 1, "RATE", &[4, 0, 0, 0, 0xc8, 0x42, 0]);
    item(&mut p, 1, "LABELS", &[0xff, 2, 1, 2, b'A', b'B', 0]);
    item(&mut p, 1, "UNITS", &[0xff, 1, 2, b'm', b'm', 0]);
    item(&mut p, -2, "ANALOG", &[0]);
    item(&mut p, 2, "USED", &[2, 0, 0, 0, 0]);
    p.extend([0, 0]);
    p.resize(512, 0);
    let mut h = vec![0u8; 512];
    h[0] = 2;
    h[1] = 0x50;
    h[2..4].copy_from_slice(&2u16.to_le_bytes());
    h[6..8].copy_from_slice(&1u16.to_le_bytes());
    h[8..10].copy_from_slice(&3u16.to_le_bytes());
    h[12..16].copy_from_slice(&(-1.0f32).to_le_bytes());
    h[16..18].copy_from_slice(&3u16.to_le_bytes());
    h[20..24].copy_from_slice(&100f32.to_le_bytes());
    h.extend(p);
    for f in 0..3 {
        for m in 0..2 {
            for v in [f as f32 * 10.0, m as f32, 900.0, 0.0] {
                h.extend(v.to_le_bytes());
            }
        }
    }
    h
}

#[test]
fn no_plates_gives_the_trc_and_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("noplates.c3d");
    std::fs::write(&src, no_plates_c3d()).unwrap();
    let out = dir.path().join("os");
    // two markers say nothing about the vertical: an error naming the file, nothing written
    let e = convert_opensim(&src, &out, &OpenSimOptions::default()).unwrap_err().to_string();
    assert!(e.contains("noplates.c3d"), "{e}");
    assert!(!out.exists());
    let opts = OpenSimOptions { vertical: Some("+z".into()), forward: Some("+x".into()), ..OpenSimOptions::default() };
    let r = convert_opensim(&src, &out, &opts).unwrap();
    assert!(r.report.contains("no force platforms: no forces"), "{}", r.report);
    let names: Vec<String> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    let mut names = names;
    names.sort();
    assert_eq!(names, ["noplates.trc", "summary.json"]);
    // lab (x, y, z) = (forward, left, up) → OpenSim (x, z_up → y, −y → z)
    let m = trc::read(&out.join("noplates.trc")).unwrap();
    let b = m.marker("B").unwrap();
    assert!((b[2][0] - 0.02).abs() < 1e-12 && (b[2][1] - 0.9).abs() < 1e-12 && (b[2][2] + 0.001).abs() < 1e-12, "{:?}", b[2]);
    // a re-run into its own output folder replaces it
    convert_opensim(&src, &out, &opts).unwrap();
    assert!(out.join("noplates.trc").is_file());
}

#[test]
fn nothing_is_written_on_error() {
    let Some(p) = data("c3d/c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d") else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("os");
    let empty = |o: &Path| !o.exists() && std::fs::read_dir(dir.path()).unwrap().count() == 0;
    let e = convert_opensim(&p, &out, &OpenSimOptions { vertical: Some("up".into()), ..OpenSimOptions::default() }).unwrap_err().to_string();
    assert!(e.contains("--vertical up") && e.contains("+x, -x"), "{e}");
    assert!(empty(&out), "nothing may be written");
    let e = convert_opensim(&p, &out, &OpenSimOptions { right_body: "calcn r".into(), ..OpenSimOptions::default() }).unwrap_err().to_string();
    assert!(e.contains("--right-body"), "{e}");
    assert!(empty(&out));
    let e = convert_opensim(&p, &out, &OpenSimOptions { threshold_n: -1.0, ..OpenSimOptions::default() }).unwrap_err().to_string();
    assert!(e.contains("threshold"), "{e}");
    assert!(empty(&out));
    // the forward axis along the vertical is contradictory
    let e = convert_opensim(&p, &out, &OpenSimOptions { vertical: Some("+z".into()), forward: Some("-z".into()), ..OpenSimOptions::default() }).unwrap_err().to_string();
    assert!(e.contains("Walking01"), "{e}");
    assert!(empty(&out));
    let e = convert_opensim(&dir.path().join("absent.c3d"), &out, &OpenSimOptions::default()).unwrap_err().to_string();
    assert!(e.contains("absent.c3d"), "{e}");
    assert!(empty(&out));
    // a folder of the user's own files is not overwritten, and is left as it was
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("mine.txt"), "keep").unwrap();
    let e = convert_opensim(&p, &out, &OpenSimOptions::default()).unwrap_err().to_string();
    assert!(e.contains("not a myodyn output"), "{e}");
    let names: Vec<_> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, ["mine.txt"]);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no staging folder left behind");
}

#[test]
fn convert_refuses_mot_without_plates_before_writing() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("noplates.c3d");
    std::fs::write(&src, no_plates_c3d()).unwrap();
    let (t, m) = (dir.path().join("a.trc"), dir.path().join("b.mot"));
    let e = convert_lab(&src, Some(&t), Some(&m), 20.0).unwrap_err().to_string();
    assert!(e.contains("no force platforms") && e.contains("drop --mot"), "{e}");
    assert!(!t.exists() && !m.exists(), "nothing may be written");
    // without --mot the markers convert
    let r = convert_lab(&src, Some(&t), None, 20.0).unwrap();
    assert!(r.contains("2 markers x 3 frames"), "{r}");
    assert_eq!(trc::read(&t).unwrap().labels, ["A", "B"]);
}

/// The Qualisys sample's Kistler plates (ORIGIN stored with az0 > 0): with a and b kept and az0
/// negated, each plate's centre of pressure lies under a foot, plate 1 the right's and plate 2
/// the left's (read as ezc3d does, with a and b negated too, plate 1 was struck by neither foot);
/// the zero-filled marker samples are missing, so the walk is straight (no 175° turn).
#[test]
fn qualisys_kistler_plates_are_under_the_feet() {
    let Some(p) = data("c3d/c3dorg_sample26_Qualisys_Capture0002.c3d") else { return };
    let o = convert(&p, &OpenSimOptions::default());
    let feet = o.summary["contacts"].as_array().expect("contacts");
    let side_of = |plate: u64| feet.iter().find(|c| c["plate"] == plate && c["used"] == true).map(|c| c["side"].as_str().unwrap().to_string());
    assert_eq!(side_of(1).as_deref(), Some("right"), "{feet:?}");
    assert_eq!(side_of(2).as_deref(), Some("left"), "{feet:?}");
    let w = o.summary["warnings"].as_array().unwrap();
    assert!(!w.iter().any(|w| w.as_str().unwrap().contains("struck by neither") || w.as_str().unwrap().contains("turns by")), "{w:?}");
}
