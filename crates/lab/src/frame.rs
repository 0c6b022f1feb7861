//! The lab frame resolved from the data.
//!
//! # Conventions
//! * **Analysis frame**: X along the direction of progression (forward), Y up (against
//!   gravity), Z = X × Y, which is the subject's **right** when walking forward. A planar
//!   (sagittal) study uses X and Y and is viewed from the subject's right (from +Z), so
//!   counter-clockwise is positive about +Z.
//! * [`LabFrame::rotation`] is row-major and maps **lab → analysis**: `v_analysis = R v_lab`;
//!   its rows are the lab components of forward, up and right. Positions are rotated about the
//!   lab origin (no translation), so a CoP and the markers stay consistent.
//! * **Vertical** (`auto`): from the force plates when any plate is loaded — the corner normal
//!   of each loaded plate (`Plate::corner_normal`), oriented along that plate's mean loaded
//!   force (a ground reaction on the subject points up), or that mean force's direction itself
//!   for a plate without corners (read from a table; as that force leans by the net fore-aft
//!   impulse of the window, a few degrees in running, it is rounded to the nearest lab axis
//!   when within 25°, like the markers' estimate); else from the markers — the mean over
//!   the frames of (pelvis/trunk/head markers − foot markers), which fixes the vertical only to
//!   ~10° (trunk lean), so it is rounded to the nearest lab axis when within 25°. The upper
//!   markers are the preset's ASIS, PSIS, sacrum, shoulders, head and hip joint centres; the
//!   foot markers its heels, toes and ankles.
//! * **Forward** (`auto`): the mean horizontal displacement, first to last valid sample inside
//!   the analysed window, of the pelvis (else trunk/head) markers; when they move less than
//!   0.2 m (a jump, standing), the pelvis facing direction (mid-ASIS − mid-PSIS/sacrum).
//! * **Snapping**: an axis found within `snap_deg` (default 2°) of a lab axis is replaced by
//!   that lab axis exactly (forward only among lab axes perpendicular to the vertical), so data
//!   recorded in x-forward/y-up labs (Winter's walk, the ISB benchmark) are not rotated by a
//!   fraction of a degree.
//! * **Heading**: the direction of the horizontal velocity of the pelvis markers averaged over
//!   ±0.5 s (about one stride, which removes the side-to-side sway); frames moving slower than
//!   0.3 m/s are ignored. A turn of more than `heading_warn_deg` (15°) within the window is a
//!   warning, as one rotation per trial cannot follow it.

use crate::plates::Plate;
use crate::presets::{Landmark, Preset, Side};
use crate::report::{LabError, LabWarning};
use crate::vec3::{angle_deg, cross, dot, finite, mat_vec, norm, scale, sub, unit, V3};
use myodyn_mocap::c3d::PlatformData;
use myodyn_mocap::MarkerSet;
use std::path::Path;

/// An axis as the user specifies it: `"auto"` or a signed lab axis `"+x"`, `"-y"`, `"z"` ...
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AxisSpec {
    /// Resolved from the data.
    Auto,
    /// A unit vector in lab axes.
    Lab([f64; 3]),
}

impl AxisSpec {
    /// Parses `"auto"`, `"+x"`, `"-x"`, `"x"` (= `"+x"`), likewise y and z, case-insensitive.
    ///
    /// # Errors
    /// Any other text, with the accepted forms.
    pub fn parse(s: &str) -> Result<AxisSpec, String> {
        let t = s.trim().to_ascii_lowercase();
        if t == "auto" {
            return Ok(AxisSpec::Auto);
        }
        let (sign, axis) = match t.strip_prefix('-') {
            Some(a) => (-1.0, a),
            None => (1.0, t.strip_prefix('+').unwrap_or(&t)),
        };
        let k = match axis {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => {
                return Err(format!(
                    "axis '{s}': expected \"auto\" or a signed lab axis: +x, -x, +y, -y, +z, -z"
                ))
            }
        };
        let mut v = [0.0; 3];
        v[k] = sign;
        Ok(AxisSpec::Lab(v))
    }
}

