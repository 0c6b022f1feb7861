//! `report.html`: one self-contained page a person can look at.
//!
//! The page holds everything inline (styles, a small vanilla-JS renderer, the data as JSON): no
//! network, no external library. It shows the caller's summary (a JSON value) and warnings,
//! time-series plots, % gait-cycle plots with mean ± SD bands (and an optional normal band), and
//! an animated stick figure with the ground-reaction vector at the CoP: play / pause, a time
//! slider, the time-series cursors following it. It plays on load; `report.html#t=1.25` opens it
//! paused at the frame nearest 1.25 s. Planar figures (`dims = 2`) are drawn in the sagittal
//! view (x forward to the right, y up); 3D figures (`dims = 3`, y up) in an orthographic view
//! that the mouse rotates.
//!
//! For checking in a headless browser the page records every script error and `console.error`
//! in `window.__errors` and in `<pre id="report-errors">` (its `data-count` attribute), and the
//! stick figure's current frame in `data-frame` on `<div id="stick">`.

use crate::ReportError;
use serde_json::{json, Value};

/// A line of a time-series plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// Column name (e.g. `knee_flexion_deg`); the legend shows [`human_label`] of it unless
    /// `label` is given.
    pub name: String,
    /// Legend label overriding the column name.
    pub label: Option<String>,
    /// Values at the plot's time samples (NaN = gap, drawn as a gap).
    pub values: Vec<f64>,
    /// Dashed (e.g. a reference).
    pub dashed: bool,
    /// Colour `#rrggbb`; `None` for the page's palette (distinct colours in order).
    pub color: Option<String>,
}

impl Line {
    /// A solid line named by its column, in the palette's colour.
    pub fn new(name: impl Into<String>, values: Vec<f64>) -> Self {
        Self {
            name: name.into(),
            label: None,
            values,
            dashed: false,
            color: None,
        }
    }
}

/// Gait-lab convention colours: left red, right green.
pub const LEFT_COLOR: &str = "#d62728";
/// Gait-lab convention colours: left red, right green.
pub const RIGHT_COLOR: &str = "#2ca02c";

/// A plot over time.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeriesPlot {
    /// Title.
    pub title: String,
    /// y-axis label with unit, e.g. `Moment (N·m/kg)`.
    pub y_label: String,
    /// Time samples, s (increasing).
    pub time: Vec<f64>,
    /// Lines (each `values.len() == time.len()`).
    pub lines: Vec<Line>,
}

/// A mean curve over the gait cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleCurve {
    /// Legend label, e.g. `Left (4 cycles)`.
    pub label: String,
    /// Mean at 0, 1, …, 100 % (101 values; NaN = gap).
    pub mean: Vec<f64>,
    /// SD at the same points (drawn as a mean ± SD band), if any.
    pub sd: Option<Vec<f64>>,
    /// Dashed line.
    pub dashed: bool,
    /// Colour `#rrggbb` of the line and its band; `None` for the palette.
    pub color: Option<String>,
}

/// A band (lower, upper) over 0–100 %.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// Legend label, e.g. `Normal (lab 2024)`.
    pub label: String,
    /// Lower edge, 101 values.
    pub lower: Vec<f64>,
    /// Upper edge, 101 values.
    pub upper: Vec<f64>,
}

/// A plot over 0–100 % of the gait cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct CyclePlot {
    /// The quantity's column name (`knee_flexion_deg`): names the plot (via [`human_label`])
    /// and matches a normal band from [`parse_normal_bands`].
    pub quantity: String,
    /// Title; empty for [`human_label`] of `quantity`.
    pub title: String,
    /// Curves (e.g. left and right).
    pub curves: Vec<CycleCurve>,
    /// Normal band drawn behind the curves.
    pub normal: Option<Band>,
}

/// Ground reaction of one frame: where it acts and the force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrfVector {
    /// Centre of pressure, m.
    pub cop: [f64; 3],
    /// Force, N.
    pub force: [f64; 3],
}

/// An animated stick figure.
#[derive(Debug, Clone, PartialEq)]
pub struct StickFigure {
    /// Frame times, s (increasing).
    pub time: Vec<f64>,
    /// Point labels (markers, joint centres).
    pub labels: Vec<String>,
    /// `points[label][frame]` = `[x, y, z]`, m, x forward, y up (NaN = not drawn). For `dims = 2`
    /// only x and y are used.
    pub points: Vec<Vec<[f64; 3]>>,
    /// Segments as pairs of point indices.
    pub segments: Vec<(usize, usize)>,
    /// Ground reactions per frame (`grf[frame]`: one vector per foot or plate in contact); empty
    /// for none.
    pub grf: Vec<Vec<GrfVector>>,
    /// 2 (sagittal view) or 3 (rotatable view).
    pub dims: u8,
}

