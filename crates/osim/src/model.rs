//! Reading OpenSim 4 `.osim` models into plain data.
//!
//! Conventions (identical to OpenSim 4): SI units (kg, m, s, rad, N); `Body` inertia is about
//! the mass centre in the body frame, `[Ixx Iyy Izz Ixy Ixz Iyz]`; `PhysicalOffsetFrame`
//! orientation is a body-fixed (intrinsic) X–Y–Z Euler sequence, `R = Rx(a)·Ry(b)·Rz(c)`;
//! translation is expressed in the parent frame.
//!
//! Every joint is converted to the `CustomJoint` form: six [`TransformAxis`], three rotations
//! then three translations (Simbody `MobilizedBody::FunctionBased`): the rotation from the
//! joint's parent frame F to its child frame M is `R_FM = R(a₁, f₁)·R(a₂, f₂)·R(a₃, f₃)`, each
//! axis in the frame produced by the preceding rotations, and the translation of M's origin
//! is `p_FM = f₄·a₄ + f₅·a₅ + f₆·a₆` expressed in F. A `PinJoint` is a rotation about F's z
//! axis; a `WeldJoint` has six constant zero functions.

use crate::error::{OsimError, Result};
use crate::coupler::CoordinateCoupler;
use crate::function::{CubicSpline, Function};
use crate::wrap::{PathWrap, WrapObject};
use crate::so::{Actuator, ActuatorKind};
use nalgebra::{Matrix3, Rotation3, Vector3};
use roxmltree::{Document, Node};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// Rigid transform: a frame's orientation `r` and origin `p`, both in its parent frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Rotation matrix (columns: the frame's axes in the parent frame).
    pub r: Matrix3<f64>,
    /// Origin in the parent frame, m.
    pub p: Vector3<f64>,
}

impl Transform {
    /// Identity transform.
    pub fn identity() -> Self {
        Transform {
            r: Matrix3::identity(),
            p: Vector3::zeros(),
        }
    }
    /// Composition `self · other` (other expressed in self's frame).
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform {
            r: self.r * other.r,
            p: self.p + self.r * other.p,
        }
    }
    /// Inverse transform.
    pub fn inverse(&self) -> Transform {
        let rt = self.r.transpose();
        Transform {
            r: rt,
            p: -(rt * self.p),
        }
    }
    /// Maps a point given in this frame to the parent frame.
    pub fn apply(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.r * v + self.p
    }
}

/// OpenSim's body-fixed X–Y–Z rotation `Rx(a)·Ry(b)·Rz(c)` (radians).
pub fn body_fixed_xyz(a: f64, b: f64, c: f64) -> Matrix3<f64> {
    let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), a);
    let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), b);
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), c);
    (rx * ry * rz).into_inner()
}

/// A rigid body. Index 0 of [`OsimModel::bodies`] is ground (massless).
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Body name.
    pub name: String,
    /// Mass, kg.
    pub mass: f64,
    /// Mass centre in the body frame, m.
    pub com: Vector3<f64>,
    /// Inertia about the mass centre in body axes, kg·m² (symmetric).
    pub inertia: Matrix3<f64>,
}

/// How a coordinate moves its joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionType {
    /// Angle, rad; its generalized force is a moment (N·m).
    Rotational,
    /// Length, m; its generalized force is a force (N).
    Translational,
    /// OpenSim's `Coordinate::Coupled`: the coordinate drives its joint only through
    /// functions that are not a `LinearFunction` of slope ±1 (e.g. a patella coordinate whose
    /// rotations and translations are splines of it). OpenSim labels its generalized force
    /// `_force` and never converts it between degrees and radians in files (an
    /// `inDegrees=yes` file holds it in radians).
    Coupled,
}

/// A generalized coordinate (OpenSim `Coordinate`).
#[derive(Debug, Clone, PartialEq)]
pub struct Coordinate {
    /// Name.
    pub name: String,
    /// Owning joint (index into [`OsimModel::joints`]).
    pub joint: usize,
    /// OpenSim's rule (CustomJoint::constructCoordinates): Rotational / Translational if a
    /// rotation / translation axis is a `LinearFunction` of slope ±1 of it (the last such
    /// axis wins), else Coupled if any axis depends on it; a coordinate on no axis is
    /// reported Translational (OpenSim: Undefined, which it treats like Translational).
    pub motion_type: MotionType,
    /// Default value (rad or m).
    pub default_value: f64,
    /// Default speed (rad/s or m/s).
    pub default_speed: f64,
    /// Range `[min, max]` (rad or m).
    pub range: [f64; 2],
    /// Whether values are clamped to the range.
    pub clamped: bool,
    /// Whether the coordinate is locked at its value.
    pub locked: bool,
    /// Whether it is prescribed by a function of time.
    pub prescribed: bool,
}

/// One of the six axes of a joint's spatial transform.
#[derive(Debug, Clone, PartialEq)]
pub struct TransformAxis {
    /// Unit axis (in F for translations and the first rotation).
    pub axis: Vector3<f64>,
    /// Model coordinate index the function depends on (`None`: constant function).
    pub coordinate: Option<usize>,
    /// Displacement (rad or m) as a function of the coordinate.
    pub function: Function,
}

/// Joint type as written in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// `CustomJoint`.
    Custom,
    /// `PinJoint` (rotation about z of the parent frame).
    Pin,
    /// `WeldJoint` (no mobility).
    Weld,
    /// `UniversalJoint`: rotation about F's x, then about the rotated y (coordinates rx, ry).
    Universal,
    /// `GimbalJoint`: body-fixed x–y–z rotation sequence (coordinates rx, ry, rz; q̇ = u).
    Gimbal,
    /// `PlanarJoint`: rotation about F's z, translation along F's x and y (rz, tx, ty).
    Planar,
    /// `SliderJoint`: translation along F's x axis (tx).
    Slider,
}

/// A joint between a parent body and a child body.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Joint name.
    pub name: String,
    /// Type in the file.
    pub kind: JointKind,
    /// Parent body index.
    pub parent_body: usize,
    /// Child body index.
    pub child_body: usize,
    /// Name of the child frame (used in reaction names).
    pub child_frame_name: String,
    /// Joint parent frame F in the parent body frame.
    pub parent_frame: Transform,
    /// Joint child frame M in the child body frame.
    pub child_frame: Transform,
    /// Model coordinate indices owned by this joint, in the joint's order.
    pub coordinates: Vec<usize>,
    /// rotation1..3, translation1..3.
    pub axes: [TransformAxis; 6],
}

/// A marker fixed on a body.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Name.
    pub name: String,
    /// Body index.
    pub body: usize,
    /// Location in the body frame, m.
    pub location: Vector3<f64>,
    /// OpenSim's `fixed` flag (for marker placement).
    pub fixed: bool,
}

/// Muscle model named in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MuscleKind {
    /// `Millard2012EquilibriumMuscle`.
    Millard2012Equilibrium,
    /// `Thelen2003Muscle`.
    Thelen2003,
}

