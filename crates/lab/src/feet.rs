//! Force-plate contacts assigned to feet, and each foot's ground reaction.
//!
//! # Rules
//! * **Contact**: a contiguous interval of one plate whose vertical force on the subject
//!   (`F · up`, up from the [`LabFrame`]) rises above `on_threshold_n` (hysteresis: the
//!   interval runs from where the force rose through `off_threshold_n` before that to where it
//!   falls below `off_threshold_n`); intervals shorter than `min_contact_s` are dropped.
//! * **Which foot**: at every marker frame of the contact, the horizontal distance from the
//!   plate's CoP to each foot's marker polygon (heel, toe, ankle: the triangle, or the segment or
//!   point of those present; 0 inside) and the foot's speed (its slowest marker, horizontal).
//!   A foot *supports* the plate at a frame when it is within `max_distance_m` of the CoP and
//!   slower than `max_support_speed_m_s`. The plate goes to the foot that supports it in at least
//!   half of the frames while the other foot does so in fewer than 20 %; both ≥ 20 % is
//!   [`ContactSide::Both`], neither is [`ContactSide::Neither`]; those contacts are reported and
//!   not used. Confidence = (fraction of that foot) − (fraction of the other foot).
//! * **Events** (cross-check only): a `Foot Strike` event (context Left/Right) within
//!   `event_tolerance_s` of the contact start, or a `Left-FP` / `Right-FP` event inside the
//!   contact; an event naming the other side gives a warning.
//! * **Sum over plates**: force and moment about the lab origin are summed; the CoP is the point
//!   on the plane through the force-weighted mean of the plates' CoPs, perpendicular to up, about
//!   which the horizontal moment vanishes; the free moment is what remains (along up). With one
//!   plate, that plate's CoP and free moment are copied unchanged. Contact samples whose CoP the
//!   plate leaves undefined (below its own threshold) are not summed.
//! * **Outside contact**: force and free moment 0, CoP NaN, flag false.
//! * **At the marker frames**: mean of the analog samples `[t_k, t_k + 1/rate)` of frame k (the
//!   C3D layout): force and moment about the origin averaged, CoP and free moment recomputed from
//!   the means; the frame is in contact when more than half of its samples are.

use crate::frame::LabFrame;
use crate::plates::Plate;
use crate::presets::{FootMarkers, Side};
use crate::report::{LabError, LabWarning};
use crate::vec3::{add, cross, dot, finite, scale, sub, V3};
use myodyn_mocap::c3d::Event;
use myodyn_mocap::MarkerSet;

/// Options of [`assign_plates`].
#[derive(Debug, Clone, PartialEq)]
pub struct FeetOptions {
    /// Vertical force above which a contact starts, N.
    pub on_threshold_n: f64,
    /// Vertical force below which a contact ends, N.
    pub off_threshold_n: f64,
    /// Shortest contact kept, s.
    pub min_contact_s: f64,
    /// Largest CoP-to-foot distance for the foot to count as on the CoP, m.
    pub max_distance_m: f64,
    /// Largest speed of a supporting foot's slowest marker, m/s.
    pub max_support_speed_m_s: f64,
    /// Tolerance between a `Foot Strike` event and the contact start, s.
    pub event_tolerance_s: f64,
}

impl Default for FeetOptions {
    fn default() -> Self {
        FeetOptions {
            on_threshold_n: 40.0,
            off_threshold_n: 25.0,
            min_contact_s: 0.03,
            max_distance_m: 0.10,
            max_support_speed_m_s: 1.0,
            event_tolerance_s: 0.06,
        }
    }
}

/// Whose foot a contact was assigned to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactSide {
    /// Left foot.
    Left,
    /// Right foot.
    Right,
    /// Both feet (not used).
    Both,
    /// Neither foot's markers are on the CoP (not used).
    Neither,
}

