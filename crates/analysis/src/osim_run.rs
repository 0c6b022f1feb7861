//! `myodyn run` for OpenSim studies (`[model] osim = "model.osim"`).
//!
//! Pipeline: read the .osim (everything it does not model is listed in `summary.json` under
//! `model_warnings`) → coordinates from `[coordinates] file` (a .mot/.sto, degrees converted per
//! `inDegrees`), or inverse kinematics from `[markers] file` (a .trc; task weights from
//! `[markers] ik_tasks`, an OpenSim IK setup file) → filtering and derivatives
//! (`[coordinates] processing = "opensim"` reproduces OpenSim's ID tool; default "project") →
//! inverse dynamics with the external loads of `[forces] loads` (an OpenSim ExternalLoads .xml;
//! `file` is its data file) → optionally Static Optimization and JointReaction (`[muscles]`).
//!
//! Outputs (each table also as an OpenSim .sto, radians/SI, `inDegrees=no`):
//! * `joint_moments.csv`: OpenSim ID names, `<coord>_moment` (N·m) / `<coord>_force` (N).
//! * `kinematics.csv`: `<coord>`, `<coord>_u`, `<coord>_udot` (rad, rad/s, rad/s²; m for
//!   translations).
//! * `joint_reactions.csv`: `<joint>_on_<child>_in_ground_fx … _mz` — the wrench the parent
//!   exerts on the child body at the child joint frame origin, in ground, without muscles.
//! * with `[markers]`: `ik.csv` (coordinates, rad/m) and `ik_marker_errors.csv` (m).
//! * with `[muscles]`: `muscle_forces.csv` (muscles N, then actuators N or N·m, OpenSim SO names),
//!   `activations.csv`, `joint_reactions_muscles.csv` (OpenSim JointReaction, on child, in ground).
//! * `summary.json`.

use crate::study::{Cutoff, Study};
use crate::{Context, Result};
use myodyn_osim::{
    process_coordinates, run_id_processed, run_ik, ActuatorSet, CoordinateTable, ExternalLoads, IdResult, IkOptions, IkTasks,
    OsimModel, Processing, ScaleSetup, SoOptions, StaticOptimization,
};
use myodyn_report::{OutputSet, Table};
use serde_json::json;
use std::path::{Path, PathBuf};

/// Checks the keys of an OpenSim study (called by `Study::from_str` when `[model] osim` is set).
pub fn validate(s: &Study, path: &Path) -> Result<()> {
    let p = path.display();
    let have_markers = !s.markers.file.as_os_str().is_empty();
    match (&s.coordinates, have_markers) {
        (Some(_), true) => bail!("{p}: give either [coordinates] file (joint angles) or [markers] file (inverse kinematics first), not both"),
        (None, false) => bail!("{p}: [model] osim needs [coordinates] file = \"…mot\" or [markers] file = \"…trc\""),
        _ => {}
    }
    let c3d = |f: &Path| f.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("c3d"));
    for (key, f) in [("[markers] file", Some(&s.markers.file)), ("[scale] static", s.scale.as_ref().and_then(|sc| sc.static_file.as_ref()))] {
        if let Some(f) = f.filter(|f| c3d(f)) {
            bail!(Study, "{p}: {key} = \"{}\": an OpenSim study reads markers from a .trc (in the model's axes); convert the C3D first: myodyn convert {} --opensim DIR (it writes the .trc, the GRF .mot and the ExternalLoads .xml in OpenSim's axes)", f.display(), f.display());
        }
    }
    if let Some(c) = &s.coordinates {
        match c.processing.as_str() {
            "opensim" => {}
            "project" => {
                if !matches!(c.cutoff_hz, Cutoff::Hz(_)) {
                    bail!("{p}: [coordinates] processing = \"project\" needs a numeric cutoff_hz (Hz)");
                }
            }
            o => bail!("{p}: [coordinates] processing = \"{o}\": expected \"project\" (default) or \"opensim\""),
        }
        if matches!(c.cutoff_hz, Cutoff::Residual) {
            bail!("{p}: [coordinates] cutoff_hz = \"residual\" is not supported: give a number (Hz) or \"none\"");
        }
        if let Cutoff::Hz(f) = c.cutoff_hz {
            if !(f > 0.0 && f.is_finite()) {
                bail!("{p}: [coordinates] cutoff_hz = {f}: expected a positive frequency in Hz");
            }
        }
    }
    if have_markers && !matches!(s.markers.cutoff_hz, Cutoff::Hz(_)) {
        bail!("{p}: [markers] cutoff_hz must be a number (Hz) for [model] osim: it low-passes the IK coordinates");
    }
    if let Some(f) = &s.forces {
        if f.loads.is_none() {
            bail!("{p}: [forces] with [model] osim needs loads = \"…xml\" (an OpenSim ExternalLoads file naming the bodies)");
        }
        for (k, v) in [("segment", f.segment.is_some()), ("cutoff_hz", f.cutoff_hz.is_some()), ("threshold_n", f.threshold_n.is_some()), ("prefix", f.prefix.is_some()), ("plate_y", f.plate_y.is_some()), ("free_moment", f.free_moment.is_some()), ("columns", f.columns.is_some()), ("rate_hz", f.rate_hz.is_some()), ("remove_flight_offset", f.remove_flight_offset.is_some()), ("offset_detect_n", f.offset_detect_n.is_some()), ("plate_right_foot", f.plate_right_foot.is_some()), ("plate_left_foot", f.plate_left_foot.is_some())] {
            if v {
                bail!(Study, "{p}: [forces] {k} does not apply to [model] osim (the ExternalLoads file says which body each force acts on, and OpenSim applies the forces as given); remove it");
            }
        }
    }
    if let Some(sc) = &s.scale {
        scale_setup(s, sc, path)?;
    }
    if let Some(m) = &s.muscles {
        if m.criterion != "activation" {
            bail!("{p}: [muscles] criterion = \"{}\": with [model] osim only \"activation\" (OpenSim Static Optimization, Σ aᵖ) is available", m.criterion);
        }
        if !(m.exponent > 1.0 && m.exponent.is_finite()) {
            bail!("{p}: [muscles] exponent = {}: expected a number > 1", m.exponent);
        }
    }
    Ok(())
}

