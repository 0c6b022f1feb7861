//! Text formats (TRC, MOT/STO, CSV) on the real data in ../shared/data and on small
//! hand-written files for the error paths.

use myodyn_mocap::{csv_table, sto, trc, Location, MarkerSet, Storage};
use std::path::{Path, PathBuf};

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

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
}

fn assert_markers_equal(a: &MarkerSet, b: &MarkerSet) {
    assert_eq!(a.labels, b.labels);
    assert_eq!(a.frame_numbers, b.frame_numbers);
    assert_eq!(a.rate_hz.to_bits(), b.rate_hz.to_bits());
    assert!(same_bits(&a.time, &b.time));
    for (pa, pb) in a.positions.iter().zip(&b.positions) {
        assert_eq!(pa.len(), pb.len());
        for (x, y) in pa.iter().zip(pb) {
            assert!(same_bits(x, y), "{x:?} vs {y:?}");
        }
    }
}

fn assert_storage_equal(a: &Storage, b: &Storage) {
    assert_eq!(a.labels, b.labels);
    assert!(same_bits(&a.time, &b.time));
    for (ca, cb) in a.columns.iter().zip(&b.columns) {
        assert!(same_bits(ca, cb));
    }
    assert_eq!(a.columns.len(), b.columns.len());
}

fn write_file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn winter_walk_trc() {
    let Some(p) = data("winter-gait/walk.trc") else {
        return;
    };
    let m = trc::read(&p).unwrap();
    assert_eq!(m.n_frames(), 106);
    assert_eq!(
        m.labels,
        ["rib", "hip", "knee", "fibula", "ankle", "heel", "mt5", "toe"]
    );
    assert_eq!(m.rate_hz, 69.9);
    assert_eq!(m.file_units, "mm");
    assert_eq!(m.frame_numbers[0], 1);
    assert_eq!(*m.frame_numbers.last().unwrap(), 106);
    // First row: rib 469.8 1044.1 0 mm; Winter's Table A.1 gives 46.98, 104.41 cm.
    assert_eq!(m.marker("rib").unwrap()[0], [0.4698, 1.0441, 0.0]);
    assert_eq!(m.time[1], 0.014306);
    // cross-check every coordinate against the book's cm table
    let csv = csv_table::read(&data("winter-gait/raw_coordinates_cm.csv").unwrap()).unwrap();
    for (i, l) in m.labels.iter().enumerate() {
        let x = csv.column(&format!("{l}_x_cm")).unwrap();
        let y = csv.column(&format!("{l}_y_cm")).unwrap();
        for f in 0..m.n_frames() {
            assert!((m.positions[i][f][0] - x[f] / 100.0).abs() < 1e-12);
            assert!((m.positions[i][f][1] - y[f] / 100.0).abs() < 1e-12);
        }
    }
    assert!(m.missing_counts().iter().all(|&c| c == 0));
}

#[test]
fn isb_running_trc_and_mot() {
    let Some(p) = data("isb-running/running.trc") else {
        return;
    };
    let m = trc::read(&p).unwrap();
    assert_eq!((m.n_frames(), m.labels.len()), (6001, 4));
    assert_eq!(m.rate_hz, 10000.0);
    assert_eq!(
        m.marker("hip").unwrap()[0],
        [-1.188680633, 0.613356387, 0.0]
    );
    assert_eq!(m.time[6000], 0.6);
    let Some(g) = data("isb-running/running_grf.mot") else {
        return;
    };
    let s = sto::read(&g).unwrap();
    assert_eq!(s.n_rows(), 6001);
    assert_eq!(s.labels.len(), 9);
    assert_eq!(s.in_degrees, Some(false));
    assert_eq!(s.name, "isb_invdyn_benchmark_all.frc");
    assert!(s
        .column("ground_force_vy")
        .unwrap()
        .iter()
        .any(|&v| v > 500.0));
}

