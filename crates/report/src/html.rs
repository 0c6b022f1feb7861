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
#[cfg(test)]
fn jnum(v: f64) -> Value {
    if !v.is_finite() {
        return Value::Null;
    }
    if v == 0.0 {
        return json!(0);
    }
    json!(round6(v))
}

/// `v` rounded to 6 significant digits: the f64 nearest to `format!("{v:.5e}")` (exact
/// decimal rounding of `v`, ties to even). The report holds ~50 000 such numbers, and the
/// exact formatter (Grisu with a Dragon fallback, then a parse) was a quarter of a whole run's
/// time. Here: scale by an exact power of ten (one rounding, relative error ≤ 2⁻⁵³, so an
/// absolute error below 1e-9 on the 6-digit mantissa), round to the integer mantissa `m`, and
/// return `m · 10^(e−5)` as one multiplication or division by an exact power of ten (both
/// operands exact, one correct rounding: the nearest f64 to the decimal, as a parse of it
/// gives). Mantissas within 1e-6 of a rounding tie, and exponents whose power of ten is not
/// exact in f64, take the exact formatter.
fn round6(v: f64) -> f64 {
    const POW10: [f64; 23] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22];
    let exact = |v: f64| -> f64 { format!("{v:.5e}").parse().unwrap_or(v) };
    let a = v.abs();
    let mut e = a.log10().floor() as i32;
    for _ in 0..2 {
        // mantissa = a · 10^(5 − e), in [1e5, 1e6) when e = floor(log10 a)
        let k = 5 - e;
        if !(-22..=22).contains(&k) {
            return exact(v);
        }
        let m = if k >= 0 { a * POW10[k as usize] } else { a / POW10[(-k) as usize] };
        if m < 1e5 {
            e -= 1;
            continue;
        }
        if m >= 1e6 {
            e += 1;
            continue;
        }
        let f = m.floor();
        if (m - f - 0.5).abs() < 1e-6 {
            return exact(v);
        }
        let digits = if m - f > 0.5 { f + 1.0 } else { f };
        let r = if k >= 0 { digits / POW10[k as usize] } else { digits * POW10[(-k) as usize] };
        return if v < 0.0 { -r } else { r };
    }
    exact(v)
}

#[cfg(test)]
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

/// The page's data as a `Value` tree: the reference that [`data_text`] is checked against.
#[cfg(test)]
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

/// Appends a page number (as [`jnum`]'s value serializes): `null`, `0`, or the 6-digit value in
/// serde_json's own float format.
fn push_num(out: &mut Vec<u8>, v: f64) {
    use serde_json::ser::Formatter as _;
    if !v.is_finite() {
        out.extend_from_slice(b"null");
        return;
    }
    if v == 0.0 {
        out.push(b'0');
        return;
    }
    let r = round6(v);
    if !r.is_finite() {
        out.extend_from_slice(b"null");
        return;
    }
    let _ = serde_json::ser::CompactFormatter.write_f64(out, r);
}

fn push_nums(out: &mut Vec<u8>, v: impl IntoIterator<Item = f64>) {
    out.push(b'[');
    for (i, x) in v.into_iter().enumerate() {
        if i > 0 {
            out.push(b',');
        }
        push_num(out, x);
    }
    out.push(b']');
}

/// Appends a value as serde_json writes it (compact).
macro_rules! push_json {
    ($out:expr, $v:expr) => {
        serde_json::to_writer(&mut *$out, $v).expect("strings and JSON values always serialize")
    };
}

/// Appends `,"key":`.
fn push_key(out: &mut Vec<u8>, key: &str) {
    out.extend_from_slice(b",\"");
    out.extend_from_slice(key.as_bytes());
    out.extend_from_slice(b"\":");
}

