//! Scaling a generic model to a subject, as OpenSim 4.6's `ScaleTool` does.
//!
//! The three steps of the tool, each as OpenSim defines it (`GenericModelMaker`, `ModelScaler`,
//! `MarkerPlacer`, `Model::scale` and the components' `extendScale` / `extendPostScale`):
//!
//! 1. **Marker set** ([`update_marker_set`]): markers of a `<MarkerSet>` file replace the
//!    model's markers of the same name, the others are appended (`Model::updateMarkerSet`).
//! 2. **Scale factors** ([`compute_scale_factors`]): every body starts at `(1, 1, 1)`; the
//!    steps of `scaling_order` run in order. `measurements`: for each applied measurement the
//!    factor is the mean over its marker pairs of `d_exp / d_model`, where `d_model` is the
//!    pair's distance in the model's default pose and `d_exp` the pair's distance averaged over
//!    the frames of `time_range` (from the last frame at or before the start to the first at
//!    or after the end, `MarkerData::findFrameRange`); the factor replaces the named axes of
//!    each listed body. A measurement naming a marker missing from the model or the static
//!    trial is an error (OpenSim warns and leaves its bodies unscaled). `manualScale`: the
//!    given factors replace the body's three factors.
//! 3. **Applying them** ([`apply_scale`], `Model::scale`): with `s` the factors of the body a
//!    component is attached to, elementwise: joint frame offsets (parent frame by the parent
//!    body's `s`, child frame by the child's), marker and path point locations, wrap object
//!    translations, mass centres; `MovingPathPoint` functions of a coordinate and the
//!    translation functions of a `CustomJoint` (except the `LinearFunction` 1·q + 0 of a
//!    degree of freedom) become `MultiplierFunction`s of factor `s` (joints: `|axis|·s` of the
//!    parent body); a `CoordinateCouplerConstraint` whose dependent coordinate translates
//!    scales its `scale_factor`; wrap cylinders' radius by the mean of `|x̂∘s|` and `|ŷ∘s|` and
//!    length by `|ẑ∘s|`, spheres' radius by the mean of `s`. Inertia: `Body::scaleInertialProperties`
//!    (uniform `s`: `I·s²` (·`sx·sy·sz` when masses scale); otherwise OpenSim's cylinder
//!    rule about the smallest principal moment). Masses scale by `|sx·sy·sz|` unless
//!    `preserve_mass_distribution`; then, with a subject mass, every body's mass and inertia
//!    by `mass / total`. Last, each muscle's optimal fibre length and tendon slack length are
//!    multiplied by `L_after / L_before`, its path length in the default pose after and
//!    before scaling (`Millard2012EquilibriumMuscle` / `ActivationFiberLengthMuscle::
//!    extendPostScale`).
//! 4. **Marker placement** ([`place_markers`], `MarkerPlacer`): the static trial's markers
//!    averaged over the placer's `time_range` (rows inside the range, a marker missing in any
//!    of them is left out), one inverse-kinematics frame from the default pose with the
//!    placer's IK tasks (couplers and locks honoured, see [`crate::ik`]), then every model
//!    marker that is not `fixed` is moved to its experimental location (averaged over
//!    `findFrameRange`'s frames, missing samples skipped) expressed in its body; model markers
//!    absent from the static file are deleted (`Model::deleteUnusedMarkers`).
//!
//! Where this module differs from OpenSim: the marker-placement pose is the converged least-
//! squares minimum (tolerance 1e-10), while OpenSim's `MarkerPlacer` stops at its assembler's
//! default accuracy (1e-4), so the pose and the placed marker locations differ by what that
//! accuracy leaves (see the tests for the measured size). Joint frames, markers and path
//! points attached to a chain of offset frames are scaled as one offset (exact for the usual
//! single offset). Geometry (display meshes) and contact geometry are not modelled. Where
//! OpenSim passes silently over bad input that leaves a wrongly scaled model, this module
//! refuses it naming it: a measurement marker absent from the model or the static trial, a
//! `<mass>` ≤ 0 other than OpenSim's "not given" -1.
//!
//! Units: lengths in m (TRC files converted on reading), masses kg, inertia kg·m².

use crate::dynamics::Dynamics;
use crate::error::{OsimError, Result};
use crate::function::Function;
use crate::ik::{run_ik, IkOptions, IkTasks};
use crate::model::{child_text, read_file, JointKind, Marker, MotionType, OsimModel, PathPointKind};
use crate::so::PathGeometry;
use crate::wrap::WrapShape;
use myodyn_mocap::MarkerSet;
use nalgebra::{Matrix3, Vector3};
use roxmltree::{Document, Node};
use std::path::{Path, PathBuf};

/// One step of `scaling_order`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScalingStep {
    /// `measurements`: factors from marker-pair distances.
    Measurements,
    /// `manualScale`: the factors of the `ScaleSet`.
    ManualScale,
}

/// A body (and the axes of it) that a measurement scales.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyScale {
    /// Body name.
    pub body: String,
    /// Which of x, y, z the factor replaces.
    pub axes: [bool; 3],
}

/// An OpenSim `Measurement`.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// Name.
    pub name: String,
    /// `apply`.
    pub apply: bool,
    /// Marker pairs (names in both the model and the static file).
    pub pairs: Vec<(String, String)>,
    /// Bodies and axes it scales.
    pub bodies: Vec<BodyScale>,
    /// Where it was defined (`file:line` of the setup, or the study key), for messages.
    pub origin: String,
}

