//! MuscleAnalysis-style outputs: muscle–tendon lengths, lengthening speeds and moment arms per
//! frame, as OpenSim's `MuscleAnalysis` reports them (`Muscle::getLength`,
//! `Muscle::getLengtheningSpeed`, `Muscle::computeMomentArm`), wrapping included.
//!
//! (coordinate values and speeds per frame) => (per muscle: length m, speed m/s; per muscle and
//! coordinate: moment arm `−∂L/∂q`, m or dimensionless for translations). Moment arms are the
//! plain partial derivatives: a coordinate coupled to another by a constraint is reported on
//! its own (OpenSim adds the coupled coordinates' share to the independent one).

use crate::dynamics::Dynamics;
use crate::error::{OsimError, Result};
use crate::model::OsimModel;
use crate::so::PathGeometry;

/// Lengths, speeds and moment arms of every muscle over a motion.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleAnalysis {
    /// Frame times, s.
    pub time: Vec<f64>,
    /// Muscle names (model order).
    pub muscles: Vec<String>,
    /// Coordinate names (model order).
    pub coordinates: Vec<String>,
    /// `length[muscle][frame]`, m.
    pub length: Vec<Vec<f64>>,
    /// `speed[muscle][frame]` (lengthening positive), m/s; zero when no speeds were given.
    pub speed: Vec<Vec<f64>>,
    /// `moment_arm[muscle][coordinate][frame]`, m (or dimensionless for a translation).
    pub moment_arm: Vec<Vec<Vec<f64>>>,
}

impl MuscleAnalysis {
    /// Runs the analysis on `q[coordinate][frame]` (rad or m) and, optionally, the speeds
    /// `u[coordinate][frame]`. Errors name the frame and time when a path cannot be computed,
    /// and the mismatch when the tables' sizes disagree with the model or `time`.
    pub fn run(model: &OsimModel, time: &[f64], q: &[Vec<f64>], u: Option<&[Vec<f64>]>) -> Result<Self> {
        let nc = model.coordinates.len();
        let nf = time.len();
        let err = |m: String| OsimError::Data { source_name: format!("muscle analysis of model '{}'", model.name), message: m };
        let check = |t: &[Vec<f64>], what: &str| -> Result<()> {
            if t.len() != nc {
                return Err(err(format!("{what}: {} coordinate columns, the model has {nc}", t.len())));
            }
            if let Some((c, col)) = t.iter().enumerate().find(|(_, col)| col.len() != nf) {
                return Err(err(format!("{what}: coordinate '{}' has {} frames, time has {nf}", model.coordinates[c].name, col.len())));
            }
            Ok(())
        };
        check(q, "coordinate values")?;
        if let Some(u) = u {
            check(u, "coordinate speeds")?;
        }
        let nm = model.muscles.len();
        let mut out = MuscleAnalysis {
            time: time.to_vec(),
            muscles: model.muscles.iter().map(|m| m.name.clone()).collect(),
            coordinates: model.coordinates.iter().map(|c| c.name.clone()).collect(),
            length: vec![vec![0.0; nf]; nm],
            speed: vec![vec![0.0; nf]; nm],
            moment_arm: vec![vec![vec![0.0; nf]; nc]; nm],
        };
        let mut d = Dynamics::new(model);
        let mut g = PathGeometry::new(model);
        let (mut qf, mut uf, zero) = (vec![0.0; nc], vec![0.0; nc], vec![0.0; nc]);
        for k in 0..nf {
            for c in 0..nc {
                qf[c] = q[c][k];
                uf[c] = u.map_or(0.0, |u| u[c][k]);
            }
            if let Some(c) = qf.iter().chain(&uf).position(|v| !v.is_finite()) {
                return Err(err(format!("frame {k} (t = {} s): coordinate '{}' is not finite", time[k], model.coordinates[c % nc].name)));
            }
            d.kinematics(&qf, &uf, &zero);
            g.update(&d, &qf, &uf).map_err(|e| err(format!("frame {k} (t = {} s): {e}", time[k])))?;
            for m in 0..nm {
                out.length[m][k] = g.length[m];
                out.speed[m][k] = g.speed[m];
                for c in 0..nc {
                    out.moment_arm[m][c][k] = g.moment_arm[m][c];
                }
            }
        }
        Ok(out)
    }

    /// `(muscle, coordinate)` pairs whose moment arm exceeds `tol` in magnitude in some frame
    /// (the rows worth writing in a long-format table), muscle-major.
    pub fn spanned(&self, tol: f64) -> Vec<(usize, usize)> {
        let mut v = Vec::new();
        for (m, arms) in self.moment_arm.iter().enumerate() {
            for (c, r) in arms.iter().enumerate() {
                if r.iter().any(|x| x.abs() > tol) {
                    v.push((m, c));
                }
            }
        }
        v
    }
}
