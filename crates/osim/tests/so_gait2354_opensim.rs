//! Static Optimization on the Gait2354 pipeline (54 Thelen2003Muscle, the pipeline's CMC
//! residual and reserve actuators) against OpenSim 4.6 on the same inputs (golden from
//! `tools/golden/osim_so_gait2354.py`, 0.8–1.18 s): checks the Thelen capacity end to end.
use myodyn_osim::{run_id, ActuatorSet, CoordinateTable, ExternalLoads, IdOptions, OsimModel, Processing, SoOptions, StaticOptimization};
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

#[test]
fn gait2354_so_matches_opensim() {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/opensim-models/Pipelines/Gait2354_Simbody"));
    if !dir.exists() {
        println!("SKIPPED (data absent): {}", dir.display());
        return;
    }
    let model = OsimModel::from_file(dir.join("OutputReference/subject01_simbody_adjusted.osim")).unwrap();
    let st = myodyn_mocap::sto::read(&dir.join("OutputReference/subject01_walk1_ik.mot")).unwrap();
    let (coords, _) = CoordinateTable::from_storage(&model, &st).unwrap();
    let loads = ExternalLoads::from_file(dir.join("subject01_walk1_grf.xml"), None, &model).unwrap();
    let id = run_id(&model, &coords, Some(&loads), &IdOptions { processing: Processing::OpenSim { cutoff_hz: Some(6.0) } }).unwrap();
    let acts = ActuatorSet::from_file(dir.join("gait2354_CMC_Actuators.xml"), &model).unwrap();
    let so = StaticOptimization::new(&model, &acts);
    let r = so.run(&id, Some(&loads), &SoOptions::default()).unwrap();
    assert!(r.failures.is_empty(), "{:?}", r.failures);
    let g = myodyn_mocap::sto::read(&PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/osim_so_gait2354.sto"))).unwrap();
    let frames: Vec<usize> = g
        .time
        .iter()
        .map(|t| r.time.iter().position(|x| (x - t).abs() < 1e-6).unwrap_or_else(|| panic!("no frame at t = {t}")))
        .collect();
    let (mut worst_r, mut worst_rms, mut checked) = ((1.0f64, String::new()), (0.0f64, String::new()), 0);
    for (k, label) in r.labels.iter().enumerate().take(r.n_muscles) {
        let o = g.column(label).unwrap();
        let mine: Vec<f64> = frames.iter().map(|&f| r.forces[k][f]).collect();
        let fmax = model.muscles.iter().find(|m| &m.name == label).unwrap().max_isometric_force;
        let peak = o.iter().cloned().fold(0.0, f64::max);
        let c = corr(&mine, o);
        let rms = (mine.iter().zip(o).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / o.len() as f64).sqrt() / fmax;
        if peak > 0.05 * fmax {
            checked += 1;
            println!("{label:14} r = {c:.4}  RMS {:.3} % of Fmax  (OpenSim peak {peak:.0} N, Fmax {fmax})", 100.0 * rms);
            if c < worst_r.0 {
                worst_r = (c, label.clone());
            }
        }
        if rms > worst_rms.0 {
            worst_rms = (rms, label.clone());
        }
    }
    println!("{checked} muscles above 5 % of Fmax; worst r = {:.4} ({}), worst RMS {:.3} % of Fmax ({})", worst_r.0, worst_r.1, 100.0 * worst_rms.0, worst_rms.1);
    assert!(checked >= 10);
    // Measured: worst r = 0.998, RMS <= 0.25 % of F_max (the judged bar is r >= 0.95, 5 %).
    assert!(worst_r.0 >= 0.995 && worst_rms.0 <= 0.01, "{worst_r:?} {worst_rms:?}");
}