/// Kind of a geometry-path point.
#[derive(Debug, Clone, PartialEq)]
pub enum PathPointKind {
    /// `PathPoint`: fixed `location` in its frame.
    Fixed,
    /// `ConditionalPathPoint`: active only while `coordinate` is inside `range`.
    Conditional {
        /// Model coordinate index.
        coordinate: usize,
        /// Active range `[min, max]` (rad or m).
        range: [f64; 2],
    },
    /// `MovingPathPoint`: location components are functions of coordinates.
    Moving {
        /// `(coordinate, function)` for x, y, z (coordinate `None`: constant).
        xyz: Box<[(Option<usize>, Function); 3]>,
    },
}

/// A point of a muscle's `GeometryPath`.
#[derive(Debug, Clone, PartialEq)]
pub struct PathPoint {
    /// Name.
    pub name: String,
    /// Body index.
    pub body: usize,
    /// The point's frame in the body frame (identity when attached to the body itself).
    pub frame: Transform,
    /// Location in that frame, m (unused for moving points).
    pub location: Vector3<f64>,
    /// Kind.
    pub kind: PathPointKind,
}

/// A muscle's parameters as plain data (the muscle mathematics lives elsewhere).
#[derive(Debug, Clone, PartialEq)]
pub struct Muscle {
    /// Name.
    pub name: String,
    /// Model type.
    pub kind: MuscleKind,
    /// 1-based XML line of the element.
    pub line: u32,
    /// `appliesForce` (false: disabled).
    pub applies_force: bool,
    /// Peak isometric force, N.
    pub max_isometric_force: f64,
    /// Optimal fibre length, m.
    pub optimal_fiber_length: f64,
    /// Tendon slack length, m.
    pub tendon_slack_length: f64,
    /// Pennation at optimal fibre length, rad.
    pub pennation_angle_at_optimal: f64,
    /// Max contraction velocity, optimal fibre lengths per second.
    pub max_contraction_velocity: f64,
    /// Every other numeric scalar property, by name; curve properties are prefixed by the
    /// curve element, e.g. `ActiveForceLengthCurve.minimum_value`, `FmaxTendonStrain`.
    pub params: BTreeMap<String, f64>,
    /// Path points in order.
    pub path: Vec<PathPoint>,
    /// The path's wraps (`PathWrapSet`), in order.
    pub wraps: Vec<PathWrap>,
}

/// A difference between the file and what this crate models, reported instead of ignored.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// 1-based XML line.
    pub line: u32,
    /// Element tag.
    pub element: String,
    /// Its `name` attribute.
    pub name: String,
    /// What is ignored and its consequence.
    pub message: String,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "line {}: <{}> '{}': {}",
            self.line, self.element, self.name, self.message
        )
    }
}

/// An OpenSim model.
#[derive(Debug, Clone, PartialEq)]
pub struct OsimModel {
    /// Model name attribute.
    pub name: String,
    /// Gravity in ground, m/s².
    pub gravity: Vector3<f64>,
    /// Bodies; index 0 is ground.
    pub bodies: Vec<Body>,
    /// Joints ordered parent before child (multibody-tree order).
    pub joints: Vec<Joint>,
    /// Coordinates in multibody-tree order (joint order, then each joint's own order).
    pub coordinates: Vec<Coordinate>,
    /// Markers.
    pub markers: Vec<Marker>,
    /// Muscles (Millard2012 / Thelen2003).
    pub muscles: Vec<Muscle>,
    /// Wrap objects of all bodies (ground included), in file order.
    pub wrap_objects: Vec<WrapObject>,
    /// Enforced `CoordinateCouplerConstraint`s (see [`crate::coupler`]).
    pub couplers: Vec<CoordinateCoupler>,
    /// The model's own enabled `CoordinateActuator`s (OpenSim SO's `use_model_force_set`);
    /// zero force in inverse dynamics (no controls), as in OpenSim.
    pub coordinate_actuators: Vec<Actuator>,
    /// The `name` of every element of the model's ForceSet, enabled or not, modelled or not
    /// (an actuator file's element of the same name is skipped, as OpenSim's `ForceSet::append`
    /// does).
    pub force_names: Vec<String>,
    /// Elements present in the file but not modelled whose absence cannot change inverse
    /// dynamics, static optimization or joint reactions (console-level notes).
    pub warnings: Vec<Warning>,
    /// Elements not modelled whose absence would change an analysis: the analysis refuses
    /// to run ([`OsimModel::check_supported`]) naming the element.
    pub blockers: Vec<Blocker>,
}

/// An analysis of this crate, for [`OsimModel::check_supported`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Analysis {
    /// Inverse dynamics (OpenSim InverseDynamicsTool, muscles excluded).
    InverseDynamics,
    /// Static optimization and joint reactions with its forces.
    StaticOptimization,
}

/// An element not modelled whose absence would change the analyses it names.
#[derive(Debug, Clone, PartialEq)]
pub struct Blocker {
    /// Where and what.
    pub warning: Warning,
    /// It would change inverse dynamics.
    pub changes_id: bool,
    /// It would change static optimization / joint reactions.
    pub changes_so: bool,
}

struct Ctx<'a> {
    file: &'a str,
    /// Byte offsets of the starts of lines 2, 3, … (for O(log n) line numbers).
    newlines: Vec<usize>,
}

impl Ctx<'_> {
    /// 1-based line of a node (the same as roxmltree's `text_pos_at(..).row`, without its
    /// linear scan from the start of the document).
    fn line(&self, n: Node) -> u32 {
        (self.newlines.partition_point(|&o| o <= n.range().start) + 1) as u32
    }
    fn invalid(&self, n: Node, msg: impl Into<String>) -> OsimError {
        OsimError::Invalid {
            file: self.file.to_string(),
            line: self.line(n),
            element: n.tag_name().name().to_string(),
            name: n.attribute("name").unwrap_or("").to_string(),
            message: msg.into(),
        }
    }
    fn warn(&self, n: Node, msg: impl Into<String>) -> Warning {
        Warning {
            line: self.line(n),
            element: n.tag_name().name().to_string(),
            name: n.attribute("name").unwrap_or("").to_string(),
            message: msg.into(),
        }
    }
}

fn child<'a, 'i>(n: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    n.children()
        .find(|c| c.is_element() && c.tag_name().name() == tag)
}

/// Trimmed text of the first child element `tag` (shared by the setup-file readers).
pub(crate) fn child_text(n: Node, tag: &str) -> Option<String> {
    child(n, tag).map(|c| text(c).to_string())
}

/// The whole text of an XML file, or an I/O error naming it.
pub(crate) fn read_file(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| OsimError::Io { path: path.to_path_buf(), source: e })
}

fn elements<'a, 'i>(n: Node<'a, 'i>) -> impl Iterator<Item = Node<'a, 'i>> {
    n.children().filter(|c| c.is_element())
}