/// Options of [`resolve_lab_frame`].
#[derive(Debug, Clone, PartialEq)]
pub struct FrameOptions {
    /// Vertical (up) axis.
    pub vertical: AxisSpec,
    /// Forward (progression) axis.
    pub forward: AxisSpec,
    /// Analysed time window (file time, s); `None` = the whole trial.
    pub window_s: Option<(f64, f64)>,
    /// Axes found within this angle of a lab axis are snapped to it, degrees (0 = never).
    pub snap_deg: f64,
    /// Heading change within the window above which a warning is given, degrees.
    pub heading_warn_deg: f64,
    /// Explicit axes disagreeing with the data by more than this give a warning, degrees.
    pub disagree_warn_deg: f64,
    /// Force magnitude above which a plate sample counts as loaded, N.
    pub load_threshold_n: f64,
    /// Labels of upper-body markers (hip joint centres, pelvis) used besides the preset's: a
    /// planar data set names its hip landmark here. With no pelvis markers of the preset they
    /// are also the markers whose travel gives the direction of progression.
    pub upper_labels: Vec<String>,
    /// Labels of foot markers (ankle, toe, heel) used besides the preset's.
    pub foot_labels: Vec<String>,
}

impl Default for FrameOptions {
    fn default() -> Self {
        FrameOptions {
            vertical: AxisSpec::Auto,
            forward: AxisSpec::Auto,
            window_s: None,
            snap_deg: 2.0,
            heading_warn_deg: 15.0,
            disagree_warn_deg: 30.0,
            load_threshold_n: 50.0,
            upper_labels: Vec::new(),
            foot_labels: Vec::new(),
        }
    }
}

/// Where an axis came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisSource {
    /// Given by the user.
    Explicit,
    /// Plate normals oriented by the loads.
    Plates,
    /// Upper-body markers above foot markers.
    Markers,
    /// Displacement of the pelvis (or other) markers over the window.
    Progression,
    /// Pelvis facing direction (ASIS ahead of PSIS/sacrum), used when the subject does not
    /// travel.
    PelvisFacing,
}

/// Overall source of the frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameSource {
    /// Both axes given explicitly.
    Explicit,
    /// Both axes found in the data and snapped to lab axes.
    Snapped,
    /// Otherwise (at least one axis found in the data and not snapped).
    Auto,
}

/// The resolved lab frame of one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct LabFrame {
    /// Lab → analysis rotation (rows: forward, up, right in lab components).
    pub rotation: [[f64; 3]; 3],
    /// Forward (progression) unit vector, lab axes.
    pub forward_lab: [f64; 3],
    /// Up unit vector, lab axes.
    pub vertical_lab: [f64; 3],
    /// Right unit vector (forward × up), lab axes.
    pub right_lab: [f64; 3],
    /// Overall source.
    pub source: FrameSource,
    /// Source of the vertical.
    pub vertical_source: AxisSource,
    /// Source of the forward axis.
    pub forward_source: AxisSource,
    /// Whether the vertical was snapped to a lab axis.
    pub vertical_snapped: bool,
    /// Whether the forward axis was snapped to a lab axis.
    pub forward_snapped: bool,
    /// Largest change of heading within the window, degrees (`None` when the subject does not
    /// travel fast enough to have a heading).
    pub heading_change_deg: Option<f64>,
    /// Warnings (heading turn, explicit axes disagreeing with the data, ...).
    pub warnings: Vec<LabWarning>,
}

fn lab_axis_name(v: V3) -> String {
    let k = (0..3)
        .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
        .unwrap_or(0);
    let exact = (0..3).all(|j| j == k || v[j] == 0.0);
    if exact {
        format!("{}{}", if v[k] > 0.0 { "+" } else { "-" }, ["x", "y", "z"][k])
    } else {
        format!("({:.4}, {:.4}, {:.4})", v[0], v[1], v[2])
    }
}

impl LabFrame {
    /// A lab vector (or a position, about the lab origin) in analysis axes.
    pub fn to_analysis(&self, v: [f64; 3]) -> [f64; 3] {
        mat_vec(&self.rotation, v)
    }

    /// An analysis-frame vector back in lab axes (`Rᵀ v`).
    pub fn to_lab(&self, v: [f64; 3]) -> [f64; 3] {
        let r = &self.rotation;
        [
            r[0][0] * v[0] + r[1][0] * v[1] + r[2][0] * v[2],
            r[0][1] * v[0] + r[1][1] * v[1] + r[2][1] * v[2],
            r[0][2] * v[0] + r[1][2] * v[1] + r[2][2] * v[2],
        ]
    }