/// A manual scale (`<Scale>` of the `ScaleSet`).
#[derive(Debug, Clone, PartialEq)]
pub struct ManualScale {
    /// Body name (`segment`).
    pub body: String,
    /// Factors along x, y, z.
    pub factors: [f64; 3],
    /// `apply`.
    pub apply: bool,
}

/// Marker-placement settings (`MarkerPlacer`).
#[derive(Debug, Clone, PartialEq)]
pub struct PlacerSetup {
    /// `apply`.
    pub apply: bool,
    /// Static trial (.trc); `None`: the scaler's.
    pub marker_file: Option<PathBuf>,
    /// `time_range`, s; `None`: the scaler's.
    pub time_range: Option<[f64; 2]>,
    /// Whether non-fixed markers are moved (`move_model_markers`, default true).
    pub move_model_markers: bool,
    /// The IK tasks: `(xml text, file name)` holding an `<IKTaskSet>`, read against the scaled
    /// model; `None`: every marker with weight 1.
    pub tasks_xml: Option<(String, String)>,
}

/// A scaling setup: what an OpenSim `ScaleTool` setup file holds (or study keys give).
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleSetup {
    /// Tool name.
    pub name: String,
    /// Subject mass, kg (`None` or ≤ 0: masses as scaled, no final adjustment).
    pub mass_kg: Option<f64>,
    /// Generic model (`GenericModelMaker/model_file`), resolved against the setup's folder.
    pub model_file: Option<PathBuf>,
    /// Marker set file replacing / adding model markers.
    pub marker_set_file: Option<PathBuf>,
    /// `ModelScaler/apply`.
    pub scaler_apply: bool,
    /// `scaling_order`.
    pub scaling_order: Vec<ScalingStep>,
    /// `MeasurementSet`.
    pub measurements: Vec<Measurement>,
    /// `ScaleSet`.
    pub manual: Vec<ManualScale>,
    /// Static trial for measurements.
    pub marker_file: Option<PathBuf>,
    /// `time_range` of the measurements, s.
    pub time_range: Option<[f64; 2]>,
    /// `preserve_mass_distribution`.
    pub preserve_mass_distribution: bool,
    /// `MarkerPlacer` (absent: no marker placement).
    pub placer: Option<PlacerSetup>,
}

impl Default for ScaleSetup {
    fn default() -> Self {
        ScaleSetup {
            name: String::new(),
            mass_kg: None,
            model_file: None,
            marker_set_file: None,
            scaler_apply: true,
            scaling_order: vec![ScalingStep::Measurements],
            measurements: Vec::new(),
            manual: Vec::new(),
            marker_file: None,
            time_range: None,
            preserve_mass_distribution: false,
            placer: None,
        }
    }
}

fn elem<'a, 'i>(n: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    n.children().find(|c| c.is_element() && c.tag_name().name() == tag)
}

fn objects<'a, 'i>(n: Node<'a, 'i>) -> impl Iterator<Item = Node<'a, 'i>> {
    elem(n, "objects")
        .into_iter()
        .flat_map(|o| o.children().filter(|c| c.is_element()))
}

fn unassigned(s: &str) -> bool {
    s.is_empty() || s == "Unassigned"
}

