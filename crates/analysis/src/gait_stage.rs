//! The gait stage every walking run shares: events, cycles, 0–100 % normalisation, means,
//! spatiotemporal parameters (`events.csv`, `gait_cycles.csv`, `gait_cycles_mean.csv`,
//! `spatiotemporal.csv`), and what report.html shows of them.
//!
//! A family's stage hands a [`GaitTrial`] (in memory, already in the clinical convention of
//! `myodyn_gait::convention`); [`stage_gait`] does the rest:
//! 1. `(c3d events | per-foot plate force | pelvis, heel, toe along progression; [events] source)
//!    => (events)` with `myodyn_gait::events::detect`;
//! 2. `(events) => (cycles of the analysed sides)`; a cycle's kinetics are kept only when its
//!    stance (foot strike to foot off) was on a plate: one uninterrupted contact of that foot's
//!    plate force (≥ the contact threshold) holding the middle of the stance, beginning and
//!    ending within 10 % of the cycle of its foot strike and foot off;
//! 3. `(cycles, quantities) => (101-point curves, mean ± SD)`; `(cycles, heels) =>
//!    (spatiotemporal)`.

use crate::study::Study;
use crate::Result;
use myodyn_gait::cycles::{cycles, normalise, Cycle, NormalisedCycles, Quantity, SideSeries};
use myodyn_gait::events::{calibrated_kinematics, detect, from_kinematics, from_plates, events_csv, EventInputs, EventKind, FootForce, FootMarkers, FootSagittal, GaitEvent, KinematicInput, KinematicOptions, LabelledEvent, PlateThresholds};
use myodyn_gait::spatiotemporal::{spatiotemporal, Heel};
use myodyn_gait::Side;
use myodyn_report::OutputSet;
use serde_json::json;

/// One side's quantities in the clinical convention, at [`GaitTrial::time`].
#[derive(Debug, Clone)]
pub struct SideQuantities {
    /// Side.
    pub side: Side,
    /// `(column name, values, kinetic)`.
    pub columns: Vec<(String, Vec<f64>, bool)>,
}

/// The vertical force under one foot (that foot's alone), at its own sample times.
#[derive(Debug, Clone)]
pub struct FootPlate {
    /// Side.
    pub side: Side,
    /// Sample times, s.
    pub time: Vec<f64>,
    /// Vertical force, N (0 off the plates).
    pub fz: Vec<f64>,
}

/// Marker coordinates along the direction of progression, at [`GaitTrial::time`] (m).
#[derive(Debug, Clone)]
pub struct ProgressionMarkers {
    /// Pelvis (sacrum) x.
    pub pelvis_x: Vec<f64>,
    /// `(side, heel x, toe x)`.
    pub feet: Vec<(Side, Vec<f64>, Vec<f64>)>,
    /// `(side, heel [x, y up], toe [x, y up])`: the feet in the sagittal plane, for the
    /// plate-calibrated refinement of the kinematic events (empty: Zeni's events as they are).
    pub sagittal: Vec<(Side, Vec<[f64; 2]>, Vec<[f64; 2]>)>,
    /// What was used (for summary.json), e.g. `pelvis = mean of LPSI, RPSI; left heel LHEE`.
    pub description: String,
}

/// What a walking run hands to the gait stage.
#[derive(Debug, Clone)]
pub struct GaitTrial {
    /// Frame times, s (for a C3D: (frame − 1) / rate with the file's frame numbers).
    pub time: Vec<f64>,
    /// The sides whose cycles are analysed (a planar leg: its own side).
    pub sides: Vec<Side>,
    /// Quantities per side (clinical convention, pinned names).
    pub quantities: Vec<SideQuantities>,
    /// The C3D's labelled events `(label, context, time)`, if the trial is a C3D.
    pub c3d_events: Option<Vec<(String, String, f64)>>,
    /// Per-foot plate force, if the trial has plates.
    pub plates: Vec<FootPlate>,
    /// Whether the analysis applied the plates' ground reaction to the feet. When it did not
    /// (a C3D with plates but a study without `[forces]`), the plates still give events, but no
    /// cycle has kinetics: the joint moments were computed without the ground reaction.
    pub reaction_applied: bool,
    /// How this model's angles differ from Plug-in Gait's own (summary.json → gait →
    /// angle_definitions; None: the model's angles are its coordinates).
    pub angle_note: Option<String>,
    /// The contact threshold of the plate route and of "stance on a plate", N.
    pub threshold_n: f64,
    /// Markers for the kinematic route, if the trial has them.
    pub kinematics: Option<ProgressionMarkers>,
    /// Heel positions (x forward, y up, z right; m) per side at the frames, for spatiotemporal.csv.
    pub heels: Vec<(Side, Vec<[f64; 3]>)>,
}

