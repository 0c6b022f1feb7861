//! TRC marker files (Motion Analysis "PathFileType 4", the format OpenSim reads).
//!
//! Layout (tab-separated):
//! ```text
//! PathFileType  4  (X/Y/Z)  <name>
//! DataRate  CameraRate  NumFrames  NumMarkers  Units  OrigDataRate  OrigDataStartFrame  OrigNumFrames
//! 60.00     60.00       151        41          mm     60.00         1                   151
//! Frame#  Time  R.ASIS  <tab> <tab>  L.ASIS ...
//!               X1  Y1  Z1  X2  Y2  Z2 ...
//! <blank line>
//! 1  0.000000  617.2  1055.3  170.8 ...
//! ```
//! Reading rules: the header keys are found by name on line 2 (any order); `Units` may be
//! `mm`, `cm`, `m` or their long spellings and coordinates are converted to metres exactly on
//! the decimal text (see [`crate::markers::length_unit_exp10`]); a blank coordinate or `NaN`
//! is a missing sample (NaN); every data row must have `2 + 3 * NumMarkers` fields (trailing
//! empty fields are ignored, a short row is an error, so a truncated file is detected); the
//! number of data rows must equal `NumFrames`; time must be strictly increasing.

use crate::error::{MocapError, Result};
use crate::markers::{length_unit_exp10, MarkerSet};
use crate::textio::{parse_scaled, push_scaled, read_text, shorten, split_fields, write_atomic};
use std::path::Path;

const AXES: [&str; 3] = ["X", "Y", "Z"];

/// Reads a TRC file; coordinates are returned in metres.
///
/// Errors name the line (and column, as `"<marker> X"`) of the first problem: missing header
/// keys, unknown units, a label count different from `NumMarkers`, malformed numbers, rows of
/// the wrong length, non-increasing time, or a row count different from `NumFrames`.
pub fn read(path: &Path) -> Result<MarkerSet> {
    let text = read_text(path)?;
    parse(path, &text)
}

