//! The study's `[forward]` section and `myodyn forward`: forward dynamics after inverse dynamics
//! (issue 5, seed 003 §5), the inverse → forward round trip.
//!
//! `drive = "inverse"`: start from the first simulated frame's state (segment angles, rates and
//! the hip position/velocity of the inverse-dynamics kinematics) and integrate the model driven
//! by the joint torques this study's inverse dynamics produced. With `root = "free"` (default,
//! seed 003) the hip point is free and loaded by the hip reaction inverse dynamics found; the
//! ground reaction is applied as measured (at the measured centre of pressure, only in frames
//! with contact). `drive = "passive"`: zero torques, no hip reaction (use with `root = "pinned"`).
//!
//! Torques and the hip reaction are interpolated by clamped cubic splines through the frames,
//! the ground reaction linearly (it switches at contact). Outputs: `forward_trajectory.csv`
//! (time, simulated landmark x/y in m, constraint violation in m), `forward_drift.json`
//! (simulated − measured landmark distance, m, per landmark and overall, at the end and the
//! maximum; integrator counters) and `forward_hip.svg` (measured vs simulated hip coordinates,
//! seed 003 Fig. 4).

use crate::planar::{GroundReaction, PlanarResult};
use crate::Result;
use myodyn_dynamics::forward::{simulate, Baumgarte, Drive, ForwardOptions, ForwardResult, Formulation, InitialState, Interpolation, PointLoadSeries, RootJoint, Series};
use myodyn_dynamics::planar::JointLoads;
use myodyn_model::PlanarModel;
use myodyn_report::plot::{figure, Panel, Series as PlotSeries};
use myodyn_report::{OutputSet, Table};
use serde::Deserialize;
use serde_json::json;
use std::path::Path;

/// `[forward]` in a study file.
#[derive(Debug, Clone, serde::Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ForwardSection {
    /// `"inverse"` (torques and hip reaction from this study's inverse dynamics) or `"passive"`.
    #[serde(default = "default_drive")]
    pub drive: String,
    /// `"natural"` (default) or `"projection"`.
    #[serde(default = "default_formulation")]
    pub formulation: String,
    /// `"free"` (default: free hip loaded by the hip reaction) or `"pinned"` (hip held still).
    #[serde(default = "default_root")]
    pub root: String,
    /// Relative tolerance of DOPRI5 (default 1e-8).
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    /// Absolute tolerance (m, rad, m/s, rad/s; default 1e-10).
    #[serde(default = "default_atol")]
    pub atol: f64,
    /// Start time (s); the simulation starts at the frame nearest to it (default: first frame).
    pub start: Option<f64>,
    /// End time (s), nearest frame (default: last frame).
    pub end: Option<f64>,
    /// Baumgarte stabilisation α = β = 10 s⁻¹ in the natural formulation (default true).
    #[serde(default = "yes")]
    pub baumgarte: bool,
    /// Projection onto the constraint manifold after each step (natural; default true).
    #[serde(default = "yes")]
    pub projection: bool,
}

fn default_drive() -> String {
    "inverse".into()
}
fn default_formulation() -> String {
    "natural".into()
}
fn default_root() -> String {
    "free".into()
}
fn default_rtol() -> f64 {
    1e-8
}
fn default_atol() -> f64 {
    1e-10
}
fn yes() -> bool {
    true
}

impl Default for ForwardSection {
    fn default() -> Self {
        Self { drive: default_drive(), formulation: default_formulation(), root: default_root(), rtol: default_rtol(), atol: default_atol(), start: None, end: None, baumgarte: true, projection: true }
    }
}

impl ForwardSection {
    /// Check the values; errors name the key and what is expected.
    pub fn validate(&self) -> Result<()> {
        if !matches!(self.drive.as_str(), "inverse" | "passive") {
            bail!("[forward] drive = \"{}\": expected \"inverse\" or \"passive\"", self.drive);
        }
        if !matches!(self.formulation.as_str(), "natural" | "projection") {
            bail!("[forward] formulation = \"{}\": expected \"natural\" or \"projection\"", self.formulation);
        }
        if !matches!(self.root.as_str(), "free" | "pinned") {
            bail!("[forward] root = \"{}\": expected \"free\" or \"pinned\"", self.root);
        }
        for (k, v) in [("rtol", self.rtol), ("atol", self.atol)] {
            if !(v.is_finite() && v > 0.0 && v < 1.0) {
                bail!("[forward] {k} = {v}: expected a tolerance in (0, 1)");
            }
        }
        Ok(())
    }
    fn options(&self, output_times: Vec<f64>) -> ForwardOptions {
        ForwardOptions {
            formulation: if self.formulation == "projection" { Formulation::Projection } else { Formulation::Natural },
            root: if self.root == "pinned" { RootJoint::Pinned } else { RootJoint::Free },
            rtol: self.rtol,
            atol: self.atol,
            baumgarte: self.baumgarte.then(Baumgarte::default),
            project: self.projection,
            output_times,
            ..Default::default()
        }
    }
}

