//! The study file (TOML): what to analyse and how. Paths are relative to the study file.
//!
//! Unknown keys are errors (a misspelt key must not be silently ignored).

use crate::Result;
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

impl serde::Serialize for Cutoff {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            Cutoff::None => s.serialize_str("none"),
            Cutoff::Hz(f) => s.serialize_f64(*f),
            Cutoff::Residual => s.serialize_str("residual"),
        }
    }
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

/// The model family a study selects with `[model]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// `builtin = "leg3"`: the planar thigh–shank–foot (seeds 001, 003).
    Leg3,
    /// `builtin = "body12"`: the planar whole body on a jump (seed 000).
    Body12,
    /// `builtin = "body44"`: the 3D whole body in natural coordinates on a C3D jump (seed 002).
    Body44,
    /// `builtin = "body44_legs"`: the lower limbs of body44 on TRC + OpenSim ground reactions.
    Body44Legs,
    /// `osim = "model.osim"`: an OpenSim model (ID, SO, JointReaction).
    Osim,
}

impl Family {
    /// The name used in messages (`builtin = "…"` or `osim`).
    pub fn name(self) -> &'static str {
        match self {
            Family::Leg3 => "leg3",
            Family::Body12 => "body12",
            Family::Body44 => "body44",
            Family::Body44Legs => "body44_legs",
            Family::Osim => "osim",
        }
    }
    /// The built-in model names.
    pub const BUILTINS: &'static [&'static str] = &["leg3", "body12", "body44", "body44_legs"];
}

/// A study: one trial, one model, what to compute. One schema for every model family
/// (`[model] builtin = "leg3" | "body12" | "body44" | "body44_legs"` or `osim = "…"`); a key that
/// does not apply to the chosen model is an error, and so is an old spelling (the message names
/// the new key). Defaults are the same for every family (docs/USER_GUIDE.md, "Study files").
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// `[subject]`: body mass and stature.
    #[serde(default)]
    pub subject: Subject,
    /// `[model]`.
    pub model: ModelSection,
    /// `[lab]`: which lab axes are up and forward.
    #[serde(default)]
    pub lab: LabSection,
    /// `[markers]`.
    #[serde(default)]
    pub markers: MarkersSection,
    /// `[forces]`.
    pub forces: Option<ForcesSection>,
    /// `[coordinates]` (OpenSim models): generalized coordinates from a .mot/.sto file.
    pub coordinates: Option<CoordinatesSection>,
    /// `[muscles]`: load sharing among muscles.
    pub muscles: Option<MusclesSection>,
    /// `[inverse_dynamics]` (planar models).
    pub inverse_dynamics: Option<IdSection>,
    /// `[contact]` (body12).
    pub contact: Option<ContactSection>,
    /// `[output]`.
    pub output: Option<OutputSection>,
    /// `[time]`: the analysed window.
    pub time: Option<TimeSection>,
    /// `[forward]` (leg3): its presence runs the inverse → forward round trip.
    pub forward: Option<crate::forward::ForwardSection>,
    /// `[scale]` (OpenSim models): scale the generic `[model] osim` to the subject first, as
    /// OpenSim's Scale tool does.
    pub scale: Option<ScaleSection>,
    /// `[events]`: where the gait events come from (walking trials).
    pub events: Option<EventsSection>,
    /// The model family (resolved from `[model]`; not a key).
    #[serde(skip, default = "default_family")]
    pub family: Family,
}

fn default_family() -> Family {
    Family::Leg3
}

/// `[subject]`.
#[derive(Debug, Clone, Default, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Subject {
    /// Body mass, kg. Required for leg3 and body44_legs; else from the file or the plates.
    pub mass_kg: Option<f64>,
    /// Stature, m (body12: else estimated from the markers; body44_legs: required).
    pub height_m: Option<f64>,
}

/// `[model]`.
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    /// Built-in model name; empty when `osim` is given.
    #[serde(default)]
    pub builtin: String,
    /// OpenSim 4 model file (.osim); exclusive with `builtin`.
    pub osim: Option<PathBuf>,
    /// `"left"`, `"right"` or `"auto"` (leg3: default "right"; body12: default "auto", which
    /// rejects a foot whose markers cannot be on a foot).
    pub side: Option<String>,
    /// Planar segment overrides (leg3).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub segments: BTreeMap<String, SegmentOverride>,
    /// Gravity magnitude, m/s² (leg3; default 9.81).
    pub gravity: Option<f64>,
}

/// `[model.segments.<name>]` (leg3).
#[derive(Debug, Clone, Deserialize, serde::Serialize, Default)]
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

/// `[lab]`: the lab axes. `vertical` is the axis that points up, `forward` the direction of
/// progression, each `"+x"`, `"-x"`, `"+y"`, `"-y"`, `"+z"`, `"-z"`; `forward = "auto"` finds
/// the direction of progression from the data (leg3: the horizontal principal direction of the
/// first landmark's path). Defaults: TRC/MOT/column files `"+y"` up and `"+x"` forward (OpenSim's
/// and Winter's convention); C3D files `"+z"` up.
#[derive(Debug, Clone, Default, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct LabSection {
    /// Up axis.
    pub vertical: Option<String>,
    /// Progression axis, or `"auto"`.
    pub forward: Option<String>,
}

/// A signed lab axis, e.g. `"+z"` or `"-y"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Axis {
    /// 0, 1, 2 for x, y, z.
    pub index: usize,
    /// +1 or −1.
    pub sign: i8,
}

impl Axis {
    /// Parse `"+x"`, `"-y"`, `"z"` (= `"+z"`), case-insensitive.
    pub fn parse(s: &str) -> Option<Self> {
        let t = s.trim().to_ascii_lowercase();
        let (sign, rest) = match t.as_bytes().first() {
            Some(b'+') => (1, &t[1..]),
            Some(b'-') => (-1, &t[1..]),
            _ => (1, t.as_str()),
        };
        let index = match rest {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => return None,
        };
        Some(Self { index, sign })
    }
}

