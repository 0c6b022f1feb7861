//! Demo and browser-test fixture: builds `report.html` pages from real data.
//!
//! `cargo run -p myodyn-gait --example gait_report -- OUTDIR` writes
//! - `OUTDIR/vicon/`: the c3d.org Vicon walk (3D stick figure of the CGM 2.4 joint centres and
//!   markers, plate ground reaction at its CoP, Plug-in Gait angles over time and over the
//!   cycle, left and right), with `events.csv`, `gait_cycles.csv`, `gait_cycles_mean.csv`,
//!   `spatiotemporal.csv` and `report.html`;
//! - `OUTDIR/winter/report.html`: Winter's planar walk (sagittal stick figure, ground reaction,
//!   knee flexion from the segment angles through `convention`).
//!
//! Data: ../shared/data (third-party, read-only). Absent data is reported and skipped.

use myodyn_gait::convention::{clinical_angle_deg, per_body_weight, Joint};
use myodyn_gait::cycles::{cycles, normalise, Quantity, SideSeries};
use myodyn_gait::events::{events_csv, from_labelled, EventKind, GaitEvent, LabelledEvent};
use myodyn_gait::spatiotemporal::{spatiotemporal, Heel, COLUMNS};
use myodyn_gait::Side;
use myodyn_report::html::{
    render_html, CycleCurve, CyclePlot, GrfVector, Line, ReportData, StickFigure, TimeSeriesPlot,
    LEFT_COLOR, RIGHT_COLOR,
};
use serde_json::json;
use std::path::{Path, PathBuf};

type Res<T> = Result<T, Box<dyn std::error::Error>>;

fn data_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data"))
}

/// Lab (Z up, walking along −Y) → analysis frame (x forward, y up, z = x × y).
fn to_analysis(v: [f64; 3]) -> [f64; 3] {
    [-v[1], v[2], -v[0]]
}

fn cycle_plots(nc: &myodyn_gait::cycles::NormalisedCycles) -> Vec<CyclePlot> {
    let mean = nc.mean();
    mean.names
        .iter()
        .enumerate()
        .map(|(q, name)| CyclePlot {
            quantity: name.clone(),
            title: String::new(),
            curves: mean
                .groups
                .iter()
                .map(|g| CycleCurve {
                    label: format!(
                        "{} ({} cycles)",
                        match g.side {
                            Some(Side::Left) => "Left",
                            Some(Side::Right) => "Right",
                            None => "Both sides",
                        },
                        g.n[q].iter().max().unwrap_or(&0)
                    ),
                    mean: g.mean[q].to_vec(),
                    sd: Some(g.sd[q].to_vec()),
                    dashed: g.side == Some(Side::Right),
                    color: match g.side {
                        Some(Side::Left) => Some(LEFT_COLOR.into()),
                        Some(Side::Right) => Some(RIGHT_COLOR.into()),
                        None => None,
                    },
                })
                .collect(),
            normal: None,
        })
        .collect()
}

