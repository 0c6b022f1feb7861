//! Static Optimization on the generic Rajagopal2016 (80 Millard2012 muscles over wrapping
//! surfaces, patella couplers, locked wrists, the model's 17 CoordinateActuators) with the
//! pipeline's RRA actuator file (reserves at 20 N·m per control) against OpenSim 4.6 on the same
//! inputs (goldens and motion from `tools/golden/osim_so_rajagopal.py`, 0.6–0.7 s, no loads).
//! Also pins two ways OpenSim's AnalyzeTool reads an actuator file: elements named like a model
//! force are skipped (the file's `elbow_flex_r` …), and pelvis PointActuators without
//! `force_is_global` push along ground directions.
use myodyn_osim::{run_id, ActuatorSet, CoordinateTable, IdOptions, OsimModel, Processing, SoOptions, StaticOptimization};
use std::path::PathBuf;

fn corr(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    sab / (saa * sbb).sqrt()
}

/// `xml` with the `<optimal_force>` of every `<CoordinateActuator>` element set to `value`.
fn reserves_at(xml: &str, value: &str) -> String {
    let mut out = String::new();
    let mut rest = xml;
    while let Some(a) = rest.find("<CoordinateActuator ") {
        let b = a + rest[a..].find("</CoordinateActuator>").unwrap();
        let block = &rest[a..b];
        let (i, j) = (block.find("<optimal_force>").unwrap(), block.find("</optimal_force>").unwrap());
        out.push_str(&rest[..a]);
        out.push_str(&block[..i + "<optimal_force>".len()]);
        out.push_str(value);
        out.push_str(&block[j..]);
        rest = &rest[b..];
    }
    out.push_str(rest);
    out
}

#[test]
fn rajagopal_so_matches_opensim() {
    let path = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/opensim-models/Models/Rajagopal/Rajagopal2016.osim"));
    if !path.exists() {
        println!("SKIPPED (data absent): {}", path.display());
        return;
    }
    let golden = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden"));
    let model = OsimModel::from_file(&path).unwrap();
    let st = myodyn_mocap::sto::read(&golden.join("rajagopal_motion.mot")).unwrap();
    let (coords, _) = CoordinateTable::from_storage(&model, &st).unwrap();
    let id = run_id(&model, &coords, None, &IdOptions { processing: Processing::OpenSim { cutoff_hz: Some(6.0) } }).unwrap();
    // The pipeline's RRA actuators with each CoordinateActuator's optimal_force set to 20 (as the
    // golden script does), read from the shared file.
    let rra = path.parent().unwrap().join("../../Pipelines/Rajagopal/RRA/walk/rra_actuators.xml");
    let acts = ActuatorSet::from_str_named(&reserves_at(&std::fs::read_to_string(&rra).unwrap(), "20"), "rra_actuators.xml", &model).unwrap();
    let skipped: Vec<&str> = acts.warnings.iter().map(|w| w.name.as_str()).collect();
    assert_eq!(skipped, ["elbow_flex_r", "pro_sup_r", "elbow_flex_l", "pro_sup_l"]);
    let so = StaticOptimization::new(&model, &acts);
    let r = so.run(&id, None, &SoOptions::default()).unwrap();
    let g = myodyn_mocap::sto::read(&golden.join("osim_so_rajagopal.sto")).unwrap();
    let ga = myodyn_mocap::sto::read(&golden.join("osim_so_rajagopal_activation.sto")).unwrap();
    let frames: Vec<usize> = g
        .time
        .iter()
        .map(|t| r.time.iter().position(|x| (x - t).abs() < 1e-6).unwrap_or_else(|| panic!("no frame at t = {t}")))
        .collect();
    assert!(frames.iter().all(|&f| r.solved[f]), "{:?}", r.failures);
    let col = |label: &str| r.labels.iter().position(|l| l == label).unwrap_or_else(|| panic!("no column {label}"));
    let (mut worst_r, mut worst_rms, mut checked) = ((1.0f64, String::new()), (0.0f64, String::new()), 0);
    for (k, label) in r.labels.iter().enumerate().take(r.n_muscles) {
        let o = g.column(label).unwrap();
        let mine: Vec<f64> = frames.iter().map(|&f| r.forces[k][f]).collect();
        let fmax = model.muscles.iter().find(|m| &m.name == label).unwrap().max_isometric_force;
        let peak = o.iter().cloned().fold(0.0, f64::max);
        let rms = (mine.iter().zip(o).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / o.len() as f64).sqrt() / fmax;
        if peak > 0.05 * fmax {
            checked += 1;
            let c = corr(&mine, o);
            if c < worst_r.0 {
                worst_r = (c, label.clone());
            }
        }
        if rms > worst_rms.0 {
            worst_rms = (rms, label.clone());
        }
    }
    // Pelvis residuals (ground directions) and the model's elbow actuator (10 N·m per control,
    // not the file's 20): forces and controls as OpenSim's.
    let mut worst_act = (0.0f64, String::new());
    for label in ["FX", "FY", "FZ", "MX", "MY", "MZ", "elbow_flex_r", "pro_sup_l", "lumbar_ext"] {
        let (k, o, oa) = (col(label), g.column(label).unwrap(), ga.column(label).unwrap());
        for (i, &f) in frames.iter().enumerate() {
            let d = (r.forces[k][f] - o[i]).abs() / o[i].abs().max(1.0);
            let da = (r.activations[k][f] - oa[i]).abs() / oa[i].abs().max(1.0);
            if d.max(da) > worst_act.0 {
                worst_act = (d.max(da), label.to_string());
            }
        }
    }
    println!(
        "{checked} muscles above 5 % of Fmax; worst r = {:.4} ({}), worst RMS {:.3} % of Fmax ({}); actuators worst relative difference {:.2e} ({})",
        worst_r.0, worst_r.1, 100.0 * worst_rms.0, worst_rms.1, worst_act.0, worst_act.1
    );
    // Measured: 14 muscles, worst r 0.9979, RMS <= 0.15 % of F_max; actuators within 2.9e-4
    // (a body-frame FX is 65× off; the file's 20 N·m elbow would halve its control). Muscle-shared
    // reserves such as hip_flexion_r differ by 1 %: OpenSim's optimizer stops at its 1e-4 criterion.
    assert!(checked >= 10, "{checked}");
    assert!(worst_r.0 >= 0.99 && worst_rms.0 <= 0.01, "{worst_r:?} {worst_rms:?}");
    assert!(worst_act.0 <= 1e-3, "{worst_act:?}");
}
