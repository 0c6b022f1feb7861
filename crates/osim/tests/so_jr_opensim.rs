//! Static Optimization (p = 2, the example's reserve actuators) and JointReaction against
//! OpenSim 4.6 run on the same inputs (golden files from `tools/golden/osim_so_jr.py`).
use myodyn_osim::{
    run_id, ActuatorSet, CoordinateTable, ExternalLoads, IdOptions, OsimModel, Processing,
    SoOptions, StaticOptimization,
};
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

fn golden(name: &str) -> myodyn_mocap::Storage {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden")).join(name);
    myodyn_mocap::sto::read(&p).unwrap()
}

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
fn so_and_jr_match_opensim() {
    let Some(dir) = data_dir() else { return };
    let model = OsimModel::from_file(dir.join("subject01.osim")).unwrap();
    let st = myodyn_mocap::sto::read(&dir.join("reference/IK/subject01_walk_IK.mot")).unwrap();
    let (coords, _) = CoordinateTable::from_storage(&model, &st).unwrap();
    let loads = ExternalLoads::from_file(
        dir.join("ExperimentalData/subject01_walk_grf.xml"),
        None,
        &model,
    )
    .unwrap();
    let t = std::time::Instant::now();
    let id = run_id(
        &model,
        &coords,
        Some(&loads),
        &IdOptions {
            processing: Processing::OpenSim {
                cutoff_hz: Some(6.0),
            },
        },
    )
    .unwrap();
    let acts = ActuatorSet::from_file(dir.join("gait10dof_Reserve_Actuators.xml"), &model).unwrap();
    assert_eq!(acts.actuators.len(), 10);
    let none = ActuatorSet::default();
    let e = StaticOptimization::new(&model, &none)
        .run(&id, Some(&loads), &SoOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("pelvis_tilt") && e.contains("no muscle and no actuator"),
        "{e}"
    );
    let so = StaticOptimization::new(&model, &acts);
    assert!(so.warnings.is_empty(), "{:?}", so.warnings);
    let r = so.run(&id, Some(&loads), &SoOptions::default()).unwrap();
    let el = t.elapsed();
    assert!(r.failures.is_empty(), "unsolved frames: {:?}", r.failures);
    let g = golden("osim_so_forces.sto");
    assert_eq!(g.time.len(), r.time.len());
    let mut checked = 0;
    let mut worst = (1.0, String::new());
    for (k, label) in r.labels.iter().enumerate().take(r.n_muscles) {
        let o = g.column(label).unwrap();
        let peak = o.iter().cloned().fold(0.0, f64::max);
        let fmax = model
            .muscles
            .iter()
            .find(|m| &m.name == label)
            .unwrap()
            .max_isometric_force;
        let c = corr(&r.forces[k], o);
        let rms = (r.forces[k]
            .iter()
            .zip(o)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            / o.len() as f64)
            .sqrt();
        println!(
            "{label:14} r = {c:.4}  RMS diff {rms:8.2} N  OpenSim peak {peak:8.1} N (Fmax {fmax})"
        );
        if peak > 0.05 * fmax {
            checked += 1;
            if c < worst.0 {
                worst = (c, label.clone());
            }
        }
    }
    for (k, label) in r.labels.iter().enumerate().skip(r.n_muscles) {
        let o = g.column(label).unwrap();
        let rms = (r.forces[k]
            .iter()
            .zip(o)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            / o.len() as f64)
            .sqrt();
        println!("{label:26} RMS diff {rms:8.3}");
    }
    println!(
        "SO+ID {} frames in {el:?}; worst r = {:.4} ({}) over {checked} muscles",
        r.time.len(),
        worst.0,
        worst.1
    );
    assert!(checked >= 12, "only {checked} muscles above 5 % of Fmax");
    // With OpenSim's own Millard curves (and its pennation projection) the agreement is
    // r >= 0.9994 and RMS <= 1 N (was r >= 0.96, RMS <= 52 N with the De Groote fit).
    assert!(
        worst.0 >= 0.998,
        "muscle {} correlates r = {}",
        worst.1,
        worst.0
    );

    // JointReaction with muscles, every 5th frame in the golden file.
    let jr = golden("osim_jr_muscles.sto");
    let mut worst_jr = (1.0, String::new());
    for (ci, label) in jr.labels.iter().enumerate() {
        if label.ends_with("_px") || label.ends_with("_py") || label.ends_with("_pz") {
            continue; // OpenSim's point of expression (the child frame origin)
        }
        let Some(k) = r.reaction_labels.iter().position(|l| l == label) else {
            panic!("no reaction column {label}");
        };
        let mine: Vec<f64> = (0..jr.time.len()).map(|i| r.reactions[k][5 * i]).collect();
        let o = &jr.columns[ci];
        let scale = o.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if scale < 1.0 {
            continue;
        }
        let c = corr(&mine, o);
        let rms = (mine
            .iter()
            .zip(o)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            / o.len() as f64)
            .sqrt();
        println!("{label:40} r = {c:.4} RMS {rms:8.2} (peak |OpenSim| {scale:.1})");
        if c < worst_jr.0 {
            worst_jr = (c, label.clone());
        }
    }
    println!("JR worst r = {:.4} ({})", worst_jr.0, worst_jr.1);
    assert!(
        worst_jr.0 >= 0.999,
        "reaction {} correlates r = {}",
        worst_jr.1,
        worst_jr.0
    );
}
