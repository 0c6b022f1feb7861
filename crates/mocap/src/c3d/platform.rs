//! Force platforms of the C3D `FORCE_PLATFORM` group (types 1, 2, 3 and 4).
//!
//! Conventions (those of the C3D User Guide, ch. "Force platforms", as implemented by ezc3d
//! 1.7.2, against whose output the sample files are checked):
//!
//! * **Plate frame** from `CORNERS` (4 corners in lab coordinates, `POINT:UNITS`):
//!   x̂ = c1 − c2, ŷ = c1 − c4, ẑ = x̂ × ŷ, then ŷ = ẑ × x̂, all normalised; the rotation
//!   `R = [x̂ ŷ ẑ]` (columns) maps plate vectors to the lab. The surface centre is the mean of
//!   the corners. For the usual corner order (+x, +y / −x, +y / ...) ẑ points *into* the
//!   floor, and the lab-frame force is the ground reaction acting **on the subject**.
//! * **`ORIGIN`** is the vector, in plate coordinates, from the plate's sensor origin to the
//!   centre of its working surface (normally z < 0). Files that store it with z > 0 (some
//!   Vicon 370 and Qualisys files, as their c3d.org read-me files say) are negated, as ezc3d
//!   does — except for type 3 (Kistler), whose `ORIGIN` is (a, b, az0): a and b are the
//!   sensors' offsets from the centre (positive), only az0 is a depth, so only az0 is negated
//!   (ezc3d negates all three: on the c3d.org Qualisys sample its centre of pressure, mirrored
//!   about the plate's centre, lies under neither foot; with a and b kept, plate 1 is the right
//!   foot's and plate 2 the left's at confidence 1; such a plate's data say so in a warning).
//!   For type 1 the x and y of `ORIGIN` are ignored.
//! * **Type 2**: channels Fx, Fy, Fz, Mx, My, Mz (moments about the sensor origin).
//!   **Type 4**: the same six channels multiplied by the 6×6 `CAL_MATRIX`
//!   (`CAL_MATRIX[i + 6 j]` is row i, column j; an empty matrix means identity).
//!   **Type 3** (Kistler): eight channels fx12, fx34, fy14, fy23, fz1..fz4 with
//!   `ORIGIN = (a, b, az0)`: F = (fx12+fx34, fy14+fy23, Σfz), Mx = b (fz1+fz2−fz3−fz4),
//!   My = a (fz2+fz3−fz1−fz4), Mz = b (fx34−fx12) + a (fy14−fy23), plus F × (0, 0, az0);
//!   the `FPCOPPOLY` correction (12 coefficients P0..P11 per plate) is applied to the CoP,
//!   see [`kistler_cop_offset_mm`]: the coefficients are Kistler's, for the CoP **in mm**
//!   (ezc3d evaluates the polynomial in `POINT:UNITS`, the same for the usual mm files).
//!   **Type 1**: channels Fx, Fy, Fz, CoPx, CoPy, Tz (plate frame, CoP relative to the
//!   centre); the moment about the centre is CoP × F + Tz ẑ. (ezc3d returns the negative of
//!   this moment for type 1; there is no type-1 sample file to check either.)
//! * Moment about the surface centre: `M_c = M_o + F × ORIGIN` (plate frame).
//! * **Centre of pressure** (on the surface, z = 0 in the plate frame):
//!   `CoP = (−M_c,y / F_z, M_c,x / F_z, 0)`, in the lab `R CoP + centre`. It is **undefined
//!   (NaN)** whenever |F_z| (plate normal) is below the threshold (default 20 N); those
//!   samples are counted in [`PlatformData::n_cop_undefined`].
//! * **Free moment** about the CoP: `T = M_c + F × CoP` (plate frame; only its z component
//!   is non-zero without a CoP correction), returned in lab axes, NaN where the CoP is.
//! * **Units**: forces in N as the analog channels give them; moments of the channels are in
//!   N × `POINT:UNITS` (N·mm for mm files; the `ANALOG:UNITS` labels are not used, as they
//!   are unreliable in practice), converted to N·m; positions in metres.
//! * `FORCE_PLATFORM:ZERO` (baseline frames) is not applied; use
//!   [`PlatformOptions::offset_window_s`] to subtract a baseline over a chosen time window.