/// The page's data as compact JSON text: the bytes `data_json(d)?.to_string()` gives (the
/// objects' keys in serde_json's sorted order, the numbers through [`jnum`]'s rounding and
/// serde_json's float format), written directly instead of through a `Value` tree of ~50 000
/// numbers; the same checks in the same order, so the same errors.
/// The `series` array of the page's data: the time-series plots as compact JSON text (see
/// [`render_html_with_series`]; the checks and errors of [`render_html`] for them).
pub fn series_json(plots: &[TimeSeriesPlot]) -> Result<Vec<u8>, ReportError> {
    let mut series = Vec::with_capacity(1 << 16);
    series.push(b'[');
    let mut prev_x: Option<(&[f64], usize, usize)> = None;
    for (pi, p) in plots.iter().enumerate() {
        if pi > 0 {
            series.push(b',');
        }
        series.extend_from_slice(b"{\"lines\":[");
        for (li, l) in p.lines.iter().enumerate() {
            let what = || format!("time-series plot {} '{}', line '{}'", pi + 1, p.title, l.name);
            check_len(&what(), l.values.len(), p.time.len())?;
            let color = check_color(&what(), &l.color)?;
            if li > 0 {
                series.push(b',');
            }
            series.extend_from_slice(b"{\"color\":");
            push_json!(&mut series, &color);
            push_key(&mut series, "dashed");
            push_json!(&mut series, &l.dashed);
            push_key(&mut series, "label");
            match &l.label {
                Some(x) => push_json!(&mut series, x.as_str()),
                None => push_json!(&mut series, human_label(&l.name).as_str()),
            }
            push_key(&mut series, "y");
            push_nums(&mut series, l.values.iter().copied());
            series.push(b'}');
        }
        series.push(b']');
        push_key(&mut series, "title");
        push_json!(&mut series, p.title.as_str());
        push_key(&mut series, "x");
        // plots of one table share its time column: its text is written once and copied
        let start = series.len();
        match prev_x {
            Some((t, a, b)) if t == p.time.as_slice() => series.extend_from_within(a..b),
            _ => push_nums(&mut series, p.time.iter().copied()),
        }
        prev_x = Some((p.time.as_slice(), start, series.len()));
        push_key(&mut series, "ylabel");
        push_json!(&mut series, p.y_label.as_str());
        series.push(b'}');
    }
    series.push(b']');
    Ok(series)
}

