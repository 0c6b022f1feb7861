//! Headerless numeric tables: whitespace-separated columns, one row per sample at a constant
//! rate, as the ISB inverse-dynamics benchmark publishes its data (`all.kin`, `all.frc`). The
//! caller names the columns and gives the rate; time is `row / rate`.
//!
//! Marker columns are named `<marker>_x`, `<marker>_y` (and optionally `<marker>_z`) in metres;
//! a marker without a `_z` column lies in z = 0.

use crate::error::{Location, MocapError, Result};
use crate::markers::MarkerSet;
use crate::sto::Storage;
use std::path::{Path, PathBuf};

fn read_rows(path: &Path, names: &[String]) -> Result<Vec<Vec<f64>>> {
    let text = std::fs::read_to_string(path).map_err(|e| MocapError::file(path, format!("cannot read the file: {e}")))?;
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for (i, line) in text.lines().enumerate() {
        let lineno = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.len() != names.len() {
            return Err(MocapError::new(
                path,
                Location::Line(lineno),
                format!("{} columns, but the study names {} ({})", fields.len(), names.len(), names.join(", ")),
            ));
        }
        for (c, f) in fields.iter().enumerate() {
            let v: f64 = f.parse().map_err(|_| {
                MocapError::new(path, Location::LineColumn { line: lineno, column: names[c].clone() }, format!("expected a number, found '{f}'"))
            })?;
            cols[c].push(v);
        }
    }
    if cols.first().is_none_or(|c| c.is_empty()) {
        return Err(MocapError::file(path, "no data rows"));
    }
    Ok(cols)
}

fn check_rate(path: &Path, rate_hz: f64) -> Result<()> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(MocapError::file(path, format!("sampling rate {rate_hz} Hz is not a positive number")));
    }
    Ok(())
}

/// Read a headerless table as a [`Storage`] with the given column names; time = row / rate.
pub fn read_storage(path: &Path, names: &[String], rate_hz: f64) -> Result<Storage> {
    check_rate(path, rate_hz)?;
    let cols = read_rows(path, names)?;
    let n = cols[0].len();
    Ok(Storage {
        source: path.to_path_buf(),
        name: path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
        in_degrees: None,
        header: Vec::new(),
        labels: names.to_vec(),
        time: (0..n).map(|i| i as f64 / rate_hz).collect(),
        columns: cols,
    })
}

/// Read a headerless table of marker coordinates (metres) as a [`MarkerSet`].
pub fn read_markers(path: &Path, names: &[String], rate_hz: f64) -> Result<MarkerSet> {
    check_rate(path, rate_hz)?;
    let mut labels: Vec<String> = Vec::new();
    let mut axes: Vec<[Option<usize>; 3]> = Vec::new();
    for (c, n) in names.iter().enumerate() {
        let (marker, axis) = n.rsplit_once('_').ok_or_else(|| MocapError::file(path, format!("column name '{n}': expected <marker>_x, <marker>_y or <marker>_z")))?;
        let a = match axis {
            "x" | "X" => 0,
            "y" | "Y" => 1,
            "z" | "Z" => 2,
            _ => return Err(MocapError::file(path, format!("column name '{n}': expected <marker>_x, <marker>_y or <marker>_z"))),
        };
        let k = match labels.iter().position(|l| l == marker) {
            Some(k) => k,
            None => {
                labels.push(marker.to_string());
                axes.push([None; 3]);
                labels.len() - 1
            }
        };
        if axes[k][a].is_some() {
            return Err(MocapError::file(path, format!("column '{n}' is named twice")));
        }
        axes[k][a] = Some(c);
    }
    for (k, ax) in axes.iter().enumerate() {
        if ax[0].is_none() || ax[1].is_none() {
            return Err(MocapError::file(path, format!("marker '{}' needs both an _x and a _y column", labels[k])));
        }
    }
    let cols = read_rows(path, names)?;
    let n = cols[0].len();
    let positions = axes
        .iter()
        .map(|ax| (0..n).map(|f| [cols[ax[0].unwrap()][f], cols[ax[1].unwrap()][f], ax[2].map_or(0.0, |c| cols[c][f])]).collect())
        .collect();
    Ok(MarkerSet {
        source: PathBuf::from(path),
        rate_hz,
        frame_numbers: (1..=n as i64).collect(),
        time: (0..n).map(|i| i as f64 / rate_hz).collect(),
        labels,
        positions,
        file_units: "m".into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn reads_named_columns_and_names_bad_cells() {
        let d = std::env::temp_dir().join(format!("myodyn_cols_{}.kin", std::process::id()));
        std::fs::write(&d, "  1.0  2.0 3.0 4.0\n 1.5e-1 2 3 4\n").unwrap();
        let names: Vec<String> = ["a_x", "a_y", "b_x", "b_y"].iter().map(|s| s.to_string()).collect();
        let m = read_markers(&d, &names, 100.0).unwrap();
        assert_eq!(m.labels, vec!["a", "b"]);
        assert_eq!(m.positions[1][1], [3.0, 4.0, 0.0]);
        assert_eq!(m.time, vec![0.0, 0.01]);
        std::fs::write(&d, "1 2 3 4\n1 2 x 4\n").unwrap();
        let e = read_markers(&d, &names, 100.0).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("b_x") && e.contains("'x'"), "{e}");
        std::fs::write(&d, "1 2 3\n").unwrap();
        assert!(read_markers(&d, &names, 100.0).unwrap_err().to_string().contains("3 columns"));
        let _ = std::fs::remove_file(&d);
    }
}
