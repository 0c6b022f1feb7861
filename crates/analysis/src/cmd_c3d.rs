//! `myodyn c3d FILE [--json]`, `myodyn convert FILE.c3d --trc OUT.trc --mot OUT.mot` and
//! `myodyn convert FILE.c3d --opensim DIR`.
//!
//! Axes: `--trc`/`--mot` write in the **lab axes of the C3D file** (no rotation; per plate).
//! C3D labs are usually Z-up while OpenSim models are Y-up: `--opensim DIR`
//! ([`convert_opensim`]) resolves the lab frame from the data (myodyn-lab), rotates markers and
//! per-foot reactions into OpenSim's axes (X progression, Y up, Z right) and writes a TRC, a
//! per-foot GRF .mot and an ExternalLoads .xml that OpenSim's ID tool takes as they are.
//! `c3d_info` prints the file's axes-related facts (plate corners).

use crate::{Context, Result};
use myodyn_mocap::c3d::{self, platform::PlatformOptions, C3d, EventSource};
use myodyn_mocap::{sto, trc, Storage};
use serde_json::json;
use std::fmt::Write as _;
use std::path::Path;

/// Describes what a C3D file holds: frames, rates, points, analog channels, force platforms
/// (type, corners in the file's units, channels), events and the reader's warnings; as a
/// human-readable text or (with `json`) a JSON document.
pub fn c3d_info(path: &Path, json: bool) -> Result<String> {
    let c = c3d::read(path)?;
    let platforms = c.force_platforms();
    let unit_scale = c.length_scale().ok();
    if json {
        let pf = match &platforms {
            Ok(p) => json!(p
                .iter()
                .map(|p| {
                    let k = unit_scale.unwrap_or(1.0);
                    json!({
                        "index": p.index + 1,
                        "type": p.kind.number(),
                        "channels": p.channels.iter().map(|&i| json!({"index": i + 1, "label": c.analog.labels[i]})).collect::<Vec<_>>(),
                        "corners": p.corners.iter().map(|v| v.map(|x| x / k)).collect::<Vec<_>>(),
                        "origin": p.origin.map(|x| x / k),
                        "units": c.point_units,
                    })
                })
                .collect::<Vec<_>>()),
            Err(e) => json!({"error": e.to_string()}),
        };
        let v = json!({
            "file": path.display().to_string(),
            "processor": c.processor.name(),
            "storage": format!("{:?}", c.storage).to_lowercase(),
            "frames": {"first": c.first_frame, "count": c.n_frames, "rate_hz": c.point_rate_hz},
            "points": {"count": c.points.len(), "units": c.point_units, "scale": c.point_scale, "labels": c.point_labels},
            "analog": {
                "channels": c.analog.labels.len(),
                "rate_hz": c.analog.rate_hz,
                "samples_per_frame": c.analog.samples_per_frame,
                "labels": c.analog.labels,
                "units": c.analog.units,
                "format": if c.analog.unsigned { "unsigned" } else { "signed" },
            },
            "force_platforms": pf,
            "events": c.events.iter().map(|e| json!({
                "name": e.name(), "label": e.label, "context": e.context, "time_s": e.time_s,
                "source": match e.source { EventSource::EventGroup => "EVENT", EventSource::Header => "header" },
            })).collect::<Vec<_>>(),
            "warnings": c.warnings,
        });
        return Ok(serde_json::to_string_pretty(&v)? + "\n");
    }
    let mut s = String::new();
    writeln!(s, "{}", path.display())?;
    writeln!(s, "  processor      {} ({:?} storage)", c.processor.name(), c.storage)?;
    let last = c.first_frame + c.n_frames.saturating_sub(1);
    writeln!(s, "  frames         {} ({}..{}) at {} Hz = {:.4} s", c.n_frames, c.first_frame, last, c.point_rate_hz, c.n_frames as f64 / c.point_rate_hz)?;
    writeln!(s, "  points         {} in {} (scale {})", c.points.len(), c.point_units, c.point_scale)?;
    if !c.point_labels.is_empty() {
        writeln!(s, "                 {}", c.point_labels.join(" "))?;
    }
    writeln!(s, "  analog         {} channels at {} Hz ({} per frame, {})", c.analog.labels.len(), c.analog.rate_hz, c.analog.samples_per_frame, if c.analog.unsigned { "unsigned" } else { "signed" })?;
    for (i, l) in c.analog.labels.iter().enumerate() {
        writeln!(s, "    {:>3} {:<16} {}", i + 1, l, c.analog.units.get(i).map(String::as_str).unwrap_or(""))?;
    }
    match &platforms {
        Ok(p) if p.is_empty() => writeln!(s, "  force plates   none")?,
        Ok(p) => {
            writeln!(s, "  force plates   {}", p.len())?;
            let k = unit_scale.unwrap_or(1.0);
            for pf in p {
                let ch: Vec<String> = pf.channels.iter().map(|&i| c.analog.labels[i].clone()).collect();
                writeln!(s, "    {} type {}  channels {}", pf.index + 1, pf.kind.number(), ch.join(","))?;
                for (j, cr) in pf.corners.iter().enumerate() {
                    writeln!(s, "      corner {}  {:>10.2} {:>10.2} {:>10.2} {}", j + 1, cr[0] / k, cr[1] / k, cr[2] / k, c.point_units)?;
                }
                writeln!(s, "      origin    {:>10.2} {:>10.2} {:>10.2} {}", pf.origin[0] / k, pf.origin[1] / k, pf.origin[2] / k, c.point_units)?;
            }
        }
        Err(e) => writeln!(s, "  force plates   cannot be read: {e}")?,
    }
    if c.events.is_empty() {
        writeln!(s, "  events         none")?;
    } else {
        writeln!(s, "  events         {}", c.events.len())?;
        for e in &c.events {
            writeln!(s, "    {:>9.4} s  {:<16} {}", e.time_s, e.name(), if e.label.is_empty() { "" } else { &e.context })?;
        }
    }
    for w in &c.warnings {
        writeln!(s, "  warning: {w}")?;
    }
    Ok(s)
}