fn vicon(out: &Path) -> Res<()> {
    let p = data_dir().join("c3d/c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d");
    if !p.exists() {
        println!("SKIPPED (data absent): {}", p.display());
        return Ok(());
    }
    let c = myodyn_mocap::c3d::read(&p)?;
    let m = c.to_marker_set()?;
    let lab: Vec<LabelledEvent> = c
        .events
        .iter()
        .map(|e| LabelledEvent {
            label: &e.label,
            context: &e.context,
            time_s: e.time_s,
        })
        .collect();
    let ev: Vec<GaitEvent> = from_labelled(&lab)?;
    let mut cy = cycles(&ev)?;
    // the single plate was struck by the left foot (event Left-FP at 2.82 s): that left cycle's stance is on it
    for k in &mut cy {
        k.on_plate =
            k.side == Side::Left && k.start <= 2.82 && k.foot_off.is_some_and(|fo| fo >= 2.82);
    }
    let raw = |label: &str, k: usize| -> Res<Vec<f64>> {
        let i = c
            .point_labels
            .iter()
            .position(|l| l == label)
            .ok_or_else(|| format!("no point {label}"))?;
        Ok(c.points[i].iter().map(|v| v[k]).collect())
    };
    let (lk, rk, lh, rh, la, ra) = (
        raw("LKneeAngles", 0)?,
        raw("RKneeAngles", 0)?,
        raw("LHipAngles", 0)?,
        raw("RHipAngles", 0)?,
        raw("LAnkleAngles", 0)?,
        raw("RAnkleAngles", 0)?,
    );
    fn q<'a>(name: &'a str, values: &'a [f64]) -> Quantity<'a> {
        Quantity {
            name,
            values,
            kinetic: false,
        }
    }
    let sides = [
        SideSeries {
            side: Side::Left,
            time: &m.time,
            quantities: vec![
                q("hip_flexion_deg", &lh),
                q("knee_flexion_deg", &lk),
                q("ankle_dorsiflexion_deg", &la),
            ],
        },
        SideSeries {
            side: Side::Right,
            time: &m.time,
            quantities: vec![
                q("hip_flexion_deg", &rh),
                q("knee_flexion_deg", &rk),
                q("ankle_dorsiflexion_deg", &ra),
            ],
        },
    ];
    let nc = normalise(&cy, &sides, "")?;
    let heel = |l: &str| -> Res<Vec<[f64; 3]>> {
        Ok(m.marker(l)?.iter().map(|&v| to_analysis(v)).collect())
    };
    let (lheel, rheel) = (heel("LHEE")?, heel("RHEE")?);
    let st = spatiotemporal(
        &cy,
        &m.time,
        &[
            Heel {
                side: Side::Left,
                position: &lheel,
            },
            Heel {
                side: Side::Right,
                position: &rheel,
            },
        ],
    )?;
    // plate at the frames, in the analysis frame
    let plates = c.force_platforms()?;
    let pd = plates[0].data_at_frames(&c, &Default::default())?;
    let mass = 77.625;
    let grf: Vec<Vec<GrfVector>> = (0..m.n_frames())
        .map(|f| {
            let (cop, force) = (pd.cop[f], pd.force[f]);
            if cop.iter().all(|x| x.is_finite()) && force[2] > 20.0 {
                vec![GrfVector {
                    cop: to_analysis(cop),
                    force: to_analysis(force),
                }]
            } else {
                vec![]
            }
        })
        .collect();
    let names = [
        "LASI",
        "RASI",
        "RPSI",
        "LPSI",
        "LHJC_CGM_2.4",
        "LKJC_CGM_2.4",
        "LAJC_CGM_2.4",
        "LHEE",
        "LTOE",
        "RHJC_CGM_2.4",
        "RKJC_CGM_2.4",
        "RAJC_CGM_2.4",
        "RHEE",
        "RTOE",
        "LKNE",
        "RKNE",
        "LANK",
        "RANK",
    ];
    let mut points = Vec::new();
    for n in names {
        points.push(
            m.marker(n)?
                .iter()
                .map(|&v| to_analysis(v))
                .collect::<Vec<_>>(),
        );
    }
    let segments = vec![
        (0, 1),
        (1, 2),
        (2, 3),
        (3, 0),
        (4, 5),
        (5, 6),
        (6, 7),
        (7, 8),
        (6, 8),
        (9, 10),
        (10, 11),
        (11, 12),
        (12, 13),
        (11, 13),
        (0, 4),
        (3, 4),
        (1, 9),
        (2, 9),
    ];
    let fz_bw: Vec<f64> = pd
        .force
        .iter()
        .map(|f| per_body_weight(f[2], mass))
        .collect();
    let fx_bw: Vec<f64> = pd
        .force
        .iter()
        .map(|f| per_body_weight(-f[1], mass))
        .collect();
    let summary = json!({
        "file": p.file_name().map(|s| s.to_string_lossy().to_string()),
        "events": {"source": "c3d", "count": ev.len()},
        "cycles": {"left": cy.iter().filter(|k| k.side == Side::Left).count(), "right": cy.iter().filter(|k| k.side == Side::Right).count()},
        "body_mass_kg": mass,
        "spatiotemporal_mean_left": COLUMNS.iter().zip(st.mean_sd(Side::Left).0).map(|(k, v)| (k.to_string(), json!((v * 1000.0).round() / 1000.0))).collect::<serde_json::Map<_, _>>(),
        "spatiotemporal_mean_right": COLUMNS.iter().zip(st.mean_sd(Side::Right).0).map(|(k, v)| (k.to_string(), json!((v * 1000.0).round() / 1000.0))).collect::<serde_json::Map<_, _>>(),
    });
    let mut warnings = nc.warnings.clone();
    warnings
        .push("Plug-in Gait angles as the file stores them (sagittal components, degrees).".into());
    let report = ReportData {
        title: "Vicon walk (c3d.org sample, CGM 2.4)".into(),
        summary,
        warnings,
        series: vec![
            TimeSeriesPlot {
                title: "Knee flexion".into(),
                y_label: "Knee flexion (°)".into(),
                time: m.time.clone(),
                lines: vec![
                    Line {
                        label: Some("Left".into()),
                        color: Some(LEFT_COLOR.into()),
                        ..Line::new("knee_flexion_deg", lk.clone())
                    },
                    Line {
                        label: Some("Right".into()),
                        dashed: true,
                        color: Some(RIGHT_COLOR.into()),
                        ..Line::new("knee_flexion_deg", rk.clone())
                    },
                ],
            },
            TimeSeriesPlot {
                title: "Ground reaction (plate 1, left foot)".into(),
                y_label: "Force (BW)".into(),
                time: pd.time.clone(),
                lines: vec![
                    Line::new("grf_vertical_bw", fz_bw),
                    Line::new("grf_anterior_bw", fx_bw),
                ],
            },
        ],
        cycle_plots: cycle_plots(&nc),
        stick: Some(StickFigure {
            time: m.time.clone(),
            labels: names.iter().map(|s| s.to_string()).collect(),
            points,
            segments,
            grf,
            dims: 3,
        }),
    };
    let dir = out.join("vicon");
    std::fs::create_dir_all(&dir)?;
    std::fs::write(dir.join("events.csv"), events_csv(&ev))?;
    std::fs::write(dir.join("gait_cycles.csv"), nc.to_csv())?;
    std::fs::write(dir.join("gait_cycles_mean.csv"), nc.mean().to_csv())?;
    std::fs::write(dir.join("spatiotemporal.csv"), st.to_csv())?;
    std::fs::write(dir.join("report.html"), render_html(&report)?)?;
    println!("wrote {}", dir.join("report.html").display());
    Ok(())
}

