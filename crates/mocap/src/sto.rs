//! OpenSim storage files: `.mot` and `.sto` (the same text format).
//!
//! Layout:
//! ```text
//! subject01_walk1_grf.mot        <- optional name line (first line, without '=')
//! version=1                      <- key=value header lines (version 1 and 2+/TimeSeriesTable
//! nRows=1501                        headers alike; free text lines are kept with an empty key)
//! nColumns=19
//! inDegrees=yes
//! endheader
//! time  ground_force_vx  ...     <- column labels, the first one is the time column
//! 0     101.5119767      ...     <- data, tab or blank separated
//! ```
//! Reading rules: `nRows` and `nColumns` (when present) must match the data; `inDegrees` is
//! reported in [`Storage::in_degrees`] and **no angle is converted** (the file does not say
//! which columns are angles; convert with the model's coordinate types); `NaN` and empty
//! fields are missing samples (NaN); malformed numbers are errors with line and column; the
//! time column must be finite and strictly increasing.

use crate::error::{MocapError, Result};
use crate::textio::{parse_scaled, push_scaled, read_text, shorten, split_fields, write_atomic};
use std::path::{Path, PathBuf};

/// A table of time series: OpenSim `.mot`/`.sto` or CSV.
///
/// Shapes: `columns.len() == labels.len()`, `columns[c].len() == time.len()`. Values are as
/// written in the file (no unit conversion; see [`Storage::in_degrees`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Storage {
    /// File the data came from (used in error messages).
    pub source: PathBuf,
    /// Name line of the header (empty if the file has none).
    pub name: String,
    /// `inDegrees=yes/no` of the header, `None` if absent.
    pub in_degrees: Option<bool>,
    /// All header lines as `(key, value)`, in file order, including `version`, `nRows`,
    /// `nColumns` and `inDegrees`. Free text lines have an empty key.
    pub header: Vec<(String, String)>,
    /// Column labels, excluding the time column.
    pub labels: Vec<String>,
    /// Time of every row in seconds, strictly increasing.
    pub time: Vec<f64>,
    /// `columns[column][row]`.
    pub columns: Vec<Vec<f64>>,
}

impl Storage {
    /// Number of rows (time samples).
    pub fn n_rows(&self) -> usize {
        self.time.len()
    }

    /// Index of the first column with exactly this label.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == name)
    }

    /// The column with this label (time excluded). The error lists the labels the file has.
    pub fn column(&self, name: &str) -> Result<&[f64]> {
        match self.index_of(name) {
            Some(i) => Ok(&self.columns[i]),
            None => Err(MocapError::file(
                self.source.clone(),
                format!(
                    "no column '{name}'; the file has: {}",
                    self.labels.join(", ")
                ),
            )),
        }
    }

    /// Value of a header key (first occurrence), if present.
    pub fn header_value(&self, key: &str) -> Option<&str> {
        self.header
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// Checks the shape invariants documented on the type.
    pub fn check_shapes(&self) -> std::result::Result<(), String> {
        if self.columns.len() != self.labels.len() {
            return Err(format!(
                "{} columns for {} labels",
                self.columns.len(),
                self.labels.len()
            ));
        }
        for (l, c) in self.labels.iter().zip(&self.columns) {
            if c.len() != self.time.len() {
                return Err(format!(
                    "column '{l}' has {} rows, time has {}",
                    c.len(),
                    self.time.len()
                ));
            }
        }
        Ok(())
    }
}

/// Reads a `.mot` or `.sto` file.
pub fn read(path: &Path) -> Result<Storage> {
    let text = read_text(path)?;
    parse(path, &text)
}