/// Ground reactions of every plate as an OpenSim GRF storage at the analog rate.
///
/// Columns per plate: `ground_force_vx/vy/vz` (N, force on the subject, lab axes),
/// `ground_force_px/py/pz` (m, centre of pressure), `ground_torque_x/y/z` (N·m, free moment
/// about the CoP), prefixed `1_`, `2_`, ... for the second, third, ... plate, as in
/// OpenSim's examples. Where |Fz| (plate normal) is below `threshold_n` the CoP is undefined:
/// the plate's force and torque are written as 0 and the point as the plate's centre, so no
/// load is applied (a zero force has no moment about any point); the count is reported.
pub fn grf_storage(c: &C3d, threshold_n: f64) -> Result<(Storage, Vec<usize>)> {
    let pfs = c.force_platforms()?;
    if pfs.is_empty() {
        bail!("{}: the file has no force platform", c.source.display());
    }
    let opts = PlatformOptions { threshold_n, offset_window_s: None };
    let mut labels = Vec::new();
    let mut columns: Vec<Vec<f64>> = Vec::new();
    let mut time = Vec::new();
    let mut zeroed = Vec::new();
    for pf in &pfs {
        let d = pf.data(c, &opts)?;
        time = d.time.clone();
        let pre = if pf.index == 0 { String::new() } else { format!("{}_", pf.index) };
        for n in ["ground_force_vx", "ground_force_vy", "ground_force_vz", "ground_force_px", "ground_force_py", "ground_force_pz", "ground_torque_x", "ground_torque_y", "ground_torque_z"] {
            labels.push(format!("{pre}{n}"));
        }
        let mut cols: Vec<Vec<f64>> = (0..9).map(|_| Vec::with_capacity(d.time.len())).collect();
        for i in 0..d.time.len() {
            let defined = !d.cop[i][0].is_nan();
            let (f, p, t) = if defined { (d.force[i], d.cop[i], d.free_moment[i]) } else { ([0.0; 3], pf.centre, [0.0; 3]) };
            for k in 0..3 {
                cols[k].push(f[k]);
                cols[3 + k].push(p[k]);
                cols[6 + k].push(t[k]);
            }
        }
        zeroed.push(d.n_cop_undefined);
        columns.extend(cols);
    }
    let name = format!("{}_grf", c.source.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default());
    Ok((
        Storage {
            source: c.source.clone(),
            name,
            in_degrees: Some(false),
            header: vec![("version".into(), "1".into())],
            labels,
            time,
            columns,
        },
        zeroed,
    ))
}

