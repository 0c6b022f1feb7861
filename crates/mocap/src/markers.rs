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
    /// Marker labels, in file order. From a C3D file they are unique (a repeated label is
    /// renamed `RKNE_2`, ...; see [`crate::c3d::C3d::point_labels`]); a TRC file may repeat
    /// one, and [`MarkerSet::index_of`] gives the first.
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

/// Frames of a trajectory at exactly (0, 0, 0) when the trajectory has finite, non-zero data
/// elsewhere: a gap that some writers fill with zeros, not a position (any length unit). Empty
/// when the trajectory is zero (or missing) throughout: that is a marker without data, which
/// the callers report as such.
pub fn zero_filled_frames(p: &[[f64; 3]]) -> Vec<usize> {
    let is_zero = |v: &[f64; 3]| v.iter().all(|&c| c == 0.0);
    if !p.iter().any(|v| !is_zero(v) && v.iter().all(|c| c.is_finite())) {
        return Vec::new();
    }
    (0..p.len()).filter(|&f| is_zero(&p[f])).collect()
}

/// Power of ten that converts a length written in `unit` to metres (`mm` → -3, `cm` → -2,
/// `m` → 0), or `None` for an unknown unit. The one unit parser of the crate (C3D
/// `POINT:UNITS`, TRC `Units`, both readers and writers). Case-insensitive, surrounding blanks
/// ignored; vendors truncate the names (C3D character parameters have fixed widths, e.g.
/// `'mete'`), so besides `mm`, `cm` and `m` it accepts any word of at least three letters that
/// begins `meter(s)` / `metre(s)` (`met`, `mete`, `metr`, `meters`, ...), and `milli` / `centi`
/// followed by such a beginning, possibly empty (`milli`, `millim`, `millimet`,
/// `millimetres`, `centi`, `centimet`, ...).
pub fn length_unit_exp10(unit: &str) -> Option<i32> {
    let u = unit.trim().to_ascii_lowercase();
    let metre_prefix = |w: &str, min: usize| {
        w.len() >= min && ("meters".starts_with(w) || "metres".starts_with(w))
    };
    match u.as_str() {
        "mm" => Some(-3),
        "cm" => Some(-2),
        "m" => Some(0),
        w if metre_prefix(w, 3) => Some(0),
        w if w.strip_prefix("milli").is_some_and(|r| metre_prefix(r, 0)) => Some(-3),
        w if w.strip_prefix("centi").is_some_and(|r| metre_prefix(r, 0)) => Some(-2),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::length_unit_exp10;

    #[test]
    fn truncated_unit_names() {
        for (u, e) in [
            ("mm", -3),
            (" MM ", -3),
            ("m", 0),
            ("mete", 0),
            ("METE", 0),
            ("met", 0),
            ("meter", 0),
            ("meters", 0),
            ("metre", 0),
            ("Metres", 0),
            ("cm", -2),
            ("centimet", -2),
            ("centi", -2),
            ("centimeters", -2),
            ("milli", -3),
            ("millim", -3),
            ("millimetre", -3),
            ("millimeters", -3),
        ] {
            assert_eq!(length_unit_exp10(u), Some(e), "{u}");
        }
        for u in [
            "", "me", "km", "inch", "mmm", "meterss", "millis", "metress", "mil",
        ] {
            assert_eq!(length_unit_exp10(u), None, "{u}");
        }
    }
}