/// The scaling setup of `[scale]`: the OpenSim setup file (if any), then the keys over it.
pub fn scale_setup(s: &Study, sc: &crate::study::ScaleSection, path: &Path) -> Result<ScaleSetup> {
    use myodyn_osim::scale::{BodyScale, ManualScale, Measurement, PlacerSetup, ScalingStep};
    let p = path.display();
    let mut setup = match &sc.setup {
        Some(f) => ScaleSetup::from_file(f).map_err(|e| err!(Study, "{p}: [scale] setup: {e}"))?,
        None => {
            if sc.static_file.is_none() {
                bail!(Study, "{p}: [scale] needs setup = \"…xml\" (an OpenSim ScaleTool setup) or static = \"…trc\" (the static trial)");
            }
            ScaleSetup { name: "study".into(), scaling_order: Vec::new(), placer: Some(PlacerSetup { apply: true, marker_file: None, time_range: None, move_model_markers: true, tasks_xml: None }), ..Default::default() }
        }
    };
    if let Some(m) = sc.mass_kg {
        if !(m.is_finite() && m > 0.0) {
            bail!(Study, "{p}: [scale] mass_kg = {m}: expected a positive mass in kg");
        }
        setup.mass_kg = Some(m);
    } else if setup.mass_kg.is_none() {
        setup.mass_kg = s.subject.mass_kg;
    }
    if let Some(f) = &sc.static_file {
        setup.marker_file = Some(f.clone());
        if let Some(pl) = setup.placer.as_mut() {
            pl.marker_file = Some(f.clone());
        }
    }
    if let Some([a, b]) = sc.time_range {
        if !(a.is_finite() && b.is_finite() && a <= b) {
            bail!(Study, "{p}: [scale] time_range = [{a}, {b}]: expected [start, end] in s with start ≤ end");
        }
        setup.time_range = Some([a, b]);
        if let Some(pl) = setup.placer.as_mut() {
            pl.time_range = Some([a, b]);
        }
    }
    if let Some(ms) = &sc.measurements {
        setup.measurements = Vec::new();
        for (k, m) in ms.iter().enumerate() {
            let axes = myodyn_osim::scale::parse_axes(&m.axes).ok_or_else(|| err!(Study, "{p}: [[scale.measurements]] '{}': axes = \"{}\": expected some of \"X Y Z\"", m.name, m.axes))?;
            if m.pairs.is_empty() || m.bodies.is_empty() {
                bail!(Study, "{p}: [[scale.measurements]] '{}': needs pairs = [[\"A\", \"B\"], …] and bodies = [\"…\"]", m.name);
            }
            setup.measurements.push(Measurement {
                name: m.name.clone(),
                apply: true,
                pairs: m.pairs.iter().map(|[a, b]| (a.clone(), b.clone())).collect(),
                bodies: m.bodies.iter().map(|b| BodyScale { body: b.clone(), axes }).collect(),
                origin: format!("{p}: [[scale.measurements]] {} ('{}')", k + 1, m.name),
            });
        }
    }
    if let Some(man) = &sc.manual {
        setup.manual = Vec::new();
        for (b, f) in man {
            if f.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                bail!(Study, "{p}: [scale] manual {b} = {f:?}: expected three positive factors");
            }
            setup.manual.push(ManualScale { body: b.clone(), factors: *f, apply: true });
        }
    }
    match &sc.scaling_order {
        Some(o) => {
            setup.scaling_order = Vec::new();
            for w in o {
                setup.scaling_order.push(match w.as_str() {
                    "measurements" => ScalingStep::Measurements,
                    "manualScale" => ScalingStep::ManualScale,
                    x => bail!(Study, "{p}: [scale] scaling_order: '{x}': expected \"measurements\" or \"manualScale\""),
                });
            }
        }
        None if sc.setup.is_none() => {
            if !setup.measurements.is_empty() {
                setup.scaling_order.push(ScalingStep::Measurements);
            }
            if !setup.manual.is_empty() {
                setup.scaling_order.push(ScalingStep::ManualScale);
            }
        }
        None => {}
    }
    if let Some(v) = sc.preserve_mass_distribution {
        setup.preserve_mass_distribution = v;
    }
    if let Some(f) = &sc.marker_set {
        setup.marker_set_file = Some(f.clone());
    }
    if let Some(pm) = sc.place_markers {
        match setup.placer.as_mut() {
            Some(pl) => pl.apply = pm,
            None if pm => setup.placer = Some(PlacerSetup { apply: true, marker_file: setup.marker_file.clone(), time_range: None, move_model_markers: true, tasks_xml: None }),
            None => {}
        }
    }
    if let Some(t) = &sc.ik_tasks {
        let xml = std::fs::read_to_string(t).map_err(|e| err!(Input, "{p}: [scale] ik_tasks: cannot read {}: {e}", t.display()))?;
        match setup.placer.as_mut() {
            Some(pl) => pl.tasks_xml = Some((xml, t.display().to_string())),
            None => bail!(Study, "{p}: [scale] ik_tasks is for the marker placement, which is off"),
        }
    }
    let uses_static = setup.scaling_order.contains(&ScalingStep::Measurements) && setup.measurements.iter().any(|m| m.apply)
        || setup.placer.as_ref().is_some_and(|pl| pl.apply);
    if uses_static && setup.marker_file.is_none() && setup.placer.as_ref().and_then(|pl| pl.marker_file.as_ref()).is_none() {
        bail!(Study, "{p}: [scale]: no static trial: give static = \"…trc\" (or the setup's marker_file)");
    }
    Ok(setup)
}

/// Static-trial window when neither the setup nor the keys give one: the whole trial.
fn whole_trial(setup: &mut ScaleSetup, st: &myodyn_mocap::MarkerSet) {
    if let (Some(&a), Some(&b)) = (st.time.first(), st.time.last()) {
        if setup.time_range.is_none() {
            setup.time_range = Some([a, b]);
        }
    }
}

