//! A synthetic `report.html` that exercises the page's drawing rules, for tools/browser_test.sh:
//! a line with a NaN gap (must be drawn as two pieces), a dashed line (dashed legend swatch),
//! a y range of −0.6 … 0.3 whose 0.2-steps reach zero as −5.6e−17 (no "-0" label),
//! raw column names (shown as human labels), mean ± SD bands and a labelled normal band, and a
//! planar stick figure (a swinging two-segment leg with a ground reaction).
//!
//! `cargo run -p myodyn-report --example report_fixture -- OUT.html`

use myodyn_report::html::{
    render_html, Band, CycleCurve, CyclePlot, GrfVector, Line, ReportData, StickFigure,
    TimeSeriesPlot, LEFT_COLOR, RIGHT_COLOR,
};
use serde_json::json;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .ok_or("usage: report_fixture OUT.html")?;
    let n = 201;
    let time: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
    let gap: Vec<f64> = time
        .iter()
        .map(|&t| {
            if (0.9..1.1).contains(&t) {
                f64::NAN
            } else {
                0.45 * (3.0 * t).sin() - 0.15
            }
        })
        .collect();
    let dashed: Vec<f64> = time.iter().map(|&t| 0.3 * (3.0 * t).cos()).collect();
    let pct: Vec<f64> = (0..=100).map(|p| p as f64).collect();
    let mean = |a: f64| -> Vec<f64> {
        pct.iter()
            .map(|p| a * (p * std::f64::consts::PI / 50.0).sin())
            .collect()
    };
    // a leg: hip fixed at (t, 0.9), knee and ankle swinging
    let (mut hip, mut knee, mut ankle) = (vec![], vec![], vec![]);
    let mut grf = vec![];
    for &t in &time {
        let a = 0.4 * (3.0 * t).sin();
        let h = [t, 0.9, 0.0];
        let k = [h[0] + 0.45 * a.sin(), h[1] - 0.45 * a.cos(), 0.0];
        let b = a - 0.3 * (1.0 + (3.0 * t).cos());
        let an = [k[0] + 0.45 * b.sin(), k[1] - 0.45 * b.cos(), 0.0];
        grf.push(if a < 0.0 {
            vec![GrfVector {
                cop: [an[0], 0.0, 0.0],
                force: [-60.0 * a, 700.0, 0.0],
            }]
        } else {
            vec![]
        });
        hip.push(h);
        knee.push(k);
        ankle.push(an);
    }
    let d = ReportData {
        title: "Report fixture".into(),
        summary: json!({"what": "synthetic page for the browser test", "nested": {"a": 1, "b": [1, 2]}}),
        warnings: vec!["a warning".into(), "another <warning> & more".into()],
        series: vec![TimeSeriesPlot {
            title: "Gap and dashed".into(),
            y_label: "Value".into(),
            time: time.clone(),
            lines: vec![
                Line::new("knee_flexion_deg", gap),
                Line {
                    dashed: true,
                    ..Line::new("hip_extension_moment_nm_per_kg", dashed)
                },
            ],
        }],
        cycle_plots: vec![CyclePlot {
            quantity: "ankle_power_w_per_kg".into(),
            title: String::new(),
            curves: vec![
                CycleCurve {
                    label: "Left".into(),
                    mean: mean(1.0),
                    sd: Some(vec![0.2; 101]),
                    dashed: false,
                    color: Some(LEFT_COLOR.into()),
                },
                CycleCurve {
                    label: "Right".into(),
                    mean: mean(0.8),
                    sd: Some(vec![0.1; 101]),
                    dashed: true,
                    color: Some(RIGHT_COLOR.into()),
                },
            ],
            normal: Some(Band {
                label: "Normal (fixture)".into(),
                lower: mean(1.2).iter().map(|v| v - 0.3).collect(),
                upper: mean(1.2).iter().map(|v| v + 0.3).collect(),
            }),
        }],
        stick: Some(StickFigure {
            time,
            labels: vec!["hip".into(), "knee".into(), "ankle".into()],
            points: vec![hip, knee, ankle],
            segments: vec![(0, 1), (1, 2)],
            grf,
            dims: 2,
        }),
    };
    std::fs::write(&out, render_html(&d)?)?;
    println!("wrote {out}");
    Ok(())
}