fn data_text(d: &ReportData, series: Option<Result<Vec<u8>, ReportError>>) -> Result<Vec<u8>, ReportError> {
    let series = match series {
        Some(s) => s?,
        None => series_json(&d.series)?,
    };
    let mut cycles = Vec::with_capacity(1 << 14);
    cycles.push(b'[');
    for (pi, p) in d.cycle_plots.iter().enumerate() {
        let name = format!("cycle plot {} '{}'", pi + 1, p.quantity);
        if pi > 0 {
            cycles.push(b',');
        }
        cycles.extend_from_slice(b"{\"curves\":[");
        for (ci, c) in p.curves.iter().enumerate() {
            check_len(&format!("{name}, curve '{}' mean", c.label), c.mean.len(), 101)?;
            if let Some(sd) = &c.sd {
                check_len(&format!("{name}, curve '{}' sd", c.label), sd.len(), 101)?;
            }
            let color = check_color(&format!("{name}, curve '{}'", c.label), &c.color)?;
            if ci > 0 {
                cycles.push(b',');
            }
            cycles.extend_from_slice(b"{\"color\":");
            push_json!(&mut cycles, &color);
            push_key(&mut cycles, "dashed");
            push_json!(&mut cycles, &c.dashed);
            push_key(&mut cycles, "label");
            push_json!(&mut cycles, c.label.as_str());
            push_key(&mut cycles, "sd");
            match &c.sd {
                Some(sd) => push_nums(&mut cycles, sd.iter().copied()),
                None => cycles.extend_from_slice(b"null"),
            }
            push_key(&mut cycles, "y");
            push_nums(&mut cycles, c.mean.iter().copied());
            cycles.push(b'}');
        }
        cycles.push(b']');
        push_key(&mut cycles, "normal");
        match &p.normal {
            Some(b) => {
                check_len(&format!("{name}, normal band lower"), b.lower.len(), 101)?;
                check_len(&format!("{name}, normal band upper"), b.upper.len(), 101)?;
                cycles.extend_from_slice(b"{\"hi\":");
                push_nums(&mut cycles, b.upper.iter().copied());
                push_key(&mut cycles, "label");
                push_json!(&mut cycles, b.label.as_str());
                push_key(&mut cycles, "lo");
                push_nums(&mut cycles, b.lower.iter().copied());
                cycles.push(b'}');
            }
            None => cycles.extend_from_slice(b"null"),
        }
        push_key(&mut cycles, "title");
        if p.title.is_empty() {
            push_json!(&mut cycles, human_label(&p.quantity).as_str());
        } else {
            push_json!(&mut cycles, p.title.as_str());
        }
        push_key(&mut cycles, "ylabel");
        push_json!(&mut cycles, human_label(&p.quantity).as_str());
        cycles.push(b'}');
    }
    cycles.push(b']');
    let mut stick = Vec::new();
    match &d.stick {
        None => stick.extend_from_slice(b"null"),
        Some(s) => {
            let nf = s.time.len();
            if s.dims != 2 && s.dims != 3 {
                return Err(ReportError::Input { input: "stick figure".into(), line: 0, message: format!("dims = {}, expected 2 or 3", s.dims) });
            }
            check_len("stick figure labels vs points", s.points.len(), s.labels.len())?;
            for (i, p) in s.points.iter().enumerate() {
                check_len(&format!("stick figure point '{}' frames", s.labels[i]), p.len(), nf)?;
            }
            for &(a, b) in &s.segments {
                if a >= s.labels.len() || b >= s.labels.len() {
                    return Err(ReportError::Input { input: "stick figure".into(), line: 0, message: format!("segment ({a}, {b}) names a point beyond the {} labels", s.labels.len()) });
                }
            }
            if !s.grf.is_empty() {
                check_len("stick figure grf frames", s.grf.len(), nf)?;
            }
            let k = s.dims as usize;
            stick.reserve(nf * s.points.len() * k * 10 + 1024);
            stick.extend_from_slice(b"{\"dims\":");
            push_json!(&mut stick, &s.dims);
            push_key(&mut stick, "grf");
            stick.push(b'[');
            for (fi, g) in s.grf.iter().enumerate() {
                if fi > 0 {
                    stick.push(b',');
                }
                stick.push(b'[');
                for (vi, v) in g.iter().enumerate() {
                    if vi > 0 {
                        stick.push(b',');
                    }
                    push_nums(&mut stick, v.cop[..k].iter().chain(&v.force[..k]).copied());
                }
                stick.push(b']');
            }
            stick.push(b']');
            push_key(&mut stick, "labels");
            push_json!(&mut stick, &s.labels);
            push_key(&mut stick, "pts");
            stick.push(b'[');
            for (pi, p) in s.points.iter().enumerate() {
                if pi > 0 {
                    stick.push(b',');
                }
                push_nums(&mut stick, p.iter().flat_map(|v| v[..k].iter().copied()));
            }
            stick.push(b']');
            push_key(&mut stick, "seg");
            stick.push(b'[');
            for (si, &(a, b)) in s.segments.iter().enumerate() {
                if si > 0 {
                    stick.push(b',');
                }
                push_json!(&mut stick, &[a, b]);
            }
            stick.push(b']');
            push_key(&mut stick, "t");
            push_nums(&mut stick, s.time.iter().copied());
            stick.push(b'}');
        }
    }
    let mut out = Vec::with_capacity(cycles.len() + series.len() + stick.len() + 4096);
    out.extend_from_slice(b"{\"cycles\":");
    out.extend_from_slice(&cycles);
    push_key(&mut out, "series");
    out.extend_from_slice(&series);
    push_key(&mut out, "stick");
    out.extend_from_slice(&stick);
    push_key(&mut out, "summary");
    push_json!(&mut out, &d.summary);
    push_key(&mut out, "title");
    push_json!(&mut out, d.title.as_str());
    push_key(&mut out, "warnings");
    push_json!(&mut out, &d.warnings);
    out.push(b'}');
    Ok(out)
}