/// Parses storage text (as [`read`], with `path` used for error messages only).
pub fn parse(path: &Path, text: &str) -> Result<Storage> {
    let end_line = text.lines().count() + 1;
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let mut name = String::new();
    let mut header: Vec<(String, String)> = Vec::new();
    let mut in_degrees = None;
    let mut n_rows_decl: Option<(usize, usize)> = None; // (value, line)
    let mut n_cols_decl: Option<(usize, usize)> = None;
    let mut found_end = false;
    let mut first = true;
    for (ln, raw) in lines.by_ref() {
        let line = raw.trim_start_matches('\u{feff}').trim();
        if line.eq_ignore_ascii_case("endheader") {
            found_end = true;
            break;
        }
        if line.is_empty() {
            first = false;
            continue;
        }
        match line.split_once('=') {
            Some((k, v)) => {
                let (k, v) = (k.trim(), v.trim());
                let int = |v: &str| {
                    v.parse::<usize>().map_err(|_| {
                        MocapError::line_column(
                            path,
                            ln,
                            k,
                            format!("expected a non-negative integer, found '{}'", shorten(v)),
                        )
                    })
                };
                match k {
                    "nRows" => n_rows_decl = Some((int(v)?, ln)),
                    "nColumns" => n_cols_decl = Some((int(v)?, ln)),
                    "inDegrees" => {
                        in_degrees = Some(match v.to_ascii_lowercase().as_str() {
                            "yes" | "true" | "1" => true,
                            "no" | "false" | "0" => false,
                            _ => {
                                return Err(MocapError::line_column(
                                    path,
                                    ln,
                                    k,
                                    format!("expected yes or no, found '{}'", shorten(v)),
                                ))
                            }
                        })
                    }
                    _ => {}
                }
                header.push((k.to_string(), v.to_string()));
            }
            None if first => name = line.to_string(),
            None => header.push((String::new(), line.to_string())),
        }
        first = false;
    }
    if !found_end {
        return Err(MocapError::line(path, end_line, "the file ends without an 'endheader' line: expected an OpenSim .mot/.sto header ending with 'endheader'"));
    }
    // Column labels: the first non-blank line after endheader.
    let (label_ln, labels_all) = loop {
        match lines.next() {
            None => {
                return Err(MocapError::line(
                    path,
                    end_line,
                    "the file ends before the column label line",
                ))
            }
            Some((_, l)) if l.trim().is_empty() => continue,
            Some((ln, l)) => {
                let mut v: Vec<String> = split_fields(l).map(String::from).collect();
                while v.last().is_some_and(|s| s.is_empty()) {
                    v.pop();
                }
                break (ln, v);
            }
        }
    };
    if labels_all.is_empty() || !labels_all[0].eq_ignore_ascii_case("time") {
        return Err(MocapError::line(
            path,
            label_ln,
            format!(
                "expected the column labels to start with 'time', found '{}'",
                shorten(labels_all.first().map(String::as_str).unwrap_or(""))
            ),
        ));
    }
    if let Some(i) = labels_all.iter().position(|s| s.is_empty()) {
        return Err(MocapError::line(
            path,
            label_ln,
            format!("column {} has an empty label", i + 1),
        ));
    }
    if let Some((nc, ln)) = n_cols_decl {
        if nc != labels_all.len() {
            return Err(MocapError::line(
                path,
                ln,
                format!(
                    "nColumns is {nc} but the label line (line {label_ln}) has {} columns",
                    labels_all.len()
                ),
            ));
        }
    }
    let labels: Vec<String> = labels_all[1..].to_vec();
    let cap = n_rows_decl
        .map(|(n, _)| n.min(text.len() / (2 * labels_all.len()) + 1))
        .unwrap_or(0);
    let mut time: Vec<f64> = Vec::with_capacity(cap);
    let mut columns: Vec<Vec<f64>> = labels.iter().map(|_| Vec::with_capacity(cap)).collect();
    for (ln, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        parse_row(path, ln, line, &labels_all, &mut time, &mut columns)?;
    }
    if let Some((nr, ln)) = n_rows_decl {
        if nr != time.len() {
            return Err(MocapError::line(
                path,
                ln,
                format!("nRows is {nr} but the file has {} data rows", time.len()),
            ));
        }
    }
    Ok(Storage {
        source: path.to_path_buf(),
        name,
        in_degrees,
        header,
        labels,
        time,
        columns,
    })
}

/// Parses one data row (time first) into `time` and `columns`, checking the field count,
/// numbers and time order. `labels_all` includes the time label.
fn parse_row(
    path: &Path,
    ln: usize,
    line: &str,
    labels_all: &[String],
    time: &mut Vec<f64>,
    columns: &mut [Vec<f64>],
) -> Result<()> {
    let ncols = labels_all.len();
    let mut nf = 0usize;
    for tok in split_fields(line) {
        if nf >= ncols {
            if tok.is_empty() {
                continue;
            }
            return Err(MocapError::line(
                path,
                ln,
                format!(
                    "expected {ncols} values, found more (value '{}')",
                    shorten(tok)
                ),
            ));
        }
        let col = &labels_all[nf];
        let v = if tok.is_empty() && nf > 0 {
            f64::NAN
        } else {
            parse_scaled(tok, 0)
                .map_err(|e| MocapError::line_column(path, ln, col.as_str(), e.describe(tok)))?
        };
        if nf == 0 {
            if v.is_nan() {
                return Err(MocapError::line_column(
                    path,
                    ln,
                    col.as_str(),
                    "expected a time in seconds, found NaN",
                ));
            }
            if let Some(&prev) = time.last() {
                if v <= prev {
                    return Err(MocapError::line_column(
                        path,
                        ln,
                        col.as_str(),
                        format!("time must increase: {v} s follows {prev} s"),
                    ));
                }
            }
            time.push(v);
        } else {
            columns[nf - 1].push(v);
        }
        nf += 1;
    }
    if nf != ncols {
        // Roll back the partial row so the shapes stay consistent (the caller returns anyway).
        if nf > 0 {
            time.pop();
            for c in columns.iter_mut().take(nf - 1) {
                c.pop();
            }
        }
        return Err(MocapError::line(
            path,
            ln,
            format!("expected {ncols} values, found {nf}"),
        ));
    }
    Ok(())
}

