//! Muscle path geometry, Static Optimization and JointReaction, OpenSim style.
//!
//! # Muscle paths
//! A path is the polyline through its *active* points: fixed `PathPoint`s, `ConditionalPathPoint`s
//! whose coordinate lies inside their range, and `MovingPathPoint`s whose location components are
//! functions of coordinates. Length `L = Σ_i ‖p_{i+1} − p_i‖` (m). The moment arm about
//! coordinate `c` is `r_c = −∂L/∂q_c` (m, or dimensionless for a translational coordinate),
//! computed analytically as the generalized force of a unit tension:
//! `r_c = Σ_p f_pᵀ ∂p/∂q_c`, `f_p = u_p − u_{p−1}` (unit vectors of the segments leaving and
//! entering point `p`), with `∂p/∂q_c = ω_c × (p − o_j) + v_c` over the joints between ground and
//! the point's body, plus the rotated derivative of a moving point's local location. The
//! lengthening speed is `L̇ = −Σ_c r_c q̇_c` (m/s).
//!
//! # Muscle capacity (rigid tendon, as OpenSim's `calcInextensibleTendonActiveFiberForce`)
//! Fibre length from the constant-height pennation model `l_M = √(h² + (L − l_TS)²)`,
//! `h = l_opt sin α_opt`, `cos α = (L − l_TS)/l_M`; fibre velocity `v_M = L̇ cos α`. The force at
//! full activation along the tendon is `F₀ = F_max f_L(l_M/l_opt) f_V(v_M/(l_opt v_max)) cos α'`
//! (passive fibre force excluded, as in OpenSim's Static Optimization).
//! * `Millard2012EquilibriumMuscle`: `f_L`, `f_V` are OpenSim's own curves built from the
//!   muscle's parameters ([`crate::curves`]), the minimum fibre length is OpenSim's
//!   (`h / sin α_max`, `α_max` = `maximum_pennation_angle`, default acos 0.1), and `α'` is the
//!   angle OpenSim's `calcActiveFiberForceAlongTendon` uses: that of the *normalised* fibre
//!   length, `asin(h / l̃_M)` (so `cos α' ≈ 1`); see [`MillardMuscle::rigid_tendon_capacity`].
//! * `Thelen2003Muscle`: Thelen (2003, J. Biomech. Eng. 125:70) `f_L = exp(−(l̃ − 1)²/γ)`
//!   (`KshapeActive` γ, default 0.45) and the force–velocity relation at full activation,
//!   `f_V = (1 + ṽ)/(1 − ṽ/A_f)` shortening, `(1 + k F_len ṽ)/(1 + k ṽ)`, `k = (2 + 2/A_f)/(F_len − 1)`,
//!   lengthening (`Af` 0.25, `Flen` 1.4 defaults), `α' = α`. (Not checked against OpenSim's
//!   Thelen2003Muscle, whose Static Optimization capacity depends on its fibre-length state.)
//!
//! # Static Optimization (OpenSim `StaticOptimization`, Anderson & Pandy 2001)
//! Per frame: minimise `Σ_j |x_j|^p` over muscle activations and actuator controls subject to
//! `Σ_j A_cj x_j = τ_c` for every coordinate, where `τ` is the inverse-dynamics generalized
//! force (external loads and gravity included), `A_cj = r_cj F₀_j` for muscles and the
//! generalized force of a unit control times `optimal_force` for actuators; bounds
//! `[min_control, max_control]` (muscles: `minimum_activation`, default 0.01, to 1). Solved by
//! myodyn-muscle's dual Newton method ([`myodyn_muscle::Workspace::solve_power`]); actuators with
//! negative lower bounds are split into a positive and a negative part (same cost `|x|^p`).
//! Muscle force = `x_j F₀_j` (N), actuator force = `x_j · optimal_force` (N or N·m).
//!
//! # JointReaction
//! With the solved muscle tensions applied at their path points (and point / torque actuators
//! as loads), the recursive Newton–Euler pass gives the wrench each joint transmits to its
//! child body at the child joint frame's origin, in ground ("on child, in ground"); coordinate
//! (reserve) actuators act through the joint, so their generalized force is part of it.

use crate::dynamics::{AppliedLoad, Dynamics};
use crate::error::{OsimError, Result};
use crate::id::IdResult;
use crate::loads::ExternalLoads;
use crate::curves::MillardMuscle;
use crate::model::{child_text, read_file, Muscle, MuscleKind, OsimModel, PathPointKind, Warning};
use crate::wrap::{apply_wraps, on_surface, path_length, BodyPoses, EntryKind, PathEntry};
use myodyn_muscle::{Outcome, Problem, SharingOptions, Workspace};
use nalgebra::Vector3;
use roxmltree::Document;
use std::path::Path;

/// What an actuator of an OpenSim actuator set acts on.
#[derive(Debug, Clone, PartialEq)]
pub enum ActuatorKind {
    /// `PointActuator`: force `control · optimal_force · direction` at `point` on `body`.
    Point {
        /// Body index.
        body: usize,
        /// Point (body frame, or ground if `point_is_global`), m.
        point: Vector3<f64>,
        /// Point given in ground.
        point_is_global: bool,
        /// Unit direction (body frame, or ground if `force_is_global`).
        direction: Vector3<f64>,
        /// Direction given in ground.
        force_is_global: bool,
    },
    /// `TorqueActuator`: torque on `body_a` about `axis`, opposite on `body_b`.
    Torque {
        /// Body A index.
        body_a: usize,
        /// Body B index.
        body_b: usize,
        /// Unit axis (ground if `torque_is_global`, else body A).
        axis: Vector3<f64>,
        /// Axis given in ground.
        torque_is_global: bool,
    },
    /// `CoordinateActuator`: generalized force on one coordinate.
    Coordinate {
        /// Coordinate index.
        coordinate: usize,
    },
}

/// One actuator (reserve or residual).
#[derive(Debug, Clone, PartialEq)]
pub struct Actuator {
    /// Name.
    pub name: String,
    /// Kind.
    pub kind: ActuatorKind,
    /// `optimal_force` (N or N·m per unit control).
    pub optimal_force: f64,
    /// Control bounds (may be infinite).
    pub control_range: [f64; 2],
}

/// An OpenSim actuator `ForceSet` (e.g. `gait10dof_Reserve_Actuators.xml`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ActuatorSet {
    /// Enabled actuators in file order.
    pub actuators: Vec<Actuator>,
    /// Elements skipped because the model's ForceSet already has one of that name (OpenSim's
    /// `ForceSet::append`, which AnalyzeTool uses for `force_set_files`, skips them silently,
    /// keeping the model's; e.g. Rajagopal's `elbow_flex_r` in `rra_actuators.xml`).
    pub warnings: Vec<Warning>,
}