/// `scale_factors.csv`, `scaled_markers.csv`, `scaled_bodies.csv`, `static_pose.csv` and the
/// summary facts of a scaling.
fn scale_outputs(model: &OsimModel, generic_mass: f64, r: &myodyn_osim::ScaleResult, setup: &ScaleSetup, outset: &mut OutputSet) -> Result<serde_json::Value> {
    let mut buf = zmij::Buffer::new();
    let mut f = |x: f64| buf.format(x).to_string();
    let mut t = String::from("body,x,y,z\n");
    for (b, body) in model.bodies.iter().enumerate().skip(1) {
        let s = r.factors.factors[b];
        t.push_str(&format!("{},{},{},{}\n", body.name, f(s[0]), f(s[1]), f(s[2])));
    }
    outset.write_text("scale_factors.csv", &t)?;
    let moved: Vec<&str> = r.placement.as_ref().map(|p| p.moved.iter().map(String::as_str).collect()).unwrap_or_default();
    let mut t = String::from("marker,body,x,y,z,fixed,moved\n");
    for m in &model.markers {
        t.push_str(&format!("{},{},{},{},{},{},{}\n", m.name, model.bodies[m.body].name, f(m.location[0]), f(m.location[1]), f(m.location[2]), m.fixed, moved.contains(&m.name.as_str())));
    }
    outset.write_text("scaled_markers.csv", &t)?;
    let mut t = String::from("body,mass,com_x,com_y,com_z,ixx,iyy,izz,ixy,ixz,iyz\n");
    for body in model.bodies.iter().skip(1) {
        let (c, i) = (body.com, body.inertia);
        t.push_str(&format!("{},{},{},{},{},{},{},{},{},{},{}\n", body.name, f(body.mass), f(c[0]), f(c[1]), f(c[2]), f(i[(0, 0)]), f(i[(1, 1)]), f(i[(2, 2)]), f(i[(0, 1)]), f(i[(0, 2)]), f(i[(1, 2)])));
    }
    outset.write_text("scaled_bodies.csv", &t)?;
    let mut t = String::from("muscle,optimal_fiber_length,tendon_slack_length\n");
    for m in &model.muscles {
        t.push_str(&format!("{},{},{}\n", m.name, f(m.optimal_fiber_length), f(m.tendon_slack_length)));
    }
    outset.write_text("scaled_muscles.csv", &t)?;
    if let Some(pl) = &r.placement {
        let mut t = String::from("coordinate,value\n");
        for (c, co) in model.coordinates.iter().enumerate() {
            t.push_str(&format!("{},{}\n", co.name, f(pl.q[c])));
        }
        outset.write_text("static_pose.csv", &t)?;
    }
    Ok(json!({
        "setup": setup.name,
        "scaling_order": setup.scaling_order.iter().map(|s| format!("{s:?}")).collect::<Vec<_>>(),
        "static_trial": setup.marker_file.as_ref().map(|p| p.display().to_string()),
        "time_range_s": setup.time_range,
        "markers_from_marker_set": r.markers_from_set,
        "measurements": r.factors.measurements.iter().map(|m| json!({"name": m.name, "factor": if m.factor.is_finite() { json!(m.factor) } else { json!(null) },
            "pairs": m.pairs.iter().map(|p| json!({"markers": [p.0, p.1], "model_m": p.2, "experimental_m": p.3})).collect::<Vec<_>>()})).collect::<Vec<_>>(),
        "mass_kg": {"generic": generic_mass, "subject": setup.mass_kg, "scaled": model.total_mass()},
        "preserve_mass_distribution": setup.preserve_mass_distribution,
        "muscles_rescaled": r.report.muscle_lengths.len(),
        "marker_placement": r.placement.as_ref().map(|p| json!({"weighted_rms_error_m": p.rms_error, "max_error_m": p.max_error.0, "max_error_marker": p.max_error.1,
            "iterations": p.iterations, "markers_used": p.markers_used, "moved": p.moved, "deleted_not_in_static_trial": p.deleted})),
        "warnings": r.warnings(),
        "differences_from_opensim": [
            "marker placement: the static pose is the converged weighted least-squares minimum (step tolerance 1e-10); OpenSim's MarkerPlacer stops at its assembler's accuracy, so coordinates the markers barely determine (e.g. forearm pronation) and the markers placed from them can differ",
            "a measurement marker missing from the model or the static trial, or a <mass> ≤ 0 other than -1, is an error (OpenSim warns and leaves the bodies or the total mass unscaled)",
        ],
        "files": ["scale_factors.csv", "scaled_markers.csv", "scaled_bodies.csv", "scaled_muscles.csv", "static_pose.csv"],
    }))
}

/// What [`run`] did.
#[derive(Debug, Clone)]
pub struct OsimRun {
    /// Model name.
    pub model: String,
    /// Frames analysed.
    pub frames: usize,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// Frames Static Optimization did not solve (empty without `[muscles]`).
    pub so_failures: Vec<(usize, String)>,
    /// Warnings (missing coordinates, partial time coverage, ...).
    pub warnings: Vec<String>,
    /// What the model reader ignored or approximated (one line each).
    pub model_warnings: Vec<String>,
    /// Wall time of the analysis (reading, IK, filtering, ID, SO, JR; not writing), s.
    pub analysis_s: f64,
    /// Wall time of the whole run inside the process (analysis and writing every output), s.
    pub total_s: f64,
    /// The walking trial's clinical quantities and plate forces for the gait stage (None when
    /// the model has none of the hip_flexion / knee_angle / ankle_angle coordinates).
    pub gait: Option<crate::gait_stage::GaitTrial>,
    /// The report's stick figure (joint centres).
    pub stick: Option<myodyn_report::html::StickFigure>,
    /// Body mass from the model when the study gives none: (kg, source).
    pub model_mass: Option<(f64, String)>,
}

impl OsimRun {
    /// Console report.
    pub fn report(&self) -> String {
        let mut s = format!(
            "{} frames, OpenSim model {}, analysis {:.1} ms, with the outputs written {:.1} ms\n",
            self.frames,
            self.model,
            self.analysis_s * 1e3,
            self.total_s * 1e3
        );
        if !self.so_failures.is_empty() {
            s.push_str(&format!("  WARNING: static optimization failed in {} frames (see summary.json)\n", self.so_failures.len()));
        }
        // (the files written are listed by the caller, from the committed set)
        s
    }
}

fn crop(id: &mut IdResult, keep: &[usize]) {
    let pick = |v: &mut Vec<f64>| *v = keep.iter().map(|&i| v[i]).collect();
    pick(&mut id.time);
    for c in id.columns.iter_mut().chain(id.reactions.iter_mut()).chain(id.q.iter_mut()).chain(id.u.iter_mut()).chain(id.udot.iter_mut()) {
        pick(c);
    }
}