/// Writes a `.mot`/`.sto` file via a temporary file renamed into place.
///
/// The header is `name` (if not empty), then the entries of `header` in order with `nRows`,
/// `nColumns` and `inDegrees` replaced by the true values (added if absent; `version=1` is
/// added if no version is given), then `endheader`, the label line (`time` first) and the
/// rows, tab-separated, each number in the shortest decimal form that reads back exactly
/// (NaN as `NaN`).
pub fn write(path: &Path, s: &Storage) -> Result<()> {
    let bad = |msg: String| MocapError::file(path, msg);
    check_for_write(path, s)?;
    if s.name.contains('=')
        || s.name.contains('\n')
        || s.name.trim().eq_ignore_ascii_case("endheader")
    {
        return Err(bad(format!(
            "the name line '{}' must not contain '=' or a newline",
            s.name
        )));
    }
    let n = s.n_rows();
    let mut out = String::with_capacity(256 + n * (s.labels.len() + 1) * 14);
    if !s.name.trim().is_empty() {
        out.push_str(s.name.trim());
        out.push('\n');
    }
    let nrows = n.to_string();
    let ncols = (s.labels.len() + 1).to_string();
    let deg = s.in_degrees.map(|d| if d { "yes" } else { "no" });
    let (mut has_v, mut has_r, mut has_c, mut has_d) = (false, false, false, false);
    for (k, v) in &s.header {
        if k.contains(['\n', '\r', '='])
            || v.contains(['\n', '\r'])
            || v.trim().eq_ignore_ascii_case("endheader")
        {
            return Err(bad(format!(
                "header entry '{k}={v}' contains a newline or '='"
            )));
        }
        let v: &str = match k.as_str() {
            "version" => {
                has_v = true;
                v
            }
            "nRows" => {
                has_r = true;
                &nrows
            }
            "nColumns" => {
                has_c = true;
                &ncols
            }
            "inDegrees" => {
                has_d = true;
                match deg {
                    Some(d) => d,
                    None => continue,
                }
            }
            _ => v,
        };
        if k.is_empty() {
            if v.contains('=') {
                return Err(bad(format!("free header text '{v}' must not contain '='")));
            }
            out.push_str(v);
        } else {
            out.push_str(k);
            out.push('=');
            out.push_str(v);
        }
        out.push('\n');
    }
    if !has_v {
        out.push_str("version=1\n");
    }
    if !has_r {
        out.push_str(&format!("nRows={nrows}\n"));
    }
    if !has_c {
        out.push_str(&format!("nColumns={ncols}\n"));
    }
    if let (false, Some(d)) = (has_d, deg) {
        out.push_str(&format!("inDegrees={d}\n"));
    }
    out.push_str("endheader\ntime");
    for l in &s.labels {
        out.push('\t');
        out.push_str(l);
    }
    out.push('\n');
    push_rows(&mut out, s, '\t');
    write_atomic(path, out.as_bytes())
}

/// Checks that a storage can be written: shapes, labels without separators, increasing time.
pub(crate) fn check_for_write(path: &Path, s: &Storage) -> Result<()> {
    let bad = |msg: String| MocapError::file(path, msg);
    s.check_shapes()
        .map_err(|e| bad(format!("inconsistent storage: {e}")))?;
    for l in &s.labels {
        if l.is_empty() || l.contains(['\t', '\n', '\r', ',', ' ', '"']) {
            return Err(bad(format!(
                "column label '{l}' is empty or contains a blank, tab, comma, quote or newline"
            )));
        }
    }
    if s.time.iter().any(|t| !t.is_finite()) {
        return Err(bad("time has a NaN or infinite value".into()));
    }
    for w in s.time.windows(2) {
        if w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater) {
            return Err(bad(format!(
                "time must increase: {} s follows {} s",
                w[1], w[0]
            )));
        }
    }
    for (l, c) in s.labels.iter().zip(&s.columns) {
        if let Some(r) = c.iter().position(|v| v.is_infinite()) {
            return Err(bad(format!(
                "column '{l}' row {} is infinite (only finite values and NaN can be written)",
                r + 1
            )));
        }
    }
    Ok(())
}

/// Appends the data rows (time first) separated by `sep`.
pub(crate) fn push_rows(out: &mut String, s: &Storage, sep: char) {
    let mut scratch = String::new();
    for r in 0..s.n_rows() {
        push_scaled(out, &mut scratch, s.time[r], 0);
        for c in &s.columns {
            out.push(sep);
            push_scaled(out, &mut scratch, c[r], 0);
        }
        out.push('\n');
    }
}