fn req<'a, 'i>(cx: &Ctx, n: Node<'a, 'i>, tag: &str) -> Result<Node<'a, 'i>> {
    child(n, tag).ok_or_else(|| cx.invalid(n, format!("missing required child <{tag}>")))
}

fn text<'a>(n: Node<'a, '_>) -> &'a str {
    n.text().unwrap_or("").trim()
}

fn nums(cx: &Ctx, n: Node) -> Result<Vec<f64>> {
    text(n)
        .split_whitespace()
        .map(|t| {
            t.parse::<f64>()
                .map_err(|_| cx.invalid(n, format!("'{t}' is not a number")))
        })
        .collect()
}

fn num(cx: &Ctx, n: Node, tag: &str) -> Result<f64> {
    let c = req(cx, n, tag)?;
    let v = nums(cx, c)?;
    if v.len() != 1 {
        return Err(cx.invalid(c, format!("expected one number, found {}", v.len())));
    }
    if !v[0].is_finite() {
        return Err(cx.invalid(c, "value is not finite"));
    }
    Ok(v[0])
}

fn num_or(cx: &Ctx, n: Node, tag: &str, default: f64) -> Result<f64> {
    if child(n, tag).is_some() {
        num(cx, n, tag)
    } else {
        Ok(default)
    }
}

