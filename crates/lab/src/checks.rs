//! Plausibility checks the pipelines call before trusting the data.
//!
//! Each returns `Ok(None)` when the data pass, `Ok(Some(warning))` when they are doubtful but
//! usable, and `Err(error)` when they cannot be right; messages name the file, the markers or
//! column and the frames.

use crate::report::{LabError, LabWarning};
use crate::vec3::{finite, norm, sub};
use std::path::Path;

/// Result of a check.
pub type Check = Result<Option<LabWarning>, LabError>;

/// Plausible length range of a segment, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentRange {
    /// Segment name, e.g. `"thigh"`.
    pub name: &'static str,
    /// Shortest plausible adult length, m.
    pub min_m: f64,
    /// Longest plausible length, m.
    pub max_m: f64,
}

/// Thigh (hip joint centre or greater trochanter to knee), 0.2–0.8 m.
pub const THIGH: SegmentRange = SegmentRange { name: "thigh", min_m: 0.2, max_m: 0.8 };
/// Shank (knee to ankle), 0.2–0.7 m.
pub const SHANK: SegmentRange = SegmentRange { name: "shank", min_m: 0.2, max_m: 0.7 };
/// Foot (ankle or heel to toe), 0.08–0.35 m.
pub const FOOT: SegmentRange = SegmentRange { name: "foot", min_m: 0.08, max_m: 0.35 };
/// Trunk (hip to shoulder), 0.3–0.9 m.
pub const TRUNK: SegmentRange = SegmentRange { name: "trunk", min_m: 0.3, max_m: 0.9 };

/// Two markers' trajectories and where they came from.
#[derive(Debug, Clone, Copy)]
pub struct SegmentMarkers<'a> {
    /// File.
    pub file: &'a Path,
    /// Proximal marker label.
    pub a: &'a str,
    /// Distal marker label.
    pub b: &'a str,
    /// Proximal positions, m.
    pub pa: &'a [[f64; 3]],
    /// Distal positions, m.
    pub pb: &'a [[f64; 3]],
    /// File frame number of each sample.
    pub frame_numbers: &'a [i64],
}

impl SegmentMarkers<'_> {
    fn lengths(&self) -> Vec<(usize, f64)> {
        self.pa
            .iter()
            .zip(self.pb)
            .enumerate()
            .filter(|(_, (a, b))| finite(**a) && finite(**b))
            .map(|(i, (a, b))| (i, norm(sub(*b, *a))))
            .collect()
    }

    fn span(&self) -> Option<(i64, i64)> {
        Some((*self.frame_numbers.first()?, *self.frame_numbers.last()?))
    }
}

fn median_len(l: &[(usize, f64)]) -> f64 {
    let mut v: Vec<f64> = l.iter().map(|x| x.1).collect();
    crate::vec3::median(&mut v).unwrap_or(f64::NAN)
}

/// Segment length against its plausible range: inside → pass; a factor 10, 100 or 1000 off
/// (unit error: mm read as m, cm as m ...) → error; less than 2× outside → warning; further
/// outside → error. No frame with both markers → error.
pub fn segment_length(s: &SegmentMarkers<'_>, range: &SegmentRange) -> Check {
    let l = s.lengths();
    if l.is_empty() {
        return Err(LabError::new(
            "segment-length",
            s.file,
            s.span(),
            format!("{} ({} → {}): no frame has both markers", range.name, s.a, s.b),
        ));
    }
    let m = median_len(&l);
    let what = format!(
        "{} length {} → {} is {m:.4} m (median over {} frames); expected {}–{} m",
        range.name,
        s.a,
        s.b,
        l.len(),
        range.min_m,
        range.max_m
    );
    let inside = |x: f64| x >= range.min_m && x <= range.max_m;
    if inside(m) {
        return Ok(None);
    }
    for (k, hint) in [
        (1e-3, "1000× too long: coordinates in mm read as m?"),
        (1e-2, "100× too long: coordinates in cm read as m?"),
        (1e-1, "10× too long: coordinates in cm read as mm, or mm as cm?"),
        (1e1, "10× too short: coordinates in mm read as cm?"),
        (1e2, "100× too short: coordinates in m read as cm?"),
        (1e3, "1000× too short: coordinates in m read as mm?"),
    ] {
        if inside(m * k) {
            return Err(LabError::new("segment-length", s.file, s.span(), format!("{what}: {hint}")));
        }
    }
    if m >= range.min_m / 2.0 && m <= range.max_m * 2.0 {
        Ok(Some(LabWarning::new(
            "segment-length",
            s.file,
            s.span(),
            format!("{what}: less than 2× outside; check the marker placement or labels"),
        )))
    } else {
        Err(LabError::new(
            "segment-length",
            s.file,
            s.span(),
            format!("{what}: more than 2× outside; wrong markers or units"),
        ))
    }
}

/// Length variation of a rigid segment: frames whose length differs from the median by more
/// than `max_fraction` (0.05) → warning naming their count and first/last frame.
pub fn rigid_length_variation(s: &SegmentMarkers<'_>, name: &str, max_fraction: f64) -> Check {
    let l = s.lengths();
    if l.is_empty() {
        return Err(LabError::new(
            "rigid-segment",
            s.file,
            s.span(),
            format!("{name} ({} → {}): no frame has both markers", s.a, s.b),
        ));
    }
    let m = median_len(&l);
    let bad: Vec<&(usize, f64)> = l.iter().filter(|(_, x)| ((x - m) / m).abs() > max_fraction).collect();
    let (Some(first), Some(last)) = (bad.first(), bad.last()) else {
        return Ok(None);
    };
    let worst = bad.iter().map(|(_, x)| ((x - m) / m).abs()).fold(0.0, f64::max);
    let frames = (s.frame_numbers[first.0], s.frame_numbers[last.0]);
    Ok(Some(LabWarning::new(
        "rigid-segment",
        s.file,
        Some(frames),
        format!(
            "{name} length {} → {} varies by up to {:.1} % of its median {m:.4} m in {} of {} frames (expected within {:.0} % for a rigid segment): a marker slips, swaps or is mislabelled",
            s.a,
            s.b,
            100.0 * worst,
            bad.len(),
            l.len(),
            100.0 * max_fraction
        ),
    )))
}