impl ActuatorSet {
    /// Reads a ForceSet file of `PointActuator`, `TorqueActuator` and `CoordinateActuator`
    /// elements bound to `model`; any other element is an error naming it and its line.
    ///
    /// Read as OpenSim 4.6 reads it: a property missing from an element takes the value of
    /// the `<defaults>` entry of the same type; files older than document version 10905
    /// (e.g. `<ActuatorSet>` files without `<OpenSimDocument>`) are converted like OpenSim's
    /// `updateFromXMLNode`: `<Force>` → PointActuator (`body_B` → body, `point_B` → point,
    /// direction = −`direction_A`, `force_is_global` = true), `<Torque>` → TorqueActuator
    /// (`body_B` → bodyA, `body_A` → bodyB, axis = −`direction_A`), `<GeneralizedForce>` →
    /// CoordinateActuator; their `min_force`/`max_force` are not control bounds (controls
    /// stay unbounded, as OpenSim reads them). Control bounds accept `Inf`, `infinity`.
    /// A `PointActuator` without `force_is_global` (in the element or its `<defaults>`) acts in
    /// ground, as OpenSim 4.6's AnalyzeTool applies it (measured; its property default says body).
    pub fn from_file(path: impl AsRef<Path>, model: &OsimModel) -> Result<Self> {
        let path = path.as_ref();
        Self::from_str_named(&read_file(path)?, &path.display().to_string(), model)
    }

    /// Parses actuator-set XML; `file` names it in messages.
    pub fn from_str_named(xml: &str, file: &str, model: &OsimModel) -> Result<Self> {
        let doc = Document::parse(xml).map_err(|e| OsimError::Xml {
            file: file.into(),
            message: e.to_string(),
        })?;
        let line = |n: roxmltree::Node| doc.text_pos_at(n.range().start).row;
        let invalid = |n: roxmltree::Node, msg: String| OsimError::at(&doc, file, n, msg);
        let root = doc.root_element();
        let version: u32 = if root.tag_name().name() == "OpenSimDocument" {
            root.attribute("Version").and_then(|v| v.parse().ok()).unwrap_or(0)
        } else {
            0
        };
        let old = version < 10905;
        let new_tag = |t: &str| -> String {
            match t {
                "Force" if old => "PointActuator".into(),
                "Torque" if old => "TorqueActuator".into(),
                "GeneralizedForce" => "CoordinateActuator".into(),
                t => t.into(),
            }
        };
        // Old property name → new, per (new) type.
        let renamed = |ty: &str, tag: &str| -> String {
            if !old {
                return tag.into();
            }
            match (ty, tag) {
                ("PointActuator", "body") => "body_B".into(),
                ("PointActuator", "point") => "point_B".into(),
                ("PointActuator", "direction") => "direction_A".into(),
                ("TorqueActuator", "bodyA") => "body_B".into(),
                ("TorqueActuator", "bodyB") => "body_A".into(),
                ("TorqueActuator", "axis") => "direction_A".into(),
                _ => tag.into(),
            }
        };
        let set = doc
            .descendants()
            .find(|n| n.is_element() && child_elem(*n, "objects").is_some())
            .ok_or_else(|| OsimError::Data {
                source_name: file.into(),
                message: "no <objects> element (expected an OpenSim ForceSet)".into(),
            })?;
        let defaults: Vec<(String, roxmltree::Node)> = child_elem(set, "defaults")
            .map(|d| {
                d.children()
                    .filter(|c| c.is_element())
                    .map(|c| (new_tag(c.tag_name().name()), c))
                    .collect()
            })
            .unwrap_or_default();
        // Text of property `tag` of element `n` (new name), else of its type's default.
        let get = |n: roxmltree::Node, tag: &str| -> Option<String> {
            let ty = new_tag(n.tag_name().name());
            let key = renamed(&ty, tag);
            child_text(n, &key).or_else(|| {
                defaults
                    .iter()
                    .find(|(t, _)| *t == ty)
                    .and_then(|(_, d)| child_text(*d, &key))
            })
        };
        let number = |n: roxmltree::Node, tag: &str, default: f64| -> Result<f64> {
            match get(n, tag) {
                None => Ok(default),
                Some(t) => crate::model::parse_control_value(&t)
                    .ok_or_else(|| invalid(n, format!("<{tag}> '{t}' is not a number"))),
            }
        };
        let vec3 = |n: roxmltree::Node, tag: &str, default: [f64; 3]| -> Result<Vector3<f64>> {
            match get(n, tag) {
                None => Ok(Vector3::from(default)),
                Some(t) => {
                    let v: Vec<f64> = t
                        .split_whitespace()
                        .filter_map(|s| s.parse().ok())
                        .collect();
                    if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
                        return Err(invalid(n, format!("<{tag}> '{t}': expected 3 numbers")));
                    }
                    Ok(Vector3::new(v[0], v[1], v[2]))
                }
            }
        };
        let boolean = |n: roxmltree::Node, tag: &str, default: bool| -> Result<bool> {
            match get(n, tag).as_deref() {
                None => Ok(default),
                Some("true") | Some("1") => Ok(true),
                Some("false") | Some("0") => Ok(false),
                Some(o) => Err(invalid(n, format!("<{tag}> '{o}': expected true or false"))),
            }
        };
        let body = |n: roxmltree::Node, tag: &str| -> Result<usize> {
            let b = get(n, tag).unwrap_or_default();
            let last = b.trim_end_matches('/').rsplit('/').next().unwrap_or("");
            model
                .body_index(last)
                .ok_or_else(|| invalid(n, format!("<{tag}> '{b}': the model has no such body")))
        };
        let objects = child_elem(set, "objects").expect("found above");
        let mut actuators = Vec::new();
        let mut warnings = Vec::new();
        for a in objects.children().filter(|c| c.is_element()) {
            let tag_owned = new_tag(a.tag_name().name());
            let tag = tag_owned.as_str();
            let name = a.attribute("name").unwrap_or("").to_string();
            if model.force_names.contains(&name) {
                warnings.push(Warning {
                    line: line(a),
                    element: a.tag_name().name().into(),
                    name,
                    message: format!(
                        "the model already has a force named so (OpenSim keeps the model's and \
                         skips this one); ignored ({file})"
                    ),
                });
                continue;
            }
            let disabled = boolean(a, "isDisabled", false)? || !boolean(a, "appliesForce", true)?;
            let kind =
                match tag {
                    "PointActuator" => {
                        let d = vec3(a, "direction", [1.0, 0.0, 0.0])?;
                        if d.norm() < 1e-12 {
                            return Err(invalid(a, "zero direction".into()));
                        }
                        ActuatorKind::Point {
                            body: body(a, "body")?,
                            point: vec3(a, "point", [0.0; 3])?,
                            point_is_global: boolean(a, "point_is_global", false)?,
                            direction: if old { -d / d.norm() } else { d / d.norm() },
                            // Absent `force_is_global` (element and `<defaults>`): OpenSim 4.6 SO and JointReaction apply
                            // the direction in ground (measured with AnalyzeTool on Rajagopal's rra_actuators.xml:
                            // its pelvis FX..FZ match ground directions to 1e-3 N, body ones 2 N off; with
                            // `<force_is_global>false</force_is_global>` written out, body directions to 1e-3 N).
                            force_is_global: old || boolean(a, "force_is_global", true)?,
                        }
                    }
                    "TorqueActuator" => {
                        let ax = vec3(a, "axis", [0.0, 0.0, 1.0])?;
                        if ax.norm() < 1e-12 {
                            return Err(invalid(a, "zero axis".into()));
                        }
                        ActuatorKind::Torque {
                            body_a: body(a, "bodyA")?,
                            body_b: body(a, "bodyB")?,
                            axis: if old { -ax / ax.norm() } else { ax / ax.norm() },
                            torque_is_global: boolean(a, "torque_is_global", true)?,
                        }
                    }
                    "CoordinateActuator" => {
                        let c = get(a, "coordinate").unwrap_or_default();
                        ActuatorKind::Coordinate {
                            coordinate: model.coordinate_index(&c).ok_or_else(|| {
                                invalid(
                                    a,
                                    format!("<coordinate> '{c}': the model has no such coordinate"),
                                )
                            })?,
                        }
                    }
                    other => return Err(OsimError::Unsupported {
                        file: file.into(),
                        line: line(a),
                        element: other.into(),
                        name,
                        message:
                            "supported actuators: PointActuator, TorqueActuator, CoordinateActuator"
                                .into(),
                    }),
                };
            if disabled {
                continue;
            }
            let optimal_force = number(a, "optimal_force", 1.0)?;
            if !(optimal_force > 0.0 && optimal_force.is_finite()) {
                return Err(invalid(
                    a,
                    format!("optimal_force {optimal_force}: expected > 0"),
                ));
            }
            let lo = number(a, "min_control", f64::NEG_INFINITY)?;
            let hi = number(a, "max_control", f64::INFINITY)?;
            if !(lo <= hi) {
                return Err(invalid(a, format!("min_control {lo} > max_control {hi}")));
            }
            actuators.push(Actuator {
                name,
                kind,
                optimal_force,
                control_range: [lo, hi],
            });
        }
        Ok(ActuatorSet { actuators, warnings })
    }
}

