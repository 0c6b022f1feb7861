//! Synthetic cases with known answers: cycles, 0–100 % resampling, mean ± SD, plate thresholds
//! with hysteresis, Zeni's extrema, the `source` choice, and spatiotemporal parameters.

use myodyn_gait::cycles::{cycles, interp, normalise, Cycle, Quantity, SideSeries, N_POINTS};
use myodyn_gait::events::{
    calibrated_kinematics, detect, events_csv, from_kinematics, from_labelled, from_plates,
    EventInputs, EventKind, EventSource, FootForce, FootMarkers, FootSagittal, GaitEvent,
    KinematicInput, KinematicOptions, LabelledEvent, PlateThresholds, SourceChoice,
};
use myodyn_gait::spatiotemporal::{spatiotemporal, Heel, COLUMNS};
use myodyn_gait::Side;
use std::f64::consts::PI;

fn ev(time: f64, side: Side, kind: EventKind) -> GaitEvent {
    GaitEvent {
        time,
        side,
        kind,
        source: EventSource::C3d,
    }
}

#[test]
fn linear_quantities_resample_exactly_and_cycles_pair_consecutive_strikes() {
    let events = [
        ev(0.3, Side::Left, EventKind::FootStrike),
        ev(1.0, Side::Left, EventKind::FootOff),
        ev(1.3, Side::Left, EventKind::FootStrike),
        ev(2.5, Side::Left, EventKind::FootStrike),
        ev(0.8, Side::Right, EventKind::FootStrike),
    ];
    let cy = cycles(&events).unwrap();
    assert_eq!(cy.len(), 2, "one right strike gives no right cycle");
    assert_eq!(
        (cy[0].number, cy[0].start, cy[0].end, cy[0].foot_off),
        (1, 0.3, 1.3, Some(1.0))
    );
    assert_eq!(
        (cy[1].number, cy[1].start, cy[1].end, cy[1].foot_off),
        (2, 1.3, 2.5, None)
    );
    assert_eq!(cy[0].opposite_foot_strike, Some(0.8));
    // irregular coarse samples of q(t) = 3t − 1: linear interpolation is exact
    let time: Vec<f64> = (0..40)
        .map(|i| 0.07 * i as f64 + 0.01 * ((i * 7) % 3) as f64)
        .collect();
    let q: Vec<f64> = time.iter().map(|t| 3.0 * t - 1.0).collect();
    let nc = normalise(
        &cy,
        &[SideSeries {
            side: Side::Left,
            time: &time,
            quantities: vec![Quantity {
                name: "q",
                values: &q,
                kinetic: false,
            }],
        }],
        "",
    )
    .unwrap();
    for c in &nc.cycles {
        for p in 0..N_POINTS {
            let t = c.cycle.start + (c.cycle.end - c.cycle.start) * p as f64 / 100.0;
            assert!((c.values[0][p] - (3.0 * t - 1.0)).abs() < 1e-12);
        }
    }
    assert!(nc.warnings.is_empty(), "{:?}", nc.warnings);
    // outside the data: NaN, and a warning naming the cycle
    let short = &time[..20];
    let nc2 = normalise(
        &cy,
        &[SideSeries {
            side: Side::Left,
            time: short,
            quantities: vec![Quantity {
                name: "q",
                values: &q[..20],
                kinetic: false,
            }],
        }],
        "",
    )
    .unwrap();
    assert!(nc2.cycles[1].values[0][100].is_nan());
    assert!(
        nc2.warnings.iter().any(|w| w.contains("left cycle 2")),
        "{:?}",
        nc2.warnings
    );
    // duplicate strikes are an error naming them
    let dup = [
        ev(1.0, Side::Right, EventKind::FootStrike),
        ev(1.0, Side::Right, EventKind::FootStrike),
    ];
    let e = cycles(&dup).unwrap_err().to_string();
    assert!(e.contains("right foot strikes 1 and 2"), "{e}");
    assert!(interp(&[0.0, 1.0], &[0.0, f64::NAN], 0.5).is_nan());
}

