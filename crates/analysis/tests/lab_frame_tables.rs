//! Issue 13, the lab frame of TRC + force-table inputs: Winter's walk written in other lab axes
//! (Z up and walking along −X; Y up and walking diagonally, 30° off the axes) gives the joint
//! moments of the original file, because the frame found from the data (the table's mean
//! loaded force for up, the hip's travel for forward) rotates markers and forces back together.
use crate::common;
use common::data;
use myodyn_analysis::runner;
use myodyn_analysis::study::Study;
use myodyn_mocap::{MarkerSet, Storage};
use std::path::{Path, PathBuf};



fn study(trc: &Path, mot: &Path, extra: &str) -> String {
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
free_moment = "ground_torque_z"
{extra}
[output]
plots = false
"#,
        trc.display(),
        mot.display()
    )
}

/// Run; (joint_moments.csv text, summary.json).
fn run(dir: &Path, text: &str) -> Result<(String, serde_json::Value), String> {
    let p = dir.join("study.toml");
    std::fs::write(&p, text).unwrap();
    let out = dir.join("out");
    let _ = std::fs::remove_dir_all(&out);
    Study::load(&p).and_then(|s| runner::run(&s, &p, &out, None)).map_err(|e| e.to_string())?;
    let s = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    Ok((std::fs::read_to_string(out.join("joint_moments.csv")).unwrap(), s))
}

fn rot(q: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    let mut o = [0.0; 3];
    for i in 0..3 {
        for j in 0..3 {
            if q[i][j] != 0.0 {
                o[i] += q[i][j] * v[j];
            }
        }
    }
    o
}

/// Winter's files with every position, force, point and torque mapped by `q` (original
/// x forward, y up, z right → new lab axes).
fn rotated_copy(dir: &Path, trc: &Path, mot: &Path, q: &[[f64; 3]; 3]) -> (PathBuf, PathBuf) {
    let mut m: MarkerSet = myodyn_mocap::trc::read(trc).unwrap();
    for t in &mut m.positions {
        for p in t.iter_mut() {
            *p = rot(q, *p);
        }
    }
    let tp = dir.join("walk_rot.trc");
    myodyn_mocap::trc::write(&tp, &m, "m").unwrap();
    let mut st: Storage = myodyn_mocap::sto::read(mot).unwrap();
    for base in ["ground_force_v", "ground_force_p", "ground_torque_"] {
        let k: Vec<usize> = ["x", "y", "z"].iter().map(|a| st.index_of(&format!("{base}{a}")).unwrap()).collect();
        for r in 0..st.n_rows() {
            let v = rot(q, [st.columns[k[0]][r], st.columns[k[1]][r], st.columns[k[2]][r]]);
            for c in 0..3 {
                st.columns[k[c]][r] = v[c];
            }
        }
    }
    let mp = dir.join("walk_grf_rot.mot");
    myodyn_mocap::sto::write(&mp, &st).unwrap();
    (tp, mp)
}

fn columns(csv: &str) -> Vec<Vec<f64>> {
    let rows: Vec<Vec<f64>> = csv.lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    (0..rows[0].len()).map(|c| rows.iter().map(|r| r[c]).collect()).collect()
}

#[test]
fn winter_walk_in_other_lab_axes_gives_the_same_moments() {
    let (Some(trc), Some(mot)) = (data("winter-gait/walk.trc"), data("winter-gait/walk_grf.mot")) else { return };
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    // the original, written through the same writers (metres), as the reference
    let ident = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let (t0, m0) = rotated_copy(d, &trc, &mot, &ident);
    let (ref_csv, ref_sum) = run(d, &study(&t0, &m0, "")).unwrap();
    assert_eq!(ref_sum["lab_frame"]["rotated"], false, "{}", ref_sum["lab_frame"]);
    let ref_cols = columns(&ref_csv);

    // Z up, walking along −X: (x, y, z) → (−x, z, y); the frame is found and snapped exactly
    let q = [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]];
    let d1 = d.join("zup");
    std::fs::create_dir_all(&d1).unwrap();
    let (t1, m1) = rotated_copy(&d1, &trc, &mot, &q);
    let (csv, sum) = run(&d1, &study(&t1, &m1, "")).unwrap();
    let desc = sum["lab_frame"]["description"].as_str().unwrap();
    assert!(desc.starts_with("forward -x") && desc.contains("up +z"), "{desc}");
    assert_eq!(csv, ref_csv, "a signed permutation of the axes is undone exactly");
    // the same with the axes given
    let (csv, _) = run(&d1, &study(&t1, &m1, "[lab]\nvertical = \"+z\"\nforward = \"-x\"\n")).unwrap();
    assert_eq!(csv, ref_csv);
    // a wrong explicit vertical is an error naming the file's up axis
    let e = run(&d1, &study(&t1, &m1, "[lab]\nvertical = \"+y\"\n")).unwrap_err();
    assert!(e.contains("vertical") && e.contains("+z"), "{e}");

    // Y up, walking 30° off +x about the vertical: not snapped, rotated back to 1e-9
    let a = 30f64.to_radians();
    let q = [[a.cos(), 0.0, a.sin()], [0.0, 1.0, 0.0], [-a.sin(), 0.0, a.cos()]];
    let d2 = d.join("diag");
    std::fs::create_dir_all(&d2).unwrap();
    let (t2, m2) = rotated_copy(&d2, &trc, &mot, &q);
    let (csv, sum) = run(&d2, &study(&t2, &m2, "")).unwrap();
    assert_eq!(sum["lab_frame"]["rotated"], true);
    assert_eq!(sum["lab_frame"]["source"], "Auto", "{}", sum["lab_frame"]);
    let fwd: Vec<f64> = sum["lab_frame"]["forward_lab"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!((fwd[0] - a.cos()).abs() < 1e-9 && (fwd[2] + a.sin()).abs() < 1e-9, "{fwd:?}");
    let cols = columns(&csv);
    for (c, (x, y)) in cols.iter().zip(&ref_cols).enumerate() {
        let scale = y.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let worst = x.iter().zip(y).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
        assert!(worst <= 1e-9 * scale, "column {c}: {worst}");
    }
}
