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
    /// Required for built-in models; optional for `[model] osim` (the .osim has the masses).
    #[serde(default)]
    pub subject: Subject,
    pub model: ModelSection,
    /// Required for built-in models; for `[model] osim` either this (a .trc: inverse kinematics
    /// first) or `[coordinates]`.
    #[serde(default)]
    pub markers: MarkersSection,
    pub forces: Option<ForcesSection>,
    // --- OpenSim studies (`[model] osim`), see crate::osim_run ---
    /// Coordinates file (.mot/.sto, e.g. an OpenSim IK result) and its processing.
    pub coordinates: Option<CoordinatesSection>,
    /// Static optimization (muscle forces) for `[model] osim`.
    pub muscles: Option<MusclesSection>,
    // --- end OpenSim studies ---
    #[serde(default)]
    pub inverse_dynamics: IdSection,
    #[serde(default)]
    pub output: OutputSection,
    /// Optional analysis window.
    pub time: Option<TimeSection>,
    /// Optional forward dynamics after inverse dynamics (issue 5; see `crate::forward`).
    pub forward: Option<crate::forward::ForwardSection>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Subject {
    /// Body mass, kg.
    pub mass: f64,
    /// Height, m.
    pub height: Option<f64>,
}

impl Default for Subject {
    /// No `[subject]` section: mass unknown (NaN; rejected for built-in models).
    fn default() -> Self {
        Self { mass: f64::NAN, height: None }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    /// Built-in planar model name; empty when `osim` is given.
    #[serde(default)]
    pub builtin: String,
    /// OpenSim 4 model file (.osim); exclusive with `builtin`.
    pub osim: Option<PathBuf>,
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
    /// Empty when the section is absent.
    #[serde(default)]
    pub file: PathBuf,
    /// model landmark → marker label (built-in models)
    #[serde(default)]
    pub landmarks: BTreeMap<String, String>,
    /// `[model] osim` only: OpenSim IK setup (or IKTaskSet) file with the marker weights;
    /// default: every model marker with weight 1.
    pub ik_tasks: Option<PathBuf>,
    #[serde(default = "default_cutoff_markers")]
    pub cutoff_hz: Cutoff,
    #[serde(default = "default_order")]
    pub order: usize,
    /// Which plane: "xy" (default: file x forward, y up), "xz" (file z up), or "sagittal" (the
    /// plane of progression found from the data: forward = horizontal principal direction of the
    /// root landmark's trajectory, up = file z).
    #[serde(default = "default_plane")]
    pub plane: String,
    /// Fill gaps of up to this many frames by a natural cubic spline (default: no gap filling; a
    /// missing sample is then an error naming the marker and frame).
    pub max_gap: Option<usize>,
    /// For a headerless numeric table (e.g. the ISB benchmark's `all.kin`): the name of every
    /// column, `<marker>_x` / `<marker>_y` / `<marker>_z`, in metres. Requires `rate_hz`.
    pub columns: Option<Vec<String>>,
    /// Sampling rate (Hz) of a headerless table.
    pub rate_hz: Option<f64>,
}

impl Default for MarkersSection {
    /// No `[markers]` section (allowed for `[model] osim` with `[coordinates]`).
    fn default() -> Self {
        Self { file: PathBuf::new(), landmarks: BTreeMap::new(), ik_tasks: None, cutoff_hz: default_cutoff_markers(), order: default_order(), plane: default_plane(), max_gap: None, columns: None, rate_hz: None }
    }
}

/// `[coordinates]` (OpenSim studies): generalized coordinates from a .mot/.sto file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoordinatesSection {
    pub file: PathBuf,
    /// Low-pass cut-off of the coordinates, Hz, or "none" (default 6 Hz, as OpenSim's ID setup).
    #[serde(default = "default_cutoff_markers")]
    pub cutoff_hz: Cutoff,
    /// "project" (default: zero-lag Butterworth + central differences) or "opensim" (OpenSim
    /// ID tool's padding, IIR low-pass and quintic splines).
    #[serde(default = "default_processing")]
    pub processing: String,
}

fn default_processing() -> String {
    "project".into()
}

/// `[muscles]` (OpenSim studies): static optimization.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MusclesSection {
    /// "activation": minimise Σ aᵖ (OpenSim Static Optimization).
    #[serde(default = "default_criterion")]
    pub criterion: String,
    /// The exponent p (> 1; default 2).
    #[serde(default = "default_exponent")]
    pub exponent: f64,
    /// OpenSim actuator set (.xml): reserves and residuals added to the muscles.
    pub actuators: Option<PathBuf>,
    // --- built-in planar models (issue 4, see crate::muscles) ---
    /// Built-in muscle set for built-in models ("leg9"); required there, not allowed with osim.
    pub set: Option<String>,
    /// criterion = "cubic-stress": unknowns are activations with Hill force–length–velocity
    /// (seed 003 eq. 3) instead of stresses (default false).
    pub hill: Option<bool>,
    /// Reserve actuators (an ideal torque generator) at each joint (default false).
    pub reserves: Option<bool>,
    /// Reserve cost weight (default 1; cost weight·x^p with τ = reserve_torque·x).
    pub reserve_weight: Option<f64>,
    /// Reserve optimal torque R_opt, N·m (default 1).
    pub reserve_torque: Option<f64>,
    /// Pelvis orientation: `{ from = "<marker>", to = "<marker>" }` (the from→to line is the
    /// pelvis y-axis; optional offset_deg) or `{ angle_deg = <fixed> }`; default fixed 0°.
    pub pelvis: Option<PelvisSection>,
    /// Specific tension, N/cm² (PCSA = F_max / specific tension; default 60).
    pub specific_tension: Option<f64>,
    // --- end built-in planar models ---
}