fn winter(out: &Path) -> Res<()> {
    let d = data_dir().join("winter-gait");
    let (trc, mot) = (d.join("walk.trc"), d.join("walk_grf.mot"));
    if !trc.exists() || !mot.exists() {
        println!("SKIPPED (data absent): {}", d.display());
        return Ok(());
    }
    let m = myodyn_mocap::trc::read(&trc)?;
    let g = myodyn_mocap::sto::read(&mot)?;
    let mk = |l: &str| -> Res<Vec<[f64; 3]>> { Ok(m.marker(l)?.to_vec()) };
    let labels = [
        "rib", "hip", "knee", "fibula", "ankle", "heel", "mt5", "toe",
    ];
    let mut points = Vec::new();
    for l in labels {
        points.push(mk(l)?);
    }
    let (fx, fy, px) = (
        g.column("ground_force_vx")?,
        g.column("ground_force_vy")?,
        g.column("ground_force_px")?,
    );
    let grf: Vec<Vec<GrfVector>> = (0..m.n_frames())
        .map(|f| {
            if fy[f] > 20.0 {
                vec![GrfVector {
                    cop: [px[f], 0.0, 0.0],
                    force: [fx[f], fy[f], 0.0],
                }]
            } else {
                vec![]
            }
        })
        .collect();
    // planar knee flexion from the segment angles (proximal → distal lines, CCW from +x)
    let ang =
        |a: &[[f64; 3]], b: &[[f64; 3]], f: usize| (b[f][1] - a[f][1]).atan2(b[f][0] - a[f][0]);
    let knee: Vec<f64> = (0..m.n_frames())
        .map(|f| {
            clinical_angle_deg(
                Joint::Knee,
                ang(&points[1], &points[2], f),
                ang(&points[2], &points[4], f),
                0.0,
            )
        })
        .collect();
    let t = |frame: f64| (frame - 1.0) / m.rate_hz;
    let ev = vec![
        GaitEvent {
            time: t(28.0),
            side: Side::Right,
            kind: EventKind::FootStrike,
            source: myodyn_gait::events::EventSource::C3d,
        },
        GaitEvent {
            time: t(97.0),
            side: Side::Right,
            kind: EventKind::FootStrike,
            source: myodyn_gait::events::EventSource::C3d,
        },
        GaitEvent {
            time: t(70.0),
            side: Side::Right,
            kind: EventKind::FootOff,
            source: myodyn_gait::events::EventSource::C3d,
        },
    ];
    let cy = cycles(&ev)?;
    let nc = normalise(
        &cy,
        &[SideSeries {
            side: Side::Right,
            time: &m.time,
            quantities: vec![Quantity {
                name: "knee_flexion_deg",
                values: &knee,
                kinetic: false,
            }],
        }],
        "",
    )?;
    let report = ReportData {
        title: "Winter's walk (planar, right side)".into(),
        summary: json!({"source": "Winter (2009) Appendix A", "frames": m.n_frames(), "rate_hz": m.rate_hz, "body_mass_kg": 56.7}),
        warnings: vec!["One cycle only: no SD band.".into()],
        series: vec![
            TimeSeriesPlot {
                title: "Knee flexion (from the thigh and leg segment angles)".into(),
                y_label: "Knee flexion (°)".into(),
                time: m.time.clone(),
                lines: vec![Line::new("knee_flexion_deg", knee.clone())],
            },
            TimeSeriesPlot {
                title: "Ground reaction".into(),
                y_label: "Force (N)".into(),
                time: g.time.clone(),
                lines: vec![
                    Line::new("grf_vertical_n", fy.to_vec()),
                    Line {
                        dashed: true,
                        ..Line::new("grf_anterior_n", fx.to_vec())
                    },
                ],
            },
        ],
        cycle_plots: cycle_plots(&nc),
        stick: Some(StickFigure {
            time: m.time.clone(),
            labels: labels.iter().map(|s| s.to_string()).collect(),
            points,
            segments: vec![
                (0, 1),
                (1, 2),
                (2, 3),
                (3, 4),
                (2, 4),
                (4, 5),
                (5, 6),
                (6, 7),
                (4, 6),
            ],
            grf,
            dims: 2,
        }),
    };
    let dir = out.join("winter");
    std::fs::create_dir_all(&dir)?;
    std::fs::write(dir.join("report.html"), render_html(&report)?)?;
    println!("wrote {}", dir.join("report.html").display());
    Ok(())
}

fn main() -> Res<()> {
    let out = PathBuf::from(std::env::args().nth(1).ok_or("usage: gait_report OUTDIR")?);
    vicon(&out)?;
    winter(&out)?;
    Ok(())
}