/// Parses TRC text (as [`read`], with `path` used for error messages only).
pub fn parse(path: &Path, text: &str) -> Result<MarkerSet> {
    let err = |line: usize, msg: String| MocapError::line(path, line, msg);
    let end_line = text.lines().count() + 1;
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let mut next_line = |what: &str| {
        lines.next().ok_or_else(|| {
            MocapError::line(path, end_line, format!("the file ends before the {what}"))
        })
    };

    let (n1, l1) = next_line("'PathFileType' line")?;
    if !l1
        .trim_start_matches('\u{feff}')
        .trim_start()
        .starts_with("PathFileType")
    {
        return Err(err(
            n1,
            format!(
                "expected a TRC file starting with 'PathFileType', found '{}'",
                shorten(l1.trim())
            ),
        ));
    }
    let (_, keys_line) = next_line("header keys line (DataRate, NumFrames, ...)")?;
    let (nv, vals_line) = next_line("header values line")?;
    let keys: Vec<&str> = keys_line.split('\t').map(str::trim).collect();
    let mut vals: Vec<&str> = split_fields(vals_line).collect();
    // Some writers pad the values line with doubled tabs (opensim-models' Rajagopal
    // motion_capture_walk.trc: "100.0\t\t  100.0\t\t    238…"); OpenSim reads those files.
    // When the tab fields do not line up with the keys but the whitespace-separated ones do,
    // use the latter.
    if vals.len() != keys.len() {
        let ws: Vec<&str> = vals_line.split_whitespace().collect();
        if ws.len() == keys.len() {
            vals = ws;
        }
    }
    let value = |key: &str| -> Result<&str> {
        let i = keys
            .iter()
            .position(|k| k.eq_ignore_ascii_case(key))
            .ok_or_else(|| {
                err(
                    nv - 1,
                    format!(
                        "expected the header key '{key}', found keys: {}",
                        keys.join(", ")
                    ),
                )
            })?;
        match vals.get(i) {
            Some(v) if !v.is_empty() => Ok(*v),
            _ => Err(MocapError::line_column(
                path,
                nv,
                key,
                "missing header value".to_string(),
            )),
        }
    };
    let rate_s = value("DataRate")?;
    let rate_hz = parse_scaled(rate_s, 0)
        .ok()
        .filter(|r| r.is_finite() && *r > 0.0)
        .ok_or_else(|| {
            MocapError::line_column(
                path,
                nv,
                "DataRate",
                format!(
                    "expected a positive sampling rate in Hz, found '{}'",
                    shorten(rate_s)
                ),
            )
        })?;
    let count = |key: &str| -> Result<usize> {
        let s = value(key)?;
        s.parse::<usize>().map_err(|_| {
            MocapError::line_column(
                path,
                nv,
                key,
                format!("expected a non-negative integer, found '{}'", shorten(s)),
            )
        })
    };
    let n_frames = count("NumFrames")?;
    let n_markers = count("NumMarkers")?;
    let units = value("Units")?.to_string();
    let exp10 = length_unit_exp10(&units).ok_or_else(|| {
        MocapError::line_column(
            path,
            nv,
            "Units",
            format!(
                "expected a length unit (mm, cm or m), found '{}'",
                shorten(&units)
            ),
        )
    })?;

    let (nl, label_line) = next_line("marker label line (Frame#, Time, ...)")?;
    let mut lf = label_line.split('\t').map(str::trim);
    let first = lf.next().unwrap_or("");
    if !first.to_ascii_lowercase().starts_with("frame") {
        return Err(err(
            nl,
            format!(
                "expected the label line to start with 'Frame#', found '{}'",
                shorten(first)
            ),
        ));
    }
    let _time_label = lf.next();
    let labels: Vec<String> = lf.filter(|s| !s.is_empty()).map(String::from).collect();
    if labels.len() != n_markers {
        return Err(err(
            nl,
            format!(
                "NumMarkers (line {nv}) is {n_markers} but this line names {} markers",
                labels.len()
            ),
        ));
    }
    let (na, axis_line) = next_line("axis line (X1 Y1 Z1 ...)")?;
    let n_axes = split_fields(axis_line).filter(|s| !s.is_empty()).count();
    if n_axes != 3 * n_markers {
        return Err(err(
            na,
            format!(
                "expected {} axis names (X1 Y1 Z1 ... for {n_markers} markers), found {n_axes}",
                3 * n_markers
            ),
        ));
    }

    // capacity bounded by the text size, whatever the header claims
    let cap = n_frames.min(text.len() / 4 + 1);
    let mut frame_numbers = Vec::with_capacity(cap);
    let mut time: Vec<f64> = Vec::with_capacity(cap);
    let mut positions: Vec<Vec<[f64; 3]>> =
        (0..n_markers).map(|_| Vec::with_capacity(cap)).collect();
    let expected_fields = 2 + 3 * n_markers;
    let col_name = |field: usize| -> String {
        match field {
            0 => "Frame#".into(),
            1 => "Time".into(),
            f => format!("{} {}", labels[(f - 2) / 3], AXES[(f - 2) % 3]),
        }
    };
    for (ln, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        if time.len() == n_frames {
            return Err(err(
                ln,
                format!("more data rows than NumFrames = {n_frames} (line {nv}) announces"),
            ));
        }
        let mut nf = 0usize;
        let mut pending_empty = 0usize; // empty fields not yet known to be trailing
        let mut xyz = [0.0f64; 3];
        let mut handle = |field: usize, tok: &str| -> Result<()> {
            match field {
                0 => {
                    let fnum = tok.parse::<i64>().ok().or_else(|| {
                        tok.parse::<f64>()
                            .ok()
                            .filter(|v| v.fract() == 0.0 && v.abs() < 9e15)
                            .map(|v| v as i64)
                    });
                    let fnum = fnum.ok_or_else(|| {
                        MocapError::line_column(
                            path,
                            ln,
                            col_name(0),
                            format!("expected an integer frame number, found '{}'", shorten(tok)),
                        )
                    })?;
                    frame_numbers.push(fnum);
                }
                1 => {
                    let t = parse_scaled(tok, 0).map_err(|e| {
                        MocapError::line_column(path, ln, col_name(1), e.describe(tok))
                    })?;
                    if t.is_nan() {
                        return Err(MocapError::line_column(
                            path,
                            ln,
                            col_name(1),
                            "expected a time in seconds, found NaN",
                        ));
                    }
                    if let Some(&prev) = time.last() {
                        if t <= prev {
                            return Err(MocapError::line_column(
                                path,
                                ln,
                                col_name(1),
                                format!("time must increase: {t} s follows {prev} s"),
                            ));
                        }
                    }
                    time.push(t);
                }
                f => {
                    let v = if tok.is_empty() {
                        f64::NAN
                    } else {
                        parse_scaled(tok, exp10).map_err(|e| {
                            MocapError::line_column(path, ln, col_name(f), e.describe(tok))
                        })?
                    };
                    let axis = (f - 2) % 3;
                    xyz[axis] = v;
                    if axis == 2 {
                        let p = if xyz.iter().any(|c| c.is_nan()) {
                            [f64::NAN; 3]
                        } else {
                            xyz
                        };
                        positions[(f - 2) / 3].push(p);
                    }
                }
            }
            Ok(())
        };
        for tok in split_fields(line) {
            if tok.is_empty() && nf + pending_empty >= expected_fields {
                pending_empty += 1; // trailing empties beyond the expected count
                continue;
            }
            if nf + pending_empty >= expected_fields {
                return Err(err(ln, format!(
                    "expected {expected_fields} fields (Frame#, Time and 3 x {n_markers} coordinates), found more"
                )));
            }
            if tok.is_empty() && nf < 2 {
                return Err(MocapError::line_column(
                    path,
                    ln,
                    col_name(nf),
                    "expected a value, found an empty field",
                ));
            }
            handle(nf, tok)?;
            nf += 1;
        }
        if nf != expected_fields {
            return Err(err(ln, format!(
                "expected {expected_fields} fields (Frame#, Time and 3 x {n_markers} coordinates), found {nf}"
            )));
        }
    }
    if time.len() != n_frames {
        return Err(err(
            nv,
            format!(
                "NumFrames is {n_frames} but the file has {} data rows",
                time.len()
            ),
        ));
    }
    Ok(MarkerSet {
        source: path.to_path_buf(),
        rate_hz,
        frame_numbers,
        time,
        labels,
        positions,
        file_units: units,
    })
}