    /// Rotates every marker position into the analysis frame (NaN stays NaN).
    pub fn rotate_markers(&self, m: &mut MarkerSet) {
        for traj in &mut m.positions {
            for p in traj.iter_mut() {
                *p = self.to_analysis(*p);
            }
        }
    }

    /// Rotates a plate's lab-axis output (force, moments, CoP, free moment) into the analysis
    /// frame; the plate-frame fields are left as they are.
    pub fn rotate_platform_data(&self, d: &mut PlatformData) {
        for series in [
            &mut d.force,
            &mut d.moment_origin,
            &mut d.moment,
            &mut d.cop,
            &mut d.free_moment,
        ] {
            for v in series.iter_mut() {
                *v = self.to_analysis(*v);
            }
        }
    }

    /// Rotates a plate (corners and output) into the analysis frame.
    pub fn rotate_plate(&self, p: &mut Plate) {
        for c in &mut p.corners {
            *c = self.to_analysis(*c);
        }
        self.rotate_platform_data(&mut p.data);
    }

    /// Rotates markers and plates together (the one call a pipeline needs).
    pub fn rotate_trial(&self, markers: &mut MarkerSet, plates: &mut [Plate]) {
        self.rotate_markers(markers);
        for p in plates {
            self.rotate_plate(p);
        }
    }

    /// One line describing the frame, e.g. `forward -y, up +z (plates, snapped; ...)`.
    pub fn describe(&self) -> String {
        format!(
            "forward {} ({:?}{}), up {} ({:?}{}), right {}, heading change {}",
            lab_axis_name(self.forward_lab),
            self.forward_source,
            if self.forward_snapped { ", snapped" } else { "" },
            lab_axis_name(self.vertical_lab),
            self.vertical_source,
            if self.vertical_snapped { ", snapped" } else { "" },
            lab_axis_name(self.right_lab),
            self.heading_change_deg
                .map_or("n/a".to_string(), |h| format!("{h:.1} deg")),
        )
    }
}

/// The six signed lab axes.
const LAB_AXES: [V3; 6] = [
    [1.0, 0.0, 0.0],
    [-1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, -1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, 0.0, -1.0],
];

/// The lab axis nearest to `v` (unit) if within `tol_deg`, among those perpendicular to
/// `perp_to` when given.
fn snap(v: V3, tol_deg: f64, perp_to: Option<V3>) -> Option<V3> {
    LAB_AXES
        .iter()
        .filter(|a| perp_to.is_none_or(|p| dot(**a, p) == 0.0))
        .map(|a| (*a, angle_deg(v, *a)))
        .filter(|(_, ang)| *ang <= tol_deg)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(a, _)| a)
}

fn horizontal(v: V3, up: V3) -> V3 {
    sub(v, scale(up, dot(v, up)))
}

/// Marker indices of the given landmarks (all sides) that the preset resolves.
fn landmark_indices(m: &MarkerSet, preset: Option<&Preset>, lms: &[Landmark]) -> Vec<usize> {
    let Some(p) = preset else { return Vec::new() };
    let mut out = Vec::new();
    for &lm in lms {
        for side in [Side::Left, Side::Right, Side::Centre] {
            if let Some(i) = p.resolve(lm, side, &m.labels).and_then(|l| m.index_of(l)) {
                if !out.contains(&i) {
                    out.push(i);
                }
            }
        }
    }
    out
}

/// `landmark_indices` plus the markers named in `extra` (those the file has).
fn indices_with(m: &MarkerSet, preset: Option<&Preset>, lms: &[Landmark], extra: &[String]) -> Vec<usize> {
    let mut out = landmark_indices(m, preset, lms);
    for l in extra {
        if let Some(i) = m.index_of(l) {
            if !out.contains(&i) {
                out.push(i);
            }
        }
    }
    out
}

fn mean_of(m: &MarkerSet, idx: &[usize], f: usize) -> Option<V3> {
    let mut s = [0.0; 3];
    let mut n = 0;
    for &i in idx {
        let p = m.positions[i][f];
        if finite(p) {
            for d in 0..3 {
                s[d] += p[d];
            }
            n += 1;
        }
    }
    (n > 0).then(|| scale(s, 1.0 / n as f64))
}

