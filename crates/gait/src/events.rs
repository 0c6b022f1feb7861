//! Gait events: foot strike and foot off per side.
//!
//! Three routes, each from in-memory data:
//! - [`from_labelled`]: the C3D's own `EVENT` group (`Foot Strike` / `Foot Off`, contexts
//!   `Left` / `Right`); other labels (`Left-FP`, `General` events) are left out.
//! - [`from_plates`]: per-foot vertical force with a threshold and hysteresis, only where the
//!   caller says the force is that foot's alone (plates-to-feet assignment is done elsewhere).
//! - [`from_kinematics`]: Zeni, Richards & Higginson (2008), *Two simple methods for determining
//!   gait events during treadmill and overground walking using kinematic data*, Gait & Posture
//!   27:710–714, coordinate-based method: foot strike at the maxima of heel − pelvis along the
//!   progression axis, foot off at the minima of toe − pelvis.
//! - [`calibrated_kinematics`]: Zeni's events moved to the marker state (heel sagittal speed,
//!   toe height above its lowest) that the trial's own plate events show; [`detect`]'s
//!   kinematic route uses it when plate force and sagittal markers are given.
//!
//! [`detect`] picks one according to a [`SourceChoice`] (`auto | c3d | plates | kinematics`).
//! Times are those of the inputs (for a C3D, t = (frame − 1) / rate with absolute frame numbers,
//! which is also the time base of the file's `EVENT:TIMES`).

use crate::{check_series, num, GaitError, Side};
use std::fmt;
use std::str::FromStr;

/// Kind of event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum EventKind {
    /// Initial contact of the foot.
    FootStrike,
    /// Last contact of the foot (toe off).
    FootOff,
}

impl EventKind {
    /// `"foot_strike"` / `"foot_off"`.
    pub fn as_str(self) -> &'static str {
        match self {
            EventKind::FootStrike => "foot_strike",
            EventKind::FootOff => "foot_off",
        }
    }
}

/// Where an event was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EventSource {
    /// The C3D file's `EVENT` group.
    C3d,
    /// Vertical force of a plate under the foot.
    Plates,
    /// Marker kinematics (Zeni et al. 2008, refined on the plate's instants when there are any).
    Kinematics,
}

impl EventSource {
    /// `"c3d"`, `"plates"` or `"kinematics"`.
    pub fn as_str(self) -> &'static str {
        match self {
            EventSource::C3d => "c3d",
            EventSource::Plates => "plates",
            EventSource::Kinematics => "kinematics",
        }
    }
}

impl fmt::Display for EventSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The `source` option: which route [`detect`] takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SourceChoice {
    /// The C3D's events when it has foot strikes; else the plates when they give at least one
    /// whole cycle (two foot strikes of one side); else the kinematics.
    #[default]
    Auto,
    /// Only the C3D's events.
    C3d,
    /// Only the plates.
    Plates,
    /// Only the kinematics.
    Kinematics,
}

impl FromStr for SourceChoice {
    type Err = GaitError;
    fn from_str(s: &str) -> Result<Self, GaitError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "auto" => Ok(SourceChoice::Auto),
            "c3d" => Ok(SourceChoice::C3d),
            "plates" => Ok(SourceChoice::Plates),
            "kinematics" => Ok(SourceChoice::Kinematics),
            _ => Err(GaitError::input(
                "source",
                format!("'{s}' is not a gait event source; expected one of auto, c3d, plates, kinematics"),
            )),
        }
    }
}

/// One gait event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitEvent {
    /// Time, s (the input's time base).
    pub time: f64,
    /// Side.
    pub side: Side,
    /// Foot strike or foot off.
    pub kind: EventKind,
    /// Where it was found.
    pub source: EventSource,
}

/// A labelled event as a C3D file stores it (`EVENT:LABELS`, `EVENT:CONTEXTS`, `EVENT:TIMES`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabelledEvent<'a> {
    /// Label, e.g. `"Foot Strike"`.
    pub label: &'a str,
    /// Context, e.g. `"Left"`.
    pub context: &'a str,
    /// Time, s.
    pub time_s: f64,
}