/// Thelen 2003 active force–length and force–velocity multipliers at full activation for
/// normalised fibre length `l` and velocity `v` (units of `v_max`, negative shortening), as
/// OpenSim's `Thelen2003Muscle` (`calcfal`, and `calcfvInv` at activation 1: the inverse of its
/// force–velocity relation, extended linearly below zero force and above
/// `fv_linear_extrap_threshold`·`Flen`, clamped at 0).
fn thelen_multipliers(muscle: &Muscle, l: f64, v: f64) -> (f64, f64) {
    let p = |k: &str, d: f64| muscle.params.get(k).copied().unwrap_or(d);
    let (gamma, af, flen, thr) = (p("KshapeActive", 0.45), p("Af", 0.25), p("Flen", 1.4), p("fv_linear_extrap_threshold", 0.95));
    let fl = (-(l - 1.0) * (l - 1.0) / gamma).exp();
    // v(f) at activation 1 (f = force / (F_max f_L)): concentric (f <= 1) v = (f − 1)/(1 + f/A_f),
    // eccentric v = (f − 1)(F_len − 1)/((2 + 2/A_f)(F_len − f)).
    let k = (2.0 + 2.0 / af) / (flen - 1.0);
    let fv = if v <= 0.0 {
        // Below f = 0 OpenSim extends v linearly with the slope at f = 0: the clamp gives 0.
        ((1.0 + v) / (1.0 - v / af)).max(0.0)
    } else {
        let f = (1.0 + k * flen * v) / (1.0 + k * v);
        let f0 = thr * flen;
        if f < f0 {
            f
        } else {
            let b = k * (flen - f0);
            let v0 = (f0 - 1.0) / b;
            let dvdf = 1.0 / b + (f0 - 1.0) * k / (b * b);
            f0 + (v - v0) / dvdf
        }
    };
    (fl, fv)
}

/// A muscle's force model for Static Optimization, built once from its parameters.
#[derive(Debug, Clone, PartialEq)]
pub enum MuscleModel {
    /// `Millard2012EquilibriumMuscle`: OpenSim's own curves ([`MillardMuscle`]).
    Millard(Box<MillardMuscle>),
    /// `Thelen2003Muscle`: Thelen's closed forms (see the module documentation).
    Thelen(Box<Muscle>),
}

impl MuscleModel {
    /// Builds the model of `muscle`; errors name the muscle when its curve parameters are
    /// outside OpenSim's ranges.
    pub fn new(muscle: &Muscle) -> Result<Self> {
        Ok(match muscle.kind {
            MuscleKind::Millard2012Equilibrium => MuscleModel::Millard(Box::new(MillardMuscle::new(muscle)?)),
            MuscleKind::Thelen2003 => MuscleModel::Thelen(Box::new(muscle.clone())),
        })
    }

    /// Active force–length and force–velocity multipliers at normalised fibre length `l` and
    /// velocity `v` (units of `v_max`, negative shortening).
    pub fn active_multipliers(&self, l: f64, v: f64) -> (f64, f64) {
        match self {
            MuscleModel::Millard(m) => (m.curves.active_force_length.value(l), m.curves.force_velocity.value(v)),
            MuscleModel::Thelen(m) => thelen_multipliers(m, l, v),
        }
    }