/// Converts a C3D file: markers to TRC (mm) and ground reactions to an OpenSim GRF `.mot`
/// (see [`grf_storage`]); returns a short report of what was written.
pub fn convert(c3d_path: &Path, trc_out: Option<&Path>, mot_out: Option<&Path>, threshold_n: f64) -> Result<String> {
    if !(trc_out.is_some() || mot_out.is_some()) {
        bail!("nothing to do: give --trc and/or --mot");
    }
    if !(threshold_n.is_finite() && threshold_n >= 0.0) {
        bail!("the CoP threshold must be a non-negative number of newtons, got {threshold_n}");
    }
    let c = c3d::read(c3d_path)?;
    // everything that can fail is computed before anything is written
    let grf = match mot_out {
        Some(_) => {
            let pfs = c.force_platforms()?;
            if pfs.is_empty() {
                bail!("{}: the file has no force platforms (no FORCE_PLATFORM group, or FORCE_PLATFORM:USED = 0), so there is no ground reaction to write: drop --mot{}", c3d_path.display(), if trc_out.is_some() { " (nothing was written)" } else { "" });
            }
            let opts = PlatformOptions { threshold_n, offset_window_s: None };
            let mut plate_warnings = Vec::new();
            for pf in &pfs {
                plate_warnings.extend(pf.data(&c, &opts)?.warnings);
            }
            let (s, zeroed) = grf_storage(&c, threshold_n)?;
            Some((s, zeroed, plate_warnings))
        }
        None => None,
    };
    // markers only: the model outputs a C3D may hold as points (Plug-in Gait's angles,
    // moments, powers in POINT:ANGLES, …) are not positions
    let markers = match trc_out {
        Some(_) => Some(c.to_marker_set_markers_only()?),
        None => None,
    };
    let mut report = String::new();
    for w in c.warnings.iter().cloned().chain(c.zero_filled_warning().filter(|_| trc_out.is_some())) {
        writeln!(report, "warning: {w}")?;
    }
    if let (Some(out), Some((m, n_out))) = (trc_out, markers) {
        trc::write(out, &m, "mm").with_context(|| format!("writing {}", out.display()))?;
        let missing: usize = m.missing_counts().iter().sum();
        writeln!(report, "wrote {}: {} markers x {} frames at {} Hz (mm), {} missing samples{}", out.display(), m.labels.len(), m.n_frames(), m.rate_hz, missing,
            if n_out > 0 { format!("; {n_out} model outputs (POINT:ANGLES, FORCES, MOMENTS, POWERS, …) left out") } else { String::new() })?;
    }
    if let (Some(out), Some((s, zeroed, plate_warnings))) = (mot_out, grf) {
        for w in &plate_warnings {
            writeln!(report, "warning: {w}")?;
        }
        sto::write(out, &s).with_context(|| format!("writing {}", out.display()))?;
        writeln!(report, "wrote {}: {} plates x {} rows at {} Hz; rows with |Fz| < {threshold_n} N (no CoP, load written as 0) per plate: {:?}", out.display(), zeroed.len(), s.n_rows(), c.analog.rate_hz, zeroed)?;
    }
    Ok(report)
}

/// Options of [`convert_opensim`].
#[derive(Debug, Clone, PartialEq)]
pub struct OpenSimOptions {
    /// Vertical force (N) below which a plate's centre of pressure is undefined.
    pub threshold_n: f64,
    /// Lab vertical: `None` = from the data, else an [`AxisSpec::parse`] text (`+z`, `auto`, ...).
    pub vertical: Option<String>,
    /// Lab direction of progression, as `vertical`.
    pub forward: Option<String>,
    /// Body the right foot's ExternalForce is applied to.
    pub right_body: String,
    /// Body the left foot's ExternalForce is applied to.
    pub left_body: String,
}

impl Default for OpenSimOptions {
    fn default() -> Self {
        OpenSimOptions { threshold_n: 20.0, vertical: None, forward: None, right_body: "calcn_r".into(), left_body: "calcn_l".into() }
    }
}

/// What [`convert_opensim`] did.
#[derive(Debug, Clone)]
pub struct OpenSimConversion {
    /// Short human-readable report (files, frame, contacts, warnings).
    pub report: String,
    /// The files written (final paths).
    pub files: Vec<std::path::PathBuf>,
    /// The summary written as `summary.json`, plus (key `feet`) each foot's reaction as written
    /// to the .mot (OpenSim axes, full precision; CoP `null` where undefined in myodyn).
    pub summary: serde_json::Value,
    /// Lab → OpenSim rotation (rows: OpenSim X, Y, Z in lab components).
    pub rotation: [[f64; 3]; 3],
}