use super::C3d;
use crate::error::{MocapError, Result};

/// Force platform type number (C3D `FORCE_PLATFORM:TYPE`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlatformType {
    /// Type 1: Fx, Fy, Fz, CoPx, CoPy, Tz.
    Type1,
    /// Type 2: Fx, Fy, Fz, Mx, My, Mz (AMTI, Bertec).
    Type2,
    /// Type 3: eight-channel Kistler.
    Type3,
    /// Type 4: type 2 with a 6×6 calibration matrix.
    Type4,
}

impl PlatformType {
    /// The type number.
    pub fn number(self) -> u8 {
        match self {
            PlatformType::Type1 => 1,
            PlatformType::Type2 => 2,
            PlatformType::Type3 => 3,
            PlatformType::Type4 => 4,
        }
    }

    fn channels(self) -> usize {
        if self == PlatformType::Type3 {
            8
        } else {
            6
        }
    }
}

/// Geometry and channels of one platform (all positions in metres).
#[derive(Debug, Clone, PartialEq)]
pub struct ForcePlatform {
    /// 0-based index in the FORCE_PLATFORM group.
    pub index: usize,
    /// Type.
    pub kind: PlatformType,
    /// 0-based analog channel of each platform output (6 or 8).
    pub channels: Vec<usize>,
    /// Corners in lab coordinates, metres, in file order.
    pub corners: [[f64; 3]; 4],
    /// Centre of the working surface (mean of the corners), lab, metres.
    pub centre: [f64; 3],
    /// `ORIGIN` in plate coordinates, metres, after the sign rule of the module docs.
    pub origin: [f64; 3],
    /// `R[i][j]`: component i (lab) of plate axis j; plate → lab is `R v`.
    pub rotation: [[f64; 3]; 3],
    /// Calibration matrix (type 4), row-major.
    pub cal_matrix: Option<[[f64; 6]; 6]>,
    /// `FPCOPPOLY` coefficients (type 3), zeros if absent.
    pub cop_poly: [f64; 12],
    /// Metres per unit of `POINT:UNITS` (moments of the channels are in N × that unit).
    pub length_scale: f64,
    /// Whether `ORIGIN` was stored with z > 0 and (its z, or all of it) negated (the module
    /// docs' sign rule).
    pub origin_negated: bool,
    /// `FORCE_PLATFORM:ZERO` (first and last frame meant for zeroing), if present.
    pub zero_frames: Option<[i64; 2]>,
}

/// Options for [`ForcePlatform::data`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlatformOptions {
    /// |F_z| (plate normal, N) below which the CoP and free moment are undefined (NaN).
    pub threshold_n: f64,
    /// If given, the mean plate-frame force and moment over `[t0, t1]` seconds (file time,
    /// see [`C3d::frame_time`]) are subtracted from every sample before the CoP is computed
    /// (e.g. a flight phase, to remove an amplifier offset). An empty window is an error.
    pub offset_window_s: Option<(f64, f64)>,
}

impl Default for PlatformOptions {
    fn default() -> Self {
        PlatformOptions {
            threshold_n: 20.0,
            offset_window_s: None,
        }
    }
}

/// Platform output over time, lab frame, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct PlatformData {
    /// Sampling rate of these samples, Hz.
    pub rate_hz: f64,
    /// Time of each sample, s.
    pub time: Vec<f64>,
    /// Force on the subject (ground reaction), N, lab axes.
    pub force: Vec<[f64; 3]>,
    /// Moment about the plate's sensor origin, N·m, lab axes.
    pub moment_origin: Vec<[f64; 3]>,
    /// Moment about the centre of the working surface, N·m, lab axes (ezc3d's "moments").
    pub moment: Vec<[f64; 3]>,
    /// Centre of pressure, m, lab; NaN where |F_z| < threshold.
    pub cop: Vec<[f64; 3]>,
    /// Free moment about the CoP, N·m, lab axes; NaN where the CoP is.
    pub free_moment: Vec<[f64; 3]>,
    /// Threshold used, N.
    pub threshold_n: f64,
    /// Number of samples whose CoP is undefined.
    pub n_cop_undefined: usize,
    /// Plate-frame force, N (the base of every derived quantity).
    pub force_plate: Vec<[f64; 3]>,
    /// Plate-frame moment about the surface centre, N·m.
    pub moment_plate: Vec<[f64; 3]>,
    /// Plate-frame moment about the sensor origin, N·m.
    pub moment_origin_plate: Vec<[f64; 3]>,
    /// What looks wrong with this plate's output (e.g. a reaction that points down: see
    /// [`ForcePlatform::data`]).
    pub warnings: Vec<String>,
}