/// `data` made safe inside `<script>`: no `</` (written `<\/`), and U+2028/9 (line breaks to
/// old parsers) escaped; returned as it is when it holds none of them (one scan, no copy).
fn escape_script(data: String) -> String {
    let needs = data.contains("</") || data.contains('\u{2028}') || data.contains('\u{2029}');
    if !needs {
        return data;
    }
    data.replace("</", "<\\/").replace('\u{2028}', "\\u2028").replace('\u{2029}', "\\u2029")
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
    render_page(d, None)
}

/// [`render_html`] with the `series` array already made by [`series_json`] (for example on
/// another thread while the caller did other work); `d.series` is not used. The same page as
/// `render_html` of `d` with those plots, and its errors (the series' first).
pub fn render_html_with_series(d: &ReportData, series: Result<Vec<u8>, ReportError>) -> Result<String, ReportError> {
    render_page(d, Some(series))
}

fn render_page(d: &ReportData, series: Option<Result<Vec<u8>, ReportError>>) -> Result<String, ReportError> {
    let data = String::from_utf8(data_text(d, series)?).expect("serde_json writes UTF-8");
    // inside <script>: no "</" may appear, and U+2028/9 are line breaks to old parsers
    let data = escape_script(data);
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

    /// The fast 6-digit rounding gives the exact formatter's number, bit for bit, over values
    /// of every magnitude, near ties, near powers of ten, subnormals and the extremes.
    #[test]
    fn round6_is_the_exact_formatters_number() {
        let exact = |v: f64| -> f64 { format!("{v:.5e}").parse().unwrap() };
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let mut vals = vec![1.0, -1.0, 0.1, 1e-300, 5e-324, f64::MAX, f64::MIN_POSITIVE, 999999.5, 999999.49999999, 123456.5, 0.1234565, 1.0e22, 1.0e23, 9.999995e-7, 1e-7, 99999.95];
        for _ in 0..200_000 {
            vals.push(f64::from_bits(next()));
            // ordinary magnitudes, as the report's angles, moments and forces
            let m = (next() % 1_000_000_000) as f64 / 1e3;
            let e = (next() % 30) as i32 - 15;
            vals.push(m * 10f64.powi(e));
            // exact 7-digit ties and their neighbours
            let t = (next() % 900_000 + 100_000) as f64 + 0.5;
            let s = 10f64.powi((next() % 20) as i32 - 10);
            vals.push(t * s);
            vals.push(f64::from_bits((t * s).to_bits() + 1));
            vals.push(f64::from_bits((t * s).to_bits() - 1));
        }
        for v in vals {
            if !v.is_finite() || v == 0.0 {
                continue;
            }
            assert_eq!(round6(v).to_bits(), exact(v).to_bits(), "{v:e}");
        }
    }

    /// The directly written data are the bytes of the `Value` tree's serialization, for every
    /// kind of content (gaps, ±0, ∞, colours, bands, both stick-figure views, text to escape),
    /// and the script escaping is the three replacements'.
    #[test]
    fn data_text_is_the_value_trees_text() {
        let wave = |n: usize, a: f64| -> Vec<f64> { (0..n).map(|i| a * (i as f64 * 0.37).sin() * 10f64.powi(i as i32 % 9 - 4)).collect() };
        let mut y = wave(7, 3.0);
        y[1] = f64::NAN;
        y[2] = -0.0;
        y[3] = f64::INFINITY;
        y[4] = f64::MAX;
        let curve = |sd: bool, c: Option<&str>| CycleCurve { label: "Left (\"2\" cycles)".into(), mean: wave(101, 2.0), sd: sd.then(|| wave(101, 0.5)), dashed: sd, color: c.map(str::to_string) };
        for dims in [2u8, 3] {
            let d = ReportData {
                title: "walk <1> \u{2028}".into(),
                summary: json!({"b": [1, 2.5, null], "a": {"z": "</script>", "y": -0.0}, "c": 1e-7}),
                warnings: vec!["w \"1\"".into(), "ü\n".into()],
                series: vec![
                    TimeSeriesPlot { title: "a".into(), y_label: "b".into(), time: vec![0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06], lines: vec![Line::new("knee_flexion_deg", y.clone()), Line { label: Some("Right".into()), dashed: true, color: Some(RIGHT_COLOR.into()), ..Line::new("x", wave(7, -1.0)) }] },
                    TimeSeriesPlot { title: String::new(), y_label: String::new(), time: vec![], lines: vec![] },
                    TimeSeriesPlot { title: "same time".into(), y_label: "c".into(), time: vec![0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06], lines: vec![Line::new("y", wave(7, 5.0))] },
                    TimeSeriesPlot { title: "again".into(), y_label: "c".into(), time: vec![0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06], lines: vec![] },
                ],
                cycle_plots: vec![
                    CyclePlot { quantity: "knee_flexion_deg".into(), title: String::new(), curves: vec![curve(true, Some(LEFT_COLOR)), curve(false, None)], normal: Some(Band { label: "Normal (lab)".into(), lower: wave(101, 1.0), upper: wave(101, 4.0) }) },
                    CyclePlot { quantity: "hip_power_w_per_kg".into(), title: "Hip".into(), curves: vec![], normal: None },
                ],
                stick: Some(StickFigure {
                    time: vec![0.0, 0.5],
                    labels: vec!["a".into(), "b\"".into()],
                    points: vec![vec![[0.1, 0.2, 0.3], [f64::NAN, 1.0, 2.0]], vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.123456789]]],
                    segments: vec![(0, 1)],
                    grf: vec![vec![], vec![GrfVector { cop: [0.1, 0.0, -0.2], force: [10.0, 700.123456, -3.0] }, GrfVector { cop: [0.0; 3], force: [1.0; 3] }]],
                    dims,
                }),
            };
            let text = String::from_utf8(data_text(&d, None).unwrap()).unwrap();
            assert_eq!(text.as_bytes(), data_text(&ReportData { series: Vec::new(), ..d.clone() }, Some(series_json(&d.series))).unwrap());
            assert_eq!(text, data_json(&d).unwrap().to_string());
            let old = |s: &str| s.replace("</", "<\\/").replace('\u{2028}', "\\u2028").replace('\u{2029}', "\\u2029");
            assert_eq!(escape_script(text.clone()), old(&text));
        }
        for t in ["", "plain", "a</b", "\u{2029}", "x\u{2028}y</", "<", "/<"] {
            assert_eq!(escape_script(t.to_string()), t.replace("</", "<\\/").replace('\u{2028}', "\\u2028").replace('\u{2029}', "\\u2029"));
        }
        // the same error, from the same first check, as the tree
        let mut bad = ReportData { cycle_plots: vec![CyclePlot { quantity: "q".into(), title: String::new(), curves: vec![CycleCurve { label: "L".into(), mean: vec![0.0; 100], sd: None, dashed: false, color: None }], normal: None }], ..Default::default() };
        bad.series.push(TimeSeriesPlot { title: "t".into(), y_label: String::new(), time: vec![0.0], lines: vec![Line { color: Some("red".into()), ..Line::new("n", vec![0.0]) }] });
        assert_eq!(data_text(&bad, None).unwrap_err().to_string(), data_json(&bad).unwrap_err().to_string());
        bad.series.clear();
        assert_eq!(data_text(&bad, None).unwrap_err().to_string(), data_json(&bad).unwrap_err().to_string());
    }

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