/// What the gait stage found (for summary.json, the console and the report).
#[derive(Debug, Clone)]
pub struct GaitResult {
    /// Events (all sides, inside the analysed time range).
    pub events: Vec<GaitEvent>,
    /// Route taken.
    pub source: myodyn_gait::events::EventSource,
    /// Cycles of the analysed sides.
    pub cycles: Vec<Cycle>,
    /// Normalised cycles.
    pub normalised: NormalisedCycles,
    /// summary.json → gait.
    pub facts: serde_json::Value,
    /// Warnings.
    pub warnings: Vec<String>,
}

/// Fraction of the cycle by which the plate's contact may start or end away from the cycle's
/// foot strike / foot off (events from the C3D or the kinematics are not the plate's own).
pub const PLATE_EVENT_TOLERANCE: f64 = 0.10;

/// True when one plate contact of the cycle's foot (its force ≥ threshold without a break)
/// holds the middle of the stance and begins and ends within [`PLATE_EVENT_TOLERANCE`] of the
/// cycle of its foot strike and foot off: the plate saw the whole stance.
fn stance_on_plate(c: &Cycle, plates: &[FootPlate], threshold: f64) -> bool {
    let Some(fo) = c.foot_off else { return false };
    let tol = PLATE_EVENT_TOLERANCE * c.duration();
    let mid = 0.5 * (c.start + fo);
    plates.iter().filter(|p| p.side == c.side).any(|p| {
        // the contact interval around the middle of the stance
        let Some(k) = p.time.iter().position(|&t| t >= mid) else { return false };
        let on = |i: usize| p.fz[i].is_finite() && p.fz[i] >= threshold;
        if !on(k) {
            return false;
        }
        let (mut a, mut b) = (k, k);
        while a > 0 && on(a - 1) {
            a -= 1;
        }
        while b + 1 < p.time.len() && on(b + 1) {
            b += 1;
        }
        // a contact running into either end of the recording is not known to be whole
        a > 0 && b + 1 < p.time.len() && (p.time[a] - c.start).abs() <= tol && (p.time[b] - fo).abs() <= tol
    })
}