/// Kistler's CoP correction (type-3 plates, `FORCE_PLATFORM:FPCOPPOLY` = P0..P11), with the
/// uncorrected CoP `(x, y)` in mm, plate frame, relative to the plate centre:
/// `dx = (P0 y⁴ + P1 y² + P2) x³ + (P3 y⁴ + P4 y² + P5) x`,
/// `dy = (P6 x⁴ + P7 x² + P8) y³ + (P9 x⁴ + P10 x² + P11) y`, in mm; the corrected CoP is
/// `(x − dx, y − dy)` (Kistler's documentation, as ezc3d applies it, pyomeca/ezc3d#253).
pub fn kistler_cop_offset_mm(p: &[f64; 12], x: f64, y: f64) -> (f64, f64) {
    let dx = (p[0] * y.powi(4) + p[1] * y.powi(2) + p[2]) * x.powi(3)
        + (p[3] * y.powi(4) + p[4] * y.powi(2) + p[5]) * x;
    let dy = (p[6] * x.powi(4) + p[7] * x.powi(2) + p[8]) * y.powi(3)
        + (p[9] * x.powi(4) + p[10] * x.powi(2) + p[11]) * y;
    (dx, dy)
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}
fn rot(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [
        r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
        r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
        r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
    ]
}

/// Reads the platforms' geometry and channels from the FORCE_PLATFORM group.
pub(crate) fn platforms(c: &C3d) -> Result<Vec<ForcePlatform>> {
    let prm = &c.parameters;
    if !prm.has_group("FORCE_PLATFORM") {
        return Ok(Vec::new());
    }
    let bad = |name: &str, msg: String| {
        MocapError::byte(
            &c.source,
            prm.offset_of("FORCE_PLATFORM", name),
            format!("FORCE_PLATFORM:{name}: {msg}"),
        )
    };
    let used = match prm
        .get("FORCE_PLATFORM", "USED")
        .and_then(|p| p.as_u16s().first().copied())
    {
        Some(u) => u as usize,
        None => return Err(bad("USED", "missing".into())),
    };
    if used == 0 {
        return Ok(Vec::new());
    }
    let ls = c.length_scale()?;
    let types = prm
        .get("FORCE_PLATFORM", "TYPE")
        .map(|p| p.as_i64s())
        .unwrap_or_default();
    let chan_p = prm
        .get("FORCE_PLATFORM", "CHANNEL")
        .ok_or_else(|| bad("CHANNEL", "missing".into()))?;
    let chans = chan_p.as_i64s();
    let chan_stride = chan_p.dims.first().copied().unwrap_or(0);
    let corners = prm
        .get("FORCE_PLATFORM", "CORNERS")
        .map(|p| p.as_f64s())
        .unwrap_or_default();
    let origins = prm
        .get("FORCE_PLATFORM", "ORIGIN")
        .map(|p| p.as_f64s())
        .unwrap_or_default();
    let cal = prm.get("FORCE_PLATFORM", "CAL_MATRIX");
    let poly = prm
        .get("FORCE_PLATFORM", "FPCOPPOLY")
        .map(|p| p.as_f64s())
        .unwrap_or_default();
    let n_analog = c.analog.labels.len();
    let zero_frames = prm
        .get("FORCE_PLATFORM", "ZERO")
        .map(|p| p.as_i64s())
        .filter(|z| z.len() >= 2)
        .map(|z| [z[0], z[1]]);
    let mut out = Vec::with_capacity(used);
    for i in 0..used {
        let kind = match types.get(i) {
            Some(1) => PlatformType::Type1,
            Some(2) => PlatformType::Type2,
            Some(3) => PlatformType::Type3,
            Some(4) => PlatformType::Type4,
            Some(t) => {
                return Err(bad(
                    "TYPE",
                    format!(
                        "platform {} has type {t}; types 1, 2, 3 and 4 are supported",
                        i + 1
                    ),
                ))
            }
            None => {
                return Err(bad(
                    "TYPE",
                    format!("{} values for {used} platforms", types.len()),
                ))
            }
        };
        let nch = kind.channels();
        if chan_stride < nch {
            return Err(bad(
                "CHANNEL",
                format!(
                    "{chan_stride} channels per platform; type {} needs {nch}",
                    kind.number()
                ),
            ));
        }
        let mut channels = Vec::with_capacity(nch);
        for j in 0..nch {
            let k = chans.get(i * chan_stride + j).copied().ok_or_else(|| {
                bad(
                    "CHANNEL",
                    format!("no channel {} for platform {}", j + 1, i + 1),
                )
            })?;
            if k < 1 || k as usize > n_analog {
                return Err(bad("CHANNEL", format!("platform {} channel {} is analog channel {k}, but the file has {n_analog} channels", i + 1, j + 1)));
            }
            channels.push(k as usize - 1);
        }
        if corners.len() < 12 * (i + 1) {
            return Err(bad(
                "CORNERS",
                format!(
                    "{} values; 12 per platform needed for {used} platforms",
                    corners.len()
                ),
            ));
        }
        let mut cs = [[0.0; 3]; 4];
        for (k, cc) in cs.iter_mut().enumerate() {
            for d in 0..3 {
                cc[d] = corners[12 * i + 3 * k + d] * ls;
            }
        }
        if origins.len() < 3 * (i + 1) {
            return Err(bad(
                "ORIGIN",
                format!(
                    "{} values; 3 per platform needed for {used} platforms",
                    origins.len()
                ),
            ));
        }
        let mut origin = [
            origins[3 * i] * ls,
            origins[3 * i + 1] * ls,
            origins[3 * i + 2] * ls,
        ];
        if kind == PlatformType::Type1 {
            origin[0] = 0.0;
            origin[1] = 0.0;
        }
        let origin_negated = origin[2] > 0.0;
        if origin_negated {
            if kind == PlatformType::Type3 {
                origin[2] = -origin[2];
            } else {
                origin = [-origin[0], -origin[1], -origin[2]];
            }
        }
        let centre = [0, 1, 2].map(|d| (cs[0][d] + cs[1][d] + cs[2][d] + cs[3][d]) / 4.0);
        let x = sub(cs[0], cs[1]);
        let y0 = sub(cs[0], cs[3]);
        let z = cross(x, y0);
        let y = cross(z, x);
        let (nx, ny, nz) = (norm(x), norm(y), norm(z));
        if !(nx > 0.0 && ny > 0.0 && nz > 0.0 && nx.is_finite() && ny.is_finite() && nz.is_finite())
        {
            return Err(bad(
                "CORNERS",
                format!("the corners of platform {} do not span a plane", i + 1),
            ));
        }
        let (x, y, z) = (x.map(|v| v / nx), y.map(|v| v / ny), z.map(|v| v / nz));
        let rotation = [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]];
        let cal_matrix = if kind == PlatformType::Type4 {
            let p = cal.ok_or_else(|| bad("CAL_MATRIX", "missing; required for type 4".into()))?;
            let v = p.as_f64s();
            if v.is_empty() {
                let mut m = [[0.0; 6]; 6];
                for (k, row) in m.iter_mut().enumerate() {
                    row[k] = 1.0;
                }
                Some(m)
            } else {
                let skip =
                    p.dims.first().copied().unwrap_or(0) * p.dims.get(1).copied().unwrap_or(0);
                if p.dims.len() < 2 || p.dims[0] < 6 || p.dims[1] < 6 || v.len() < skip * (i + 1) {
                    return Err(bad(
                        "CAL_MATRIX",
                        format!(
                            "dimensions {:?} do not hold a 6x6 matrix for platform {}",
                            p.dims,
                            i + 1
                        ),
                    ));
                }
                let mut m = [[0.0; 6]; 6];
                for (r, row) in m.iter_mut().enumerate() {
                    for (col, val) in row.iter_mut().enumerate() {
                        *val = v[skip * i + col * p.dims[0] + r];
                    }
                }
                Some(m)
            }
        } else {
            None
        };
        let mut cop_poly = [0.0; 12];
        if kind == PlatformType::Type3 && poly.len() >= 12 * (i + 1) {
            cop_poly.copy_from_slice(&poly[12 * i..12 * i + 12]);
        }
        out.push(ForcePlatform {
            index: i,
            kind,
            channels,
            corners: cs,
            centre,
            origin,
            rotation,
            cal_matrix,
            cop_poly,
            length_scale: ls,
            origin_negated,
            zero_frames,
        });
    }
    Ok(out)
}

