//! `myodyn._myodyn`: the compiled half of the `myodyn` Python package (PyO3, abi3).
//!
//! Every entry point converts its Python arguments into plain Rust values while holding the
//! GIL, releases the GIL for the work (`py.allow_threads`), catches any panic at the boundary
//! (`catch_unwind`: a panic becomes `MyodynError`, never a Python `PanicException`), and
//! converts the result back into Python objects (numpy arrays, dicts, lists).
//!
//! The public API (names, defaults, docstrings) is in `myodyn/__init__.py`; this module is
//! private.

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::exceptions::{PyException, PyUserWarning};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList, PyTuple};
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};

pyo3::create_exception!(myodyn, MyodynError, PyException, "An error of myodyn: the message names the file, line or frame, the marker or column, and what was expected.");
pyo3::create_exception!(
    myodyn,
    MyodynWarning,
    PyUserWarning,
    "A warning of a myodyn run (also in summary.json → warnings)."
);

/// `(work) => (its result, or its error / panic as a message)`, with the GIL released.
fn guarded<T: Send>(
    py: Python<'_>,
    work: impl FnOnce() -> Result<T, String> + Send,
) -> PyResult<T> {
    let r = py.allow_threads(|| std::panic::catch_unwind(AssertUnwindSafe(work)));
    match r {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(msg)) => Err(MyodynError::new_err(msg)),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(MyodynError::new_err(format!(
                "internal error in myodyn (a bug; please report it with the input): {what}"
            )))
        }
    }
}

// ---------------------------------------------------------------------------------------------
// read_c3d

/// `(ezc3d-style parameter value) => (Python object)`: numbers as lists (or a scalar when the
/// parameter has no dimensions), characters as a list of strings.
fn param_value<'py>(
    py: Python<'py>,
    p: &myodyn_mocap::c3d::Parameter,
) -> PyResult<Bound<'py, PyAny>> {
    use myodyn_mocap::c3d::ParamData;
    Ok(match &p.data {
        ParamData::Char(_) => PyList::new(py, p.as_strings())?.into_any(),
        ParamData::Byte(v) => num_list(
            py,
            &v.iter().map(|&x| x as f64).collect::<Vec<_>>(),
            &p.dims,
            true,
        )?,
        ParamData::Int(v) => num_list(
            py,
            &v.iter().map(|&x| x as f64).collect::<Vec<_>>(),
            &p.dims,
            true,
        )?,
        ParamData::Float(v) => num_list(py, v, &p.dims, false)?,
    })
}

fn num_list<'py>(
    py: Python<'py>,
    v: &[f64],
    dims: &[usize],
    int: bool,
) -> PyResult<Bound<'py, PyAny>> {
    if dims.is_empty() && v.len() == 1 {
        return Ok(if int {
            (v[0] as i64).into_pyobject(py)?.into_any()
        } else {
            v[0].into_pyobject(py)?.into_any()
        });
    }
    if int {
        Ok(PyList::new(py, v.iter().map(|&x| x as i64))?.into_any())
    } else {
        Ok(PyList::new(py, v)?.into_any())
    }
}

fn rows3<'py>(py: Python<'py>, v: &[[f64; 3]], scale: f64) -> Bound<'py, numpy::PyArray2<f64>> {
    let flat: Vec<f64> = v.iter().flat_map(|p| p.map(|x| x * scale)).collect();
    Array2::from_shape_vec((v.len(), 3), flat)
        .expect("n × 3")
        .into_pyarray(py)
}

/// The platform values ezc3d 1.7.2 gives with `extract_forceplat_data=True`, computed in the
/// file's length unit: force (N), moment about the centre of the working surface (N·unit),
/// centre of pressure (unit) and free moment (N·unit), lab frame, at every analog sample.
struct PlatformOut {
    kind: u8,
    corners: [[f64; 3]; 4],
    origin: [f64; 3],
    force: Vec<[f64; 3]>,
    moment: Vec<[f64; 3]>,
    cop: Vec<[f64; 3]>,
    free_moment: Vec<[f64; 3]>,
    channels: Vec<usize>,
    cal_matrix: Option<[[f64; 6]; 6]>,
}

