//! Steps shared by the real-data pipelines [`crate::body44::run_legs`] and
//! [`crate::jump::run_jump`]: marker gap filling and filtering, segment frames from landmarks,
//! unwrapping and differentiation of the minimal coordinates, rebuilding the natural coordinates
//! per frame, recording joint results and writing the output tables.

use crate::error::{Natural3dError, Result};
use crate::inverse::JointResult;
use crate::kinematics::{body_motions, natural_from_motions, BodyMotion};
use crate::model::Model;
use nalgebra::{Matrix3, Vector3};
use std::path::Path;

/// Orthonormal frame from three points: x along `a → b`, z normal to the plane of `a`, `b`, `c`
/// (`x × (c − a)`), y = z × x. Columns are the axes in ground coordinates.
pub(crate) fn frame_xz(a: Vector3<f64>, b: Vector3<f64>, c: Vector3<f64>) -> Matrix3<f64> {
    let x = (b - a).normalize();
    let z = x.cross(&(c - a)).normalize();
    Matrix3::from_columns(&[x, z.cross(&x), z])
}

/// Frame with y along `y_dir` and z the component of `z_hint` orthogonal to it; x = y × z.
pub(crate) fn frame_yz(y_dir: Vector3<f64>, z_hint: Vector3<f64>) -> Matrix3<f64> {
    let y = y_dir.normalize();
    let z = (z_hint - y * z_hint.dot(&y)).normalize();
    Matrix3::from_columns(&[y.cross(&z), y, z])
}

/// Fills the interior gaps (non-finite samples, up to 0.25 s) of one coordinate of marker
/// `marker` of `file` by cubic splines and, if `cutoff` = `(Hz, order)` is given, low-pass
/// filters it (zero-lag Butterworth). `rate_hz`: sampling rate.
///
/// # Errors
/// [`Natural3dError::Marker`] with the first missing frame and `gap_reason` if a gap cannot be
/// filled; [`Natural3dError::Signal`] if the filter fails.
pub(crate) fn clean_marker_column(
    col: &mut Vec<f64>,
    rate_hz: f64,
    cutoff: Option<(f64, usize)>,
    file: &Path,
    marker: &str,
    gap_reason: &str,
) -> Result<()> {
    if let Some(bad) = col.iter().position(|v| !v.is_finite()) {
        let max_gap = (0.25 * rate_hz).ceil() as usize;
        match myodyn_signal::fill_gaps_spline(col, max_gap) {
            Ok(v) if v.values.iter().all(|x| x.is_finite()) => *col = v.values,
            _ => {
                return Err(Natural3dError::Marker {
                    file: file.into(),
                    marker: marker.into(),
                    frame: bad,
                    reason: gap_reason.into(),
                })
            }
        }
    }
    if let Some((fc, order)) = cutoff {
        *col = myodyn_signal::lowpass_zero_lag(col, rate_hz, fc, order).map_err(|e| {
            Natural3dError::Signal {
                what: format!("{} marker '{marker}'", file.display()),
                source: e,
            }
        })?;
    }
    Ok(())
}

/// Low-pass filters (zero-lag Butterworth, `cutoff_hz`, `order`, sampling rate `fs`) the three
/// components `get(sample, axis)` of `n` samples; returns `[axis][sample]`. `what()` names the
/// signal in an error.
///
/// # Errors
/// [`Natural3dError::Signal`] if the filter fails.
pub(crate) fn lowpass_xyz(
    n: usize,
    get: &dyn Fn(usize, usize) -> f64,
    fs: f64,
    cutoff_hz: f64,
    order: usize,
    what: &dyn Fn() -> String,
) -> Result<Vec<Vec<f64>>> {
    (0..3)
        .map(|a| {
            let x: Vec<f64> = (0..n).map(|i| get(i, a)).collect();
            myodyn_signal::lowpass_zero_lag(&x, fs, cutoff_hz, order).map_err(|e| {
                Natural3dError::Signal {
                    what: what(),
                    source: e,
                }
            })
        })
        .collect()
}