/// Everything the page shows.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReportData {
    /// Page title.
    pub title: String,
    /// Summary (shown as a table of its top-level keys, nested values as JSON).
    pub summary: Value,
    /// Warnings, shown in a box at the top.
    pub warnings: Vec<String>,
    /// Plots over time.
    pub series: Vec<TimeSeriesPlot>,
    /// Plots over the gait cycle.
    pub cycle_plots: Vec<CyclePlot>,
    /// Stick figure.
    pub stick: Option<StickFigure>,
}

/// A readable label for a column name: words capitalised, the unit suffix in brackets:
/// `knee_flexion_deg` → `Knee flexion (°)`, `hip_extension_moment_nm_per_kg` →
/// `Hip extension moment (N·m/kg)`, `ankle_power_w_per_kg` → `Ankle power (W/kg)`,
/// `grf_vertical_bw` → `GRF vertical (BW)`, `knee_moment` → `Knee moment`.
pub fn human_label(column: &str) -> String {
    const UNITS: [(&str, &str); 16] = [
        ("_nm_per_kg", "N·m/kg"),
        ("_w_per_kg", "W/kg"),
        ("_n_per_kg", "N/kg"),
        ("_m_per_s", "m/s"),
        ("_steps_per_min", "steps/min"),
        ("_deg", "°"),
        ("_rad", "rad"),
        ("_nm", "N·m"),
        ("_bw", "BW"),
        ("_pct", "%"),
        ("_w", "W"),
        ("_n", "N"),
        ("_m", "m"),
        ("_s", "s"),
        ("_kg", "kg"),
        ("_j", "J"),
    ];
    let (stem, unit) = UNITS
        .iter()
        .find(|(suf, _)| column.len() > suf.len() && column.ends_with(suf))
        .map_or((column, None), |(suf, u)| {
            (&column[..column.len() - suf.len()], Some(*u))
        });
    let words: Vec<String> = stem
        .split('_')
        .filter(|w| !w.is_empty())
        .enumerate()
        .map(|(i, w)| match w {
            "grf" | "cop" | "com" | "emg" => w.to_ascii_uppercase(),
            _ if i == 0 => {
                let mut c = w.chars();
                c.next().map_or(String::new(), |f| {
                    f.to_uppercase().collect::<String>() + c.as_str()
                })
            }
            _ => w.to_string(),
        })
        .collect();
    let mut s = words.join(" ");
    if let Some(u) = unit {
        s.push_str(&format!(" ({u})"));
    }
    s
}