#[pyfunction]
fn read_c3d<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let (c, plates) = guarded(py, || {
        let c = myodyn_mocap::c3d::read(&path).map_err(|e| e.to_string())?;
        let mut plates = Vec::new();
        if c.parameters.has_group("FORCE_PLATFORM") {
            // threshold 0: the CoP is given wherever Fz ≠ 0, as ezc3d gives it
            let opts = myodyn_mocap::c3d::platform::PlatformOptions {
                threshold_n: 0.0,
                offset_window_s: None,
            };
            for p in c.force_platforms().map_err(|e| e.to_string())? {
                let d = p.data(&c, &opts).map_err(|e| e.to_string())?;
                let inv = 1.0 / p.length_scale;
                let s = |v: &[[f64; 3]]| -> Vec<[f64; 3]> {
                    v.iter().map(|a| a.map(|x| x * inv)).collect()
                };
                plates.push(PlatformOut {
                    kind: p.kind.number(),
                    // corners and origin in the file's unit, as ezc3d gives them
                    corners: p.corners.map(|c| c.map(|x| x * inv)),
                    origin: p.origin.map(|x| x * inv),
                    force: d.force.clone(),
                    moment: s(&d.moment),
                    cop: s(&d.cop),
                    free_moment: s(&d.free_moment),
                    channels: p.channels.clone(),
                    cal_matrix: p.cal_matrix,
                });
            }
        }
        Ok((c, plates))
    })?;
    let d = PyDict::new(py);
    let (nm, nf) = (c.points.len(), c.n_frames);
    let mut pts = Vec::with_capacity(nf * nm * 3);
    let mut res = Vec::with_capacity(nf * nm);
    for f in 0..nf {
        for m in 0..nm {
            pts.extend_from_slice(&c.points[m][f]);
            res.push(c.residuals[m][f]);
        }
    }
    d.set_item(
        "points",
        Array3::from_shape_vec((nf, nm, 3), pts)
            .expect("shape")
            .into_pyarray(py),
    )?;
    d.set_item(
        "residuals",
        Array2::from_shape_vec((nf, nm), res)
            .expect("shape")
            .into_pyarray(py),
    )?;
    d.set_item("labels", PyList::new(py, &c.point_labels)?)?;
    d.set_item("descriptions", PyList::new(py, &c.point_descriptions)?)?;
    d.set_item("point_rate", c.point_rate_hz)?;
    d.set_item("point_units", &c.point_units)?;
    d.set_item("first_frame", c.first_frame)?;
    let nch = c.analog.samples.len();
    let ns = c.analog.samples.first().map_or(0, |s| s.len());
    let mut an = Vec::with_capacity(ns * nch);
    for s in 0..ns {
        for ch in &c.analog.samples {
            an.push(ch[s]);
        }
    }
    d.set_item(
        "analogs",
        Array2::from_shape_vec((ns, nch), an)
            .expect("shape")
            .into_pyarray(py),
    )?;
    d.set_item("analog_labels", PyList::new(py, &c.analog.labels)?)?;
    d.set_item("analog_units", PyList::new(py, &c.analog.units)?)?;
    d.set_item("analog_rate", c.analog.rate_hz)?;
    let unit = c.point_units.clone();
    let plist = PyList::empty(py);
    for p in &plates {
        let pd = PyDict::new(py);
        pd.set_item("type", p.kind)?;
        pd.set_item("force", rows3(py, &p.force, 1.0))?;
        pd.set_item("moment", rows3(py, &p.moment, 1.0))?;
        pd.set_item("cop", rows3(py, &p.cop, 1.0))?;
        pd.set_item("free_moment", rows3(py, &p.free_moment, 1.0))?;
        pd.set_item(
            "corners",
            Array2::from_shape_vec((4, 3), p.corners.iter().flatten().copied().collect())
                .expect("4 × 3")
                .into_pyarray(py),
        )?;
        pd.set_item("origin", PyArray1::from_vec(py, p.origin.to_vec()))?;
        pd.set_item(
            "channels",
            PyList::new(py, p.channels.iter().map(|c| c + 1))?,
        )?;
        if let Some(m) = &p.cal_matrix {
            pd.set_item(
                "cal_matrix",
                Array2::from_shape_vec((6, 6), m.iter().flatten().copied().collect())
                    .expect("6 × 6")
                    .into_pyarray(py),
            )?;
        }
        pd.set_item("unit_force", "N")?;
        pd.set_item("unit_moment", format!("N{unit}"))?;
        pd.set_item("unit_position", &unit)?;
        plist.append(pd)?;
    }
    d.set_item("platforms", plist)?;
    let ev = PyList::empty(py);
    for e in &c.events {
        ev.append(PyTuple::new(
            py,
            [
                e.time_s.into_pyobject(py)?.into_any(),
                e.context.clone().into_pyobject(py)?.into_any(),
                e.label.clone().into_pyobject(py)?.into_any(),
            ],
        )?)?;
    }
    d.set_item("events", ev)?;
    let params = PyDict::new(py);
    for g in &c.parameters.groups {
        params.set_item(&g.name, PyDict::new(py))?;
    }
    for p in &c.parameters.params {
        let g = match params.get_item(&p.group)? {
            Some(g) => g.downcast_into::<PyDict>()?,
            None => {
                let g = PyDict::new(py);
                params.set_item(&p.group, &g)?;
                g
            }
        };
        if !g.contains(&p.name)? {
            g.set_item(&p.name, param_value(py, p)?)?;
        }
    }
    d.set_item("parameters", params)?;
    d.set_item("warnings", PyList::new(py, &c.warnings)?)?;
    d.set_item("source", c.source.display().to_string())?;
    Ok(d)
}