fn sort_events(ev: &mut [GaitEvent]) {
    ev.sort_by(|a, b| {
        a.time
            .total_cmp(&b.time)
            .then(a.side.cmp(&b.side))
            .then(a.kind.cmp(&b.kind))
    });
}

/// Foot strikes and foot offs from a C3D's labelled events, sorted by time.
///
/// Labels are matched without regard to case, spaces or underscores (`Foot Strike`,
/// `foot_strike`, `FootOff`); contexts must then be `Left` or `Right` (case-insensitive). Other
/// labels are not gait events and are skipped. A foot event with another context or a
/// non-finite time is an error naming the event's index.
pub fn from_labelled(events: &[LabelledEvent<'_>]) -> Result<Vec<GaitEvent>, GaitError> {
    let mut out = Vec::new();
    for (i, e) in events.iter().enumerate() {
        let key: String = e
            .label
            .chars()
            .filter(|c| c.is_alphanumeric())
            .collect::<String>()
            .to_ascii_lowercase();
        let kind = match key.as_str() {
            "footstrike" => EventKind::FootStrike,
            "footoff" => EventKind::FootOff,
            _ => continue,
        };
        let side = match e.context.trim().to_ascii_lowercase().as_str() {
            "left" => Side::Left,
            "right" => Side::Right,
            _ => {
                return Err(GaitError::input(
                    format!("C3D event {} ('{}' at {} s)", i + 1, e.label, e.time_s),
                    format!("context '{}' is not Left or Right", e.context),
                ))
            }
        };
        if !e.time_s.is_finite() {
            return Err(GaitError::input(
                format!("C3D event {} ('{}', {})", i + 1, e.label, e.context),
                "time is not finite",
            ));
        }
        out.push(GaitEvent {
            time: e.time_s,
            side,
            kind,
            source: EventSource::C3d,
        });
    }
    sort_events(&mut out);
    Ok(out)
}

/// Vertical force of one foot, as assigned to it by the plates-to-feet step.
#[derive(Debug, Clone, Copy)]
pub struct FootForce<'a> {
    /// Side.
    pub side: Side,
    /// Sample times, s, strictly increasing.
    pub time: &'a [f64],
    /// Vertical ground reaction on this foot, N (positive pushing up).
    pub fz: &'a [f64],
    /// `valid[i]`: the force at sample i is this foot's alone and can be trusted (the foot is on a
    /// plate by itself, or off every plate). Crossings are only accepted between two valid samples.
    pub valid: &'a [bool],
}

/// Thresholds of the plate route.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateThresholds {
    /// Force rising through this value is a foot strike, N.
    pub on_n: f64,
    /// Force falling through this value (≤ `on_n`) is a foot off, N.
    pub off_n: f64,
}

impl Default for PlateThresholds {
    /// 20 N on, 10 N off.
    fn default() -> Self {
        Self {
            on_n: 20.0,
            off_n: 10.0,
        }
    }
}

/// Time at which the line through (t0, f0), (t1, f1) reaches `level`.
fn crossing(t0: f64, f0: f64, t1: f64, f1: f64, level: f64) -> f64 {
    if f1 == f0 {
        t1
    } else {
        t0 + (level - f0) / (f1 - f0) * (t1 - t0)
    }
}

