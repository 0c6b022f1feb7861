//! Inverse kinematics from `subject01_walk.trc` against OpenSim's `reference/IK/subject01_walk_IK.mot`.
use myodyn_osim::{run_ik, CoordinateTable, IkOptions, IkTasks, MotionType, OsimModel};
use std::path::PathBuf;

fn data_dir() -> Option<PathBuf> {
    let d = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/opensim-gait10dof18musc"
    ));
    if d.exists() {
        Some(d)
    } else {
        println!("SKIPPED (data absent): {}", d.display());
        None
    }
}

#[test]
fn ik_matches_opensim_reference() {
    let Some(dir) = data_dir() else { return };
    let model = OsimModel::from_file(dir.join("subject01.osim")).unwrap();
    let tasks = IkTasks::from_file(dir.join("IK/walk_Setup_IK.xml"), &model).unwrap();
    assert_eq!(
        tasks.markers.len(),
        31,
        "applied marker tasks in walk_Setup_IK.xml"
    );
    assert_eq!(tasks.time_range, Some([0.0, 2.5]));
    let trc = myodyn_mocap::trc::read(&dir.join("ExperimentalData/subject01_walk.trc")).unwrap();
    let t = std::time::Instant::now();
    let ik = run_ik(&model, &trc, &tasks, &IkOptions::default()).unwrap();
    let el = t.elapsed();
    let st = myodyn_mocap::sto::read(&dir.join("reference/IK/subject01_walk_IK.mot")).unwrap();
    let (reference, missing) = CoordinateTable::from_storage(&model, &st).unwrap();
    assert!(missing.is_empty());
    assert_eq!(ik.time.len(), reference.time.len());
    for (a, b) in ik.time.iter().zip(&reference.time) {
        assert!((a - b).abs() < 1e-7, "time {a} vs {b}");
    }
    let mut worst_rot: f64 = 0.0;
    let mut worst_tr: f64 = 0.0;
    for (c, co) in model.coordinates.iter().enumerate() {
        let n = ik.time.len() as f64;
        let rms = (ik.q[c]
            .iter()
            .zip(&reference.values[c])
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            / n)
            .sqrt();
        match co.motion_type {
            MotionType::Rotational => {
                println!("{:18} RMS {:.5} deg", co.name, rms.to_degrees());
                worst_rot = worst_rot.max(rms.to_degrees());
            }
            MotionType::Translational | MotionType::Coupled => {
                println!("{:18} RMS {:.5} mm", co.name, rms * 1e3);
                worst_tr = worst_tr.max(rms * 1e3);
            }
        }
    }
    let mean_rms = ik.rms_error.iter().sum::<f64>() / ik.rms_error.len() as f64;
    println!(
        "worst RMS: {worst_rot:.5} deg, {worst_tr:.5} mm; mean weighted marker RMS {:.2} mm; \
         {} frames in {:?} ({} iterations max)",
        mean_rms * 1e3,
        ik.time.len(),
        el,
        ik.iterations.iter().max().unwrap()
    );
    assert!(worst_rot <= 0.2, "rotational RMS {worst_rot} deg > 0.2");
    assert!(worst_tr <= 1.0, "translational RMS {worst_tr} mm > 1");
}

#[test]
fn ik_errors_name_the_problem() {
    let Some(dir) = data_dir() else { return };
    let model = OsimModel::from_file(dir.join("subject01.osim")).unwrap();
    let mut trc =
        myodyn_mocap::trc::read(&dir.join("ExperimentalData/subject01_walk.trc")).unwrap();
    // No task marker in the file.
    let tasks = IkTasks {
        markers: vec![myodyn_osim::MarkerTask {
            marker: "Nope".into(),
            weight: 1.0,
        }],
        ..Default::default()
    };
    let e = run_ik(&model, &trc, &tasks, &IkOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("no marker task"), "{e}");
    // A frame with every marker missing.
    for p in trc.positions.iter_mut() {
        p[3] = [f64::NAN; 3];
    }
    let tasks = IkTasks::all_markers(&model);
    let e = run_ik(&model, &trc, &tasks, &IkOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("frame 4"), "{e}");
    // Bad weight in a setup file.
    let xml = r#"<OpenSimDocument><IKTaskSet><objects><IKMarkerTask name="R.Heel"><apply>true</apply><weight>-2</weight></IKMarkerTask></objects></IKTaskSet></OpenSimDocument>"#;
    let e = IkTasks::from_str_named(xml, "setup.xml", &model)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("setup.xml:1") && e.contains("R.Heel") && e.contains("-2"),
        "{e}"
    );
}
