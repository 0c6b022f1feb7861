//! Writing a planar run: tables (CSV), plots (SVG) and `summary.json`, all-or-nothing.

use crate::planar::{phases, PlanarResult};
use crate::Result;
use myodyn_model::RootMode;
use myodyn_report::plot::{figure, Panel, Series};
use myodyn_report::{OutputSet, Table};
use serde_json::json;

/// Output switches.
#[derive(Debug, Clone, Copy)]
pub struct OutputOptions {
    /// Also write clinical-convention moments.
    pub clinical: bool,
    /// Write plots.
    pub plots: bool,
}

/// Build the result tables of a planar run.
pub struct Tables {
    /// joint_moments.csv
    pub moments: Table,
    /// joint_reactions.csv
    pub reactions: Table,
    /// kinematics.csv
    pub kinematics: Table,
    /// joint_powers.csv
    pub powers: Table,
    /// joint_moments_clinical.csv
    pub clinical: Table,
}

/// Sign that turns a moment in the project convention (counter-clockwise positive on the distal
/// segment, x forward) into the clinical one (extensor / plantarflexor positive): hip extensors
/// and ankle plantarflexors turn the distal segment clockwise, knee extensors counter-clockwise.
fn clinical_sign(joint: &str) -> f64 {
    if joint.contains("knee") {
        1.0
    } else {
        -1.0
    }
}

/// Tables of a result.
pub fn tables(r: &PlanarResult) -> Tables {
    let m = &r.model;
    let nf = r.time.len();
    let joints: Vec<usize> = m.jointed_segments().collect();
    let mut moments = Table::new("joint_moments", r.time.clone());
    let mut clinical = Table::new("joint_moments_clinical", r.time.clone());
    let mut reactions = Table::new("joint_reactions", r.time.clone());
    let mut powers = Table::new("joint_powers", r.time.clone());
    for &i in &joints {
        let j = &m.segments[i].joint;
        let tau: Vec<f64> = r.loads.iter().map(|l| l.torque[i]).collect();
        clinical.push(format!("{j}_moment"), tau.iter().map(|t| clinical_sign(j) * t).collect());
        moments.push(format!("{j}_moment"), tau);
        reactions.push(format!("{j}_fx"), r.loads.iter().map(|l| l.reaction[i][0]).collect());
        reactions.push(format!("{j}_fy"), r.loads.iter().map(|l| l.reaction[i][1]).collect());
        let p: Vec<f64> = (0..nf)
            .map(|f| {
                let wp = m.segments[i].parent.map_or(0.0, |p| r.kin[f].pd[p][2]);
                r.loads[f].torque[i] * (r.kin[f].pd[i][2] - wp)
            })
            .collect();
        powers.push(format!("{j}_power"), p);
    }
    let mut kinematics = Table::new("kinematics", r.time.clone());
    for (i, s) in m.segments.iter().enumerate() {
        kinematics.push(format!("{}_angle", s.name), r.kin.iter().map(|k| k.p[i][2]).collect());
        kinematics.push(format!("{}_omega", s.name), r.kin.iter().map(|k| k.pd[i][2]).collect());
        kinematics.push(format!("{}_alpha", s.name), r.kin.iter().map(|k| k.pdd[i][2]).collect());
    }
    for &i in &joints {
        let s = &m.segments[i];
        // joint angle = θ_distal − θ_proximal; the (unmodelled) platform of a prescribed root is
        // taken as pointing straight down (θ = −π/2), so that hip_angle is thigh flexion from vertical.
        let vals = r
            .kin
            .iter()
            .map(|k| {
                let tp = s.parent.map_or(-std::f64::consts::FRAC_PI_2, |p| k.p[p][2]);
                k.p[i][2] - tp
            })
            .collect();
        kinematics.push(format!("{}_angle", s.joint), vals);
    }
    if m.root == RootMode::Free {
        for (c, n) in ["residual_fx", "residual_fy", "residual_mz"].iter().enumerate() {
            moments.push(*n, r.loads.iter().map(|l| l.residual[c]).collect());
        }
    }
    Tables { moments, reactions, kinematics, powers, clinical }
}

fn peak(v: &[f64]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v {
        lo = lo.min(*x);
        hi = hi.max(*x);
    }
    (lo, hi)
}

