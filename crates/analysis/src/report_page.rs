//! `report.html` of a run (every model family): the summary and warnings, the run's tables over
//! time, the clinical quantities over time and over the gait cycle (mean ± SD per side, with
//! an optional normal band), and the stick figure.
//!
//! `(staged CSV tables, summary, warnings, gait result, stick figure) => (ReportData)`: every
//! staged table whose first column is `time` is plotted, its columns grouped by their suffix
//! (`_moment`, `_fx`, `_angle`, …) in plots of at most 8 lines (distinct colours).

use crate::gait_stage::{GaitResult, GaitTrial};
use crate::study::Study;
use crate::Result;
use myodyn_gait::Side;
use myodyn_report::html::{parse_normal_bands, render_html, CycleCurve, CyclePlot, Line, ReportData, StickFigure, TimeSeriesPlot, LEFT_COLOR, RIGHT_COLOR};
use myodyn_report::OutputSet;

/// Lines per time-series plot.
const MAX_LINES: usize = 8;
/// Tables with more data columns than this are summarised by their first ones (named in the
/// page's notes).
const MAX_COLUMNS: usize = 48;

/// Tables not plotted over time: the gait tables are shown over the cycle; long-format tables
/// have no time column.
const NOT_TIME_TABLES: [&str; 4] = ["events.csv", "gait_cycles.csv", "gait_cycles_mean.csv", "spatiotemporal.csv"];

fn unit_of(suffix: &str) -> &'static str {
    match suffix {
        "moment" | "mx" | "my" | "mz" | "torque" => "N·m",
        "force" | "fx" | "fy" | "fz" => "N",
        "power" => "W",
        "angle" => "rad",
        "omega" => "rad/s",
        "alpha" => "rad/s²",
        "u" => "rad/s or m/s",
        "udot" => "rad/s² or m/s²",
        _ => "",
    }
}

fn parse_table(text: &str) -> Option<(Vec<String>, Vec<f64>, Vec<Vec<f64>>)> {
    let mut lines = text.lines();
    let head: Vec<String> = lines.next()?.split(',').map(|s| s.trim().to_string()).collect();
    if head.first().map(String::as_str) != Some("time") || head.len() < 2 {
        return None;
    }
    let mut time = Vec::new();
    let mut cols = vec![Vec::new(); head.len() - 1];
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        if f.len() != head.len() {
            return None;
        }
        time.push(f[0].trim().parse::<f64>().ok()?);
        for (k, v) in f[1..].iter().enumerate() {
            cols[k].push(v.trim().parse::<f64>().unwrap_or(f64::NAN));
        }
    }
    if time.len() < 2 {
        return None;
    }
    Some((head[1..].to_vec(), time, cols))
}

fn group_key(name: &str) -> &str {
    let s = name.rsplit('_').next().unwrap_or("");
    if unit_of(s).is_empty() {
        ""
    } else {
        s
    }
}