/// Formats `<stem>.csv` (header `time,<names>`) and `<stem>.sto` (OpenSim storage, version 1
/// header, `inDegrees=no`, tab separated): returns (csv, sto). Numbers are written once in the
/// shortest form that reads back exactly (zmij, Schubfach-based), shared by both files.
fn format_table(stem: &str, t: &Table) -> Result<(String, String)> {
    if let Some((n, _)) = t.columns.iter().find(|(n, _)| n.contains(',') || n.contains('\t')) {
        bail!("{stem}: column name '{n}' contains a comma or tab");
    }
    if let Some((n, v)) = t.columns.iter().find(|(_, v)| v.len() != t.time.len()) {
        bail!("{stem}: column '{n}' has {} values for {} times", v.len(), t.time.len());
    }
    let head = format!("{}\nversion=1\nnRows={}\nnColumns={}\ninDegrees=no\nendheader\n", t.name, t.time.len(), t.columns.len() + 1);
    let mut sto = String::with_capacity(head.len() + t.time.len() * (t.columns.len() + 1) * 20 + 64);
    sto.push_str(&head);
    sto.push_str("time");
    for (n, _) in &t.columns {
        sto.push('\t');
        sto.push_str(n);
    }
    sto.push('\n');
    let mut buf = zmij::Buffer::new();
    for (i, &tm) in t.time.iter().enumerate() {
        sto.push_str(buf.format(tm));
        for (_, v) in &t.columns {
            sto.push('\t');
            sto.push_str(buf.format(v[i]));
        }
        sto.push('\n');
    }
    // Tabs → commas: labels and numbers contain neither (ASCII, so byte-wise is exact).
    let mut csv = sto.as_bytes()[head.len()..].to_vec();
    for b in csv.iter_mut() {
        if *b == b'\t' {
            *b = b',';
        }
    }
    let csv = String::from_utf8(csv).expect("tab → comma keeps UTF-8");
    Ok((csv, sto))
}

/// Formats each `(stem, table)` and writes its csv and sto to the given (staged, final) paths.
fn write_tables(tables: &[(&str, Table)], paths: &[[(PathBuf, PathBuf); 2]]) -> Result<()> {
    for ((stem, t), [csv_p, sto_p]) in tables.iter().zip(paths) {
        let (csv, sto) = format_table(stem, t)?;
        for ((staged, fin), text) in [(csv_p, csv), (sto_p, sto)] {
            std::fs::write(staged, text).with_context(|| format!("writing {}", fin.display()))?;
        }
    }
    Ok(())
}