impl ForcePlatform {
    /// Plate-frame force (N) and moments about the sensor origin and about the surface
    /// centre (N·m) at every analog sample.
    #[allow(clippy::type_complexity, clippy::needless_range_loop)]
    fn plate_frame(&self, c: &C3d) -> (Vec<[f64; 3]>, Vec<[f64; 3]>, Vec<[f64; 3]>) {
        let n = c.analog.samples.first().map_or(0, |s| s.len());
        let ch: Vec<&[f64]> = self
            .channels
            .iter()
            .map(|&k| c.analog.samples[k].as_slice())
            .collect();
        let ls = self.length_scale;
        let o = self.origin;
        let mut f = Vec::with_capacity(n);
        let mut mo = Vec::with_capacity(n);
        let mut mc = Vec::with_capacity(n);
        for s in 0..n {
            let (force, m_origin, m_centre) = match self.kind {
                PlatformType::Type1 => {
                    let force = [ch[0][s], ch[1][s], ch[2][s]];
                    let cop = [ch[3][s] * ls, ch[4][s] * ls, 0.0];
                    let m_centre = add(cross(cop, force), [0.0, 0.0, ch[5][s] * ls]);
                    (force, sub(m_centre, cross(force, o)), m_centre)
                }
                PlatformType::Type2 | PlatformType::Type4 => {
                    let mut v = [ch[0][s], ch[1][s], ch[2][s], ch[3][s], ch[4][s], ch[5][s]];
                    if let Some(m) = &self.cal_matrix {
                        let raw = v;
                        for (r, row) in m.iter().enumerate() {
                            v[r] = row.iter().zip(&raw).map(|(a, b)| a * b).sum();
                        }
                    }
                    let force = [v[0], v[1], v[2]];
                    let m_origin = [v[3] * ls, v[4] * ls, v[5] * ls];
                    (force, m_origin, add(m_origin, cross(force, o)))
                }
                PlatformType::Type3 => {
                    let c8: [f64; 8] = std::array::from_fn(|k| ch[k][s]);
                    let force = [c8[0] + c8[1], c8[2] + c8[3], c8[4] + c8[5] + c8[6] + c8[7]];
                    let (a, b) = (o[0], o[1]);
                    let m_origin = [
                        b * (c8[4] + c8[5] - c8[6] - c8[7]),
                        a * (c8[5] + c8[6] - c8[4] - c8[7]),
                        b * (c8[1] - c8[0]) + a * (c8[2] - c8[3]),
                    ];
                    (
                        force,
                        m_origin,
                        add(m_origin, cross(force, [0.0, 0.0, o[2]])),
                    )
                }
            };
            f.push(force);
            mo.push(m_origin);
            mc.push(m_centre);
        }
        (f, mo, mc)
    }