fn vec3(cx: &Ctx, n: Node, tag: &str) -> Result<Vector3<f64>> {
    let c = req(cx, n, tag)?;
    let v = nums(cx, c)?;
    if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
        return Err(cx.invalid(c, format!("expected 3 finite numbers, found {:?}", v)));
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

fn boolean(cx: &Ctx, n: Node, tag: &str, default: bool) -> Result<bool> {
    match child(n, tag) {
        None => Ok(default),
        Some(c) => match text(c) {
            "true" | "1" => Ok(true),
            "false" | "0" => Ok(false),
            t => Err(cx.invalid(c, format!("expected true or false, found '{t}'"))),
        },
    }
}

fn function_node(cx: &Ctx, n: Node) -> Result<Function> {
    match n.tag_name().name() {
        "Constant" => Ok(Function::Constant(num(cx, n, "value")?)),
        "LinearFunction" => {
            let c = nums(cx, req(cx, n, "coefficients")?)?;
            if c.len() != 2 {
                return Err(cx.invalid(n, "LinearFunction needs 2 coefficients [slope intercept]"));
            }
            Ok(Function::Linear {
                slope: c[0],
                intercept: c[1],
            })
        }
        "PolynomialFunction" => {
            let c = nums(cx, req(cx, n, "coefficients")?)?;
            if c.is_empty() {
                return Err(cx.invalid(n, "PolynomialFunction needs at least one coefficient"));
            }
            Ok(Function::Polynomial(c))
        }
        tag @ ("SimmSpline" | "NaturalCubicSpline") => {
            let x = nums(cx, req(cx, n, "x")?)?;
            let y = nums(cx, req(cx, n, "y")?)?;
            if x.len() != y.len() || x.len() < 2 {
                return Err(cx.invalid(
                    n,
                    format!(
                        "needs equal x and y lengths >= 2, found {} and {}",
                        x.len(),
                        y.len()
                    ),
                ));
            }
            if x.windows(2).any(|w| w[1] <= w[0]) {
                return Err(cx.invalid(n, "x values must be strictly increasing"));
            }
            if tag == "SimmSpline" {
                Ok(Function::SimmSpline(CubicSpline::simm(x, y)))
            } else {
                Ok(Function::NaturalCubicSpline(CubicSpline::natural(x, y)))
            }
        }
        "MultiplierFunction" => {
            let scale = num(cx, n, "scale")?;
            let inner = req(cx, n, "function")?;
            let f = elements(inner)
                .next()
                .ok_or_else(|| cx.invalid(inner, "MultiplierFunction has no inner function"))?;
            Ok(Function::Multiplier {
                scale,
                function: Box::new(function_node(cx, f)?),
            })
        }
        other => Err(OsimError::Unsupported {
            file: cx.file.to_string(),
            line: cx.line(n),
            element: other.to_string(),
            name: n.attribute("name").unwrap_or("").to_string(),
            message: "supported functions: Constant, LinearFunction, PolynomialFunction, \
                      SimmSpline, NaturalCubicSpline, MultiplierFunction"
                .into(),
        }),
    }
}

/// The function element inside a property element such as `<x_location>` or a TransformAxis.
fn inner_function(cx: &Ctx, n: Node) -> Result<Function> {
    // A TransformAxis holds `<LinearFunction name="function">`; older files wrap it in
    // `<function>`; MovingPathPoint holds `<x_location><SimmSpline>`.
    let f = if let Some(w) = child(n, "function") {
        if w.attribute("name").is_some() && !w.tag_name().name().eq("function") {
            w
        } else {
            elements(w)
                .next()
                .ok_or_else(|| cx.invalid(w, "empty <function>"))?
        }
    } else {
        elements(n)
            .find(|c| !matches!(c.tag_name().name(), "coordinates" | "axis"))
            .ok_or_else(|| cx.invalid(n, "no function element"))?
    };
    function_node(cx, f)
}

fn last_component(path: &str) -> &str {
    path.trim()
        .trim_end_matches('/')
        .rsplit('/')
        .next()
        .unwrap_or("")
}

impl OsimModel {
    /// Reads an `.osim` file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        Self::from_str_named(&read_file(path)?, &path.display().to_string())
    }

    /// Parses `.osim` XML text; `file` names it in messages.
    pub fn from_str_named(xml: &str, file: &str) -> Result<Self> {
        let fixed = qualified_tag_names(xml);
        let xml: &str = &fixed;
        let doc = Document::parse(xml).map_err(|e| OsimError::Xml {
            file: file.to_string(),
            message: e.to_string(),
        })?;
        let newlines = xml
            .bytes()
            .enumerate()
            .filter(|(_, b)| *b == b'\n')
            .map(|(i, _)| i + 1)
            .collect();
        let cx = Ctx { file, newlines };
        let root = doc.root_element();
        if root.tag_name().name() != "OpenSimDocument" {
            return Err(cx.invalid(root, "root element must be <OpenSimDocument>"));
        }
        let version: u32 = root
            .attribute("Version")
            .and_then(|v| v.parse().ok())
            .unwrap_or(0);
        if version < 40000 {
            return Err(OsimError::Unsupported {
                file: file.into(),
                line: cx.line(root),
                element: "OpenSimDocument".into(),
                name: String::new(),
                message: format!(
                    "document Version {version}: only OpenSim 4 models (Version >= 40000) are \
                     read; open and save the model with OpenSim 4 first"
                ),
            });
        }
        let m = req(&cx, root, "Model")?;
        let mut warnings = Vec::new();
        let gravity = if child(m, "gravity").is_some() {
            vec3(&cx, m, "gravity")?
        } else {
            Vector3::new(0.0, -9.80665, 0.0)
        };

        // Bodies (with their wrap objects).
        let mut wrap_objects = Vec::new();
        let mut bodies = vec![Body {
            name: "ground".into(),
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }];
        if let Some(g) = child(m, "Ground") {
            bodies[0].name = g.attribute("name").unwrap_or("ground").to_string();
            crate::wrap::parse_wrap_objects(g, 0, file, &|n| cx.line(n), &mut wrap_objects)?;
        }
        if let Some(bs) = child(m, "BodySet").and_then(|b| child(b, "objects")) {
            for b in elements(bs) {
                if b.tag_name().name() != "Body" {
                    return Err(OsimError::Unsupported {
                        file: file.into(),
                        line: cx.line(b),
                        element: b.tag_name().name().into(),
                        name: b.attribute("name").unwrap_or("").into(),
                        message: "only <Body> elements are supported in the BodySet".into(),
                    });
                }
                let name = b
                    .attribute("name")
                    .ok_or_else(|| cx.invalid(b, "Body without a name"))?
                    .to_string();
                let mass = num(&cx, b, "mass")?;
                if mass < 0.0 {
                    return Err(cx.invalid(b, format!("negative mass {mass}")));
                }
                let com = vec3(&cx, b, "mass_center")?;
                let iv = nums(&cx, req(&cx, b, "inertia")?)?;
                let inertia = match iv.len() {
                    6 => Matrix3::new(
                        iv[0], iv[3], iv[4], iv[3], iv[1], iv[5], iv[4], iv[5], iv[2],
                    ),
                    3 => Matrix3::from_diagonal(&Vector3::new(iv[0], iv[1], iv[2])),
                    k => {
                        return Err(cx.invalid(
                            req(&cx, b, "inertia")?,
                            format!("expected 6 numbers [Ixx Iyy Izz Ixy Ixz Iyz], found {k}"),
                        ))
                    }
                };
                crate::wrap::parse_wrap_objects(b, bodies.len(), file, &|n| cx.line(n), &mut wrap_objects)?;
                if let Some(c) = child(b, "components") {
                    for e in elements(c) {
                        warnings.push(cx.warn(e, "body sub-component ignored"));
                    }
                }
                bodies.push(Body {
                    name,
                    mass,
                    com,
                    inertia,
                });
            }
        }
        let body_index: HashMap<String, usize> = bodies
            .iter()
            .enumerate()
            .map(|(i, b)| (b.name.clone(), i))
            .collect();

        // Joints (raw, file order) with their offset frames.
        struct RawJoint {
            joint: Joint,
            coord_nodes: Vec<(String, Coordinate)>,
            axis_coord_names: [Option<String>; 6],
        }
        let mut raw: Vec<RawJoint> = Vec::new();
        let mut global_frames: HashMap<String, (usize, Transform)> = HashMap::new();
        let js = child(m, "JointSet").and_then(|j| child(j, "objects"));
        for j in js.iter().flat_map(|n| elements(*n)) {
            let kind = match crate::joints::joint_kind(j.tag_name().name()) {
                Ok(k) => k,
                Err(why) => {
                    return Err(OsimError::Unsupported {
                        file: file.into(),
                        line: cx.line(j),
                        element: j.tag_name().name().into(),
                        name: j.attribute("name").unwrap_or("").into(),
                        message: why,
                    })
                }
            };
            let jname = j
                .attribute("name")
                .ok_or_else(|| cx.invalid(j, "unnamed joint"))?;
            // Offset frames owned by the joint; resolve chains iteratively.
            let mut frames: HashMap<String, (String, Transform, Node)> = HashMap::new();
            if let Some(fs) = child(j, "frames") {
                for f in elements(fs) {
                    if f.tag_name().name() != "PhysicalOffsetFrame" {
                        return Err(OsimError::Unsupported {
                            file: file.into(),
                            line: cx.line(f),
                            element: f.tag_name().name().into(),
                            name: f.attribute("name").unwrap_or("").into(),
                            message: "joint frames must be PhysicalOffsetFrame".into(),
                        });
                    }
                    let fname = f.attribute("name").unwrap_or("").to_string();
                    let parent = text(req(&cx, f, "socket_parent")?).to_string();
                    let t = vec3(&cx, f, "translation")?;
                    let o = vec3(&cx, f, "orientation")?;
                    frames.insert(
                        fname,
                        (
                            parent,
                            Transform {
                                r: body_fixed_xyz(o.x, o.y, o.z),
                                p: t,
                            },
                            f,
                        ),
                    );
                }
            }
            let resolve = |path: &str, at: Node| -> Result<(usize, Transform)> {
                let mut name = last_component(path).to_string();
                let mut acc = Transform::identity();
                for _ in 0..16 {
                    if let Some((parent, t, _)) = frames.get(&name) {
                        acc = t.compose(&acc);
                        name = last_component(parent).to_string();
                        continue;
                    }
                    if let Some(&b) = body_index.get(&name) {
                        return Ok((b, acc));
                    }
                    break;
                }
                Err(cx.invalid(
                    at,
                    format!("frame '{path}' is neither a body nor a frame of this joint"),
                ))
            };
            let pf = req(&cx, j, "socket_parent_frame")?;
            let cf = req(&cx, j, "socket_child_frame")?;
            let (parent_body, parent_frame) = resolve(text(pf), pf)?;
            let (child_body, child_frame) = resolve(text(cf), cf)?;
            for (fname, (_, _, fnode)) in &frames {
                let (b, t) = resolve(fname, *fnode)?;
                global_frames.insert(format!("/jointset/{jname}/{fname}"), (b, t));
            }
            if child_body == 0 {
                return Err(cx.invalid(j, "ground cannot be a joint's child"));
            }
            // Coordinates.
            let mut coord_nodes = Vec::new();
            if let Some(cs) = child(j, "coordinates") {
                for c in elements(cs) {
                    let cname = c
                        .attribute("name")
                        .ok_or_else(|| cx.invalid(c, "unnamed coordinate"))?
                        .to_string();
                    let range = match child(c, "range") {
                        Some(r) => {
                            let v = nums(&cx, r)?;
                            if v.len() != 2 {
                                return Err(cx.invalid(r, "range needs 2 numbers"));
                            }
                            [v[0], v[1]]
                        }
                        None => [-std::f64::consts::PI, std::f64::consts::PI],
                    };
                    let coord = Coordinate {
                        name: cname.clone(),
                        joint: usize::MAX,
                        motion_type: MotionType::Translational,
                        default_value: num_or(&cx, c, "default_value", 0.0)?,
                        default_speed: num_or(&cx, c, "default_speed_value", 0.0)?,
                        range,
                        clamped: boolean(&cx, c, "clamped", false)?,
                        locked: boolean(&cx, c, "locked", false)?,
                        prescribed: boolean(&cx, c, "prescribed", false)?,
                    };
                    if coord.locked {
                        warnings.push(cx.warn(
                            c,
                            "coordinate is locked: inverse dynamics still reports its generalized force",
                        ));
                    }
                    if coord.prescribed {
                        warnings.push(
                            cx.warn(c, "prescribed_function ignored; coordinate treated as free"),
                        );
                    }
                    coord_nodes.push((cname, coord));
                }
            }
            let names: Vec<&str> = coord_nodes.iter().map(|(n, _)| n.as_str()).collect();
            let zero = |axis: Vector3<f64>| TransformAxis {
                axis,
                coordinate: None,
                function: Function::Constant(0.0),
            };
            let ex = Vector3::x();
            let ey = Vector3::y();
            let ez = Vector3::z();
            let mut axes = [zero(ex), zero(ey), zero(ez), zero(ex), zero(ey), zero(ez)];
            let mut axis_coord_names: [Option<String>; 6] = Default::default();
            match kind {
                JointKind::Weld => {
                    if !names.is_empty() {
                        return Err(cx.invalid(j, "WeldJoint cannot have coordinates"));
                    }
                }
                JointKind::Pin => {
                    if names.len() != 1 {
                        return Err(cx.invalid(
                            j,
                            format!("PinJoint needs 1 coordinate, found {}", names.len()),
                        ));
                    }
                    // Rotation about F's z axis (Simbody Pin mobilizer).
                    axes[0] = TransformAxis {
                        axis: ez,
                        coordinate: None,
                        function: Function::Linear {
                            slope: 1.0,
                            intercept: 0.0,
                        },
                    };
                    axes[1] = zero(ex);
                    axes[2] = zero(ey);
                    axis_coord_names[0] = Some(names[0].to_string());
                }
                JointKind::Universal | JointKind::Gimbal | JointKind::Planar | JointKind::Slider => {
                    let slots = crate::joints::axis_slots(kind);
                    if names.len() != slots.len() {
                        return Err(cx.invalid(
                            j,
                            format!(
                                "{} needs {} coordinates, found {}",
                                j.tag_name().name(),
                                slots.len(),
                                names.len()
                            ),
                        ));
                    }
                    for (&(slot, axis), name) in slots.iter().zip(&names) {
                        axes[slot] = TransformAxis {
                            axis,
                            coordinate: None,
                            function: Function::Linear {
                                slope: 1.0,
                                intercept: 0.0,
                            },
                        };
                        axis_coord_names[slot] = Some(name.to_string());
                    }
                }
                JointKind::Custom => {
                    let st = req(&cx, j, "SpatialTransform")?;
                    let tas: Vec<Node> = elements(st)
                        .filter(|e| e.tag_name().name() == "TransformAxis")
                        .collect();
                    if tas.len() != 6 {
                        return Err(cx.invalid(
                            st,
                            format!("expected 6 TransformAxis, found {}", tas.len()),
                        ));
                    }
                    let order = [
                        "rotation1",
                        "rotation2",
                        "rotation3",
                        "translation1",
                        "translation2",
                        "translation3",
                    ];
                    for (k, ta) in tas.iter().enumerate() {
                        let nm = ta.attribute("name").unwrap_or("");
                        let slot = order.iter().position(|o| *o == nm).unwrap_or(k);
                        let a = vec3(&cx, *ta, "axis")?;
                        if a.norm() < 1e-12 {
                            return Err(cx.invalid(*ta, "zero axis"));
                        }
                        let cn: Vec<&str> = child(*ta, "coordinates")
                            .map(|c| text(c).split_whitespace().collect())
                            .unwrap_or_default();
                        if cn.len() > 1 {
                            return Err(OsimError::Unsupported {
                                file: file.into(),
                                line: cx.line(*ta),
                                element: "TransformAxis".into(),
                                name: nm.into(),
                                message: "functions of more than one coordinate are not supported"
                                    .into(),
                            });
                        }
                        if let Some(c) = cn.first() {
                            if !names.contains(c) {
                                return Err(cx.invalid(*ta, format!("coordinate '{c}' is not one of this joint's coordinates {names:?}")));
                            }
                            axis_coord_names[slot] = Some(c.to_string());
                        }
                        let function = inner_function(&cx, *ta)?;
                        axes[slot] = TransformAxis {
                            axis: a / a.norm(),
                            coordinate: None,
                            function,
                        };
                    }
                }
            }
            // OpenSim orders a CustomJoint's coordinates (its Simbody mobilities) by first
            // appearance in rotation1..translation3 (CustomJoint::constructCoordinates,
            // issue #3191); coordinates on no axis keep their file order after them.
            if kind == JointKind::Custom {
                let rank = |n: &str| {
                    axis_coord_names
                        .iter()
                        .position(|a| a.as_deref() == Some(n))
                        .unwrap_or(6)
                };
                coord_nodes.sort_by_key(|(n, _)| rank(n));
            }
            raw.push(RawJoint {
                joint: Joint {
                    name: jname.to_string(),
                    kind,
                    parent_body,
                    child_body,
                    child_frame_name: last_component(text(cf)).to_string(),
                    parent_frame,
                    child_frame,
                    coordinates: Vec::new(),
                    axes,
                },
                coord_nodes,
                axis_coord_names,
            });
        }

        // Tree order: stable, parents first; check each body has exactly one inboard joint.
        let nb = bodies.len();
        let mut inboard: Vec<Option<usize>> = vec![None; nb];
        for (k, r) in raw.iter().enumerate() {
            if let Some(prev) = inboard[r.joint.child_body] {
                return Err(OsimError::Data {
                    source_name: file.into(),
                    message: format!(
                        "body '{}' is the child of both joint '{}' and joint '{}' (closed loops are not supported)",
                        bodies[r.joint.child_body].name, raw[prev].joint.name, r.joint.name
                    ),
                });
            }
            inboard[r.joint.child_body] = Some(k);
        }
        for (b, ib) in inboard.iter().enumerate().skip(1) {
            if ib.is_none() {
                return Err(OsimError::Data {
                    source_name: file.into(),
                    message: format!(
                        "body '{}' has no joint connecting it to the tree",
                        bodies[b].name
                    ),
                });
            }
        }
        let mut placed = vec![false; nb];
        placed[0] = true;
        let mut order = Vec::with_capacity(raw.len());
        let mut done = vec![false; raw.len()];
        while order.len() < raw.len() {
            let before = order.len();
            for (k, r) in raw.iter().enumerate() {
                if !done[k] && placed[r.joint.parent_body] {
                    done[k] = true;
                    placed[r.joint.child_body] = true;
                    order.push(k);
                }
            }
            if order.len() == before {
                return Err(OsimError::Data {
                    source_name: file.into(),
                    message: "joints do not form a tree rooted at ground".into(),
                });
            }
        }
        let mut joints = Vec::with_capacity(raw.len());
        let mut coordinates: Vec<Coordinate> = Vec::new();
        let mut raw_opt: Vec<Option<RawJoint>> = raw.into_iter().map(Some).collect();
        for k in order {
            let mut r = raw_opt[k].take().expect("each joint placed once");
            let ji = joints.len();
            let mut local = HashMap::new();
            for (cname, mut c) in r.coord_nodes.drain(..) {
                if coordinates.iter().any(|o| o.name == cname) {
                    return Err(OsimError::Data {
                        source_name: file.into(),
                        message: format!("coordinate name '{cname}' is used twice"),
                    });
                }
                c.joint = ji;
                local.insert(cname, coordinates.len());
                r.joint.coordinates.push(coordinates.len());
                coordinates.push(c);
            }
            for s in 0..6 {
                if let Some(cn) = &r.axis_coord_names[s] {
                    let ci = local[cn];
                    r.joint.axes[s].coordinate = Some(ci);
                } else if !r.joint.axes[s].function.is_constant() {
                    // A non-constant function without an argument is evaluated at 0 by OpenSim.
                    let v = r.joint.axes[s].function.value(0.0);
                    r.joint.axes[s].function = Function::Constant(v);
                }
            }
            for &ci in &r.joint.coordinates {
                coordinates[ci].motion_type = crate::joints::motion_type(&r.joint.axes, ci);
            }
            joints.push(r.joint);
        }
        let coord_index: HashMap<String, usize> = coordinates
            .iter()
            .enumerate()
            .map(|(i, c)| (c.name.clone(), i))
            .collect();

        let resolve_global = |path: &str, at: Node| -> Result<(usize, Transform)> {
            let p = path.trim();
            if let Some(&(b, t)) = global_frames.get(p) {
                return Ok((b, t));
            }
            let last = last_component(p);
            if let Some(&b) = body_index.get(last) {
                return Ok((b, Transform::identity()));
            }
            Err(cx.invalid(
                at,
                format!("frame '{p}' not found among bodies and joint frames"),
            ))
        };
        let coord_of = |path: &str, at: Node| -> Result<usize> {
            coord_index
                .get(last_component(path))
                .copied()
                .ok_or_else(|| cx.invalid(at, format!("coordinate '{path}' not found")))
        };

        // Markers.
        let mut markers = Vec::new();
        if let Some(ms) = child(m, "MarkerSet").and_then(|x| child(x, "objects")) {
            for mk in elements(ms) {
                let pf = req(&cx, mk, "socket_parent_frame")?;
                let (body, t) = resolve_global(text(pf), pf)?;
                markers.push(Marker {
                    name: mk.attribute("name").unwrap_or("").to_string(),
                    body,
                    location: t.apply(&vec3(&cx, mk, "location")?),
                    fixed: boolean(&cx, mk, "fixed", false)?,
                });
            }
        }

        // Forces: muscles and coordinate actuators as data, everything else reported.
        let mut muscles = Vec::new();
        let mut coordinate_actuators = Vec::new();
        let mut force_names = Vec::new();
        let mut blockers = Vec::new();
        let block = |n: Node, msg: &str, id: bool, so: bool| Blocker {
            warning: cx.warn(n, msg),
            changes_id: id,
            changes_so: so,
        };
        let force_set = child(m, "ForceSet");
        let force_defaults = force_set.and_then(|x| child(x, "defaults"));
        if let Some(fs) = force_set.and_then(|x| child(x, "objects")) {
            for f in elements(fs) {
                let tag = f.tag_name().name();
                force_names.push(f.attribute("name").unwrap_or("").to_string());
                let kind = match tag {
                    "Millard2012EquilibriumMuscle" => MuscleKind::Millard2012Equilibrium,
                    "Thelen2003Muscle" => MuscleKind::Thelen2003,
                    "CoordinateActuator" => {
                        if let Some(a) =
                            coordinate_actuator(&cx, f, force_defaults, &coord_index, &mut warnings)?
                        {
                            coordinate_actuators.push(a);
                        }
                        continue;
                    }
                    t if !boolean(&cx, f, "appliesForce", true)?
                        || boolean(&cx, f, "isDisabled", false)? =>
                    {
                        warnings.push(cx.warn(f, format!("<{t}> disabled (appliesForce false); ignored")));
                        continue;
                    }
                    t if t.contains("Muscle") => {
                        blockers.push(block(
                            f,
                            "muscle model not modelled (inverse \
                                 dynamics excludes muscles; static optimization would lack it)",
                            false,
                            true,
                        ));
                        continue;
                    }
                    t if t.ends_with("Actuator") => {
                        blockers.push(block(
                            f,
                            "not supported as a model force: zero force in inverse \
                                 dynamics (no controls), but static optimization with the \
                                 model's force set would use it",
                            false,
                            true,
                        ));
                        continue;
                    }
                    _ => {
                        blockers.push(block(
                            f,
                            "this force element is not modelled \
                                 and OpenSim applies it in inverse dynamics and static \
                                 optimization",
                            true,
                            true,
                        ));
                        continue;
                    }
                };
                muscles.push(parse_muscle(
                    &cx,
                    f,
                    kind,
                    &resolve_global,
                    &coord_of,
                    &wrap_objects,
                    &mut warnings,
                )?);
            }
        }
        // Constraints: couplers modelled; OpenSim's ID ignores every constraint, SO does not.
        let mut couplers = Vec::new();
        if let Some(s) = child(m, "ConstraintSet").and_then(|x| child(x, "objects")) {
            for e in elements(s) {
                let tag = e.tag_name().name();
                let enforced =
                    boolean(&cx, e, "isEnforced", true)? && !boolean(&cx, e, "isDisabled", false)?;
                if !enforced {
                    warnings.push(cx.warn(e, format!("<{tag}> not enforced; ignored")));
                    continue;
                }
                if tag == "CoordinateCouplerConstraint" {
                    couplers.push(parse_coupler(&cx, e, &coord_index)?);
                } else {
                    blockers.push(block(
                        e,
                        "constraint not modelled (inverse \
                             dynamics ignores constraints as OpenSim does; static optimization \
                             would need it)",
                        false,
                        true,
                    ));
                }
            }
        }
        for (k, a) in couplers.iter().enumerate() {
            if couplers[..k].iter().any(|b| b.dependent == a.dependent)
                || couplers.iter().any(|b| b.independent == a.dependent)
            {
                return Err(OsimError::Unsupported {
                    file: file.into(),
                    line: a.line,
                    element: "CoordinateCouplerConstraint".into(),
                    name: a.name.clone(),
                    message: format!(
                        "coordinate '{}' is dependent in more than one coupler or is itself \
                         an independent coordinate (chained couplers are not supported)",
                        coordinates[a.dependent].name
                    ),
                });
            }
        }
        for (set, what) in [
            ("ContactGeometrySet", "contact geometry ignored (no contact force uses it)"),
            ("ControllerSet", "controller ignored (controls do not enter ID or SO)"),
            ("ProbeSet", "probe ignored (outputs only)"),
            ("ComponentSet", "component ignored"),
        ] {
            if let Some(s) = child(m, set).and_then(|x| child(x, "objects")) {
                for e in elements(s) {
                    warnings.push(cx.warn(e, what));
                }
            }
        }
        let _ = version;
        Ok(OsimModel {
            name: m.attribute("name").unwrap_or("").to_string(),
            gravity,
            bodies,
            joints,
            coordinates,
            markers,
            muscles,
            wrap_objects,
            couplers,
            coordinate_actuators,
            force_names,
            warnings,
            blockers,
        })
    }

    /// `Ok` if every element of the file that `analysis` depends on is modelled; otherwise
    /// an [`OsimError::Unsupported`] naming the first such element (its tag, name, line and
    /// "not supported").
    pub fn check_supported(&self, analysis: Analysis) -> Result<()> {
        let b = self.blockers.iter().find(|b| match analysis {
            Analysis::InverseDynamics => b.changes_id,
            Analysis::StaticOptimization => b.changes_so,
        });
        match b {
            None => Ok(()),
            Some(b) => Err(OsimError::Unsupported {
                file: format!("model '{}'", self.name),
                line: b.warning.line,
                element: b.warning.element.clone(),
                name: b.warning.name.clone(),
                message: format!(
                    "{} (the model has {} such element(s); see OsimModel::blockers)",
                    b.warning.message,
                    self.blockers.len()
                ),
            }),
        }
    }

    /// Whether coordinate `c` is constrained in OpenSim's sense (`Coordinate::isConstrained`:
    /// locked, prescribed, or the dependent coordinate of an enforced coupler); OpenSim's
    /// static optimization does not balance constrained coordinates.
    pub fn is_constrained(&self, c: usize) -> bool {
        let k = &self.coordinates[c];
        k.locked || k.prescribed || self.couplers.iter().any(|p| p.dependent == c)
    }

    /// Index of the coordinate called `name`.
    pub fn coordinate_index(&self, name: &str) -> Option<usize> {
        self.coordinates.iter().position(|c| c.name == name)
    }

    /// Index of the body called `name`.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// Default coordinate values.
    pub fn default_q(&self) -> Vec<f64> {
        self.coordinates.iter().map(|c| c.default_value).collect()
    }
}


