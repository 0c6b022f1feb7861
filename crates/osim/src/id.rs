//! Inverse dynamics over a trial, OpenSim `InverseDynamicsTool` style.
//!
//! Output columns use OpenSim's names: `<coordinate>_moment` for rotational and
//! `<coordinate>_force` for translational coordinates (N·m / N), in multibody-tree order.
//! Joint reactions are the wrench each joint transmits to its child body, at the origin of
//! the joint's child frame, expressed in ground (OpenSim JointReaction convention, "on
//! child, in ground"): `<joint>_on_<child body>_in_ground_fx … _fz` (N) and `_mx … _mz`
//! (N·m). Without muscles this is the whole transmitted wrench, the joint's generalized
//! force component included.

use crate::dynamics::{AppliedLoad, Dynamics};
use crate::error::{OsimError, Result};
use crate::loads::ExternalLoads;
use crate::model::{MotionType, OsimModel};
use crate::spline::{lowpass_iir_opensim, pad_reflect, NaturalSpline};
use myodyn_mocap::Storage;

/// Coordinate trajectories in SI units (rad, m), one column per model coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateTable {
    /// Source name for messages.
    pub source: String,
    /// Sample times, s, strictly increasing.
    pub time: Vec<f64>,
    /// `values[coordinate][frame]`, indexed like [`OsimModel::coordinates`].
    pub values: Vec<Vec<f64>>,
}

impl CoordinateTable {
    /// Picks the model's coordinates from a `.mot`/`.sto` storage; rotational columns are
    /// converted from degrees when the header says `inDegrees=yes`. Coordinates missing from
    /// the file take their default value (as OpenSim does) and are listed in the second
    /// return value.
    pub fn from_storage(model: &OsimModel, s: &Storage) -> Result<(Self, Vec<String>)> {
        s.check_shapes().map_err(|m| OsimError::Data {
            source_name: s.source.display().to_string(),
            message: m,
        })?;
        let deg = s.in_degrees.unwrap_or(false);
        let mut missing = Vec::new();
        let mut values = Vec::with_capacity(model.coordinates.len());
        for c in &model.coordinates {
            // OpenSim also accepts full state paths such as /jointset/hip_r/hip_flexion_r/value.
            let idx = s.index_of(&c.name).or_else(|| {
                s.labels
                    .iter()
                    .position(|l| l.ends_with(&format!("/{}/value", c.name)))
            });
            match idx {
                Some(i) => {
                    let col = &s.columns[i];
                    if let Some(f) = col.iter().position(|v| !v.is_finite()) {
                        return Err(OsimError::Data {
                            source_name: s.source.display().to_string(),
                            message: format!(
                                "column '{}' row {} (time {}) is not finite",
                                c.name,
                                f + 1,
                                s.time[f]
                            ),
                        });
                    }
                    let k = if deg && c.motion_type == MotionType::Rotational {
                        std::f64::consts::PI / 180.0
                    } else {
                        1.0
                    };
                    values.push(col.iter().map(|v| v * k).collect());
                }
                None => {
                    missing.push(c.name.clone());
                    values.push(vec![c.default_value; s.time.len()]);
                }
            }
        }
        Ok((
            CoordinateTable {
                source: s.source.display().to_string(),
                time: s.time.clone(),
                values,
            },
            missing,
        ))
    }
}

/// How coordinates are filtered and differentiated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Processing {
    /// OpenSim's InverseDynamicsTool: pad by n/2 reflected samples, resample at the minimum
    /// time step with an interpolating quintic spline if the sampling is not exactly uniform,
    /// 3rd-order Butterworth forward–backward (`Signal::LowpassIIR`) at `cutoff_hz`, then
    /// interpolating natural quintic splines for q, q̇, q̈ (`GCVSplineSet(5, …)`). Output at
    /// the processed grid's times within the data's time range, as OpenSim (which is why
    /// OpenSim's times may be shifted by a fraction of a microsecond). `None`: no filter.
    OpenSim {
        /// Low-pass cut-off, Hz (`None`: unfiltered).
        cutoff_hz: Option<f64>,
    },
    /// The project's processing: 2nd-order zero-lag Butterworth (myodyn-signal
    /// `lowpass_zero_lag`, effective order 4) at `cutoff_hz`, then 2nd-order central
    /// differences (one-sided at the ends) on the data's own uniform grid.
    Project {
        /// Low-pass cut-off, Hz.
        cutoff_hz: f64,
    },
}

