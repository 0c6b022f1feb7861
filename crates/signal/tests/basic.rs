//! Behaviour and error tests that need no reference tool.

use myodyn_signal::*;

#[test]
fn error_messages_say_what_is_wrong() {
    let e = butter_lowpass_sos(4, 40.0, 69.9).unwrap_err();
    assert_eq!(
        e.to_string(),
        "cut-off 40 Hz is not below the Nyquist frequency 34.95 Hz"
    );
    assert!(matches!(
        butter_lowpass_sos(0, 6.0, 100.0),
        Err(SignalError::InvalidOrder { order: 0, .. })
    ));
    assert!(matches!(
        butter_lowpass_sos(2, -1.0, 100.0),
        Err(SignalError::InvalidCutoff { .. })
    ));
    assert!(matches!(
        butter_lowpass_sos(2, f64::NAN, 100.0),
        Err(SignalError::InvalidCutoff { .. })
    ));
    assert!(matches!(
        butter_lowpass_sos(2, 6.0, 0.0),
        Err(SignalError::InvalidSamplingRate { .. })
    ));
    assert!(matches!(
        butter_lowpass_ba(2, 50.0, 100.0),
        Err(SignalError::CutoffNotBelowNyquist { .. })
    ));

    // order 2: padlen = 3 * (2*1 + 1) = 9
    let e = lowpass_zero_lag(&[1.0; 5], 100.0, 6.0, 2).unwrap_err();
    assert_eq!(e.to_string(), "signal of 5 samples is shorter than the filter's padding (9 samples); it needs at least 10 samples");
    // exactly padlen samples is still too short (scipy requires len > padlen); padlen + 1 works
    assert!(lowpass_zero_lag(&[1.0; 9], 100.0, 6.0, 2).is_err());
    assert!(lowpass_zero_lag(&[1.0; 10], 100.0, 6.0, 2).is_ok());

    let mut x = vec![0.0; 50];
    x[17] = f64::NAN;
    let e = lowpass_zero_lag(&x, 100.0, 6.0, 4).unwrap_err();
    assert!(
        matches!(e, SignalError::NonFiniteSample { what: "signal", index: 17, value } if value.is_nan())
    );
    assert!(e.to_string().contains("index 17"), "{e}");

    let bad = [[1.0, 0.0, 0.0, 2.0, 0.0, 0.0]];
    assert!(matches!(
        sosfiltfilt(&bad, &[0.0; 20]),
        Err(SignalError::InvalidCoefficients(_))
    ));
    assert!(matches!(
        filtfilt(&[1.0], &[0.0, 1.0], &[0.0; 20]),
        Err(SignalError::InvalidCoefficients(_))
    ));
    // pole at z = 1: no steady state
    assert!(matches!(
        filtfilt(&[1.0], &[1.0, -1.0], &[0.0; 20]),
        Err(SignalError::Singular(_))
    ));
}

#[test]
fn padlen_rule_matches_filtfilt_for_butterworth() {
    for order in 1..=8 {
        let sos = butter_lowpass_sos(order, 5.0, 100.0).unwrap();
        assert_eq!(sosfiltfilt_padlen(&sos), 3 * (order + 1), "order {order}");
    }
}

#[test]
fn zero_lag_filter_properties() {
    let fs = 200.0;
    let n = 2000;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    // unit DC gain: a constant passes unchanged everywhere (steady-state initial conditions);
    // a straight line passes unchanged away from the ends (the zero-phase response has zero
    // group delay and unit gain at DC, so a ramp is reproduced once the edge transients, which
    // the odd extension only partly absorbs, have decayed).
    let line: Vec<f64> = t.iter().map(|t| 3.0 - 2.0 * t).collect();
    for order in [1, 2, 4, 8] {
        let y = lowpass_zero_lag(&vec![1.25; n], fs, 6.0, order).unwrap();
        let err = y.iter().map(|a| (a - 1.25).abs()).fold(0.0, f64::max);
        assert!(err < 1e-12, "order {order}: constant distorted by {err}");
        let y = lowpass_zero_lag(&line, fs, 6.0, order).unwrap();
        let err = y[700..n - 700]
            .iter()
            .zip(&line[700..n - 700])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-9, "order {order}: line distorted by {err}");
    }
    // zero phase and |H|^2 gain: a tone at the cut-off comes out at half amplitude, in phase.
    let fc = 10.0;
    let x: Vec<f64> = t
        .iter()
        .map(|t| (2.0 * std::f64::consts::PI * fc * t).sin())
        .collect();
    let y = lowpass_zero_lag(&x, fs, fc, 2).unwrap();
    // least-squares fit of y = a sin + b cos on the middle half (away from edge transients)
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for i in n / 4..3 * n / 4 {
        let w = 2.0 * std::f64::consts::PI * fc * t[i];
        let (s, c) = w.sin_cos();
        ss += s * s;
        sc += s * c;
        cc += c * c;
        ys += y[i] * s;
        yc += y[i] * c;
    }
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det;
    let b = (yc * ss - ys * sc) / det;
    assert!((a - 0.5).abs() < 1e-6, "gain at fc {a}");
    assert!(b.abs() < 1e-6, "quadrature component {b} (phase lag)");
    // reusable filter gives identical output
    let mut f = SosFiltFilt::butter_lowpass(2, fc, fs).unwrap();
    let mut out = vec![0.0; n];
    f.apply(&x, &mut out).unwrap();
    assert_eq!(out, y);
    f.apply(&line, &mut out).unwrap();
    assert!(matches!(
        f.apply(&line, &mut out[..10]),
        Err(SignalError::LengthMismatch { .. })
    ));
}

