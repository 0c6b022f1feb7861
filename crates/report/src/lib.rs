//! Result tables and plots for myodyn runs.
//!
//! - [`Table`]: a time column plus named columns, written as CSV (for people) or OpenSim STO.
//! - [`OutputSet`]: writes a whole run's files into a staging folder and moves them into place only
//!   when all succeeded, so an output folder is complete or untouched.
//! - [`plot`]: SVG line plots with shaded phases (the seeds' figures).
//! - [`html`]: the self-contained `report.html` (plots, % cycle means, animated stick figure).
#![warn(missing_docs)]

pub mod html;
pub mod plot;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Errors while writing outputs; they name the file.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// I/O failure.
    #[error("{path}: {source}")]
    Io {
        /// File or folder.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// A table whose columns do not all have the time column's length.
    #[error("table '{table}': column '{column}' has {got} rows, the time column {expected}")]
    Ragged {
        /// Table name.
        table: String,
        /// Column.
        column: String,
        /// Rows in the column.
        got: usize,
        /// Rows in `time`.
        expected: usize,
    },
    /// Bad input to a report (a normal-band file, or report data of mismatched lengths).
    #[error("{input}{}: {message}", if *line > 0 { format!(", line {line}") } else { String::new() })]
    Input {
        /// File or input named.
        input: String,
        /// Line (1-based; 0 when not about a line).
        line: usize,
        /// What is wrong and what was expected.
        message: String,
    },
    /// Plotting failure.
    #[error("plot {path}: {message}")]
    Plot {
        /// File.
        path: PathBuf,
        /// Message.
        message: String,
    },
}

/// A result table: `time` (s) and named columns of equal length.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// Table name (for messages, and the STO header).
    pub name: String,
    /// Time, s.
    pub time: Vec<f64>,
    /// Named columns.
    pub columns: Vec<(String, Vec<f64>)>,
}

impl Table {
    /// Empty table with a time column.
    pub fn new(name: &str, time: Vec<f64>) -> Self {
        Self { name: name.into(), time, columns: Vec::new() }
    }
    /// Append a column.
    pub fn push(&mut self, name: impl Into<String>, values: Vec<f64>) {
        self.columns.push((name.into(), values));
    }
    /// Column by name.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_slice())
    }
    fn check(&self) -> Result<(), ReportError> {
        for (n, v) in &self.columns {
            if v.len() != self.time.len() {
                return Err(ReportError::Ragged { table: self.name.clone(), column: n.clone(), got: v.len(), expected: self.time.len() });
            }
        }
        Ok(())
    }
    /// CSV text: header `time,<names>`, one row per sample, shortest round-trip formatting.
    pub fn to_csv(&self) -> Result<String, ReportError> {
        self.check()?;
        let mut s = String::with_capacity(self.time.len() * (self.columns.len() + 1) * 12);
        s.push_str("time");
        for (n, _) in &self.columns {
            s.push(',');
            s.push_str(n);
        }
        s.push('\n');
        for (i, t) in self.time.iter().enumerate() {
            let _ = write!(s, "{t}");
            for (_, v) in &self.columns {
                let _ = write!(s, ",{}", v[i]);
            }
            s.push('\n');
        }
        Ok(s)
    }
    /// OpenSim storage text (version 1 header, `inDegrees=no`, tab separated).
    pub fn to_sto(&self) -> Result<String, ReportError> {
        self.check()?;
        let mut s = String::new();
        let _ = writeln!(s, "{}\nversion=1\nnRows={}\nnColumns={}\ninDegrees=no\nendheader", self.name, self.time.len(), self.columns.len() + 1);
        s.push_str("time");
        for (n, _) in &self.columns {
            s.push('\t');
            s.push_str(n);
        }
        s.push('\n');
        for (i, t) in self.time.iter().enumerate() {
            let _ = write!(s, "{t}");
            for (_, v) in &self.columns {
                let _ = write!(s, "\t{}", v[i]);
            }
            s.push('\n');
        }
        Ok(s)
    }
}