/// Foot strikes and foot offs from per-foot vertical force (threshold with hysteresis).
///
/// (time, Fz, valid per foot; thresholds) => (events, sorted by time)
/// 1. The foot is *loaded* once Fz ≥ `on_n` and *unloaded* once Fz < `off_n`; between the two
///    thresholds it keeps its state (hysteresis, so that noise around one level gives no chatter).
/// 2. An unloaded → loaded change is a foot strike and loaded → unloaded a foot off, timed by
///    linear interpolation of the threshold crossing between the two samples.
/// 3. An invalid or NaN sample makes the state unknown: the next valid sample sets it without an
///    event (a foot that is already loaded when it becomes valid has no strike here).
pub fn from_plates(
    feet: &[FootForce<'_>],
    th: PlateThresholds,
) -> Result<Vec<GaitEvent>, GaitError> {
    if !(th.on_n.is_finite() && th.off_n.is_finite() && th.off_n <= th.on_n) {
        return Err(GaitError::input(
            "plate thresholds",
            format!(
                "need finite off_n ≤ on_n; got on_n = {} N, off_n = {} N",
                th.on_n, th.off_n
            ),
        ));
    }
    let mut out = Vec::new();
    for f in feet {
        let name = format!("{} foot force", f.side);
        check_series(&name, f.time, f.fz.len())?;
        if f.valid.len() != f.time.len() {
            return Err(GaitError::input(
                &name,
                format!(
                    "valid flags have {} samples, the time column {}",
                    f.valid.len(),
                    f.time.len()
                ),
            ));
        }
        let mut state: Option<bool> = None; // Some(true) = loaded
        for i in 0..f.time.len() {
            let (fz, ok) = (f.fz[i], f.valid[i] && f.fz[i].is_finite());
            if !ok {
                state = None;
                continue;
            }
            let next = match state {
                None => Some(fz >= th.on_n),
                Some(false) if fz >= th.on_n => {
                    let t = crossing(f.time[i - 1], f.fz[i - 1], f.time[i], fz, th.on_n);
                    out.push(GaitEvent {
                        time: t,
                        side: f.side,
                        kind: EventKind::FootStrike,
                        source: EventSource::Plates,
                    });
                    Some(true)
                }
                Some(true) if fz < th.off_n => {
                    let t = crossing(f.time[i - 1], f.fz[i - 1], f.time[i], fz, th.off_n);
                    out.push(GaitEvent {
                        time: t,
                        side: f.side,
                        kind: EventKind::FootOff,
                        source: EventSource::Plates,
                    });
                    Some(false)
                }
                s => s,
            };
            state = next;
        }
    }
    sort_events(&mut out);
    Ok(out)
}

/// Progression-axis coordinates of one foot's markers, in the analysis frame (x forward).
#[derive(Debug, Clone, Copy)]
pub struct FootMarkers<'a> {
    /// Side.
    pub side: Side,
    /// Heel marker x, m (NaN where missing).
    pub heel_x: &'a [f64],
    /// Toe marker x, m (NaN where missing).
    pub toe_x: &'a [f64],
}

/// Options of the kinematic route.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinematicOptions {
    /// An extremum must be the largest (smallest) value within ± this many seconds; half the
    /// shortest expected stride time is a safe value. Default 0.25 s.
    pub half_window_s: f64,
    /// An extremum needs at least this many finite samples on each side inside the recording
    /// (so that a trend running off the end of the trial is not taken for an event). Default 3.
    pub edge_samples: usize,
}

impl Default for KinematicOptions {
    fn default() -> Self {
        Self {
            half_window_s: 0.25,
            edge_samples: 3,
        }
    }
}

/// Indices of local maxima of `d` (NaN ignored): `d[i]` is the largest finite value within
/// `± w` samples, strictly larger than the finite values before it in that window (so a plateau
/// counts once, at its start), with at least `edge` finite samples on each side.
fn local_maxima(d: &[f64], w: usize, edge: usize) -> Vec<usize> {
    let n = d.len();
    let mut out = Vec::new();
    for i in 0..n {
        let v = d[i];
        if !v.is_finite() {
            continue;
        }
        let lo = i.saturating_sub(w);
        let hi = (i + w).min(n - 1);
        let before = d[lo..i].iter().filter(|x| x.is_finite()).count();
        let after = d[i + 1..=hi].iter().filter(|x| x.is_finite()).count();
        if before < edge.min(w) || after < edge.min(w) {
            continue;
        }
        // the immediate neighbours must exist, or the extremum may sit in a gap
        if i == 0 || i + 1 >= n || !d[i - 1].is_finite() || !d[i + 1].is_finite() {
            continue;
        }
        let ok_before = d[lo..i].iter().all(|x| !x.is_finite() || *x < v);
        let ok_after = d[i + 1..=hi].iter().all(|x| !x.is_finite() || *x <= v);
        if ok_before && ok_after {
            out.push(i);
        }
    }
    out
}