    /// Rigid-tendon state `(F₀, l̃_M, ṽ_M, cos α)` for muscle–tendon length `l_mt` (m) and
    /// lengthening speed `v_mt` (m/s); `F₀` (N) is the active force along the tendon at full
    /// activation that OpenSim's Static Optimization multiplies the activation by.
    pub fn rigid_tendon_capacity(&self, l_mt: f64, v_mt: f64) -> (f64, f64, f64, f64) {
        match self {
            MuscleModel::Millard(m) => m.rigid_tendon_capacity(l_mt, v_mt),
            MuscleModel::Thelen(muscle) => {
                // OpenSim's fixed-width pennation model: minimum fibre length h / sin α_max.
                let lopt = muscle.optimal_fiber_length;
                let alpha_opt = muscle.pennation_angle_at_optimal;
                let alpha_max = muscle.params.get("maximum_pennation_angle").copied().unwrap_or(0.1f64.acos());
                let h = lopt * alpha_opt.sin();
                let l_min = if alpha_max > f64::EPSILON.powf(0.875) { h / alpha_max.sin() } else { 0.01 * lopt };
                let along = l_mt - muscle.tendon_slack_length;
                let lm = if along >= l_min * alpha_max.cos() { (h * h + along * along).sqrt() } else { l_min };
                let phi = if alpha_opt > f64::EPSILON {
                    if lm > l_min && h / lm < alpha_max.sin() { (h / lm).asin() } else { alpha_max }
                } else {
                    0.0
                };
                let cos_a = phi.cos();
                let vm = v_mt * cos_a;
                let ln = lm / lopt;
                let vn = vm / (lopt * muscle.max_contraction_velocity);
                if lm <= l_min {
                    return (0.0, ln, vn, cos_a);
                }
                let (fl, fv) = thelen_multipliers(muscle, ln, vn);
                (muscle.max_isometric_force * fl * fv * cos_a, ln, vn, cos_a)
            }
        }
    }
}

fn child_elem<'a, 'i>(n: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
    n.children().find(|c| c.is_element() && c.tag_name().name() == tag)
}

/// [`MuscleModel::active_multipliers`] of `muscle` (builds its curves: not for per-frame use).
pub fn active_multipliers(muscle: &Muscle, l: f64, v: f64) -> Result<(f64, f64)> {
    Ok(MuscleModel::new(muscle)?.active_multipliers(l, v))
}

/// [`MuscleModel::rigid_tendon_capacity`] of `muscle` (builds its curves: not for per-frame use).
pub fn rigid_tendon_capacity(muscle: &Muscle, l_mt: f64, v_mt: f64) -> Result<(f64, f64, f64, f64)> {
    Ok(MuscleModel::new(muscle)?.rigid_tendon_capacity(l_mt, v_mt))
}

/// Per-muscle path geometry workspace (no allocation per evaluation).
#[derive(Debug, Clone)]
pub struct PathGeometry {
    chains: Vec<Vec<usize>>,
    path: Vec<PathEntry>,
    frozen: Vec<[Option<Vector3<f64>>; 2]>,
    /// Muscle–tendon lengths, m.
    pub length: Vec<f64>,
    /// Lengthening speeds, m/s.
    pub speed: Vec<f64>,
    /// `moment_arm[muscle][coordinate]` (m; −∂L/∂q).
    pub moment_arm: Vec<Vec<f64>>,
    /// Per coordinate: the lengthening speed's coefficient (scratch of [`PathGeometry::update`]).
    speed_arm: Vec<f64>,
    /// Each muscle's current path as the last [`PathGeometry::update`] found it (for
    /// [`PathGeometry::push_loads_of_update`]: the reactions reuse the wrapping just computed).
    paths: Vec<Vec<PathEntry>>,
}

/// Body poses of a [`Dynamics`] after [`Dynamics::kinematics`], for the wrapping code.
struct Poses<'a>(&'a Dynamics<'a>);

impl BodyPoses for Poses<'_> {
    fn pose(&self, body: usize) -> (nalgebra::Matrix3<f64>, Vector3<f64>) {
        let b = &self.0.bodies[body];
        (b.r, b.p)
    }
}

impl PathGeometry {
    /// Workspace for the model's muscles.
    pub fn new(model: &OsimModel) -> Self {
        let mut inboard = vec![usize::MAX; model.bodies.len()];
        for (j, jt) in model.joints.iter().enumerate() {
            inboard[jt.child_body] = j;
        }
        let chains = (0..model.bodies.len())
            .map(|mut b| {
                let mut v = Vec::new();
                while b != 0 {
                    let j = inboard[b];
                    v.push(j);
                    b = model.joints[j].parent_body;
                }
                v
            })
            .collect();
        PathGeometry {
            chains,
            path: Vec::with_capacity(Self::max_points(model)),
            frozen: Vec::with_capacity(model.muscles.iter().map(|m| m.wraps.len()).max().unwrap_or(0)),
            length: vec![0.0; model.muscles.len()],
            speed: vec![0.0; model.muscles.len()],
            moment_arm: vec![vec![0.0; model.coordinates.len()]; model.muscles.len()],
            speed_arm: vec![0.0; model.coordinates.len()],
            paths: vec![Vec::with_capacity(Self::max_points(model)); model.muscles.len()],
        }
    }

    /// Most points a muscle's current path can have (path points plus two per wrap): the room
    /// [`PathGeometry::push_loads`] needs per muscle.
    pub fn max_points(model: &OsimModel) -> usize {
        model.muscles.iter().map(|m| m.path.len() + 2 * m.wraps.len()).max().unwrap_or(0)
    }

    /// (pose in `d`, q) => current path of muscle `m` in `self.path`: its active points, then
    /// the wrap objects' tangent points (OpenSim's `GeometryPath::computePath`).
    fn current_path(&mut self, d: &Dynamics, m: usize, q: &[f64]) -> Result<()> {
        let model = d.model();
        let mus = &model.muscles[m];
        self.path.clear();
        for (i, p) in mus.path.iter().enumerate() {
            let local = match &p.kind {
                PathPointKind::Fixed => p.location,
                PathPointKind::Conditional { coordinate, range } => {
                    let v = q[*coordinate];
                    if v < range[0] || v > range[1] {
                        continue;
                    }
                    p.location
                }
                PathPointKind::Moving { xyz } => {
                    let mut l = Vector3::zeros();
                    for a in 0..3 {
                        let (c, f) = &xyz[a];
                        l[a] = match c {
                            Some(c) => f.value(q[*c]),
                            None => f.value(0.0),
                        };
                    }
                    l
                }
            };
            let pos = d.bodies[p.body].point(&p.frame.apply(&local));
            self.path.push(PathEntry {
                pos,
                gpos: pos,
                body: p.body,
                kind: EntryKind::Point(i),
            });
        }
        if self.path.len() < 2 {
            return Err(OsimError::Data {
                source_name: mus.name.clone(),
                message: format!("only {} path point(s) active", self.path.len()),
            });
        }
        apply_wraps(&mut self.path, &mut self.frozen, &mus.wraps, &model.wrap_objects, mus.path.len(), &Poses(d), &mus.name)
    }