/// Vertical from the plates: sum of the loaded plates' corner normals, each oriented along its
/// mean loaded force. Also returns the direction of the mean loaded force itself, and whether
/// every loaded plate had corners (without corners the mean force stands for the normal, which
/// it matches only to the net fore-aft impulse: a few degrees).
fn vertical_from_plates(plates: &[Plate], threshold: f64) -> Option<(V3, V3, bool)> {
    let mut normal_sum = [0.0; 3];
    let mut force_sum = [0.0; 3];
    let mut any = false;
    let mut all_corners = true;
    for p in plates {
        let mut fsum = [0.0; 3];
        let mut n = 0usize;
        for f in &p.data.force {
            if finite(*f) && norm(*f) > threshold {
                fsum = crate::vec3::add(fsum, *f);
                n += 1;
            }
        }
        if n == 0 {
            continue;
        }
        // No corners (a plate read from a table): its mean loaded force stands for the normal.
        let corner = p.corner_normal();
        all_corners &= corner.is_some();
        let Some(nrm) = corner.or_else(|| unit(fsum)) else { continue };
        let nrm = if dot(nrm, fsum) < 0.0 { scale(nrm, -1.0) } else { nrm };
        normal_sum = crate::vec3::add(normal_sum, nrm);
        force_sum = crate::vec3::add(force_sum, fsum);
        any = true;
    }
    if !any {
        return None;
    }
    Some((unit(normal_sum)?, unit(force_sum)?, all_corners))
}

const UPPER: [Landmark; 6] = [
    Landmark::HipCentre,
    Landmark::Asis,
    Landmark::Psis,
    Landmark::Sacrum,
    Landmark::Shoulder,
    Landmark::Head,
];
const FEET: [Landmark; 3] = [Landmark::Heel, Landmark::Toe, Landmark::Ankle];
const PELVIS: [Landmark; 3] = [Landmark::Asis, Landmark::Psis, Landmark::Sacrum];

fn frames_in_window(m: &MarkerSet, window: Option<(f64, f64)>) -> Vec<usize> {
    (0..m.n_frames())
        .filter(|&f| window.is_none_or(|(a, b)| m.time[f] >= a && m.time[f] <= b))
        .collect()
}

/// Mean over frames of (upper-body centroid − foot centroid), unit.
fn vertical_from_markers(m: &MarkerSet, preset: Option<&Preset>, frames: &[usize], opts: &FrameOptions) -> Option<V3> {
    let up = indices_with(m, preset, &UPPER, &opts.upper_labels);
    let low = indices_with(m, preset, &FEET, &opts.foot_labels);
    if up.is_empty() || low.is_empty() {
        return None;
    }
    let mut s = [0.0; 3];
    let mut n = 0;
    for &f in frames {
        if let (Some(a), Some(b)) = (mean_of(m, &up, f), mean_of(m, &low, f)) {
            s = crate::vec3::add(s, sub(a, b));
            n += 1;
        }
    }
    (n > 0).then(|| unit(s)).flatten()
}

/// Mean horizontal displacement (first → last finite sample in the window) of the markers.
fn progression(m: &MarkerSet, idx: &[usize], frames: &[usize], up: V3) -> Option<V3> {
    let mut s = [0.0; 3];
    let mut n = 0;
    for &i in idx {
        let tr = &m.positions[i];
        let first = frames.iter().find(|&&f| finite(tr[f]));
        let last = frames.iter().rev().find(|&&f| finite(tr[f]));
        if let (Some(&a), Some(&b)) = (first, last) {
            if b > a {
                s = crate::vec3::add(s, horizontal(sub(tr[b], tr[a]), up));
                n += 1;
            }
        }
    }
    (n > 0).then(|| scale(s, 1.0 / n as f64))
}

/// Pelvis facing: mean over frames of mid-ASIS − mid-(PSIS or sacrum), horizontal.
fn pelvis_facing(m: &MarkerSet, preset: Option<&Preset>, frames: &[usize], up: V3) -> Option<V3> {
    let asis = landmark_indices(m, preset, &[Landmark::Asis]);
    let back = landmark_indices(m, preset, &[Landmark::Psis, Landmark::Sacrum]);
    if asis.is_empty() || back.is_empty() {
        return None;
    }
    let mut s = [0.0; 3];
    for &f in frames {
        if let (Some(a), Some(b)) = (mean_of(m, &asis, f), mean_of(m, &back, f)) {
            s = crate::vec3::add(s, sub(a, b));
        }
    }
    unit(horizontal(s, up))
}