fn parse_muscle(
    cx: &Ctx,
    f: Node,
    kind: MuscleKind,
    resolve: &dyn Fn(&str, Node) -> Result<(usize, Transform)>,
    coord_of: &dyn Fn(&str, Node) -> Result<usize>,
    wrap_objects: &[WrapObject],
    warnings: &mut Vec<Warning>,
) -> Result<Muscle> {
    let name = f.attribute("name").unwrap_or("").to_string();
    let mut params = BTreeMap::new();
    let skip = [
        "max_isometric_force",
        "optimal_fiber_length",
        "tendon_slack_length",
        "pennation_angle_at_optimal",
        "max_contraction_velocity",
    ];
    for e in elements(f) {
        let tag = e.tag_name().name();
        if skip.contains(&tag) {
            continue;
        }
        if tag.ends_with("Curve") {
            for p in elements(e) {
                if let Ok(v) = text(p).parse::<f64>() {
                    params.insert(format!("{tag}.{}", p.tag_name().name()), v);
                }
            }
        } else if let Ok(v) = text(e).parse::<f64>() {
            params.insert(tag.to_string(), v);
        }
    }
    let gp = req(cx, f, "GeometryPath")?;
    let wraps = crate::wrap::parse_path_wraps(gp, wrap_objects, cx.file, &|n| cx.line(n), &name)?;
    for w in &wraps {
        let wo = &wrap_objects[w.wrap_object];
        if let crate::wrap::WrapShape::Unsupported { kind } = &wo.shape {
            warnings.push(Warning {
                line: wo.line,
                element: kind.clone(),
                name: wo.name.clone(),
                message: format!("wrap object of muscle '{name}' not computed: its path cannot be evaluated"),
            });
        }
    }
    let mut path = Vec::new();
    let pps = child(gp, "PathPointSet").and_then(|x| child(x, "objects"));
    for p in pps.iter().flat_map(|n| elements(*n)) {
        let pf = req(cx, p, "socket_parent_frame")?;
        let (body, frame) = resolve(text(pf), pf)?;
        let pname = p.attribute("name").unwrap_or("").to_string();
        let (location, kind) = match p.tag_name().name() {
            "PathPoint" => (vec3(cx, p, "location")?, PathPointKind::Fixed),
            "ConditionalPathPoint" => {
                let sc = req(cx, p, "socket_coordinate")?;
                let r = nums(cx, req(cx, p, "range")?)?;
                if r.len() != 2 {
                    return Err(cx.invalid(p, "range needs 2 numbers"));
                }
                (
                    vec3(cx, p, "location")?,
                    PathPointKind::Conditional {
                        coordinate: coord_of(text(sc), sc)?,
                        range: [r[0], r[1]],
                    },
                )
            }
            "MovingPathPoint" => {
                let mut xyz: Vec<(Option<usize>, Function)> = Vec::new();
                for ax in ["x", "y", "z"] {
                    let loc = req(cx, p, &format!("{ax}_location"))?;
                    let fnode = elements(loc)
                        .next()
                        .ok_or_else(|| cx.invalid(loc, "empty location function"))?;
                    let func = function_node(cx, fnode)?;
                    let c = match child(p, &format!("socket_{ax}_coordinate")) {
                        Some(s) if !text(s).is_empty() => Some(coord_of(text(s), s)?),
                        _ => None,
                    };
                    xyz.push((c, func));
                }
                let z = xyz.pop().expect("3");
                let y = xyz.pop().expect("3");
                let x = xyz.pop().expect("3");
                (
                    Vector3::zeros(),
                    PathPointKind::Moving {
                        xyz: Box::new([x, y, z]),
                    },
                )
            }
            other => {
                return Err(OsimError::Unsupported {
                    file: cx.file.into(),
                    line: cx.line(p),
                    element: other.into(),
                    name: pname,
                    message: "supported: PathPoint, ConditionalPathPoint, MovingPathPoint".into(),
                })
            }
        };
        path.push(PathPoint {
            name: pname,
            body,
            frame,
            location,
            kind,
        });
    }
    if path.len() < 2 {
        return Err(cx.invalid(
            f,
            format!("muscle path has {} points, needs at least 2", path.len()),
        ));
    }
    let mus = Muscle {
        name,
        kind,
        line: cx.line(f),
        applies_force: boolean(cx, f, "appliesForce", true)?,
        max_isometric_force: num(cx, f, "max_isometric_force")?,
        optimal_fiber_length: num(cx, f, "optimal_fiber_length")?,
        tendon_slack_length: num(cx, f, "tendon_slack_length")?,
        pennation_angle_at_optimal: num_or(cx, f, "pennation_angle_at_optimal", 0.0)?,
        max_contraction_velocity: num_or(cx, f, "max_contraction_velocity", 10.0)?,
        params,
        path,
        wraps,
    };
    if mus.max_isometric_force < 0.0
        || mus.optimal_fiber_length <= 0.0
        || mus.tendon_slack_length < 0.0
    {
        return Err(cx.invalid(f, "muscle needs max_isometric_force >= 0, optimal_fiber_length > 0, tendon_slack_length >= 0"));
    }
    Ok(mus)
}