/// Time-series plots of the staged tables.
fn table_plots(set: &OutputSet, notes: &mut Vec<String>) -> Vec<TimeSeriesPlot> {
    let mut plots = Vec::new();
    for name in set.files().iter().filter(|f| f.ends_with(".csv") && !NOT_TIME_TABLES.contains(&f.as_str())) {
        // a table kept in memory is the staged CSV's numbers (as parse_table reads them back)
        let (names, time, cols) = match set.kept_table(name) {
            Some(t) => {
                if t.columns.is_empty() || t.time.len() < 2 || t.columns.iter().any(|(_, v)| v.len() != t.time.len()) {
                    continue;
                }
                (t.columns.iter().map(|(n, _)| n.trim().to_string()).collect::<Vec<_>>(), t.time.clone(), t.columns.iter().map(|(_, v)| v.clone()).collect::<Vec<_>>())
            }
            None => {
                let Some(text) = set.read_staged(name) else { continue };
                let Some(parsed) = parse_table(&text) else { continue };
                parsed
            }
        };
        let shown = names.len().min(MAX_COLUMNS);
        if names.len() > MAX_COLUMNS {
            notes.push(format!("report: {name} has {} columns; its first {MAX_COLUMNS} are plotted (all are in the table)", names.len()));
        }
        let mut groups: Vec<(&str, Vec<usize>)> = Vec::new();
        for (k, n) in names.iter().enumerate().take(shown) {
            let g = group_key(n);
            match groups.iter_mut().find(|(h, _)| *h == g) {
                Some((_, v)) => v.push(k),
                None => groups.push((g, vec![k])),
            }
        }
        let stem = name.trim_end_matches(".csv");
        for (g, idx) in groups {
            let chunks: Vec<&[usize]> = idx.chunks(MAX_LINES).collect();
            for (c, chunk) in chunks.iter().enumerate() {
                let unit = unit_of(g);
                let title = format!("{}{}{}", myodyn_report::html::human_label(stem), if g.is_empty() { String::new() } else { format!(" — {g}") }, if chunks.len() > 1 { format!(" ({}/{})", c + 1, chunks.len()) } else { String::new() });
                plots.push(TimeSeriesPlot {
                    title,
                    y_label: if unit.is_empty() { table_unit(stem).unwrap_or("value").into() } else { format!("{g} ({unit})") },
                    time: time.clone(),
                    lines: chunk.iter().map(|&k| Line::new(names[k].clone(), cols[k].clone())).collect(),
                });
            }
        }
    }
    plots
}

/// The unit of a table whose column names carry none (the OpenSim tables' columns are named
/// after muscles and coordinates).
fn table_unit(stem: &str) -> Option<&'static str> {
    match stem {
        "muscle_forces" => Some("force (N; N·m for torque actuators)"),
        "activations" => Some("activation (0–1) or actuator control"),
        "kinematics" => Some("coordinate (rad or m)"),
        _ => None,
    }
}

fn side_label(s: Side) -> &'static str {
    match s {
        Side::Left => "Left",
        Side::Right => "Right",
    }
}

fn side_color(s: Side) -> String {
    match s {
        Side::Left => LEFT_COLOR.into(),
        Side::Right => RIGHT_COLOR.into(),
    }
}

/// The clinical quantities over time (one plot per quantity, left and right).
fn clinical_time_plots(trial: &GaitTrial) -> Vec<TimeSeriesPlot> {
    let mut names: Vec<&str> = Vec::new();
    for q in &trial.quantities {
        for (n, _, _) in &q.columns {
            if !names.contains(&n.as_str()) {
                names.push(n);
            }
        }
    }
    names
        .iter()
        .map(|n| TimeSeriesPlot {
            title: format!("{} over time", myodyn_report::html::human_label(n)),
            y_label: myodyn_report::html::human_label(n),
            time: trial.time.clone(),
            lines: trial
                .quantities
                .iter()
                .filter_map(|q| q.columns.iter().find(|(c, _, _)| c == n).map(|(_, v, _)| (q.side, v)))
                .map(|(s, v)| Line { label: Some(side_label(s).into()), dashed: s == Side::Right, color: Some(side_color(s)), ..Line::new(*n, v.clone()) })
                .collect(),
        })
        .collect()
}

/// Mean ± SD over the cycles, per side.
fn cycle_plots(g: &GaitResult) -> Vec<CyclePlot> {
    let mean = g.normalised.mean();
    mean.names
        .iter()
        .enumerate()
        .filter(|(q, _)| mean.groups.iter().any(|gr| gr.mean[*q].iter().any(|v| v.is_finite())))
        .map(|(q, name)| CyclePlot {
            quantity: name.clone(),
            title: String::new(),
            curves: mean
                .groups
                .iter()
                .filter(|gr| gr.side.is_some() && gr.mean[q].iter().any(|v| v.is_finite()))
                .map(|gr| {
                    let s = gr.side.unwrap_or(Side::Left);
                    CycleCurve {
                        label: format!("{} ({} cycles)", side_label(s), gr.n[q].iter().max().unwrap_or(&0)),
                        mean: gr.mean[q].to_vec(),
                        sd: Some(gr.sd[q].to_vec()),
                        dashed: s == Side::Right,
                        color: Some(side_color(s)),
                    }
                })
                .collect(),
            normal: None,
        })
        .collect()
}

