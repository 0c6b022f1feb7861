//! `myodyn demo`: the embedded default trial — seed 003's leg raising, generated from a smooth
//! prescribed motion of a rigid `leg3` — analysed with both formulations.

use crate::output::{self, OutputOptions};
use crate::planar::{analyse, Formulation, PlanarTrial, Processing};
use crate::Result;
use myodyn_dynamics::planar::rigid::{point_kinematics, RigidState};
use myodyn_dynamics::planar::{projection, JointLoads, PointKinematics, SegmentKinematics};
use myodyn_model::builtin::leg3_spec;
use myodyn_model::PlanarModel;
use myodyn_signal::DiffScheme;
use serde_json::json;
use std::f64::consts::PI;
use std::path::Path;

/// Subject of the demo (seed 003: 70 kg, 1.80 m).
pub const DEMO_MASS: f64 = 70.0;
/// Segment lengths of the demo leg (m): hip–knee, knee–ankle, ankle–toe.
pub const DEMO_LENGTHS: [f64; 3] = [0.44, 0.44, 0.15];
/// Duration (s) and rate (Hz) of the demo trial.
pub const DEMO_DURATION: f64 = 1.2;
/// Sampling rate of the demo trial, Hz.
pub const DEMO_RATE: f64 = 100.0;

/// The prescribed motion at time `t`: hip drift and absolute segment angles with exact
/// derivatives. Leg raising: the thigh flexes 63° and returns, the knee flexes up to 66°.
pub fn leg_raise(t: f64) -> RigidState {
    let w = 2.0 * PI / DEMO_DURATION;
    let s = 0.5 * (1.0 - (w * t).cos());
    let sd = 0.5 * w * (w * t).sin();
    let sdd = 0.5 * w * w * (w * t).cos();
    let (f, fd, fdd) = (0.2 * (w * t).sin(), 0.2 * w * (w * t).cos(), -0.2 * w * w * (w * t).sin());
    let th1 = [-PI / 2.0 + 1.1 * s, 1.1 * sd, 1.1 * sdd];
    let th2 = [th1[0] - 0.15 - 1.0 * s, th1[1] - sd, th1[2] - sdd];
    let th3 = [th2[0] + PI / 2.0 + f, th2[1] + fd, th2[2] + fdd];
    RigidState {
        root: [[0.02 * s, 0.90 + 0.01 * s], [0.02 * sd, 0.01 * sd], [0.02 * sdd, 0.01 * sdd]],
        theta: vec![th1[0], th2[0], th3[0]],
        omega: vec![th1[1], th2[1], th3[1]],
        alpha: vec![th1[2], th2[2], th3[2]],
    }
}

/// The demo model: leg3 with Dempster/Winter parameters for 70 kg and the demo lengths.
pub fn demo_model() -> Result<PlanarModel> {
    leg3_spec().resolve(DEMO_MASS, &DEMO_LENGTHS).map_err(|e| err!("{e}"))
}

/// The demo trial as landmark trajectories (exactly rigid).
pub fn demo_trial(model: &PlanarModel) -> PlanarTrial {
    let n = (DEMO_DURATION * DEMO_RATE).round() as usize + 1;
    let time: Vec<f64> = (0..n).map(|i| i as f64 / DEMO_RATE).collect();
    let mut landmarks = vec![Vec::with_capacity(n); model.points.len()];
    let mut pk = PointKinematics::zeros(model.points.len());
    for &t in &time {
        point_kinematics(model, &leg_raise(t), &mut pk);
        for (k, r) in pk.r.iter().enumerate() {
            landmarks[k].push(*r);
        }
    }
    PlanarTrial { source: "demo: leg raising (seed 003), generated".into(), rate_hz: DEMO_RATE, time, landmarks, labels: model.points.clone() }
}

/// Write the demo trial as a TRC file (mm, X forward, Y up, Z = 0).
pub fn write_trial_trc(trial: &PlanarTrial, path: &Path) -> Result<()> {
    let ms = myodyn_mocap::MarkerSet {
        source: path.to_path_buf(),
        rate_hz: trial.rate_hz,
        frame_numbers: (1..=trial.time.len() as i64).collect(),
        time: trial.time.clone(),
        labels: trial.labels.clone(),
        positions: trial.landmarks.iter().map(|v| v.iter().map(|p| [p[0], p[1], 0.0]).collect()).collect(),
        file_units: "mm".into(),
    };
    myodyn_mocap::trc::write(path, &ms, "mm").map_err(|e| err!("{e}"))
}