/// `[markers]`.
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct MarkersSection {
    /// Marker file (.trc, .c3d, or a headerless table with `columns`); empty when absent.
    #[serde(default)]
    pub file: PathBuf,
    /// model landmark → marker label (leg3).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub landmarks: BTreeMap<String, String>,
    /// OpenSim models: IK setup (or IKTaskSet) file with the marker weights.
    pub ik_tasks: Option<PathBuf>,
    /// body44_legs: the static (standing) trial, .trc.
    #[serde(rename = "static")]
    pub static_file: Option<PathBuf>,
    /// Low-pass cut-off of the markers (default 6 Hz for every model).
    #[serde(default = "default_cutoff_markers")]
    pub cutoff_hz: Cutoff,
    /// Butterworth order of each pass (default 2).
    #[serde(default = "default_order")]
    pub order: usize,
    /// leg3: fill gaps of up to this many frames by a natural cubic spline (default: no gap
    /// filling; a missing sample is then an error naming the marker and frame).
    pub max_gap: Option<usize>,
    /// A headerless numeric table (e.g. the ISB benchmark's `all.kin`): every column's name,
    /// `<marker>_x` / `_y` / `_z`, in metres. Requires `rate_hz`.
    pub columns: Option<Vec<String>>,
    /// Sampling rate (Hz) of a headerless table.
    pub rate_hz: Option<f64>,
    /// body12, body44: the marker set whose labels the landmarks take, `"helen_hayes"`
    /// (default) or `"plug_in_gait"`; `landmarks` overrides or completes it
    /// ([`crate::marker_map`]).
    pub preset: Option<String>,
}

impl Default for MarkersSection {
    fn default() -> Self {
        Self { file: PathBuf::new(), landmarks: BTreeMap::new(), ik_tasks: None, static_file: None, cutoff_hz: default_cutoff_markers(), order: default_order(), max_gap: None, columns: None, rate_hz: None, preset: None }
    }
}

/// `[scale]` (OpenSim studies): OpenSim Scale tool on the generic `[model] osim`. Either an
/// OpenSim `ScaleTool` setup (`setup`) or the keys alone; a key given beside `setup`
/// replaces the setup's value. The setup's `GenericModelMaker/model_file` is not read: the
/// generic model is `[model] osim`.
#[derive(Debug, Clone, Default, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScaleSection {
    /// OpenSim `ScaleTool` setup file (.xml).
    pub setup: Option<PathBuf>,
    /// Static trial (.trc) for the measurements and the marker placement.
    #[serde(rename = "static")]
    pub static_file: Option<PathBuf>,
    /// Subject mass, kg (default: the setup's `<mass>`, else `[subject] mass_kg`; none: the
    /// masses as scaled).
    pub mass_kg: Option<f64>,
    /// Static-trial window `[start, end]`, s, for the measurements and the placement
    /// (default: the setup's, else the whole trial).
    pub time_range: Option<[f64; 2]>,
    /// `"measurements"` / `"manualScale"` in order (default with keys: measurements, then
    /// manualScale when `manual` is given).
    pub scaling_order: Option<Vec<String>>,
    /// Measurements (replace the setup's): marker pairs and the bodies they scale.
    pub measurements: Option<Vec<MeasurementKey>>,
    /// Manual scale factors per body, `body = [sx, sy, sz]` (replace the setup's).
    pub manual: Option<BTreeMap<String, [f64; 3]>>,
    /// OpenSim `preserve_mass_distribution` (default: the setup's, else false as in OpenSim).
    pub preserve_mass_distribution: Option<bool>,
    /// A `<MarkerSet>` file replacing / adding model markers before scaling.
    pub marker_set: Option<PathBuf>,
    /// Marker placement on the static trial (default: the setup's MarkerPlacer `apply`, else true).
    pub place_markers: Option<bool>,
    /// IK tasks (an OpenSim IK setup or IKTaskSet file) for the marker placement (default:
    /// the setup's MarkerPlacer tasks, else every marker with weight 1).
    pub ik_tasks: Option<PathBuf>,
}

/// One `[[scale.measurements]]` entry (OpenSim `Measurement`).
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct MeasurementKey {
    /// Name (in messages and summary.json).
    pub name: String,
    /// Marker pairs `[["A", "B"], …]`: the factor is the mean of experimental / model distance.
    pub pairs: Vec<[String; 2]>,
    /// Bodies the factor scales.
    pub bodies: Vec<String>,
    /// Axes, e.g. `"X Y Z"` (default) or `"Y"`.
    #[serde(default = "default_axes")]
    pub axes: String,
}

fn default_axes() -> String {
    "X Y Z".into()
}

/// `[coordinates]` (OpenSim studies): generalized coordinates from a .mot/.sto file.
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct CoordinatesSection {
    /// The .mot/.sto file.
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

/// `[muscles]`.
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct MusclesSection {
    /// "activation" (Σ aᵖ, OpenSim Static Optimization), or for built-in models also
    /// "cubic-stress", "pseudo-inverse", "min-max".
    #[serde(default = "default_criterion")]
    pub criterion: String,
    /// The exponent p (> 1; default 2).
    #[serde(default = "default_exponent")]
    pub exponent: f64,
    /// OpenSim models: actuator set (.xml), reserves and residuals added to the muscles.
    pub actuators: Option<PathBuf>,
    /// Built-in muscle set ("leg9" for leg3, "leg23" for body12); required there.
    pub set: Option<String>,
    /// criterion = "cubic-stress": unknowns are activations with Hill force–length–velocity
    /// (seed 003 eq. 3) instead of stresses (default false).
    pub hill: Option<bool>,
    /// Built-in models: reserve actuators (an ideal torque generator) at each joint (default false).
    pub reserves: Option<bool>,
    /// Reserve cost weight (default 1; cost weight·x^p with τ = reserve_torque·x).
    pub reserve_weight: Option<f64>,
    /// Reserve optimal torque R_opt, N·m (default 1).
    pub reserve_torque: Option<f64>,
    /// leg3: pelvis orientation: `{ from = "<marker>", to = "<marker>" }` (the from→to line is
    /// the pelvis y-axis; optional offset_deg) or `{ angle_deg = <fixed> }`; default fixed 0°.
    pub pelvis: Option<PelvisSection>,
    /// Specific tension, N/cm² (PCSA = F_max / specific tension; default 60).
    pub specific_tension: Option<f64>,
}

/// `[muscles] pelvis` (leg3): where the pelvis orientation comes from.
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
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
    DEFAULT_EXPONENT
}