/// One contact of one plate.
#[derive(Debug, Clone, PartialEq)]
pub struct PlateContact {
    /// 1-based plate number.
    pub plate: usize,
    /// First and last analog sample (0-based, inclusive).
    pub samples: (usize, usize),
    /// Start and end time, s (file time).
    pub start_s: f64,
    /// End time, s.
    pub end_s: f64,
    /// First and last marker frame number inside the contact (file numbering).
    pub frames: Option<(i64, i64)>,
    /// Assigned side.
    pub side: ContactSide,
    /// Median CoP-to-foot distance of the left foot over the contact, m.
    pub distance_left_m: Option<f64>,
    /// Same for the right foot, m.
    pub distance_right_m: Option<f64>,
    /// Fraction of the contact's frames in which the left foot supports the plate.
    pub support_left: f64,
    /// Same for the right foot.
    pub support_right: f64,
    /// Confidence of the assignment, 0..1.
    pub confidence: f64,
    /// Side the file's events give, if any.
    pub event_side: Option<Side>,
    /// Peak vertical force, N.
    pub peak_vertical_n: f64,
}

impl PlateContact {
    /// Whether the contact is used in a foot's reaction.
    pub fn used(&self) -> bool {
        matches!(self.side, ContactSide::Left | ContactSide::Right)
    }
}

/// Ground reaction on one foot, lab axes, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct FootReaction {
    /// Side.
    pub side: Side,
    /// Sampling rate, Hz.
    pub rate_hz: f64,
    /// Sample times, s.
    pub time: Vec<f64>,
    /// Force on the subject, N (0 outside contact).
    pub force: Vec<[f64; 3]>,
    /// Centre of pressure, m (NaN outside contact).
    pub cop: Vec<[f64; 3]>,
    /// Free moment about the CoP, N·m (0 outside contact).
    pub free_moment: Vec<[f64; 3]>,
    /// Whether the foot is on an assigned plate.
    pub contact: Vec<bool>,
}

impl FootReaction {
    fn zeros(side: Side, rate_hz: f64, time: Vec<f64>) -> Self {
        let n = time.len();
        FootReaction {
            side,
            rate_hz,
            time,
            force: vec![[0.0; 3]; n],
            cop: vec![[f64::NAN; 3]; n],
            free_moment: vec![[0.0; 3]; n],
            contact: vec![false; n],
        }
    }

    /// Rotates force, CoP and free moment into the frame's analysis axes (as
    /// [`LabFrame::rotate_trial`] does for markers and plates).
    pub fn rotate(&mut self, frame: &LabFrame) {
        for s in [&mut self.force, &mut self.cop, &mut self.free_moment] {
            for v in s.iter_mut() {
                *v = frame.to_analysis(*v);
            }
        }
    }
}

/// Result of [`assign_plates`].
#[derive(Debug, Clone, PartialEq)]
pub struct FeetResult {
    /// Every contact of every plate, in time order.
    pub contacts: Vec<PlateContact>,
    /// Left foot at the analog rate.
    pub left: FootReaction,
    /// Right foot at the analog rate.
    pub right: FootReaction,
    /// Left foot at the marker frames.
    pub left_at_frames: FootReaction,
    /// Right foot at the marker frames.
    pub right_at_frames: FootReaction,
    /// Warnings (contacts not used, events disagreeing, ...).
    pub warnings: Vec<LabWarning>,
}

impl FeetResult {
    /// The reaction of one side at the analog rate.
    pub fn side(&self, s: Side) -> Option<&FootReaction> {
        match s {
            Side::Left => Some(&self.left),
            Side::Right => Some(&self.right),
            Side::Centre => None,
        }
    }
}

type P2 = [f64; 2];