/// Options of [`run_id`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdOptions {
    /// Coordinate processing.
    pub processing: Processing,
}

/// Result of [`run_id`].
#[derive(Debug, Clone, PartialEq)]
pub struct IdResult {
    /// Frame times, s.
    pub time: Vec<f64>,
    /// Generalized-force column names (OpenSim ID names).
    pub labels: Vec<String>,
    /// `columns[coordinate][frame]`, N·m or N.
    pub columns: Vec<Vec<f64>>,
    /// Reaction column names (6 per joint: fx fy fz mx my mz).
    pub reaction_labels: Vec<String>,
    /// `reactions[column][frame]`, N and N·m.
    pub reactions: Vec<Vec<f64>>,
    /// Processed coordinates `q[coordinate][frame]` (rad, m).
    pub q: Vec<Vec<f64>>,
    /// Speeds (rad/s, m/s).
    pub u: Vec<Vec<f64>>,
    /// Accelerations (rad/s², m/s²).
    pub udot: Vec<Vec<f64>>,
}

impl IdResult {
    /// Column of generalized force by OpenSim name.
    pub fn column(&self, label: &str) -> Option<&[f64]> {
        self.labels
            .iter()
            .position(|l| l == label)
            .map(|i| self.columns[i].as_slice())
    }
}

/// OpenSim's InverseDynamicsTool column name of a coordinate's generalized force:
/// `<name>_moment` for Rotational coordinates, `<name>_force` for Translational **and
/// Coupled** ones (`getMotionType() == Rotational ? "_moment" : "_force"`).
pub fn generalized_force_label(name: &str, motion: MotionType) -> String {
    match motion {
        MotionType::Rotational => format!("{name}_moment"),
        MotionType::Translational | MotionType::Coupled => format!("{name}_force"),
    }
}

/// Indices of the frames of `time` inside the window `[start, end]` widened by `tol`
/// seconds on each side (e.g. half a sample: OpenSim stamps processed frames a fraction of
/// a microsecond off the data's times, so `start = 0.0` must still select a frame at
/// −5·10⁻⁷ s). `None` bounds are open. Returns `start_index..end_index` (possibly empty).
pub fn window_frames(
    time: &[f64],
    start: Option<f64>,
    end: Option<f64>,
    tol: f64,
) -> std::ops::Range<usize> {
    let lo = start.map_or(0, |s| time.partition_point(|&t| t < s - tol));
    let hi = end.map_or(time.len(), |e| time.partition_point(|&t| t <= e + tol));
    lo..hi.max(lo)
}

/// Half the median sample interval of `time` (0 for fewer than two samples): the tolerance
/// [`window_frames`] should use for a window given in the data's own times.
pub fn half_sample(time: &[f64]) -> f64 {
    if time.len() < 2 {
        return 0.0;
    }
    let mut d: Vec<f64> = time.windows(2).map(|w| w[1] - w[0]).collect();
    d.sort_by(|a, b| a.total_cmp(b));
    0.5 * d[d.len() / 2]
}