/// `[muscles] exponent` when not given.
pub const DEFAULT_EXPONENT: f64 = 2.0;
fn default_cutoff_markers() -> Cutoff {
    Cutoff::Hz(6.0)
}
fn default_order() -> usize {
    2
}

/// `[forces]`: ground reactions.
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ForcesSection {
    /// The force file: a .mot/.sto, a headerless table (with `columns`), or the C3D of the
    /// markers (its FORCE_PLATFORM group).
    pub file: PathBuf,
    /// leg3: the segment the ground reaction acts on (default: the foot).
    pub segment: Option<String>,
    /// OpenSim models and body44_legs: the ExternalLoads .xml saying which body each force acts
    /// on (`file` is its data file).
    pub loads: Option<PathBuf>,
    /// Low-pass cut-off of the forces (default: the markers' cut-off, the same filter for both,
    /// Kristianslund et al. 2012; OpenSim models: "none", as OpenSim's ID tool).
    pub cutoff_hz: Option<Cutoff>,
    /// leg3: column prefix (default "ground_force"): `<prefix>_vx`, `_vy`, `_px`, `_py`.
    pub prefix: Option<String>,
    /// leg3: plate surface height (m) when the file has no `<prefix>_py` column.
    pub plate_y: Option<f64>,
    /// Below this vertical force (N) there is no contact and no load is applied (default 20).
    pub threshold_n: Option<f64>,
    /// leg3: free-moment column (N·m about z), optional.
    pub free_moment: Option<String>,
    /// A headerless numeric table (e.g. the ISB benchmark's `all.frc`): every column's name
    /// (e.g. `ground_force_vx`, `ground_force_vy`, `ground_force_px`). Requires `rate_hz`.
    pub columns: Option<Vec<String>>,
    /// Sampling rate (Hz) of a headerless table.
    pub rate_hz: Option<f64>,
    /// body12, body44: remove each plate's mean reading over the flight (default true).
    pub remove_flight_offset: Option<bool>,
    /// body12, body44: summed vertical force (N) below which the provisional flight (for the
    /// offset) is taken (default 60).
    pub offset_detect_n: Option<f64>,
    /// body44: 1-based FORCE_PLATFORM index under the right foot.
    pub plate_right_foot: Option<usize>,
    /// body44: 1-based FORCE_PLATFORM index under the left foot.
    pub plate_left_foot: Option<usize>,
}

/// `[inverse_dynamics]` (leg3, body12).
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct IdSection {
    /// "projection" (default) or "natural".
    #[serde(default = "default_formulation")]
    pub formulation: String,
    /// leg3: finite-difference scheme, "central3" (default) or "central5".
    pub differences: Option<String>,
}

impl Default for IdSection {
    fn default() -> Self {
        Self { formulation: default_formulation(), differences: None }
    }
}

fn default_formulation() -> String {
    "projection".into()
}

/// `[contact]` (body12).
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSection {
    /// Heel rise (m) above its lowest height in a support phase beyond which the contact is
    /// "on the toes" (default 0.02).
    pub heel_rise_m: Option<f64>,
}

/// `[output]`.
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// leg3: also write joint_moments_clinical.csv (extensor / plantarflexor positive).
    pub clinical: Option<bool>,
    /// Write SVG plots (default true; models that plot: leg3, body12, body44).
    pub plots: Option<bool>,
    /// OpenSim models: also write muscle_tendon_lengths.csv and moment_arms.csv (OpenSim
    /// MuscleAnalysis-style; default false).
    pub muscle_analysis: Option<bool>,
    /// Write report.html (default true, every model).
    pub report: Option<bool>,
    /// A normal band for the report's % gait-cycle plots: a CSV with the columns of
    /// gait_cycles_mean.csv (`percent`, `<q>_mean`/`<q>_sd` or `<q>_lower`/`<q>_upper`).
    pub normal_band: Option<PathBuf>,
}

/// `[events]`: gait events (foot strike / foot off) of a walking trial.
#[derive(Debug, Clone, Default, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct EventsSection {
    /// `"auto"` (default): the C3D's events, else the plates when they give a whole cycle, else
    /// the kinematics; `"c3d"`, `"plates"` or `"kinematics"` for that route only.
    pub source: Option<String>,
    /// leg3: the marker(s) standing for the pelvis in the kinematic route (Zeni et al. 2008:
    /// the sacrum; several are averaged, e.g. `["LPSI", "RPSI"]`). Default for a C3D with a
    /// Helen Hayes / Plug-in Gait marker set: the PSIS midpoint (or SACR).
    pub pelvis: Option<Vec<String>>,
    /// leg3: heel marker of the analysed foot (default: the marker set's heel marker).
    pub heel: Option<String>,
    /// leg3: toe marker of the analysed foot (default: the marker set's toe marker, else the
    /// `toe` landmark).
    pub toe: Option<String>,
}

/// `[time]`.
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSection {
    /// Start, s.
    pub start: Option<f64>,
    /// End, s.
    pub end: Option<f64>,
}