fn d_seg(p: P2, a: P2, b: P2) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let ap = [p[0] - a[0], p[1] - a[1]];
    let l2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if l2 > 0.0 {
        ((ap[0] * ab[0] + ap[1] * ab[1]) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = [a[0] + t * ab[0] - p[0], a[1] + t * ab[1] - p[1]];
    (q[0] * q[0] + q[1] * q[1]).sqrt()
}

/// Distance from `p` to the convex hull of 1..=3 points (0 inside a triangle).
pub(crate) fn dist_to_polygon(p: P2, pts: &[P2]) -> Option<f64> {
    match pts.len() {
        0 => None,
        1 => Some(d_seg(p, pts[0], pts[0])),
        2 => Some(d_seg(p, pts[0], pts[1])),
        _ => {
            let (a, b, c) = (pts[0], pts[1], pts[2]);
            let s = |u: P2, v: P2| (v[0] - u[0]) * (p[1] - u[1]) - (v[1] - u[1]) * (p[0] - u[0]);
            let (s1, s2, s3) = (s(a, b), s(b, c), s(c, a));
            let inside = (s1 >= 0.0 && s2 >= 0.0 && s3 >= 0.0) || (s1 <= 0.0 && s2 <= 0.0 && s3 <= 0.0);
            if inside {
                Some(0.0)
            } else {
                Some(d_seg(p, a, b).min(d_seg(p, b, c)).min(d_seg(p, c, a)))
            }
        }
    }
}

struct FootIdx {
    idx: Vec<usize>,
}

fn foot_indices(m: &MarkerSet, f: &FootMarkers) -> Result<FootIdx, LabError> {
    let mut idx = Vec::new();
    for l in f.labels() {
        match m.index_of(l) {
            Some(i) => idx.push(i),
            None => {
                return Err(LabError::new(
                    "plate-assignment",
                    &m.source,
                    None,
                    format!("{} foot marker '{l}' is not in the file (labels: {})", f.side.name(), m.labels.join(", ")),
                ))
            }
        }
    }
    Ok(FootIdx { idx })
}

/// Horizontal (forward, right) coordinates.
fn h2(frame: &LabFrame, p: V3) -> P2 {
    [dot(p, frame.forward_lab), dot(p, frame.right_lab)]
}

/// Foot polygon and speed (slowest marker, horizontal, central difference) at frame `f`.
fn foot_state(m: &MarkerSet, foot: &FootIdx, frame: &LabFrame, f: usize) -> (Vec<P2>, f64) {
    let n = m.n_frames();
    let mut pts = Vec::with_capacity(3);
    let mut slowest = f64::INFINITY;
    for &i in &foot.idx {
        let p = m.positions[i][f];
        if !finite(p) {
            continue;
        }
        pts.push(h2(frame, p));
        let (a, b) = (f.saturating_sub(1), (f + 1).min(n - 1));
        let (pa, pb) = (m.positions[i][a], m.positions[i][b]);
        if b > a && finite(pa) && finite(pb) {
            let d = h2(frame, sub(pb, pa));
            let v = (d[0] * d[0] + d[1] * d[1]).sqrt() * m.rate_hz / (b - a) as f64;
            slowest = slowest.min(v);
        }
    }
    (pts, slowest)
}

/// Contacts of one plate by the hysteresis rule: `(first, last)` samples, inclusive.
fn detect(plate: &Plate, up: V3, opts: &FeetOptions) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start: Option<usize> = None;
    let n = plate.data.force.len();
    let min_len = (opts.min_contact_s * plate.data.rate_hz).ceil() as usize;
    for s in 0..=n {
        let fv = if s < n { dot(plate.data.force[s], up) } else { f64::NAN };
        match start {
            None if fv > opts.on_threshold_n => {
                // The contact began where the force last rose through the off threshold.
                let mut a = s;
                let floor = out.last().map_or(0, |&(_, b): &(usize, usize)| b + 1);
                while a > floor && dot(plate.data.force[a - 1], up) >= opts.off_threshold_n {
                    a -= 1;
                }
                start = Some(a);
            }
            Some(a) if fv.is_nan() || fv < opts.off_threshold_n => {
                if s - a >= min_len.max(1) {
                    out.push((a, s - 1));
                }
                start = None;
            }
            _ => {}
        }
    }
    out
}