#[test]
fn opensim_gait_files() {
    let Some(p) = data("opensim-gait10dof18musc/ExperimentalData/subject01_walk.trc") else {
        return;
    };
    let m = trc::read(&p).unwrap();
    assert_eq!((m.n_frames(), m.labels.len(), m.rate_hz), (151, 41, 60.0));
    assert_eq!(
        m.marker("R.ASIS").unwrap()[0],
        [0.61724762, 1.05527502, 0.17078198]
    );
    let e = m.marker("R.ASISX").unwrap_err().to_string();
    assert!(
        e.contains("no marker 'R.ASISX'") && e.contains("L.ASIS, V.Sacral"),
        "{e}"
    );
    let s =
        trc::read(&data("opensim-gait10dof18musc/ExperimentalData/subject01_static.trc").unwrap())
            .unwrap();
    assert_eq!((s.n_frames(), s.labels.len()), (300, 49));

    let grf = sto::read(
        &data("opensim-gait10dof18musc/ExperimentalData/subject01_walk_grf.mot").unwrap(),
    )
    .unwrap();
    assert_eq!((grf.n_rows(), grf.labels.len()), (1501, 18));
    assert_eq!(grf.in_degrees, Some(true));
    assert_eq!(grf.name, "subject01_walk1_grf.mot");
    assert_eq!(grf.column("ground_force_vy").unwrap()[0], 745.4661142);
    assert_eq!(grf.column("1_ground_torque_z").unwrap()[1500], 0.99444594);
    assert_eq!(grf.header_value("nRows"), Some("1501"));

    let id = sto::read(
        &data("opensim-gait10dof18musc/reference/ID/Results/subject01_walk_ID.sto").unwrap(),
    )
    .unwrap();
    assert_eq!((id.n_rows(), id.labels.len()), (151, 10));
    assert_eq!(id.time[0], -5e-7);
    assert_eq!(
        id.column("lumbar_extension_moment").unwrap()[150],
        3.88919711
    );

    let ik =
        sto::read(&data("opensim-gait10dof18musc/reference/IK/subject01_walk_IK.mot").unwrap())
            .unwrap();
    assert_eq!((ik.n_rows(), ik.labels.len()), (151, 10));
    assert_eq!(ik.in_degrees, Some(true));
    assert_eq!(ik.name, "Coordinates");
    assert!(ik
        .header
        .iter()
        .any(|(k, v)| k.is_empty() && v == "Angles are in degrees."));
    assert_eq!(ik.column("pelvis_tilt").unwrap()[0], 10.32995988);
}

#[test]
fn round_trips_are_bit_exact() {
    let dir = tempfile::tempdir().unwrap();
    for rel in [
        "winter-gait/walk.trc",
        "isb-running/running.trc",
        "opensim-gait10dof18musc/ExperimentalData/subject01_walk.trc",
        "opensim-gait10dof18musc/ExperimentalData/subject01_static.trc",
    ] {
        let Some(p) = data(rel) else { continue };
        let a = trc::read(&p).unwrap();
        for units in [a.file_units.as_str(), "m", "cm", "millimeters"] {
            let out = dir.path().join("rt.trc");
            trc::write(&out, &a, units).unwrap();
            let b = trc::read(&out).unwrap();
            assert_eq!(b.file_units, units);
            assert_markers_equal(&a, &b);
        }
    }
    for rel in [
        "winter-gait/walk_grf.mot",
        "isb-running/running_grf.mot",
        "opensim-gait10dof18musc/ExperimentalData/subject01_walk_grf.mot",
        "opensim-gait10dof18musc/reference/ID/Results/subject01_walk_ID.sto",
        "opensim-gait10dof18musc/reference/IK/subject01_walk_IK.mot",
    ] {
        let Some(p) = data(rel) else { continue };
        let a = sto::read(&p).unwrap();
        let out = dir.path().join("rt.sto");
        sto::write(&out, &a).unwrap();
        let b = sto::read(&out).unwrap();
        assert_storage_equal(&a, &b);
        assert_eq!(a.header, b.header, "{rel}");
        assert_eq!(
            (a.name.as_str(), a.in_degrees),
            (b.name.as_str(), b.in_degrees)
        );
        let csv = dir.path().join("rt.csv");
        csv_table::write(&csv, &a).unwrap();
        let c = csv_table::read(&csv).unwrap();
        assert_storage_equal(&a, &c);
    }
    // no temporary files left behind
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 3, "{names:?}");
}

#[test]
fn winter_csv_tables() {
    let Some(p) = data("winter-gait/ground_reaction.csv") else {
        return;
    };
    assert!(
        csv_table::read(&p).is_err(),
        "the text 'event' column is not numeric"
    );
    let g = csv_table::read_skipping(&p, &["event"]).unwrap();
    assert_eq!(g.labels, ["frame", "ground_rx_N", "ground_ry_N", "cop_x_m"]);
    assert_eq!(g.n_rows(), 106);
    let e = csv_table::read_skipping(&p, &["nope"]).unwrap_err();
    assert_eq!(e.location, Location::Line(1));
}