impl ScaleSetup {
    /// Reads an OpenSim `ScaleTool` setup file; its relative file names are resolved against
    /// the file's folder (as OpenSim does).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let base = path.parent().unwrap_or(Path::new("."));
        Self::from_str_named(&read_file(path)?, &path.display().to_string(), base)
    }

    /// Parses setup XML text; `file` names it in messages, `base` anchors relative paths.
    pub fn from_str_named(xml: &str, file: &str, base: &Path) -> Result<Self> {
        let doc = Document::parse(xml).map_err(|e| OsimError::Xml {
            file: file.into(),
            message: e.to_string(),
        })?;
        let line = |n: Node| doc.text_pos_at(n.range().start).row;
        let invalid = |n: Node, msg: String| OsimError::at(&doc, file, n, msg);
        let tool = doc
            .descendants()
            .find(|n| n.is_element() && n.tag_name().name() == "ScaleTool")
            .ok_or_else(|| OsimError::Data {
                source_name: file.into(),
                message: "no <ScaleTool> element: expected an OpenSim Scale tool setup file".into(),
            })?;
        let resolve = |s: String| -> Option<PathBuf> {
            if unassigned(&s) {
                None
            } else {
                let p = PathBuf::from(s);
                Some(if p.is_relative() { base.join(p) } else { p })
            }
        };
        let boolean = |n: Node, tag: &str, default: bool| -> Result<bool> {
            match child_text(n, tag).as_deref() {
                None | Some("") => Ok(default),
                Some("true") | Some("1") => Ok(true),
                Some("false") | Some("0") => Ok(false),
                Some(o) => Err(invalid(n, format!("<{tag}> '{o}': expected true or false"))),
            }
        };
        let number = |n: Node, tag: &str| -> Result<Option<f64>> {
            match child_text(n, tag) {
                None => Ok(None),
                Some(t) if t.is_empty() => Ok(None),
                Some(t) => t
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .map(Some)
                    .ok_or_else(|| invalid(n, format!("<{tag}> '{t}': expected a number"))),
            }
        };
        let range = |n: Node| -> Result<Option<[f64; 2]>> {
            let Some(t) = child_text(n, "time_range") else { return Ok(None) };
            let v: Vec<f64> = t
                .split_whitespace()
                .map(|x| x.parse::<f64>())
                .collect::<std::result::Result<_, _>>()
                .map_err(|_| invalid(n, format!("<time_range> '{t}': expected two times in s")))?;
            match v.as_slice() {
                [] => Ok(None),
                [a, b] if *a == -1.0 && *b == -1.0 => Ok(None),
                [a, b] if a.is_finite() && b.is_finite() && a <= b => Ok(Some([*a, *b])),
                _ => Err(invalid(n, format!("<time_range> '{t}': expected two times in s, start ≤ end"))),
            }
        };
        // `<mass>`: -1 is OpenSim's "not given" (no mass adjustment); any other value must be
        // a positive mass (OpenSim silently skips the adjustment for any value ≤ 0; here a
        // zero or negative mass is an error, not a silently unscaled total).
        let mass_kg = match number(tool, "mass")? {
            Some(-1.0) => None,
            Some(m) if m <= 0.0 => {
                let n = elem(tool, "mass").unwrap_or(tool);
                return Err(invalid(n, format!("{m}: expected the subject's mass in kg (> 0), or -1 for none")));
            }
            m => m,
        };
        let mut s = ScaleSetup {
            name: tool.attribute("name").unwrap_or("").to_string(),
            mass_kg,
            ..Default::default()
        };
        if let Some(g) = elem(tool, "GenericModelMaker") {
            s.model_file = child_text(g, "model_file").and_then(resolve);
            s.marker_set_file = child_text(g, "marker_set_file").and_then(resolve);
        }
        if let Some(ms) = elem(tool, "ModelScaler") {
            s.scaler_apply = boolean(ms, "apply", true)?;
            s.scaling_order = Vec::new();
            for w in child_text(ms, "scaling_order").unwrap_or_default().split_whitespace() {
                s.scaling_order.push(match w {
                    "measurements" => ScalingStep::Measurements,
                    "manualScale" => ScalingStep::ManualScale,
                    o => {
                        return Err(invalid(
                            ms,
                            format!("<scaling_order> '{o}': expected 'measurements' or 'manualScale'"),
                        ))
                    }
                });
            }
            if let Some(set) = elem(ms, "MeasurementSet") {
                for m in objects(set).filter(|n| n.tag_name().name() == "Measurement") {
                    let mut meas = Measurement {
                        name: m.attribute("name").unwrap_or("").to_string(),
                        apply: boolean(m, "apply", true)?,
                        pairs: Vec::new(),
                        bodies: Vec::new(),
                        origin: format!("{file}:{}", line(m)),
                    };
                    if let Some(ps) = elem(m, "MarkerPairSet") {
                        for p in objects(ps) {
                            let t = child_text(p, "markers").unwrap_or_default();
                            let v: Vec<&str> = t.split_whitespace().collect();
                            if v.len() != 2 {
                                return Err(invalid(p, format!("<markers> '{t}': expected two marker names")));
                            }
                            meas.pairs.push((v[0].to_string(), v[1].to_string()));
                        }
                    }
                    if let Some(bs) = elem(m, "BodyScaleSet") {
                        for b in objects(bs) {
                            let t = child_text(b, "axes").unwrap_or_default();
                            meas.bodies.push(BodyScale {
                                body: b.attribute("name").unwrap_or("").to_string(),
                                axes: parse_axes(&t).ok_or_else(|| {
                                    invalid(b, format!("<axes> '{t}': expected some of X Y Z"))
                                })?,
                            });
                        }
                    }
                    s.measurements.push(meas);
                }
            }
            if let Some(set) = elem(ms, "ScaleSet") {
                for sc in objects(set).filter(|n| n.tag_name().name() == "Scale") {
                    let t = child_text(sc, "scales").unwrap_or_default();
                    let v: Vec<f64> = t.split_whitespace().filter_map(|x| x.parse().ok()).collect();
                    if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
                        return Err(invalid(sc, format!("<scales> '{t}': expected three numbers")));
                    }
                    s.manual.push(ManualScale {
                        body: child_text(sc, "segment").unwrap_or_default(),
                        factors: [v[0], v[1], v[2]],
                        apply: boolean(sc, "apply", true)?,
                    });
                }
            }
            s.marker_file = child_text(ms, "marker_file").and_then(resolve);
            s.time_range = range(ms)?;
            s.preserve_mass_distribution = boolean(ms, "preserve_mass_distribution", false)?;
        } else {
            s.scaler_apply = false;
        }
        if let Some(mp) = elem(tool, "MarkerPlacer") {
            let tasks_xml = elem(mp, "IKTaskSet").map(|t| {
                (
                    format!("<r>{}</r>", &xml[t.range()]),
                    format!("{file} (MarkerPlacer, line {})", line(t)),
                )
            });
            s.placer = Some(PlacerSetup {
                apply: boolean(mp, "apply", true)?,
                marker_file: child_text(mp, "marker_file").and_then(resolve),
                time_range: range(mp)?,
                move_model_markers: boolean(mp, "move_model_markers", true)?,
                tasks_xml,
            });
        }
        Ok(s)
    }
}

/// `"X Y Z"`-style axes (OpenSim `BodyScale/axes`).
pub fn parse_axes(t: &str) -> Option<[bool; 3]> {
    let mut a = [false; 3];
    for w in t.split_whitespace() {
        match w {
            "X" | "x" => a[0] = true,
            "Y" | "y" => a[1] = true,
            "Z" | "z" => a[2] = true,
            _ => return None,
        }
    }
    a.iter().any(|x| *x).then_some(a)
}