/// Processed kinematics `(time, q, u, udot)` according to `processing`.
pub fn process_coordinates(
    coords: &CoordinateTable,
    processing: Processing,
) -> Result<(Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<Vec<f64>>)> {
    let n = coords.time.len();
    let err = |m: String| OsimError::Data {
        source_name: coords.source.clone(),
        message: m,
    };
    if n < 6 {
        return Err(err(format!("{n} frames; at least 6 are needed")));
    }
    if let Some(i) = (1..n).find(|&i| coords.time[i] <= coords.time[i - 1]) {
        return Err(err(format!(
            "time not strictly increasing at row {}",
            i + 1
        )));
    }
    match processing {
        Processing::OpenSim { cutoff_hz } => {
            let (grid, data) = match cutoff_hz {
                Some(fc) if fc >= 0.0 => {
                    let pad = n / 2;
                    let pt = pad_reflect(&coords.time, pad);
                    let pv: Vec<Vec<f64>> =
                        coords.values.iter().map(|c| pad_reflect(c, pad)).collect();
                    let np = pt.len();
                    let dtmin = pt
                        .windows(2)
                        .map(|w| w[1] - w[0])
                        .fold(f64::INFINITY, f64::min);
                    let avg = (pt[np - 1] - pt[0]) / (np - 1) as f64;
                    let (grid, data) = if avg - dtmin > f64::EPSILON {
                        // Storage::resample(dtmin, 5): quintic splines on a uniform grid.
                        let mut grid = Vec::new();
                        let mut x = pt[0];
                        while x <= pt[np - 1] {
                            grid.push(x);
                            x += dtmin;
                        }
                        let mut data = Vec::with_capacity(pv.len());
                        for (ci, c) in pv.iter().enumerate() {
                            let s = NaturalSpline::new(3, &pt, c)
                                .map_err(|m| err(format!("coordinate {ci}: {m}")))?;
                            data.push(grid.iter().map(|&t| s.eval(t, 0)).collect::<Vec<f64>>());
                        }
                        (grid, data)
                    } else {
                        (pt, pv)
                    };
                    let data: Vec<Vec<f64>> = data
                        .iter()
                        .map(|c| lowpass_iir_opensim(dtmin, fc, c))
                        .collect();
                    (grid, data)
                }
                _ => (coords.time.clone(), coords.values.clone()),
            };
            // Frames: Storage::findIndex of the first and last original time.
            let find = |t: f64| -> usize {
                let i = grid.iter().position(|&g| t < g).unwrap_or(grid.len());
                i.saturating_sub(1)
            };
            let (i0, i1) = (find(coords.time[0]), find(coords.time[n - 1]));
            let time: Vec<f64> = grid[i0..=i1].to_vec();
            let mut q = Vec::new();
            let mut u = Vec::new();
            let mut ud = Vec::new();
            for (ci, c) in data.iter().enumerate() {
                let s = NaturalSpline::new(3, &grid, c)
                    .map_err(|m| err(format!("coordinate {ci}: {m}")))?;
                q.push(time.iter().map(|&t| s.eval(t, 0)).collect());
                u.push(time.iter().map(|&t| s.eval(t, 1)).collect());
                ud.push(time.iter().map(|&t| s.eval(t, 2)).collect());
            }
            Ok((time, q, u, ud))
        }
        Processing::Project { cutoff_hz } => {
            let span = coords.time[n - 1] - coords.time[0];
            let dt = span / (n - 1) as f64;
            if let Some(i) = (1..n).find(|&i| {
                ((coords.time[i] - coords.time[i - 1]) - dt).abs() > 1e-6 * dt.max(1e-9) + 1e-7
            }) {
                return Err(err(format!(
                    "sampling not uniform at row {} (step {} s, mean {} s); resample first",
                    i + 1,
                    coords.time[i] - coords.time[i - 1],
                    dt
                )));
            }
            let fs = 1.0 / dt;
            let mut q = Vec::new();
            let mut u = Vec::new();
            let mut ud = Vec::new();
            for (ci, c) in coords.values.iter().enumerate() {
                let f = myodyn_signal::lowpass_zero_lag(c, fs, cutoff_hz, 2)
                    .map_err(|e| err(format!("coordinate {ci}: filter: {e}")))?;
                u.push(myodyn_signal::derivative(
                    &f,
                    dt,
                    myodyn_signal::DiffScheme::Central3,
                ));
                ud.push(myodyn_signal::second_derivative(
                    &f,
                    dt,
                    myodyn_signal::DiffScheme::Central3,
                ));
                q.push(f);
            }
            Ok((coords.time.clone(), q, u, ud))
        }
    }
}