/// Overlap of the force (analog) time range with the marker time range: disjoint → error;
/// the forces not covering the markers' span (or the reverse) by more than one marker frame →
/// warning.
pub fn time_overlap(
    file: &Path,
    marker_time: (f64, f64),
    force_time: (f64, f64),
    force_column: &str,
    marker_frames: (i64, i64),
) -> Check {
    let (m0, m1) = marker_time;
    let (f0, f1) = force_time;
    let rate_gap = ((m1 - m0) / ((marker_frames.1 - marker_frames.0).max(1) as f64)).abs();
    if f1 < m0 || f0 > m1 {
        return Err(LabError::new(
            "time-overlap",
            file,
            Some(marker_frames),
            format!("{force_column} spans {f0:.4}..{f1:.4} s but the markers {m0:.4}..{m1:.4} s: the ranges do not overlap (expected the same trial)"),
        ));
    }
    if f0 > m0 + rate_gap || f1 < m1 - rate_gap {
        return Ok(Some(LabWarning::new(
            "time-overlap",
            file,
            Some(marker_frames),
            format!("{force_column} spans {f0:.4}..{f1:.4} s, only part of the markers' {m0:.4}..{m1:.4} s: frames outside have no force"),
        )));
    }
    Ok(None)
}

/// At least one sample of `values` above `threshold` (e.g. a plate's vertical force above the
/// contact threshold), else an error naming the column, the largest value and the frames.
pub fn require_above(
    file: &Path,
    column: &str,
    values: &[f64],
    threshold: f64,
    frames: Option<(i64, i64)>,
) -> Result<(), LabError> {
    if values.iter().any(|v| *v > threshold) {
        return Ok(());
    }
    let max = values.iter().copied().filter(|v| v.is_finite()).fold(f64::NEG_INFINITY, f64::max);
    Err(LabError::new(
        "threshold",
        file,
        frames,
        format!(
            "no sample of {column} is above {threshold} (largest {}; {} samples): expected at least one (no contact / wrong channel / wrong units?)",
            if max.is_finite() { format!("{max}") } else { "none finite".into() },
            values.len()
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg<'a>(pa: &'a [[f64; 3]], pb: &'a [[f64; 3]], fr: &'a [i64]) -> SegmentMarkers<'a> {
        SegmentMarkers { file: Path::new("trial.c3d"), a: "LHJC", b: "LKJC", pa, pb, frame_numbers: fr }
    }

    #[test]
    fn segment_length_units() {
        let fr = [10, 11];
        let a = [[0.0; 3]; 2];
        let ok = [[0.0, 0.0, -0.4]; 2];
        assert_eq!(segment_length(&seg(&a, &ok, &fr), &THIGH), Ok(None));
        let mm = [[0.0, 0.0, -400.0]; 2];
        let e = segment_length(&seg(&a, &mm, &fr), &THIGH).unwrap_err();
        assert!(e.to_string().contains("1000×") && e.to_string().contains("LHJC → LKJC") && e.to_string().contains("trial.c3d"), "{e}");
        let cm10 = [[0.0, 0.0, -4.0]; 2];
        assert!(segment_length(&seg(&a, &cm10, &fr), &THIGH).unwrap_err().message.contains("10×"));
        let short = [[0.0, 0.0, -0.15]; 2];
        let w = segment_length(&seg(&a, &short, &fr), &THIGH).unwrap().unwrap();
        assert!(w.message.contains("0.1500 m") && w.frames == Some((10, 11)), "{w}");
        let nan = [[f64::NAN; 3]; 2];
        assert!(segment_length(&seg(&a, &nan, &fr), &THIGH).is_err());
    }

    #[test]
    fn rigid_variation_names_frames() {
        let fr = [1, 2, 3, 4, 5];
        let a = [[0.0; 3]; 5];
        let mut b = [[0.0, 0.0, 0.4]; 5];
        assert_eq!(rigid_length_variation(&seg(&a, &b, &fr), "thigh", 0.05), Ok(None));
        b[3][2] = 0.45;
        let w = rigid_length_variation(&seg(&a, &b, &fr), "thigh", 0.05).unwrap().unwrap();
        assert_eq!(w.frames, Some((4, 4)));
        assert!(w.message.contains("12.5 %"), "{w}");
    }

    #[test]
    fn overlap_and_threshold() {
        let f = Path::new("t.c3d");
        assert_eq!(time_overlap(f, (0.0, 1.0), (0.0, 1.0), "Fz1", (1, 101)), Ok(None));
        assert!(time_overlap(f, (0.0, 1.0), (0.5, 1.0), "Fz1", (1, 101)).unwrap().is_some());
        let e = time_overlap(f, (0.0, 1.0), (2.0, 3.0), "Fz1", (1, 101)).unwrap_err();
        assert!(e.message.contains("do not overlap") && e.message.contains("Fz1"));
        assert!(require_above(f, "Fz1", &[1.0, 2.0], 20.0, None).unwrap_err().message.contains("largest 2"));
        assert!(require_above(f, "Fz1", &[1.0, 30.0], 20.0, None).is_ok());
    }
}
