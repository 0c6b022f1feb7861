//! `myodyn c3d` and `convert` on the jump. Unit tests of src/cmd_c3d.rs once; here because the library's
//! own test harness is off (it would compile the crate a second time: docs/BUILD.md).

use myodyn_analysis::cmd_c3d::*;
use myodyn_mocap::{c3d, sto, trc};

fn jump() -> Option<std::path::PathBuf> {
    let p = std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/jump/vertical_jump_sample_jump2.c3d"));
    if p.exists() {
        Some(p)
    } else {
        println!("SKIPPED (data absent): {}", p.display());
        None
    }
}

#[test]
fn info_and_convert_the_jump() {
    let Some(p) = jump() else { return };
    let text = c3d_info(&p, false).unwrap();
    assert!(text.contains("264 (1..264) at 120 Hz") && text.contains("type 4") && text.contains("Take-Off"), "{text}");
    let j: serde_json::Value = serde_json::from_str(&c3d_info(&p, true).unwrap()).unwrap();
    assert_eq!(j["force_platforms"].as_array().unwrap().len(), 2);
    assert_eq!(j["frames"]["count"], 264);
    let dir = tempfile::tempdir().unwrap();
    let (t, m) = (dir.path().join("j.trc"), dir.path().join("j.mot"));
    let r = convert(&p, Some(&t), Some(&m), 20.0).unwrap();
    assert!(r.contains("51 markers x 264 frames"), "{r}");
    let markers = trc::read(&t).unwrap();
    let c = c3d::read(&p).unwrap();
    assert!((markers.positions[0][0][2] - c.points[0][0][2] * 1e-3).abs() < 1e-12);
    let g = sto::read(&m).unwrap();
    assert_eq!(g.n_rows(), 1320);
    assert_eq!(g.labels.len(), 18);
    assert_eq!(g.labels[9], "1_ground_force_vx");
    let fz = g.column("ground_force_vz").unwrap();
    assert!(fz.iter().cloned().fold(0.0, f64::max) > 500.0);
    assert!(fz.iter().all(|v| v.is_finite()));
}