/// Foot strikes and foot offs from marker kinematics (Zeni et al. 2008, coordinate method).
///
/// (time, pelvis x, heel x and toe x per foot, in a frame with x along progression) => (events)
/// 1. d_heel = heel_x − pelvis_x, d_toe = toe_x − pelvis_x (pelvis: the sacrum, or the mean of
///    the two posterior superior iliac spine markers).
/// 2. Foot strike at each local maximum of d_heel (heel furthest ahead of the pelvis), foot off at
///    each local minimum of d_toe (toe furthest behind), found as extrema within ±`half_window_s`.
/// 3. The time is the sample's time (no sub-frame refinement). The caller low-pass filters the
///    markers beforehand if they are noisy.
pub fn from_kinematics(
    time: &[f64],
    pelvis_x: &[f64],
    feet: &[FootMarkers<'_>],
    opts: KinematicOptions,
) -> Result<Vec<GaitEvent>, GaitError> {
    check_series("pelvis x", time, pelvis_x.len())?;
    if time.len() < 2 {
        return Err(GaitError::input(
            "kinematics time",
            format!("needs at least 2 samples, has {}", time.len()),
        ));
    }
    if !(opts.half_window_s.is_finite() && opts.half_window_s > 0.0) {
        return Err(GaitError::input(
            "kinematic options",
            format!("half_window_s must be > 0, got {}", opts.half_window_s),
        ));
    }
    let dt = (time[time.len() - 1] - time[0]) / (time.len() - 1) as f64;
    let w = ((opts.half_window_s / dt).round() as usize).max(1);
    let mut out = Vec::new();
    for f in feet {
        check_series(&format!("{} heel x", f.side), time, f.heel_x.len())?;
        check_series(&format!("{} toe x", f.side), time, f.toe_x.len())?;
        let d_heel: Vec<f64> = f.heel_x.iter().zip(pelvis_x).map(|(h, p)| h - p).collect();
        let neg_toe: Vec<f64> = f.toe_x.iter().zip(pelvis_x).map(|(t, p)| p - t).collect();
        for i in local_maxima(&d_heel, w, opts.edge_samples) {
            out.push(GaitEvent {
                time: time[i],
                side: f.side,
                kind: EventKind::FootStrike,
                source: EventSource::Kinematics,
            });
        }
        for i in local_maxima(&neg_toe, w, opts.edge_samples) {
            out.push(GaitEvent {
                time: time[i],
                side: f.side,
                kind: EventKind::FootOff,
                source: EventSource::Kinematics,
            });
        }
    }
    sort_events(&mut out);
    Ok(out)
}

/// Heel and toe of one foot in the sagittal plane, `[progression, vertical]`, m (NaN where
/// missing), at the kinematic route's frame times.
#[derive(Debug, Clone, Copy)]
pub struct FootSagittal<'a> {
    /// Side.
    pub side: Side,
    /// Heel marker `[x forward, y up]`.
    pub heel: &'a [[f64; 2]],
    /// Toe marker `[x forward, y up]`.
    pub toe: &'a [[f64; 2]],
}

/// The calibration of [`calibrated_kinematics`] for one side and event kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationLevel {
    /// Side whose events use the level.
    pub side: Side,
    /// Foot strike (the heel's sagittal speed falling through the level, m/s) or foot off (the
    /// toe's height above its lowest in the trial rising through it, m).
    pub kind: EventKind,
    /// The signal's value at the plate's event (median over that side's plate events of the
    /// kind): m/s for a foot strike, m for a foot off.
    pub value: f64,
    /// Number of plate events it is taken from.
    pub plate_events: usize,
    /// The side whose plate events gave it (the other side's when this one has none).
    pub from_side: Side,
}

/// What [`calibrated_kinematics`] did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Calibration {
    /// Levels per side and kind (absent: that kind kept Zeni's events).
    pub levels: Vec<CalibrationLevel>,
    /// Events moved to their speed crossing.
    pub refined: usize,
    /// Events kept at Zeni's time (no crossing of the level within ± `half_window_s`).
    pub kept_zeni: usize,
}