/// Heading change (degrees) of the ±0.5 s mean horizontal velocity of the markers `idx`, and
/// the frames (indices) of its extremes.
fn heading_change(
    m: &MarkerSet,
    idx: &[usize],
    frames: &[usize],
    fwd: V3,
    up: V3,
) -> Option<(f64, usize, usize)> {
    let right = cross(fwd, up);
    let k = ((0.5 * m.rate_hz).round() as usize).max(1);
    let (Some(&f0), Some(&f1)) = (frames.first(), frames.last()) else {
        return None;
    };
    let mut prev: Option<f64> = None;
    let mut unwrapped: Vec<(usize, f64)> = Vec::new();
    for f in f0 + k..=f1.saturating_sub(k) {
        let mut v = [0.0; 3];
        let mut n = 0;
        for &i in idx {
            let (a, b) = (m.positions[i][f - k], m.positions[i][f + k]);
            if finite(a) && finite(b) {
                v = crate::vec3::add(v, sub(b, a));
                n += 1;
            }
        }
        if n == 0 {
            continue;
        }
        let dt = 2.0 * k as f64 / m.rate_hz;
        let v = scale(v, 1.0 / (n as f64 * dt));
        let h = horizontal(v, up);
        if norm(h) < 0.3 {
            continue;
        }
        let mut th = dot(h, right).atan2(dot(h, fwd));
        if let Some(p) = prev {
            while th - p > std::f64::consts::PI {
                th -= 2.0 * std::f64::consts::PI;
            }
            while th - p < -std::f64::consts::PI {
                th += 2.0 * std::f64::consts::PI;
            }
        }
        prev = Some(th);
        unwrapped.push((f, th));
    }
    let lo = unwrapped.iter().min_by(|a, b| a.1.total_cmp(&b.1))?;
    let hi = unwrapped.iter().max_by(|a, b| a.1.total_cmp(&b.1))?;
    Some(((hi.1 - lo.1).to_degrees(), lo.0.min(hi.0), lo.0.max(hi.0)))
}