const TRC: &str = "PathFileType\t4\t(X/Y/Z)\twalk.trc
DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames
100\t100\t3\t2\tUNITS\t100\t1\t3
Frame#\tTime\thip\t\t\tknee\t\t
\t\tX1\tY1\tZ1\tX2\tY2\tZ2

1\t0.00\t1\t2\t3\t4\t5\t6
2\t0.01\t1\t2\t3\t\t\t
3\t0.02\tNaN\t2\t3\t4\t5\tKNEE
";

#[test]
fn trc_units_missing_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let ok = TRC.replace("KNEE", "6");
    let p = write_file(dir.path(), "walk.trc", &ok.replace("UNITS", "cm"));
    let m = trc::read(&p).unwrap();
    assert_eq!(m.positions[0][0], [0.01, 0.02, 0.03]);
    assert_eq!(m.positions[1][0], [0.04, 0.05, 0.06]);
    assert!(
        m.positions[1][1].iter().all(|v| v.is_nan()),
        "blank marker is NaN"
    );
    assert!(
        m.positions[0][2].iter().all(|v| v.is_nan()),
        "NaN coordinate makes the point NaN"
    );
    assert_eq!(m.missing_counts(), [1, 1]);
    for (u, k) in [("m", 1.0), ("millimetres", 1e-3), ("Meters", 1.0)] {
        let p = write_file(dir.path(), "walk.trc", &ok.replace("UNITS", u));
        assert_eq!(trc::read(&p).unwrap().positions[1][2][2], 6.0 * k);
    }
    let p = write_file(dir.path(), "walk.trc", &ok.replace("UNITS", "inch"));
    let e = trc::read(&p).unwrap_err();
    assert_eq!(
        e.location,
        Location::LineColumn {
            line: 3,
            column: "Units".into()
        }
    );

    // the example of the brief
    let p = write_file(
        dir.path(),
        "walk.trc",
        &TRC.replace("UNITS", "mm").replace("KNEE", "abc"),
    );
    let e = trc::read(&p).unwrap_err();
    assert_eq!(
        e.location,
        Location::LineColumn {
            line: 9,
            column: "knee Z".into()
        }
    );
    assert!(
        e.to_string()
            .ends_with("walk.trc: line 9, column 'knee Z': expected a number, found 'abc'"),
        "{e}"
    );

    let cases: [(&str, &str, usize); 6] = [
        ("3\t0.02\t", "3\t0.01\t", 9),       // time not increasing
        ("3\t0.02\t", "3\t0.00\t", 9),       // time going back
        ("\t4\t5\tKNEE", "\t4\t5", 9),       // short row
        ("\t4\t5\tKNEE", "\t4\t5\t6\t7", 9), // long row
        ("100\t100\t3", "100\t100\t4", 3),   // NumFrames too large
        ("100\t100\t3", "100\t100\t2", 9),   // NumFrames too small (extra row)
    ];
    for (from, to, line) in cases {
        let text = TRC
            .replace("UNITS", "mm")
            .replace(from, to)
            .replace("KNEE", "6");
        let p = write_file(dir.path(), "walk.trc", &text);
        let e = trc::read(&p).unwrap_err();
        let l = match &e.location {
            Location::Line(l) => *l,
            Location::LineColumn { line, .. } => *line,
            other => panic!("{other:?}"),
        };
        assert_eq!(l, line, "{from} -> {to}: {e}");
        assert_eq!(e.file, p);
    }
    let p = write_file(
        dir.path(),
        "walk.trc",
        &TRC.replace("UNITS", "mm")
            .replace("KNEE", "6")
            .replace("\tknee", "\t"),
    );
    assert_eq!(trc::read(&p).unwrap_err().location, Location::Line(4));
    let p = write_file(
        dir.path(),
        "walk.trc",
        &TRC.replace("UNITS", "mm").replace("KNEE", "inf"),
    );
    assert!(trc::read(&p).unwrap_err().message.contains("finite"));
    let e = trc::read(&dir.path().join("absent.trc")).unwrap_err();
    assert_eq!(e.location, Location::None);
    assert!(e.to_string().contains("absent.trc: cannot read the file"));
}

const MOT: &str = "walk_grf
version=1
nRows=3
nColumns=3
inDegrees=no
endheader
time\ta\tb
0\t1\t2
0.5\tNaN\t3
1\t\t4
";