/// Replaces the model's markers by those of a `<MarkerSet>` file with the same name and
/// appends the others (OpenSim `Model::updateMarkerSet`). Reads OpenSim 4 markers
/// (`socket_parent_frame`, naming a body) and 3.x ones (`body`).
pub fn update_marker_set(model: &mut OsimModel, path: &Path) -> Result<usize> {
    let file = path.display().to_string();
    let xml = read_file(path)?;
    let doc = Document::parse(&xml).map_err(|e| OsimError::Xml {
        file: file.clone(),
        message: e.to_string(),
    })?;
    let invalid = |n: Node, msg: String| OsimError::at(&doc, &file, n, msg);
    let set = doc
        .descendants()
        .find(|n| n.is_element() && n.tag_name().name() == "MarkerSet")
        .ok_or_else(|| OsimError::Data {
            source_name: file.clone(),
            message: "no <MarkerSet> element".into(),
        })?;
    let mut n = 0;
    for mk in objects(set).filter(|n| n.tag_name().name() == "Marker") {
        let name = mk.attribute("name").unwrap_or("").to_string();
        let frame = child_text(mk, "socket_parent_frame")
            .or_else(|| child_text(mk, "body"))
            .ok_or_else(|| invalid(mk, "neither <socket_parent_frame> nor <body>".into()))?;
        let body_name = frame.rsplit('/').next().unwrap_or("");
        let body = model.body_index(body_name).ok_or_else(|| {
            invalid(
                mk,
                format!("frame '{frame}': the model has no body '{body_name}' (markers on offset frames are not supported)"),
            )
        })?;
        let t = child_text(mk, "location").unwrap_or_default();
        let v: Vec<f64> = t.split_whitespace().filter_map(|x| x.parse().ok()).collect();
        if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
            return Err(invalid(mk, format!("<location> '{t}': expected three numbers (m)")));
        }
        let fixed = match child_text(mk, "fixed").as_deref() {
            None | Some("") | Some("false") | Some("0") => false,
            Some("true") | Some("1") => true,
            Some(o) => return Err(invalid(mk, format!("<fixed> '{o}': expected true or false"))),
        };
        let marker = Marker {
            name: name.clone(),
            body,
            location: Vector3::new(v[0], v[1], v[2]),
            fixed,
        };
        model.markers.retain(|m| m.name != name);
        model.markers.push(marker);
        n += 1;
    }
    Ok(n)
}

/// One measurement's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasurementReport {
    /// Measurement name.
    pub name: String,
    /// Per pair: (marker 1, marker 2, model distance m, mean experimental distance m).
    pub pairs: Vec<(String, String, f64, f64)>,
    /// The factor (NaN: not used).
    pub factor: f64,
}

/// Scale factors per body, with how they were obtained.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleFactors {
    /// `factors[body]` along x, y, z (ground included, always 1).
    pub factors: Vec<Vector3<f64>>,
    /// Measurements in order.
    pub measurements: Vec<MeasurementReport>,
    /// Frames averaged for the measurements: (first index, last index) into the static file.
    pub frames: Option<(usize, usize)>,
    /// What could not be used and why.
    pub warnings: Vec<String>,
}

/// OpenSim `MarkerData::findFrameRange`: the last frame at or before `t0` (else 0) and the
/// first at or after `t1` from there (else the last).
pub fn find_frame_range(time: &[f64], t0: f64, t1: f64) -> (usize, usize) {
    let n = time.len();
    let start = (0..n).rev().find(|&i| time[i] <= t0).unwrap_or(0);
    let end = (start..n).find(|&i| time[i] >= t1).unwrap_or(n.saturating_sub(1));
    (start, end)
}

/// Default pose with couplers satisfied (`q_d = s·f(q_i)`), as OpenSim's assembled default
/// state has them.
pub fn default_pose(model: &OsimModel) -> Vec<f64> {
    let mut q = model.default_q();
    for c in &model.couplers {
        q[c.dependent] = c.eval(q[c.independent]).0;
    }
    q
}

