//! body44 on the real vertical jump (Helen Hayes full-body markers, two type-4 plates):
//! lengths constant after the consistency step, plausible mass from impulse–momentum, sagittal
//! torques dominate (seed 002), outputs written. Skipped if ../shared/data is absent.

use myodyn_natural3d::jump::{run_jump, sum_abs_by_suffix, write_outputs, JumpOptions};
use std::path::PathBuf;

fn data() -> Option<PathBuf> {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/jump/vertical_jump_sample_jump2.c3d"
    ));
    if p.exists() {
        Some(p)
    } else {
        println!("SKIPPED (data absent): {}", p.display());
        None
    }
}

#[test]
fn jump_full_body_torques() {
    let Some(p) = data() else { return };
    let r = run_jump(&p, &JumpOptions::default()).unwrap();
    println!(
        "mass {} kg ({}), height {} m",
        r.mass_kg, r.mass_source, r.height_estimate_m
    );
    println!(
        "lengths before {} after {}",
        r.length_variation_before, r.length_variation_after
    );
    assert_eq!(r.model.n_dof, 44);
    assert_eq!(r.model.bodies.len(), 16);
    // the right heel/toe markers of this trial move with the shank (the toe goes below the
    // floor); the left ones are on a foot
    let [fr, fl] = r.foot_checks;
    println!("foot checks: right {fr:?}, left {fl:?}");
    assert!(!fr.plausible() && fr.toe_min_height_m < -0.005, "{fr:?}");
    assert!(fl.plausible() && fl.ankle_angle_range_rad > 0.3, "{fl:?}");
    assert!(
        r.length_variation_before > 1e-3,
        "{}",
        r.length_variation_before
    );
    assert!(
        r.length_variation_after < 1e-9,
        "{}",
        r.length_variation_after
    );
    let (to, land) = r.take_off_landing_s;
    assert!((to - 0.6917).abs() < 1e-3 && (land - 1.1833).abs() < 1e-3);
    let nf = r.time.len();
    let push: Vec<usize> = (0..nf)
        .filter(|&f| r.time[f] > r.lowest_com_s && r.time[f] < to)
        .collect();
    let sag = sum_abs_by_suffix(
        &r,
        &[
            "hip_r_flexion",
            "hip_l_flexion",
            "knee_r_flexion",
            "knee_l_flexion",
            "ankle_r_dorsiflexion",
            "ankle_l_dorsiflexion",
        ],
    );
    let oop = sum_abs_by_suffix(
        &r,
        &[
            "hip_r_adduction",
            "hip_l_adduction",
            "hip_r_rotation",
            "hip_l_rotation",
            "ankle_r_inversion",
            "ankle_l_inversion",
        ],
    );
    let (s, o): (f64, f64) = push
        .iter()
        .map(|&f| (sag[f], oop[f]))
        .fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
    println!(
        "push-off frames {}: sagittal {s}, out of plane {o}",
        push.len()
    );
    // seed 002: the sagittal-plane torques dominate
    assert!(
        push.len() > 20 && s > 3.0 * o,
        "sagittal {s} vs out-of-plane {o}"
    );
    assert!(r.mass_kg > 45.0 && r.mass_kg < 90.0, "mass {}", r.mass_kg);
    for (n, c) in r.moment_columns.iter().zip(&r.moments) {
        let pk = c.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        println!("{n:28} peak {:8.3} N m/kg", pk / r.mass_kg);
    }
    let col = |n: &str| r.reaction_columns.iter().position(|c| c == n).unwrap();
    let res = col("lower_torso_residual_fy");
    let bw = 9.81 * r.mass_kg;
    let flight: Vec<usize> = (0..nf)
        .filter(|&f| r.time[f] > to + 0.05 && r.time[f] < land - 0.05)
        .collect();
    let rf = flight
        .iter()
        .map(|&f| r.reactions[res][f].abs())
        .fold(0.0, f64::max);
    let rs = push
        .iter()
        .map(|&f| r.reactions[res][f].abs())
        .fold(0.0, f64::max);
    println!(
        "residual fy max: flight {} BW, push-off {} BW",
        rf / bw,
        rs / bw
    );
    assert!(rf < 0.5 * bw && rs < 0.5 * bw, "pelvis residual too large");
    let dir = std::env::temp_dir().join(format!("natural3d_jump_{}", std::process::id()));
    write_outputs(&r, &dir).unwrap();
    for f in [
        "joint_moments.csv",
        "joint_reactions.csv",
        "summary.json",
        "torques_lower_limb_per_kg.svg",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
}
