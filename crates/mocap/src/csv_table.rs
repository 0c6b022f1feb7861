//! Simple CSV tables: a header row of column names (one of them the time column) and rows of
//! numbers, read into and written from the same [`Storage`] type as `.mot`/`.sto` files.
//!
//! Rules: fields are separated by commas; a field may be wrapped in double quotes (quotes are
//! stripped; a comma *inside* quotes is not supported); the time column is the first column
//! named `time`, `t`, `time_s`, `time (s)` or starting with `time` (case-insensitive), and may
//! be anywhere; an empty field or `NaN` is a missing sample; malformed numbers are errors with
//! line and column; time must be strictly increasing. Columns that hold text (e.g. event
//! names) can be skipped by name with [`read_skipping`].

use crate::error::{MocapError, Result};
use crate::sto::{check_for_write, push_rows, Storage};
use crate::textio::{parse_scaled, read_text, shorten, write_atomic};
use std::path::Path;

/// Removes surrounding blanks and one pair of surrounding double quotes.
pub(crate) fn unquote(s: &str) -> &str {
    let t = s.trim();
    t.strip_prefix('"')
        .and_then(|u| u.strip_suffix('"'))
        .unwrap_or(t)
}

fn is_time_label(s: &str) -> bool {
    let l = s.to_ascii_lowercase();
    l == "t" || l.starts_with("time")
}

/// Reads a CSV table. `Storage::name` is the file stem, `header` is empty and `in_degrees`
/// is `None`.
pub fn read(path: &Path) -> Result<Storage> {
    read_skipping(path, &[])
}

/// Reads a CSV table, ignoring the columns whose header is in `skip` (e.g. `&["event"]` for a
/// text column). A skipped name that the file does not have is an error.
pub fn read_skipping(path: &Path, skip: &[&str]) -> Result<Storage> {
    let text = read_text(path)?;
    parse(path, &text, skip)
}

/// Parses CSV text (as [`read_skipping`], with `path` used for error messages only).
pub fn parse(path: &Path, text: &str, skip: &[&str]) -> Result<Storage> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let (hl, head) = loop {
        match lines.next() {
            None => {
                return Err(MocapError::line(
                    path,
                    text.lines().count() + 1,
                    "empty file: expected a CSV header row",
                ))
            }
            Some((_, l)) if l.trim().is_empty() => continue,
            Some((n, l)) => break (n, l.trim_start_matches('\u{feff}')),
        }
    };
    let names: Vec<String> = head.split(',').map(|s| unquote(s).to_string()).collect();
    if let Some(i) = names.iter().position(|s| s.is_empty()) {
        return Err(MocapError::line(
            path,
            hl,
            format!("column {} has an empty name", i + 1),
        ));
    }
    for s in skip {
        if !names.iter().any(|n| n == s) {
            return Err(MocapError::line(
                path,
                hl,
                format!(
                    "asked to skip column '{s}', but the header has: {}",
                    names.join(", ")
                ),
            ));
        }
    }
    let t_idx = names.iter().position(|n| is_time_label(n)).ok_or_else(|| {
        MocapError::line(
            path,
            hl,
            format!(
                "expected a time column (named 'time' or 'time_s'), found: {}",
                names.join(", ")
            ),
        )
    })?;
    let keep: Vec<bool> = names.iter().map(|n| !skip.contains(&n.as_str())).collect();
    if !keep[t_idx] {
        return Err(MocapError::line(
            path,
            hl,
            "the time column cannot be skipped",
        ));
    }
    // Target slot of each file column: 0 = time, 1.. = data column, None = skipped.
    let mut slot = vec![None; names.len()];
    let mut labels = Vec::new();
    slot[t_idx] = Some(0usize);
    for (i, n) in names.iter().enumerate() {
        if i != t_idx && keep[i] {
            labels.push(n.clone());
            slot[i] = Some(labels.len());
        }
    }
    let mut time: Vec<f64> = Vec::new();
    let mut columns: Vec<Vec<f64>> = labels.iter().map(|_| Vec::new()).collect();
    let mut row = vec![0.0f64; labels.len() + 1];
    for (ln, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let mut nf = 0;
        for tok in line.split(',').map(unquote) {
            if nf >= names.len() {
                if tok.is_empty() {
                    continue;
                }
                return Err(MocapError::line(
                    path,
                    ln,
                    format!(
                        "expected {} fields, found more (value '{}')",
                        names.len(),
                        shorten(tok)
                    ),
                ));
            }
            if let Some(s) = slot[nf] {
                let v = if tok.is_empty() && s > 0 {
                    f64::NAN
                } else {
                    parse_scaled(tok, 0).map_err(|e| {
                        MocapError::line_column(path, ln, names[nf].as_str(), e.describe(tok))
                    })?
                };
                row[s] = v;
            }
            nf += 1;
        }
        if nf != names.len() {
            return Err(MocapError::line(
                path,
                ln,
                format!("expected {} fields, found {nf}", names.len()),
            ));
        }
        let t = row[0];
        let tname = names[t_idx].as_str();
        if t.is_nan() {
            return Err(MocapError::line_column(
                path,
                ln,
                tname,
                "expected a time in seconds, found NaN",
            ));
        }
        if let Some(&prev) = time.last() {
            if t <= prev {
                return Err(MocapError::line_column(
                    path,
                    ln,
                    tname,
                    format!("time must increase: {t} s follows {prev} s"),
                ));
            }
        }
        time.push(t);
        for (c, v) in columns.iter_mut().zip(&row[1..]) {
            c.push(*v);
        }
    }
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(Storage {
        source: path.to_path_buf(),
        name,
        in_degrees: None,
        header: Vec::new(),
        labels,
        time,
        columns,
    })
}

/// Writes a CSV table (`time,<labels>` header, then rows; numbers in the shortest decimal
/// form that reads back exactly, NaN as `NaN`) via a temporary file renamed into place. The
/// name and header of the storage are not written.
pub fn write(path: &Path, s: &Storage) -> Result<()> {
    check_for_write(path, s)?;
    if s.labels.iter().any(|l| is_time_label(l)) {
        return Err(MocapError::file(
            path,
            "a data column is named like a time column; it would be read back as time",
        ));
    }
    let mut out = String::with_capacity(64 + s.n_rows() * (s.labels.len() + 1) * 14);
    out.push_str("time");
    for l in &s.labels {
        out.push(',');
        out.push_str(l);
    }
    out.push('\n');
    push_rows(&mut out, s, ',');
    write_atomic(path, out.as_bytes())
}
