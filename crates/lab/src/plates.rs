//! Force plates as the lab stages use them: geometry plus output in lab axes.

use crate::report::LabError;
use myodyn_mocap::c3d::platform::PlatformOptions;
use myodyn_mocap::c3d::{C3d, PlatformData};
use myodyn_mocap::Storage;

/// One force plate: its corners and its output (lab axes, SI, force on the subject).
#[derive(Debug, Clone, PartialEq)]
pub struct Plate {
    /// 1-based plate number (as in the C3D `FORCE_PLATFORM` group).
    pub number: usize,
    /// Corners of the working surface, lab, m (NaN when unknown, e.g. a plate read from an
    /// OpenSim `.mot`; the lab frame then takes the plate's normal from its mean loaded force).
    pub corners: [[f64; 3]; 4],
    /// Output at the analog rate (see `myodyn_mocap::c3d::platform` for the conventions).
    pub data: PlatformData,
}

impl Plate {
    /// Unit normal of the surface from the corners, `(c1 − c2) × (c1 − c4)` normalised (its
    /// sign follows the corner order; the callers orient it with the loads), or `None` for
    /// degenerate corners.
    pub fn corner_normal(&self) -> Option<[f64; 3]> {
        use crate::vec3::{cross, sub, unit};
        let c = &self.corners;
        unit(cross(sub(c[0], c[1]), sub(c[0], c[3])))
    }

    /// Mean of the corners, lab, m.
    pub fn centre(&self) -> [f64; 3] {
        let mut m = [0.0; 3];
        for c in &self.corners {
            for d in 0..3 {
                m[d] += c[d] / 4.0;
            }
        }
        m
    }
}

/// Every plate of a C3D file at the analog rate.
///
/// # Errors
/// The reader's error (bad `FORCE_PLATFORM` group, bad offset window), as a [`LabError`]
/// naming the file.
pub fn plates_from_c3d(c: &C3d, opts: &PlatformOptions) -> Result<Vec<Plate>, LabError> {
    let fps = c
        .force_platforms()
        .map_err(|e| LabError::new("force-plates", &c.source, None, e.to_string()))?;
    fps.iter()
        .map(|fp| {
            let data = fp
                .data(c, opts)
                .map_err(|e| LabError::new("force-plates", &c.source, None, e.to_string()))?;
            Ok(Plate {
                number: fp.index + 1,
                corners: fp.corners,
                data,
            })
        })
        .collect()
}

/// Column names of one force (OpenSim's ExternalLoads convention: `{force}vx`, `{force}vy`,
/// `{force}vz`, `{point}px`, `{point}py`, `{point}pz`, `{torque}x`, `{torque}y`, `{torque}z`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GrfColumns {
    /// Prefix of the force columns, e.g. `"ground_force_"` or `"1_ground_force_"`.
    pub force: String,
    /// Prefix of the point (CoP) columns, usually the same as `force`.
    pub point: String,
    /// Prefix of the torque columns, e.g. `"ground_torque_"`.
    pub torque: String,
}

impl GrfColumns {
    /// OpenSim's usual names with an optional leading identifier (`""`, `"1_"`, `"r_"` ...).
    pub fn opensim(id: &str) -> GrfColumns {
        GrfColumns {
            force: format!("{id}ground_force_"),
            point: format!("{id}ground_force_"),
            torque: format!("{id}ground_torque_"),
        }
    }
}

impl Plate {
    /// A plate from a ground-reaction table (OpenSim `.mot`/`.sto`: force on the subject in N,
    /// CoP in m, free moment (torque about the CoP) in N·m, all in the table's lab axes).
    ///
    /// The CoP and free moment are set undefined (NaN) where |F| < `threshold_n` (tables write 0
    /// there); `moment` and `moment_origin` are the moment about the lab origin
    /// (CoP × F + torque, 0 where undefined); the plate-frame fields hold the same lab values
    /// (no plate frame is known); `corners` are NaN.
    ///
    /// # Errors
    /// A missing column (named, with the table's labels), fewer than two rows, non-increasing
    /// time.
    pub fn from_storage(st: &Storage, cols: &GrfColumns, number: usize, threshold_n: f64) -> Result<Plate, LabError> {
        let get = |name: String| -> Result<&[f64], LabError> {
            st.column(&name).map_err(|_| {
                LabError::new("grf-table", &st.source, None, format!("column '{name}' not found (columns: {})", st.labels.join(", ")))
            })
        };
        let f = [get(format!("{}vx", cols.force))?, get(format!("{}vy", cols.force))?, get(format!("{}vz", cols.force))?];
        let p = [get(format!("{}px", cols.point))?, get(format!("{}py", cols.point))?, get(format!("{}pz", cols.point))?];
        let t = [get(format!("{}x", cols.torque))?, get(format!("{}y", cols.torque))?, get(format!("{}z", cols.torque))?];
        let n = st.time.len();
        if n < 2 {
            return Err(LabError::new("grf-table", &st.source, None, format!("{n} rows: expected at least 2")));
        }
        if let Some(i) = (1..n).find(|&i| st.time[i].is_nan() || st.time[i] <= st.time[i - 1]) {
            return Err(LabError::new("grf-table", &st.source, None, format!("time does not increase at row {} ({} after {})", i + 1, st.time[i], st.time[i - 1])));
        }
        let rate_hz = (n - 1) as f64 / (st.time[n - 1] - st.time[0]);
        let mut data = PlatformData {
            rate_hz,
            time: st.time.clone(),
            force: Vec::with_capacity(n),
            moment_origin: Vec::with_capacity(n),
            moment: Vec::with_capacity(n),
            cop: Vec::with_capacity(n),
            free_moment: Vec::with_capacity(n),
            threshold_n,
            n_cop_undefined: 0,
            force_plate: Vec::new(),
            moment_plate: Vec::new(),
            moment_origin_plate: Vec::new(),
            warnings: Vec::new(),
        };
        for i in 0..n {
            let fi = [f[0][i], f[1][i], f[2][i]];
            let (cop, tq) = if crate::vec3::norm(fi) >= threshold_n {
                ([p[0][i], p[1][i], p[2][i]], [t[0][i], t[1][i], t[2][i]])
            } else {
                data.n_cop_undefined += 1;
                ([f64::NAN; 3], [f64::NAN; 3])
            };
            let m = if crate::vec3::finite(cop) {
                crate::vec3::add(crate::vec3::cross(cop, fi), tq)
            } else {
                [0.0; 3]
            };
            data.force.push(fi);
            data.cop.push(cop);
            data.free_moment.push(tq);
            data.moment.push(m);
            data.moment_origin.push(m);
        }
        data.force_plate = data.force.clone();
        data.moment_plate = data.moment.clone();
        data.moment_origin_plate = data.moment_origin.clone();
        Ok(Plate { number, corners: [[f64::NAN; 3]; 4], data })
    }
}