    /// Unit vectors of the straight segments entering and leaving entry `k` of the current path
    /// (zero at the ends, along a wrap surface and between two points on one body: as OpenSim's
    /// `GeometryPath::produceForces`, which applies no force along a segment whose ends share a
    /// body; the pair would cancel, except that OpenSim's directions come from the ground
    /// positions it cached, which for a tangent point may lag its final place).
    fn directions(path: &[PathEntry], k: usize) -> (Vector3<f64>, Vector3<f64>) {
        let n = path.len();
        let uin = if k > 0 && !on_surface(path, k - 1) && path[k - 1].body != path[k].body {
            (path[k].gpos - path[k - 1].gpos).normalize()
        } else {
            Vector3::zeros()
        };
        let uout = if k + 1 < n && !on_surface(path, k) && path[k + 1].body != path[k].body {
            (path[k + 1].gpos - path[k].gpos).normalize()
        } else {
            Vector3::zeros()
        };
        (uin, uout)
    }

    /// Lengths, speeds and moment arms of every muscle after [`Dynamics::kinematics`] at
    /// `(q, u)`. Errors if two consecutive points of a straight segment coincide, if fewer than
    /// two points are active, or if a path wraps over an object this crate does not compute.
    pub fn update(&mut self, d: &Dynamics, q: &[f64], u: &[f64]) -> Result<()> {
        let model = d.model();
        for m in 0..model.muscles.len() {
            self.current_path(d, m, q)?;
            let mus = &model.muscles[m];
            let n = self.path.len();
            for k in 0..n - 1 {
                if !on_surface(&self.path, k) && (self.path[k + 1].pos - self.path[k].pos).norm() < 1e-12 {
                    let name = |e: &PathEntry| match e.kind {
                        EntryKind::Point(i) => format!("path point '{}'", mus.path[i].name),
                        EntryKind::Wrap1(w) | EntryKind::Wrap2(w, _) => format!(
                            "tangent point on '{}'",
                            model.wrap_objects[mus.wraps[w].wrap_object].name
                        ),
                    };
                    return Err(OsimError::Data {
                        source_name: mus.name.clone(),
                        message: format!("{} and {} coincide", name(&self.path[k]), name(&self.path[k + 1])),
                    });
                }
            }
            self.paths[m].clear();
            self.paths[m].extend_from_slice(&self.path);
            self.length[m] = path_length(&self.path);
            let ma = &mut self.moment_arm[m];
            ma.iter_mut().for_each(|x| *x = 0.0);
            let sa = &mut self.speed_arm;
            sa.iter_mut().for_each(|x| *x = 0.0);
            for k in 0..n {
                let (uin, uout) = Self::directions(&self.path, k);
                let f = uout - uin;
                // OpenSim's lengthening speed: Σ over every segment (the wrap surface's chord and
                // same-body segments included) of its cached direction · the ends' velocity
                // difference.
                // (A chord of zero length, a wrap whose tangent points coincide, adds nothing.)
                let seg = |a: usize, b: usize| {
                    let d = self.path[b].gpos - self.path[a].gpos;
                    if d.norm() < f64::EPSILON { Vector3::zeros() } else { d.normalize() }
                };
                let fs = if k + 1 < n { seg(k, k + 1) } else { Vector3::zeros() }
                    - if k > 0 { seg(k - 1, k) } else { Vector3::zeros() };
                let e = self.path[k];
                for &ji in &self.chains[e.body] {
                    let jt = &model.joints[ji];
                    let js = &d.joints[ji];
                    let rel = e.pos - js.origin;
                    for (slot, &c) in jt.coordinates.iter().enumerate().take(6) {
                        let dp = js.jw[slot].cross(&rel) + js.jv[slot];
                        ma[c] += f.dot(&dp);
                        sa[c] += fs.dot(&dp);
                    }
                }
                if let EntryKind::Point(i) = e.kind {
                    let p = &mus.path[i];
                    if let PathPointKind::Moving { xyz } = &p.kind {
                        let r = d.bodies[p.body].r * p.frame.r;
                        for a in 0..3 {
                            if let (Some(c), func) = (&xyz[a].0, &xyz[a].1) {
                                let (_, d1, _) = func.eval(q[*c]);
                                ma[*c] += f.dot(&(r.column(a) * d1));
                                sa[*c] += fs.dot(&(r.column(a) * d1));
                            }
                        }
                    }
                }
            }
            self.speed[m] = -sa.iter().zip(u).map(|(r, u)| r * u).sum::<f64>();
        }
        Ok(())
    }

    /// As [`PathGeometry::push_loads`] on the path the last [`PathGeometry::update`] computed
    /// for muscle `m` (the same poses: no second wrapping pass).
    pub fn push_loads_of_update(&self, m: usize, t: f64, out: &mut [AppliedLoad], k: &mut usize) {
        let path = &self.paths[m];
        for i in 0..path.len() {
            let (uin, uout) = Self::directions(path, i);
            out[*k] = AppliedLoad {
                body: path[i].body,
                force: (uout - uin) * t,
                point: path[i].pos,
                torque: Vector3::zeros(),
            };
            *k += 1;
        }
    }

    /// Appends the loads of muscle `m` with tension `t` (N) at the points of its current path
    /// to `out` starting at `*k` (advanced); `out` must have room for
    /// [`PathGeometry::max_points`] loads.
    pub fn push_loads(
        &mut self,
        d: &Dynamics,
        m: usize,
        q: &[f64],
        t: f64,
        out: &mut [AppliedLoad],
        k: &mut usize,
    ) -> Result<()> {
        self.current_path(d, m, q)?;
        for i in 0..self.path.len() {
            let (uin, uout) = Self::directions(&self.path, i);
            out[*k] = AppliedLoad {
                body: self.path[i].body,
                force: (uout - uin) * t,
                point: self.path[i].pos,
                torque: Vector3::zeros(),
            };
            *k += 1;
        }
        Ok(())
    }
}

/// Options of [`StaticOptimization`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoOptions {
    /// Activation exponent p (> 1; OpenSim's default 2).
    pub exponent: f64,
    /// Solver options of myodyn-muscle.
    pub sharing: SharingOptions,
    /// OpenSim's `use_model_force_set` (default true): the model's own enabled
    /// `CoordinateActuator`s ([`OsimModel::coordinate_actuators`]) take part, before the
    /// actuator file's. Read by [`StaticOptimization::with_options`].
    pub use_model_force_set: bool,
}

impl Default for SoOptions {
    fn default() -> Self {
        SoOptions {
            exponent: 2.0,
            sharing: SharingOptions::default(),
            use_model_force_set: true,
        }
    }
}