/// Sagittal speed of a marker, m/s, by central differences (one-sided at the ends); NaN where a
/// neighbour needed is missing.
fn sagittal_speed(time: &[f64], p: &[[f64; 2]]) -> Vec<f64> {
    let n = p.len();
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            if a == b {
                return f64::NAN;
            }
            let dt = time[b] - time[a];
            let (vx, vy) = ((p[b][0] - p[a][0]) / dt, (p[b][1] - p[a][1]) / dt);
            vx.hypot(vy)
        })
        .collect()
}

/// Linear interpolation of `v` at time `t` (NaN outside `time` or next to a missing sample).
fn value_at(time: &[f64], v: &[f64], t: f64) -> f64 {
    let n = time.len();
    if n < 2 || !(t >= time[0] && t <= time[n - 1]) {
        return f64::NAN;
    }
    let k = time.partition_point(|&x| x <= t).clamp(1, n - 1);
    let (t0, t1) = (time[k - 1], time[k]);
    let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
    v[k - 1] * (1.0 - w) + v[k] * w
}

/// Time of the crossing of `level` by `v` (falling when `rising` is false) nearest to `t0`
/// within ± `half` seconds, by linear interpolation between frames.
fn nearest_crossing(
    time: &[f64],
    v: &[f64],
    level: f64,
    rising: bool,
    t0: f64,
    half: f64,
) -> Option<f64> {
    let mut best: Option<f64> = None;
    for i in 0..time.len().saturating_sub(1) {
        if (time[i + 1] - t0).abs() > half + 1e-9 && (time[i] - t0).abs() > half + 1e-9 {
            continue;
        }
        let (a, b) = (v[i], v[i + 1]);
        if !(a.is_finite() && b.is_finite()) {
            continue;
        }
        let crosses = if rising {
            a < level && b >= level
        } else {
            a > level && b <= level
        };
        if !crosses {
            continue;
        }
        let t = crossing(time[i], a, time[i + 1], b, level);
        if (t - t0).abs() <= half && best.is_none_or(|x| (t - t0).abs() < (x - t0).abs()) {
            best = Some(t);
        }
    }
    best
}

