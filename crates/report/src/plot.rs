//! SVG line plots: one or more stacked panels sharing the time axis, with shaded intervals (e.g.
//! the support phase) like the seeds' figures.

use crate::ReportError;
use plotters::prelude::*;
use std::path::Path;

/// One line.
#[derive(Debug, Clone)]
pub struct Series<'a> {
    /// Legend label.
    pub label: String,
    /// x values.
    pub x: &'a [f64],
    /// y values (NaN breaks are skipped).
    pub y: &'a [f64],
    /// Dashed line (e.g. a reference or the second formulation).
    pub dashed: bool,
}

/// One panel of a figure.
#[derive(Debug, Clone)]
pub struct Panel<'a> {
    /// Panel title.
    pub title: String,
    /// y-axis label with unit, e.g. `moment (N·m)`.
    pub y_label: String,
    /// Lines.
    pub series: Vec<Series<'a>>,
}

/// Distinct colours (matplotlib's tab10 and two more), so that up to 12 lines of one panel
/// never share a colour; beyond that the dash pattern changes too.
const COLORS: [RGBColor; 12] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(0, 0, 128),
    RGBColor(128, 64, 0),
];

/// Colour of the shaded intervals (and of their legend swatch).
const SHADE: RGBColor = RGBColor(225, 225, 225);