/// `(planar result, switches, extra summary facts) => (tables, plots and summary.json staged in
/// out)`.
pub fn stage(r: &PlanarResult, out: &mut OutputSet, opts: OutputOptions, extra: serde_json::Value) -> Result<()> {
    let t = tables(r);
    out.write_csv("joint_moments.csv", &t.moments)?;
    out.write_csv("joint_reactions.csv", &t.reactions)?;
    out.write_csv("kinematics.csv", &t.kinematics)?;
    out.write_csv("joint_powers.csv", &t.powers)?;
    if opts.clinical {
        out.write_csv("joint_moments_clinical.csv", &t.clinical)?;
    }
    let support = phases(&r.time, &r.contact);
    if opts.plots {
        let series = |tab: &Table, filter: &dyn Fn(&str) -> bool| -> Vec<(String, Vec<f64>)> {
            tab.columns.iter().filter(|(n, _)| filter(n)).map(|(n, v)| (n.clone(), v.clone())).collect()
        };
        let mom = series(&t.moments, &|n| n.ends_with("_moment"));
        let fx = series(&t.reactions, &|n| n.ends_with("_fx"));
        let fy = series(&t.reactions, &|n| n.ends_with("_fy"));
        let pw = series(&t.powers, &|_| true);
        fn mk<'a>(time: &'a [f64], v: &'a [(String, Vec<f64>)]) -> Vec<Series<'a>> {
            v.iter().map(|(n, y)| Series { label: n.clone(), x: time, y, dashed: false }).collect()
        }
        let title = format!("{} ({} formulation)", r.model.name, r.formulation.name());
        let p = out.staged_path("joint_moments.svg");
        figure(&p, &format!("Net joint moments — {title}"), "time (s)", &[Panel { title: "moment of the proximal segment on the distal one, CCW +".into(), y_label: "moment (N·m)".into(), series: mk(&r.time, &mom) }], &support)?;
        let p = out.staged_path("joint_reactions.svg");
        figure(
            &p,
            &format!("Joint reactions — {title}"),
            "time (s)",
            &[
                Panel { title: "horizontal, on the distal segment".into(), y_label: "force x (N)".into(), series: mk(&r.time, &fx) },
                Panel { title: "vertical, on the distal segment".into(), y_label: "force y (N)".into(), series: mk(&r.time, &fy) },
            ],
            &support,
        )?;
        // joint angles in degrees (distal segment angle minus proximal, as kinematics.csv)
        let deg: Vec<(String, Vec<f64>)> = t.kinematics.columns.iter().filter(|(n, _)| r.model.segments.iter().any(|s| format!("{}_angle", s.joint) == *n)).map(|(n, v)| (n.clone(), v.iter().map(|a| a.to_degrees()).collect())).collect();
        let p = out.staged_path("joint_angles.svg");
        figure(&p, &format!("Joint angles — {title}"), "time (s)", &[Panel { title: "distal segment angle minus proximal (hip: thigh from the vertical), CCW +".into(), y_label: "angle (°)".into(), series: mk(&r.time, &deg) }], &support)?;
        let p = out.staged_path("joint_powers.svg");
        figure(&p, &format!("Joint powers — {title}"), "time (s)", &[Panel { title: "moment × relative angular velocity".into(), y_label: "power (W)".into(), series: mk(&r.time, &pw) }], &support)?;
    }
    let mut peaks = serde_json::Map::new();
    for (n, v) in t.moments.columns.iter().chain(&t.reactions.columns).chain(&t.powers.columns) {
        let (lo, hi) = peak(v);
        peaks.insert(n.clone(), json!({"min": lo, "max": hi}));
    }
    let m = &r.model;
    let mut summary = json!({
        "myodyn_version": env!("CARGO_PKG_VERSION"),
        "model": m.name,
        "formulation": r.formulation.name(),
        "frames": r.time.len(),
        "time_range_s": [r.time[0], r.time[r.time.len() - 1]],
        "body_mass_kg": m.total_mass(),
        "segments": m.segments.iter().map(|s| json!({
            "name": s.name, "joint": s.joint, "mass_kg": s.mass, "com_fraction": s.com[0],
            "com_perpendicular_fraction": s.com[1], "inertia_kg_m2": s.inertia, "length_m": s.length,
            "proximal": m.points[s.prox], "distal": m.points[s.dist]})).collect::<Vec<_>>(),
        "support_phases_s": support,
        "peaks": peaks,
        "conventions": {
            "joint_moments": "N·m; moment exerted by the proximal segment ON the distal segment, counter-clockwise positive, x forward, y up",
            "joint_reactions": "N; force ON the distal segment at its proximal joint, ground axes",
            "segment_angle": "rad; proximal→distal landmark line, counter-clockwise from +x",
            "joint_angle": "rad; distal segment angle minus proximal segment angle (the hip's platform is taken as vertical, so hip_angle = thigh flexion from the vertical)",
            "joint_power": "W; joint moment × (ω_distal − ω_proximal)",
        },
        "files": out.files(),
    });
    let obj = summary.as_object_mut().unwrap();
    if opts.clinical {
        obj["conventions"]["clinical_moments"] = json!("joint_moments_clinical.csv: hip and ankle sign flipped, knee unchanged: extensor / plantarflexor positive");
    }
    for (k, v) in &r.facts {
        obj.insert(k.clone(), v.clone());
    }
    if let serde_json::Value::Object(e) = extra {
        for (k, v) in e {
            obj.insert(k, v);
        }
    }
    let mut files: Vec<serde_json::Value> = out.files().iter().map(|f| json!(f)).collect();
    files.push(json!("summary.json"));
    obj.insert("files".into(), json!(files));
    out.write_json("summary.json", &summary)?;
    Ok(())
}
