//! The rigid-tendon capacity Static Optimization divides by, against OpenSim 4.6's
//! `calcInextensibleTendonActiveFiberForce(state, 1)` at the path length and speed OpenSim used
//! (golden from `tools/golden/osim_capacity.py`): Rajagopal2016 (Millard, non-default curves)
//! and gait2392 (Thelen2003, Af 0.3, Flen 1.8), fast shortening and lengthening included.
use myodyn_osim::{MuscleModel, OsimModel};
use std::collections::HashMap;
use std::path::PathBuf;

const MODELS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/opensim-models/Models");

/// Reads a model (Rajagopal2016's wrist `UniversalJoint`s are supported as they are).
fn load(rel: &str) -> Option<OsimModel> {
    let path = format!("{MODELS}/{rel}");
    let Ok(xml) = std::fs::read_to_string(&path) else {
        println!("SKIPPED (data absent): {path}");
        return None;
    };
    Some(OsimModel::from_str_named(&xml, &path).unwrap())
}

#[test]
fn rigid_tendon_capacity_matches_opensim() {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/osim_capacity.csv"));
    let text = std::fs::read_to_string(p).unwrap();
    let mut models: HashMap<&str, (OsimModel, Vec<MuscleModel>)> = HashMap::new();
    for (tag, rel) in [("rajagopal", "Rajagopal/Rajagopal2016.osim"), ("gait2392_thelen", "Gait2392_Simbody/gait2392_thelen2003muscle.osim")] {
        let Some(m) = load(rel) else { return };
        let mm = m.muscles.iter().map(|x| MuscleModel::new(x).unwrap()).collect();
        models.insert(tag, (m, mm));
    }
    let mut worst: HashMap<&str, (f64, String)> = HashMap::new();
    let mut n = 0;
    let (mut vmin, mut vmax) = (0.0f64, 0.0f64);
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (model, mm) = &models[f[0]];
        let i = model.muscles.iter().position(|m| m.name == f[2]).unwrap();
        let (l, v, cap): (f64, f64, f64) = (f[3].parse().unwrap(), f[4].parse().unwrap(), f[5].parse().unwrap());
        let (mine, ln, vn, _) = mm[i].rigid_tendon_capacity(l, v);
        let e = (mine - cap).abs() / model.muscles[i].max_isometric_force;
        (vmin, vmax) = (vmin.min(vn), vmax.max(vn));
        let w = worst.entry(if f[0] == "rajagopal" { "rajagopal" } else { "gait2392_thelen" }).or_insert((0.0, String::new()));
        if e > w.0 {
            *w = (e, format!("pose {} {}: l̃ {ln:.3} ṽ {vn:.3}: myodyn {mine} OpenSim {cap}", f[1], f[2]));
        }
        n += 1;
    }
    assert!(n > 1300);
    println!("normalised fibre velocities from {vmin:.2} to {vmax:.2}");
    for (k, (e, at)) in &worst {
        println!("{k}: worst |ΔF₀|/F_max {e:.2e} ({at})");
    }
    for (k, (e, at)) in &worst {
        assert!(*e < 1e-9, "{k}: {at}");
    }
}