/// A finished round trip.
#[derive(Debug, Clone)]
pub struct ForwardRun {
    /// Landmark names.
    pub landmarks: Vec<String>,
    /// Frame times simulated, s.
    pub time: Vec<f64>,
    /// Measured landmark positions per simulated frame, m.
    pub measured: Vec<Vec<[f64; 2]>>,
    /// The simulation (outputs at `time`).
    pub sim: ForwardResult,
    /// Final |simulated − measured| per landmark, m.
    pub final_drift: Vec<f64>,
    /// Max over the frames per landmark, m.
    pub max_drift: Vec<f64>,
    /// The section used.
    pub section: ForwardSection,
}

/// Landmark positions per frame from the inverse-dynamics kinematics (each basic point from the
/// first segment that has it as a landmark).
pub fn measured_points(model: &PlanarModel, r: &PlanarResult) -> Vec<Vec<[f64; 2]>> {
    r.kin
        .iter()
        .map(|k| {
            (0..model.points.len())
                .map(|p| {
                    let (i, s) = model.segments.iter().enumerate().find(|(_, s)| s.prox == p || s.dist == p).expect("every point is a segment landmark");
                    if s.prox == p {
                        k.prox[i]
                    } else {
                        k.dist[i]
                    }
                })
                .collect()
        })
        .collect()
}

/// Build the drive of `drive = "inverse"`: torques and the root-segment reactions (hip) from
/// `loads`, the ground reaction from `ground` (zero force outside contact).
pub fn inverse_drive(model: &PlanarModel, time: &[f64], loads: &[JointLoads], ground: Option<&GroundReaction>, with_root_force: bool) -> Result<Drive> {
    let nseg = model.n_segments();
    let tau: Vec<Vec<f64>> = (0..nseg).map(|i| loads.iter().map(|l| l.torque[i]).collect()).collect();
    let roots: Vec<usize> = (0..nseg).filter(|&i| model.segments[i].parent.is_none()).collect();
    let hip: Vec<Vec<f64>> = (0..2).map(|c| loads.iter().map(|l| roots.iter().map(|&i| l.reaction[i][c]).sum()).collect()).collect();
    let e = |e: myodyn_dynamics::forward::ForwardError| err!("{e}");
    let point_load = match ground {
        Some(g) => {
            let on = |f: usize| if g.contact[f] { 1.0 } else { 0.0 };
            let ch = vec![
                (0..time.len()).map(|f| on(f) * g.force[f][0]).collect(),
                (0..time.len()).map(|f| on(f) * g.force[f][1]).collect(),
                g.cop.iter().map(|p| p[0]).collect(),
                g.cop.iter().map(|p| p[1]).collect(),
                (0..time.len()).map(|f| on(f) * g.moment[f]).collect(),
            ];
            Some(PointLoadSeries { segment: g.segment, series: Series::new(time, &ch, Interpolation::Linear, "ground reaction").map_err(e)? })
        }
        None => None,
    };
    Ok(Drive {
        torque: Some(Series::new(time, &tau, Interpolation::Cubic, "joint torques").map_err(e)?),
        root_force: if with_root_force { Some(Series::new(time, &hip, Interpolation::Cubic, "hip reaction").map_err(e)?) } else { None },
        point_load,
    })
}

fn frame_near(time: &[f64], t: f64) -> usize {
    let mut best = 0;
    for (i, x) in time.iter().enumerate() {
        if (x - t).abs() < (time[best] - t).abs() {
            best = i;
        }
    }
    best
}