/// Unwraps the angle columns `zc[3..]` (`zc[dof][frame]`, rad) in place (removes 2π jumps
/// between frames) and returns their first and second time derivatives (5-point central
/// differences, frame interval `dt` s), both `[dof][frame]`.
pub(crate) fn unwrap_and_differentiate(
    zc: &mut [Vec<f64>],
    dt: f64,
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    for col in zc.iter_mut().skip(3) {
        for f in 1..col.len() {
            let d = col[f] - col[f - 1];
            col[f] -= (d / std::f64::consts::TAU).round() * std::f64::consts::TAU;
        }
    }
    let zd: Vec<Vec<f64>> = zc
        .iter()
        .map(|c| myodyn_signal::derivative(c, dt, myodyn_signal::DiffScheme::Central5))
        .collect();
    let zdd: Vec<Vec<f64>> = zc
        .iter()
        .map(|c| myodyn_signal::second_derivative(c, dt, myodyn_signal::DiffScheme::Central5))
        .collect();
    (zd, zdd)
}

/// Per-frame buffers that turn the minimal-coordinate trajectories `zc`, `zd`, `zdd`
/// (`[dof][frame]`: coordinates, rates, second rates) into body motions and natural coordinates
/// without allocating in the frame loop.
pub(crate) struct FrameKinematics<'a> {
    /// Body motions of the current frame (model body order).
    pub motions: Vec<BodyMotion>,
    /// Natural coordinates of the current frame.
    pub q: Vec<f64>,
    /// Their first time derivatives.
    pub qd: Vec<f64>,
    /// Their second time derivatives.
    pub qdd: Vec<f64>,
    traj: [&'a [Vec<f64>]; 3],
    z: [Vec<f64>; 3],
}

impl<'a> FrameKinematics<'a> {
    /// Buffers sized for `model`, reading the trajectories `zc`, `zd`, `zdd`.
    pub fn new(model: &Model, zc: &'a [Vec<f64>], zd: &'a [Vec<f64>], zdd: &'a [Vec<f64>]) -> Self {
        let ndof = model.n_dof;
        FrameKinematics {
            motions: vec![BodyMotion::default(); model.bodies.len()],
            q: vec![0.0; model.n_q],
            qd: vec![0.0; model.n_q],
            qdd: vec![0.0; model.n_q],
            traj: [zc, zd, zdd],
            z: [vec![0.0; ndof], vec![0.0; ndof], vec![0.0; ndof]],
        }
    }

    /// Body motions at frame `f` into `self.motions`.
    pub fn motions_at(&mut self, model: &Model, f: usize) {
        for (z, tr) in self.z.iter_mut().zip(self.traj) {
            for (k, v) in z.iter_mut().enumerate() {
                *v = tr[k][f];
            }
        }
        let [z, zd, zdd] = &self.z;
        body_motions(model, z, zd, zdd, &mut self.motions);
    }

    /// [`Self::motions_at`], then the natural coordinates and their rates into `q`, `qd`, `qdd`.
    pub fn natural_at(&mut self, model: &Model, f: usize) {
        self.motions_at(model, f);
        natural_from_motions(
            model,
            &self.motions,
            &mut self.q,
            &mut self.qd,
            &mut self.qdd,
        );
    }
}

/// Stores joint result `jr` at frame `f`: `moments` and `angles` (deg) of columns `col..col + 3`
/// times the anatomical sign `sign(axis)`, `reactions` of columns `col..col + 3` (force on the
/// distal segment, unsigned).
pub(crate) fn record_joint(
    jr: &JointResult,
    sign: impl Fn(usize) -> f64,
    col: usize,
    f: usize,
    moments: &mut [Vec<f64>],
    angles: &mut [Vec<f64>],
    reactions: &mut [Vec<f64>],
) {
    for k in 0..3 {
        let sg = sign(k);
        moments[col + k][f] = sg * jr.torque[k];
        angles[col + k][f] = sg * jr.angles[k].to_degrees();
    }
    for c in 0..3 {
        reactions[col + c][f] = jr.force[c];
    }
}

/// Stores the root's residual force and moment of `r` at frame `f` in `reactions[col..col + 6]`.
pub(crate) fn record_residual(r: &JointResult, col: usize, f: usize, reactions: &mut [Vec<f64>]) {
    for c in 0..3 {
        reactions[col + c][f] = r.force[c];
        reactions[col + 3 + c][f] = r.moment[c];
    }
}