/// Step 2: the scale factors of every body (see the module documentation).
pub fn compute_scale_factors(
    model: &OsimModel,
    setup: &ScaleSetup,
    statics: Option<&MarkerSet>,
) -> Result<ScaleFactors> {
    let nb = model.bodies.len();
    let mut out = ScaleFactors {
        factors: vec![Vector3::new(1.0, 1.0, 1.0); nb],
        measurements: Vec::new(),
        frames: None,
        warnings: Vec::new(),
    };
    if !setup.scaler_apply {
        return Ok(out);
    }
    // OpenSim passes over a body the model does not have (its scale set has no entry to
    // change); so does this, with a warning.
    let body_of = |name: &str, what: &str, warnings: &mut Vec<String>| -> Option<usize> {
        let b = model.body_index(name).filter(|&b| b != 0);
        if b.is_none() {
            warnings.push(format!("{what}: the model '{}' has no body '{name}' (passed over, as OpenSim does)", model.name));
        }
        b
    };
    let mut dynm = Dynamics::new(model);
    let q = default_pose(model);
    let zeros = vec![0.0; q.len()];
    dynm.kinematics(&q, &zeros, &zeros);
    for step in &setup.scaling_order {
        match step {
            ScalingStep::Measurements => {
                let applied: Vec<&Measurement> = setup.measurements.iter().filter(|m| m.apply).collect();
                if applied.is_empty() {
                    continue;
                }
                let st = statics.ok_or_else(|| OsimError::Data {
                    source_name: format!("scale setup '{}'", setup.name),
                    message: "measurements are applied but no static marker file is given".into(),
                })?;
                let [t0, t1] = setup.time_range.ok_or_else(|| OsimError::Data {
                    source_name: format!("scale setup '{}'", setup.name),
                    message: "measurements are applied but no time_range is given".into(),
                })?;
                if st.n_frames() == 0 {
                    return Err(OsimError::Data {
                        source_name: st.source.display().to_string(),
                        message: "the static trial has no frames".into(),
                    });
                }
                let (i0, i1) = find_frame_range(&st.time, t0, t1);
                out.frames = Some((i0, i1));
                for m in applied {
                    let mut rep = MeasurementReport {
                        name: m.name.clone(),
                        pairs: Vec::new(),
                        factor: f64::NAN,
                    };
                    let mut sum = 0.0;
                    let ok = !m.pairs.is_empty();
                    for (a, b) in &m.pairs {
                        // A marker the model or the static trial lacks is an error here
                        // (OpenSim warns and leaves the measurement's bodies unscaled, which
                        // silently gives a wrong model).
                        let ma = model.markers.iter().position(|x| &x.name == a);
                        let mb = model.markers.iter().position(|x| &x.name == b);
                        let (Some(ma), Some(mb)) = (ma, mb) else {
                            return Err(OsimError::Data {
                                source_name: m.origin.clone(),
                                message: format!(
                                    "measurement '{}': marker '{}' is not in the model '{}'{}",
                                    m.name,
                                    if ma.is_none() { a } else { b },
                                    model.name,
                                    setup.marker_set_file.as_ref().map(|f| format!(" nor in the marker set {}", f.display())).unwrap_or_default()
                                ),
                            });
                        };
                        let dm = (dynm.marker_position(ma) - dynm.marker_position(mb)).norm();
                        let (Some(fa), Some(fb)) = (st.index_of(a), st.index_of(b)) else {
                            return Err(OsimError::Data {
                                source_name: m.origin.clone(),
                                message: format!(
                                    "measurement '{}': marker '{}' is not in the static trial {}",
                                    m.name,
                                    if st.index_of(a).is_none() { a } else { b },
                                    st.source.display()
                                ),
                            });
                        };
                        let mut de = 0.0;
                        for f in i0..=i1 {
                            let (pa, pb) = (st.positions[fa][f], st.positions[fb][f]);
                            de += ((pa[0] - pb[0]).powi(2) + (pa[1] - pb[1]).powi(2) + (pa[2] - pb[2]).powi(2)).sqrt();
                        }
                        de /= (i1 - i0 + 1) as f64;
                        if !de.is_finite() {
                            return Err(OsimError::Data {
                                source_name: st.source.display().to_string(),
                                message: format!(
                                    "measurement '{}': marker '{a}' or '{b}' is missing in a frame between frames {} and {} (t = {} … {} s); OpenSim would compute a NaN scale factor",
                                    m.name, st.frame_numbers[i0], st.frame_numbers[i1], st.time[i0], st.time[i1]
                                ),
                            });
                        }
                        if !(dm > 0.0) {
                            return Err(OsimError::Data {
                                source_name: format!("model '{}'", model.name),
                                message: format!("measurement '{}': model markers '{a}' and '{b}' coincide in the default pose", m.name),
                            });
                        }
                        rep.pairs.push((a.clone(), b.clone(), dm, de));
                        sum += de / dm;
                    }
                    if ok {
                        rep.factor = sum / m.pairs.len() as f64;
                        for bs in &m.bodies {
                            let Some(b) = body_of(&bs.body, &format!("measurement '{}'", m.name), &mut out.warnings) else { continue };
                            for k in 0..3 {
                                if bs.axes[k] {
                                    out.factors[b][k] = rep.factor;
                                }
                            }
                        }
                    } else if m.pairs.is_empty() {
                        out.warnings.push(format!("measurement '{}' not used: it has no marker pairs", m.name));
                    }
                    out.measurements.push(rep);
                }
            }
            ScalingStep::ManualScale => {
                for sc in setup.manual.iter().filter(|s| s.apply) {
                    let Some(b) = body_of(&sc.body, "manual scale", &mut out.warnings) else { continue };
                    out.factors[b] = Vector3::new(sc.factors[0], sc.factors[1], sc.factors[2]);
                }
            }
        }
    }
    Ok(out)
}

/// OpenSim `Body::scaleInertialProperties(scaleFactors, scaleMass)` on `(mass, inertia)`.
fn scale_inertia(mass: &mut f64, inertia: &mut Matrix3<f64>, s: &Vector3<f64>, scale_mass: bool) {
    let unscaled = *mass;
    let msf = (s[0] * s[1] * s[2]).abs();
    if scale_mass {
        *mass *= msf;
    }
    let m = *mass;
    let mut i = *inertia;
    let eq = |a: f64, b: f64| {
        // SimTK::isNumericallyEqual: |a − b| ≤ max(|a|, |b|, 1)·SignificantReal (ε^(7/8)).
        let scale = a.abs().max(b.abs()).max(1.0);
        (a - b).abs() <= scale * f64::EPSILON.powf(7.0 / 8.0)
    };
    if m <= f64::EPSILON {
        i.fill(0.0);
    } else if eq(s[0], s[1]) && eq(s[1], s[2]) {
        if scale_mass {
            i *= msf;
        }
        i *= s[0] * s[0];
    } else {
        let axis = if i[(0, 0)] <= i[(1, 1)] {
            if i[(0, 0)] <= i[(2, 2)] {
                0
            } else {
                2
            }
        } else if i[(1, 1)] <= i[(2, 2)] {
            1
        } else {
            2
        };
        let term = 2.0 * i[(axis, axis)] / unscaled;
        let radius = if term < 0.0 { 0.0 } else { term.sqrt() };
        let oa = if axis == 0 { 1 } else { 0 };
        let term = 12.0 * (i[(oa, oa)] - 0.25 * unscaled * radius * radius) / unscaled;
        let mut length = if term < 0.0 { 0.0 } else { term.sqrt() };
        length *= s[axis];
        let (o1, o2) = match axis {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        let rad_sqr = radius * s[o1] * radius * s[o2];
        for k in 0..3 {
            i[(k, k)] = if k == axis {
                0.5 * m * rad_sqr
            } else {
                m * (length * length / 12.0 + 0.25 * rad_sqr)
            };
        }
        for r in 0..3 {
            for c in 0..3 {
                if r != c {
                    i[(r, c)] *= s[r] * s[c];
                    if scale_mass {
                        i[(r, c)] *= msf;
                    }
                }
            }
        }
    }
    *inertia = i;
}

fn mul(v: &Vector3<f64>, s: &Vector3<f64>) -> Vector3<f64> {
    v.component_mul(s)
}

fn multiply(f: &mut Function, k: f64) {
    if let Function::Multiplier { scale, .. } = f {
        *scale *= k;
    } else {
        let inner = std::mem::replace(f, Function::Constant(0.0));
        *f = Function::Multiplier {
            scale: k,
            function: Box::new(inner),
        };
    }
}

/// What [`apply_scale`] changed besides geometry.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ScaleReport {
    /// Per muscle: (name, length before, length after) in the default pose, m.
    pub muscle_lengths: Vec<(String, f64, f64)>,
    /// Total mass before and after, kg.
    pub mass_before: f64,
    /// Total mass after scaling, kg.
    pub mass_after: f64,
    /// What could not be scaled as OpenSim does.
    pub warnings: Vec<String>,
}