/// Old spellings: (section, key or "" for the whole section) → what to write instead.
const RENAMED: &[(&str, &str, &str)] = &[
    ("subject", "mass", "[subject] mass_kg"),
    ("subject", "height", "[subject] height_m"),
    ("model", "mass_kg", "[subject] mass_kg"),
    ("model", "height_m", "[subject] height_m"),
    ("jump", "", "[markers] file and [forces] file (the C3D), [inverse_dynamics] formulation, [model] side"),
    ("processing", "", "[markers] cutoff_hz / order (and [forces] cutoff_hz, which defaults to the markers' cut-off)"),
    ("markers", "plane", "[lab] vertical and [lab] forward (\"xy\" = vertical \"+y\", forward \"+x\"; \"xz\" = vertical \"+z\", forward \"+x\"; \"sagittal\" = vertical \"+z\", forward \"auto\")"),
    ("markers", "vertical_axis", "[lab] vertical (e.g. \"+y\")"),
    ("forces", "contact_threshold_n", "[forces] threshold_n"),
    ("forces", "offset_window_s", "nothing: the plate offsets are measured over the flight the plates show ([forces] remove_flight_offset, offset_detect_n)"),
];

fn renamed_error(value: &toml::Value, path: &Path) -> Result<()> {
    let Some(t) = value.as_table() else { return Ok(()) };
    for (sec, key, new) in RENAMED {
        let Some(s) = t.get(*sec) else { continue };
        if key.is_empty() {
            bail!(Study, "{}: [{sec}] is an old spelling: write {new}", path.display());
        }
        if s.as_table().is_some_and(|s| s.contains_key(*key)) {
            bail!(Study, "{}: [{sec}] {key} is an old spelling: write {new}", path.display());
        }
    }
    Ok(())
}