/// Zeni's events moved to the instant at which the foot's marker state matches its state at the
/// plate's own events of the trial ("calibrate on the plate, detect by the same marker state",
/// as Vicon Nexus's autocorrelated events do).
///
/// The marker state, per event, is one that changes steeply and monotonically through the event:
/// - foot strike: the heel's sagittal speed (progression and vertical), falling through the
///   level as the heel comes to rest on the floor (Ghoussayni et al. 2004, *Assessment and
///   validation of a simple automated method for the detection of gait events and intervals*,
///   Gait & Posture 20:266–272, with their fixed 50 mm/s replaced by the trial's plate level).
///   The heel's height is flat there (it nears its minimum with vanishing speed), so a height
///   crossing is ill-conditioned;
/// - foot off: the toe's height above its lowest in the trial (its height on the floor, which
///   removes the marker's mounting height, so that the other foot can use the level), rising
///   through the level as the toe lifts. The toe's speed is not monotonic there (the toe
///   marker rolls forward over the metatarsal heads at push-off).
///
/// (time, Zeni's events, plate events, heel and toe in the sagittal plane; options) =>
/// (events, calibration)
/// 1. Level per side and kind: the signal at each plate foot strike / foot off of that side
///    (interpolated to the plate's time; median over them). A side without a plate event of the
///    kind takes the other side's level; no plate event of the kind at all: that kind keeps
///    Zeni's events.
/// 2. Each of Zeni's events (which says which stride it is: one event per stride, none added)
///    moves to the crossing of its level (heel speed falling, toe height rising) nearest to it
///    within ± `half_window_s`, timed by linear interpolation between frames. Without such a
///    crossing, or without the foot's sagittal markers, the event stays Zeni's.
///
/// The plate events are not returned: the events are all the markers'.
pub fn calibrated_kinematics(
    time: &[f64],
    zeni: &[GaitEvent],
    plate: &[GaitEvent],
    feet: &[FootSagittal<'_>],
    opts: KinematicOptions,
) -> Result<(Vec<GaitEvent>, Calibration), GaitError> {
    let mut speeds: Vec<(Side, Vec<f64>, Vec<f64>)> = Vec::new();
    for f in feet {
        check_series(&format!("{} heel (sagittal)", f.side), time, f.heel.len())?;
        check_series(&format!("{} toe (sagittal)", f.side), time, f.toe.len())?;
        // the toe's height above its lowest finite value in the trial (its height on the floor)
        let low = f
            .toe
            .iter()
            .map(|p| p[1])
            .filter(|y| y.is_finite())
            .fold(f64::INFINITY, f64::min);
        let toe_h: Vec<f64> = f.toe.iter().map(|p| p[1] - low).collect();
        speeds.push((f.side, sagittal_speed(time, f.heel), toe_h));
    }
    let speed_of = |side: Side, kind: EventKind| {
        speeds.iter().find(|s| s.0 == side).map(|s| match kind {
            EventKind::FootStrike => &s.1,
            EventKind::FootOff => &s.2,
        })
    };
    let mut cal = Calibration::default();
    let mut own: Vec<(Side, EventKind, f64, usize)> = Vec::new();
    for side in Side::BOTH {
        for kind in [EventKind::FootStrike, EventKind::FootOff] {
            let Some(v) = speed_of(side, kind) else {
                continue;
            };
            let mut at: Vec<f64> = plate
                .iter()
                .filter(|e| e.side == side && e.kind == kind)
                .map(|e| value_at(time, v, e.time))
                .filter(|x| x.is_finite())
                .collect();
            if at.is_empty() {
                continue;
            }
            at.sort_by(f64::total_cmp);
            let m = at.len();
            let med = if m % 2 == 1 {
                at[m / 2]
            } else {
                0.5 * (at[m / 2 - 1] + at[m / 2])
            };
            own.push((side, kind, med, m));
        }
    }
    for side in Side::BOTH {
        for kind in [EventKind::FootStrike, EventKind::FootOff] {
            if speed_of(side, kind).is_none() {
                continue;
            }
            let pick = own
                .iter()
                .find(|o| o.0 == side && o.1 == kind)
                .or_else(|| own.iter().find(|o| o.0 != side && o.1 == kind));
            if let Some(&(from, _, level, count)) = pick {
                cal.levels.push(CalibrationLevel {
                    side,
                    kind,
                    value: level,
                    plate_events: count,
                    from_side: from,
                });
            }
        }
    }
    let mut out = Vec::with_capacity(zeni.len());
    for e in zeni {
        let level = cal
            .levels
            .iter()
            .find(|l| l.side == e.side && l.kind == e.kind);
        let moved = match (level, speed_of(e.side, e.kind)) {
            (Some(l), Some(v)) => nearest_crossing(
                time,
                v,
                l.value,
                e.kind == EventKind::FootOff,
                e.time,
                opts.half_window_s,
            ),
            _ => None,
        };
        match moved {
            Some(t) => {
                cal.refined += 1;
                out.push(GaitEvent { time: t, ..*e });
            }
            None => {
                if level.is_some() {
                    cal.kept_zeni += 1;
                }
                out.push(*e);
            }
        }
    }
    sort_events(&mut out);
    Ok((out, cal))
}

/// Inputs of the kinematic route, for [`detect`].
#[derive(Debug, Clone, Copy)]
pub struct KinematicInput<'a> {
    /// Frame times, s.
    pub time: &'a [f64],
    /// Pelvis (sacrum) x, m.
    pub pelvis_x: &'a [f64],
    /// Heel and toe x of each foot.
    pub feet: &'a [FootMarkers<'a>],
    /// Heel and toe in the sagittal plane (progression, vertical) of each foot, for the
    /// plate-calibrated refinement ([`calibrated_kinematics`], used when plate force is given
    /// too); empty: Zeni's events as they are.
    pub sagittal: &'a [FootSagittal<'a>],
    /// Options.
    pub options: KinematicOptions,
}