/// The .mot column names of one foot (`r` or `l`), in file order.
pub fn opensim_foot_columns(side: &str) -> [String; 9] {
    ["vx", "vy", "vz", "px", "py", "pz"].map(|c| format!("ground_force_{side}_{c}")).into_iter().chain(["x", "y", "z"].map(|c| format!("ground_torque_{side}_{c}"))).collect::<Vec<_>>().try_into().expect("9 names")
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// `(trial name, mot file name, bodies) => (OpenSim ExternalLoads XML)` with ExternalForces
/// `right` and `left` reading the columns of [`opensim_foot_columns`]; the data source name is
/// the .mot's name line (`<trial>_grf`), which is what OpenSim names the storage it reads.
fn external_loads_xml(trial: &str, mot_name: &str, right_body: &str, left_body: &str) -> String {
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<OpenSimDocument Version=\"40000\">\n");
    s += &format!("\t<ExternalLoads name=\"{}\">\n\t\t<objects>\n", xml_escape(trial));
    for (name, side, body) in [("right", "r", right_body), ("left", "l", left_body)] {
        s += &format!(
            "\t\t\t<ExternalForce name=\"{name}\">\n\t\t\t\t<applied_to_body>{}</applied_to_body>\n\t\t\t\t<force_expressed_in_body>ground</force_expressed_in_body>\n\t\t\t\t<point_expressed_in_body>ground</point_expressed_in_body>\n\t\t\t\t<force_identifier>ground_force_{side}_v</force_identifier>\n\t\t\t\t<point_identifier>ground_force_{side}_p</point_identifier>\n\t\t\t\t<torque_identifier>ground_torque_{side}_</torque_identifier>\n\t\t\t\t<data_source_name>{}</data_source_name>\n\t\t\t</ExternalForce>\n",
            xml_escape(body),
            xml_escape(&format!("{trial}_grf"))
        );
    }
    s += &format!("\t\t</objects>\n\t\t<groups />\n\t\t<datafile>{}</datafile>\n\t</ExternalLoads>\n</OpenSimDocument>\n", xml_escape(mot_name));
    s
}