// ---------------------------------------------------------------------------------------------
// read_trc, read_sto

#[pyfunction]
fn read_trc<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let m = guarded(py, || {
        myodyn_mocap::trc::read(&path).map_err(|e| e.to_string())
    })?;
    let d = PyDict::new(py);
    let (nm, nf) = (m.labels.len(), m.n_frames());
    let mut pts = Vec::with_capacity(nf * nm * 3);
    for f in 0..nf {
        for mk in &m.positions {
            pts.extend_from_slice(&mk[f]);
        }
    }
    d.set_item(
        "points",
        Array3::from_shape_vec((nf, nm, 3), pts)
            .expect("shape")
            .into_pyarray(py),
    )?;
    d.set_item("labels", PyList::new(py, &m.labels)?)?;
    d.set_item("time", PyArray1::from_vec(py, m.time.clone()))?;
    d.set_item(
        "frame_numbers",
        PyArray1::from_vec(py, m.frame_numbers.clone()),
    )?;
    d.set_item("rate", m.rate_hz)?;
    d.set_item("units", "m")?;
    d.set_item("file_units", &m.file_units)?;
    Ok(d)
}

#[pyfunction]
fn read_sto<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let s = guarded(py, || {
        myodyn_mocap::sto::read(&path).map_err(|e| e.to_string())
    })?;
    let d = PyDict::new(py);
    d.set_item("time", PyArray1::from_vec(py, s.time))?;
    for (l, c) in s.labels.iter().zip(s.columns) {
        d.set_item(l, PyArray1::from_vec(py, c))?;
    }
    Ok(d)
}

// ---------------------------------------------------------------------------------------------
// run

/// An in-memory trial, copied out of the Python objects (validated in Python first; the
/// writers check again).
#[derive(Default)]
struct TrialData {
    /// labels, rate (Hz), length scale to m, frames, frames × markers × 3 (row-major)
    markers: Option<MarkersIn>,
    /// time of each marker frame, s
    marker_time: Option<Vec<f64>>,
    /// name, time, force, cop, free moment (samples × 3 each, row-major)
    grf: Vec<GrfIn>,
    /// time, (column, values)
    coordinates: Option<CoordsIn>,
}
type MarkersIn = (Vec<String>, f64, f64, usize, Vec<f64>);
type GrfIn = (String, Vec<f64>, Vec<f64>, Vec<f64>, Option<Vec<f64>>);
type CoordsIn = (Vec<f64>, Vec<(String, Vec<f64>)>);