    /// Output at the analog rate (see the module docs for every convention).
    pub fn data(&self, c: &C3d, opts: &PlatformOptions) -> Result<PlatformData> {
        let (mut f, mut mo, mut mc) = self.plate_frame(c);
        let rate = c.analog.rate_hz;
        let t0 = c.frame_time(0);
        let time: Vec<f64> = (0..f.len()).map(|i| t0 + i as f64 / rate).collect();
        if let Some((a, b)) = opts.offset_window_s {
            let idx: Vec<usize> = (0..time.len())
                .filter(|&i| time[i] >= a && time[i] <= b)
                .collect();
            if idx.is_empty() {
                return Err(MocapError::new(&c.source, crate::error::Location::None, format!(
                    "platform {}: the offset window {a}..{b} s holds no sample (data span {}..{} s)",
                    self.index + 1,
                    time.first().copied().unwrap_or(0.0),
                    time.last().copied().unwrap_or(0.0)
                )));
            }
            for series in [&mut f, &mut mo, &mut mc] {
                let mut mean = [0.0; 3];
                for &i in &idx {
                    for d in 0..3 {
                        mean[d] += series[i][d];
                    }
                }
                let mean = mean.map(|m| m / idx.len() as f64);
                for v in series.iter_mut() {
                    *v = sub(*v, mean);
                }
            }
        }
        Ok(self.derive(rate, time, f, mo, mc, opts.threshold_n))
    }