/// The page's plots over time (the trial's clinical quantities, then the staged tables'
/// columns) and its notes about them (tables too wide to plot whole).
pub fn time_plots(set: &OutputSet, trial: Option<&GaitTrial>) -> (Vec<TimeSeriesPlot>, Vec<String>) {
    let mut notes = Vec::new();
    let mut series = Vec::new();
    if let Some(t) = trial {
        series.extend(clinical_time_plots(t));
    }
    series.extend(table_plots(set, &mut notes));
    (series, notes)
}

/// The page's plots over time already written as its `series` JSON
/// ([`myodyn_report::html::series_json`] of [`time_plots`]), with their notes.
pub struct PreparedSeries {
    /// The `series` array text, or its error.
    pub json: std::result::Result<Vec<u8>, myodyn_report::ReportError>,
    /// The notes of [`time_plots`].
    pub notes: Vec<String>,
}

/// `(the run's staged outputs, summary, warnings, gait, stick figure) => (report.html staged;
/// the warnings of the normal band: quantities it has that no plot shows)`.
#[allow(clippy::too_many_arguments)]
///
/// `series`: the plots over time made beforehand ([`time_plots`] then
/// [`myodyn_report::html::series_json`], e.g. on the second core during the gait stage; the gait
/// stage stages no table plotted over time); `None` makes them here. The same page either way.
pub fn stage_report(study: &Study, set: &mut OutputSet, title: &str, summary: &serde_json::Value, warnings: &[String], trial: Option<&GaitTrial>, gait: Option<&GaitResult>, stick: Option<StickFigure>, series: Option<PreparedSeries>) -> Result<Vec<String>> {
    let mut band_warnings = Vec::new();
    let (series, notes, series_json) = match series {
        Some(p) => (Vec::new(), p.notes, Some(p.json)),
        None => {
            let (s, n) = time_plots(set, trial);
            (s, n, None)
        }
    };
    // the page's summary without the run's timings, so that a report is the same file for the
    // same inputs (as every table is; summary.json keeps them)
    let mut summary = summary.clone();
    if let Some(m) = summary.as_object_mut() {
        m.remove("analysis_time_s");
        m.remove("timings_s");
        if let Some(sc) = m.get_mut("scale").and_then(|v| v.as_object_mut()) {
            sc.remove("time_s");
        }
    }
    let mut data = ReportData {
        title: title.to_string(),
        summary,
        warnings: warnings.iter().cloned().chain(notes.iter().cloned()).collect(),
        series,
        cycle_plots: gait.map(cycle_plots).unwrap_or_default(),
        stick,
    };
    if let Some(path) = study.output.as_ref().and_then(|o| o.normal_band.as_ref()) {
        let text = std::fs::read_to_string(path).map_err(|e| err!(Input, "[output] normal_band: cannot read {}: {e}", path.display()))?;
        let src = path.file_name().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
        let bands = parse_normal_bands(&text, &path.display().to_string()).map_err(|e| err!(Input, "[output] normal_band: {e}"))?;
        let bands = bands.into_iter().map(|(q, mut b)| {
            b.label = format!("Normal ({src})");
            (q, b)
        });
        let unused = data.attach_normal_bands(bands.collect());
        if !unused.is_empty() {
            let w = format!("report: the normal band file {} has quantities no cycle plot shows: {}", path.display(), unused.join(", "));
            data.warnings.push(w.clone());
            band_warnings.push(w);
        }
    }
    let html = match series_json {
        Some(j) => myodyn_report::html::render_html_with_series(&data, j),
        None => render_html(&data),
    }
    .map_err(|e| err!("report.html: {e}"))?;
    set.write_text("report.html", &html)?;
    Ok(band_warnings)
}