fn trial_from_py(t: &Bound<'_, PyDict>) -> PyResult<TrialData> {
    let mut out = TrialData::default();
    if let Some(m) = t.get_item("markers")? {
        if !m.is_none() {
            let a: PyReadonlyArray3<f64> = m.extract()?;
            let v = a.as_array();
            let nf = v.shape()[0];
            let labels: Vec<String> = t
                .get_item("labels")?
                .map(|l| l.extract())
                .transpose()?
                .unwrap_or_default();
            let rate: f64 = t
                .get_item("rate")?
                .map(|l| l.extract())
                .transpose()?
                .unwrap_or(f64::NAN);
            let scale: f64 = t
                .get_item("scale")?
                .map(|l| l.extract())
                .transpose()?
                .unwrap_or(1.0);
            out.markers = Some((labels, rate, scale, nf, v.iter().copied().collect()));
            if let Some(t) = t.get_item("time")? {
                if !t.is_none() {
                    let a: PyReadonlyArray1<f64> = t.extract()?;
                    out.marker_time = Some(a.as_array().to_vec());
                }
            }
        }
    }
    if let Some(g) = t.get_item("grf")? {
        if !g.is_none() {
            let g = g.downcast_into::<PyDict>()?;
            for (k, v) in g.iter() {
                let name: String = k.extract()?;
                let v = v.downcast_into::<PyDict>()?;
                let get2 = |key: &str| -> PyResult<Option<Vec<f64>>> {
                    match v.get_item(key)? {
                        Some(x) if !x.is_none() => {
                            let a: PyReadonlyArray2<f64> = x.extract()?;
                            Ok(Some(a.as_array().iter().copied().collect()))
                        }
                        _ => Ok(None),
                    }
                };
                let time: PyReadonlyArray1<f64> = v
                    .get_item("time")?
                    .ok_or_else(|| {
                        MyodynError::new_err(format!("grf['{name}']: 'time' is missing"))
                    })?
                    .extract()?;
                let force = get2("force")?.ok_or_else(|| {
                    MyodynError::new_err(format!("grf['{name}']: 'force' is missing"))
                })?;
                let cop = get2("cop")?.ok_or_else(|| {
                    MyodynError::new_err(format!("grf['{name}']: 'cop' is missing"))
                })?;
                out.grf.push((
                    name,
                    time.as_array().to_vec(),
                    force,
                    cop,
                    get2("free_moment")?,
                ));
            }
        }
    }
    if let Some(c) = t.get_item("coordinates")? {
        if !c.is_none() {
            let c = c.downcast_into::<PyDict>()?;
            let mut time = None;
            let mut cols = Vec::new();
            for (k, v) in c.iter() {
                let name: String = k.extract()?;
                let a: PyReadonlyArray1<f64> = v.extract()?;
                if name == "time" {
                    time = Some(a.as_array().to_vec());
                } else {
                    cols.push((name, a.as_array().to_vec()));
                }
            }
            let time = time.ok_or_else(|| {
                MyodynError::new_err("Trial coordinates: the 'time' column is missing (s)")
            })?;
            out.coordinates = Some((time, cols));
        }
    }
    Ok(out)
}

fn table_mut<'a>(root: &'a mut toml::Table, key: &str) -> Result<&'a mut toml::Table, String> {
    root.entry(key)
        .or_insert_with(|| toml::Value::Table(toml::Table::new()))
        .as_table_mut()
        .ok_or_else(|| format!("study: '{key}' must be a table"))
}