/// Resolves the lab frame of one trial (see the module docs for every rule).
///
/// `markers` in lab axes, metres; `plates` in lab axes (may be empty); `preset` says which
/// labels are pelvis, trunk and foot markers (`None`: no marker-based vertical, and the
/// progression uses every marker).
///
/// # Errors
/// Contradictory explicit axes (forward within 45° of the vertical), or an axis the data cannot
/// determine (no loaded plate and no upper-body/foot markers for the vertical; no marker
/// movement nor pelvis markers for the forward axis), naming the file.
pub fn resolve_lab_frame(
    markers: &MarkerSet,
    plates: &[Plate],
    preset: Option<&Preset>,
    opts: &FrameOptions,
) -> Result<LabFrame, LabError> {
    let file: &Path = &markers.source;
    let mut warnings = Vec::new();
    // Explicit axes as unit vectors (AxisSpec::Lab may be built by hand).
    let norm_spec = |a: AxisSpec, what: &str| -> Result<AxisSpec, LabError> {
        match a {
            AxisSpec::Auto => Ok(AxisSpec::Auto),
            AxisSpec::Lab(v) => unit(v).map(AxisSpec::Lab).ok_or_else(|| {
                LabError::new("lab-frame", file, None, format!("{what} axis {v:?} has no direction: expected a non-zero finite vector"))
            }),
        }
    };
    let opts = &FrameOptions {
        vertical: norm_spec(opts.vertical, "vertical")?,
        forward: norm_spec(opts.forward, "forward")?,
        ..opts.clone()
    };
    if let Err(e) = markers.check_shapes() {
        return Err(LabError::new("lab-frame", file, None, format!("marker set: {e}")));
    }
    for p in plates {
        if p.data.force.len() != p.data.time.len() {
            return Err(LabError::new(
                "lab-frame",
                file,
                None,
                format!("plate {}: {} times but {} forces", p.number, p.data.time.len(), p.data.force.len()),
            ));
        }
    }
    let frames = frames_in_window(markers, opts.window_s);
    if frames.is_empty() {
        return Err(LabError::new(
            "lab-frame",
            file,
            None,
            {
                let (a, b) = opts.window_s.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
                let t = |x: Option<&f64>| x.map_or("?".to_string(), |v| format!("{v}"));
                format!(
                    "no marker frame inside the analysed window ([time] start = {a}, end = {b} s); the markers span {} to {} s",
                    t(markers.time.first()),
                    t(markers.time.last())
                )
            },
        ));
    }
    let frame_range = Some((
        markers.frame_numbers[frames[0]],
        markers.frame_numbers[*frames.last().unwrap_or(&frames[0])],
    ));

    // (plates, markers) => (up vector, its source)
    let plate_up = vertical_from_plates(plates, opts.load_threshold_n);
    let marker_up = vertical_from_markers(markers, preset, &frames, opts);
    if let Some((normal, force_dir, _)) = plate_up {
        let a = angle_deg(normal, force_dir);
        if a > opts.disagree_warn_deg {
            warnings.push(LabWarning::new(
                "lab-frame",
                file,
                None,
                format!("the plates' corner normal and their mean loaded force differ by {a:.1} deg (expected a nearly vertical mean ground reaction)"),
            ));
        }
    }
    let data_up = plate_up.map(|p| p.0).or(marker_up);
    let (mut up, vertical_source) = match opts.vertical {
        AxisSpec::Lab(v) => {
            if let Some(d) = data_up {
                let a = angle_deg(v, d);
                if a > opts.disagree_warn_deg {
                    warnings.push(LabWarning::new(
                        "lab-frame",
                        file,
                        None,
                        format!(
                            "vertical = {} was given but the {} put up along {} ({a:.0} deg away)",
                            lab_axis_name(v),
                            if plate_up.is_some() { "force plates" } else { "markers" },
                            lab_axis_name(d)
                        ),
                    ));
                }
            }
            (v, AxisSource::Explicit)
        }
        AxisSpec::Auto => match (plate_up, marker_up) {
            (Some((n, _, corners)), mk) => {
                if let Some(mk) = mk {
                    let a = angle_deg(n, mk);
                    if a > opts.disagree_warn_deg {
                        warnings.push(LabWarning::new(
                            "lab-frame",
                            file,
                            frame_range,
                            format!("the plates put up along {} but the markers (pelvis/trunk above the feet) along {} ({a:.0} deg away); the plates are used", lab_axis_name(n), lab_axis_name(mk)),
                        ));
                    }
                }
                // plates without corners (a table): their mean loaded force gives the vertical
                // only to a few degrees (the net fore-aft impulse of the window), so it is
                // rounded to the nearest lab axis within 25 deg, as the markers' estimate is
                let n = if corners { n } else { snap(n, 25.0, None).unwrap_or(n) };
                (n, AxisSource::Plates)
            }
            (None, Some(mk)) => (snap(mk, 25.0, None).unwrap_or(mk), AxisSource::Markers),
            (None, None) => {
                return Err(LabError::new(
                    "lab-frame",
                    file,
                    frame_range,
                    "cannot find the vertical: no plate is loaded and no pelvis/trunk and foot markers were found; give vertical = \"+z\" (or the lab's up axis)",
                ))
            }
        },
    };
    let mut vertical_snapped = false;
    if vertical_source != AxisSource::Explicit && opts.snap_deg > 0.0 {
        if let Some(s) = snap(up, opts.snap_deg, None) {
            vertical_snapped = true;
            up = s;
        }
    }

    // (markers, up) => (forward vector, its source)
    let pelvis = {
        let p = landmark_indices(markers, preset, &PELVIS);
        if !p.is_empty() {
            p
        } else {
            let u = indices_with(markers, preset, &UPPER, &opts.upper_labels);
            if !u.is_empty() {
                u
            } else {
                (0..markers.n_markers()).collect()
            }
        }
    };
    let travel = progression(markers, &pelvis, &frames, up);
    let data_fwd = match travel {
        Some(t) if norm(t) >= 0.2 => Some((unit(t).unwrap_or(t), AxisSource::Progression)),
        _ => pelvis_facing(markers, preset, &frames, up).map(|f| (f, AxisSource::PelvisFacing)),
    };
    let (mut fwd, forward_source) = match opts.forward {
        AxisSpec::Lab(v) => {
            let c = dot(v, up).abs();
            if c > std::f64::consts::FRAC_1_SQRT_2 {
                return Err(LabError::new(
                    "lab-frame",
                    file,
                    None,
                    format!(
                        "forward = {} is (nearly) parallel to the vertical {}: the two axes must be perpendicular",
                        lab_axis_name(v),
                        lab_axis_name(up)
                    ),
                ));
            }
            if let Some((d, _)) = data_fwd {
                let a = angle_deg(unit(horizontal(v, up)).unwrap_or(v), d);
                if a > opts.disagree_warn_deg {
                    warnings.push(LabWarning::new(
                        "lab-frame",
                        file,
                        frame_range,
                        format!(
                            "forward = {} was given but the subject moves/faces along {} ({a:.0} deg away)",
                            lab_axis_name(v),
                            lab_axis_name(d)
                        ),
                    ));
                }
            }
            (unit(horizontal(v, up)).unwrap_or(v), AxisSource::Explicit)
        }
        AxisSpec::Auto => match data_fwd {
            Some((d, src)) => (d, src),
            None => {
                return Err(LabError::new(
                    "lab-frame",
                    file,
                    frame_range,
                    "cannot find the direction of progression: the markers move less than 0.2 m and no ASIS and PSIS/sacrum markers were found; give forward = \"+x\" (or the lab's axis)",
                ))
            }
        },
    };
    let mut forward_snapped = false;
    let up_is_lab = LAB_AXES.contains(&up);
    if forward_source != AxisSource::Explicit && opts.snap_deg > 0.0 && up_is_lab {
        if let Some(s) = snap(fwd, opts.snap_deg, Some(up)) {
            forward_snapped = true;
            fwd = s;
        }
    }
    // Exact orthonormal triad: forward made perpendicular to up, right = forward × up.
    let fwd = unit(horizontal(fwd, up)).unwrap_or(fwd);
    let right = cross(fwd, up);

    let heading = heading_change(markers, &pelvis, &frames, fwd, up);
    if let Some((h, a, b)) = heading {
        if h > opts.heading_warn_deg {
            warnings.push(LabWarning::new(
                "heading",
                file,
                Some((markers.frame_numbers[a], markers.frame_numbers[b])),
                format!("the walking direction turns by {h:.0} deg within the analysed window (more than {} deg): one lab rotation per trial cannot follow a turn; shorten the window", opts.heading_warn_deg),
            ));
        }
    }
    let source = match (vertical_source, forward_source) {
        (AxisSource::Explicit, AxisSource::Explicit) => FrameSource::Explicit,
        _ if (vertical_snapped || vertical_source == AxisSource::Explicit)
            && (forward_snapped || forward_source == AxisSource::Explicit) =>
        {
            FrameSource::Snapped
        }
        _ => FrameSource::Auto,
    };
    Ok(LabFrame {
        rotation: [fwd, up, right],
        forward_lab: fwd,
        vertical_lab: up,
        right_lab: right,
        source,
        vertical_source,
        forward_source,
        vertical_snapped,
        forward_snapped,
        heading_change_deg: heading.map(|h| h.0),
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_axes() {
        assert_eq!(AxisSpec::parse("auto"), Ok(AxisSpec::Auto));
        assert_eq!(AxisSpec::parse("+Z"), Ok(AxisSpec::Lab([0.0, 0.0, 1.0])));
        assert_eq!(AxisSpec::parse("-y"), Ok(AxisSpec::Lab([0.0, -1.0, 0.0])));
        assert_eq!(AxisSpec::parse("x"), Ok(AxisSpec::Lab([1.0, 0.0, 0.0])));
        let e = AxisSpec::parse("up").unwrap_err();
        assert!(e.contains("'up'") && e.contains("+x"), "{e}");
        assert!(AxisSpec::parse("+w").is_err());
    }

    #[test]
    fn snapping_rules() {
        let a = 1.5f64.to_radians();
        let v = [a.sin(), 0.0, a.cos()];
        assert_eq!(snap(v, 2.0, None), Some([0.0, 0.0, 1.0]));
        assert_eq!(snap(v, 1.0, None), None);
        assert_eq!(snap([1.0, 0.0, 0.0], 2.0, Some([1.0, 0.0, 0.0])), None);
    }
}