#[test]
fn mean_and_sd_over_cycles_follow_the_textbook_formulas() {
    // left cycles of 1.0 s and 1.2 s; q = A_k sin(2π phase), A = 10 then 20, sampled at 1 kHz
    let events = [
        ev(0.0, Side::Left, EventKind::FootStrike),
        ev(1.0, Side::Left, EventKind::FootStrike),
        ev(2.2, Side::Left, EventKind::FootStrike),
        ev(0.5, Side::Right, EventKind::FootStrike),
        ev(1.6, Side::Right, EventKind::FootStrike),
    ];
    let mut cy = cycles(&events).unwrap();
    cy[0].on_plate = true; // left 1 on a plate, left 2 not
    let time: Vec<f64> = (0..=2200).map(|i| i as f64 / 1000.0).collect();
    let q: Vec<f64> = time
        .iter()
        .map(|&t| {
            if t <= 1.0 {
                10.0 * (2.0 * PI * t).sin()
            } else {
                20.0 * (2.0 * PI * (t - 1.0) / 1.2).sin()
            }
        })
        .collect();
    let m: Vec<f64> = time.clone();
    let sides = [
        SideSeries {
            side: Side::Left,
            time: &time,
            quantities: vec![
                Quantity {
                    name: "q_deg",
                    values: &q,
                    kinetic: false,
                },
                Quantity {
                    name: "m_nm_per_kg",
                    values: &m,
                    kinetic: true,
                },
            ],
        },
        SideSeries {
            side: Side::Right,
            time: &time,
            quantities: vec![Quantity {
                name: "q_deg",
                values: &q,
                kinetic: false,
            }],
        },
    ];
    let nc = normalise(&cy, &sides, "").unwrap();
    let mc = nc.mean();
    let g = mc.side(Side::Left).unwrap();
    for p in 0..N_POINTS {
        let s = (2.0 * PI * p as f64 / 100.0).sin();
        assert!(
            (g.mean[0][p] - 15.0 * s).abs() < 2e-3,
            "p {p}: {}",
            g.mean[0][p]
        );
        // SD of {10 s, 20 s} with n − 1 = |s| · √50
        assert!(
            (g.sd[0][p] - 50f64.sqrt() * s.abs()).abs() < 2e-3,
            "p {p}: {}",
            g.sd[0][p]
        );
        assert_eq!(g.n[0][p], 2);
        // kinetic quantity: only the on-plate cycle counts, SD NaN with n = 1
        assert_eq!(g.n[1][p], 1);
        assert!(g.sd[1][p].is_nan());
        assert!((g.mean[1][p] - p as f64 / 100.0).abs() < 1e-12);
    }
    // right: one cycle, SD NaN; the right side has no kinetic column: NaN, n = 0
    let r = mc.side(Side::Right).unwrap();
    assert!(r.sd[0].iter().all(|v| v.is_nan()) && r.n[0].iter().all(|&n| n == 1));
    assert!(r.n[1].iter().all(|&n| n == 0) && r.mean[1][50].is_nan());
    // the CSV files
    let csv = nc.to_csv();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "side,cycle,percent,q_deg,m_nm_per_kg");
    assert_eq!(lines.len(), 1 + 3 * N_POINTS);
    assert!(lines[1].starts_with("left,1,0,0,0"), "{}", lines[1]);
    assert!(lines[1 + 2 * N_POINTS].starts_with("right,1,0,"));
    assert!(
        lines[1 + N_POINTS + 50].ends_with(",NaN"),
        "kinetics NaN off the plate: {}",
        lines[1 + N_POINTS + 50]
    );
    let mcsv = mc.to_csv();
    let ml: Vec<&str> = mcsv.lines().collect();
    assert_eq!(
        ml[0],
        "side,percent,q_deg_mean,q_deg_sd,q_deg_n,m_nm_per_kg_mean,m_nm_per_kg_sd,m_nm_per_kg_n"
    );
    assert_eq!(ml.len(), 1 + 2 * N_POINTS);
    assert!(!mcsv.contains("-0,") && !csv.contains(",-0,"));
    // a second trial: appended cycles are renumbered after the first trial's
    let mut all = nc.clone();
    all.append(nc.clone());
    let left: Vec<usize> = all
        .cycles
        .iter()
        .filter(|c| c.cycle.side == Side::Left)
        .map(|c| c.cycle.number)
        .collect();
    assert_eq!(left, vec![1, 2, 3, 4]);
    assert_eq!(all.mean().side(Side::Left).unwrap().n[0][10], 4);
    // both sides pooled: 2 left + 1 right cycles of q; SD over {10 s, 20 s, r s}
    let pm = nc.mean_pooled();
    let both = pm.pooled().unwrap();
    assert_eq!(both.n[0][25], 3);
    let r25 = nc.curve(Side::Right, 1, "q_deg").unwrap()[25];
    let (m3, s3) = myodyn_gait::cycles::mean_sd(&[10.0, 20.0, r25]);
    assert!((both.mean[0][25] - m3).abs() < 2e-3 && (both.sd[0][25] - s3).abs() < 2e-3);
    assert!(pm.to_csv().contains("\nboth,100,"));
    assert!(mc.pooled().is_none());
}