fn range(vals: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    if hi - lo < 1e-12 {
        return (lo - 1.0, hi + 1.0);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// A tick label with as many decimals as the axis span needs, and never `-0`.
pub fn tick_label(v: f64, span: f64) -> String {
    let dec = if span > 0.0 && span.is_finite() { (2.0 - span.log10().floor()).clamp(0.0, 6.0) as usize } else { 2 };
    let s = format!("{v:.dec$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// The runs of consecutive finite points (a NaN or ∞ is a gap, not bridged).
pub fn finite_runs(x: &[f64], y: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut cur = Vec::new();
    for (a, b) in x.iter().zip(y) {
        if a.is_finite() && b.is_finite() {
            cur.push((*a, *b));
        } else if !cur.is_empty() {
            runs.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        runs.push(cur);
    }
    runs
}

/// A legend label: a column name (`residual_fx_n`) becomes words with its unit
/// (`Residual fx (N)`); a label with spaces is kept.
fn legend_label(label: &str) -> String {
    if label.contains(' ') || !label.contains('_') {
        label.to_string()
    } else {
        crate::html::human_label(label)
    }
}

/// Write an SVG figure of stacked `panels` against `x_label`, shading each `(start, end)` of
/// `shaded` in light grey; the shading is named "support (shaded)" in the legends. See
/// [`figure_with`].
pub fn figure(path: &Path, title: &str, x_label: &str, panels: &[Panel<'_>], shaded: &[(f64, f64)]) -> Result<(), ReportError> {
    figure_with(path, title, x_label, panels, shaded, "support (shaded)")
}

/// Write an SVG figure of stacked `panels` against `x_label`, shading each `(start, end)` of
/// `shaded` in light grey, named `shaded_label` in the legend.
///
/// Drawing rules: NaN breaks a line (never bridged); each line of a panel has its own colour
/// (12 distinct, then the dash pattern changes too); dashed lines have dashed legend swatches;
/// the legend is drawn in a strip right of the plot, never over the data; tick labels never
/// read `-0`; column names in legends are turned into words with units.
pub fn figure_with(path: &Path, title: &str, x_label: &str, panels: &[Panel<'_>], shaded: &[(f64, f64)], shaded_label: &str) -> Result<(), ReportError> {
    let err = |e: String| ReportError::Plot { path: path.to_path_buf(), message: e };
    let h = 120 + 300 * panels.len() as u32;
    let root = SVGBackend::new(path, (1100, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = root.titled(title, ("sans-serif", 22)).map_err(|e| err(e.to_string()))?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (panel, area) in panels.iter().zip(areas.iter()) {
        let (plot_area, legend_area) = area.split_horizontally(820);
        let (x0, x1) = range(panel.series.iter().flat_map(|s| s.x.iter().copied()));
        let (y0, y1) = range(panel.series.iter().flat_map(|s| s.y.iter().copied()));
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(&panel.title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(e.to_string()))?;
        let (xs, ys) = (x1 - x0, y1 - y0);
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(&panel.y_label)
            .x_label_formatter(&|v| tick_label(*v, xs))
            .y_label_formatter(&|v| tick_label(*v, ys))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        let visible: Vec<(f64, f64)> = shaded.iter().filter(|(a, b)| *b > x0 && *a < x1).copied().collect();
        for &(a, b) in &visible {
            chart.draw_series(std::iter::once(Rectangle::new([(a.max(x0), y0), (b.min(x1), y1)], SHADE.filled()))).map_err(|e| err(e.to_string()))?;
        }
        if y0 < 0.0 && y1 > 0.0 {
            chart.draw_series(LineSeries::new([(x0, 0.0), (x1, 0.0)], BLACK.mix(0.4))).map_err(|e| err(e.to_string()))?;
        }
        // (label, colour, dashed) of the legend, in order
        let mut legend: Vec<(String, RGBColor, bool)> = Vec::new();
        for (k, s) in panel.series.iter().enumerate() {
            let color = COLORS[k % COLORS.len()];
            let dashed = s.dashed ^ ((k / COLORS.len()) % 2 == 1);
            let style = ShapeStyle::from(&color).stroke_width(2);
            for run in finite_runs(s.x, s.y) {
                if dashed {
                    chart.draw_series(DashedLineSeries::new(run, 6, 4, style)).map_err(|e| err(e.to_string()))?;
                } else {
                    chart.draw_series(LineSeries::new(run, style)).map_err(|e| err(e.to_string()))?;
                }
            }
            legend.push((legend_label(&s.label), color, dashed));
        }
        // the legend strip: swatches (dashed for dashed lines, a grey box for the shading)
        let mut y = 40;
        for (label, color, dashed) in &legend {
            let st = color.stroke_width(2);
            if *dashed {
                legend_area.draw(&PathElement::new(vec![(8, y), (16, y)], st)).map_err(|e| err(e.to_string()))?;
                legend_area.draw(&PathElement::new(vec![(20, y), (28, y)], st)).map_err(|e| err(e.to_string()))?;
            } else {
                legend_area.draw(&PathElement::new(vec![(8, y), (28, y)], st)).map_err(|e| err(e.to_string()))?;
            }
            legend_area.draw(&Text::new(label.clone(), (34, y - 7), ("sans-serif", 13))).map_err(|e| err(e.to_string()))?;
            y += 20;
        }
        if !visible.is_empty() {
            legend_area.draw(&Rectangle::new([(8, y - 6), (28, y + 6)], SHADE.filled())).map_err(|e| err(e.to_string()))?;
            legend_area.draw(&Text::new(shaded_label.to_string(), (34, y - 7), ("sans-serif", 13))).map_err(|e| err(e.to_string()))?;
        }
    }
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn writes_an_svg_with_legend_and_shading() {
        let d = tempfile::tempdir().unwrap();
        let x: Vec<f64> = (0..50).map(|i| i as f64 * 0.02).collect();
        let y: Vec<f64> = x.iter().map(|t| (6.0 * t).sin()).collect();
        let p = d.path().join("a.svg");
        figure(&p, "test", "time (s)", &[Panel { title: "p".into(), y_label: "y".into(), series: vec![Series { label: "sin".into(), x: &x, y: &y, dashed: false }] }], &[(0.2, 0.4)]).unwrap();
        let s = std::fs::read_to_string(&p).unwrap();
        assert!(s.contains("<svg") && s.contains("sin"));
        assert!(s.contains("support (shaded)"), "the shading is named in the legend");
    }

    #[test]
    fn drawing_rules() {
        // -0 never appears, decimals follow the span
        assert_eq!(tick_label(-1e-17, 1.0), "0.00");
        assert_eq!(tick_label(-0.0, 100.0), "0");
        assert_eq!(tick_label(-0.25, 1.0), "-0.25");
        // NaN is a gap: two runs
        let x = [0.0, 1.0, 2.0, 3.0, 4.0];
        let y = [1.0, 2.0, f64::NAN, 3.0, 4.0];
        assert_eq!(finite_runs(&x, &y), vec![vec![(0.0, 1.0), (1.0, 2.0)], vec![(3.0, 3.0), (4.0, 4.0)]]);
        assert_eq!(legend_label("residual_fx_n"), "Residual fx (N)");
        assert_eq!(legend_label("knee moment"), "knee moment");
        // 9 lines: 9 distinct colours; a dashed one gets a dashed swatch (two pieces)
        let d = tempfile::tempdir().unwrap();
        let ys: Vec<Vec<f64>> = (0..9).map(|k| x.iter().map(|t| t * k as f64).collect()).collect();
        let series: Vec<Series> = ys.iter().enumerate().map(|(k, y)| Series { label: format!("line_{k}"), x: &x, y, dashed: k == 8 }).collect();
        let p = d.path().join("b.svg");
        figure(&p, "nine", "time (s)", &[Panel { title: "p".into(), y_label: "y".into(), series }], &[]).unwrap();
        let svg = std::fs::read_to_string(&p).unwrap();
        let colours: std::collections::BTreeSet<_> = COLORS[..9].iter().map(|c| format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)).filter(|h| svg.to_uppercase().contains(h.as_str())).collect();
        assert_eq!(colours.len(), 9, "{colours:?}");
        assert!(!svg.contains("support (shaded)"), "no shading, no shading legend");
        assert!(!svg.contains(">-0<") && !svg.contains(">-0.0<"));
    }
}