/// Simulate over frames `f0..=f1` of `time` and compare with `measured`.
#[allow(clippy::too_many_arguments)]
pub fn round_trip(model: &PlanarModel, time: &[f64], drive: &Drive, init: &InitialState, measured: &[Vec<[f64; 2]>], section: &ForwardSection, f0: usize, f1: usize) -> Result<ForwardRun> {
    section.validate()?;
    if f1 <= f0 || f1 >= time.len() {
        bail!("[forward]: the simulated window needs at least two frames (frames {} to {} of {})", f0 + 1, f1 + 1, time.len());
    }
    let times = time[f0..=f1].to_vec();
    let opts = section.options(times.clone());
    let sim = simulate(model, drive, init, times[0], times[times.len() - 1], &opts).map_err(|e| err!("{e}"))?;
    let np = model.points.len();
    let meas = measured[f0..=f1].to_vec();
    let dist = |k: usize, p: usize| (sim.points[k][p][0] - meas[k][p][0]).hypot(sim.points[k][p][1] - meas[k][p][1]);
    let final_drift = (0..np).map(|p| dist(times.len() - 1, p)).collect();
    let max_drift = (0..np).map(|p| (0..times.len()).map(|k| dist(k, p)).fold(0.0, f64::max)).collect();
    Ok(ForwardRun { landmarks: model.points.clone(), time: times, measured: meas, sim, final_drift, max_drift, section: section.clone() })
}

/// `[forward]` on an inverse-dynamics result.
pub fn run_forward(section: &ForwardSection, r: &PlanarResult, ground: Option<&GroundReaction>) -> Result<ForwardRun> {
    section.validate()?;
    let model = &r.model;
    let f0 = section.start.map_or(0, |t| frame_near(&r.time, t));
    let f1 = section.end.map_or(r.time.len() - 1, |t| frame_near(&r.time, t));
    let init = InitialState::from_segment_kinematics(model, &r.kin[f0]).map_err(|e| err!("{e}"))?;
    let drive = if section.drive == "inverse" { inverse_drive(model, &r.time, &r.loads, ground, section.root == "free")? } else { Drive::default() };
    round_trip(model, &r.time, &drive, &init, &measured_points(model, r), section, f0, f1)
}

impl ForwardRun {
    /// The `forward_drift.json` content.
    pub fn drift_json(&self) -> serde_json::Value {
        let per = |v: &[f64]| {
            let mut m: serde_json::Map<String, serde_json::Value> = self.landmarks.iter().zip(v).map(|(n, d)| (n.clone(), json!(d))).collect();
            m.insert("overall".into(), json!(v.iter().cloned().fold(0.0, f64::max)));
            serde_json::Value::Object(m)
        };
        let initial: Vec<f64> = (0..self.landmarks.len()).map(|p| (self.sim.points[0][p][0] - self.measured[0][p][0]).hypot(self.sim.points[0][p][1] - self.measured[0][p][1])).collect();
        let s = &self.section;
        json!({
            "units": "m: distance between simulated and measured landmark positions",
            "max_landmark_drift_m": per(&self.max_drift),
            "final_landmark_drift_m": per(&self.final_drift),
            "initial_landmark_offset_m": per(&initial),
            "initial_offset_note": "the simulated model is rigid with the trial's mean segment lengths; measured landmarks that are not exactly rigid already differ at the start",
            "steps": self.sim.stats.accepted_steps,
            "rejected_steps": self.sim.stats.rejected_steps,
            "rhs_evaluations": self.sim.stats.rhs_evaluations,
            "max_constraint_violation": self.sim.max_constraint_violation,
            "max_constraint_violation_before_projection": self.sim.max_violation_before_projection,
            "constraint_violation_units": "m: largest | |d| − L | over the segments (0 in the projection formulation, which has no constraints)",
            "start_s": self.time[0],
            "end_s": self.time[self.time.len() - 1],
            "frames": self.time.len(),
            "drive": s.drive, "formulation": s.formulation, "root": s.root, "rtol": s.rtol, "atol": s.atol,
            "integrator": "Dormand–Prince 5(4), SciPy RK45 step control (myodyn-ode)",
            "stabilisation": {"baumgarte_alpha_beta_per_s": if s.baumgarte && s.formulation == "natural" { json!(10.0) } else { json!(null) }, "projection": s.projection && s.formulation == "natural"},
            "interpolation": "torques and hip reaction: clamped cubic spline through the frames; ground reaction: linear, zero outside contact",
        })
    }

