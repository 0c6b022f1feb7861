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

/// A set of output files written all-or-nothing: the whole run, committed by one directory
/// rename.
///
/// Files are staged in a sibling folder `<parent>/.<name>.myodyn-staging-<pid>/`.
/// [`OutputSet::commit`] then makes it the output folder:
/// * `DIR` absent or empty: the staging folder is renamed to `DIR`.
/// * `DIR` a previous myodyn output (it has a `summary.json`): the files that summary's
///   `files` lists are ours and are dropped (so nothing stale is left beside the new ones);
///   every other entry (the user's own files) is moved into the staging folder; then `DIR` is
///   renamed aside, the staging folder renamed to `DIR`, and the old folder removed.
/// * `DIR` a non-empty folder that is not a myodyn output: refused (nothing is touched), since
///   a run must not move other people's files around.
///
/// Dropping an uncommitted set removes the staging folder, so a failed run leaves `DIR` as it
/// was.
#[derive(Debug)]
pub struct OutputSet {
    dir: PathBuf,
    staging: PathBuf,
    files: Vec<String>,
    /// Tables kept in memory beside their staged CSV (see [`OutputSet::keep_table`]).
    tables: Vec<(String, Table)>,
    committed: bool,
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io { path: path.to_path_buf(), source }
}

impl OutputSet {
    /// Start an output set for `dir` (created on commit).
    pub fn new(dir: &Path) -> Result<Self, ReportError> {
        let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
        let parent = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(io_err(&parent))?;
        let staging = parent.join(format!(".{name}.myodyn-staging-{}", std::process::id()));
        if staging.exists() {
            let _ = std::fs::remove_dir_all(&staging);
        }
        std::fs::create_dir_all(&staging).map_err(io_err(&staging))?;
        Ok(Self { dir: dir.to_path_buf(), staging, files: Vec::new(), tables: Vec::new(), committed: false })
    }
    /// Path a staged file will have once committed.
    pub fn final_path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }
    /// The staging folder (for writers that write a folder's worth of files themselves; call
    /// [`OutputSet::adopt_staged`] afterwards).
    pub fn staging_dir(&self) -> &Path {
        &self.staging
    }
    /// Register every file found in the staging folder that is not registered yet (sorted by
    /// name).
    pub fn adopt_staged(&mut self) -> Result<(), ReportError> {
        let mut names = Vec::new();
        for e in std::fs::read_dir(&self.staging).map_err(io_err(&self.staging))? {
            let e = e.map_err(io_err(&self.staging))?;
            if e.file_type().map_err(io_err(&self.staging))?.is_file() {
                names.push(e.file_name().to_string_lossy().into_owned());
            }
        }
        names.sort();
        for n in names {
            if !self.files.contains(&n) {
                self.files.push(n);
            }
        }
        Ok(())
    }
    /// Path of the staging copy of `name` (for writers that need a path, e.g. plots).
    pub fn staged_path(&mut self, name: &str) -> PathBuf {
        if !self.files.iter().any(|f| f == name) {
            self.files.push(name.to_string());
        }
        self.staging.join(name)
    }
    /// The text of a staged file, if it was staged.
    pub fn read_staged(&self, name: &str) -> Option<String> {
        if !self.files.iter().any(|f| f == name) {
            return None;
        }
        std::fs::read_to_string(self.staging.join(name)).ok()
    }
    /// Stage a text file.
    pub fn write_text(&mut self, name: &str, text: &str) -> Result<(), ReportError> {
        self.tables.retain(|(n, _)| n != name);
        let p = self.staged_path(name);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).map_err(io_err(parent))?;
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
    /// Keep `t` in memory as the table of the staged CSV `name` (a caller that staged `name`
    /// as `t`'s CSV, time column first, numbers in a form that reads back exactly), so that
    /// later stages (the report's plots) take its numbers without parsing the text again.
    /// Ignored for a name that is not staged.
    pub fn keep_table(&mut self, name: &str, t: Table) {
        if self.files.iter().any(|f| f == name) {
            self.tables.retain(|(n, _)| n != name);
            self.tables.push((name.to_string(), t));
        }
    }
    /// The table kept for the staged CSV `name`, if any (see [`OutputSet::keep_table`]).
    pub fn kept_table(&self, name: &str) -> Option<&Table> {
        self.tables.iter().find(|(n, _)| n == name).map(|(_, t)| t)
    }
    /// Names of the files staged so far.
    pub fn files(&self) -> &[String] {
        &self.files
    }
    /// Make the staged files the output folder (see the type's docs); returns their paths.
    pub fn commit(mut self) -> Result<Vec<PathBuf>, ReportError> {
        let out: Vec<PathBuf> = self.files.iter().map(|f| self.dir.join(f)).collect();
        let dir = self.dir.clone();
        let existing: Vec<std::fs::DirEntry> = match std::fs::read_dir(&dir) {
            Ok(rd) => rd.collect::<Result<_, _>>().map_err(io_err(&dir))?,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
            Err(e) => return Err(ReportError::Io { path: dir, source: e }),
        };
        if existing.is_empty() {
            if dir.exists() {
                std::fs::remove_dir(&dir).map_err(io_err(&dir))?;
            }
        } else {
            let summary = dir.join("summary.json");
            let ours: Vec<String> = match std::fs::read_to_string(&summary) {
                Ok(t) => serde_json::from_str::<serde_json::Value>(&t)
                    .ok()
                    .and_then(|v| v.get("files").and_then(|f| f.as_array()).map(|a| a.iter().filter_map(|x| x.as_str().map(str::to_string)).collect()))
                    .unwrap_or_default(),
                Err(_) => {
                    return Err(ReportError::Io {
                        path: dir.clone(),
                        source: std::io::Error::other("the output folder exists, is not empty and is not a myodyn output (no summary.json): give a new or empty folder"),
                    })
                }
            };
            let staged: std::collections::HashSet<&str> = self.files.iter().map(String::as_str).collect();
            for e in &existing {
                let n = e.file_name().to_string_lossy().into_owned();
                if n == "summary.json" || ours.iter().any(|o| o == &n) || staged.contains(n.as_str()) || n.starts_with(".myodyn-staging-") {
                    continue;
                }
                let to = self.staging.join(&n);
                std::fs::rename(e.path(), &to).map_err(io_err(&to))?;
            }
            let aside = self.staging.with_file_name(format!(".{}.myodyn-old-{}", dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(), std::process::id()));
            let _ = std::fs::remove_dir_all(&aside);
            std::fs::rename(&dir, &aside).map_err(io_err(&dir))?;
            if let Err(source) = std::fs::rename(&self.staging, &dir) {
                let _ = std::fs::rename(&aside, &dir);
                return Err(ReportError::Io { path: dir, source });
            }
            self.committed = true;
            let _ = std::fs::remove_dir_all(&aside);
            return Ok(out);
        }
        std::fs::rename(&self.staging, &dir).map_err(io_err(&dir))?;
        self.committed = true;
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
        let out = d.path().join("run");
        let mut o = OutputSet::new(&out).unwrap();
        o.write_text("a.txt", "x").unwrap();
        o.write_json("summary.json", &serde_json::json!({"files": ["a.txt", "old.txt", "summary.json"]})).unwrap();
        o.commit().unwrap();
        assert_eq!(std::fs::read_to_string(out.join("a.txt")).unwrap(), "x");
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1, "only the output folder is left beside it");
        // a re-run drops the files of the previous summary, keeps the user's own
        std::fs::write(out.join("old.txt"), "stale").unwrap();
        std::fs::write(out.join("notes.md"), "mine").unwrap();
        let mut o = OutputSet::new(&out).unwrap();
        o.write_text("b.txt", "y").unwrap();
        o.write_json("summary.json", &serde_json::json!({"files": ["b.txt", "summary.json"]})).unwrap();
        o.commit().unwrap();
        let mut names: Vec<String> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        names.sort();
        assert_eq!(names, ["b.txt", "notes.md", "summary.json"]);
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
    }
    #[test]
    fn a_folder_that_is_not_a_myodyn_output_is_refused() {
        let d = tempfile::tempdir().unwrap();
        std::fs::write(d.path().join("thesis.tex"), "x").unwrap();
        let mut o = OutputSet::new(d.path()).unwrap();
        o.write_text("a.txt", "x").unwrap();
        let e = o.commit().unwrap_err().to_string();
        assert!(e.contains("not a myodyn output"), "{e}");
        assert!(!d.path().join("a.txt").exists());
        assert!(d.path().join("thesis.tex").exists());
    }
}
