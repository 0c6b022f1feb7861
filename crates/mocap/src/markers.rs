//! Marker trajectories in SI units, the common result of the TRC and C3D readers.

use crate::error::{Location, MocapError};
use std::path::PathBuf;

/// Marker (point) trajectories of one trial.
///
/// Coordinates are in **metres**, in the lab frame of the file (no axis is swapped or
/// rotated). A missing sample (blank in a TRC file, invalid point in a C3D file) is NaN in all
/// three coordinates. Shapes: `frame_numbers.len() == time.len() == n_frames()`,
/// `positions.len() == labels.len()`, and `positions[m].len() == n_frames()` for every marker.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerSet {
    /// File the data came from (used in error messages).
    pub source: PathBuf,
    /// Sampling rate in Hz.
    pub rate_hz: f64,
    /// Frame numbers as written in the file (usually 1-based, consecutive).
    pub frame_numbers: Vec<i64>,
    /// Time of every frame in seconds, strictly increasing.
    pub time: Vec<f64>,
    /// Marker labels, in file order. Labels may repeat in some files (C3D); use
    /// [`MarkerSet::index_of`] to get the first.
    pub labels: Vec<String>,
    /// `positions[marker][frame]` = `[x, y, z]` in metres, NaN where missing.
    pub positions: Vec<Vec<[f64; 3]>>,
    /// Length unit as written in the file (`"mm"`, `"m"`, `"cm"`, ...), for information only:
    /// `positions` are always in metres.
    pub file_units: String,
}

impl MarkerSet {
    /// Number of frames.
    pub fn n_frames(&self) -> usize {
        self.time.len()
    }

    /// Number of markers.
    pub fn n_markers(&self) -> usize {
        self.labels.len()
    }

    /// Index of the first marker with exactly this label.
    pub fn index_of(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }

    /// Trajectory (`[x, y, z]` in metres per frame, NaN where missing) of the first marker
    /// with this label. The error lists the labels the file has.
    pub fn marker(&self, label: &str) -> Result<&[[f64; 3]], MocapError> {
        match self.index_of(label) {
            Some(i) => Ok(&self.positions[i]),
            None => Err(MocapError::new(
                self.source.clone(),
                Location::None,
                format!(
                    "no marker '{label}'; the file has: {}",
                    self.labels.join(", ")
                ),
            )),
        }
    }

    /// Number of missing (NaN) samples of every marker, in label order.
    pub fn missing_counts(&self) -> Vec<usize> {
        self.positions
            .iter()
            .map(|p| p.iter().filter(|v| v.iter().any(|c| c.is_nan())).count())
            .collect()
    }

    /// Checks the shape invariants documented on the type; the message says which failed.
    pub fn check_shapes(&self) -> Result<(), String> {
        let n = self.n_frames();
        if self.frame_numbers.len() != n {
            return Err(format!(
                "{} frame numbers for {} time samples",
                self.frame_numbers.len(),
                n
            ));
        }
        if self.positions.len() != self.labels.len() {
            return Err(format!(
                "{} trajectories for {} labels",
                self.positions.len(),
                self.labels.len()
            ));
        }
        for (l, p) in self.labels.iter().zip(&self.positions) {
            if p.len() != n {
                return Err(format!(
                    "marker '{l}' has {} samples, expected {n}",
                    p.len()
                ));
            }
        }
        Ok(())
    }
}

/// Power of ten that converts a length written in `unit` to metres (`mm` → -3, `cm` → -2,
/// `m` → 0), or `None` for an unknown unit. Accepted spellings (case-insensitive, surrounding
/// blanks ignored): `mm`, `millimeter(s)`, `millimetre(s)`, `cm`, `centimeter(s)`,
/// `centimetre(s)`, `m`, `meter(s)`, `metre(s)`.
pub fn length_unit_exp10(unit: &str) -> Option<i32> {
    let u = unit.trim().to_ascii_lowercase();
    match u.as_str() {
        "mm" | "millimeter" | "millimeters" | "millimetre" | "millimetres" => Some(-3),
        "cm" | "centimeter" | "centimeters" | "centimetre" | "centimetres" => Some(-2),
        "m" | "meter" | "meters" | "metre" | "metres" => Some(0),
        _ => None,
    }
}