fn muscle_lengths(model: &OsimModel) -> Result<Vec<f64>> {
    let q = default_pose(model);
    let zeros = vec![0.0; q.len()];
    let mut d = Dynamics::new(model);
    d.kinematics(&q, &zeros, &zeros);
    let mut g = PathGeometry::new(model);
    g.update(&d, &q, &zeros)?;
    Ok(g.length.clone())
}

/// Step 3: scales `model` in place by `factors[body]` (OpenSim `Model::scale`; see the module
/// documentation). `mass_kg`: the subject's mass (`None`: no final adjustment).
pub fn apply_scale(
    model: &mut OsimModel,
    factors: &[Vector3<f64>],
    preserve_mass_distribution: bool,
    mass_kg: Option<f64>,
) -> Result<ScaleReport> {
    let nb = model.bodies.len();
    if factors.len() != nb {
        return Err(OsimError::Data {
            source_name: format!("model '{}'", model.name),
            message: format!("{} scale factors for {nb} bodies", factors.len()),
        });
    }
    if let Some((b, s)) = factors.iter().enumerate().find(|(_, s)| s.iter().any(|x| !x.is_finite() || *x == 0.0)) {
        return Err(OsimError::Data {
            source_name: format!("model '{}'", model.name),
            message: format!("body '{}': scale factors {:?} (expected finite, non-zero)", model.bodies[b].name, s.as_slice()),
        });
    }
    let mut rep = ScaleReport {
        mass_before: model.total_mass(),
        ..Default::default()
    };
    let before = match muscle_lengths(model) {
        Ok(l) => Some(l),
        Err(e) => {
            if !model.muscles.is_empty() {
                rep.warnings.push(format!(
                    "muscle optimal fibre and tendon slack lengths not scaled (their path lengths cannot be computed: {e})"
                ));
            }
            None
        }
    };
    // Couplers first (they read the joints before the joints change).
    for c in model.couplers.iter_mut() {
        let dep = &model.coordinates[c.dependent];
        if dep.motion_type != MotionType::Translational {
            continue;
        }
        let s = factors[model.joints[dep.joint].parent_body];
        if s[0] != s[1] || s[0] != s[2] {
            return Err(OsimError::Data {
                source_name: format!("model '{}'", model.name),
                message: format!(
                    "CoordinateCouplerConstraint '{}': non-uniform scaling of a translational coupler is not defined (OpenSim refuses it too)",
                    c.name
                ),
            });
        }
        c.scale *= s[0];
    }
    for j in model.joints.iter_mut() {
        let sp = factors[j.parent_body];
        let sc = factors[j.child_body];
        j.parent_frame.p = mul(&j.parent_frame.p, &sp);
        j.child_frame.p = mul(&j.child_frame.p, &sc);
        if j.kind == JointKind::Custom {
            for ax in j.axes[3..].iter_mut() {
                if matches!(ax.function, Function::Linear { slope, intercept } if slope == 1.0 && intercept == 0.0) {
                    continue;
                }
                let k = ax.axis.abs().dot(&sp);
                multiply(&mut ax.function, k);
            }
        }
    }
    for m in model.markers.iter_mut() {
        m.location = mul(&m.location, &factors[m.body]);
    }
    for mu in model.muscles.iter_mut() {
        for p in mu.path.iter_mut() {
            let s = factors[p.body];
            p.frame.p = mul(&p.frame.p, &s);
            p.location = mul(&p.location, &s);
            if let PathPointKind::Moving { xyz } = &mut p.kind {
                for (a, (c, f)) in xyz.iter_mut().enumerate() {
                    if c.is_some() {
                        multiply(f, s[a]);
                    }
                }
            }
        }
    }
    for w in model.wrap_objects.iter_mut() {
        let s = factors[w.body];
        w.pose.p = mul(&w.pose.p, &s);
        let r = w.pose.r;
        let l = |k: usize| mul(&r.column(k).into_owned(), &s).norm();
        match &mut w.shape {
            WrapShape::Cylinder { radius, length } => {
                *radius *= (l(0) + l(1)) * 0.5;
                *length *= l(2);
            }
            WrapShape::Sphere { radius } => *radius *= s.sum() / 3.0,
            // each semi-axis by the scaled length of its own axis in the body (OpenSim's
            // WrapEllipsoid::extendScale, as WrapCylinder's radius and length above)
            WrapShape::Ellipsoid { dims } => {
                for (k, d) in dims.iter_mut().enumerate() {
                    *d *= l(k);
                }
            }
            WrapShape::Unsupported { kind } => rep.warnings.push(format!(
                "<{kind}> '{}': not scaled (this wrap object is not modelled)",
                w.name
            )),
        }
    }
    for (b, body) in model.bodies.iter_mut().enumerate().skip(1) {
        let s = factors[b];
        body.com = mul(&body.com, &s);
        scale_inertia(&mut body.mass, &mut body.inertia, &s, !preserve_mass_distribution);
    }
    if let Some(target) = mass_kg.filter(|m| *m > 0.0) {
        let total = model.total_mass();
        if total > 0.0 {
            let k = target / total;
            for body in model.bodies.iter_mut().skip(1) {
                body.mass *= k;
                body.inertia *= k;
            }
        }
    }
    rep.mass_after = model.total_mass();
    if let Some(before) = before {
        match muscle_lengths(model) {
            Ok(after) => {
                for (k, mu) in model.muscles.iter_mut().enumerate() {
                    if before[k] > 0.0 {
                        let r = after[k] / before[k];
                        mu.optimal_fiber_length *= r;
                        mu.tendon_slack_length *= r;
                    }
                    rep.muscle_lengths.push((mu.name.clone(), before[k], after[k]));
                }
            }
            Err(e) => rep.warnings.push(format!(
                "muscle optimal fibre and tendon slack lengths not scaled (scaled path lengths cannot be computed: {e})"
            )),
        }
    }
    Ok(rep)
}

