//! Inverse dynamics on OpenSim's gait10dof18musc walking trial against OpenSim's reference.
use myodyn_osim::{run_id, CoordinateTable, ExternalLoads, IdOptions, OsimModel, Processing};
use std::path::{Path, PathBuf};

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

/// Per-column RMS difference against the reference, rows matched by index.
fn compare(dir: &Path, processing: Processing) -> Vec<(String, f64, f64)> {
    let model = OsimModel::from_file(dir.join("subject01.osim")).unwrap();
    let st = myodyn_mocap::sto::read(&dir.join("reference/IK/subject01_walk_IK.mot")).unwrap();
    let (coords, missing) = CoordinateTable::from_storage(&model, &st).unwrap();
    assert!(missing.is_empty(), "{missing:?}");
    let loads = ExternalLoads::from_file(
        dir.join("ExperimentalData/subject01_walk_grf.xml"),
        None,
        &model,
    )
    .unwrap();
    let res = run_id(&model, &coords, Some(&loads), &IdOptions { processing }).unwrap();
    let reference =
        myodyn_mocap::sto::read(&dir.join("reference/ID/Results/subject01_walk_ID.sto")).unwrap();
    assert_eq!(res.time.len(), reference.time.len(), "row count");
    let mut out = Vec::new();
    for (ci, label) in reference.labels.iter().enumerate() {
        let mine = res
            .column(label)
            .unwrap_or_else(|| panic!("missing column {label}"));
        let r = &reference.columns[ci];
        let n = r.len() as f64;
        let rms = (mine
            .iter()
            .zip(r)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            / n)
            .sqrt();
        let maxabs = mine
            .iter()
            .zip(r)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        out.push((label.clone(), rms, maxabs));
    }
    // Row times agree with the reference's (OpenSim's resampled grid) for OpenSim processing.
    if matches!(processing, Processing::OpenSim { .. }) {
        for (a, b) in res.time.iter().zip(&reference.time) {
            assert!((a - b).abs() < 1e-7, "time {a} vs reference {b}");
        }
    }
    out
}

#[test]
fn opensim_processing_matches_reference_id() {
    let Some(dir) = data_dir() else { return };
    let cols = compare(
        &dir,
        Processing::OpenSim {
            cutoff_hz: Some(6.0),
        },
    );
    for (l, rms, mx) in &cols {
        println!("{l:28} rms {rms:.5}  max {mx:.5}");
    }
    for (l, rms, _) in &cols {
        let tol = if l.ends_with("_force") { 0.2 } else { 0.05 };
        assert!(*rms <= tol, "{l}: RMS {rms} > {tol}");
        // Achieved here: <= 1e-4 (the reference is printed with 8 digits); guard it.
        assert!(*rms <= 1e-3, "{l}: RMS {rms} regressed above 1e-3");
    }
}

#[test]
fn project_processing_close_to_reference_id() {
    let Some(dir) = data_dir() else { return };
    let cols = compare(&dir, Processing::Project { cutoff_hz: 6.0 });
    for (l, rms, mx) in &cols {
        println!("{l:28} rms {rms:.4}  max {mx:.4}");
    }
    for (l, rms, _) in &cols {
        let tol = if l.ends_with("_force") { 15.0 } else { 3.0 };
        assert!(*rms <= tol, "{l}: RMS {rms} > {tol}");
    }
}