#[test]
fn sos_and_ba_agree_where_ba_is_well_conditioned() {
    let x: Vec<f64> = (0..300)
        .map(|i| ((i as f64) * 0.37).sin() + 0.01 * i as f64)
        .collect();
    for order in 1..=4 {
        let (b, a) = butter_lowpass_ba(order, 12.0, 100.0).unwrap();
        let y1 = filtfilt(&b, &a, &x).unwrap();
        let y2 = lowpass_zero_lag(&x, 100.0, 12.0, order).unwrap();
        let err = y1
            .iter()
            .zip(&y2)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-11, "order {order}: {err}");
    }
}

#[test]
fn derivatives_are_exact_for_polynomials_of_their_order() {
    let dt = 0.01;
    let n = 40;
    let t: Vec<f64> = (0..n).map(|i| 0.3 + i as f64 * dt).collect();
    // Central3: exact for quadratics (first derivative), the interior second derivative for cubics,
    // the one-sided second-derivative ends for cubics too.
    let q: Vec<f64> = t.iter().map(|t| 1.0 + 2.0 * t - 3.0 * t * t).collect();
    let d = derivative(&q, dt, DiffScheme::Central3);
    for (i, t) in t.iter().enumerate() {
        assert!(
            (d[i] - (2.0 - 6.0 * t)).abs() < 1e-9,
            "Central3 d/dt at {i}"
        );
    }
    let c: Vec<f64> = t.iter().map(|t| t * t * t - t).collect();
    let dd = second_derivative(&c, dt, DiffScheme::Central3);
    for (i, t) in t.iter().enumerate() {
        assert!(
            (dd[i] - 6.0 * t).abs() < 1e-6,
            "Central3 d2/dt2 at {i}: {} vs {}",
            dd[i],
            6.0 * t
        );
    }
    // Central5: first derivative exact for quartics, second for quintics.
    let p4: Vec<f64> = t.iter().map(|t| t.powi(4) - 2.0 * t.powi(3) + t).collect();
    let d = derivative(&p4, dt, DiffScheme::Central5);
    for (i, t) in t.iter().enumerate() {
        let want = 4.0 * t.powi(3) - 6.0 * t * t + 1.0;
        assert!(
            (d[i] - want).abs() < 1e-8,
            "Central5 d/dt at {i}: {} vs {want}",
            d[i]
        );
    }
    let p5: Vec<f64> = t.iter().map(|t| t.powi(5) - t.powi(2)).collect();
    let dd = second_derivative(&p5, dt, DiffScheme::Central5);
    for (i, t) in t.iter().enumerate() {
        let want = 20.0 * t.powi(3) - 2.0;
        assert!(
            (dd[i] - want).abs() < 1e-5,
            "Central5 d2/dt2 at {i}: {} vs {want}",
            dd[i]
        );
    }
    // and Central3 is NOT exact for a quartic's first derivative (the test can tell them apart)
    let d3 = derivative(&p4, dt, DiffScheme::Central3);
    let want = 4.0 * t[10].powi(3) - 6.0 * t[10] * t[10] + 1.0;
    assert!((d3[10] - want).abs() > 1e-6);
    // interior formula is exactly the documented one
    let x: Vec<f64> = (0..10).map(|i| ((i * i) as f64).sin()).collect();
    let d = derivative(&x, 0.5, DiffScheme::Central3);
    assert_eq!(d[4], (x[5] - x[3]) / (2.0 * 0.5));
    let dd = second_derivative(&x, 0.5, DiffScheme::Central3);
    assert_eq!(dd[4], (x[5] - 2.0 * x[4] + x[3]) / 0.25);
    // degenerate inputs: no panic, NaN where nothing can be estimated
    assert!(derivative(&[], 0.1, DiffScheme::Central5).is_empty());
    assert!(derivative(&[1.0], 0.1, DiffScheme::Central3)[0].is_nan());
    assert_eq!(
        derivative(&[1.0, 2.0], 0.5, DiffScheme::Central5),
        vec![2.0, 2.0]
    );
    assert!(second_derivative(&[1.0, 2.0], 0.5, DiffScheme::Central3)
        .iter()
        .all(|v| v.is_nan()));
    assert!(derivative(&[1.0, 2.0, 3.0], 0.0, DiffScheme::Central3)
        .iter()
        .all(|v| v.is_nan()));
}