/// Runs an OpenSim study and stages its outputs in `outset`.
pub fn run(study: &Study, study_path: &Path, outset: &mut OutputSet) -> Result<OsimRun> {
    // The run's parallel sections (reading, static optimization, formatting) are 0.5–3 ms
    // each: a spinning worker for the run's duration makes them parallel (see myodyn-par).
    let _parallel = myodyn_par::Session::start();
    let t_start = std::time::Instant::now();
    let osim = study.model.osim.as_ref().ok_or_else(|| err!("{}: not an OpenSim study ([model] osim missing)", study_path.display()))?;
    // The model (XML) and the data files (.mot/.sto text) are read in parallel.
    let coord_file = study.coordinates.as_ref().map(|c| c.file.clone());
    let grf_file = study.forces.as_ref().map(|f| f.file.clone());
    let (model, (mut pre_coords, mut pre_grf)) = myodyn_par::join(
        || OsimModel::from_file(osim),
        || (coord_file.as_deref().map(myodyn_mocap::sto::read), grf_file.as_deref().map(myodyn_mocap::sto::read)),
    );
    let mut model = model.map_err(|e| err!("{e}"))?;
    let generic_mass = model.total_mass();
    let mut scale_facts = None;
    let mut scale_warnings = Vec::new();
    if let Some(sc) = &study.scale {
        let t_scale = std::time::Instant::now();
        let mut setup = scale_setup(study, sc, study_path)?;
        let static_file = setup.marker_file.clone().or_else(|| setup.placer.as_ref().and_then(|p| p.marker_file.clone()));
        let st = match &static_file {
            Some(f) => Some(myodyn_mocap::trc::read(f).map_err(|e| err!("[scale] static: {e}"))?),
            None => None,
        };
        if let Some(st) = &st {
            whole_trial(&mut setup, st);
        }
        let r = myodyn_osim::scale_model(&mut model, &setup, st.as_ref()).map_err(|e| err!("scaling: {e}"))?;
        scale_warnings = r.warnings().into_iter().map(|w| format!("scale: {w}")).collect();
        let mut facts = scale_outputs(&model, generic_mass, &r, &setup, outset)?;
        facts["time_s"] = json!(t_scale.elapsed().as_secs_f64());
        scale_facts = Some(facts);
    }
    let model = model;
    let mut timings = serde_json::Map::new();
    let mut lap = std::time::Instant::now();
    let mut mark = |name: &str, timings: &mut serde_json::Map<String, serde_json::Value>| {
        timings.insert(name.into(), json!(lap.elapsed().as_secs_f64()));
        lap = std::time::Instant::now();
    };
    timings.insert("read_model_and_data_files".into(), json!(t_start.elapsed().as_secs_f64()));
    let mut facts = json!({
        "study": study_path.display().to_string(),
        "model_file": osim.display().to_string(),
        "model": model.name,
        "model_mass_kg": model.total_mass(),
        "coordinates": model.coordinates.iter().map(|c| c.name.clone()).collect::<Vec<_>>(),
        "model_warnings": model.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
    });
    if let Some(m) = study.subject.mass_kg {
        facts["subject_mass_kg"] = json!(m);
    }
    if let Some(f) = scale_facts {
        facts["scale"] = f;
        facts["generic_model_mass_kg"] = json!(generic_mass);
    }
    let mut warnings: Vec<String> = scale_warnings;
    // Coordinates: from a file or from IK.
    let mut ik_tables: Option<(Table, Table)> = None;
    let (coords, processing) = if let Some(c) = &study.coordinates {
        let st = pre_coords.take().expect("read above when [coordinates] is given").map_err(|e| err!("{e}"))?;
        let (coords, missing) = CoordinateTable::from_storage(&model, &st).map_err(|e| err!("{e}"))?;
        let processing = match (c.processing.as_str(), c.cutoff_hz) {
            ("opensim", Cutoff::Hz(f)) => Processing::OpenSim { cutoff_hz: Some(f) },
            ("opensim", _) => Processing::OpenSim { cutoff_hz: None },
            (_, Cutoff::Hz(f)) => Processing::Project { cutoff_hz: f },
            _ => bail!("[coordinates] processing = \"project\" needs a numeric cutoff_hz"),
        };
        for m in &missing {
            warnings.push(format!("coordinates: {}: coordinate '{m}' of the model is not in the file; its default value is used (as OpenSim does)", c.file.display()));
        }
        // angles read as radians that reach beyond a turn are most likely degrees
        if st.in_degrees != Some(true) {
            let big: Vec<String> = model.coordinates.iter().zip(&coords.values)
                .filter(|(co, _)| co.motion_type == myodyn_osim::MotionType::Rotational && !missing.contains(&co.name))
                .map(|(co, v)| (co, v.iter().fold(0.0f64, |a, x| a.max(x.abs()))))
                .filter(|(_, peak)| *peak > std::f64::consts::TAU)
                .map(|(co, peak)| format!("'{}' {peak:.1} rad", co.name))
                .collect();
            if !big.is_empty() {
                warnings.push(format!("coordinates: {}: {} rotational coordinate(s) reach beyond a full turn read as radians ({}{}), since the header {}: if the file's angles are degrees, add inDegrees=yes to its header (every result is wrong otherwise)",
                    c.file.display(), big.len(), big.iter().take(4).cloned().collect::<Vec<_>>().join(", "), if big.len() > 4 { ", …" } else { "" },
                    if st.in_degrees.is_none() { "does not say inDegrees (OpenSim reads radians then, too)" } else { "says inDegrees=no" }));
            }
        }
        facts["coordinates_input"] = json!({"file": c.file.display().to_string(), "in_degrees": st.in_degrees, "missing_take_default": missing});
        (coords, processing)
    } else {
        let trc = myodyn_mocap::trc::read(&study.markers.file).map_err(|e| err!("{e}"))?;
        let tasks = match &study.markers.ik_tasks {
            Some(p) => IkTasks::from_file(p, &model).map_err(|e| err!("{e}"))?,
            None => IkTasks::all_markers(&model),
        };
        let window = study.time.as_ref().map(|w| [w.start.unwrap_or(f64::NEG_INFINITY), w.end.unwrap_or(f64::INFINITY)]);
        let ik = run_ik(&model, &trc, &tasks, &IkOptions { time_range: window.or(tasks.time_range), ..Default::default() })
            .map_err(|e| err!("inverse kinematics: {e}"))?;
        let mut t = Table::new("ik", ik.time.clone());
        for (c, co) in model.coordinates.iter().enumerate() {
            t.push(co.name.clone(), ik.q[c].clone());
        }
        let mut e = Table::new("ik_marker_errors", ik.time.clone());
        e.push("weighted_rms_m", ik.rms_error.clone());
        e.push("max_m", ik.max_error.iter().map(|m| m.0).collect());
        let mean = ik.rms_error.iter().sum::<f64>() / ik.rms_error.len() as f64;
        facts["inverse_kinematics"] = json!({"markers_file": study.markers.file.display().to_string(),
            "tasks": study.markers.ik_tasks.as_ref().map(|p| p.display().to_string()), "markers_used": ik.markers_used, "skipped": ik.skipped,
            "mean_weighted_rms_error_m": mean, "max_iterations_in_a_frame": ik.iterations.iter().max(),
            "method": "per-frame Levenberg–Marquardt on the weighted marker residuals, analytic Jacobian, warm start"});
        ik_tables = Some((t, e));
        let fc = match study.markers.cutoff_hz {
            Cutoff::Hz(f) => f,
            _ => bail!("[markers] cutoff_hz must be a number for [model] osim"),
        };
        let coords = CoordinateTable { source: format!("inverse kinematics of {}", study.markers.file.display()), time: ik.time, values: ik.q };
        (coords, Processing::Project { cutoff_hz: fc })
    };
    facts["processing"] = match processing {
        Processing::OpenSim { cutoff_hz } => json!({"kind": "opensim", "cutoff_hz": cutoff_hz,
            "what": "OpenSim InverseDynamicsTool: reflect-pad n/2, 3rd-order IIR Butterworth forward and backward, interpolating quintic splines for q, u, udot"}),
        Processing::Project { cutoff_hz } => json!({"kind": "project", "cutoff_hz": cutoff_hz,
            "what": "2nd-order Butterworth forward and backward (zero lag), central differences"}),
    };
    mark(if ik_tables.is_some() { "read_markers_and_ik" } else { "read_coordinates" }, &mut timings);
    if coords.values.len() != model.coordinates.len() {
        bail!("{}: {} coordinate columns for a model with {}", coords.source, coords.values.len(), model.coordinates.len());
    }
    // The forces must cover the coordinates' time range: disjoint ranges are an error (the
    // loads would be extrapolated to nonsense), partial coverage a warning.
    if let (Some(f), Some(Ok(st))) = (&study.forces, pre_grf.as_ref()) {
        if let (Some(&c0), Some(&c1), Some(&f0), Some(&f1)) = (coords.time.first(), coords.time.last(), st.time.first(), st.time.last()) {
            let tol = 1e-6;
            if f1 < c0 - tol || f0 > c1 + tol {
                bail!(Check, "time ranges: {} spans {f0:.4}..{f1:.4} s but the coordinates ({}) {c0:.4}..{c1:.4} s: they do not overlap (expected the same trial)", f.file.display(), coords.source);
            }
            if f0 > c0 + tol || f1 < c1 - tol {
                warnings.push(format!("time ranges: {} spans {f0:.4}..{f1:.4} s, only part of the coordinates' {c0:.4}..{c1:.4} s: outside it the loads are held at their end values", f.file.display()));
            }
        }
    }
    // The loads are bound to the model (splines of every column) while the coordinates are
    // filtered and differentiated.
    let mut grf_table: Option<myodyn_mocap::sto::Storage> = None;
    let (loads, processed) = myodyn_par::join(
        || -> Result<Option<ExternalLoads>> {
            let Some(f) = &study.forces else { return Ok(None) };
            let xml = f.loads.as_ref().ok_or_else(|| err!("[forces] loads is required with [model] osim"))?;
            let data = pre_grf.take().expect("read above when [forces] is given").map_err(|e| err!("{e}"))?;
            // the stick figure's GRF vectors and the gait stage's plate forces read the same table
            grf_table = Some(data.clone());
            let l = ExternalLoads::from_file_with_data(xml, &f.file, data, &model).map_err(|e| err!("{e}"))?;
            facts["external_loads"] = json!({"setup": xml.display().to_string(), "data": f.file.display().to_string(),
                "forces": l.forces.iter().map(|x| json!({"name": x.name, "body": model.bodies[x.body].name})).collect::<Vec<_>>(),
                "filter": "none (interpolating cubic splines at the coordinate times, as OpenSim)"});
            Ok(Some(l))
        },
        || process_coordinates(&coords, processing),
    );
    let loads = loads?;
    mark("read_external_loads_and_process_coordinates", &mut timings);
    let (time, q, u, udot) = processed.map_err(|e| err!("inverse dynamics: {e}"))?;
    let mut id = run_id_processed(&model, time, q, u, udot, loads.as_ref()).map_err(|e| err!("inverse dynamics: {e}"))?;
    if let (Some(w), None) = (&study.time, &ik_tables) {
        let (a, b) = (w.start.unwrap_or(f64::NEG_INFINITY), w.end.unwrap_or(f64::INFINITY));
        // OpenSim stamps its first frame a few 1e-7 s early: select with half a sample's tolerance
        let keep: Vec<usize> = myodyn_osim::window_frames(&id.time, w.start, w.end, myodyn_osim::half_sample(&id.time)).collect();
        if keep.is_empty() {
            bail!("[time] start = {a}, end = {b}: no frame lies in that window ({} to {} s)", id.time[0], id.time[id.time.len() - 1]);
        }
        let (t0, t1) = (id.time[0], id.time[id.time.len() - 1]);
        let tol = myodyn_osim::half_sample(&id.time);
        if (w.start.is_some() && a < t0 - tol) || (w.end.is_some() && b > t1 + tol) {
            warnings.push(format!("[time] start = {a}, end = {b} reaches beyond the coordinates' {t0} to {t1} s: the analysed window is {} to {} s", id.time[keep[0]], id.time[keep[keep.len() - 1]]));
        }
        crop(&mut id, &keep);
    }
    mark("inverse_dynamics", &mut timings);
    // ID tables (formatted after static optimization, beside its tables).
    let mut id_tables: Vec<(&str, Table)> = Vec::new();
    let mut jm = Table::new("joint_moments", id.time.clone());
    for (l, c) in id.labels.iter().zip(&id.columns) {
        jm.push(l.clone(), c.clone());
    }
    id_tables.push(("joint_moments", jm));
    let mut kin = Table::new("kinematics", id.time.clone());
    for (c, co) in model.coordinates.iter().enumerate() {
        kin.push(co.name.clone(), id.q[c].clone());
        kin.push(format!("{}_u", co.name), id.u[c].clone());
        kin.push(format!("{}_udot", co.name), id.udot[c].clone());
    }
    id_tables.push(("kinematics", kin));
    let mut jr = Table::new("joint_reactions", id.time.clone());
    for (l, c) in id.reaction_labels.iter().zip(&id.reactions) {
        jr.push(l.clone(), c.clone());
    }
    id_tables.push(("joint_reactions", jr));
    if let Some((t, _)) = &ik_tables {
        id_tables.push(("ik", t.clone()));
    }
    // Static optimization (its frames split over two threads inside), then the tables
    // formatted on two threads (ID tables | SO tables).
    let so_result = (|| -> Result<Option<(myodyn_osim::SoResult, Vec<(&str, Table)>)>> {
        let Some(m) = &study.muscles else { return Ok(None) };
        let acts = match &m.actuators {
            Some(p) => ActuatorSet::from_file(p, &model).map_err(|e| err!("{e}"))?,
            None => ActuatorSet::default(),
        };
        let so = StaticOptimization::new(&model, &acts);
        let r = so.run(&id, loads.as_ref(), &SoOptions { exponent: m.exponent, ..Default::default() }).map_err(|e| err!("{e}"))?;
        facts["static_optimization"] = json!({"criterion": "minimise Σ aᵖ (OpenSim StaticOptimization), rigid tendon, active fibre force only",
            "exponent": m.exponent, "actuators": m.actuators.as_ref().map(|p| p.display().to_string()),
            "n_muscles": r.n_muscles, "n_actuators": r.labels.len() - r.n_muscles,
            "frames_solved": id.time.len() - r.failures.len(), "failures": r.failures.iter().map(|(k, m)| json!({"frame": k, "message": m})).collect::<Vec<_>>(),
            "warnings": so.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>()});
        mark("static_optimization_and_joint_reactions", &mut timings);
        let mut mf = Table::new("muscle_forces", r.time.clone());
        let mut ac = Table::new("activations", r.time.clone());
        for (k, l) in r.labels.iter().enumerate() {
            mf.push(l.clone(), r.forces[k].clone());
            ac.push(l.clone(), r.activations[k].clone());
        }
        let mut jrm = Table::new("joint_reactions_muscles", r.time.clone());
        for (l, c) in r.reaction_labels.iter().zip(&r.reactions) {
            jrm.push(l.clone(), c.clone());
        }
        Ok(Some((r, vec![("muscle_forces", mf), ("activations", ac), ("joint_reactions_muscles", jrm)])))
    })()?;
    let analysis_s = t_start.elapsed().as_secs_f64();
    facts["analysis_time_s"] = json!(analysis_s);
    facts["timings_s"] = json!(timings);

    // Outputs, staged then committed together; the tables are formatted and written to the
    // staging folder on two threads (SO tables | ID tables).
    let mut paths = |tables: &[(&str, Table)]| -> Vec<[(PathBuf, PathBuf); 2]> {
        tables.iter().map(|(stem, _)| {
            let (c, s) = (format!("{stem}.csv"), format!("{stem}.sto"));
            [(outset.staged_path(&c), outset.final_path(&c)), (outset.staged_path(&s), outset.final_path(&s))]
        }).collect()
    };
    let id_paths = paths(&id_tables);
    let so_tables: &[(&str, Table)] = so_result.as_ref().map_or(&[], |(_, t)| t.as_slice());
    let so_paths = paths(so_tables);
    let (so_written, id_written) = myodyn_par::join(|| write_tables(so_tables, &so_paths), || write_tables(&id_tables, &id_paths));
    id_written?;
    so_written?;
    if let Some((_, e)) = &ik_tables {
        outset.write_csv("ik_marker_errors.csv", e)?;
    }
    // [output] muscle_analysis: OpenSim MuscleAnalysis-style lengths and moment arms
    if study.output.as_ref().and_then(|o| o.muscle_analysis).unwrap_or(false) {
        let ma = myodyn_osim::MuscleAnalysis::run(&model, &id.time, &id.q, Some(&id.u)).map_err(|e| err!("muscle analysis: {e}"))?;
        let mut lt = Table::new("muscle_tendon_lengths", ma.time.clone());
        for (m, name) in ma.muscles.iter().enumerate() {
            lt.push(name.clone(), ma.length[m].clone());
        }
        outset.write_csv("muscle_tendon_lengths.csv", &lt)?;
        let mut text = String::from("time,muscle,coordinate,moment_arm\n");
        let mut buf = zmij::Buffer::new();
        for (m, c) in ma.spanned(1e-9) {
            for (k, &t) in ma.time.iter().enumerate() {
                text.push_str(buf.format(t));
                text.push(',');
                text.push_str(&ma.muscles[m]);
                text.push(',');
                text.push_str(&ma.coordinates[c]);
                text.push(',');
                text.push_str(buf.format(ma.moment_arm[m][c][k]));
                text.push('\n');
            }
        }
        outset.write_text("moment_arms.csv", &text)?;
        facts["muscle_analysis"] = json!({"muscle_tendon_lengths": "m, per muscle (path with wrapping, as OpenSim's MuscleAnalysis)",
            "moment_arms": "m, long format time,muscle,coordinate,moment_arm; pairs whose moment arm exceeds 1e-9 m somewhere; OpenSim's computeMomentArm convention (−∂L/∂q at its tangent points)"});
    }
    let so_failures = so_result.as_ref().map(|(r, _)| r.failures.clone()).unwrap_or_default();
    let jm = &id_tables[0].1;
    let mut peaks = serde_json::Map::new();
    for (n, v) in jm.columns.iter() {
        let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        peaks.insert(n.clone(), json!({"min": lo, "max": hi}));
    }
    let obj = facts.as_object_mut().expect("object");
    obj.insert("myodyn_version".into(), json!(env!("CARGO_PKG_VERSION")));
    obj.insert("frames".into(), json!(id.time.len()));
    obj.insert("time_range_s".into(), json!([id.time[0], id.time[id.time.len() - 1]]));
    obj.insert("peaks".into(), json!(peaks));
    obj.insert("conventions".into(), json!({
        "joint_moments": "OpenSim ID: generalized force of each coordinate, <coord>_moment N·m, <coord>_force N",
        "kinematics": "<coord> rad|m, <coord>_u rad/s|m/s, <coord>_udot rad/s²|m/s² (processed values used by ID)",
        "joint_reactions": "OpenSim JointReaction: wrench the parent exerts on the child body at the child joint frame origin, expressed in ground; fx fy fz N, mx my mz N·m; joint_reactions.csv without muscles (includes the joint's generalized force), joint_reactions_muscles.csv with the static-optimization forces",
        "muscle_forces": "N along the tendon (activation × rigid-tendon active capacity); actuators control × optimal_force (N or N·m)",
    }));
    let mut files: Vec<serde_json::Value> = outset.files().iter().map(|f| json!(f)).collect();
    files.push(json!("summary.json"));
    obj.insert("files".into(), json!(files));
    outset.write_json("summary.json", &facts)?;
    let files = outset.files().iter().map(|f| outset.final_path(f)).collect();
    // the staged CSVs' tables, for the report's plots (zmij's shortest form reads back exactly)
    let so_tables = so_result.map(|(_, t)| t).unwrap_or_default();
    for (stem, t) in id_tables.into_iter().chain(so_tables) {
        outset.keep_table(&format!("{stem}.csv"), t);
    }
    let (mass, model_mass) = match study.subject.mass_kg {
        Some(m) => (m, None),
        None => {
            let osim = study.model.osim.as_ref().map(|p| p.display().to_string()).unwrap_or_default();
            let source = if study.scale.is_some() {
                format!("{osim} scaled by [scale]: the sum of the scaled model's body masses")
            } else {
                format!("{osim}: the sum of the model's body masses")
            };
            (model.total_mass(), Some((model.total_mass(), source)))
        }
    };
    let (gait, stick) = gait_trial(study, &model, &id, mass, grf_table.as_ref(), &mut warnings)?;
    Ok(OsimRun { model: model.name.clone(), frames: id.time.len(), files, so_failures, warnings, model_warnings: model.warnings.iter().map(|w| format!("model: {w}")).collect(), analysis_s, total_s: t_start.elapsed().as_secs_f64(), gait, stick, model_mass })
}

