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

const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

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

/// Write an SVG figure of stacked `panels` against `x_label`, shading each `(start, end)` of
/// `shaded` (e.g. support phases) in light grey.
pub fn figure(path: &Path, title: &str, x_label: &str, panels: &[Panel<'_>], shaded: &[(f64, f64)]) -> Result<(), ReportError> {
    let err = |e: String| ReportError::Plot { path: path.to_path_buf(), message: e };
    let h = 120 + 300 * panels.len() as u32;
    let root = SVGBackend::new(path, (900, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = root.titled(title, ("sans-serif", 22)).map_err(|e| err(e.to_string()))?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (panel, area) in panels.iter().zip(areas.iter()) {
        let (x0, x1) = range(panel.series.iter().flat_map(|s| s.x.iter().copied()));
        let (y0, y1) = range(panel.series.iter().flat_map(|s| s.y.iter().copied()));
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(e.to_string()))?;
        chart.configure_mesh().x_desc(x_label).y_desc(&panel.y_label).light_line_style(WHITE.mix(0.0)).draw().map_err(|e| err(e.to_string()))?;
        for &(a, b) in shaded {
            chart
                .draw_series(std::iter::once(Rectangle::new([(a.max(x0), y0), (b.min(x1), y1)], RGBColor(225, 225, 225).filled())))
                .map_err(|e| err(e.to_string()))?;
        }
        if y0 < 0.0 && y1 > 0.0 {
            chart.draw_series(LineSeries::new([(x0, 0.0), (x1, 0.0)], BLACK.mix(0.4))).map_err(|e| err(e.to_string()))?;
        }
        for (k, s) in panel.series.iter().enumerate() {
            let color = COLORS[k % COLORS.len()];
            let pts: Vec<(f64, f64)> = s.x.iter().zip(s.y).filter(|(x, y)| x.is_finite() && y.is_finite()).map(|(x, y)| (*x, *y)).collect();
            let style = ShapeStyle::from(&color).stroke_width(2);
            let anno = if s.dashed {
                chart.draw_series(DashedLineSeries::new(pts, 6, 4, style)).map_err(|e| err(e.to_string()))?
            } else {
                chart.draw_series(LineSeries::new(pts, style)).map_err(|e| err(e.to_string()))?
            };
            anno.label(s.label.clone()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK.mix(0.3))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| err(e.to_string()))?;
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
    }
}