#[test]
fn linear_resampling() {
    let ts = [0.0, 0.1, 0.3, 0.4];
    let xs = [0.0, 1.0, -1.0, 2.0];
    let y = resample_linear(&ts, &xs, &[0.0, 0.05, 0.2, 0.35, 0.4, 0.4 + 5e-10, -5e-10]).unwrap();
    let want = [0.0, 0.5, 0.0, 0.5, 2.0, 2.0, 0.0];
    for (a, b) in y.iter().zip(&want) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
    let e = resample_linear(&ts, &xs, &[0.1, 0.4 + 2e-9]).unwrap_err();
    assert!(matches!(e, SignalError::OutOfRange { index: 1, .. }), "{e}");
    assert!(matches!(
        resample_linear(&[0.0, 0.1, 0.1], &[1.0, 2.0, 3.0], &[0.0]),
        Err(SignalError::NonIncreasingTime { index: 2, .. })
    ));
    assert!(matches!(
        resample_linear(&ts, &xs[..3], &[0.0]),
        Err(SignalError::LengthMismatch { .. })
    ));
    assert!(matches!(
        resample_linear(&[], &[], &[0.0]),
        Err(SignalError::NotEnoughSamples { .. })
    ));
    assert!(matches!(
        resample_linear(&ts, &[0.0, f64::NAN, 1.0, 1.0], &[0.0]),
        Err(SignalError::NonFiniteSample { index: 1, .. })
    ));
    // cubic reproduces straight lines exactly and hits knots
    let yl: Vec<f64> = ts.iter().map(|t| 2.0 * t - 1.0).collect();
    let r = resample_cubic(&ts, &yl, &[0.05, 0.25, 0.333]).unwrap();
    for (t, v) in [0.05, 0.25, 0.333].iter().zip(&r) {
        assert!((v - (2.0 * t - 1.0)).abs() < 1e-14);
    }
    let r = resample_cubic(&ts, &xs, &ts).unwrap();
    assert!(
        r.iter()
            .zip(&xs)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max) < 1e-14
    );
}

#[test]
fn gap_filling() {
    let n = 60;
    let f = |i: usize| (i as f64 * 0.1).sin();
    let mut x: Vec<f64> = (0..n).map(f).collect();
    for i in [10, 11, 12, 30] {
        x[i] = f64::NAN;
    }
    let g = fill_gaps_spline(&x, 3).unwrap();
    assert_eq!(g.filled, vec![(10, 12), (30, 30)]);
    for i in 0..n {
        if !x[i].is_nan() {
            assert_eq!(g.values[i], x[i]);
        } else {
            assert!(
                (g.values[i] - f(i)).abs() < 1e-4,
                "gap sample {i}: {} vs {}",
                g.values[i],
                f(i)
            );
        }
    }
    let e = fill_gaps_spline(&x, 2).unwrap_err();
    assert_eq!(
        e,
        SignalError::GapNotFillable {
            start: 10,
            end: 12,
            len: 3,
            reason: "longer than the maximum gap of 2 samples".into()
        }
    );
    assert!(e.to_string().contains("indices 10..=12"), "{e}");
    let mut y = x.clone();
    y[0] = f64::NAN;
    assert!(matches!(
        fill_gaps_spline(&y, 5),
        Err(SignalError::GapNotFillable {
            start: 0,
            end: 0,
            ..
        })
    ));
    let mut y = x.clone();
    y[n - 1] = f64::NAN;
    y[n - 2] = f64::NAN;
    assert!(matches!(
        fill_gaps_spline(&y, 5),
        Err(SignalError::GapNotFillable {
            start: 58,
            end: 59,
            ..
        })
    ));
    let clean: Vec<f64> = (0..n).map(f).collect();
    assert_eq!(fill_gaps_spline(&clean, 0).unwrap().values, clean);
}
