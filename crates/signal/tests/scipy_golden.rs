//! Agreement with SciPy 1.17 (golden file from tools/golden/signal_scipy.py).

use myodyn_signal::*;
use serde_json::Value;

fn golden() -> Value {
    let s = include_str!("golden/signal_scipy.json");
    serde_json::from_str(s).expect("golden JSON parses")
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

#[test]
fn butter_sos_matches_scipy() {
    let g = golden();
    let fs = g["fs"].as_f64().unwrap();
    let cases = g["butter_sos"].as_array().unwrap();
    assert_eq!(cases.len(), 8 * 11);
    let mut worst: f64 = 0.0;
    for c in cases {
        let order = c["order"].as_u64().unwrap() as usize;
        let fc = c["fc"].as_f64().unwrap();
        let want: Vec<Vec<f64>> = c["sos"].as_array().unwrap().iter().map(vec_of).collect();
        let got = butter_lowpass_sos(order, fc, fs).unwrap();
        assert_eq!(
            got.len(),
            want.len(),
            "order {order} fc {fc}: section count"
        );
        for (s, (g6, w6)) in got.iter().zip(&want).enumerate() {
            // numerator relative to its own size (the gain is tiny at low fc/fs), denominator absolute.
            let bscale = max_abs(&w6[..3]);
            for j in 0..6 {
                let tol = if j < 3 { 1e-12 * bscale } else { 1e-12 };
                let err = (g6[j] - w6[j]).abs();
                worst = worst.max(if j < 3 { err / bscale } else { err });
                assert!(
                    err <= tol,
                    "order {order} fc {fc} section {s} coef {j}: {} vs scipy {} (err {err:e})",
                    g6[j],
                    w6[j]
                );
                // exact zeros must be exact (they decide scipy's padlen)
                assert_eq!(
                    g6[j] == 0.0,
                    w6[j] == 0.0,
                    "order {order} fc {fc} section {s} coef {j}: zero pattern"
                );
            }
        }
    }
    eprintln!("butter_sos worst relative error {worst:e}");
}

#[test]
fn butter_ba_matches_scipy() {
    let g = golden();
    let fs = g["fs"].as_f64().unwrap();
    for c in g["butter_ba"].as_array().unwrap() {
        let order = c["order"].as_u64().unwrap() as usize;
        let fc = c["fc"].as_f64().unwrap();
        let (b, a) = butter_lowpass_ba(order, fc, fs).unwrap();
        let (wb, wa) = (vec_of(&c["b"]), vec_of(&c["a"]));
        let (sb, sa) = (max_abs(&wb), max_abs(&wa));
        for (x, y) in b.iter().zip(&wb) {
            assert!(
                (x - y).abs() <= 1e-11 * sb,
                "order {order} fc {fc}: b {x} vs {y}"
            );
        }
        for (x, y) in a.iter().zip(&wa) {
            assert!(
                (x - y).abs() <= 1e-11 * sa,
                "order {order} fc {fc}: a {x} vs {y}"
            );
        }
    }
}

#[test]
fn sosfiltfilt_and_lowpass_match_scipy() {
    let g = golden();
    let fs = g["fs"].as_f64().unwrap();
    let x = vec_of(&g["x"]);
    let scale = max_abs(&x);
    let mut worst: f64 = 0.0;
    let cases = g["sosfiltfilt"].as_array().unwrap();
    assert_eq!(cases.len(), 8 * 5);
    for c in cases {
        let order = c["order"].as_u64().unwrap() as usize;
        let fc = c["fc"].as_f64().unwrap();
        let want = vec_of(&c["y"]);
        let sos = butter_lowpass_sos(order, fc, fs).unwrap();
        let y1 = sosfiltfilt(&sos, &x).unwrap();
        let y2 = lowpass_zero_lag(&x, fs, fc, order).unwrap();
        assert_eq!(y1, y2);
        for (i, (a, b)) in y1.iter().zip(&want).enumerate() {
            let err = (a - b).abs();
            worst = worst.max(err / scale);
            assert!(
                err <= 1e-10 * scale,
                "order {order} fc {fc} sample {i}: {a} vs scipy {b}"
            );
        }
    }
    eprintln!("sosfiltfilt worst error / max|x| = {worst:e}");
}

#[test]
fn filtfilt_matches_scipy() {
    let g = golden();
    let x = vec_of(&g["x"]);
    let scale = max_abs(&x);
    let mut worst: f64 = 0.0;
    for c in g["filtfilt"].as_array().unwrap() {
        let (b, a) = (vec_of(&c["b"]), vec_of(&c["a"]));
        let want = vec_of(&c["y"]);
        let y = filtfilt(&b, &a, &x).unwrap();
        for (i, (p, q)) in y.iter().zip(&want).enumerate() {
            let err = (p - q).abs();
            worst = worst.max(err / scale);
            assert!(
                err <= 1e-10 * scale,
                "order {} fc {} sample {i}: {p} vs scipy {q}",
                c["order"],
                c["fc"]
            );
        }
    }
    eprintln!("filtfilt worst error / max|x| = {worst:e}");
}

#[test]
fn natural_spline_matches_scipy() {
    let g = golden();
    let s = &g["spline"];
    let (t, y, tq) = (vec_of(&s["t"]), vec_of(&s["y"]), vec_of(&s["tq"]));
    let (yq, dyq) = (vec_of(&s["yq"]), vec_of(&s["dyq"]));
    let sp = CubicSpline::natural(&t, &y).unwrap();
    for i in 0..tq.len() {
        assert!((sp.eval(tq[i]) - yq[i]).abs() < 1e-12, "value at {}", tq[i]);
        assert!(
            (sp.eval_derivative(tq[i]) - dyq[i]).abs() < 1e-11,
            "slope at {}",
            tq[i]
        );
    }
    let r = resample_cubic(&t, &y, &tq).unwrap();
    for i in 0..tq.len() {
        assert!((r[i] - yq[i]).abs() < 1e-12);
    }
}