#[test]
fn plate_thresholds_with_hysteresis() {
    // 1 kHz; a ramp 0 → 100 N over 0.1 s from 0.3 s, then chatter between 12 and 18 N (between
    // the 10 N and 20 N thresholds: no event), then load, then a fall to 0 through 10 N at 0.9 s
    let time: Vec<f64> = (0..1200).map(|i| i as f64 / 1000.0).collect();
    let fz: Vec<f64> = time
        .iter()
        .map(|&t| {
            if t < 0.3 {
                0.0
            } else if t < 0.4 {
                1000.0 * (t - 0.3)
            } else if t < 0.5 {
                100.0
            } else if t < 0.6 {
                if ((t * 1000.0).round() as i64) % 2 == 0 {
                    12.0
                } else {
                    18.0
                }
            } else if t < 0.85 {
                600.0
            } else if t < 0.95 {
                600.0 - 6000.0 * (t - 0.85)
            } else {
                0.0
            }
        })
        .map(|f: f64| f.max(0.0))
        .collect();
    let valid = vec![true; time.len()];
    let ff = [FootForce {
        side: Side::Right,
        time: &time,
        fz: &fz,
        valid: &valid,
    }];
    let e = from_plates(&ff, PlateThresholds::default()).unwrap();
    assert_eq!(e.len(), 2, "{e:?}");
    assert_eq!(
        (e[0].kind, e[0].side, e[0].source),
        (EventKind::FootStrike, Side::Right, EventSource::Plates)
    );
    assert!(
        (e[0].time - 0.32).abs() < 1e-9,
        "strike at the 20 N crossing: {}",
        e[0].time
    );
    // the chatter 12/18 N: first sample ≤ 12 N < 20 N is not below 10 N, so no foot off there
    assert_eq!(e[1].kind, EventKind::FootOff);
    assert!(
        (e[1].time - (0.85 + 590.0 / 6000.0)).abs() < 1e-9,
        "foot off at the 10 N crossing: {}",
        e[1].time
    );
    // …and with a single threshold (off = on = 20 N) the chatter gives events
    let e1 = from_plates(
        &ff,
        PlateThresholds {
            on_n: 20.0,
            off_n: 20.0,
        },
    )
    .unwrap();
    assert!(e1.len() > 2);
    // a foot already loaded when its force becomes valid has no strike
    let late: Vec<bool> = time.iter().map(|&t| t > 0.45).collect();
    let e2 = from_plates(
        &[FootForce {
            side: Side::Left,
            time: &time,
            fz: &fz,
            valid: &late,
        }],
        PlateThresholds::default(),
    )
    .unwrap();
    assert_eq!(e2.len(), 1, "{e2:?}");
    assert_eq!((e2[0].kind, e2[0].time), (EventKind::FootOff, e[1].time));
    // bad inputs name themselves
    let err = from_plates(
        &[FootForce {
            side: Side::Left,
            time: &time,
            fz: &fz[..10],
            valid: &valid,
        }],
        PlateThresholds::default(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("left foot force"), "{err}");
    assert!(from_plates(
        &ff,
        PlateThresholds {
            on_n: 10.0,
            off_n: 20.0
        }
    )
    .is_err());
}

#[test]
fn zeni_extrema_on_a_sinusoidal_gait() {
    // 100 Hz, 3.2 s; stride 1.0 s. heel − pelvis = 0.3 cos(2π(t − 0.2)) (max at 0.2, 1.2, 2.2, 3.2),
    // toe − pelvis = −0.3 cos(2π(t − 0.8)) (min at 0.8, 1.8, 2.8); the right side half a stride later.
    let time: Vec<f64> = (0..=320).map(|i| i as f64 / 100.0).collect();
    let pelvis: Vec<f64> = time.iter().map(|t| 1.3 * t).collect();
    let mk = |shift: f64| -> (Vec<f64>, Vec<f64>) {
        let h = time
            .iter()
            .zip(&pelvis)
            .map(|(t, p)| p + 0.3 * (2.0 * PI * (t - 0.2 - shift)).cos())
            .collect();
        let o = time
            .iter()
            .zip(&pelvis)
            .map(|(t, p)| p - 0.3 * (2.0 * PI * (t - 0.8 - shift)).cos())
            .collect();
        (h, o)
    };
    let ((lh, lt), (rh, mut rt)) = (mk(0.0), mk(0.5));
    rt[230] = f64::NAN; // a gap next to the right toe minimum at 2.3 s: that event is not trusted
    let feet = [
        FootMarkers {
            side: Side::Left,
            heel_x: &lh,
            toe_x: &lt,
        },
        FootMarkers {
            side: Side::Right,
            heel_x: &rh,
            toe_x: &rt,
        },
    ];
    let e = from_kinematics(&time, &pelvis, &feet, KinematicOptions::default()).unwrap();
    let times = |s: Side, k: EventKind| -> Vec<f64> {
        e.iter()
            .filter(|x| x.side == s && x.kind == k)
            .map(|x| (x.time * 100.0).round() / 100.0)
            .collect()
    };
    // 3.2 s is the last sample: no event there (not enough samples after it)
    assert_eq!(
        times(Side::Left, EventKind::FootStrike),
        vec![0.2, 1.2, 2.2]
    );
    assert_eq!(times(Side::Left, EventKind::FootOff), vec![0.8, 1.8, 2.8]);
    assert_eq!(
        times(Side::Right, EventKind::FootStrike),
        vec![0.7, 1.7, 2.7]
    );
    assert_eq!(times(Side::Right, EventKind::FootOff), vec![0.3, 1.3]);
    assert!(e.iter().all(|x| x.source == EventSource::Kinematics));
    let csv = events_csv(&e);
    assert!(
        csv.starts_with("time,side,event,source\n0.2,left,foot_strike,kinematics\n"),
        "{csv}"
    );
    // auto: C3D events first, then plates with a whole cycle, then kinematics
    let lab = [
        LabelledEvent {
            label: "Foot Strike",
            context: "Left",
            time_s: 0.2,
        },
        LabelledEvent {
            label: "Left-FP",
            context: "General",
            time_s: 0.3,
        },
    ];
    let kin = KinematicInput {
        time: &time,
        pelvis_x: &pelvis,
        feet: &feet,
        sagittal: &[],
        options: KinematicOptions::default(),
    };
    let both = EventInputs {
        c3d: Some(&lab),
        kinematics: Some(kin),
        ..Default::default()
    };
    let (a, src) = detect(SourceChoice::Auto, &both).unwrap();
    assert_eq!((a.len(), src), (1, EventSource::C3d));
    assert_eq!(
        detect(SourceChoice::Kinematics, &both).unwrap().1,
        EventSource::Kinematics
    );
    let no_fs = [LabelledEvent {
        label: "Foot Off",
        context: "Right",
        time_s: 0.2,
    }];
    assert_eq!(
        detect(
            SourceChoice::Auto,
            &EventInputs {
                c3d: Some(&no_fs),
                kinematics: Some(kin),
                ..Default::default()
            }
        )
        .unwrap()
        .1,
        EventSource::Kinematics
    );
    let err = detect(SourceChoice::Plates, &both).unwrap_err().to_string();
    assert!(err.contains("plates"), "{err}");
    let err = detect(SourceChoice::Auto, &EventInputs::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("no C3D events") && err.contains("no marker kinematics"),
        "{err}"
    );
    // parsing the option, and a foot event with a bad context
    assert_eq!(
        "Kinematics".parse::<SourceChoice>().unwrap(),
        SourceChoice::Kinematics
    );
    assert_eq!("auto".parse::<SourceChoice>().unwrap(), SourceChoice::Auto);
    let err = "force".parse::<SourceChoice>().unwrap_err().to_string();
    assert!(
        err.contains("'force'") && err.contains("auto, c3d, plates, kinematics"),
        "{err}"
    );
    let bad = [LabelledEvent {
        label: "Foot Strike",
        context: "General",
        time_s: 1.0,
    }];
    let err = from_labelled(&bad).unwrap_err().to_string();
    assert!(
        err.contains("C3D event 1") && err.contains("'General'"),
        "{err}"
    );
    // pelvis and heel lengths must agree
    assert!(from_kinematics(&time, &pelvis[..10], &feet, KinematicOptions::default()).is_err());
}

/// Heel x of a foot that stands still at `x[k]` from strike k to the next foot off, then swings
/// linearly to `x[k + 1]` at the next strike.
fn heel_track(t: f64, fs: &[f64], fo: &[f64], x: &[f64]) -> f64 {
    for k in 0..fs.len() - 1 {
        if t >= fs[k] && t < fs[k + 1] {
            let off = fo[k];
            return if t <= off {
                x[k]
            } else {
                x[k] + (x[k + 1] - x[k]) * (t - off) / (fs[k + 1] - off)
            };
        }
    }
    f64::NAN
}

#[test]
fn spatiotemporal_parameters_of_a_regular_walk() {
    // 1.2 m/s, stride 1.1 s (cadence 109.09 steps/min), stride 1.32 m, stance 60 %, double
    // support 2 × 10 %, heels 0.1 m apart laterally
    let (lfs, lfo, lx) = (
        [0.0, 1.1, 2.2, 3.3],
        [0.66, 1.76, 2.86],
        [0.0, 1.32, 2.64, 3.96],
    );
    let (rfs, rfo, rx) = (
        [-0.55, 0.55, 1.65, 2.75],
        [0.11, 1.21, 2.31],
        [-0.66, 0.66, 1.98, 3.30],
    );
    let time: Vec<f64> = (0..=250).map(|i| i as f64 / 100.0).collect();
    // both heels sway sideways together (a 3D walk), 0.1 m apart
    let sway = |t: f64| 0.005 * (std::f64::consts::TAU * t).sin();
    let lh: Vec<[f64; 3]> = time
        .iter()
        .map(|&t| [heel_track(t, &lfs, &lfo, &lx), 0.05, -0.05 + sway(t)])
        .collect();
    let rh: Vec<[f64; 3]> = time
        .iter()
        .map(|&t| [heel_track(t, &rfs, &rfo, &rx), 0.05, 0.05 + sway(t)])
        .collect();
    let mut events = Vec::new();
    for &t in &lfs[..3] {
        events.push(ev(t, Side::Left, EventKind::FootStrike));
    }
    for &t in &lfo[..2] {
        events.push(ev(t, Side::Left, EventKind::FootOff));
    }
    for &t in &rfs[1..3] {
        events.push(ev(t, Side::Right, EventKind::FootStrike));
    }
    for &t in &rfo {
        events.push(ev(t, Side::Right, EventKind::FootOff));
    }
    let cy: Vec<Cycle> = cycles(&events).unwrap();
    assert_eq!(cy.len(), 3);
    let st = spatiotemporal(
        &cy,
        &time,
        &[
            Heel {
                side: Side::Left,
                position: &lh,
            },
            Heel {
                side: Side::Right,
                position: &rh,
            },
        ],
    )
    .unwrap();
    let expect = [1.1, 1.2, 120.0 / 1.1, 1.32, 0.66, 0.1, 60.0, 40.0, 20.0];
    for c in &st.cycles {
        for (k, (&v, &x)) in c.values.iter().zip(&expect).enumerate() {
            assert!(
                (v - x).abs() < 1e-9,
                "{} cycle {} {}: {v} vs {x}",
                c.side,
                c.number,
                COLUMNS[k]
            );
        }
    }
    let (m, sd) = st.mean_sd(Side::Left);
    assert!((m[1] - 1.2).abs() < 1e-9 && sd[1].abs() < 1e-9);
    assert!(
        st.mean_sd(Side::Right).1[0].is_nan(),
        "one right cycle: SD NaN"
    );
    let csv = st.to_csv();
    assert!(csv.starts_with("side,cycle,stride_time_s,walking_speed_m_per_s,cadence_steps_per_min,stride_length_m,step_length_m,step_width_m,stance_pct,swing_pct,double_support_pct\n"));
    assert!(csv.contains("\nleft,mean,") && csv.contains("\nright,sd,NaN"));
    // a cycle without its foot off: stance, swing and double support NaN, the rest known
    let mut c2 = cy.clone();
    c2[0].foot_off = None;
    let s2 = spatiotemporal(
        &c2,
        &time,
        &[
            Heel {
                side: Side::Left,
                position: &lh,
            },
            Heel {
                side: Side::Right,
                position: &rh,
            },
        ],
    )
    .unwrap();
    assert!(
        s2.cycles[0].values[6].is_nan()
            && s2.cycles[0].values[8].is_nan()
            && (s2.cycles[0].values[1] - 1.2).abs() < 1e-9
    );
    assert!(st.stationary.is_empty() && s2.stationary.is_empty() && !st.planar);
    // a planar model: the heels never move sideways; step width NaN, the rest kept
    let flat = |h: &[[f64; 3]], z: f64| -> Vec<[f64; 3]> { h.iter().map(|p| [p[0], p[1], z]).collect() };
    let (lf, rf) = (flat(&lh, -0.05), flat(&rh, 0.05));
    let sp = spatiotemporal(&cy, &time, &[Heel { side: Side::Left, position: &lf }, Heel { side: Side::Right, position: &rf }]).unwrap();
    assert!(sp.planar && sp.cycles.iter().all(|c| c.values[5].is_nan() && (c.values[1] - 1.2).abs() < 1e-9));
    // the same walk on a treadmill: the pelvis (and the frame) stays put, each heel moves back
    // with the belt at 1.2 m/s in stance and forward in swing, so a heel returns to the same x
    // every stride. Step length and width are still known; stride length and speed are not.
    let on_belt = |h: &[[f64; 3]]| -> Vec<[f64; 3]> { h.iter().zip(&time).map(|(p, &t)| [p[0] - 1.2 * t, p[1], p[2]]).collect() };
    let (lt, rt) = (on_belt(&lh), on_belt(&rh));
    let s3 = spatiotemporal(
        &cy,
        &time,
        &[
            Heel {
                side: Side::Left,
                position: &lt,
            },
            Heel {
                side: Side::Right,
                position: &rt,
            },
        ],
    )
    .unwrap();
    assert_eq!(s3.stationary.len(), 3, "{:?}", s3.stationary);
    for c in &s3.cycles {
        assert!(c.values[1].is_nan() && c.values[3].is_nan(), "{c:?}");
        assert!((c.values[4] - 0.66).abs() < 1e-9, "{c:?}");
        assert!((c.values[5] - 0.1).abs() < 1e-9 && (c.values[6] - 60.0).abs() < 1e-9, "{c:?}");
    }
}

/// The plate-calibrated kinematic events: Zeni's anchors (as in the test above) moved to where the
/// heel's sagittal speed (foot strike) and the toe's height above its lowest (foot off) pass
/// their values at the plate's events; the right foot, without a plate event, uses the left's.
#[test]
fn plate_calibrated_kinematic_events_on_a_sinusoidal_gait() {
    let time: Vec<f64> = (0..=320).map(|i| i as f64 / 100.0).collect();
    let pelvis: Vec<f64> = time.iter().map(|t| 1.3 * t).collect();
    let zeni_x = |shift: f64| -> (Vec<f64>, Vec<f64>) {
        let h = time
            .iter()
            .zip(&pelvis)
            .map(|(t, p)| p + 0.3 * (2.0 * PI * (t - 0.2 - shift)).cos())
            .collect();
        let o = time
            .iter()
            .zip(&pelvis)
            .map(|(t, p)| p - 0.3 * (2.0 * PI * (t - 0.8 - shift)).cos())
            .collect();
        (h, o)
    };
    // heel: speed 1 − cos 2π(t − τ) along x (at rest at τ + k); toe: height 0.05 (1 − cos 2π(t − τo))
    // above the floor at 0.06 m (the right toe marker sits 0.02 m higher: its own lowest is used)
    let sag = |tau: f64, tau_o: f64, floor: f64| -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let h = time
            .iter()
            .map(|t| [(t - tau) - (2.0 * PI * (t - tau)).sin() / (2.0 * PI), 0.05])
            .collect();
        let o = time
            .iter()
            .map(|t| [0.0, floor + 0.05 * (1.0 - (2.0 * PI * (t - tau_o)).cos())])
            .collect();
        (h, o)
    };
    let ((lh, lt), (rh, rt)) = (zeni_x(0.0), zeni_x(0.5));
    let feet = [
        FootMarkers {
            side: Side::Left,
            heel_x: &lh,
            toe_x: &lt,
        },
        FootMarkers {
            side: Side::Right,
            heel_x: &rh,
            toe_x: &rt,
        },
    ];
    let ((lhs, lts), (rhs, rts)) = (sag(0.2, 0.75, 0.06), sag(0.7, 0.25, 0.08));
    let sagittal = [
        FootSagittal {
            side: Side::Left,
            heel: &lhs,
            toe: &lts,
        },
        FootSagittal {
            side: Side::Right,
            heel: &rhs,
            toe: &rts,
        },
    ];
    let zeni = from_kinematics(&time, &pelvis, &feet, KinematicOptions::default()).unwrap();
    // the plate: left foot strike 30 ms before the heel is at rest, foot off 30 ms after the toe's lowest
    let plate = [
        GaitEvent {
            source: EventSource::Plates,
            ..ev(1.17, Side::Left, EventKind::FootStrike)
        },
        GaitEvent {
            source: EventSource::Plates,
            ..ev(1.78, Side::Left, EventKind::FootOff)
        },
    ];
    let (e, cal) =
        calibrated_kinematics(&time, &zeni, &plate, &sagittal, KinematicOptions::default())
            .unwrap();
    let times = |s: Side, k: EventKind| -> Vec<f64> {
        e.iter()
            .filter(|x| x.side == s && x.kind == k)
            .map(|x| x.time)
            .collect()
    };
    let close = |got: Vec<f64>, want: &[f64]| {
        assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 2e-3, "{got:?} vs {want:?}");
        }
    };
    close(
        times(Side::Left, EventKind::FootStrike),
        &[0.17, 1.17, 2.17],
    );
    close(
        times(Side::Right, EventKind::FootStrike),
        &[0.67, 1.67, 2.67],
    );
    close(times(Side::Left, EventKind::FootOff), &[0.78, 1.78, 2.78]);
    close(times(Side::Right, EventKind::FootOff), &[0.28, 1.28, 2.28]);
    assert!(e.iter().all(|x| x.source == EventSource::Kinematics));
    assert_eq!(
        (cal.levels.len(), cal.refined, cal.kept_zeni),
        (4, zeni.len(), 0)
    );
    let right_fs = cal
        .levels
        .iter()
        .find(|l| l.side == Side::Right && l.kind == EventKind::FootStrike)
        .unwrap();
    assert_eq!((right_fs.from_side, right_fs.plate_events), (Side::Left, 1));
    // no plate event: Zeni's events unchanged, no level
    let (same, none) =
        calibrated_kinematics(&time, &zeni, &[], &sagittal, KinematicOptions::default()).unwrap();
    assert_eq!((same, none.levels.len()), (zeni.clone(), 0));
    // through detect: plates with the kinematic route refine; without sagittal markers, Zeni
    let fz: Vec<f64> = time
        .iter()
        .map(|&t| {
            if (1.165..1.785).contains(&t) {
                100.0
            } else {
                0.0
            }
        })
        .collect();
    let valid = vec![true; time.len()];
    let ff = [FootForce {
        side: Side::Left,
        time: &time,
        fz: &fz,
        valid: &valid,
    }];
    let plates = Some((&ff[..], PlateThresholds::default()));
    let kin = |sagittal| KinematicInput {
        time: &time,
        pelvis_x: &pelvis,
        feet: &feet,
        sagittal,
        options: KinematicOptions::default(),
    };
    let (d, src) = detect(
        SourceChoice::Kinematics,
        &EventInputs {
            plates,
            kinematics: Some(kin(&sagittal)),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!((d.len(), src), (zeni.len(), EventSource::Kinematics));
    assert_ne!(d, zeni);
    let (d, _) = detect(
        SourceChoice::Kinematics,
        &EventInputs {
            plates,
            kinematics: Some(kin(&[])),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(d, zeni);
    // a sagittal series of the wrong length is an error naming it
    let err = calibrated_kinematics(
        &time,
        &zeni,
        &plate,
        &[FootSagittal {
            side: Side::Left,
            heel: &lhs[..10],
            toe: &lts,
        }],
        KinematicOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("left heel"), "{err}");
}
