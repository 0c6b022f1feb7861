//! The vertical-jump C3D (two type-4 plates) against the facts in the data README, and the
//! OpenSim ExternalLoads file.

use myodyn_mocap::c3d::{self, platform::PlatformOptions, PlatformType};
use myodyn_mocap::{external_loads, sto, Location};
use std::path::PathBuf;

fn data(rel: &str) -> Option<PathBuf> {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/"
    ))
    .join(rel);
    if p.exists() {
        Some(p)
    } else {
        println!("SKIPPED (data absent): {}", p.display());
        None
    }
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    s / n as f64
}

#[test]
fn vertical_jump_type4_plates() {
    let Some(p) = data("jump/vertical_jump_sample_jump2.c3d") else {
        return;
    };
    let c = c3d::read(&p).unwrap();
    assert_eq!(
        (
            c.point_rate_hz,
            c.analog.rate_hz,
            c.n_frames,
            c.point_labels.len()
        ),
        (120.0, 600.0, 264, 51)
    );
    assert_eq!(c.point_units, "mm");
    for l in ["RKNE", "RANK", "LKNE", "LANK"] {
        assert_eq!(
            c.point_file_labels.iter().filter(|x| *x == l).count(),
            2,
            "{l} repeats"
        );
        // the repeat is renamed, the first keeps the label
        let both = c.points_labelled(l);
        assert_eq!(both.len(), 2, "{l}");
        assert_eq!(c.point_labels[both[0]], l);
        assert_eq!(c.point_labels[both[1]], format!("{l}_2"));
    }
    assert!(
        c.warnings.iter().any(|w| w.contains("RKNE -> RKNE_2")),
        "{:?}",
        c.warnings
    );
    // names are unique, so the TRC header has no repeated column
    let mut names = c.point_labels.clone();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), 51);
    assert_eq!(
        c.analog.file_labels.iter().filter(|x| *x == "RGLU").count(),
        2
    );
    let rglu = c.analog_channels_labelled("RGLU");
    assert_eq!(
        (
            c.analog.labels[rglu[0]].as_str(),
            c.analog.labels[rglu[1]].as_str()
        ),
        ("RGLU", "RGLU_2")
    );
    // the lateral and medial knee markers are found by file label + description
    let lat = c.find_point("RKNE", Some("R.Knee")).unwrap();
    let med = c.find_point("RKNE", Some("R.Knee.Medial")).unwrap();
    assert_ne!(lat, med);
    assert_eq!(c.point_labels[med], "RKNE_2");
    assert!(c
        .find_point("RKNE", None)
        .unwrap_err()
        .to_string()
        .contains("R.Knee.Medial"));
    assert_eq!(c.find_point("RKNE_2", None).unwrap(), med);
    let st = c.analog_storage();
    assert!(st.index_of("RGLU").is_some() && st.index_of("RGLU_2").is_some());
    // events: Take-Off 0.6917 s and Landing 1.1833 s
    let ev = |n: &str| {
        c.events
            .iter()
            .find(|e| e.name() == n)
            .map(|e| e.time_s)
            .unwrap()
    };
    assert!((ev("Take-Off") - 0.6917).abs() < 1e-4);
    assert!((ev("Landing") - 1.1833).abs() < 1e-4);

    let pf = c.force_platforms().unwrap();
    assert_eq!(pf.len(), 2);
    assert!(pf.iter().all(|p| p.kind == PlatformType::Type4));
    let xs = |i: usize| {
        let x: Vec<f64> = pf[i].corners.iter().map(|c| c[0]).collect();
        (
            x.iter().cloned().fold(f64::INFINITY, f64::min),
            x.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let near =
        |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12;
    assert!(
        near(xs(0), (0.001, 0.499)) && near(xs(1), (0.511, 1.009)),
        "{:?} {:?}",
        xs(0),
        xs(1)
    );
    let opts = PlatformOptions::default();
    let d: Vec<_> = pf.iter().map(|p| p.data(&c, &opts).unwrap()).collect();
    let (to, land) = (ev("Take-Off"), ev("Landing"));
    let flight = |k: usize| {
        mean(
            (0..d[k].time.len())
                .filter(|&i| d[k].time[i] > to + 0.05 && d[k].time[i] < land - 0.05)
                .map(|i| d[k].force[i][2]),
        )
    };
    let (f1, f2) = (flight(0), flight(1));
    println!("flight offsets: {f1:.2} N, {f2:.2} N");
    assert!(
        (f1 - 5.0).abs() < 3.0 && (f2 - 19.0).abs() < 3.0,
        "{f1} {f2}"
    );
    // vertical force is the upward ground reaction; body weight scale in the support phase
    let support = mean(
        (0..d[0].time.len())
            .filter(|&i| d[0].time[i] < to - 0.1)
            .map(|i| d[0].force[i][2] + d[1].force[i][2]),
    );
    assert!(support > 300.0, "{support}");
    // CoP of plate 1 (left foot) lies on plate 1 where defined; plate 2 (19 N < 20 N) undefined in flight
    for (i, cop) in d[0].cop.iter().enumerate() {
        if !cop[0].is_nan() && d[0].force[i][2] > 100.0 {
            assert!(cop[0] > 0.001 && cop[0] < 0.499, "{cop:?}");
        }
    }
    assert!(
        d[1].n_cop_undefined > 0
            && d[1].cop.iter().filter(|c| c[0].is_nan()).count() == d[1].n_cop_undefined
    );
    // offset removal over the flight phase
    let win = Some((to + 0.05, land - 0.05));
    let d0 = pf[0]
        .data(
            &c,
            &PlatformOptions {
                offset_window_s: win,
                ..opts
            },
        )
        .unwrap();
    let after = mean(
        (0..d0.time.len())
            .filter(|&i| d0.time[i] >= to + 0.05 && d0.time[i] <= land - 0.05)
            .map(|i| d0.force[i][2]),
    );
    assert!(after.abs() < 1e-9, "{after}");
    // frame means: 5 analog samples per frame
    let fr = pf[0].data_at_frames(&c, &opts).unwrap();
    assert_eq!(fr.force.len(), 264);
    let m = mean((0..5).map(|s| d[0].force[5 * 10 + s][2]));
    assert!((fr.force[10][2] - m).abs() < 1e-9);
    assert_eq!(fr.time[10], c.frame_time(10));
    // an empty offset window is an error
    assert!(pf[0]
        .data(
            &c,
            &PlatformOptions {
                offset_window_s: Some((50.0, 51.0)),
                ..opts
            }
        )
        .is_err());
}

#[test]
fn opensim_external_loads() {
    let Some(x) = data("opensim-gait10dof18musc/ExperimentalData/subject01_walk_grf.xml") else {
        return;
    };
    let l = external_loads::read(&x).unwrap();
    assert_eq!(l.name, "WalkingGRF");
    assert_eq!(l.forces.len(), 2);
    assert_eq!(
        (
            l.forces[0].name.as_str(),
            l.forces[0].applied_to_body.as_str()
        ),
        ("right", "calcn_r")
    );
    assert_eq!(
        (
            l.forces[1].name.as_str(),
            l.forces[1].applied_to_body.as_str()
        ),
        ("left", "calcn_l")
    );
    assert_eq!(
        l.forces[1].force_columns(),
        [
            "1_ground_force_vx",
            "1_ground_force_vy",
            "1_ground_force_vz"
        ]
    );
    let mot = sto::read(&l.datafile_path().unwrap()).unwrap();
    let cols = l.resolve(&mot).unwrap();
    assert_eq!(mot.labels[cols[0].force[1]], "ground_force_vy");
    assert_eq!(mot.labels[cols[1].torque.unwrap()[2]], "1_ground_torque_z");
    // errors name the line of the force
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(&x)
        .unwrap()
        .replace("1_ground_force_v<", "2_ground_force_v<");
    let p = dir.path().join("bad.xml");
    std::fs::write(&p, &text).unwrap();
    let e = external_loads::read(&p).unwrap().resolve(&mot).unwrap_err();
    assert_eq!(e.location, Location::Line(23)); // <ExternalForce name="left">
    assert!(e.message.contains("2_ground_force_vx"));
    std::fs::write(&p, text.replace("</objects>", "")).unwrap();
    assert!(matches!(
        external_loads::read(&p).unwrap_err().location,
        Location::Line(_)
    ));
}