    /// Output averaged over the analog samples of each 3D frame (mean of the plate-frame
    /// force and moments over the `samples_per_frame` samples of the frame, then CoP and
    /// free moment from those means), timed at the frames' times.
    pub fn data_at_frames(&self, c: &C3d, opts: &PlatformOptions) -> Result<PlatformData> {
        let full = self.data(c, opts)?;
        let spf = c.analog.samples_per_frame.max(1);
        let nf = full.force_plate.len() / spf;
        let mean = |v: &[[f64; 3]]| -> Vec<[f64; 3]> {
            (0..nf)
                .map(|k| {
                    let mut m = [0.0; 3];
                    for s in &v[k * spf..(k + 1) * spf] {
                        for d in 0..3 {
                            m[d] += s[d];
                        }
                    }
                    m.map(|x| x / spf as f64)
                })
                .collect()
        };
        let f = mean(&full.force_plate);
        let mo = mean(&full.moment_origin_plate);
        let mc = mean(&full.moment_plate);
        let time = (0..nf).map(|i| c.frame_time(i)).collect();
        Ok(self.derive(c.point_rate_hz, time, f, mo, mc, opts.threshold_n))
    }

    /// The lab axis the plate normal lies along (0, 1, 2 for X, Y, Z): the lab vertical the
    /// plate's vertical force is measured along; up is its positive direction (Z-up and Y-up
    /// labs).
    pub fn vertical_axis(&self) -> usize {
        let z = [
            self.rotation[0][2],
            self.rotation[1][2],
            self.rotation[2][2],
        ];
        (0..3)
            .max_by(|&a, &b| z[a].abs().total_cmp(&z[b].abs()))
            .unwrap_or(2)
    }

    /// (lab-frame forces on the subject) => a warning if the plate is loaded (|vertical| ≥
    /// `threshold_n`, at least 20 N) and the vertical force points down at every loaded
    /// sample: a ground reaction pushes the subject up, so the plate's sign or calibration is
    /// probably wrong.
    fn sign_check(&self, force: &[[f64; 3]], threshold_n: f64) -> Vec<String> {
        let ax = self.vertical_axis();
        let thr = threshold_n.max(20.0);
        let (mut loaded, mut up, mut peak) = (0usize, 0usize, 0.0f64);
        for f in force {
            let v = f[ax];
            if v.abs() >= thr {
                loaded += 1;
                if v > 0.0 {
                    up += 1;
                }
                if v < peak {
                    peak = v;
                }
            }
        }
        if loaded == 0 || up > 0 {
            return Vec::new();
        }
        vec![format!(
            "force platform {}: the reaction on the subject points down (negative along lab {}, the plate normal) at all {loaded} loaded samples (|F| >= {thr} N), peak {:.1} N; the plate's sign or calibration is probably wrong (check FORCE_PLATFORM:CORNERS order, CAL_MATRIX and ANALOG:SCALE signs)",
            self.index + 1,
            ["X", "Y", "Z"][ax],
            peak
        )]
    }

