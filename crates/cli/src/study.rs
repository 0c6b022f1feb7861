//! The study file (TOML): what to analyse and how. Paths are relative to the study file.
//!
//! Unknown keys are errors (a misspelt key must not be silently ignored).

use anyhow::{bail, Context, Result};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A cut-off: a number (Hz), `"none"`, or `"residual"` (Winter's residual analysis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cutoff {
    /// No filtering.
    None,
    /// Low-pass at this frequency, Hz.
    Hz(f64),
    /// Chosen per signal by residual analysis.
    Residual,
}

impl<'de> Deserialize<'de> for Cutoff {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            N(f64),
            I(i64),
            S(String),
        }
        match Raw::deserialize(d)? {
            Raw::N(v) => Ok(Cutoff::Hz(v)),
            Raw::I(v) => Ok(Cutoff::Hz(v as f64)),
            Raw::S(s) if s == "none" => Ok(Cutoff::None),
            Raw::S(s) if s == "residual" => Ok(Cutoff::Residual),
            Raw::S(s) => Err(serde::de::Error::custom(format!("cutoff_hz: expected a number (Hz), \"none\" or \"residual\", found \"{s}\""))),
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    pub subject: Subject,
    pub model: ModelSection,
    pub markers: MarkersSection,
    pub forces: Option<ForcesSection>,
    #[serde(default)]
    pub inverse_dynamics: IdSection,
    #[serde(default)]
    pub output: OutputSection,
    /// Optional analysis window.
    pub time: Option<TimeSection>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Subject {
    /// Body mass, kg.
    pub mass: f64,
    /// Height, m.
    pub height: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    pub builtin: String,
    #[serde(default)]
    pub segments: BTreeMap<String, SegmentOverride>,
    /// Gravity magnitude, m/s² (default 9.81).
    pub gravity: Option<f64>,
}

#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SegmentOverride {
    /// kg
    pub mass: Option<f64>,
    /// fraction of proximal→distal from the proximal end
    pub com: Option<f64>,
    /// kg m² about the COM
    pub inertia: Option<f64>,
    /// m (natural formulation: the constant length; default the trial mean)
    pub length: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkersSection {
    pub file: PathBuf,
    /// model landmark → marker label
    pub landmarks: BTreeMap<String, String>,
    #[serde(default = "default_cutoff_markers")]
    pub cutoff_hz: Cutoff,
    #[serde(default = "default_order")]
    pub order: usize,
    /// Which two file axes form the plane: "xy" (default: x forward, y up) or "xz" (z up).
    #[serde(default = "default_plane")]
    pub plane: String,
}

fn default_cutoff_markers() -> Cutoff {
    Cutoff::Hz(6.0)
}
fn default_order() -> usize {
    2
}
fn default_plane() -> String {
    "xy".into()
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForcesSection {
    pub file: PathBuf,
    /// Segment the ground reaction acts on.
    pub segment: String,
    #[serde(default = "default_cutoff_none")]
    pub cutoff_hz: Cutoff,
    /// Column prefix (default "ground_force"): `<prefix>_vx`, `_vy`, `_px`, `_py`.
    #[serde(default = "default_prefix")]
    pub prefix: String,
    /// Plate surface height (m) when the file has no `<prefix>_py` column.
    #[serde(default)]
    pub plate_y: f64,
    /// Below this vertical force (N) the foot is not in contact and no load is applied.
    #[serde(default = "default_threshold")]
    pub threshold_n: f64,
    /// Free-moment column (N·m about z), optional.
    pub free_moment: Option<String>,
}

fn default_cutoff_none() -> Cutoff {
    Cutoff::None
}
fn default_prefix() -> String {
    "ground_force".into()
}
fn default_threshold() -> f64 {
    10.0
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdSection {
    #[serde(default = "default_formulation")]
    pub formulation: String,
    /// Finite-difference scheme: "central3" (default) or "central5".
    #[serde(default = "default_diff")]
    pub differences: String,
}

impl Default for IdSection {
    fn default() -> Self {
        Self { formulation: default_formulation(), differences: default_diff() }
    }
}

fn default_formulation() -> String {
    "projection".into()
}
fn default_diff() -> String {
    "central3".into()
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Also write joint_moments_clinical.csv (extensor / plantarflexor positive).
    #[serde(default)]
    pub clinical: bool,
    /// Write SVG plots (default true).
    #[serde(default = "yes")]
    pub plots: bool,
}

impl Default for OutputSection {
    fn default() -> Self {
        Self { clinical: false, plots: true }
    }
}

fn yes() -> bool {
    true
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSection {
    pub start: Option<f64>,
    pub end: Option<f64>,
}

impl Study {
    /// Read and check a study file; relative paths become relative to its folder.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read study file {}", path.display()))?;
        Self::from_str(&text, path)
    }

    /// Parse study text; `path` names the file in errors and anchors relative paths.
    pub fn from_str(text: &str, path: &Path) -> Result<Self> {
        let mut s: Study = toml::from_str(text).map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e))?;
        let base = path.parent().unwrap_or(Path::new("."));
        let fix = |p: &mut PathBuf| {
            if p.is_relative() {
                *p = base.join(&*p);
            }
        };
        fix(&mut s.markers.file);
        if let Some(f) = s.forces.as_mut() {
            fix(&mut f.file);
        }
        if !(s.subject.mass.is_finite() && s.subject.mass > 0.0) {
            bail!("{}: [subject] mass = {} is not a positive mass in kg", path.display(), s.subject.mass);
        }
        if !matches!(s.inverse_dynamics.formulation.as_str(), "natural" | "projection") {
            bail!(
                "{}: [inverse_dynamics] formulation = \"{}\": expected \"natural\" or \"projection\"",
                path.display(),
                s.inverse_dynamics.formulation
            );
        }
        if !matches!(s.inverse_dynamics.differences.as_str(), "central3" | "central5") {
            bail!("{}: [inverse_dynamics] differences = \"{}\": expected \"central3\" or \"central5\"", path.display(), s.inverse_dynamics.differences);
        }
        if !matches!(s.markers.plane.as_str(), "xy" | "xz") {
            bail!("{}: [markers] plane = \"{}\": expected \"xy\" (y up) or \"xz\" (z up)", path.display(), s.markers.plane);
        }
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    const BASE: &str = r#"
[subject]
mass = 56.7
[model]
builtin = "leg3"
[model.segments.thigh]
mass = 5.67
[markers]
file = "walk.trc"
landmarks = { hip = "hip", knee = "knee", ankle = "ankle", toe = "mt5" }
cutoff_hz = 6.0
[forces]
file = "walk_grf.mot"
segment = "foot"
cutoff_hz = "none"
[inverse_dynamics]
formulation = "natural"
"#;
    #[test]
    fn parses_the_documented_keys_and_resolves_paths() {
        let s = Study::from_str(BASE, Path::new("/data/study.toml")).unwrap();
        assert_eq!(s.markers.file, PathBuf::from("/data/walk.trc"));
        assert_eq!(s.markers.cutoff_hz, Cutoff::Hz(6.0));
        assert_eq!(s.forces.unwrap().cutoff_hz, Cutoff::None);
        assert_eq!(s.model.segments["thigh"].mass, Some(5.67));
    }
    #[test]
    fn unknown_keys_and_bad_values_are_errors() {
        let e = Study::from_str(&BASE.replace("order = 2", "").replace("cutoff_hz = 6.0", "cutof_hz = 6.0"), Path::new("s.toml")).unwrap_err();
        assert!(e.to_string().contains("cutof_hz"), "{e}");
        let e = Study::from_str(&BASE.replace("\"natural\"", "\"lagrange\""), Path::new("s.toml")).unwrap_err();
        assert!(e.to_string().contains("lagrange"), "{e}");
        let e = Study::from_str(&BASE.replace("cutoff_hz = 6.0", "cutoff_hz = \"auto\""), Path::new("s.toml")).unwrap_err();
        assert!(e.to_string().contains("auto"), "{e}");
    }
}