/// `(trial, study's [events]) => (events.csv, gait_cycles.csv, gait_cycles_mean.csv,
/// spatiotemporal.csv staged; GaitResult)`; `Ok(Err(why))` when `auto` finds no events at
/// all (the trial has no C3D events, no whole cycle on the plates and no kinematic markers:
/// not a fault of the result, so no warning; summary.json → gait → why says it).
pub fn stage_gait(study: &Study, trial: &GaitTrial, out: &mut OutputSet, warnings: &mut Vec<String>) -> Result<std::result::Result<GaitResult, String>> {
    let choice = study.event_source();
    let n = trial.time.len();
    if n < 2 {
        return Ok(Err("fewer than 2 frames".into()));
    }
    let labelled: Option<Vec<LabelledEvent>> = trial.c3d_events.as_ref().map(|v| v.iter().map(|(l, c, t)| LabelledEvent { label: l, context: c, time_s: *t }).collect());
    let valid: Vec<Vec<bool>> = trial.plates.iter().map(|p| vec![true; p.time.len()]).collect();
    let feet: Vec<FootForce> = trial.plates.iter().zip(&valid).map(|(p, v)| FootForce { side: p.side, time: &p.time, fz: &p.fz, valid: v }).collect();
    let th = PlateThresholds { on_n: trial.threshold_n, off_n: 0.5 * trial.threshold_n };
    let kin_feet: Vec<FootMarkers> = trial.kinematics.as_ref().map(|k| k.feet.iter().map(|(s, h, t)| FootMarkers { side: *s, heel_x: h, toe_x: t }).collect()).unwrap_or_default();
    let kin_sag: Vec<FootSagittal> = trial.kinematics.as_ref().map(|k| k.sagittal.iter().map(|(s, h, t)| FootSagittal { side: *s, heel: h, toe: t }).collect()).unwrap_or_default();
    let inputs = EventInputs {
        c3d: labelled.as_deref(),
        plates: if feet.is_empty() { None } else { Some((&feet, th)) },
        kinematics: trial.kinematics.as_ref().map(|k| KinematicInput { time: &trial.time, pelvis_x: &k.pelvis_x, feet: &kin_feet, sagittal: &kin_sag, options: KinematicOptions::default() }),
    };
    let (mut events, source) = match detect(choice, &inputs) {
        Ok(r) => r,
        Err(e) if choice == myodyn_gait::events::SourceChoice::Auto => {
            return Ok(Err(format!("gait events: {e}; no gait cycle tables are written (give [events] pelvis / heel / toe markers for the kinematic route, or a C3D with its events)")));
        }
        Err(e) => bail!(Study, "[events] {e}"),
    };
    // what the kinematic route calibrated on the plate's own events (for summary.json)
    let calibration = match (&inputs.kinematics, inputs.plates) {
        (Some(k), Some((f, th))) if source == myodyn_gait::events::EventSource::Kinematics && !k.sagittal.is_empty() => {
            let zeni = from_kinematics(k.time, k.pelvis_x, k.feet, k.options).map_err(|e| err!(Check, "gait events: {e}"))?;
            let plate = from_plates(f, th).map_err(|e| err!(Check, "gait events: {e}"))?;
            let (_, cal) = calibrated_kinematics(k.time, &zeni, &plate, k.sagittal, k.options).map_err(|e| err!(Check, "gait events: {e}"))?;
            Some(json!({
                "method": "Zeni's events moved to the nearest crossing of the value at the plate's own events (the other side's where a side has none): foot strike, the heel's sagittal speed falling (m/s); foot off, the toe's height above its lowest in the trial rising (m)",
                "levels": cal.levels.iter().map(|l| json!({"side": l.side.as_str(), "event": l.kind.as_str(), "value": l.value, "unit": if l.kind == EventKind::FootStrike { "m/s" } else { "m" }, "plate_events": l.plate_events, "from_side": l.from_side.as_str()})).collect::<Vec<_>>(),
                "refined": cal.refined, "kept_zeni": cal.kept_zeni,
            }))
        }
        _ => None,
    };
    let (t0, t1) = (trial.time[0], trial.time[n - 1]);
    events.retain(|e| e.time >= t0 - 1e-9 && e.time <= t1 + 1e-9);
    let mut cy: Vec<Cycle> = cycles(&events).map_err(|e| err!(Check, "gait cycles: {e}"))?.into_iter().filter(|c| trial.sides.contains(&c.side)).collect();
    for c in &mut cy {
        c.on_plate = trial.reaction_applied && stance_on_plate(c, &trial.plates, trial.threshold_n);
    }
    let sides: Vec<SideSeries> = trial
        .quantities
        .iter()
        .filter(|q| trial.sides.contains(&q.side))
        .map(|q| SideSeries { side: q.side, time: &trial.time, quantities: q.columns.iter().map(|(n, v, k)| Quantity { name: n, values: v, kinetic: *k }).collect() })
        .collect();
    let nc = normalise(&cy, &sides, "").map_err(|e| err!(Check, "gait cycles: {e}"))?;
    let mut gw: Vec<String> = nc.warnings.iter().map(|w| format!("gait cycles: {w}")).collect();
    let count = |s: Side, k: EventKind| events.iter().filter(|e| e.side == s && e.kind == k).count();
    let mut per_side = serde_json::Map::new();
    for &s in &trial.sides {
        let sc: Vec<&Cycle> = cy.iter().filter(|c| c.side == s).collect();
        per_side.insert(s.as_str().into(), json!({
            "foot_strikes": count(s, EventKind::FootStrike), "foot_offs": count(s, EventKind::FootOff),
            "cycles": sc.len(), "cycles_with_kinetics": sc.iter().filter(|c| c.on_plate).count(),
            "cycle_times_s": sc.iter().map(|c| json!([c.start, c.end])).collect::<Vec<_>>(),
        }));
        if sc.is_empty() {
            gw.push(format!("gait cycles: no whole {s} cycle (two {s} foot strikes) in the trial from {} events; no {s} curves over the cycle", source));
        } else if !sc.iter().any(|c| c.on_plate) && sides.iter().any(|q| q.side == s && q.quantities.iter().any(|q| q.kinetic)) {
            if trial.reaction_applied || trial.plates.is_empty() {
                gw.push(format!("gait cycles: no {s} cycle has its stance on a plate: the {s} kinetics over the cycle are NaN (n = 0)"));
            } else {
                gw.push(format!("gait cycles: no ground reaction was applied to the {s} foot (the study has no [forces], or no plate contact is that foot's): the {s} kinetics over the cycle are NaN (n = 0)"));
            }
        }
    }
    out.write_text("events.csv", &events_csv(&events))?;
    let mut files = vec!["events.csv"];
    if !cy.is_empty() {
        out.write_text("gait_cycles.csv", &nc.to_csv())?;
        out.write_text("gait_cycles_mean.csv", &nc.mean().to_csv())?;
        files.extend(["gait_cycles.csv", "gait_cycles_mean.csv"]);
        // every heel the trial has: the cycles are the analysed sides', but step length and
        // width also need the other heel (a planar leg analyses one side of a two-heel file)
        let heels: Vec<Heel> = trial.heels.iter().map(|(s, p)| Heel { side: *s, position: p }).collect();
        if heels.iter().any(|h| trial.sides.contains(&h.side)) {
            let st = spatiotemporal(&cy, &trial.time, &heels).map_err(|e| err!(Check, "spatiotemporal: {e}"))?;
            if st.planar {
                gw.push("spatiotemporal: the heels never move sideways (a planar model): step width is NaN (it would be the model's geometry)".to_string());
            }
            if !st.stationary.is_empty() {
                gw.push(format!(
                    "spatiotemporal: in {} of {} cycles the heel does not progress with the walking (stride shorter than half the step length: a treadmill?): their stride length and walking speed are NaN",
                    st.stationary.len(), cy.len()
                ));
            }
            out.write_text("spatiotemporal.csv", &st.to_csv())?;
            files.push("spatiotemporal.csv");
        }
    }
    let facts = json!({
        "events_source": source.as_str(), "events_requested": study.events.as_ref().and_then(|e| e.source.clone()).unwrap_or_else(|| "auto".into()),
        "events": events.len(), "sides": per_side,
        "kinematic_markers": trial.kinematics.as_ref().map(|k| k.description.clone()),
        "kinematic_calibration": calibration,
        "kinetics_rule": format!("kinetic quantities only over cycles whose stance was on a plate: one contact of the foot's plate force ≥ {} N holding the middle of the stance and beginning and ending within {} % of the cycle of its foot strike and foot off", trial.threshold_n, PLATE_EVENT_TOLERANCE * 100.0),
        "convention": "Plug-in Gait: angles in degrees, flexion / dorsiflexion positive; internal moments per kg, extensor (hip, knee) and plantarflexor (ankle) positive; powers per kg, generation positive; reactions per body weight",
        "angle_definitions": trial.angle_note,
        "files": files,
    });
    warnings.extend(gw.iter().cloned());
    Ok(Ok(GaitResult { events, source, cycles: cy, normalised: nc, facts, warnings: gw }))
}