/// Result of [`StaticOptimization::run`].
#[derive(Debug, Clone, PartialEq)]
pub struct SoResult {
    /// Frame times, s.
    pub time: Vec<f64>,
    /// Muscle names then actuator names (OpenSim's SO column order).
    pub labels: Vec<String>,
    /// Activations / controls `[column][frame]` (dimensionless).
    pub activations: Vec<Vec<f64>>,
    /// Forces `[column][frame]`: muscles N along the tendon, actuators N or N·m.
    pub forces: Vec<Vec<f64>>,
    /// Number of muscles (the first columns).
    pub n_muscles: usize,
    /// Frames that were not solved: `(frame, message)`. Empty when every frame is solved.
    pub failures: Vec<(usize, String)>,
    /// Per frame: whether it was solved. Activations, forces and reactions of an unsolved
    /// frame are NaN (never a finite best guess).
    pub solved: Vec<bool>,
    /// Coordinates whose equations are balanced, in model order: every coordinate but the
    /// constrained ones ([`OsimModel::is_constrained`]: locked, prescribed, coupler-dependent),
    /// as OpenSim's `StaticOptimization` (`_accelerationIndices`).
    pub balanced_coordinates: Vec<usize>,
    /// JointReaction labels (`<joint>_on_<child>_in_ground_fx … _mz`).
    pub reaction_labels: Vec<String>,
    /// Joint reactions with muscles `[column][frame]`, N and N·m.
    pub reactions: Vec<Vec<f64>>,
}

/// Static Optimization and JointReaction for one model and actuator set.
#[derive(Debug)]
pub struct StaticOptimization<'m> {
    model: &'m OsimModel,
    /// The model's coordinate actuators (if used) then the actuator file's.
    acts: Vec<Actuator>,
    muscles: Vec<usize>,
    /// Each enabled muscle's force model, or why it could not be built (reported by `run`).
    models: std::result::Result<Vec<MuscleModel>, String>,
    /// Differences from OpenSim that apply to this model.
    pub warnings: Vec<Warning>,
}

impl<'m> StaticOptimization<'m> {
    /// Prepares SO for the enabled muscles of `model`, the model's own coordinate actuators
    /// (OpenSim's default `use_model_force_set = true`) and `actuators`.
    pub fn new(model: &'m OsimModel, actuators: &'m ActuatorSet) -> Self {
        Self::with_options(model, actuators, &SoOptions::default())
    }

    /// As [`StaticOptimization::new`], taking `use_model_force_set` from `opts`.
    pub fn with_options(model: &'m OsimModel, actuators: &'m ActuatorSet, opts: &SoOptions) -> Self {
        let muscles: Vec<usize> = (0..model.muscles.len())
            .filter(|&m| model.muscles[m].applies_force)
            .collect();
        let warnings = actuators.warnings.clone();
        let models = muscles.iter().map(|&m| MuscleModel::new(&model.muscles[m]).map_err(|e| e.to_string())).collect();
        let acts = if opts.use_model_force_set {
            model.coordinate_actuators.iter().chain(&actuators.actuators).cloned().collect()
        } else {
            actuators.actuators.clone()
        };
        StaticOptimization {
            model,
            acts,
            muscles,
            models,
            warnings,
        }
    }

    /// Runs SO and JointReaction on the frames of an inverse-dynamics result (its processed
    /// q, u, u̇ and generalized forces; `loads` are the same external loads). Every frame is
    /// attempted; unsolved frames are listed in [`SoResult::failures`] (their values are the
    /// solver's best point, flagged). Errors up front when a coordinate is actuated by neither
    /// a muscle nor an actuator (its generalized force could not be balanced).
    pub fn run(
        &self,
        id: &IdResult,
        loads: Option<&ExternalLoads>,
        opts: &SoOptions,
    ) -> Result<SoResult> {
        let model = self.model;
        let nm = self.muscles.len();
        let nf = id.time.len();
        let acts = &self.acts;
        let err = |m: String| OsimError::Data {
            source_name: format!("static optimization of model '{}'", model.name),
            message: m,
        };
        if !(opts.exponent > 1.0 && opts.exponent.is_finite()) {
            return Err(err(format!(
                "exponent p = {}: expected a finite number > 1",
                opts.exponent
            )));
        }
        if nf == 0 {
            return Err(err("no frames".into()));
        }
        if let Err(e) = &self.models {
            return Err(err(e.clone()));
        }
        model.check_supported(crate::model::Analysis::StaticOptimization)?;
        // Variables: muscles, then each actuator's positive part and (if it can be negative)
        // its negative part.
        let mut var_of: Vec<(usize, f64)> = Vec::new(); // (column in output, sign)
        let mut lb = Vec::new();
        let mut ub = Vec::new();
        for &m in &self.muscles {
            let mus = &model.muscles[m];
            let lo = mus
                .params
                .get("min_control")
                .copied()
                .or_else(|| mus.params.get("minimum_activation").copied())
                .unwrap_or(0.01)
                .max(0.0);
            let hi = mus
                .params
                .get("max_control")
                .copied()
                .unwrap_or(1.0)
                .min(1.0);
            var_of.push((var_of.len(), 1.0));
            lb.push(lo);
            ub.push(hi.max(lo));
        }
        for (a, act) in acts.iter().enumerate() {
            let [lo, hi] = act.control_range;
            if hi > 0.0 {
                var_of.push((nm + a, 1.0));
                lb.push(lo.max(0.0));
                ub.push(hi);
            }
            if lo < 0.0 {
                var_of.push((nm + a, -1.0));
                lb.push((-hi).max(0.0));
                ub.push(-lo);
            }
        }
        let prep = Prep { var_of, lb, ub };
        // The frames are independent (each solve is warm-started from the previous frame of its
        // own chunk): two chunks, solved in parallel by `myodyn_par::join` inside a session (else
        // one after the other). The split is fixed, so the result does not depend on that.
        let mid = if nf >= 2 * MIN_FRAMES_PER_CHUNK { nf / 2 } else { nf };
        let (first, second) = myodyn_par::join(
            || self.solve_frames(id, loads, opts, &prep, 0..mid),
            || (mid < nf).then(|| self.solve_frames(id, loads, opts, &prep, mid..nf)),
        );
        let mut out = first?;
        if let Some(second) = second {
            let s2 = second?;
            for (dst, src) in out
                .activations
                .iter_mut()
                .zip(&s2.activations)
                .chain(out.forces.iter_mut().zip(&s2.forces))
                .chain(out.reactions.iter_mut().zip(&s2.reactions))
            {
                dst[mid..].copy_from_slice(&src[mid..]);
            }
            out.failures.extend(s2.failures);
            out.solved[mid..].copy_from_slice(&s2.solved[mid..]);
        }
        Ok(out)
    }