/// Normal bands from CSV text with the columns of `gait_cycles_mean.csv`: `percent` (0…100,
/// 101 rows) and, per quantity, either `<q>_mean` and `<q>_sd` (band = mean ± SD) or `<q>_lower`
/// and `<q>_upper`. A `side` column, if present, must hold a single value. `source` names the
/// text in errors and in the band labels (`Normal (<source>)`).
pub fn parse_normal_bands(text: &str, source: &str) -> Result<Vec<(String, Band)>, ReportError> {
    let bad = |line: usize, msg: String| ReportError::Input {
        input: source.to_string(),
        line,
        message: msg,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, head) = lines
        .next()
        .ok_or_else(|| bad(1, "empty file; expected a header with 'percent'".into()))?;
    let cols: Vec<&str> = head.split(',').map(str::trim).collect();
    let ip = cols.iter().position(|c| *c == "percent").ok_or_else(|| {
        bad(
            1,
            format!("no 'percent' column; columns: {}", cols.join(", ")),
        )
    })?;
    let iside = cols.iter().position(|c| *c == "side");
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut side_seen: Option<String> = None;
    for (ln, l) in lines {
        let f: Vec<&str> = l.split(',').map(str::trim).collect();
        if f.len() != cols.len() {
            return Err(bad(
                ln + 1,
                format!("{} fields, the header has {}", f.len(), cols.len()),
            ));
        }
        if let Some(is) = iside {
            match &side_seen {
                None => side_seen = Some(f[is].to_string()),
                Some(s) if s != f[is] => {
                    return Err(bad(
                        ln + 1,
                        format!(
                            "side '{}' after '{s}': a normal band file holds one side (or none)",
                            f[is]
                        ),
                    ))
                }
                _ => {}
            }
        }
        let mut r = Vec::with_capacity(cols.len());
        for (k, v) in f.iter().enumerate() {
            if Some(k) == iside {
                r.push(f64::NAN);
                continue;
            }
            r.push(v.parse::<f64>().map_err(|_| {
                bad(
                    ln + 1,
                    format!("column '{}': '{v}' is not a number", cols[k]),
                )
            })?);
        }
        rows.push(r);
    }
    if rows.len() != 101 {
        return Err(bad(
            0,
            format!("{} data rows; expected 101 (percent 0 to 100)", rows.len()),
        ));
    }
    for (i, r) in rows.iter().enumerate() {
        if (r[ip] - i as f64).abs() > 1e-9 {
            return Err(bad(i + 2, format!("percent is {}, expected {i}", r[ip])));
        }
    }
    let col = |name: &str| {
        cols.iter()
            .position(|c| *c == name)
            .map(|k| rows.iter().map(|r| r[k]).collect::<Vec<f64>>())
    };
    let mut out = Vec::new();
    for c in &cols {
        let label = format!("Normal ({source})");
        if let Some(q) = c.strip_suffix("_mean") {
            let m = col(c).unwrap_or_default();
            let sd =
                col(&format!("{q}_sd")).ok_or_else(|| bad(1, format!("'{c}' without '{q}_sd'")))?;
            out.push((
                q.to_string(),
                Band {
                    label,
                    lower: m.iter().zip(&sd).map(|(a, b)| a - b).collect(),
                    upper: m.iter().zip(&sd).map(|(a, b)| a + b).collect(),
                },
            ));
        } else if let Some(q) = c.strip_suffix("_lower") {
            let up = col(&format!("{q}_upper"))
                .ok_or_else(|| bad(1, format!("'{c}' without '{q}_upper'")))?;
            out.push((
                q.to_string(),
                Band {
                    label,
                    lower: col(c).unwrap_or_default(),
                    upper: up,
                },
            ));
        }
    }
    if out.is_empty() {
        return Err(bad(
            1,
            "no '<quantity>_mean'/'_sd' or '_lower'/'_upper' columns".into(),
        ));
    }
    Ok(out)
}

impl ReportData {
    /// Give each cycle plot the normal band of its quantity, where one is given; returns the
    /// band names that matched no plot (to be reported as a warning by the caller).
    pub fn attach_normal_bands(&mut self, bands: Vec<(String, Band)>) -> Vec<String> {
        let mut unused = Vec::new();
        for (q, b) in bands {
            match self.cycle_plots.iter_mut().find(|p| p.quantity == q) {
                Some(p) => p.normal = Some(b),
                None => unused.push(q),
            }
        }
        unused
    }
}

/// A number for the page: 6 significant digits, NaN/∞ → null (a gap).
fn jnum(v: f64) -> Value {
    if !v.is_finite() {
        return Value::Null;
    }
    if v == 0.0 {
        return json!(0);
    }
    let s = format!("{v:.5e}");
    let r: f64 = s.parse().unwrap_or(v);
    json!(r)
}

fn jvec(v: &[f64]) -> Value {
    Value::Array(v.iter().map(|&x| jnum(x)).collect())
}

fn check_len(what: &str, got: usize, expected: usize) -> Result<(), ReportError> {
    if got != expected {
        return Err(ReportError::Input {
            input: "report data".into(),
            line: 0,
            message: format!("{what}: {got} values, expected {expected}"),
        });
    }
    Ok(())
}

fn check_color(what: &str, c: &Option<String>) -> Result<Value, ReportError> {
    match c {
        None => Ok(Value::Null),
        Some(c)
            if c.len() == 7
                && c.starts_with('#')
                && c[1..].chars().all(|x| x.is_ascii_hexdigit()) =>
        {
            Ok(json!(c))
        }
        Some(c) => Err(ReportError::Input {
            input: "report data".into(),
            line: 0,
            message: format!("{what}: colour '{c}' is not #rrggbb"),
        }),
    }
}