/// Outcome of [`place_markers`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlacementReport {
    /// Static pose, rad or m, indexed like the model's coordinates.
    pub q: Vec<f64>,
    /// Time the pose is stamped with (start of the range), s.
    pub time: f64,
    /// Weighted RMS marker error of the pose, m.
    pub rms_error: f64,
    /// Largest marker error, m, and the marker.
    pub max_error: (f64, String),
    /// Markers moved to the experimental locations.
    pub moved: Vec<String>,
    /// Model markers deleted because the static file does not have them.
    pub deleted: Vec<String>,
    /// Markers used by the IK.
    pub markers_used: Vec<String>,
    /// Solver iterations of the pose.
    pub iterations: usize,
    /// Notes (markers not moved and why, tasks skipped).
    pub warnings: Vec<String>,
}

/// The two averages of the static trial that OpenSim's `MarkerPlacer` uses over
/// `time_range` (clipped to the data): the IK target (`TimeSeriesTable::averageRow`: rows with
/// `t0 ≤ t ≤ t1`, a marker missing in any of them is NaN) as a one-frame [`MarkerSet`] stamped
/// `t0`, and the marker-moving target (`MarkerData::averageFrames` over
/// [`find_frame_range`]'s frames, missing samples skipped) with the frame indices it spans.
pub fn static_targets(statics: &MarkerSet, time_range: [f64; 2]) -> Result<(MarkerSet, Vec<[f64; 3]>, (usize, usize))> {
    let src = statics.source.display().to_string();
    let n = statics.n_frames();
    if n == 0 {
        return Err(OsimError::Data {
            source_name: src,
            message: "the static trial has no frames".into(),
        });
    }
    let (t_first, t_last) = (statics.time[0], statics.time[n - 1]);
    let t0 = time_range[0].max(t_first);
    let t1 = time_range[1].min(t_last);
    let rows: Vec<usize> = (0..n).filter(|&i| statics.time[i] >= t0 && statics.time[i] <= t1).collect();
    if rows.is_empty() {
        return Err(OsimError::Data {
            source_name: src,
            message: format!(
                "no frame of the static trial lies in the marker-placement time range {} … {} s (the file spans {t_first} … {t_last} s)",
                time_range[0], time_range[1]
            ),
        });
    }
    let avg = |fs: &[usize], skip_nan: bool| -> Vec<[f64; 3]> {
        statics
            .positions
            .iter()
            .map(|p| {
                let mut s = [0.0; 3];
                let mut k = 0usize;
                for &f in fs {
                    let v = p[f];
                    if skip_nan && v.iter().any(|x| !x.is_finite()) {
                        continue;
                    }
                    for a in 0..3 {
                        s[a] += v[a];
                    }
                    k += 1;
                }
                if k == 0 {
                    [f64::NAN; 3]
                } else {
                    [s[0] / k as f64, s[1] / k as f64, s[2] / k as f64]
                }
            })
            .collect()
    };
    let ik_target = avg(&rows, false);
    let (a0, a1) = find_frame_range(&statics.time, t0, t1);
    let frames: Vec<usize> = (a0..=a1).collect();
    let one = MarkerSet {
        source: statics.source.clone(),
        rate_hz: statics.rate_hz,
        frame_numbers: vec![statics.frame_numbers[rows[0]]],
        time: vec![t0],
        labels: statics.labels.clone(),
        positions: ik_target.iter().map(|p| vec![*p]).collect(),
        file_units: statics.file_units.clone(),
    };
    Ok((one, avg(&frames, true), (a0, a1)))
}