/// Exact inverse dynamics of the demo motion (analytic derivatives), per frame.
pub fn exact_loads(model: &PlanarModel, time: &[f64]) -> Result<Vec<JointLoads>> {
    let mut data = projection::ProjectionData::new(model);
    let mut pk = PointKinematics::zeros(model.points.len());
    let mut sk = SegmentKinematics::zeros(model.n_segments());
    let mut out = Vec::with_capacity(time.len());
    for &t in time {
        point_kinematics(model, &leg_raise(t), &mut pk);
        sk.fill_from_points(model, &pk);
        let mut l = JointLoads::zeros(model.n_segments());
        projection::inverse_dynamics(model, &mut data, &sk, &[], &mut l)?;
        out.push(l);
    }
    Ok(out)
}

/// Run the demo; returns the printed report.
pub fn run(out: &Path) -> Result<String> {
    let model = demo_model()?;
    let spec = {
        let mut s = leg3_spec();
        for (seg, l) in s.segments.iter_mut().zip(DEMO_LENGTHS) {
            seg.length = Some(l);
        }
        s
    };
    let trial = demo_trial(&model);
    // the folder: new, empty, or a previous demo's (its entries are replaced); anything
    // else is left alone
    if out.exists() {
        if !out.is_dir() {
            bail!(Input, "demo --out {}: exists and is not a folder; give a new or empty folder", out.display());
        }
        let other: Vec<String> = std::fs::read_dir(out)
            .map_err(|e| err!(Input, "demo --out {}: {e}", out.display()))?
            .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
            .filter(|n| !matches!(n.as_str(), "leg_raise.trc" | "natural" | "projection" | "forward_exact" | "forward_natural" | "forward_projection"))
            .collect();
        if !other.is_empty() {
            bail!(Input, "demo --out {}: the folder holds other files ({}) and is not a previous demo's output; give a new or empty folder", out.display(), other.join(", "));
        }
    }
    std::fs::create_dir_all(out).map_err(|e| err!(Input, "demo --out {}: {e}", out.display()))?;
    write_trial_trc(&trial, &out.join("leg_raise.trc"))?;
    let proc_ = Processing { marker_cutoff_hz: None, order: 2, scheme: DiffScheme::Central5 };
    let exact = exact_loads(&model, &trial.time)?;
    let mut results = Vec::new();
    for f in [Formulation::Natural, Formulation::Projection] {
        let r = analyse(&spec, DEMO_MASS, &trial, None, f, &proc_)?;
        let mut set = myodyn_report::OutputSet::new(&out.join(f.name()))?;
        output::stage(&r, &mut set, OutputOptions { clinical: true, plots: true }, json!({"trial": "demo leg raise (seed 003), exactly rigid, generated; no filtering; 5-point differences", "warnings": []}))?;
        set.commit()?;
        results.push(r);
    }
    let mut s = String::new();
    s.push_str(&format!(
        "myodyn demo: leg raising (seed 003), leg3, {} kg, {} frames at {} Hz\n\n",
        DEMO_MASS,
        trial.time.len(),
        DEMO_RATE
    ));
    s.push_str("joint    peak |moment| N·m      max |natural − projection|   max |numerical − exact|\n");
    s.push_str("         natural  projection   moment N·m   reaction N     moment N·m\n");
    let nf = trial.time.len();
    for i in 0..model.n_segments() {
        let pk = |r: &crate::planar::PlanarResult| r.loads.iter().map(|l| l.torque[i].abs()).fold(0.0, f64::max);
        let dm = (0..nf).map(|f| (results[0].loads[f].torque[i] - results[1].loads[f].torque[i]).abs()).fold(0.0, f64::max);
        let dr = (0..nf)
            .map(|f| (0..2).map(|c| (results[0].loads[f].reaction[i][c] - results[1].loads[f].reaction[i][c]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max);
        // interior frames: the end frames use one-sided differences
        let de = (2..nf - 2).map(|f| (results[1].loads[f].torque[i] - exact[f].torque[i]).abs()).fold(0.0, f64::max);
        s.push_str(&format!("{:<8} {:>7.3}  {:>10.3}   {:>10.2e}   {:>10.2e}     {:>10.2e}\n", model.segments[i].joint, pk(&results[0]), pk(&results[1]), dm, dr, de));
    }
    // Inverse → forward round trip (issue 5).
    s.push_str(&crate::forward::demo_round_trip(&model, &trial, &exact, &results, out)?);
    s.push_str(&format!("\nwritten: {}/leg_raise.trc, {}/natural/, {}/projection/ (CSV tables, SVG plots, summary.json)\n", out.display(), out.display(), out.display()));
    Ok(s)
}