/// Appends `<prefix>_residual_fx … _mz` to `cols`.
pub(crate) fn push_residual_columns(cols: &mut Vec<String>, prefix: &str) {
    for c in ["fx", "fy", "fz", "mx", "my", "mz"] {
        cols.push(format!("{prefix}_residual_{c}"));
    }
}

/// Largest minus smallest value (`-inf` for an empty slice).
pub(crate) fn spread(v: &[f64]) -> f64 {
    v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - v.iter().cloned().fold(f64::INFINITY, f64::min)
}

/// The tables of a pipeline result, borrowed for writing.
pub(crate) struct Tables<'a> {
    /// Frame times (s).
    pub time: &'a [f64],
    /// Moment columns and `moments[column][frame]` (N·m).
    pub moment_columns: &'a [String],
    pub moments: &'a [Vec<f64>],
    /// Reaction columns and `reactions[column][frame]` (N).
    pub reaction_columns: &'a [String],
    pub reactions: &'a [Vec<f64>],
    /// Angle columns and `angles[column][frame]` (deg).
    pub angle_columns: &'a [String],
    pub angles: &'a [Vec<f64>],
    /// Body mass (kg).
    pub mass_kg: f64,
}

/// Writes a CSV table `time,<cols…>` with `data[column][frame] · scale`.
fn write_table(
    path: &Path,
    time: &[f64],
    cols: &[String],
    data: &[Vec<f64>],
    scale: f64,
) -> Result<()> {
    use std::fmt::Write as _;
    let mut s = String::from("time");
    for c in cols {
        s.push(',');
        s.push_str(c);
    }
    s.push('\n');
    for (f, t) in time.iter().enumerate() {
        let _ = write!(s, "{t}");
        for c in data {
            let _ = write!(s, ",{}", c[f] * scale);
        }
        s.push('\n');
    }
    std::fs::write(path, s).map_err(|e| Natural3dError::Io {
        path: path.into(),
        source: e,
    })
}

/// Creates `dir` and writes `joint_moments.csv` (N·m), `joint_moments_per_kg.csv` (N·m/kg),
/// `joint_reactions.csv` (N), `joint_reactions_per_bw.csv` (body weights, g = 9.81 m/s²) and
/// `joint_angles.csv` (deg) into it.
///
/// # Errors
/// [`Natural3dError::Io`] naming the file or folder.
pub(crate) fn write_tables(t: &Tables, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Natural3dError::Io {
        path: dir.into(),
        source: e,
    })?;
    let bw = 9.81 * t.mass_kg;
    for (name, cols, data, scale) in [
        ("joint_moments.csv", t.moment_columns, t.moments, 1.0),
        (
            "joint_moments_per_kg.csv",
            t.moment_columns,
            t.moments,
            1.0 / t.mass_kg,
        ),
        ("joint_reactions.csv", t.reaction_columns, t.reactions, 1.0),
        (
            "joint_reactions_per_bw.csv",
            t.reaction_columns,
            t.reactions,
            1.0 / bw,
        ),
        ("joint_angles.csv", t.angle_columns, t.angles, 1.0),
    ] {
        write_table(&dir.join(name), t.time, cols, data, scale)?;
    }
    Ok(())
}

/// Peak |moment| per kg of each moment column (`{column: N·m/kg}`).
pub(crate) fn peak_moments_per_kg(t: &Tables) -> serde_json::Map<String, serde_json::Value> {
    t.moment_columns
        .iter()
        .zip(t.moments)
        .map(|(n, c)| {
            (
                n.clone(),
                serde_json::json!(c.iter().fold(0.0f64, |a, v| a.max(v.abs())) / t.mass_kg),
            )
        })
        .collect()
}

/// Writes `value` as pretty-printed JSON to `dir/summary.json`.
///
/// # Errors
/// [`Natural3dError::Io`] naming the file.
pub(crate) fn write_summary(dir: &Path, value: &serde_json::Value) -> Result<()> {
    let p = dir.join("summary.json");
    std::fs::write(&p, serde_json::to_string_pretty(value).unwrap_or_default()).map_err(|e| {
        Natural3dError::Io {
            path: p.clone(),
            source: e,
        }
    })
}