fn event_side(events: &[Event], start: f64, end: f64, tol: f64) -> Option<Side> {
    let side_of = |c: &str| {
        let c = c.trim().to_ascii_lowercase();
        if c.starts_with("left") {
            Some(Side::Left)
        } else if c.starts_with("right") {
            Some(Side::Right)
        } else {
            None
        }
    };
    for e in events {
        let label = e.label.trim().to_ascii_lowercase();
        if label == "foot strike" && (e.time_s - start).abs() <= tol {
            if let Some(s) = side_of(&e.context) {
                return Some(s);
            }
        }
        if (label == "left-fp" || label == "right-fp")
            && e.time_s >= start - tol
            && e.time_s <= end + tol
        {
            return side_of(&label);
        }
    }
    None
}

/// Plate → foot assignment and the feet's ground reactions (see the module docs).
///
/// `markers` and `plates` in the same (lab) axes as `frame` was resolved from; `events` the
/// file's events (may be empty); `left` / `right` the foot markers (e.g. from
/// [`crate::presets::Preset::foot_markers`]).
///
/// # Errors
/// A foot marker label that is not in the file; plates with different sample times.
// The per-sample loops index several parallel series (force, moment, weights) at once.
#[allow(clippy::needless_range_loop)]
pub fn assign_plates(
    markers: &MarkerSet,
    plates: &[Plate],
    frame: &LabFrame,
    left: &FootMarkers,
    right: &FootMarkers,
    events: &[Event],
    opts: &FeetOptions,
) -> Result<FeetResult, LabError> {
    let file = &markers.source;
    let feet = [foot_indices(markers, left)?, foot_indices(markers, right)?];
    let up = frame.vertical_lab;
    let (rate, time) = match plates.first() {
        Some(p) => (p.data.rate_hz, p.data.time.clone()),
        None => (markers.rate_hz, Vec::new()),
    };
    if let Err(e) = markers.check_shapes() {
        return Err(LabError::new("plate-assignment", file, None, format!("marker set: {e}")));
    }
    for p in plates {
        let d = &p.data;
        let n = d.time.len();
        if d.force.len() != n || d.cop.len() != n || d.free_moment.len() != n {
            return Err(LabError::new(
                "plate-assignment",
                file,
                None,
                format!(
                    "plate {}: {} times but {} forces, {} CoPs, {} free moments: expected one of each per sample",
                    p.number,
                    n,
                    d.force.len(),
                    d.cop.len(),
                    d.free_moment.len()
                ),
            ));
        }
    }
    for p in plates {
        if p.data.time.len() != time.len() || p.data.rate_hz != rate {
            return Err(LabError::new(
                "plate-assignment",
                file,
                None,
                format!(
                    "plate {} has {} samples at {} Hz, plate {} {} samples at {} Hz: expected one analog time base",
                    p.number,
                    p.data.time.len(),
                    p.data.rate_hz,
                    plates[0].number,
                    time.len(),
                    rate
                ),
            ));
        }
    }
    let mut warnings = Vec::new();
    let mut contacts = Vec::new();
    let nf = markers.n_frames();
    for p in plates {
        for (a, b) in detect(p, up, opts) {
            let (t0, t1) = (p.data.time[a], p.data.time[b]);
            let fr: Vec<usize> = (0..nf)
                .filter(|&f| markers.time[f] >= t0 - 1e-9 && markers.time[f] <= t1 + 1e-9)
                .collect();
            let frames = fr.first().map(|&f| (markers.frame_numbers[f], markers.frame_numbers[*fr.last().unwrap_or(&f)]));
            let mut dist: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
            let mut support = [0usize; 2];
            let mut evaluated = 0usize;
            for &f in &fr {
                let s = ((markers.time[f] - time[0]) * rate).round();
                if s.is_nan() || s < 0.0 || s as usize >= time.len() {
                    continue;
                }
                let cop = p.data.cop[s as usize];
                if !finite(cop) {
                    continue;
                }
                let c2 = h2(frame, cop);
                evaluated += 1;
                for (k, foot) in feet.iter().enumerate() {
                    let (poly, speed) = foot_state(markers, foot, frame, f);
                    if let Some(d) = dist_to_polygon(c2, &poly) {
                        dist[k].push(d);
                        if d <= opts.max_distance_m && speed <= opts.max_support_speed_m_s {
                            support[k] += 1;
                        }
                    }
                }
            }
            let frac = support.map(|s| if evaluated > 0 { s as f64 / evaluated as f64 } else { 0.0 });
            let med = [
                crate::vec3::median(&mut dist[0]),
                crate::vec3::median(&mut dist[1]),
            ];
            let (side, confidence) = if frac[0] >= 0.5 && frac[1] < 0.2 {
                (ContactSide::Left, frac[0] - frac[1])
            } else if frac[1] >= 0.5 && frac[0] < 0.2 {
                (ContactSide::Right, frac[1] - frac[0])
            } else if frac[0] >= 0.2 && frac[1] >= 0.2 {
                (ContactSide::Both, 0.0)
            } else {
                (ContactSide::Neither, 0.0)
            };
            let peak = p.data.force[a..=b]
                .iter()
                .map(|f| dot(*f, up))
                .fold(f64::NEG_INFINITY, f64::max);
            let ev = event_side(events, t0, t1, opts.event_tolerance_s);
            let c = PlateContact {
                plate: p.number,
                samples: (a, b),
                start_s: t0,
                end_s: t1,
                frames,
                side,
                distance_left_m: med[0],
                distance_right_m: med[1],
                support_left: frac[0],
                support_right: frac[1],
                confidence,
                event_side: ev,
                peak_vertical_n: peak,
            };
            let fmt_d = |d: Option<f64>| d.map_or("n/a".to_string(), |d| format!("{:.3} m", d));
            let detail = format!(
                "median CoP distance to the left foot ({}) {}, to the right foot ({}) {}; supported by the left foot in {:.0} % and by the right in {:.0} % of {} frames",
                left.labels().collect::<Vec<_>>().join("/"),
                fmt_d(med[0]),
                right.labels().collect::<Vec<_>>().join("/"),
                fmt_d(med[1]),
                100.0 * frac[0],
                100.0 * frac[1],
                evaluated
            );
            match side {
                ContactSide::Both | ContactSide::Neither => warnings.push(LabWarning::new(
                    "plate-assignment",
                    file,
                    frames,
                    format!(
                        "plate {} contact {:.3}..{:.3} s (peak {:.0} N) is struck by {}: not used ({detail})",
                        p.number,
                        t0,
                        t1,
                        peak,
                        if side == ContactSide::Both { "both feet" } else { "neither foot" }
                    ),
                )),
                _ => {}
            }
            if let Some(es) = ev {
                let agrees = matches!(
                    (es, side),
                    (Side::Left, ContactSide::Left) | (Side::Right, ContactSide::Right)
                );
                if !agrees {
                    warnings.push(LabWarning::new(
                        "plate-assignment",
                        file,
                        frames,
                        format!(
                            "plate {} contact {:.3}..{:.3} s: the file's events say the {} foot, the markers say {:?} ({detail})",
                            p.number,
                            t0,
                            t1,
                            es.name(),
                            side
                        ),
                    ));
                }
            }
            contacts.push(c);
        }
    }
    contacts.sort_by(|a, b| a.start_s.total_cmp(&b.start_s).then(a.plate.cmp(&b.plate)));

    // (plates, contacts) => (per-side reaction at the analog rate)
    let mut out = [
        FootReaction::zeros(Side::Left, rate, time.clone()),
        FootReaction::zeros(Side::Right, rate, time.clone()),
    ];
    let mut moment_origin: [Vec<V3>; 2] = [vec![[0.0; 3]; time.len()], vec![[0.0; 3]; time.len()]];
    let mut cop_weight: [Vec<(V3, f64, usize)>; 2] =
        [vec![([0.0; 3], 0.0, 0); time.len()], vec![([0.0; 3], 0.0, 0); time.len()]];
    let mut single: [Vec<Option<usize>>; 2] = [vec![None; time.len()], vec![None; time.len()]];
    for c in &contacts {
        let k = match c.side {
            ContactSide::Left => 0,
            ContactSide::Right => 1,
            _ => continue,
        };
        let Some(p) = plates.iter().find(|p| p.number == c.plate) else { continue };
        for s in c.samples.0..=c.samples.1 {
            let (f, cp, t) = (p.data.force[s], p.data.cop[s], p.data.free_moment[s]);
            if !(finite(f) && finite(cp) && finite(t)) {
                continue;
            }
            let o = &mut out[k];
            o.force[s] = add(o.force[s], f);
            o.contact[s] = true;
            moment_origin[k][s] = add(moment_origin[k][s], add(cross(cp, f), t));
            let w = dot(f, up).max(0.0);
            let cw = &mut cop_weight[k][s];
            *cw = (add(cw.0, scale(cp, w)), cw.1 + w, cw.2 + 1);
            single[k][s] = if cw.2 == 1 { Some(p.number) } else { None };
        }
    }
    for k in 0..2 {
        for s in 0..time.len() {
            if !out[k].contact[s] {
                continue;
            }
            if let Some(pn) = single[k][s] {
                let p = plates.iter().find(|p| p.number == pn).map(|p| &p.data);
                if let Some(d) = p {
                    out[k].cop[s] = d.cop[s];
                    out[k].free_moment[s] = d.free_moment[s];
                    continue;
                }
            }
            let (sum, w, _) = cop_weight[k][s];
            let p0 = if w > 0.0 { scale(sum, 1.0 / w) } else { [0.0; 3] };
            let (cp, t) = cop_about(out[k].force[s], moment_origin[k][s], p0, up);
            out[k].cop[s] = cp;
            out[k].free_moment[s] = t;
        }
    }

    // (analog-rate reaction) => (marker-frame reaction)
    let mut at_frames = [
        FootReaction::zeros(Side::Left, markers.rate_hz, markers.time.clone()),
        FootReaction::zeros(Side::Right, markers.rate_hz, markers.time.clone()),
    ];
    if !time.is_empty() {
        let h = 1.0 / markers.rate_hz;
        for k in 0..2 {
            for f in 0..nf {
                let t = markers.time[f];
                let a = ((t - time[0]) * rate - 1e-6).ceil().max(0.0) as usize;
                let b = (((t + h - time[0]) * rate - 1e-6).ceil().max(0.0) as usize).min(time.len());
                if a >= b {
                    continue;
                }
                let n = (b - a) as f64;
                let (mut fs, mut ms, mut cs, mut ws, mut nc) = ([0.0; 3], [0.0; 3], [0.0; 3], 0.0, 0);
                for s in a..b {
                    if out[k].contact[s] {
                        fs = add(fs, out[k].force[s]);
                        ms = add(ms, moment_origin[k][s]);
                        let w = dot(out[k].force[s], up).max(0.0);
                        cs = add(cs, scale(out[k].cop[s], w));
                        ws += w;
                        nc += 1;
                    }
                }
                if nc == 0 {
                    continue;
                }
                let (fm, mm) = (scale(fs, 1.0 / n), scale(ms, 1.0 / n));
                let p0 = if ws > 0.0 { scale(cs, 1.0 / ws) } else { [0.0; 3] };
                let (cp, t) = cop_about(fm, mm, p0, up);
                let o = &mut at_frames[k];
                o.force[f] = fm;
                o.cop[f] = cp;
                o.free_moment[f] = t;
                o.contact[f] = 2 * nc > b - a;
            }
        }
    }
    let [l, r] = out;
    let [lf, rf] = at_frames;
    Ok(FeetResult {
        contacts,
        left: l,
        right: r,
        left_at_frames: lf,
        right_at_frames: rf,
        warnings,
    })
}