/// Runs inverse dynamics over the trial: processes the coordinates, evaluates the external
/// loads at each frame time, and solves the Newton–Euler equations frame by frame (no
/// allocation inside the frame loop).
pub fn run_id(
    model: &OsimModel,
    coords: &CoordinateTable,
    loads: Option<&ExternalLoads>,
    opts: &IdOptions,
) -> Result<IdResult> {
    if coords.values.len() != model.coordinates.len() {
        return Err(OsimError::Data {
            source_name: coords.source.clone(),
            message: format!(
                "{} coordinate columns for a model with {}",
                coords.values.len(),
                model.coordinates.len()
            ),
        });
    }
    model.check_supported(crate::model::Analysis::InverseDynamics)?;
    let (time, q, u, udot) = process_coordinates(coords, opts.processing)?;
    run_id_processed(model, time, q, u, udot, loads)
}

/// Inverse dynamics on already processed coordinates (`time`, and `q`, `u`, `u̇` as
/// `[coordinate][frame]`, SI), e.g. from [`process_coordinates`] run beside the reading of the
/// loads. The frames are computed in two fixed halves (in parallel inside a `myodyn_par`
/// session), so the result does not depend on whether they ran in parallel.
pub fn run_id_processed(
    model: &OsimModel,
    time: Vec<f64>,
    q: Vec<Vec<f64>>,
    u: Vec<Vec<f64>>,
    udot: Vec<Vec<f64>>,
    loads: Option<&ExternalLoads>,
) -> Result<IdResult> {
    model.check_supported(crate::model::Analysis::InverseDynamics)?;
    let nc = model.coordinates.len();
    let nf = time.len();
    for (what, v) in [("q", &q), ("u", &u), ("udot", &udot)] {
        if v.len() != nc || v.iter().any(|c| c.len() != nf) {
            return Err(OsimError::Data {
                source_name: format!("inverse dynamics of model '{}'", model.name),
                message: format!("{what}: expected {nc} coordinates × {nf} frames"),
            });
        }
    }
    let labels: Vec<String> = model
        .coordinates
        .iter()
        .map(|c| generalized_force_label(&c.name, c.motion_type))
        .collect();
    let mut reaction_labels = Vec::with_capacity(6 * model.joints.len());
    for j in &model.joints {
        for s in ["fx", "fy", "fz", "mx", "my", "mz"] {
            reaction_labels.push(format!(
                "{}_on_{}_in_ground_{s}",
                j.name, model.bodies[j.child_body].name
            ));
        }
    }
    let frames = |range: std::ops::Range<usize>| {
        let n = range.len();
        let mut columns = vec![Vec::with_capacity(n); nc];
        let mut reactions = vec![Vec::with_capacity(n); 6 * model.joints.len()];
        let mut dynm = Dynamics::new(model);
        let zero = nalgebra::Vector3::zeros();
        let mut applied = vec![
            AppliedLoad {
                body: 0,
                force: zero,
                point: zero,
                torque: zero
            };
            loads.map_or(0, |l| l.len())
        ];
        let mut qf = vec![0.0; nc];
        let mut uf = vec![0.0; nc];
        let mut af = vec![0.0; nc];
        let mut tau = vec![0.0; nc];
        for k in range {
            for c in 0..nc {
                qf[c] = q[c][k];
                uf[c] = u[c][k];
                af[c] = udot[c][k];
            }
            dynm.kinematics(&qf, &uf, &af);
            if let Some(l) = loads {
                l.evaluate(time[k], &dynm, &mut applied);
            }
            dynm.inverse_dynamics(&applied, &mut tau);
            for c in 0..nc {
                columns[c].push(tau[c]);
            }
            for (j, js) in dynm.joints.iter().enumerate() {
                for a in 0..3 {
                    reactions[6 * j + a].push(js.force[a]);
                    reactions[6 * j + 3 + a].push(js.moment[a]);
                }
            }
        }
        (columns, reactions)
    };
    let mid = nf / 2;
    let ((mut columns, mut reactions), (c2, r2)) = myodyn_par::join(|| frames(0..mid), || frames(mid..nf));
    for (a, b) in columns.iter_mut().zip(c2).chain(reactions.iter_mut().zip(r2)) {
        a.extend_from_slice(&b);
    }
    Ok(IdResult {
        time,
        labels,
        columns,
        reaction_labels,
        reactions,
        q,
        u,
        udot,
    })
}