/// `[muscles] pelvis` (built-in models): where the pelvis orientation comes from.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PelvisSection {
    /// Marker label of the lower point (e.g. "hip").
    pub from: Option<String>,
    /// Marker label of the upper point (e.g. "rib").
    pub to: Option<String>,
    /// Added to the landmark angle, degrees.
    pub offset_deg: Option<f64>,
    /// Fixed pelvis angle, degrees (0 = OpenSim pelvis default orientation, upright trunk).
    pub angle_deg: Option<f64>,
}

fn default_criterion() -> String {
    "activation".into()
}
fn default_exponent() -> f64 {
    2.0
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
    /// Segment the ground reaction acts on (built-in models).
    #[serde(default)]
    pub segment: String,
    /// `[model] osim` only: OpenSim ExternalLoads .xml saying which body each force acts on
    /// (`file` is its data file).
    pub loads: Option<PathBuf>,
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
    /// For a headerless numeric table (e.g. the ISB benchmark's `all.frc`): the name of every
    /// column (e.g. `ground_force_vx`, `ground_force_vy`, `ground_force_px`). Requires `rate_hz`.
    pub columns: Option<Vec<String>>,
    /// Sampling rate (Hz) of a headerless table.
    pub rate_hz: Option<f64>,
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
        if !s.markers.file.as_os_str().is_empty() {
            fix(&mut s.markers.file);
        }
        if let Some(f) = s.forces.as_mut() {
            fix(&mut f.file);
        }
        // --- OpenSim studies ---
        if let Some(o) = s.model.osim.as_mut() {
            fix(o);
        }
        if let Some(p) = s.markers.ik_tasks.as_mut() {
            fix(p);
        }
        if let Some(p) = s.forces.as_mut().and_then(|f| f.loads.as_mut()) {
            fix(p);
        }
        if let Some(c) = s.coordinates.as_mut() {
            fix(&mut c.file);
        }
        if let Some(p) = s.muscles.as_mut().and_then(|m| m.actuators.as_mut()) {
            fix(p);
        }
        if s.model.osim.is_some() {
            // [muscles] keys of built-in models (issue 4) are not used with osim
            if let Some(m) = &s.muscles {
                for (k, set) in [("set", m.set.is_some()), ("hill", m.hill.is_some()), ("reserves", m.reserves.is_some()), ("reserve_weight", m.reserve_weight.is_some()), ("reserve_torque", m.reserve_torque.is_some()), ("pelvis", m.pelvis.is_some()), ("specific_tension", m.specific_tension.is_some())] {
                    if set {
                        bail!("{}: [muscles] {k} applies to built-in models only (with [model] osim the .osim has the muscles; use actuators = \"…xml\" for reserves)", path.display());
                    }
                }
            }
            crate::osim_run::validate(&s, path)?;
            return Ok(s);
        }
        if s.model.builtin.is_empty() {
            bail!("{}: [model] needs builtin = \"<name>\" or osim = \"<file.osim>\"", path.display());
        }
        for (what, set) in [("[coordinates]", s.coordinates.is_some()), ("[markers] ik_tasks", s.markers.ik_tasks.is_some()), ("[forces] loads", s.forces.as_ref().is_some_and(|f| f.loads.is_some()))] {
            if set {
                bail!("{}: {what} is only used with [model] osim = \"<file.osim>\"", path.display());
            }
        }
        if s.markers.file.as_os_str().is_empty() {
            bail!("{}: [markers] file is required for built-in models", path.display());
        }
        if s.forces.as_ref().is_some_and(|f| f.segment.is_empty()) {
            bail!("{}: [forces] segment is required for built-in models (the segment the ground reaction acts on)", path.display());
        }
        // [muscles] with a built-in model: a muscle set (issue 4, crate::muscles)
        if let Some(m) = &s.muscles {
            crate::muscles::MuscleOptions::from_section(m, path)?;
        }
        // --- end OpenSim studies ---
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
        if !matches!(s.markers.plane.as_str(), "xy" | "xz" | "sagittal") {
            bail!("{}: [markers] plane = \"{}\": expected \"xy\" (y up), \"xz\" (z up) or \"sagittal\" (found from the data, z up)", path.display(), s.markers.plane);
        }
        if let Some(f) = &s.forward {
            f.validate().map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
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