/// `(model, ID result, body mass) => (GaitTrial, stick figure of the joint centres)`.
///
/// Clinical quantities from the coordinates of OpenSim's gait models (gait2392, gait10dof18musc,
/// Rajagopal): `hip_flexion_<r|l>` (flexion +), `knee_angle_<r|l>` (its flexion sign from its
/// range: a knee flexes far one way and hyperextends little the other), `ankle_angle_<r|l>`
/// (dorsiflexion +). Moments: the ID generalized force turned into extensor / plantarflexor
/// positive per kg; powers M·q̇ per kg. Plate force per foot: the ExternalLoads force applied
/// to a body named `…_r` / `…_l`, its ground-Y (vertical) component.
fn gait_trial(study: &Study, model: &myodyn_osim::OsimModel, id: &myodyn_osim::IdResult, mass: f64, grf_table: Option<&myodyn_mocap::sto::Storage>, warnings: &mut Vec<String>) -> Result<(Option<crate::gait_stage::GaitTrial>, Option<myodyn_report::html::StickFigure>)> {
    use crate::gait_stage::{FootPlate, GaitTrial, SideQuantities};
    use myodyn_gait::Side;
    let n = id.time.len();
    let deg = 180.0 / std::f64::consts::PI;
    let mut quantities = Vec::new();
    let side_of = |name: &str| -> Option<Side> {
        if name.ends_with("_r") {
            Some(Side::Right)
        } else if name.ends_with("_l") {
            Some(Side::Left)
        } else {
            None
        }
    };
    for (side, suf) in [(Side::Left, "l"), (Side::Right, "r")] {
        let mut cols: Vec<(String, Vec<f64>, bool)> = Vec::new();
        for (joint, coord) in [("hip", format!("hip_flexion_{suf}")), ("knee", format!("knee_angle_{suf}")), ("ankle", format!("ankle_angle_{suf}"))] {
            let Some(c) = model.coordinate_index(&coord) else { continue };
            let co = &model.coordinates[c];
            // flexion (dorsiflexion) sign of the coordinate
            let sign = if joint == "knee" && co.range[1].abs() < co.range[0].abs() { -1.0 } else { 1.0 };
            let (angle, moment, power) = match joint {
                "hip" => ("hip_flexion_deg", "hip_extension_moment_nm_per_kg", "hip_power_w_per_kg"),
                "knee" => ("knee_flexion_deg", "knee_extension_moment_nm_per_kg", "knee_power_w_per_kg"),
                _ => ("ankle_dorsiflexion_deg", "ankle_plantarflexion_moment_nm_per_kg", "ankle_power_w_per_kg"),
            };
            cols.push((angle.into(), id.q[c].iter().map(|q| sign * q * deg).collect(), false));
            if let Some(m) = id.column(&format!("{coord}_moment")) {
                // extensor / plantarflexor = against flexion / dorsiflexion
                cols.push((moment.into(), m.iter().map(|m| -sign * m / mass).collect(), true));
                cols.push((power.into(), m.iter().zip(&id.u[c]).map(|(m, u)| m * u / mass).collect(), true));
            }
        }
        if !cols.is_empty() {
            quantities.push(SideQuantities { side, columns: cols });
        }
    }
    // joint centres over time (ground: X forward, Y up, Z right)
    let mut dy = myodyn_osim::dynamics::Dynamics::new(model);
    let nc = model.coordinates.len();
    let nj = model.joints.len();
    let mut points: Vec<Vec<[f64; 3]>> = vec![Vec::with_capacity(n); nj];
    let zero = vec![0.0; nc];
    let mut q = vec![0.0; nc];
    for f in 0..n {
        for (c, qc) in q.iter_mut().enumerate() {
            *qc = id.q[c][f];
        }
        dy.kinematics(&q, &zero, &zero);
        for (j, p) in points.iter_mut().enumerate() {
            let o = dy.joints[j].origin;
            p.push([o[0], o[1], o[2]]);
        }
    }
    let mut inboard = vec![usize::MAX; model.bodies.len()];
    for (j, jt) in model.joints.iter().enumerate() {
        inboard[jt.child_body] = j;
    }
    let segments: Vec<(usize, usize)> = model.joints.iter().enumerate().filter(|(_, jt)| jt.parent_body != 0 && inboard[jt.parent_body] != usize::MAX).map(|(j, jt)| (inboard[jt.parent_body], j)).collect();
    // plate force per foot, and the GRF vectors for the figure
    let mut plates = Vec::new();
    let mut grf: Vec<Vec<myodyn_report::html::GrfVector>> = vec![Vec::new(); n];
    if let Some(f) = &study.forces {
        if let Some(xml) = &f.loads {
            let el = myodyn_mocap::external_loads::read(xml).map_err(|e| err!("{e}"))?;
            // `[forces] file` as the run read it (read again only if it was not kept)
            let read;
            let data = match grf_table {
                Some(d) => d,
                None => {
                    read = myodyn_mocap::sto::read(&f.file)?;
                    &read
                }
            };
            let cols = el.resolve(data).map_err(|e| err!("{e}"))?;
            for (ef, fc) in el.forces.iter().zip(&cols) {
                if ef.is_disabled {
                    continue;
                }
                let fz: Vec<f64> = data.columns[fc.force[1]].clone();
                if let Some(side) = side_of(&ef.applied_to_body) {
                    plates.push(FootPlate { side, time: data.time.clone(), fz: fz.clone() });
                }
                if let Some(pc) = fc.point {
                    for (fr, &t) in id.time.iter().enumerate() {
                        let at = |k: usize| myodyn_gait::cycles::interp(&data.time, &data.columns[k], t);
                        let force = [at(fc.force[0]), at(fc.force[1]), at(fc.force[2])];
                        if force[1] > study.threshold_n() {
                            grf[fr].push(myodyn_report::html::GrfVector { cop: [at(pc[0]), at(pc[1]), at(pc[2])], force });
                        }
                    }
                }
            }
        }
    }
    // heels: the calcaneus joint centre of each side
    let mut heels = Vec::new();
    for (j, jt) in model.joints.iter().enumerate() {
        let b = &model.bodies[jt.child_body].name;
        if b.starts_with("calcn") {
            if let Some(s) = side_of(b) {
                heels.push((s, points[j].clone()));
            }
        }
    }
    let stick = myodyn_report::html::StickFigure { time: id.time.clone(), labels: model.joints.iter().map(|j| j.name.clone()).collect(), points, segments, grf, dims: 3 };
    if quantities.is_empty() {
        warnings.push(format!("gait cycles: the model has no hip_flexion_r/l, knee_angle_r/l or ankle_angle_r/l coordinate: no clinical quantities over the gait cycle ({})", study.model.osim.as_ref().map(|p| p.display().to_string()).unwrap_or_default()));
        return Ok((None, Some(stick)));
    }
    let sides: Vec<Side> = quantities.iter().map(|q| q.side).collect();
    Ok((Some(GaitTrial { time: id.time.clone(), sides, quantities, c3d_events: None, plates, reaction_applied: true, angle_note: None, threshold_n: study.threshold_n(), kinematics: None, heels }), Some(stick)))
}
