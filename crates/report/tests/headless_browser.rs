//! report.html in a real headless browser (Debian's `chromium`): no script error, the stick
//! figure plays on load, and `#t=` opens it paused at that time. Prints
//! `SKIPPED (chromium absent)` and passes when there is no `chromium` on PATH (`.ci/run`
//! installs it; see `install_chromium` in tools/browser_test.sh, which runs the fuller checks).

use myodyn_report::html::{render_html, GrfVector, Line, ReportData, StickFigure, TimeSeriesPlot};
use std::path::Path;
use std::process::Command;

fn chromium() -> Option<&'static str> {
    ["chromium", "chromium-browser"].into_iter().find(|c| {
        Command::new(c)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

fn dump(bin: &str, profile: &Path, url: &str, budget_ms: u32) -> String {
    let out = Command::new(bin)
        .args([
            "--headless",
            "--disable-gpu",
            "--no-sandbox",
            "--no-first-run",
            "--host-resolver-rules=MAP * ~NOTFOUND",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--virtual-time-budget={budget_ms}"))
        .arg("--dump-dom")
        .arg(url)
        .output()
        .expect("chromium runs");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn attr(dom: &str, name: &str) -> Option<String> {
    let k = dom.find(&format!("{name}=\""))? + name.len() + 2;
    Some(dom[k..k + dom[k..].find('"')?].to_string())
}

#[test]
fn page_runs_without_errors_plays_and_opens_paused_at_t() {
    let Some(bin) = chromium() else {
        println!("SKIPPED (chromium absent)");
        return;
    };
    // a pendulum at 100 Hz for 2 s, a time series with a NaN gap, a ground reaction
    let time: Vec<f64> = (0..200).map(|i| i as f64 / 100.0).collect();
    let a: Vec<f64> = time.iter().map(|t| 0.5 * (3.0 * t).sin()).collect();
    let d = ReportData {
        title: "headless".into(),
        summary: serde_json::json!({"k": 1}),
        warnings: vec![],
        series: vec![TimeSeriesPlot {
            title: "angle".into(),
            y_label: "rad".into(),
            time: time.clone(),
            lines: vec![Line::new(
                "angle_rad",
                a.iter()
                    .enumerate()
                    .map(|(i, v)| if i == 50 { f64::NAN } else { *v })
                    .collect(),
            )],
        }],
        cycle_plots: vec![],
        stick: Some(StickFigure {
            time: time.clone(),
            labels: vec!["pivot".into(), "bob".into()],
            points: vec![
                vec![[0.0, 1.0, 0.0]; 200],
                a.iter().map(|&q| [q.sin(), 1.0 - q.cos(), 0.0]).collect(),
            ],
            segments: vec![(0, 1)],
            grf: a
                .iter()
                .map(|&q| {
                    vec![GrfVector {
                        cop: [q.sin(), 0.0, 0.0],
                        force: [0.0, 500.0, 0.0],
                    }]
                })
                .collect(),
            dims: 2,
        }),
    };
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("report.html");
    std::fs::write(&page, render_html(&d).unwrap()).unwrap();
    let url = format!("file://{}", page.display());
    let profile = dir.path().join("profile");
    let (d1, d2) = (
        dump(bin, &profile, &url, 300),
        dump(bin, &profile, &url, 800),
    );
    for dom in [&d1, &d2] {
        assert_eq!(
            attr(dom, "data-count").as_deref(),
            Some("0"),
            "page errors: {}",
            &dom[dom.find("report-errors").unwrap_or(0)..][..200.min(dom.len())]
        );
    }
    let (f1, f2): (usize, usize) = (
        attr(&d1, "data-frame").unwrap().parse().unwrap(),
        attr(&d2, "data-frame").unwrap().parse().unwrap(),
    );
    assert!(
        f2 > f1,
        "the animation does not advance: frame {f1} then {f2}"
    );
    let p = dump(bin, &profile, &format!("{url}#t=1.25"), 800);
    assert_eq!(
        attr(&p, "data-frame").as_deref(),
        Some("125"),
        "#t=1.25 opens at frame 125"
    );
    assert!(p.contains("<span id=\"tlabel\">1.250 s</span>"));
    println!("headless chromium: frames {f1} → {f2} while playing; #t=1.25 paused at frame 125");
}