#[test]
fn sto_rules_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_file(dir.path(), "g.mot", MOT);
    let s = sto::read(&p).unwrap();
    assert_eq!(s.column("a").unwrap()[0], 1.0);
    assert!(s.column("a").unwrap()[1].is_nan() && s.column("a").unwrap()[2].is_nan());
    assert_eq!(s.column("b").unwrap(), [2.0, 3.0, 4.0]);
    assert!(s
        .column("c")
        .unwrap_err()
        .to_string()
        .contains("the file has: a, b"));
    let cases: [(&str, &str, Location); 6] = [
        ("nRows=3", "nRows=4", Location::Line(3)),
        ("nColumns=3", "nColumns=2", Location::Line(4)),
        (
            "0.5\tNaN",
            "0.5\t1x",
            Location::LineColumn {
                line: 9,
                column: "a".into(),
            },
        ),
        (
            "1\t\t4",
            "0.5\t\t4",
            Location::LineColumn {
                line: 10,
                column: "time".into(),
            },
        ),
        ("1\t\t4", "1\t4", Location::Line(10)),
        (
            "inDegrees=no",
            "inDegrees=maybe",
            Location::LineColumn {
                line: 5,
                column: "inDegrees".into(),
            },
        ),
    ];
    for (from, to, loc) in cases {
        let p = write_file(dir.path(), "g.mot", &MOT.replace(from, to));
        let e = sto::read(&p).unwrap_err();
        assert_eq!(e.location, loc, "{from} -> {to}: {e}");
    }
    let p = write_file(dir.path(), "g.mot", &MOT.replace("endheader\n", ""));
    assert!(sto::read(&p).unwrap_err().message.contains("endheader"));
    // a version-2 style header (OpenSim 4 TimeSeriesTable) without nRows
    let v2 = "DataRate=100.000000\nDataType=double\nversion=3\nOpenSimVersion=4.1\nendheader\ntime a\n0 1\n0.01 2\n";
    let p = write_file(dir.path(), "v2.sto", v2);
    let s = sto::read(&p).unwrap();
    assert_eq!(
        (s.name.as_str(), s.n_rows(), s.header_value("version")),
        ("", 2, Some("3"))
    );
    assert_eq!(s.column("a").unwrap(), [1.0, 2.0]);
}

#[test]
fn writers_are_atomic_and_validate() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_file(dir.path(), "g.mot", MOT);
    let mut s = sto::read(&p).unwrap();
    let out = dir.path().join("out.mot");
    sto::write(&out, &s).unwrap();
    let before = std::fs::read(&out).unwrap();
    s.columns[0].pop(); // inconsistent shape: refused, old file intact
    assert!(sto::write(&out, &s).is_err());
    assert_eq!(std::fs::read(&out).unwrap(), before);
    let e = sto::write(
        &dir.path().join("no/such/dir/x.mot"),
        &sto::read(&p).unwrap(),
    )
    .unwrap_err();
    assert!(e.message.contains("cannot write"));
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    let m = trc::read(&write_file(
        dir.path(),
        "w.trc",
        &TRC.replace("UNITS", "mm").replace("KNEE", "6"),
    ))
    .unwrap();
    assert!(trc::write(&dir.path().join("x.trc"), &m, "furlong").is_err());
    assert!(!dir.path().join("x.trc").exists());
}

/// A header values line padded with doubled tabs (opensim-models' Rajagopal
/// motion_capture_walk.trc) reads as its whitespace-separated values; the tab-aligned reading
/// still wins when it lines up with the keys.
#[test]
fn trc_header_values_with_doubled_tabs() {
    let text = "PathFileType\t4\t(X/Y/Z)\tx.trc\n\
DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n\
  100.0\t\t  100.0\t\t    2\t\t     1\t\t mm\t  100.0\t      1\t    2\n\
Frame#\tTime\tA\t\t\n\
\t\tX1\tY1\tZ1\n\
\n\
1\t0.00\t1\t2\t3\n\
2\t0.01\t4\t5\t6\n";
    let m = trc::parse(Path::new("doubled_tabs.trc"), text).unwrap();
    assert_eq!(m.rate_hz, 100.0);
    assert_eq!(m.n_frames(), 2);
    assert_eq!(m.positions[0][1], [0.004, 0.005, 0.006]);
    if let Some(p) = data("opensim-models/Pipelines/Rajagopal/ExpData/motion_capture_walk.trc") {
        let m = trc::read(&p).unwrap();
        assert_eq!((m.n_frames(), m.n_markers(), m.rate_hz), (238, 41, 100.0));
    }
}