/// A set of output files written all-or-nothing.
///
/// Files are staged in `DIR/.myodyn-staging-<pid>/`; [`OutputSet::commit`] renames each into
/// `DIR`. Dropping an uncommitted set removes the staging folder, so a failed run leaves `DIR`
/// as it was.
#[derive(Debug)]
pub struct OutputSet {
    dir: PathBuf,
    staging: PathBuf,
    files: Vec<String>,
    committed: bool,
}

impl OutputSet {
    /// Start an output set in `dir` (created if missing).
    pub fn new(dir: &Path) -> Result<Self, ReportError> {
        std::fs::create_dir_all(dir).map_err(|source| ReportError::Io { path: dir.to_path_buf(), source })?;
        let staging = dir.join(format!(".myodyn-staging-{}", std::process::id()));
        if staging.exists() {
            let _ = std::fs::remove_dir_all(&staging);
        }
        std::fs::create_dir_all(&staging).map_err(|source| ReportError::Io { path: staging.clone(), source })?;
        Ok(Self { dir: dir.to_path_buf(), staging, files: Vec::new(), committed: false })
    }
    /// Path a staged file will have once committed.
    pub fn final_path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }
    /// Path of the staging copy of `name` (for writers that need a path, e.g. plots).
    pub fn staged_path(&mut self, name: &str) -> PathBuf {
        if !self.files.iter().any(|f| f == name) {
            self.files.push(name.to_string());
        }
        self.staging.join(name)
    }
    /// Stage a text file.
    pub fn write_text(&mut self, name: &str, text: &str) -> Result<(), ReportError> {
        let p = self.staged_path(name);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).map_err(|source| ReportError::Io { path: parent.to_path_buf(), source })?;
        }
        std::fs::write(&p, text).map_err(|source| ReportError::Io { path: self.final_path(name), source })
    }
    /// Stage a table as CSV.
    pub fn write_csv(&mut self, name: &str, t: &Table) -> Result<(), ReportError> {
        let s = t.to_csv()?;
        self.write_text(name, &s)
    }
    /// Stage a JSON value (pretty-printed).
    pub fn write_json(&mut self, name: &str, v: &serde_json::Value) -> Result<(), ReportError> {
        let s = serde_json::to_string_pretty(v).expect("serde_json values always serialize");
        self.write_text(name, &(s + "\n"))
    }
    /// Names of the files staged so far.
    pub fn files(&self) -> &[String] {
        &self.files
    }
    /// Move every staged file into the output folder.
    pub fn commit(mut self) -> Result<Vec<PathBuf>, ReportError> {
        let mut out = Vec::new();
        for f in &self.files {
            let from = self.staging.join(f);
            let to = self.dir.join(f);
            if let Some(parent) = to.parent() {
                std::fs::create_dir_all(parent).map_err(|source| ReportError::Io { path: parent.to_path_buf(), source })?;
            }
            std::fs::rename(&from, &to).map_err(|source| ReportError::Io { path: to.clone(), source })?;
            out.push(to);
        }
        self.committed = true;
        let _ = std::fs::remove_dir_all(&self.staging);
        Ok(out)
    }
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn csv_round_trips_floats_and_rejects_ragged_tables() {
        let mut t = Table::new("x", vec![0.0, 0.1]);
        t.push("a", vec![1.0 / 3.0, -2.5e-17]);
        let s = t.to_csv().unwrap();
        let row: Vec<f64> = s.lines().nth(1).unwrap().split(',').map(|v| v.parse().unwrap()).collect();
        assert_eq!(row, vec![0.0, 1.0 / 3.0]);
        t.push("b", vec![1.0]);
        assert!(matches!(t.to_csv(), Err(ReportError::Ragged { .. })));
    }
    #[test]
    fn uncommitted_output_leaves_nothing() {
        let d = tempfile::tempdir().unwrap();
        {
            let mut o = OutputSet::new(d.path()).unwrap();
            o.write_text("a.txt", "x").unwrap();
        }
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 0);
        let mut o = OutputSet::new(d.path()).unwrap();
        o.write_text("a.txt", "x").unwrap();
        o.commit().unwrap();
        assert_eq!(std::fs::read_to_string(d.path().join("a.txt")).unwrap(), "x");
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
    }
}
