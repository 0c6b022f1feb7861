//! The planar pipeline behind `myodyn run` and `myodyn demo`: landmarks and ground reactions →
//! filtered kinematics → inverse dynamics (natural or projection formulation) → tables, plots
//! and `summary.json`.
//!
//! Data flow (each stage reads only the previous one):
//! `markers (m, lab)` → landmark trajectories in the plane → low-pass (zero-lag Butterworth) →
//! [projection] per-segment `p = [x_C, y_C, θ]` from each segment's own two landmarks, central
//! differences of `p` | [natural] kinematic consistency (constant segment lengths, per-frame least
//! squares), central differences of the basic points → inverse dynamics per frame → outputs.

use crate::Result;
use myodyn_dynamics::planar::{natural, projection, JointLoads, PointKinematics, PointLoad, SegmentKinematics};
use myodyn_model::planar::{InertiaSpec, MassSpec, PlanarSpec};
use myodyn_model::PlanarModel;
use myodyn_signal::DiffScheme;
use serde_json::json;

/// Which formulation to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Formulation {
    /// Natural coordinates (seed 003).
    Natural,
    /// Projection with D and E (seeds 000/001).
    Projection,
}

impl Formulation {
    /// Parse "natural" / "projection".
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "natural" => Ok(Self::Natural),
            "projection" => Ok(Self::Projection),
            _ => bail!("formulation \"{s}\": expected \"natural\" or \"projection\""),
        }
    }
    /// Name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Natural => "natural",
            Self::Projection => "projection",
        }
    }
}

/// Landmark trajectories of a trial in the model plane (m), one per model point.
#[derive(Debug, Clone)]
pub struct PlanarTrial {
    /// Where the data came from (for messages and the summary).
    pub source: String,
    /// Sampling rate, Hz.
    pub rate_hz: f64,
    /// Time, s.
    pub time: Vec<f64>,
    /// `landmarks[point][frame]`, in the order of `PlanarSpec::landmarks()`.
    pub landmarks: Vec<Vec<[f64; 2]>>,
    /// Marker label used for each landmark.
    pub labels: Vec<String>,
}

/// Ground reaction per marker frame (ground axes; N, m, N·m).
#[derive(Debug, Clone)]
pub struct GroundReaction {
    /// Segment index it acts on.
    pub segment: usize,
    /// Force x, y.
    pub force: Vec<[f64; 2]>,
    /// Centre of pressure x, y.
    pub cop: Vec<[f64; 2]>,
    /// Free moment about z.
    pub moment: Vec<f64>,
    /// Whether the segment is in contact (vertical force above the threshold).
    pub contact: Vec<bool>,
    /// Threshold used, N.
    pub threshold_n: f64,
    /// Description for the summary.
    pub source: String,
}

/// Processing options.
#[derive(Debug, Clone)]
pub struct Processing {
    /// Marker low-pass cut-off, Hz (None: no filtering).
    pub marker_cutoff_hz: Option<f64>,
    /// Filter order (of the design; run forward and backward).
    pub order: usize,
    /// Finite-difference scheme.
    pub scheme: DiffScheme,
}

/// Everything a run produced, before writing.
#[derive(Debug, Clone)]
pub struct PlanarResult {
    /// Resolved model.
    pub model: PlanarModel,
    /// Formulation used.
    pub formulation: Formulation,
    /// Time, s.
    pub time: Vec<f64>,
    /// Loads per frame.
    pub loads: Vec<JointLoads>,
    /// Segment kinematics per frame (of the formulation's processed landmarks).
    pub kin: Vec<SegmentKinematics>,
    /// Support flags per frame.
    pub contact: Vec<bool>,
    /// Summary facts gathered on the way.
    pub facts: serde_json::Map<String, serde_json::Value>,
}

/// Apply study overrides to a built-in spec.
pub fn apply_overrides(spec: &mut PlanarSpec, overrides: &std::collections::BTreeMap<String, crate::study::SegmentOverride>) -> Result<()> {
    for (name, o) in overrides {
        let Some(seg) = spec.segments.iter_mut().find(|s| &s.name == name) else {
            bail!(
                "[model.segments.{name}]: model '{}' has no segment '{name}'; its segments are: {}",
                spec.name,
                spec.segments.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", ")
            );
        };
        if let Some(m) = o.mass {
            seg.mass = MassSpec::Kg(m);
        }
        if let Some(c) = o.com {
            seg.com = c;
        }
        if let Some(j) = o.inertia {
            seg.inertia = InertiaSpec::KgM2(j);
        }
        if let Some(l) = o.length {
            seg.length = Some(l);
        }
    }
    Ok(())
}