/// Moves every model marker that is not `fixed` to `target[label]` (ground, m) expressed in
/// its body at pose `q` (OpenSim `MarkerPlacer::moveModelMarkersToPose`). Returns the markers
/// moved and a note for each marker left where it was because its target is missing.
pub fn move_markers(model: &mut OsimModel, labels: &[String], target: &[[f64; 3]], q: &[f64]) -> (Vec<String>, Vec<String>) {
    let zeros = vec![0.0; q.len()];
    let mut d = Dynamics::new(model);
    d.kinematics(q, &zeros, &zeros);
    let poses: Vec<(Matrix3<f64>, Vector3<f64>)> = d.bodies.iter().map(|b| (b.r, b.p)).collect();
    let (mut moved, mut notes) = (Vec::new(), Vec::new());
    for m in model.markers.iter_mut() {
        if m.fixed {
            continue;
        }
        let Some(fi) = labels.iter().position(|l| l == &m.name) else { continue };
        let g = target[fi];
        if g.iter().any(|x| !x.is_finite()) {
            notes.push(format!("marker '{}' not moved: missing in every averaged frame of the static trial", m.name));
            continue;
        }
        let (r, p) = poses[m.body];
        m.location = r.transpose() * (Vector3::new(g[0], g[1], g[2]) - p);
        moved.push(m.name.clone());
    }
    (moved, notes)
}

/// Step 4: marker placement on the static trial (see the module documentation).
pub fn place_markers(
    model: &mut OsimModel,
    statics: &MarkerSet,
    tasks: &IkTasks,
    time_range: [f64; 2],
    move_model_markers: bool,
) -> Result<PlacementReport> {
    let (one, move_target, _) = static_targets(statics, time_range)?;
    // Delete model markers absent from the static file.
    let mut deleted = Vec::new();
    model.markers.retain(|m| {
        let keep = statics.index_of(&m.name).is_some();
        if !keep {
            deleted.push(m.name.clone());
        }
        keep
    });
    let ik = run_ik(
        model,
        &one,
        tasks,
        &IkOptions {
            time_range: None,
            times_from_rate: false,
            // One frame from the default pose: allow the long way there.
            max_iterations: 20_000,
            ..Default::default()
        },
    )?;
    let q: Vec<f64> = ik.q.iter().map(|c| c[0]).collect();
    let mut rep = PlacementReport {
        q: q.clone(),
        time: one.time[0],
        rms_error: ik.rms_error[0],
        max_error: ik.max_error[0].clone(),
        moved: Vec::new(),
        deleted,
        markers_used: ik.markers_used.clone(),
        iterations: ik.iterations[0],
        warnings: ik.skipped.clone(),
    };
    if move_model_markers {
        let (moved, notes) = move_markers(model, &statics.labels, &move_target, &q);
        rep.moved = moved;
        rep.warnings.extend(notes);
    }
    Ok(rep)
}

/// Everything [`scale_model`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleResult {
    /// Scale factors (per body).
    pub factors: ScaleFactors,
    /// Mass and muscle changes.
    pub report: ScaleReport,
    /// Marker placement (if the setup places markers).
    pub placement: Option<PlacementReport>,
    /// Markers replaced or added from the marker set file.
    pub markers_from_set: usize,
}

impl ScaleResult {
    /// Every warning of the steps, in order.
    pub fn warnings(&self) -> Vec<String> {
        let mut v = self.factors.warnings.clone();
        v.extend(self.report.warnings.iter().cloned());
        if let Some(p) = &self.placement {
            v.extend(p.warnings.iter().cloned());
        }
        v
    }
}

/// Runs the whole tool on `model` (the generic model, changed in place): marker set, scale
/// factors, scaling, marker placement. `statics`: the scaler's static trial (read by the
/// caller); the placer reads its own file if it names a different one.
pub fn scale_model(model: &mut OsimModel, setup: &ScaleSetup, statics: Option<&MarkerSet>) -> Result<ScaleResult> {
    let markers_from_set = match &setup.marker_set_file {
        Some(p) => update_marker_set(model, p)?,
        None => 0,
    };
    let factors = compute_scale_factors(model, setup, statics)?;
    let report = if setup.scaler_apply {
        apply_scale(model, &factors.factors, setup.preserve_mass_distribution, setup.mass_kg)?
    } else {
        ScaleReport {
            mass_before: model.total_mass(),
            mass_after: model.total_mass(),
            ..Default::default()
        }
    };
    let mut placement = None;
    if let Some(pl) = setup.placer.as_ref().filter(|p| p.apply) {
        let own;
        let st: &MarkerSet = match (&pl.marker_file, &setup.marker_file) {
            (Some(f), s) if s.as_ref() != Some(f) || statics.is_none() => {
                own = myodyn_mocap::trc::read(f)?;
                &own
            }
            _ => statics.ok_or_else(|| OsimError::Data {
                source_name: format!("scale setup '{}'", setup.name),
                message: "marker placement needs a static marker file".into(),
            })?,
        };
        let range = pl.time_range.or(setup.time_range).ok_or_else(|| OsimError::Data {
            source_name: format!("scale setup '{}'", setup.name),
            message: "marker placement needs a time_range".into(),
        })?;
        let tasks = match &pl.tasks_xml {
            Some((xml, file)) => {
                let mut t = IkTasks::from_str_named(xml, file, model)?;
                t.time_range = None;
                if t.markers.is_empty() {
                    IkTasks { markers: IkTasks::all_markers(model).markers, ..t }
                } else {
                    t
                }
            }
            None => IkTasks::all_markers(model),
        };
        placement = Some(place_markers(model, st, &tasks, range, pl.move_model_markers)?);
    }
    Ok(ScaleResult {
        factors,
        report,
        placement,
        markers_from_set,
    })
}