/// `(study TOML, in-memory trial, private folder) => (study TOML naming the trial's files)`:
/// the trial is written there as a TRC (markers, m) and .mot files (ground reactions;
/// coordinates, radians/SI), numbers in the shortest form that reads back exactly, and the
/// study's `[markers] file`, `[forces] file`, `[coordinates] file` point at them.
fn apply_trial(
    text: &str,
    study_name: &Path,
    trial: &TrialData,
    dir: &Path,
) -> Result<String, String> {
    let mut root: toml::Table =
        toml::from_str(text).map_err(|e| format!("{}: {e}", study_name.display()))?;
    let model = root.get("model").and_then(|m| m.as_table());
    let builtin = model
        .and_then(|m| m.get("builtin"))
        .and_then(|b| b.as_str())
        .unwrap_or("")
        .to_string();
    let osim = model.is_some_and(|m| m.contains_key("osim"));
    let family = if osim { "osim" } else { builtin.as_str() };
    if !(family == "leg3" || family == "osim") {
        return Err(format!("{}: in-memory trials (trial=) are taken by builtin = \"leg3\" (markers + grf) and OpenSim models ([model] osim: coordinates or markers, + grf); this study's model is '{family}': give its files in the study instead", study_name.display()));
    }
    let src = PathBuf::from("<in-memory trial>");
    if let Some((labels, rate, scale, nf, flat)) = &trial.markers {
        let nm = labels.len();
        if flat.len() != nf * nm * 3 {
            return Err(format!(
                "Trial markers: {} values for {nf} frames × {nm} labels × 3",
                flat.len()
            ));
        }
        let positions: Vec<Vec<[f64; 3]>> = (0..nm)
            .map(|m| {
                (0..*nf)
                    .map(|f| std::array::from_fn(|c| flat[(f * nm + m) * 3 + c] * scale))
                    .collect()
            })
            .collect();
        let ms = myodyn_mocap::MarkerSet {
            source: src.clone(),
            rate_hz: *rate,
            frame_numbers: (1..=*nf as i64).collect(),
            time: match &trial.marker_time {
                Some(t) if t.len() == *nf => t.clone(),
                Some(t) => {
                    return Err(format!(
                        "Trial time: {} values for {nf} marker frames",
                        t.len()
                    ))
                }
                None => (0..*nf).map(|i| i as f64 / rate).collect(),
            },
            labels: labels.clone(),
            positions,
            file_units: "m".into(),
        };
        let p = dir.join("trial_markers.trc");
        myodyn_mocap::trc::write(&p, &ms, "m").map_err(|e| format!("Trial markers: {e}"))?;
        let mk = table_mut(&mut root, "markers")?;
        mk.insert("file".into(), toml::Value::String(p.display().to_string()));
        mk.remove("columns");
        mk.remove("rate_hz");
        if family == "osim" {
            root.remove("coordinates");
        }
    }
    if let Some((time, cols)) = &trial.coordinates {
        if family != "osim" {
            return Err(format!("Trial coordinates: only OpenSim models ([model] osim) take coordinates; this study's model is '{family}'"));
        }
        if trial.markers.is_some() {
            return Err(
                "Trial: give either markers (inverse kinematics first) or coordinates, not both"
                    .into(),
            );
        }
        let st = myodyn_mocap::Storage {
            source: src.clone(),
            name: "coordinates (in-memory trial)".into(),
            in_degrees: Some(false),
            header: Vec::new(),
            labels: cols.iter().map(|c| c.0.clone()).collect(),
            time: time.clone(),
            columns: cols.iter().map(|c| c.1.clone()).collect(),
        };
        let p = dir.join("trial_coordinates.mot");
        myodyn_mocap::sto::write(&p, &st).map_err(|e| format!("Trial coordinates: {e}"))?;
        let c = table_mut(&mut root, "coordinates")?;
        c.insert("file".into(), toml::Value::String(p.display().to_string()));
        if let Some(m) = root.get_mut("markers").and_then(|m| m.as_table_mut()) {
            m.remove("file");
            m.remove("ik_tasks");
        }
    }
    if !trial.grf.is_empty() {
        let time = &trial.grf[0].1;
        let n = time.len();
        let mut labels = Vec::new();
        let mut columns = Vec::new();
        let plane_normal = {
            let v = root
                .get("lab")
                .and_then(|l| l.get("vertical"))
                .and_then(|v| v.as_str())
                .unwrap_or("+y")
                .to_ascii_lowercase();
            if v.ends_with('z') {
                1
            } else {
                2
            }
        };
        let fs = table_mut(&mut root, "forces")?;
        if family == "leg3" && trial.grf.len() != 1 {
            return Err(format!("Trial grf: builtin = \"leg3\" takes one ground reaction (on its [forces] segment); {} were given", trial.grf.len()));
        }
        for (name, t, force, cop, fm) in &trial.grf {
            if t.len() != n || t.iter().zip(time).any(|(a, b)| a != b) {
                return Err(format!("Trial grf['{name}']: its 'time' differs from that of grf['{}']: every ground reaction must be sampled at the same times", trial.grf[0].0));
            }
            for (what, v) in [
                ("force", Some(force)),
                ("cop", Some(cop)),
                ("free_moment", fm.as_ref()),
            ] {
                if let Some(v) = v {
                    if v.len() != n * 3 {
                        return Err(format!(
                            "Trial grf['{name}'] {what}: {} values for {n} samples × 3",
                            v.len()
                        ));
                    }
                }
            }
            let (fprefix, tprefix) = if family == "leg3" {
                let p = fs
                    .get("prefix")
                    .and_then(|p| p.as_str())
                    .unwrap_or("ground_force")
                    .to_string();
                (p.clone(), format!("{p}_torque"))
            } else {
                let t = if name.contains("force") {
                    name.replace("force", "torque")
                } else {
                    format!("{name}_torque")
                };
                (name.clone(), t)
            };
            for (c, ax) in ["x", "y", "z"].iter().enumerate() {
                labels.push(format!("{fprefix}_v{ax}"));
                columns.push((0..n).map(|i| force[i * 3 + c]).collect::<Vec<f64>>());
            }
            for (c, ax) in ["x", "y", "z"].iter().enumerate() {
                labels.push(format!("{fprefix}_p{ax}"));
                columns.push((0..n).map(|i| cop[i * 3 + c]).collect());
            }
            if let Some(fm) = fm {
                if family == "leg3" {
                    let col = match fs.get("free_moment").and_then(|p| p.as_str()) {
                        Some(c) => c.to_string(),
                        None => format!("{fprefix}_free_moment"),
                    };
                    labels.push(col.clone());
                    columns.push((0..n).map(|i| fm[i * 3 + plane_normal]).collect());
                    fs.insert("free_moment".into(), toml::Value::String(col));
                } else {
                    for (c, ax) in ["x", "y", "z"].iter().enumerate() {
                        labels.push(format!("{tprefix}_{ax}"));
                        columns.push((0..n).map(|i| fm[i * 3 + c]).collect());
                    }
                }
            }
        }
        let st = myodyn_mocap::Storage {
            source: src,
            name: "ground reactions (in-memory trial)".into(),
            in_degrees: Some(false),
            header: Vec::new(),
            labels,
            time: time.clone(),
            columns,
        };
        let p = dir.join("trial_grf.mot");
        myodyn_mocap::sto::write(&p, &st).map_err(|e| format!("Trial grf: {e}"))?;
        fs.insert("file".into(), toml::Value::String(p.display().to_string()));
        fs.remove("columns");
        fs.remove("rate_hz");
    }
    toml::to_string(&root).map_err(|e| format!("{}: {e}", study_name.display()))
}