/// Converts a C3D trial into OpenSim-ready files in `dir`, all written or none:
/// `<trial>.trc` (markers, mm), `<trial>_grf.mot` (per-foot ground reactions) and
/// `<trial>_grf.xml` (ExternalLoads: `right` on `opts.right_body`, `left` on `opts.left_body`),
/// plus `summary.json` (the frame, the contacts, the warnings and the file list, so that a
/// re-run into the same folder replaces its own files).
///
/// Stages:
/// 1. `(C3D) => (markers m, plates in lab axes)`;
/// 2. `(markers, plates, --vertical/--forward) => (lab frame)`, rotation R lab → OpenSim
///    (X progression, Y up, Z right = X × Y, det R = +1), one rotation for the whole trial;
/// 3. `(markers, plates, frame, events) => (per-foot reaction: force on the subject, CoP, free
///    moment, lab axes, analog rate)`;
/// 4. `(R, markers, reactions) => (TRC, .mot, .xml)` staged, then renamed into `dir`.
///
/// Columns of the .mot: `ground_force_r_vx/vy/vz` (N), `ground_force_r_px/py/pz` (m),
/// `ground_torque_r_x/y/z` (N·m), then the same with `_l_`. Where a foot has no defined centre
/// of pressure (out of contact, or a plate below `threshold_n`) force, point and torque are
/// written as 0, as in OpenSim's own example files; a zero force applies no load anywhere.
/// A file without force plates gives the TRC only, with a warning that there are no forces.
pub fn convert_opensim(c3d_path: &Path, dir: &Path, opts: &OpenSimOptions) -> Result<OpenSimConversion> {
    use myodyn_lab::feet::{assign_plates, FeetOptions, FootReaction};
    use myodyn_lab::frame::{resolve_lab_frame, AxisSpec, FrameOptions};
    use myodyn_lab::plates::plates_from_c3d;
    use myodyn_lab::presets::{best_preset, FootMarkers, Side};
    if !(opts.threshold_n.is_finite() && opts.threshold_n >= 0.0) {
        bail!("the CoP threshold must be a non-negative number of newtons, got {}", opts.threshold_n);
    }
    for (flag, b) in [("--right-body", &opts.right_body), ("--left-body", &opts.left_body)] {
        if b.trim().is_empty() || b.contains(['<', '>', '&', '"', ' ', '\t', '\n']) {
            bail!(Input, "{flag} \"{b}\": expected the name of a body of the OpenSim model (no blanks or XML characters)");
        }
    }
    let spec = |s: &Option<String>, flag: &str| -> Result<AxisSpec> {
        match s {
            None => Ok(AxisSpec::Auto),
            Some(v) => AxisSpec::parse(v).map_err(|e| err!(Input, "{flag} {v}: {e}")),
        }
    };
    let fopts = FrameOptions { vertical: spec(&opts.vertical, "--vertical")?, forward: spec(&opts.forward, "--forward")?, ..FrameOptions::default() };
    let trial = c3d_path.file_stem().map(|s| s.to_string_lossy().into_owned()).filter(|s| !s.is_empty()).ok_or_else(|| err!(Input, "{}: no file name to name the outputs after", c3d_path.display()))?;
    // (C3D) => (markers, plates)
    let c = c3d::read(c3d_path)?;
    let (mut markers, n_outputs) = c.to_marker_set_markers_only()?;
    let plates = plates_from_c3d(&c, &PlatformOptions { threshold_n: opts.threshold_n, offset_window_s: None }).map_err(|e| err!(Input, "{e}"))?;
    let preset = best_preset(&markers.labels);
    // (markers, plates) => (lab frame)
    let frame = resolve_lab_frame(&markers, &plates, preset, &fopts).map_err(|e| err!(Check, "{e}"))?;
    let mut warnings: Vec<String> = c.warnings.clone();
    warnings.extend(c.zero_filled_warning());
    warnings.extend(plates.iter().flat_map(|p| p.data.warnings.iter().cloned()));
    warnings.extend(frame.warnings.iter().map(|w| w.to_string()));
    // (markers, plates, frame, events) => (per-foot reactions)
    let feet = if plates.is_empty() {
        warnings.push(format!("{}: the file has no force platforms: no forces; only the markers ({trial}.trc) are written", c3d_path.display()));
        None
    } else {
        let Some(p) = preset else {
            bail!(Input, "{}: no marker-set preset (Plug-in Gait, Helen Hayes, CGM) fits the marker labels, so the plates cannot be assigned to the feet (needs heel/toe/ankle markers of each foot)", c3d_path.display());
        };
        let foot = |s: Side| -> FootMarkers { p.foot_markers(s, &markers.labels) };
        let r = assign_plates(&markers, &plates, &frame, &foot(Side::Left), &foot(Side::Right), &c.events, &FeetOptions::default()).map_err(|e| err!(Check, "{e}"))?;
        warnings.extend(r.warnings.iter().map(|w| w.to_string()));
        Some(r)
    };
    // (R, markers) => (markers in OpenSim axes)
    frame.rotate_markers(&mut markers);
    let mut summary = json!({
        "file": c3d_path.display().to_string(),
        "axes": "OpenSim: X progression, Y up, Z right (X x Y); lab vectors v map to R v",
        "rotation_lab_to_opensim": frame.rotation,
        "lab_frame": frame.describe(),
        "marker_preset": preset.map(|p| p.name),
        "threshold_n": opts.threshold_n,
        "model_outputs_left_out": n_outputs,
    });
    let mut report = String::new();
    let mut out = myodyn_report::OutputSet::new(dir)?;
    let trc_name = format!("{trial}.trc");
    let trc_path = out.staged_path(&trc_name);
    trc::write(&trc_path, &markers, "mm").with_context(|| format!("writing {}", out.final_path(&trc_name).display()))?;
    let missing: usize = markers.missing_counts().iter().sum();
    writeln!(report, "{}: {} markers x {} frames at {} Hz (mm), {} missing samples", out.final_path(&trc_name).display(), markers.labels.len(), markers.n_frames(), markers.rate_hz, missing)?;
    let mut feet_json = json!(null);
    if let Some(feet) = &feet {
        // (R, reactions) => (per-foot columns, OpenSim axes)
        let mut labels = Vec::new();
        let mut columns: Vec<Vec<f64>> = Vec::new();
        let mut fj = serde_json::Map::new();
        let time = feet.right.time.clone();
        let mut contacts_json = Vec::new();
        for (name, side, r0) in [("right", "r", &feet.right), ("left", "l", &feet.left)] {
            let mut r: FootReaction = r0.clone();
            r.rotate(&frame);
            if r.time != time {
                bail!(Check, "{}: the feet's reactions have different sample times", c3d_path.display());
            }
            let n = r.time.len();
            let mut cols: Vec<Vec<f64>> = (0..9).map(|_| Vec::with_capacity(n)).collect();
            let (mut loaded, mut undefined) = (0usize, 0usize);
            for k in 0..n {
                let defined = r.cop[k].iter().all(|v| v.is_finite());
                if r.contact[k] && !defined {
                    undefined += 1;
                }
                let (f, p, t) = if defined { (r.force[k], r.cop[k], r.free_moment[k]) } else { ([0.0; 3], [0.0; 3], [0.0; 3]) };
                if defined && r.contact[k] {
                    loaded += 1;
                }
                for j in 0..3 {
                    cols[j].push(f[j]);
                    cols[3 + j].push(p[j]);
                    cols[6 + j].push(t[j]);
                }
            }
            if undefined > 0 {
                warnings.push(format!("{}: {undefined} analog samples of the {name} foot's contact have no defined centre of pressure (vertical force below {} N): their load is written as 0", c3d_path.display(), opts.threshold_n));
            }
            let mut plates_used: Vec<usize> = feet.contacts.iter().filter(|ct| ct.used() && format!("{:?}", ct.side).to_lowercase() == name).map(|ct| ct.plate).collect();
            plates_used.sort_unstable();
            plates_used.dedup();
            contacts_json.push(json!({"foot": name, "plates": plates_used, "loaded_samples": loaded}));
            writeln!(report, "  {name} foot: plates {plates_used:?}, {loaded} loaded samples; applied to {}", if side == "r" { &opts.right_body } else { &opts.left_body })?;
            fj.insert(name.into(), json!({"force": cols[0..3].to_vec(), "point": cols[3..6].to_vec(), "torque": cols[6..9].to_vec()}));
            labels.extend(opensim_foot_columns(side));
            columns.extend(cols);
        }
        fj.insert("time".into(), json!(time));
        feet_json = serde_json::Value::Object(fj);
        summary["feet_contacts"] = json!(contacts_json);
        summary["contacts"] = json!(feet.contacts.iter().map(|ct| json!({
            "plate": ct.plate, "start_s": ct.start_s, "end_s": ct.end_s, "side": format!("{:?}", ct.side).to_lowercase(), "used": ct.used(), "confidence": ct.confidence,
        })).collect::<Vec<_>>());
        let mot_name = format!("{trial}_grf.mot");
        let xml_name = format!("{trial}_grf.xml");
        let st = Storage { source: c3d_path.to_path_buf(), name: format!("{trial}_grf"), in_degrees: Some(false), header: vec![("version".into(), "1".into())], labels, time, columns };
        let mot_path = out.staged_path(&mot_name);
        sto::write(&mot_path, &st).with_context(|| format!("writing {}", out.final_path(&mot_name).display()))?;
        out.write_text(&xml_name, &external_loads_xml(&trial, &mot_name, &opts.right_body, &opts.left_body))?;
        writeln!(report, "{}: {} rows at {} Hz (N, m, N·m; OpenSim axes)", out.final_path(&mot_name).display(), st.n_rows(), feet.right.rate_hz)?;
        writeln!(report, "{}: ExternalLoads right -> {}, left -> {}", out.final_path(&xml_name).display(), opts.right_body, opts.left_body)?;
    }
    summary["warnings"] = json!(warnings);
    let mut files: Vec<String> = out.files().to_vec();
    files.push("summary.json".into());
    summary["files"] = json!(files);
    out.write_json("summary.json", &summary)?;
    let written = out.commit()?;
    let mut text = format!("{}: lab frame {}\n", c3d_path.display(), frame.describe());
    text += &report;
    for w in &warnings {
        writeln!(text, "warning: {w}")?;
    }
    summary["feet"] = feet_json;
    Ok(OpenSimConversion { report: text, files: written, summary, rotation: frame.rotation })
}
