//! Same q, u, udot → same generalized forces as OpenSim 4.6's InverseDynamicsSolver
//! (golden file from tools/golden/osim_id.py; muscles disabled, no external loads).
use myodyn_osim::{Dynamics, OsimModel};
use std::path::PathBuf;

#[test]
fn generalized_forces_match_opensim_inverse_dynamics_solver() {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/opensim-gait10dof18musc/subject01.osim"
    ));
    if !p.exists() {
        println!("SKIPPED (data absent): {}", p.display());
        return;
    }
    let model = OsimModel::from_file(&p).unwrap();
    let text = include_str!("golden/osim_id_gait10dof.txt");
    let names: Vec<&str> = text
        .lines()
        .find_map(|l| l.strip_prefix("# coordinates (coordinate-set order): "))
        .expect("coordinate line")
        .split_whitespace()
        .collect();
    let idx: Vec<usize> = names
        .iter()
        .map(|n| model.coordinate_index(n).expect("coordinate in model"))
        .collect();
    let nc = model.coordinates.len();
    let data: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("frame"))
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(data.len() % 4, 0);
    assert!(data.len() >= 20, "at least 5 frames");
    let mut d = Dynamics::new(&model);
    let mut tau = vec![0.0; nc];
    let mut worst: f64 = 0.0;
    for f in data.chunks(4) {
        let mut q = vec![0.0; nc];
        let mut u = vec![0.0; nc];
        let mut a = vec![0.0; nc];
        for (k, &i) in idx.iter().enumerate() {
            q[i] = f[0][k];
            u[i] = f[1][k];
            a[i] = f[2][k];
        }
        d.kinematics(&q, &u, &a);
        d.inverse_dynamics(&[], &mut tau);
        for (k, &i) in idx.iter().enumerate() {
            let diff = (tau[i] - f[3][k]).abs();
            worst = worst.max(diff);
            assert!(
                diff < 1e-6,
                "{}: myodyn {} OpenSim {}",
                names[k],
                tau[i],
                f[3][k]
            );
        }
    }
    println!("worst |Δτ| vs OpenSim InverseDynamicsSolver: {worst:.3e}");
}