/// Writes a TRC file with coordinates in `units` (`mm`, `cm` or `m`; long spellings
/// accepted), via a temporary file renamed into place. Missing samples are written as `NaN`
/// (OpenSim 4's TRC reader, `TimeSeriesTableVec3`, takes NaN for missing, but refuses a row
/// whose last marker is blank: it drops the trailing empty fields and counts too few columns;
/// this reader takes both). Numbers are written in the shortest
/// decimal form that reads back exactly, so `read(write(m)) == m` bit for bit (with
/// `file_units` set to `units`).
pub fn write(path: &Path, m: &MarkerSet, units: &str) -> Result<()> {
    let bad = |msg: String| MocapError::file(path, msg);
    let exp10 = length_unit_exp10(units).ok_or_else(|| {
        bad(format!(
            "cannot write units '{units}': expected mm, cm or m"
        ))
    })?;
    m.check_shapes()
        .map_err(|e| bad(format!("inconsistent marker set: {e}")))?;
    if !(m.rate_hz.is_finite() && m.rate_hz > 0.0) {
        return Err(bad(format!(
            "the sampling rate must be positive, is {}",
            m.rate_hz
        )));
    }
    for l in &m.labels {
        if l.is_empty() || l.contains(['\t', '\n', '\r']) || l.trim() != l {
            return Err(bad(format!(
                "marker label '{l}' is empty, has blanks around it or contains a tab or newline"
            )));
        }
    }
    for w in m.time.windows(2) {
        if w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater) {
            return Err(bad(format!(
                "time must increase: {} s follows {} s",
                w[1], w[0]
            )));
        }
    }
    if m.time.iter().any(|t| !t.is_finite()) {
        return Err(bad("time has a NaN or infinite value".into()));
    }
    let n = m.n_frames();
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut out = String::with_capacity(64 + n * (16 + 30 * m.labels.len()));
    let mut scratch = String::new();
    let rate = crate::textio::fmt_f64(m.rate_hz);
    let first = m.frame_numbers.first().copied().unwrap_or(1);
    out.push_str(&format!("PathFileType\t4\t(X/Y/Z)\t{name}\n"));
    out.push_str("DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n");
    out.push_str(&format!(
        "{rate}\t{rate}\t{n}\t{}\t{units}\t{rate}\t{first}\t{n}\n",
        m.labels.len()
    ));
    out.push_str("Frame#\tTime");
    for l in &m.labels {
        out.push('\t');
        out.push_str(l);
        out.push_str("\t\t");
    }
    out.push_str("\n\t");
    for i in 1..=m.labels.len() {
        out.push_str(&format!("\tX{i}\tY{i}\tZ{i}"));
    }
    out.push_str("\n\n");
    for f in 0..n {
        out.push_str(&m.frame_numbers[f].to_string());
        out.push('\t');
        push_scaled(&mut out, &mut scratch, m.time[f], 0);
        for p in &m.positions {
            let v = p[f];
            let missing = v.iter().any(|c| !c.is_finite());
            for c in v {
                out.push('\t');
                if missing {
                    out.push_str("NaN");
                } else {
                    push_scaled(&mut out, &mut scratch, c, -exp10);
                }
            }
        }
        out.push('\n');
    }
    write_atomic(path, out.as_bytes())
}