    /// Static optimization and joint reactions of the frames `frames` (the other frames of the
    /// result are left at zero).
    fn solve_frames(
        &self,
        id: &IdResult,
        loads: Option<&ExternalLoads>,
        opts: &SoOptions,
        prep: &Prep,
        frames: std::ops::Range<usize>,
    ) -> Result<SoResult> {
        let model = self.model;
        let nc = model.coordinates.len();
        let nf = id.time.len();
        let nm = self.muscles.len();
        let acts = &self.acts;
        let na = acts.len();
        let err = |m: String| OsimError::Data {
            source_name: format!("static optimization of model '{}'", model.name),
            message: m,
        };
        let (var_of, lb, ub) = (&prep.var_of, &prep.lb, &prep.ub);
        let models = self.models.as_ref().map_err(|e| err(e.clone()))?;
        let nv = var_of.len();
        let w = vec![1.0; nv];
        // Balanced coordinates (OpenSim: not constrained) and the couplers folding a
        // dependent coordinate's equation into its independent one's.
        let rows: Vec<usize> = (0..nc).filter(|&c| !model.is_constrained(c)).collect();
        let nr = rows.len();
        let coupled = !model.couplers.is_empty();
        let mut amat = vec![0.0; nc * nv];
        let mut b = vec![0.0; nc];
        let mut x = vec![0.0; nv];
        let mut y: [f64; 0] = [];
        let mut f0 = vec![0.0; nm];
        let mut ws = Workspace::new();
        let mut dynm = Dynamics::new(model);
        let mut geo = PathGeometry::new(model);
        let mut qf = vec![0.0; nc];
        let mut uf = vec![0.0; nc];
        let mut af = vec![0.0; nc];
        let mut tau = vec![0.0; nc];
        let next = loads.map_or(0, |l| l.len());
        let npts: usize = self
            .muscles
            .iter()
            .map(|&m| model.muscles[m].path.len() + 2 * model.muscles[m].wraps.len())
            .sum();
        let zero = Vector3::zeros();
        let mut applied = vec![
            AppliedLoad {
                body: 0,
                force: zero,
                point: zero,
                torque: zero
            };
            next + npts + 2 * na
        ];
        // Generalized force of a unit actuator control (per coordinate), reused per frame.
        let mut act_gf = vec![vec![0.0; nc]; na];
        let ncol = nm + na;
        let mut out = SoResult {
            time: id.time.clone(),
            labels: self
                .muscles
                .iter()
                .map(|&m| model.muscles[m].name.clone())
                .chain(acts.iter().map(|a| a.name.clone()))
                .collect(),
            activations: vec![vec![0.0; nf]; ncol],
            forces: vec![vec![0.0; nf]; ncol],
            n_muscles: nm,
            failures: Vec::new(),
            solved: vec![true; nf],
            balanced_coordinates: rows.clone(),
            reaction_labels: id.reaction_labels.clone(),
            reactions: vec![vec![0.0; nf]; 6 * model.joints.len()],
        };
        let mut inboard = vec![usize::MAX; model.bodies.len()];
        for (j, jt) in model.joints.iter().enumerate() {
            inboard[jt.child_body] = j;
        }
        let frames_start = frames.start;
        for k in frames {
            for c in 0..nc {
                qf[c] = id.q[c][k];
                uf[c] = id.u[c][k];
                af[c] = id.udot[c][k];
                b[c] = id.columns[c][k];
            }
            // (q, u from the data; u̇ of constrained coordinates from their constraints, as
            // OpenSim's forward dynamics) => (ID generalized forces b).
            if coupled || rows.len() < nc {
                for (c, co) in model.coordinates.iter().enumerate() {
                    if co.locked {
                        af[c] = 0.0;
                    }
                }
                for cp in &model.couplers {
                    let i = cp.independent;
                    af[cp.dependent] = cp.dependent_rates(qf[i], uf[i], af[i]).1;
                }
                dynm.kinematics(&qf, &uf, &af);
                let mut nl = 0;
                if let Some(l) = loads {
                    l.evaluate(id.time[k], &dynm, &mut applied[..next]);
                    nl = next;
                }
                dynm.inverse_dynamics(&applied[..nl], &mut b);
            }
            dynm.kinematics(&qf, &uf, &af);
            geo.update(&dynm, &qf, &uf)
                .map_err(|e| err(format!("frame {k} (t = {} s): {e}", id.time[k])))?;
            for (j, &m) in self.muscles.iter().enumerate() {
                let (cap, _, _, _) = models[j].rigid_tendon_capacity(geo.length[m], geo.speed[m]);
                f0[j] = cap.max(f64::MIN_POSITIVE);
            }
            // Unit-control generalized forces of the actuators.
            for (a, act) in acts.iter().enumerate() {
                let g = &mut act_gf[a];
                g.iter_mut().for_each(|v| *v = 0.0);
                match &act.kind {
                    ActuatorKind::Coordinate { coordinate } => g[*coordinate] = act.optimal_force,
                    ActuatorKind::Point {
                        body,
                        point,
                        point_is_global,
                        direction,
                        force_is_global,
                    } => {
                        let (p, dir) = point_geometry(&dynm, *body, point, *point_is_global, direction, *force_is_global);
                        let mut bb = *body;
                        while bb != 0 {
                            let ji = inboard[bb];
                            let (jt, js) = (&model.joints[ji], &dynm.joints[ji]);
                            for (slot, &c) in jt.coordinates.iter().enumerate().take(6) {
                                g[c] += act.optimal_force
                                    * dir.dot(&(js.jw[slot].cross(&(p - js.origin)) + js.jv[slot]));
                            }
                            bb = jt.parent_body;
                        }
                    }
                    ActuatorKind::Torque {
                        body_a,
                        body_b,
                        axis,
                        torque_is_global,
                    } => {
                        let ax = torque_axis(&dynm, *body_a, axis, *torque_is_global);
                        for (body, s) in [(*body_a, 1.0), (*body_b, -1.0)] {
                            let mut bb = body;
                            while bb != 0 {
                                let ji = inboard[bb];
                                let (jt, js) = (&model.joints[ji], &dynm.joints[ji]);
                                for (slot, &c) in jt.coordinates.iter().enumerate().take(6) {
                                    g[c] += s * act.optimal_force * ax.dot(&js.jw[slot]);
                                }
                                bb = jt.parent_body;
                            }
                        }
                    }
                }
            }
            for (v, &(colj, sign)) in var_of.iter().enumerate() {
                for c in 0..nc {
                    amat[c * nv + v] = if colj < nm {
                        geo.moment_arm[self.muscles[colj]][c] * f0[colj]
                    } else {
                        sign * act_gf[colj - nm][c]
                    };
                }
            }
            // (all coordinate rows) => (balanced rows): a coupler's dependent equation is
            // added to its independent one with the constraint's Jacobian s·f'(q_i), then only
            // unconstrained coordinates are kept (first `nr` rows).
            for cp in &model.couplers {
                let (_, d1, _) = cp.eval(qf[cp.independent]);
                let (i, d) = (cp.independent, cp.dependent);
                for v in 0..nv {
                    amat[i * nv + v] += d1 * amat[d * nv + v];
                }
                b[i] += d1 * b[d];
            }
            for (r, &c) in rows.iter().enumerate() {
                if r != c {
                    amat.copy_within(c * nv..(c + 1) * nv, r * nv);
                    b[r] = b[c];
                }
            }
            if k == frames_start {
                // Rigid motions of the whole model (e.g. the pelvis-to-ground coordinates) change no
                // muscle length: their rows vanish to rounding.
                let big = amat[..nr * nv].iter().fold(0.0f64, |m, v| m.max(v.abs()));
                if let Some(r) =
                    (0..nr).find(|&r| (0..nv).all(|v| amat[r * nv + v].abs() <= 1e-9 * big))
                {
                    return Err(err(format!(
                        "coordinate '{}' is moved by no muscle and no actuator; add a reserve or \
                         residual actuator for it ([muscles] actuators = \"…xml\")",
                        model.coordinates[rows[r]].name
                    )));
                }
            }
            let prob = Problem {
                k: nr,
                n: nv,
                ng: 0,
                a: &amat[..nr * nv],
                g: &[],
                b: &b[..nr],
                lb,
                ub,
                w: &w,
                n_main: nv,
            };
            let outcome = ws
                .solve_power(&prob, opts.exponent, &opts.sharing, &mut x, &mut y)
                .map_err(|e| err(format!("frame {k} (t = {} s): {e}", id.time[k])))?;
            match &outcome {
                Outcome::Solved { .. } => {}
                Outcome::Infeasible { residual_torque } => {
                    let (c, r) =
                        residual_torque
                            .iter()
                            .enumerate()
                            .fold(
                                (0, 0.0),
                                |acc, (i, v)| if v.abs() > acc.1 { (i, v.abs()) } else { acc },
                            );
                    out.failures.push((
                        k,
                        format!(
                        "t = {} s: infeasible; largest unbalanced generalized force {r:.4} on '{}'",
                        id.time[k], model.coordinates[rows[c]].name
                    ),
                    ));
                }
                other => out
                    .failures
                    .push((k, format!("t = {} s: {other:?}", id.time[k]))),
            }
            for col in 0..ncol {
                out.activations[col][k] = 0.0;
            }
            for (v, &(colj, sign)) in var_of.iter().enumerate() {
                out.activations[colj][k] += sign * x[v];
            }
            let ok = matches!(outcome, Outcome::Solved { .. });
            out.solved[k] = ok;
            for col in 0..ncol {
                let a = out.activations[col][k];
                out.forces[col][k] = if col < nm {
                    a * f0[col]
                } else {
                    a * acts[col - nm].optimal_force
                };
                if !ok {
                    out.activations[col][k] = f64::NAN;
                    out.forces[col][k] = f64::NAN;
                }
            }
            if !ok {
                for r in out.reactions.iter_mut() {
                    r[k] = f64::NAN;
                }
                continue;
            }
            // JointReaction: external loads + muscle tensions + point/torque actuators.
            let mut nl = 0;
            if let Some(l) = loads {
                l.evaluate(id.time[k], &dynm, &mut applied[..next]);
                nl = next;
            }
            // (The poses are those `geo.update` used above: its paths are reused.)
            for (j, &m) in self.muscles.iter().enumerate() {
                geo.push_loads_of_update(m, out.forces[j][k], &mut applied, &mut nl);
            }
            for (a, act) in acts.iter().enumerate() {
                let f = out.forces[nm + a][k];
                match &act.kind {
                    ActuatorKind::Coordinate { .. } => {}
                    ActuatorKind::Point {
                        body,
                        point,
                        point_is_global,
                        direction,
                        force_is_global,
                    } => {
                        let (p, dir) = point_geometry(&dynm, *body, point, *point_is_global, direction, *force_is_global);
                        applied[nl] = AppliedLoad {
                            body: *body,
                            force: dir * f,
                            point: p,
                            torque: zero,
                        };
                        nl += 1;
                    }
                    ActuatorKind::Torque {
                        body_a,
                        body_b,
                        axis,
                        torque_is_global,
                    } => {
                        let ax = torque_axis(&dynm, *body_a, axis, *torque_is_global);
                        for (body, s) in [(*body_a, 1.0), (*body_b, -1.0)] {
                            applied[nl] = AppliedLoad {
                                body,
                                force: zero,
                                point: dynm.bodies[body].p,
                                torque: ax * (s * f),
                            };
                            nl += 1;
                        }
                    }
                }
            }
            dynm.inverse_dynamics(&applied[..nl], &mut tau);
            for (j, js) in dynm.joints.iter().enumerate() {
                for a in 0..3 {
                    out.reactions[6 * j + a][k] = js.force[a];
                    out.reactions[6 * j + 3 + a][k] = js.moment[a];
                }
            }
        }
        Ok(out)
    }
}

/// Ground point and force direction of a point actuator at the poses in `dynm`.
fn point_geometry(
    dynm: &Dynamics,
    body: usize,
    point: &Vector3<f64>,
    point_is_global: bool,
    direction: &Vector3<f64>,
    force_is_global: bool,
) -> (Vector3<f64>, Vector3<f64>) {
    let st = &dynm.bodies[body];
    let p = if point_is_global { *point } else { st.point(point) };
    let dir = if force_is_global { *direction } else { st.r * direction };
    (p, dir)
}

/// Ground axis of a torque actuator at the poses in `dynm`.
fn torque_axis(dynm: &Dynamics, body_a: usize, axis: &Vector3<f64>, torque_is_global: bool) -> Vector3<f64> {
    if torque_is_global {
        *axis
    } else {
        dynm.bodies[body_a].r * axis
    }
}

/// Per-run data shared by the frame chunks of [`StaticOptimization::run`].
struct Prep {
    /// (output column, sign) of each optimisation variable.
    var_of: Vec<(usize, f64)>,
    lb: Vec<f64>,
    ub: Vec<f64>,
}

/// Fewest frames per chunk for the two-thread split (below that one thread does all).
const MIN_FRAMES_PER_CHUNK: usize = 16;