fn data_json(d: &ReportData) -> Result<Value, ReportError> {
    let mut series = Vec::new();
    for (pi, p) in d.series.iter().enumerate() {
        let mut lines = Vec::new();
        for l in &p.lines {
            check_len(
                &format!(
                    "time-series plot {} '{}', line '{}'",
                    pi + 1,
                    p.title,
                    l.name
                ),
                l.values.len(),
                p.time.len(),
            )?;
            let color = check_color(
                &format!(
                    "time-series plot {} '{}', line '{}'",
                    pi + 1,
                    p.title,
                    l.name
                ),
                &l.color,
            )?;
            lines.push(json!({"label": l.label.clone().unwrap_or_else(|| human_label(&l.name)), "y": jvec(&l.values), "dashed": l.dashed, "color": color}));
        }
        series.push(
            json!({"title": p.title, "ylabel": p.y_label, "x": jvec(&p.time), "lines": lines}),
        );
    }
    let mut cycles = Vec::new();
    for (pi, p) in d.cycle_plots.iter().enumerate() {
        let name = format!("cycle plot {} '{}'", pi + 1, p.quantity);
        let mut curves = Vec::new();
        for c in &p.curves {
            check_len(
                &format!("{name}, curve '{}' mean", c.label),
                c.mean.len(),
                101,
            )?;
            if let Some(sd) = &c.sd {
                check_len(&format!("{name}, curve '{}' sd", c.label), sd.len(), 101)?;
            }
            let color = check_color(&format!("{name}, curve '{}'", c.label), &c.color)?;
            curves.push(json!({"label": c.label, "y": jvec(&c.mean), "sd": c.sd.as_ref().map(|s| jvec(s)), "dashed": c.dashed, "color": color}));
        }
        let normal = match &p.normal {
            Some(b) => {
                check_len(&format!("{name}, normal band lower"), b.lower.len(), 101)?;
                check_len(&format!("{name}, normal band upper"), b.upper.len(), 101)?;
                json!({"label": b.label, "lo": jvec(&b.lower), "hi": jvec(&b.upper)})
            }
            None => Value::Null,
        };
        let title = if p.title.is_empty() {
            human_label(&p.quantity)
        } else {
            p.title.clone()
        };
        cycles.push(json!({"title": title, "ylabel": human_label(&p.quantity), "curves": curves, "normal": normal}));
    }
    let stick = match &d.stick {
        None => Value::Null,
        Some(s) => {
            let nf = s.time.len();
            if s.dims != 2 && s.dims != 3 {
                return Err(ReportError::Input {
                    input: "stick figure".into(),
                    line: 0,
                    message: format!("dims = {}, expected 2 or 3", s.dims),
                });
            }
            check_len(
                "stick figure labels vs points",
                s.points.len(),
                s.labels.len(),
            )?;
            for (i, p) in s.points.iter().enumerate() {
                check_len(
                    &format!("stick figure point '{}' frames", s.labels[i]),
                    p.len(),
                    nf,
                )?;
            }
            for &(a, b) in &s.segments {
                if a >= s.labels.len() || b >= s.labels.len() {
                    return Err(ReportError::Input {
                        input: "stick figure".into(),
                        line: 0,
                        message: format!(
                            "segment ({a}, {b}) names a point beyond the {} labels",
                            s.labels.len()
                        ),
                    });
                }
            }
            if !s.grf.is_empty() {
                check_len("stick figure grf frames", s.grf.len(), nf)?;
            }
            let k = s.dims as usize;
            let pts: Vec<Value> = s
                .points
                .iter()
                .map(|p| {
                    Value::Array(
                        p.iter()
                            .flat_map(|v| v[..k].iter().map(|&x| jnum(x)).collect::<Vec<_>>())
                            .collect(),
                    )
                })
                .collect();
            let grf: Vec<Value> = s
                .grf
                .iter()
                .map(|g| {
                    Value::Array(
                        g.iter()
                            .map(|v| {
                                Value::Array(
                                    v.cop[..k]
                                        .iter()
                                        .chain(&v.force[..k])
                                        .map(|&x| jnum(x))
                                        .collect(),
                                )
                            })
                            .collect(),
                    )
                })
                .collect();
            json!({"t": jvec(&s.time), "labels": s.labels, "pts": pts, "seg": s.segments.iter().map(|&(a, b)| json!([a, b])).collect::<Vec<_>>(), "grf": grf, "dims": s.dims})
        }
    };
    Ok(
        json!({"title": d.title, "summary": d.summary, "warnings": d.warnings, "series": series, "cycles": cycles, "stick": stick}),
    )
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

const TEMPLATE: &str = include_str!("html/report.html");
const SCRIPT: &str = include_str!("html/report.js");

/// The page as one string (write it as `report.html`).
///
/// (report data) => (self-contained HTML)
pub fn render_html(d: &ReportData) -> Result<String, ReportError> {
    let data = data_json(d)?.to_string();
    // inside <script>: no "</" may appear, and U+2028/9 are line breaks to old parsers
    let data = data
        .replace("</", "<\\/")
        .replace('\u{2028}', "\\u2028")
        .replace('\u{2029}', "\\u2029");
    let (head, rest) = TEMPLATE
        .split_once("__TITLE__")
        .expect("template has __TITLE__");
    let (mid, rest) = rest.split_once("__DATA__").expect("template has __DATA__");
    let (mid2, tail) = rest
        .split_once("__SCRIPT__")
        .expect("template has __SCRIPT__");
    Ok([head, &escape_html(&d.title), mid, &data, mid2, SCRIPT, tail].concat())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn human_labels() {
        assert_eq!(human_label("knee_flexion_deg"), "Knee flexion (°)");
        assert_eq!(
            human_label("hip_extension_moment_nm_per_kg"),
            "Hip extension moment (N·m/kg)"
        );
        assert_eq!(human_label("ankle_power_w_per_kg"), "Ankle power (W/kg)");
        assert_eq!(human_label("grf_vertical_bw"), "GRF vertical (BW)");
        assert_eq!(human_label("knee_moment"), "Knee moment");
        assert_eq!(human_label("walking_speed_m_per_s"), "Walking speed (m/s)");
    }

    #[test]
    fn normal_bands_parse_and_reject_bad_files() {
        let mut t = String::from(
            "side,percent,knee_flexion_deg_mean,knee_flexion_deg_sd,x_lower,x_upper\n",
        );
        for p in 0..=100 {
            t.push_str(&format!("left,{p},{},2,0,1\n", p as f64 / 10.0));
        }
        let b = parse_normal_bands(&t, "lab.csv").unwrap();
        assert_eq!(b.len(), 2);
        assert_eq!(b[0].0, "knee_flexion_deg");
        assert_eq!((b[0].1.lower[50], b[0].1.upper[50]), (3.0, 7.0));
        assert_eq!(b[0].1.label, "Normal (lab.csv)");
        let mut d = ReportData {
            cycle_plots: vec![CyclePlot {
                quantity: "knee_flexion_deg".into(),
                title: String::new(),
                curves: vec![],
                normal: None,
            }],
            ..Default::default()
        };
        assert_eq!(d.attach_normal_bands(b), vec!["x".to_string()]);
        assert!(d.cycle_plots[0].normal.is_some());
        let e = parse_normal_bands(&t.replace("left,7,", "left,7x,"), "lab.csv")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("lab.csv") && e.contains("line 9") && e.contains("'percent'"),
            "{e}"
        );
        let e = parse_normal_bands(
            &t.replace("right", "left")
                .replacen("left,3,", "right,3,", 1),
            "n.csv",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("one side"), "{e}");
        assert!(parse_normal_bands("percent,a_mean\n", "n").is_err());
    }

    #[test]
    fn page_is_self_contained_and_escapes_the_data() {
        let d = ReportData {
            title: "walk <1>".into(),
            summary: json!({"note": "</script><script>alert(1)</script>"}),
            warnings: vec!["w".into()],
            series: vec![TimeSeriesPlot {
                title: "a".into(),
                y_label: "b".into(),
                time: vec![0.0, 0.1],
                lines: vec![Line::new("knee_flexion_deg", vec![1.0, f64::NAN])],
            }],
            ..Default::default()
        };
        let h = render_html(&d).unwrap();
        assert!(h.contains("<title>walk &lt;1&gt;</title>"));
        assert_eq!(
            h.matches("</script>").count(),
            2,
            "only the page's own two script elements close"
        );
        // the only URL is the SVG namespace name, which is not fetched
        let no_ns = h.replace("'http://www.w3.org/2000/svg'", "");
        assert!(
            !no_ns.contains("http://")
                && !no_ns.contains("https://")
                && !h.contains(" src=")
                && !h.contains("<link"),
            "no external resource"
        );
        assert!(h.contains("[1.0,null]"), "NaN is a gap (null)");
        let mut bad = d.clone();
        bad.series[0].lines[0].values.pop();
        let e = render_html(&bad).unwrap_err().to_string();
        assert!(
            e.contains("line 'knee_flexion_deg'") && e.contains("1 values, expected 2"),
            "{e}"
        );
        let mut col = d.clone();
        col.series[0].lines[0].color = Some(LEFT_COLOR.into());
        assert!(render_html(&col).unwrap().contains("\"color\":\"#d62728\""));
        col.series[0].lines[0].color = Some("red\" onload=\"x".into());
        let e = render_html(&col).unwrap_err().to_string();
        assert!(e.contains("is not #rrggbb"), "{e}");
    }
}