/// Unwrap an angle series so that successive samples differ by less than π.
pub fn unwrap(v: &mut [f64]) {
    for i in 1..v.len() {
        let mut d = v[i] - v[i - 1];
        while d > std::f64::consts::PI {
            v[i] -= 2.0 * std::f64::consts::PI;
            d -= 2.0 * std::f64::consts::PI;
        }
        while d < -std::f64::consts::PI {
            v[i] += 2.0 * std::f64::consts::PI;
            d += 2.0 * std::f64::consts::PI;
        }
    }
}

fn filter(x: &[f64], fs: f64, p: &Processing, what: &str) -> Result<Vec<f64>> {
    match p.marker_cutoff_hz {
        None => Ok(x.to_vec()),
        Some(fc) => myodyn_signal::lowpass_zero_lag(x, fs, fc, p.order).map_err(|e| err!("filtering {what}: {e}")),
    }
}

/// Run inverse dynamics on a planar trial.
pub fn analyse(spec: &PlanarSpec, body_mass: f64, trial: &PlanarTrial, ground: Option<&GroundReaction>, formulation: Formulation, proc_: &Processing) -> Result<PlanarResult> {
    let nf = trial.time.len();
    let names = spec.landmarks();
    if trial.landmarks.len() != names.len() {
        bail!("internal: {} landmark trajectories for {} model landmarks", trial.landmarks.len(), names.len());
    }
    let min_frames = 3 * (proc_.order + 1) + 2;
    if nf < min_frames.max(5) {
        bail!("{}: {} frames are too few (at least {} are needed to filter and differentiate)", trial.source, nf, min_frames.max(5));
    }
    let dt = 1.0 / trial.rate_hz;
    for i in 1..nf {
        let step = trial.time[i] - trial.time[i - 1];
        if !(step > 0.0) {
            bail!("{}: time does not increase at frame {} ({} s after {} s)", trial.source, i + 1, trial.time[i], trial.time[i - 1]);
        }
        if (step - dt).abs() > 0.01 * dt {
            bail!(
                "{}: frame {} is {:.6} s after the previous one, but the rate {} Hz needs {:.6} s: resample to a uniform rate first",
                trial.source,
                i + 1,
                step,
                trial.rate_hz,
                dt
            );
        }
    }
    // Stage 1: filter the landmarks.
    let mut lm: Vec<Vec<[f64; 2]>> = Vec::with_capacity(names.len());
    for (k, traj) in trial.landmarks.iter().enumerate() {
        let what = format!("landmark '{}' (marker '{}')", names[k], trial.labels[k]);
        let x: Vec<f64> = traj.iter().map(|p| p[0]).collect();
        let y: Vec<f64> = traj.iter().map(|p| p[1]).collect();
        let xf = filter(&x, trial.rate_hz, proc_, &what)?;
        let yf = filter(&y, trial.rate_hz, proc_, &what)?;
        lm.push(xf.into_iter().zip(yf).map(|(a, b)| [a, b]).collect());
    }
    // Segment lengths: trial means of the (filtered) landmark distances unless given.
    let mut mean_len = Vec::with_capacity(spec.segments.len());
    let mut len_range = Vec::with_capacity(spec.segments.len());
    for s in &spec.segments {
        let a = names.iter().position(|n| n == &s.proximal).unwrap();
        let b = names.iter().position(|n| n == &s.distal).unwrap();
        let d: Vec<f64> = (0..nf).map(|f| ((lm[b][f][0] - lm[a][f][0]).powi(2) + (lm[b][f][1] - lm[a][f][1]).powi(2)).sqrt()).collect();
        mean_len.push(d.iter().sum::<f64>() / nf as f64);
        let (lo, hi) = d.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(*v), hi.max(*v)));
        len_range.push((lo, hi));
    }
    let model = spec.resolve(body_mass, &mean_len).map_err(|e| err!("{e}"))?;
    let mut facts = serde_json::Map::new();
    facts.insert(
        "landmark_distance_m".into(),
        json!(model.segments.iter().zip(&len_range).map(|(s, r)| (s.name.clone(), json!({"min": r.0, "max": r.1}))).collect::<serde_json::Map<_, _>>()),
    );
    // Stage 2: kinematics per formulation.
    let mut kin: Vec<SegmentKinematics> = (0..nf).map(|_| SegmentKinematics::zeros(model.n_segments())).collect();
    let mut pks: Vec<PointKinematics> = Vec::new();
    match formulation {
        Formulation::Projection => {
            for (i, s) in model.segments.iter().enumerate() {
                let (a, b) = (&lm[s.prox], &lm[s.dist]);
                let mut xc = Vec::with_capacity(nf);
                let mut yc = Vec::with_capacity(nf);
                let mut th = Vec::with_capacity(nf);
                for f in 0..nf {
                    let c = s.com_position(a[f], b[f]);
                    xc.push(c[0]);
                    yc.push(c[1]);
                    th.push((b[f][1] - a[f][1]).atan2(b[f][0] - a[f][0]));
                }
                unwrap(&mut th);
                let series = [xc, yc, th];
                for (c, v) in series.iter().enumerate() {
                    let d1 = myodyn_signal::derivative(v, dt, proc_.scheme);
                    let d2 = myodyn_signal::second_derivative(v, dt, proc_.scheme);
                    for f in 0..nf {
                        kin[f].p[i][c] = v[f];
                        kin[f].pd[i][c] = d1[f];
                        kin[f].pdd[i][c] = d2[f];
                    }
                }
                for f in 0..nf {
                    kin[f].prox[i] = a[f];
                    kin[f].dist[i] = b[f];
                }
            }
            facts.insert("segment_lengths_m".into(), json!(model.segments.iter().map(|s| (s.name.clone(), json!(s.length))).collect::<serde_json::Map<_, _>>()));
            facts.insert("segment_lengths_note".into(), json!("projection: each segment's p from its own two landmarks per frame (lever arms of the frame); the lengths listed are the trial means (or the [model.segments] length given), used only for the inertia from the radius of gyration where no inertia is given"));
        }
        Formulation::Natural => {
            let links: Vec<myodyn_kinematics::Link> =
                model.segments.iter().map(|s| myodyn_kinematics::Link::with_length(s.prox, s.dist, s.length)).collect();
            let rep = myodyn_kinematics::make_consistent::<2>(&lm, &links, &[], &Default::default()).map_err(|e| err!("{}: kinematic consistency: {e}", trial.source))?;
            facts.insert("segment_lengths_m".into(), json!(model.segments.iter().map(|s| (s.name.clone(), json!(s.length))).collect::<serde_json::Map<_, _>>()));
            facts.insert(
                "consistency".into(),
                json!({
                    "length_deviation_before_m": model.segments.iter().zip(&rep.before).map(|(s, l)| (s.name.clone(), json!(l.max_abs_deviation))).collect::<serde_json::Map<_, _>>(),
                    "length_deviation_after_m": model.segments.iter().zip(&rep.after).map(|(s, l)| (s.name.clone(), json!(l.max_abs_deviation))).collect::<serde_json::Map<_, _>>(),
                    "landmark_moved_max_m": model.points.iter().zip(&rep.displacement).map(|(n, d)| (n.clone(), json!(d.max))).collect::<serde_json::Map<_, _>>(),
                    "landmark_moved_rms_m": model.points.iter().zip(&rep.displacement).map(|(n, d)| (n.clone(), json!(d.rms))).collect::<serde_json::Map<_, _>>(),
                }),
            );
            let np = model.points.len();
            pks = (0..nf).map(|_| PointKinematics::zeros(np)).collect();
            for k in 0..np {
                for c in 0..2 {
                    let v: Vec<f64> = rep.points[k].iter().map(|p| p[c]).collect();
                    let d1 = myodyn_signal::derivative(&v, dt, proc_.scheme);
                    let d2 = myodyn_signal::second_derivative(&v, dt, proc_.scheme);
                    for f in 0..nf {
                        pks[f].r[k][c] = v[f];
                        pks[f].v[k][c] = d1[f];
                        pks[f].a[k][c] = d2[f];
                    }
                }
            }
            for f in 0..nf {
                kin[f].fill_from_points(&model, &pks[f]);
            }
        }
    }
    // Stage 3: inverse dynamics per frame.
    let mut loads: Vec<JointLoads> = (0..nf).map(|_| JointLoads::zeros(model.n_segments())).collect();
    let mut contact = vec![false; nf];
    let mut nat = natural::NaturalData::new(&model);
    let mut proj = projection::ProjectionData::new(&model);
    let mut frame_loads: Vec<PointLoad> = Vec::with_capacity(1);
    for f in 0..nf {
        frame_loads.clear();
        if let Some(g) = ground {
            if g.contact[f] {
                contact[f] = true;
                frame_loads.push(PointLoad { segment: g.segment, force: g.force[f], point: g.cop[f], moment: g.moment[f] });
            }
        }
        let r = match formulation {
            Formulation::Natural => natural::inverse_dynamics(&model, &mut nat, &pks[f], &frame_loads, &mut loads[f]),
            Formulation::Projection => projection::inverse_dynamics(&model, &mut proj, &kin[f], &frame_loads, &mut loads[f]),
        };
        r.map_err(|e| err!("{}: frame {} (t = {:.4} s): {e}", trial.source, f + 1, trial.time[f]))?;
    }
    if let Some(g) = ground {
        facts.insert("ground_reaction".into(), json!({"source": g.source, "segment": model.segments[g.segment].name, "threshold_n": g.threshold_n}));
    }
    Ok(PlanarResult { model, formulation, time: trial.time.clone(), loads, kin, contact, facts })
}

/// Contiguous intervals `(start, end)` (s) where `flags` is true.
pub fn phases(time: &[f64], flags: &[bool]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, &c) in flags.iter().enumerate() {
        match (c, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push((time[s], time[i - 1]));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((time[s], time[time.len() - 1]));
    }
    out
}