    /// Stage `forward_trajectory.csv`, `forward_drift.json` and (if `plots`) `forward_hip.svg`.
    pub fn stage(&self, out: &mut OutputSet, plots: bool) -> Result<()> {
        let mut t = Table::new("forward_trajectory", self.time.clone());
        for (p, n) in self.landmarks.iter().enumerate() {
            t.push(format!("{n}_x"), self.sim.points.iter().map(|r| r[p][0]).collect());
            t.push(format!("{n}_y"), self.sim.points.iter().map(|r| r[p][1]).collect());
        }
        t.push("constraint_violation", self.sim.violation.clone());
        out.write_csv("forward_trajectory.csv", &t)?;
        out.write_json("forward_drift.json", &self.drift_json())?;
        if plots {
            let cols: Vec<Vec<f64>> = (0..2).flat_map(|c| [self.measured.iter().map(|r| r[0][c]).collect::<Vec<f64>>(), self.sim.points.iter().map(|r| r[0][c]).collect()]).collect();
            let root = &self.landmarks[0];
            let panel = |c: usize, axis: &str| Panel {
                title: format!("{root} {axis}"),
                y_label: format!("{axis} (m)"),
                series: vec![
                    PlotSeries { label: "measured".into(), x: &self.time, y: &cols[2 * c], dashed: false },
                    PlotSeries { label: "simulated".into(), x: &self.time, y: &cols[2 * c + 1], dashed: true },
                ],
            };
            let p = out.staged_path("forward_hip.svg");
            figure(&p, &format!("Forward dynamics ({}, root {}): measured vs simulated {root}", self.section.formulation, self.section.root), "time (s)", &[panel(0, "x"), panel(1, "y")], &[])?;
        }
        Ok(())
    }

    /// One line per landmark: final and max drift.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        for (p, n) in self.landmarks.iter().enumerate() {
            s.push_str(&format!("  {n:<6} final {:>9.3} mm   max {:>9.3} mm\n", 1e3 * self.final_drift[p], 1e3 * self.max_drift[p]));
        }
        s.push_str(&format!(
            "  {} steps, {} rhs evaluations, max constraint violation {:.1e} m\n",
            self.sim.stats.accepted_steps, self.sim.stats.rhs_evaluations, self.sim.max_constraint_violation
        ));
        s
    }
}

/// The demo's round trip (`myodyn demo`): forward dynamics with a free hip driven (a) by the
/// exact inverse dynamics of the generated motion and (b) by the inverse dynamics each
/// formulation computed from the sampled landmarks (5-point differences). Writes
/// `forward_exact/` and `forward_<formulation>/` under `out`; returns the printed table.
pub fn demo_round_trip(model: &PlanarModel, trial: &crate::planar::PlanarTrial, exact: &[JointLoads], results: &[PlanarResult], out: &Path) -> Result<String> {
    let section = ForwardSection::default();
    let st = crate::demo::leg_raise(trial.time[0]);
    let init = InitialState { root_position: st.root[0], root_velocity: st.root[1], theta: st.theta, omega: st.omega };
    let measured: Vec<Vec<[f64; 2]>> = (0..trial.time.len()).map(|f| trial.landmarks.iter().map(|l| l[f]).collect()).collect();
    let drive = inverse_drive(model, &trial.time, exact, None, true)?;
    let mut runs = vec![("exact".to_string(), round_trip(model, &trial.time, &drive, &init, &measured, &section, 0, trial.time.len() - 1)?)];
    for r in results {
        runs.push((r.formulation.name().to_string(), run_forward(&section, r, None)?));
    }
    let mut s = format!(
        "\ninverse → forward round trip (seed 003 §5): free hip loaded by the hip reaction, natural coordinates, DOPRI5 rtol {:e}, {:.1} s\n",
        section.rtol,
        trial.time[trial.time.len() - 1] - trial.time[0]
    );
    s.push_str("torques from                final landmark drift (mm)                   steps   rhs\n");
    s.push_str(&format!("                            {}\n", model.points.iter().map(|p| format!("{p:>9}")).collect::<Vec<_>>().join(" ")));
    for (name, r) in &runs {
        let label = if name == "exact" { "exact (analytic)".to_string() } else { format!("ID {name} (numerical)") };
        s.push_str(&format!(
            "{label:<27} {}   {:>5} {:>5}\n",
            r.final_drift.iter().map(|d| format!("{:>9.4}", 1e3 * d)).collect::<Vec<_>>().join(" "),
            r.sim.stats.accepted_steps,
            r.sim.stats.rhs_evaluations
        ));
        let mut set = OutputSet::new(&out.join(format!("forward_{name}")))?;
        r.stage(&mut set, true)?;
        set.write_json("summary.json", &serde_json::json!({"warnings": [], "files": set.files().iter().cloned().chain(["summary.json".to_string()]).collect::<Vec<_>>()}))?;
        set.commit()?;
    }
    s.push_str(&format!("written: {}/forward_exact/, forward_natural/, forward_projection/ (forward_trajectory.csv, forward_drift.json, forward_hip.svg)\n", out.display()));
    Ok(s)
}