/// Everything [`detect`] may use; leave out what the trial does not have.
#[derive(Debug, Clone, Copy, Default)]
pub struct EventInputs<'a> {
    /// The C3D's labelled events.
    pub c3d: Option<&'a [LabelledEvent<'a>]>,
    /// Per-foot vertical force.
    pub plates: Option<(&'a [FootForce<'a>], PlateThresholds)>,
    /// Marker kinematics.
    pub kinematics: Option<KinematicInput<'a>>,
}

fn has_cycle(ev: &[GaitEvent]) -> bool {
    Side::BOTH.iter().any(|s| {
        ev.iter()
            .filter(|e| e.side == *s && e.kind == EventKind::FootStrike)
            .count()
            >= 2
    })
}

/// Gait events by the chosen route; returns the events (sorted by time) and the route taken.
///
/// `Auto`: the C3D's events if they hold at least one foot strike; else the plates if they give
/// at least one whole cycle (two foot strikes of one side); else the kinematics. A named route
/// whose input is absent, or `Auto` with nothing usable, is an error that says what was tried.
pub fn detect(
    choice: SourceChoice,
    inp: &EventInputs<'_>,
) -> Result<(Vec<GaitEvent>, EventSource), GaitError> {
    let c3d = || inp.c3d.map(from_labelled).transpose();
    let plates = || inp.plates.map(|(f, th)| from_plates(f, th)).transpose();
    let kin = || {
        inp.kinematics
            .map(|k| -> Result<Vec<GaitEvent>, GaitError> {
                let zeni = from_kinematics(k.time, k.pelvis_x, k.feet, k.options)?;
                let plate = match inp.plates {
                    Some((f, th)) if !k.sagittal.is_empty() => from_plates(f, th)?,
                    _ => return Ok(zeni),
                };
                Ok(calibrated_kinematics(k.time, &zeni, &plate, k.sagittal, k.options)?.0)
            })
            .transpose()
    };
    let absent = |what: &str| {
        GaitError::input(
            "source",
            format!("'{what}' was asked for but the trial has no {what} input"),
        )
    };
    match choice {
        SourceChoice::C3d => Ok((c3d()?.ok_or_else(|| absent("c3d"))?, EventSource::C3d)),
        SourceChoice::Plates => Ok((
            plates()?.ok_or_else(|| absent("plates"))?,
            EventSource::Plates,
        )),
        SourceChoice::Kinematics => Ok((
            kin()?.ok_or_else(|| absent("kinematics"))?,
            EventSource::Kinematics,
        )),
        SourceChoice::Auto => {
            let mut tried = Vec::new();
            match c3d()? {
                Some(e) if e.iter().any(|e| e.kind == EventKind::FootStrike) => {
                    return Ok((e, EventSource::C3d))
                }
                Some(_) => tried.push("the C3D has no foot strike event"),
                None => tried.push("no C3D events given"),
            }
            match plates()? {
                Some(e) if has_cycle(&e) => return Ok((e, EventSource::Plates)),
                Some(_) => tried.push("the plates give no whole cycle"),
                None => tried.push("no plate force given"),
            }
            match kin()? {
                Some(e) => Ok((e, EventSource::Kinematics)),
                None => {
                    tried.push("no marker kinematics given (the kinematic route needs pelvis, heel and toe markers: [events] pelvis, heel, toe for the planar leg)");
                    Err(GaitError::input(
                        "source",
                        format!("auto found no gait events: {}", tried.join("; ")),
                    ))
                }
            }
        }
    }
}

/// `events.csv`: header `time,side,event,source`, one row per event in the given order.
pub fn events_csv(events: &[GaitEvent]) -> String {
    let mut s = String::from("time,side,event,source\n");
    for e in events {
        s.push_str(&format!(
            "{},{},{},{}\n",
            num(e.time),
            e.side,
            e.kind.as_str(),
            e.source
        ));
    }
    s
}

/// Check that a list of events has finite times (used by the other modules).
pub(crate) fn check_events(events: &[GaitEvent]) -> Result<(), GaitError> {
    for (i, e) in events.iter().enumerate() {
        if !e.time.is_finite() {
            return Err(GaitError::input(
                format!("event {} ({} {})", i + 1, e.side, e.kind.as_str()),
                "time is not finite",
            ));
        }
    }
    Ok(())
}