/// A column of a result table: numbers, or text (e.g. muscle_status.csv's `status`).
enum Column {
    Num(Vec<f64>),
    Text(Vec<String>),
}

/// Split one CSV line (fields may be double-quoted, `""` inside quotes is a quote).
fn csv_fields(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(ch) = chars.next() {
        match (ch, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', q) => quoted = !q,
            (',', false) => out.push(std::mem::take(&mut cur)),
            (c, _) => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// `(CSV text) => (columns in file order)`: a column all of whose fields parse as numbers
/// (an empty field as NaN, unless every field is empty) is numeric, else text.
fn parse_csv(name: &str, text: &str) -> Result<Vec<(String, Column)>, String> {
    let mut lines = text.lines();
    let header = csv_fields(lines.next().unwrap_or(""));
    let mut raw: Vec<Vec<String>> = vec![Vec::new(); header.len()];
    for (row, line) in lines.enumerate() {
        if line.is_empty() {
            continue;
        }
        let f = csv_fields(line);
        if f.len() != header.len() {
            return Err(format!(
                "{name}: row {} has {} fields, the header {}",
                row + 2,
                f.len(),
                header.len()
            ));
        }
        for (c, v) in f.into_iter().enumerate() {
            raw[c].push(v);
        }
    }
    Ok(header
        .into_iter()
        .zip(raw)
        .map(|(h, vals)| {
            // a column with no field at all (e.g. an empty `message`) is text, not NaN
            let nums: Option<Vec<f64>> = if !vals.is_empty() && vals.iter().all(|v| v.is_empty()) {
                None
            } else {
                vals.iter()
                    .map(|v| {
                        if v.is_empty() {
                            Some(f64::NAN)
                        } else {
                            v.parse::<f64>().ok()
                        }
                    })
                    .collect()
            };
            (
                h,
                match nums {
                    Some(n) => Column::Num(n),
                    None => Column::Text(vals),
                },
            )
        })
        .collect())
}

struct RunData {
    files: Vec<(String, Vec<u8>)>,
    tables: Vec<(String, Vec<(String, Column)>)>,
    warnings: Vec<String>,
    report: String,
    family: &'static str,
}

fn do_run(
    study_path: Option<PathBuf>,
    study_json: Option<String>,
    out: Option<PathBuf>,
    trial: Option<TrialData>,
) -> Result<RunData, String> {
    let tmp = tempfile::Builder::new()
        .prefix("myodyn-run-")
        .tempdir()
        .map_err(|e| format!("cannot create a temporary folder: {e}"))?;
    let (text, name) = match (&study_path, &study_json) {
        (Some(p), _) => (
            std::fs::read_to_string(p)
                .map_err(|e| format!("cannot read study file {}: {e}", p.display()))?,
            p.clone(),
        ),
        (None, Some(j)) => {
            let v: toml::Value = serde_json::from_str(j).map_err(|e| format!("study dict: not a valid study (TOML-like values only: tables, strings, numbers, booleans, lists; no None): {e}"))?;
            // Relative paths of a dict study are relative to the current directory.
            (
                toml::to_string(&v).map_err(|e| format!("study dict: {e}"))?,
                PathBuf::from("<study dict>"),
            )
        }
        (None, None) => return Err("run: no study given".into()),
    };
    let text = match &trial {
        Some(t) => apply_trial(&text, &name, t, tmp.path())?,
        None => text,
    };
    let study = myodyn_analysis::study::Study::from_str(&text, &name).map_err(|e| e.to_string())?;
    let dir = match &out {
        Some(o) => o.clone(),
        None => tmp.path().join("out"),
    };
    let outcome =
        myodyn_analysis::runner::run(&study, &name, &dir, None).map_err(|e| e.to_string())?;
    let mut files = Vec::new();
    let mut tables = Vec::new();
    for f in &outcome.files {
        let rel = f
            .strip_prefix(&dir)
            .unwrap_or(f)
            .to_string_lossy()
            .replace('\\', "/");
        let bytes = std::fs::read(f).map_err(|e| format!("reading back {}: {e}", f.display()))?;
        if let Some(stem) = rel.strip_suffix(".csv") {
            let text = std::str::from_utf8(&bytes).map_err(|e| format!("{rel}: {e}"))?;
            tables.push((stem.to_string(), parse_csv(&rel, text)?));
        }
        files.push((rel, bytes));
    }
    Ok(RunData {
        files,
        tables,
        warnings: outcome.warnings,
        report: outcome.report,
        family: outcome.family.name(),
    })
}

#[pyfunction]
#[pyo3(signature = (study_path=None, study_json=None, out=None, trial=None))]
fn _run<'py>(
    py: Python<'py>,
    study_path: Option<PathBuf>,
    study_json: Option<String>,
    out: Option<PathBuf>,
    trial: Option<Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let trial = trial.map(|t| trial_from_py(&t)).transpose()?;
    let r = guarded(py, move || do_run(study_path, study_json, out, trial))?;
    let d = PyDict::new(py);
    let files = PyDict::new(py);
    for (n, b) in &r.files {
        files.set_item(n, PyBytes::new(py, b))?;
    }
    d.set_item("files", files)?;
    let tables = PyDict::new(py);
    for (stem, cols) in r.tables {
        let t = PyDict::new(py);
        for (h, c) in cols {
            match c {
                Column::Num(v) => t.set_item(h, PyArray1::from_vec(py, v))?,
                Column::Text(v) => t.set_item(h, PyList::new(py, v)?)?,
            }
        }
        tables.set_item(stem, t)?;
    }
    d.set_item("tables", tables)?;
    d.set_item("warnings", PyList::new(py, &r.warnings)?)?;
    d.set_item("report", r.report)?;
    d.set_item("family", r.family)?;
    Ok(d)
}

// ---------------------------------------------------------------------------------------------
// batch

/// What `_batch` needs, all plain Rust values (converted while holding the GIL).
struct BatchArgs {
    manifest_path: Option<PathBuf>,
    manifest_toml: Option<String>,
    out: PathBuf,
    jobs: Option<usize>,
    shard: Option<String>,
    max_failed_frames: f64,
    timeout_s: Option<f64>,
    retry_failed: bool,
}

/// `(manifest, DIR, options) => (the batch report as JSON text, the failed trials)`, as
/// `myodyn batch MANIFEST --out DIR` does; with a shard of several, the shard's report.
fn do_batch(a: BatchArgs) -> Result<(String, Vec<(String, String)>), String> {
    let m = match (&a.manifest_path, &a.manifest_toml) {
        (Some(p), _) => myodyn_batch::Manifest::load(p).map_err(|e| e.to_string())?,
        (None, Some(text)) => {
            // Relative paths of a dict manifest are relative to the current directory.
            let here = std::env::current_dir()
                .map_err(|e| format!("batch: the current directory: {e}"))?
                .join("<manifest dict>");
            myodyn_batch::Manifest::from_str(text, &here).map_err(|e| e.to_string())?
        }
        (None, None) => return Err("batch: no manifest given".into()),
    };
    let shard = match &a.shard {
        Some(s) => myodyn_batch::Shard::parse(s)?,
        None => myodyn_batch::Shard::from_env(&|v| std::env::var(v).ok())?
            .unwrap_or(myodyn_batch::Shard { index: 0, count: 1 }),
    };
    let mut opts = myodyn_batch::Options {
        shard,
        max_failed_frames: a.max_failed_frames,
        retry_failed: a.retry_failed,
        ..Default::default()
    };
    if !(0.0..=1.0).contains(&a.max_failed_frames) {
        return Err(format!(
            "batch: max_failed_frames = {}: expected a fraction from 0 to 1",
            a.max_failed_frames
        ));
    }
    if let Some(j) = a.jobs {
        if j == 0 {
            return Err("batch: jobs = 0: expected at least 1 (None = all cores)".into());
        }
        opts.jobs = j;
    }
    if let Some(t) = a.timeout_s {
        if !(t > 0.0 && t.is_finite()) {
            return Err(format!("batch: timeout_s = {t}: expected a positive number of seconds"));
        }
        opts.timeout = Some(std::time::Duration::from_secs_f64(t));
    }
    let report = myodyn_batch::run_batch(&m, &a.out, &opts, &|_, _| {})?;
    let failed: Vec<(String, String)> = report
        .trials
        .iter()
        .filter_map(|t| t.error.as_ref().map(|e| (t.id.clone(), e.clone())))
        .collect();
    let text = if shard.count == 1 {
        let p = a.out.join("batch_report.json");
        std::fs::read_to_string(&p).map_err(|e| format!("reading back {}: {e}", p.display()))?
    } else {
        serde_json::to_string(&report).map_err(|e| e.to_string())?
    };
    Ok((text, failed))
}

#[pyfunction]
#[pyo3(signature = (out, manifest_path=None, manifest_toml=None, jobs=None, shard=None, max_failed_frames=0.5, timeout_s=None, retry_failed=false))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of myodyn.batch, one to one
fn _batch(
    py: Python<'_>,
    out: PathBuf,
    manifest_path: Option<PathBuf>,
    manifest_toml: Option<String>,
    jobs: Option<usize>,
    shard: Option<String>,
    max_failed_frames: f64,
    timeout_s: Option<f64>,
    retry_failed: bool,
) -> PyResult<(String, Vec<(String, String)>)> {
    let a = BatchArgs { manifest_path, manifest_toml, out, jobs, shard, max_failed_frames, timeout_s, retry_failed };
    guarded(py, move || do_batch(a))
}

/// `(DIR) => (batch report JSON text)`: `myodyn batch --merge DIR`.
#[pyfunction]
fn _merge(py: Python<'_>, out: PathBuf) -> PyResult<String> {
    guarded(py, move || {
        let r = myodyn_batch::merge(&out)?;
        serde_json::to_string(&r).map_err(|e| e.to_string())
    })
}

/// For the tests: a panic inside the boundary comes out as `MyodynError`, not a
/// `PanicException`, and the interpreter carries on.
#[pyfunction]
fn _panic_for_test(py: Python<'_>) -> PyResult<()> {
    guarded(py, || -> Result<(), String> {
        panic!("deliberate panic (test of the boundary)")
    })
}

#[pymodule]
fn _myodyn(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("MyodynError", m.py().get_type::<MyodynError>())?;
    m.add("MyodynWarning", m.py().get_type::<MyodynWarning>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(read_c3d, m)?)?;
    m.add_function(wrap_pyfunction!(read_trc, m)?)?;
    m.add_function(wrap_pyfunction!(read_sto, m)?)?;
    m.add_function(wrap_pyfunction!(_run, m)?)?;
    m.add_function(wrap_pyfunction!(_batch, m)?)?;
    m.add_function(wrap_pyfunction!(_merge, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    Ok(())
}