impl Study {
    /// Read and check a study file; relative paths become relative to its folder.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| err!(Input, "cannot read study file {}: {e}", path.display()))?;
        Self::from_str(&text, path)
    }

    /// Parse and check study text; `path` names the file in errors and anchors relative paths.
    pub fn from_str(text: &str, path: &Path) -> Result<Self> {
        let value: toml::Value = toml::from_str(text).map_err(|e| err!(Study, "{}: {e}", path.display()))?;
        renamed_error(&value, path)?;
        let mut s: Study = toml::from_str(text).map_err(|e| err!(Study, "{}: {e}", path.display()))?;
        let base = path.parent().unwrap_or(Path::new("."));
        s.resolve_paths(base);
        s.family = s.check(path)?;
        Ok(s)
    }

    /// Make every relative path relative to `base` (the study file's folder).
    pub fn resolve_paths(&mut self, base: &Path) {
        let fix = |p: &mut PathBuf| {
            if !p.as_os_str().is_empty() && p.is_relative() {
                *p = base.join(&*p);
            }
        };
        fix(&mut self.markers.file);
        if let Some(p) = self.markers.ik_tasks.as_mut() {
            fix(p);
        }
        if let Some(p) = self.markers.static_file.as_mut() {
            fix(p);
        }
        if let Some(f) = self.forces.as_mut() {
            fix(&mut f.file);
            if let Some(p) = f.loads.as_mut() {
                fix(p);
            }
        }
        if let Some(o) = self.model.osim.as_mut() {
            fix(o);
        }
        if let Some(c) = self.coordinates.as_mut() {
            fix(&mut c.file);
        }
        if let Some(p) = self.muscles.as_mut().and_then(|m| m.actuators.as_mut()) {
            fix(p);
        }
        if let Some(sc) = self.scale.as_mut() {
            for p in [&mut sc.setup, &mut sc.static_file, &mut sc.marker_set, &mut sc.ik_tasks].into_iter().flatten() {
                fix(p);
            }
        }
        if let Some(p) = self.output.as_mut().and_then(|o| o.normal_band.as_mut()) {
            fix(p);
        }
    }

    /// The input files the study reads (for provenance hashes), in a fixed order.
    pub fn input_files(&self) -> Vec<PathBuf> {
        let mut v = Vec::new();
        let mut add = |p: &Path| {
            if !p.as_os_str().is_empty() && !v.iter().any(|q: &PathBuf| q == p) {
                v.push(p.to_path_buf());
            }
        };
        if let Some(p) = &self.model.osim {
            add(p);
        }
        add(&self.markers.file);
        for p in [&self.markers.ik_tasks, &self.markers.static_file].into_iter().flatten() {
            add(p);
        }
        if let Some(f) = &self.forces {
            add(&f.file);
            if let Some(p) = &f.loads {
                add(p);
            }
        }
        if let Some(c) = &self.coordinates {
            add(&c.file);
        }
        if let Some(p) = self.muscles.as_ref().and_then(|m| m.actuators.as_ref()) {
            add(p);
        }
        if let Some(sc) = &self.scale {
            for p in [&sc.setup, &sc.static_file, &sc.marker_set, &sc.ik_tasks].into_iter().flatten() {
                add(p);
            }
            // the files the ScaleTool setup names (resolved against its folder) that the study's
            // own keys do not replace: the static trial (the scaler's and the marker placer's) and
            // the marker set. A setup that does not parse names none here (the run reports it).
            if let Some(setup) = sc.setup.as_ref().and_then(|f| myodyn_osim::scale::ScaleSetup::from_file(f).ok()) {
                if sc.static_file.is_none() {
                    for p in [&setup.marker_file, &setup.placer.as_ref().and_then(|pl| pl.marker_file.clone())].into_iter().flatten() {
                        add(p);
                    }
                }
                if sc.marker_set.is_none() {
                    if let Some(p) = &setup.marker_set_file {
                        add(p);
                    }
                }
            }
        }
        if let Some(p) = self.output.as_ref().and_then(|o| o.normal_band.as_ref()) {
            add(p);
        }
        v
    }

    /// Whether report.html is written (default true).
    pub fn report(&self) -> bool {
        self.output.as_ref().and_then(|o| o.report).unwrap_or(true)
    }

    /// `[events] source` (default auto); checked when the study is loaded.
    pub fn event_source(&self) -> myodyn_gait::events::SourceChoice {
        self.events.as_ref().and_then(|e| e.source.as_deref()).and_then(|s| s.parse().ok()).unwrap_or_default()
    }

    /// Whether plots are written (default true).
    pub fn plots(&self) -> bool {
        self.output.as_ref().and_then(|o| o.plots).unwrap_or(true)
    }

    /// leg3: the plane of the old `plane` key that `[lab]` resolves to: "xy", "xz" or "sagittal".
    pub fn planar_plane(&self) -> &'static str {
        let v = self.lab.vertical.as_deref().and_then(Axis::parse).map(|a| a.index).unwrap_or(1);
        match (v, self.lab.forward.as_deref()) {
            (2, Some("auto")) => "sagittal",
            (2, _) => "xz",
            _ => "xy",
        }
    }

    /// The formulation of `[inverse_dynamics]` (default "projection").
    pub fn formulation(&self) -> String {
        self.inverse_dynamics.as_ref().map(|i| i.formulation.clone()).unwrap_or_else(default_formulation)
    }

    /// The contact threshold (N; default 20 for every model).
    pub fn threshold_n(&self) -> f64 {
        self.forces.as_ref().and_then(|f| f.threshold_n).unwrap_or(DEFAULT_THRESHOLD_N)
    }

    /// The forces' cut-off: `[forces] cutoff_hz`, else the markers' (the same filter for both).
    pub fn forces_cutoff(&self) -> Cutoff {
        self.forces.as_ref().and_then(|f| f.cutoff_hz).unwrap_or(self.markers.cutoff_hz)
    }

    /// Check every key against the chosen model; returns the family.
    fn check(&self, path: &Path) -> Result<Family> {
        let p = path.display();
        let family = match (self.model.builtin.as_str(), &self.model.osim) {
            ("", Some(_)) => Family::Osim,
            ("", None) => bail!(Study, "{p}: [model] needs builtin = \"<name>\" ({}) or osim = \"<file.osim>\"", Family::BUILTINS.join(", ")),
            (b, Some(_)) => bail!(Study, "{p}: [model] has both builtin = \"{b}\" and osim: give one"),
            ("leg3", None) => Family::Leg3,
            ("body12", None) => Family::Body12,
            ("body44", None) => Family::Body44,
            ("body44_legs", None) => Family::Body44Legs,
            (b, None) => bail!(Study, "{p}: [model] builtin = \"{b}\": unknown model; built-in models are: {}", Family::BUILTINS.join(", ")),
        };
        let name = family.name();
        let not_for = |what: &str, present: bool, why: &str| -> Result<()> {
            if present {
                bail!(Study, "{p}: {what} does not apply to {} ({why}); remove it", if family == Family::Osim { "[model] osim".to_string() } else { format!("builtin = \"{name}\"") });
            }
            Ok(())
        };
        if family != Family::Osim {
            not_for("[scale]", self.scale.is_some(), "it scales an OpenSim model, as OpenSim's Scale tool")?;
        }
        let pos = |what: &str, v: Option<f64>| -> Result<()> {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    bail!(Study, "{p}: {what} = {v}: expected a positive number");
                }
            }
            Ok(())
        };
        pos("[subject] mass_kg", self.subject.mass_kg)?;
        pos("[subject] height_m", self.subject.height_m)?;
        if let Some(g) = self.model.gravity {
            pos("[model] gravity", Some(g))?;
        }
        let cut = |what: &str, c: Option<Cutoff>| -> Result<()> {
            if let Some(Cutoff::Hz(f)) = c {
                if !(f.is_finite() && f >= 0.5) {
                    bail!(Study, "{p}: {what} = {f}: expected a cut-off of 0.5 Hz or more (a lower one removes the motion itself), or \"none\"");
                }
            }
            Ok(())
        };
        cut("[markers] cutoff_hz", Some(self.markers.cutoff_hz))?;
        cut("[forces] cutoff_hz", self.forces.as_ref().and_then(|f| f.cutoff_hz))?;
        cut("[coordinates] cutoff_hz", self.coordinates.as_ref().map(|c| c.cutoff_hz))?;
        for (name, o) in &self.model.segments {
            if let Some(c) = o.com {
                if !(0.0..=1.0).contains(&c) {
                    bail!(Study, "{p}: [model.segments.{name}] com = {c}: expected a fraction of the segment from its proximal end, 0 to 1");
                }
            }
            for (k, v) in [("mass", o.mass), ("inertia", o.inertia), ("length", o.length)] {
                if let Some(v) = v {
                    if !(v.is_finite() && v > 0.0) {
                        bail!(Study, "{p}: [model.segments.{name}] {k} = {v}: expected a positive number");
                    }
                }
            }
        }
        if self.markers.order == 0 || self.markers.order > 8 {
            bail!(Study, "{p}: [markers] order = {}: expected 1 to 8", self.markers.order);
        }
        for (k, v) in [("vertical", &self.lab.vertical), ("forward", &self.lab.forward)] {
            if let Some(v) = v {
                if Axis::parse(v).is_none() && !(k == "forward" && v == "auto") {
                    bail!(Study, "{p}: [lab] {k} = \"{v}\": expected \"+x\", \"-x\", \"+y\", \"-y\", \"+z\" or \"-z\"{}", if k == "forward" { " or \"auto\"" } else { "" });
                }
            }
        }
        if let (Some(v), Some(f)) = (self.lab.vertical.as_deref().and_then(Axis::parse), self.lab.forward.as_deref().and_then(Axis::parse)) {
            if v.index == f.index {
                bail!(Study, "{p}: [lab] vertical and forward are the same axis");
            }
        }
        if let Some(side) = &self.model.side {
            if !matches!(side.as_str(), "left" | "right" | "auto") {
                bail!(Study, "{p}: [model] side = \"{side}\": expected \"left\", \"right\" or \"auto\"");
            }
        }
        if let Some(f) = &self.forces {
            if let Some(t) = f.threshold_n {
                if !(t.is_finite() && t >= 0.0) {
                    bail!(Study, "{p}: [forces] threshold_n = {t}: expected a force in N, 0 or more");
                }
            }
            pos("[forces] offset_detect_n", f.offset_detect_n)?;
            if let Some(Cutoff::Hz(c)) = f.cutoff_hz {
                pos("[forces] cutoff_hz", Some(c))?;
            }
            if matches!(f.cutoff_hz, Some(Cutoff::Residual)) {
                bail!(Study, "{p}: [forces] cutoff_hz = \"residual\" is not supported for forces: give a number or \"none\"");
            }
        }
        if let Some(t) = &self.time {
            if let (Some(a), Some(b)) = (t.start, t.end) {
                if !(a < b) {
                    bail!(Study, "{p}: [time] start = {a} is not before end = {b}");
                }
            }
        }
        if let Some(id) = &self.inverse_dynamics {
            if !matches!(id.formulation.as_str(), "natural" | "projection") {
                bail!(Study, "{p}: [inverse_dynamics] formulation = \"{}\": expected \"natural\" or \"projection\"", id.formulation);
            }
            if let Some(d) = &id.differences {
                if !matches!(d.as_str(), "central3" | "central5") {
                    bail!(Study, "{p}: [inverse_dynamics] differences = \"{d}\": expected \"central3\" or \"central5\"");
                }
            }
        }
        let has_markers = !self.markers.file.as_os_str().is_empty();
        let is_c3d = |f: &Path| f.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("c3d"));
        let planar_only = "a key of the planar leg";
        let o = self.output.as_ref();
        if let Some(e) = &self.events {
            if let Some(src) = &e.source {
                src.parse::<myodyn_gait::events::SourceChoice>().map_err(|_| err!(Study, "{p}: [events] source = \"{src}\": expected \"auto\", \"c3d\", \"plates\" or \"kinematics\""))?;
            }
            if family != Family::Leg3 {
                not_for("[events] pelvis / heel / toe", e.pelvis.is_some() || e.heel.is_some() || e.toe.is_some(), "the marker names are the planar leg's; other models find their foot and pelvis markers themselves")?;
            }
            if let Some(v) = &e.pelvis {
                if v.is_empty() || v.iter().any(|m| m.trim().is_empty()) {
                    bail!(Study, "{p}: [events] pelvis: expected one or more marker names, e.g. [\"LPSI\", \"RPSI\"]");
                }
            }
        }
        if matches!(family, Family::Body12 | Family::Body44) {
            not_for("[events]", self.events.is_some(), "a jump has no gait cycles")?;
        }
        if family == Family::Body44Legs {
            not_for("[events]", self.events.is_some(), "its runs do not compute gait cycles yet")?;
        }
        if let Some(nb) = o.and_then(|o| o.normal_band.as_ref()) {
            if o.and_then(|o| o.report) == Some(false) {
                bail!(Study, "{p}: [output] normal_band = \"{}\" is drawn in report.html, which report = false turns off; remove one", nb.display());
            }
        }
        if family != Family::Osim {
            not_for("[output] muscle_analysis", o.is_some_and(|o| o.muscle_analysis.is_some()), "it is the OpenSim models' MuscleAnalysis")?;
        }
        match family {
            Family::Leg3 => {
                if !has_markers {
                    bail!(Study, "{p}: [markers] file is required for builtin = \"leg3\"");
                }
                let c3d = is_c3d(&self.markers.file);
                if self.subject.mass_kg.is_none() && !c3d {
                    bail!(Study, "{p}: [subject] mass_kg is required for builtin = \"leg3\" (the segment masses are fractions of it; only a C3D file can store one)");
                }
                not_for("[model] side = \"auto\"", self.model.side.as_deref() == Some("auto"), "its landmarks name the markers; give \"left\" or \"right\"")?;
                if c3d {
                    if let Some(f) = &self.forces {
                        for (k, v) in [("prefix", f.prefix.is_some()), ("plate_y", f.plate_y.is_some()), ("free_moment", f.free_moment.is_some()), ("columns", f.columns.is_some()), ("rate_hz", f.rate_hz.is_some())] {
                            not_for(&format!("[forces] {k}"), v, "the plates come from the C3D")?;
                        }
                    }
                }
                not_for("[markers] ik_tasks", self.markers.ik_tasks.is_some(), "it is an OpenSim IK setup")?;
                not_for("[subject] height_m", self.subject.height_m.is_some(), "the segment lengths come from the markers")?;
                not_for("[markers] preset", self.markers.preset.is_some(), "leg3 names its joint points in [markers] landmarks")?;
                not_for("[markers] static", self.markers.static_file.is_some(), "the segment lengths come from the trial")?;
                not_for("[coordinates]", self.coordinates.is_some(), "it is for OpenSim models")?;
                not_for("[contact]", self.contact.is_some(), "it is for body12")?;
                if let Some(f) = &self.forces {
                    not_for("[forces] loads", f.loads.is_some(), "the ground reaction acts on [forces] segment")?;
                    for (k, v) in [("remove_flight_offset", f.remove_flight_offset.is_some()), ("offset_detect_n", f.offset_detect_n.is_some()), ("plate_right_foot", f.plate_right_foot.is_some()), ("plate_left_foot", f.plate_left_foot.is_some())] {
                        not_for(&format!("[forces] {k}"), v, "it is for the jump models")?;
                    }
                }
                if let Some(m) = &self.muscles {
                    crate::muscles::MuscleOptions::from_section(m, path)?;
                }
                if let Some(f) = &self.forward {
                    f.validate().map_err(|e| err!(Study, "{p}: {e}"))?;
                }
            }
            Family::Body12 | Family::Body44 => {
                if !has_markers || !is_c3d(&self.markers.file) {
                    bail!(Study, "{p}: builtin = \"{name}\" needs [markers] file = \"<trial>.c3d\" (a jump with force plates)");
                }
                let f = self.forces.as_ref().ok_or_else(|| err!(Study, "{p}: builtin = \"{name}\" needs [forces] file = the same C3D (its FORCE_PLATFORM group)"))?;
                if f.file != self.markers.file {
                    bail!(Study, "{p}: [forces] file: builtin = \"{name}\" reads the plates of the marker C3D; give the same file as [markers] file");
                }
                for (k, v) in [("segment", f.segment.is_some()), ("loads", f.loads.is_some()), ("prefix", f.prefix.is_some()), ("plate_y", f.plate_y.is_some()), ("free_moment", f.free_moment.is_some()), ("columns", f.columns.is_some()), ("rate_hz", f.rate_hz.is_some())] {
                    not_for(&format!("[forces] {k}"), v, "the plates come from the C3D")?;
                }
                for (k, v) in [("ik_tasks", self.markers.ik_tasks.is_some()), ("static", self.markers.static_file.is_some()), ("max_gap", self.markers.max_gap.is_some()), ("columns", self.markers.columns.is_some()), ("rate_hz", self.markers.rate_hz.is_some())] {
                    not_for(&format!("[markers] {k}"), v, "its markers are found by the landmark map ([markers] preset and landmarks)")?;
                }
                let keys = if family == Family::Body44 { crate::marker_map::BODY44_KEYS } else { crate::marker_map::BODY12_KEYS };
                crate::marker_map::MarkerMap::resolve(self.markers.preset.as_deref(), &self.markers.landmarks, keys, name, path)?;
                if !matches!(self.markers.cutoff_hz, Cutoff::Hz(_)) {
                    bail!(Study, "{p}: [markers] cutoff_hz must be a number (Hz) for builtin = \"{name}\"");
                }
                if !matches!(self.forces_cutoff(), Cutoff::Hz(_)) {
                    bail!(Study, "{p}: [forces] cutoff_hz must be a number (Hz) for builtin = \"{name}\"");
                }
                if self.lab.vertical.as_deref().and_then(Axis::parse).is_some_and(|a| a != Axis { index: 2, sign: 1 }) {
                    bail!(Study, "{p}: [lab] vertical: builtin = \"{name}\" reads C3D lab axes with z up; expected \"+z\"");
                }
                not_for("[lab] forward", self.lab.forward.is_some(), "forward is the pelvis's facing direction (a jump has no progression)")?;
                not_for("[model] segments", !self.model.segments.is_empty(), planar_only)?;
                not_for("[model] gravity", self.model.gravity.is_some(), planar_only)?;
                not_for("[coordinates]", self.coordinates.is_some(), "it is for OpenSim models")?;
                not_for("[forward]", self.forward.is_some(), "the round trip is for leg3")?;
                not_for("[time]", self.time.is_some(), "the jump is analysed whole")?;
                not_for("[output] clinical", o.is_some_and(|o| o.clinical.is_some()), planar_only)?;
                if family == Family::Body44 {
                    not_for("[subject] height_m", self.subject.height_m.is_some(), "the segment lengths come from the markers")?;
                    not_for("[model] side", self.model.side.is_some(), "both sides are modelled")?;
                    not_for("[inverse_dynamics]", self.inverse_dynamics.is_some(), "it has one (natural-coordinate) formulation")?;
                    not_for("[contact]", self.contact.is_some(), "each foot's plate is applied at its centre of pressure")?;
                    not_for("[muscles]", self.muscles.is_some(), "no muscle set is built for it yet")?;
                    if self.markers.order != 2 {
                        bail!(Study, "{p}: [markers] order: builtin = \"body44\" filters with order 2");
                    }
                    let (r, l) = (f.plate_right_foot, f.plate_left_foot);
                    match (r, l) {
                        (Some(r), Some(l)) => {
                            if r == 0 || l == 0 {
                                bail!(Study, "{p}: [forces] plate_right_foot / plate_left_foot are 1-based; got {r} and {l}");
                            }
                            if r == l {
                                bail!(Study, "{p}: [forces] plate_right_foot and plate_left_foot are both plate {r}; expected two plates");
                            }
                        }
                        _ => bail!(Study, "{p}: builtin = \"body44\" needs [forces] plate_right_foot and plate_left_foot (1-based FORCE_PLATFORM indices)"),
                    }
                } else {
                    not_for("[forces] plate_right_foot / plate_left_foot", f.plate_right_foot.is_some() || f.plate_left_foot.is_some(), "the plates are summed (its leg stands for both)")?;
                    if let Some(c) = &self.contact {
                        pos("[contact] heel_rise_m", c.heel_rise_m)?;
                    }
                    if let Some(m) = &self.muscles {
                        if m.pelvis.is_some() {
                            bail!(Study, "{p}: [muscles] pelvis is not used by body12: the muscle set's pelvis is body12's lower trunk");
                        }
                        let o = crate::muscles::MuscleOptions::from_section(m, path)?;
                        if o.set != "leg23" {
                            bail!(Study, "{p}: [muscles] set = \"{}\": body12 needs set = \"leg23\" (its leg carries both legs; leg23 has the bilateral elements)", o.set);
                        }
                    }
                }
            }
            Family::Body44Legs => {
                if !has_markers {
                    bail!(Study, "{p}: [markers] file (.trc) is required for builtin = \"body44_legs\"");
                }
                if self.subject.mass_kg.is_none() || self.subject.height_m.is_none() {
                    bail!(Study, "{p}: [subject] mass_kg and height_m are required for builtin = \"body44_legs\"");
                }
                if self.markers.static_file.is_none() {
                    bail!(Study, "{p}: [markers] static (.trc, the standing trial) is required for builtin = \"body44_legs\"");
                }
                let f = self.forces.as_ref().ok_or_else(|| err!(Study, "{p}: builtin = \"body44_legs\" needs [forces] file (.mot) and loads (ExternalLoads .xml)"))?;
                if f.loads.is_none() {
                    bail!(Study, "{p}: builtin = \"body44_legs\" needs [forces] loads (an OpenSim ExternalLoads .xml)");
                }
                for (k, v) in [("segment", f.segment.is_some()), ("prefix", f.prefix.is_some()), ("plate_y", f.plate_y.is_some()), ("free_moment", f.free_moment.is_some()), ("columns", f.columns.is_some()), ("rate_hz", f.rate_hz.is_some()), ("remove_flight_offset", f.remove_flight_offset.is_some()), ("offset_detect_n", f.offset_detect_n.is_some()), ("plate_right_foot", f.plate_right_foot.is_some()), ("plate_left_foot", f.plate_left_foot.is_some())] {
                    not_for(&format!("[forces] {k}"), v, "the ExternalLoads file says where each force acts")?;
                }
                for (k, v) in [("landmarks", !self.markers.landmarks.is_empty()), ("ik_tasks", self.markers.ik_tasks.is_some()), ("max_gap", self.markers.max_gap.is_some()), ("columns", self.markers.columns.is_some()), ("rate_hz", self.markers.rate_hz.is_some())] {
                    not_for(&format!("[markers] {k}"), v, "its markers are found by their OpenSim labels")?;
                }
                if !matches!(self.markers.cutoff_hz, Cutoff::Hz(_)) || !matches!(self.forces_cutoff(), Cutoff::Hz(_)) {
                    bail!(Study, "{p}: [markers] / [forces] cutoff_hz must be numbers (Hz) for builtin = \"body44_legs\"");
                }
                if self.markers.order != 2 {
                    bail!(Study, "{p}: [markers] order: builtin = \"body44_legs\" filters with order 2");
                }
                if self.lab.vertical.as_deref().and_then(Axis::parse).is_some_and(|a| a.sign != 1) {
                    bail!(Study, "{p}: [lab] vertical: builtin = \"body44_legs\" takes \"+x\", \"+y\" or \"+z\"");
                }
                not_for("[lab] forward", self.lab.forward.is_some(), "forward is found from the pelvis markers")?;
                not_for("[markers] preset", self.markers.preset.is_some(), "its markers are found by their OpenSim labels")?;
                not_for("[model] side", self.model.side.is_some(), "both sides are modelled")?;
                not_for("[model] segments", !self.model.segments.is_empty(), planar_only)?;
                not_for("[model] gravity", self.model.gravity.is_some(), planar_only)?;
                not_for("[coordinates]", self.coordinates.is_some(), "it is for OpenSim models")?;
                not_for("[muscles]", self.muscles.is_some(), "no muscle set is built for it yet")?;
                not_for("[inverse_dynamics]", self.inverse_dynamics.is_some(), "it has one (natural-coordinate) formulation")?;
                not_for("[contact]", self.contact.is_some(), "it is for body12")?;
                not_for("[forward]", self.forward.is_some(), "the round trip is for leg3")?;
                not_for("[time]", self.time.is_some(), "the trial is analysed whole")?;
                not_for("[output] plots / clinical / muscle_analysis", o.is_some_and(|o| o.plots.is_some() || o.clinical.is_some() || o.muscle_analysis.is_some()), "it writes no SVG plots or clinical tables")?;
            }
            Family::Osim => {
                not_for("[model] segments / gravity", !self.model.segments.is_empty() || self.model.gravity.is_some(), "an .osim model has its own")?;
                not_for("[model] side", self.model.side.is_some(), "the ExternalLoads file names the bodies")?;
                not_for("[subject] height_m", self.subject.height_m.is_some(), "the model's segments are its own, or scaled by [scale]")?;
                not_for("[markers] landmarks", !self.markers.landmarks.is_empty(), "the model's markers are matched by name")?;
                not_for("[markers] preset", self.markers.preset.is_some(), "the model's markers are matched by name")?;
                not_for("[markers] static", self.markers.static_file.is_some(), "the static trial of an OpenSim model is [scale] static")?;
                not_for("[lab]", self.lab.vertical.is_some() || self.lab.forward.is_some(), "OpenSim files are in the model's ground frame")?;
                not_for("[inverse_dynamics]", self.inverse_dynamics.is_some(), "OpenSim's ID has one formulation")?;
                not_for("[contact]", self.contact.is_some(), "it is for body12")?;
                not_for("[forward]", self.forward.is_some(), "the round trip is for leg3")?;
                not_for("[output] plots / clinical", o.is_some_and(|o| o.plots.is_some() || o.clinical.is_some()), "OpenSim runs write tables and .sto files only")?;
                if let Some(m) = &self.muscles {
                    for (k, set) in [("set", m.set.is_some()), ("hill", m.hill.is_some()), ("reserves", m.reserves.is_some()), ("reserve_weight", m.reserve_weight.is_some()), ("reserve_torque", m.reserve_torque.is_some()), ("pelvis", m.pelvis.is_some()), ("specific_tension", m.specific_tension.is_some())] {
                        if set {
                            bail!(Study, "{p}: [muscles] {k} applies to built-in models only (with [model] osim the .osim has the muscles; use actuators = \"…xml\" for reserves)");
                        }
                    }
                }
                crate::osim_run::validate(self, path)?;
            }
        }
        Ok(family)
    }
}

/// The contact threshold every model uses unless `[forces] threshold_n` says otherwise (N).
/// 20 N: above the noise of the plates measured (the jump's plates read 5–19 N in the air) and
/// below 3 % of a child's body weight.
pub const DEFAULT_THRESHOLD_N: f64 = 20.0;