/// CoP on the plane through `p0` perpendicular to `up` for force `f` and moment `m_origin`
/// about the lab origin, and the free moment about it: with `M₀ = m_origin − p0 × f`,
/// `r = (up × M₀) / (f · up)`, CoP = p0 + r, T = M₀ − r × f.
fn cop_about(f: V3, m_origin: V3, p0: V3, up: V3) -> (V3, V3) {
    let fv = dot(f, up);
    if fv.abs() < 1e-9 || !fv.is_finite() {
        return ([f64::NAN; 3], [0.0; 3]);
    }
    let m0 = sub(m_origin, cross(p0, f));
    let r = scale(cross(up, m0), 1.0 / fv);
    (add(p0, r), sub(m0, cross(r, f)))
}

/// Total vertical force of a reaction at each sample (`F · up`), N.
pub fn vertical_force(r: &FootReaction, up: [f64; 3]) -> Vec<f64> {
    r.force.iter().map(|f| dot(*f, up)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygon_distance() {
        let tri = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        assert_eq!(dist_to_polygon([0.2, 0.2], &tri), Some(0.0));
        assert!((dist_to_polygon([2.0, 0.0], &tri).unwrap() - 1.0).abs() < 1e-12);
        assert!((dist_to_polygon([0.5, -0.5], &tri[..2]).unwrap() - 0.5).abs() < 1e-12);
        assert_eq!(dist_to_polygon([0.5, 0.5], &[]), None);
    }

    fn plate_with_fz(fz: &[f64], rate: f64) -> Plate {
        let n = fz.len();
        let data = myodyn_mocap::c3d::PlatformData {
            rate_hz: rate,
            time: (0..n).map(|i| i as f64 / rate).collect(),
            force: fz.iter().map(|&f| [0.0, 0.0, f]).collect(),
            moment_origin: vec![[0.0; 3]; n],
            moment: vec![[0.0; 3]; n],
            cop: vec![[0.0; 3]; n],
            free_moment: vec![[0.0; 3]; n],
            threshold_n: 20.0,
            n_cop_undefined: 0,
            force_plate: Vec::new(),
            moment_plate: Vec::new(),
            moment_origin_plate: Vec::new(),
            warnings: Vec::new(),
        };
        Plate { number: 1, corners: [[f64::NAN; 3]; 4], data }
    }

    #[test]
    fn hysteresis_contacts() {
        let opts = FeetOptions { min_contact_s: 0.03, ..FeetOptions::default() };
        // on 40 N, off 25 N: 30 N before the rise belongs to the contact, 20 N after ends it;
        // a 2-sample blip (< 0.03 s at 100 Hz) and a 35 N plateau (never above 40 N) are not
        // contacts; NaN ends a contact.
        let fz = [0.0, 30.0, 50.0, 60.0, 30.0, 20.0, 0.0, 45.0, 45.0, 0.0, 35.0, 35.0, 35.0, 0.0, 50.0, 50.0, 50.0, f64::NAN, 50.0];
        let p = plate_with_fz(&fz, 100.0);
        assert_eq!(detect(&p, [0.0, 0.0, 1.0], &opts), vec![(1, 4), (14, 16)]);
        // Seen with the wrong up (force pointing down on the subject): no contact.
        assert!(detect(&p, [0.0, 0.0, -1.0], &opts).is_empty());
    }

    #[test]
    fn cop_about_reproduces_a_known_point_force() {
        // A force at p = (0.3, -0.2, 0) with free moment 2 N·m about z, z up.
        let (f, p, t) = ([10.0, -5.0, 700.0], [0.3, -0.2, 0.0], [0.0, 0.0, 2.0]);
        let m = add(cross(p, f), t);
        let (c, tt) = cop_about(f, m, [1.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
        for d in 0..3 {
            assert!((c[d] - p[d]).abs() < 1e-12, "{c:?}");
            assert!((tt[d] - t[d]).abs() < 1e-12, "{tt:?}");
        }
    }
}