fn parse_coupler(
    cx: &Ctx,
    e: Node,
    coord_index: &HashMap<String, usize>,
) -> Result<CoordinateCoupler> {
    let name = e.attribute("name").unwrap_or("").to_string();
    let ind: Vec<String> = child(e, "independent_coordinate_names")
        .map(|c| text(c).split_whitespace().map(str::to_string).collect())
        .unwrap_or_default();
    if ind.len() != 1 {
        return Err(OsimError::Unsupported {
            file: cx.file.into(),
            line: cx.line(e),
            element: "CoordinateCouplerConstraint".into(),
            name,
            message: format!(
                "{} independent coordinates {ind:?}: only couplers of one independent \
                 coordinate are supported",
                ind.len()
            ),
        });
    }
    let dep_node = req(cx, e, "dependent_coordinate_name")?;
    let find = |n: &str, at: Node| {
        coord_index
            .get(n)
            .copied()
            .ok_or_else(|| cx.invalid(at, format!("coordinate '{n}' not found in the model")))
    };
    let dependent = find(text(dep_node), dep_node)?;
    let independent = find(&ind[0], e)?;
    if dependent == independent {
        return Err(cx.invalid(e, "dependent and independent coordinate are the same"));
    }
    let fnode = req(cx, e, "coupled_coordinates_function")?;
    let f = elements(fnode)
        .next()
        .ok_or_else(|| cx.invalid(fnode, "empty coupled_coordinates_function"))?;
    Ok(CoordinateCoupler {
        name,
        line: cx.line(e),
        dependent,
        independent,
        function: function_node(cx, f)?,
        scale: num_or(cx, e, "scale_factor", 1.0)?,
    })
}