    /// (lab-frame forces, threshold) => a warning if the plate reads a load above the
    /// threshold in nearly the whole trial (≥ 95 % of the samples): an empty plate's offset
    /// (amplifier drift, not zeroed) then counts as contact, and the centre of pressure of the
    /// noise is used. Nothing is subtracted here (ezc3d does not either; `FORCE_PLATFORM:ZERO`,
    /// the frames meant for zeroing, is named when the file has it).
    fn offset_check(&self, force: &[[f64; 3]], threshold_n: f64) -> Vec<String> {
        let ax = self.vertical_axis();
        let mut v: Vec<f64> = force.iter().map(|f| f[ax].abs()).filter(|x| x.is_finite()).collect();
        if v.len() < 20 || threshold_n <= 0.0 {
            return Vec::new();
        }
        let loaded = v.iter().filter(|&&x| x >= threshold_n).count();
        if (loaded as f64) < 0.95 * v.len() as f64 {
            return Vec::new();
        }
        v.sort_by(f64::total_cmp);
        let low = v[v.len() / 20];
        vec![format!(
            "force platform {}: |F| along the plate normal is at or above the {threshold_n} N threshold in {loaded} of {} samples (its lowest 5 % reach {low:.1} N): if the plate is not loaded the whole trial, it reads an offset (not zeroed) and its noise counts as contact; remove the offset or raise the threshold{}",
            self.index + 1,
            v.len(),
            if self.zero_frames.is_some_and(|z| z[1] >= z[0]) { format!(" (FORCE_PLATFORM:ZERO names frames {}..{} for zeroing; it is not applied)", self.zero_frames.unwrap()[0], self.zero_frames.unwrap()[1]) } else { String::new() }
        )]
    }

    fn derive(
        &self,
        rate_hz: f64,
        time: Vec<f64>,
        f: Vec<[f64; 3]>,
        mo: Vec<[f64; 3]>,
        mc: Vec<[f64; 3]>,
        threshold_n: f64,
    ) -> PlatformData {
        let r = &self.rotation;
        let n = f.len();
        let mut force = Vec::with_capacity(n);
        let mut moment = Vec::with_capacity(n);
        let mut moment_origin = Vec::with_capacity(n);
        let mut cop = Vec::with_capacity(n);
        let mut free = Vec::with_capacity(n);
        let mut undefined = 0;
        for s in 0..n {
            force.push(rot(r, f[s]));
            moment.push(rot(r, mc[s]));
            moment_origin.push(rot(r, mo[s]));
            let fz = f[s][2];
            if fz.is_nan() || fz.abs() < threshold_n || fz == 0.0 {
                undefined += 1;
                cop.push([f64::NAN; 3]);
                free.push([f64::NAN; 3]);
                continue;
            }
            // For type 1 this recovers the channels' CoP exactly (M_c = CoP x F + Tz z).
            let mut p = [-mc[s][1] / fz, mc[s][0] / fz, 0.0];
            if self.kind == PlatformType::Type3 && self.cop_poly.iter().any(|&c| c != 0.0) {
                // Kistler's correction: coefficients for the CoP in mm, offsets in mm
                let (dx, dy) = kistler_cop_offset_mm(&self.cop_poly, p[0] * 1e3, p[1] * 1e3);
                p[0] -= dx * 1e-3;
                p[1] -= dy * 1e-3;
            }
            free.push(rot(r, add(mc[s], cross(f[s], p))));
            cop.push(add(rot(r, p), self.centre));
        }
        let mut warnings = self.sign_check(&force, threshold_n);
        warnings.extend(self.offset_check(&force, threshold_n));
        if self.kind == PlatformType::Type3 && self.origin_negated {
            // said: ezc3d reads such a file with a and b negated as well (a mirrored CoP)
            warnings.push(format!(
                "platform {} (type 3, Kistler): ORIGIN was stored with az0 > 0; az0 is negated (the plate's sensors are below its surface) and a = {:.1} mm, b = {:.1} mm are kept (the sensors' offsets); ezc3d negates all three, which mirrors the centre of pressure about the plate's centre",
                self.index + 1, self.origin[0] * 1e3, self.origin[1] * 1e3
            ));
        }
        PlatformData {
            rate_hz,
            time,
            force,
            moment_origin,
            moment,
            cop,
            free_moment: free,
            threshold_n,
            n_cop_undefined: undefined,
            warnings,
            force_plate: f,
            moment_plate: mc,
            moment_origin_plate: mo,
        }
    }
}
