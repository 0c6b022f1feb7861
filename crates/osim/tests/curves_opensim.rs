//! Millard2012 curves against OpenSim 4.6's curve objects (golden from
//! `tools/golden/osim_curves.py`): default and non-default parameter sets, inside and outside
//! each curve's domain.
use myodyn_osim::{BezierCurve, MillardCurves};
use std::path::PathBuf;

fn build(curve: &str, p: &[Option<f64>]) -> BezierCurve {
    let v = |i: usize| p[i].unwrap();
    match curve {
        "ActiveForceLengthCurve" => MillardCurves::active_force_length(v(0), v(1), v(2), v(3), v(4)),
        "ForceVelocityCurve" => MillardCurves::force_velocity(v(5), v(0), v(1), v(2), v(3), v(4), v(6), v(7)),
        "FiberForceLengthCurve" => {
            let (k_low, k_iso, c) = match p[2] {
                Some(_) => (v(2), v(3), v(4)),
                None => (0.2, 2.0 / (v(1) - v(0)), 0.75),
            };
            MillardCurves::fiber_force_length(v(0), v(1), k_low, k_iso, c)
        }
        "TendonForceLengthCurve" => {
            let (k, f, c) = match p[1] {
                Some(_) => (v(1), v(2), v(3)),
                None => (1.375 / v(0), 2.0 / 3.0, 0.5),
            };
            MillardCurves::tendon_force_length(v(0), k, f, c)
        }
        other => panic!("unknown curve {other}"),
    }
    .unwrap()
}

#[test]
fn millard_curves_match_opensim() {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/osim_curves.csv"));
    let text = std::fs::read_to_string(p).unwrap();
    let mut worst: std::collections::BTreeMap<String, (f64, f64, String)> = Default::default();
    let mut n = 0;
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let params: Vec<Option<f64>> = f[2].split(' ').map(|t| t.parse().ok()).collect();
        let curve = build(f[0], &params);
        let (x, y, dy): (f64, f64, f64) = (f[3].parse().unwrap(), f[4].parse().unwrap(), f[5].parse().unwrap());
        let (my, mdy) = curve.eval(x);
        let w = worst.entry(format!("{} {}", f[0], f[1])).or_insert((0.0, 0.0, String::new()));
        let (ey, edy) = ((my - y).abs(), (mdy - dy).abs() / dy.abs().max(1.0));
        if ey > w.0 {
            *w = (ey, w.1, format!("x {x}: {my} vs {y}"));
        }
        w.1 = w.1.max(edy);
        n += 1;
    }
    assert!(n > 1000);
    for (k, (ey, edy, at)) in &worst {
        println!("{k}: max |Δvalue| {ey:.2e} ({at}), max |Δslope|/max(1,|slope|) {edy:.2e}");
    }
    for (k, (ey, edy, at)) in &worst {
        assert!(*ey < 1e-9, "{k}: {at}");
        assert!(*edy < 1e-7, "{k}: slope");
    }
}

#[test]
fn inconsistent_curve_parameters_are_errors() {
    assert!(MillardCurves::active_force_length(0.8, 0.7, 1.8, 0.86, 0.1).is_err());
    assert!(MillardCurves::force_velocity(0.9, 0.0, 0.25, 5.0, 0.0, 0.15, 0.6, 0.9).is_err());
    assert!(MillardCurves::tendon_force_length(0.049, 28.0, 1.5, 0.5).is_err());
}