/// A model `CoordinateActuator` (properties missing from the element come from the
/// ForceSet's `<defaults>` entry of that type, as OpenSim reads them); `None` if disabled.
fn coordinate_actuator(
    cx: &Ctx,
    f: Node,
    defaults: Option<Node>,
    coord_index: &HashMap<String, usize>,
    warnings: &mut Vec<Warning>,
) -> Result<Option<Actuator>> {
    let def = defaults.and_then(|d| child(d, "CoordinateActuator"));
    let prop = |tag: &str| child(f, tag).or_else(|| def.and_then(|d| child(d, tag)));
    let value = |tag: &str, default: f64| -> Result<f64> {
        match prop(tag) {
            None => Ok(default),
            Some(n) => parse_control_value(text(n))
                .ok_or_else(|| cx.invalid(n, format!("<{tag}> '{}' is not a number", text(n)))),
        }
    };
    let flag = |tag: &str, default: bool| -> Result<bool> {
        match prop(tag) {
            None => Ok(default),
            Some(n) => match text(n) {
                "true" | "1" => Ok(true),
                "false" | "0" => Ok(false),
                t => Err(cx.invalid(n, format!("<{tag}> '{t}': expected true or false"))),
            },
        }
    };
    if !flag("appliesForce", true)? || flag("isDisabled", false)? {
        warnings.push(cx.warn(f, "CoordinateActuator disabled (appliesForce false); ignored"));
        return Ok(None);
    }
    let cnode = prop("coordinate").ok_or_else(|| cx.invalid(f, "missing <coordinate>"))?;
    let cname = text(cnode);
    let coordinate = *coord_index
        .get(cname)
        .ok_or_else(|| cx.invalid(cnode, format!("coordinate '{cname}' not found in the model")))?;
    let optimal_force = value("optimal_force", 1.0)?;
    if !(optimal_force > 0.0 && optimal_force.is_finite()) {
        return Err(cx.invalid(f, format!("optimal_force {optimal_force}: expected > 0")));
    }
    let lo = value("min_control", f64::NEG_INFINITY)?;
    let hi = value("max_control", f64::INFINITY)?;
    if lo.is_nan() || hi.is_nan() || lo > hi {
        return Err(cx.invalid(f, format!("min_control {lo} > max_control {hi}")));
    }
    Ok(Some(Actuator {
        name: f.attribute("name").unwrap_or("").to_string(),
        kind: ActuatorKind::Coordinate { coordinate },
        optimal_force,
        control_range: [lo, hi],
    }))
}

/// A control bound as OpenSim writes it: a number, `Inf`/`inf`/`infinity` with sign, or NaN
/// refused.
pub(crate) fn parse_control_value(t: &str) -> Option<f64> {
    let t = t.trim();
    let (neg, body) = match t.strip_prefix('-') {
        Some(b) => (true, b),
        None => (false, t.strip_prefix('+').unwrap_or(t)),
    };
    let v = if body.eq_ignore_ascii_case("inf") || body.eq_ignore_ascii_case("infinity") {
        f64::INFINITY
    } else {
        let v: f64 = body.parse().ok()?;
        if !v.is_finite() {
            return None;
        }
        v
    };
    Some(if neg { -v } else { v })
}

/// OpenSim writes some nested property objects with C++-qualified tag names such as
/// `<HuntCrossleyForce::ContactParametersSet>`, which its own XML reader accepts but which are
/// not XML names. They are renamed `HuntCrossleyForce__ContactParametersSet` (same length, so
/// line numbers are kept) before parsing; nothing this crate reads has such a name.
fn qualified_tag_names(xml: &str) -> std::borrow::Cow<'_, str> {
    if !xml.contains("::") {
        return std::borrow::Cow::Borrowed(xml);
    }
    let mut b = xml.as_bytes().to_vec();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'<' {
            let mut j = i + 1;
            if j < b.len() && b[j] == b'/' {
                j += 1;
            }
            if j < b.len() && (b[j].is_ascii_alphabetic() || b[j] == b'_') {
                while j < b.len()
                    && (b[j].is_ascii_alphanumeric() || matches!(b[j], b'_' | b':' | b'-' | b'.'))
                {
                    if b[j] == b':' && j + 1 < b.len() && b[j + 1] == b':' {
                        b[j] = b'_';
                        b[j + 1] = b'_';
                        j += 1;
                    }
                    j += 1;
                }
            }
            i = j.max(i + 1);
        } else {
            i += 1;
        }
    }
    // Only ASCII ':' bytes were replaced by ASCII '_', so the text is still UTF-8.
    std::borrow::Cow::Owned(String::from_utf8(b).unwrap_or_else(|_| xml.to_string()))
}
