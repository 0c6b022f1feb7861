//! Inverse kinematics from markers, OpenSim `InverseKinematicsTool` style.
//!
//! For every frame the coordinates `q` minimise the weighted sum of squared marker errors
//!
//! `C(q) = Σ_m w_m ‖x_m^exp − x_m(q)‖²`
//!
//! over the markers that have an applied `IKMarkerTask` with `weight > 0` and a finite sample in
//! that frame (OpenSim's marker tasks; Lu & O'Connor 1999 "global optimisation"), plus
//! `Σ_c w_c (q_c − q_c^ref)²` for `IKCoordinateTask`s with a manual or default value. Locked
//! coordinates stay at their default value; clamped coordinates are kept inside their range
//! (bound-projected steps), as OpenSim's assembler does. Unclamped ranges are not enforced
//! (OpenSim does not either). Enforced `CoordinateCouplerConstraint`s hold exactly (OpenSim's
//! IK `constraint_weight` defaults to infinity): the dependent coordinate is no unknown, it is
//! `q_d = s·f(q_i)` and its Jacobian column enters the independent one times `s·f'(q_i)`.
//!
//! The solver is Levenberg–Marquardt (Marquardt 1963) on the stacked residual
//! `r = √w (x^exp − x(q))` with the analytic marker Jacobian
//! `∂x_m/∂q_c = ω_c × (x_m − o_j) + v_c` summed over the joints `j` between ground and the
//! marker's body (`ω_c`, `v_c`: the joint's partial angular velocity and partial velocity of its
//! child-frame origin, from [`crate::Dynamics::kinematics`]). Each frame starts from the
//! previous frame's solution (the first from the model's default pose) and stops when the step
//! is below `tolerance` (rad or m) or the relative cost decrease is below 1e-14.
//!
//! Units: marker positions in m (TRC files are converted on reading), `q` in rad or m.

use crate::dynamics::Dynamics;
use crate::error::{OsimError, Result};
use crate::model::{child_text, read_file, OsimModel};
use myodyn_mocap::MarkerSet;
use nalgebra::{DMatrix, DVector, Vector3};
use roxmltree::Document;
use std::path::Path;

/// A marker task: the model marker, its weight (dimensionless, ≥ 0).
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerTask {
    /// Marker name (the same in the model and the marker file).
    pub marker: String,
    /// Weight.
    pub weight: f64,
}

/// A coordinate task: keep `coordinate` near `value` (rad or m) with `weight`.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateTask {
    /// Coordinate name.
    pub coordinate: String,
    /// Weight.
    pub weight: f64,
    /// Target value, rad or m (`default_value` tasks take the model's default).
    pub value: f64,
}

/// The tasks of an IK setup (`<IKTaskSet>`), only those with `apply = true`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct IkTasks {
    /// Marker tasks.
    pub markers: Vec<MarkerTask>,
    /// Coordinate tasks.
    pub coordinates: Vec<CoordinateTask>,
    /// `<time_range>` of the setup file, s (if given).
    pub time_range: Option<[f64; 2]>,
}

impl IkTasks {
    /// Every model marker with weight 1 (when no setup file is given).
    pub fn all_markers(model: &OsimModel) -> Self {
        IkTasks {
            markers: model
                .markers
                .iter()
                .map(|m| MarkerTask {
                    marker: m.name.clone(),
                    weight: 1.0,
                })
                .collect(),
            coordinates: Vec::new(),
            time_range: None,
        }
    }

    /// Reads the `<IKTaskSet>` (and `<time_range>`) of an `InverseKinematicsTool` setup file
    /// or of a bare `IKTaskSet` file. `IKCoordinateTask`s with `value_type` `from_file` are
    /// rejected (no coordinate file is read); `default_value` takes the model's default.
    pub fn from_file(path: impl AsRef<Path>, model: &OsimModel) -> Result<Self> {
        let path = path.as_ref();
        Self::from_str_named(&read_file(path)?, &path.display().to_string(), model)
    }

    /// Parses setup XML text; `file` names it in messages.
    pub fn from_str_named(xml: &str, file: &str, model: &OsimModel) -> Result<Self> {
        let doc = Document::parse(xml).map_err(|e| OsimError::Xml {
            file: file.into(),
            message: e.to_string(),
        })?;
        let line = |n: roxmltree::Node| doc.text_pos_at(n.range().start).row;
        let invalid = |n: roxmltree::Node, msg: String| OsimError::at(&doc, file, n, msg);
        let set = doc
            .descendants()
            .find(|n| n.is_element() && n.tag_name().name() == "IKTaskSet")
            .ok_or_else(|| OsimError::Data {
                source_name: file.into(),
                message: "no <IKTaskSet> element".into(),
            })?;
        let mut tasks = IkTasks::default();
        for t in set.descendants().filter(|n| n.is_element()) {
            let tag = t.tag_name().name();
            if tag != "IKMarkerTask" && tag != "IKCoordinateTask" {
                continue;
            }
            let name = t
                .attribute("name")
                .ok_or_else(|| invalid(t, "task without a name".into()))?
                .to_string();
            let apply = match child_text(t, "apply").as_deref() {
                None | Some("true") | Some("1") => true,
                Some("false") | Some("0") => false,
                Some(o) => {
                    return Err(invalid(t, format!("<apply> '{o}': expected true or false")))
                }
            };
            let weight = match child_text(t, "weight") {
                None => 1.0,
                Some(w) => w
                    .parse::<f64>()
                    .ok()
                    .filter(|w| w.is_finite() && *w >= 0.0)
                    .ok_or_else(|| invalid(t, format!("<weight> '{w}': expected a number >= 0")))?,
            };
            if !apply || weight == 0.0 {
                continue;
            }
            if tag == "IKMarkerTask" {
                tasks.markers.push(MarkerTask {
                    marker: name,
                    weight,
                });
            } else {
                let ci = model
                    .coordinate_index(&name)
                    .ok_or_else(|| invalid(t, format!("the model has no coordinate '{name}'")))?;
                let vt = child_text(t, "value_type").unwrap_or_else(|| "default_value".into());
                let value = match vt.as_str() {
                    "default_value" => model.coordinates[ci].default_value,
                    "manual_value" => {
                        let v = child_text(t, "value").unwrap_or_default();
                        v.parse::<f64>().map_err(|_| {
                            invalid(t, format!("<value> '{v}': expected a number (rad or m)"))
                        })?
                    }
                    other => {
                        return Err(OsimError::Unsupported {
                            file: file.into(),
                            line: line(t),
                            element: tag.into(),
                            name,
                            message: format!(
                                "value_type '{other}': supported are default_value and manual_value"
                            ),
                        })
                    }
                };
                tasks.coordinates.push(CoordinateTask {
                    coordinate: name,
                    weight,
                    value,
                });
            }
        }
        if let Some(tr) = doc
            .descendants()
            .find(|n| n.is_element() && n.tag_name().name() == "time_range")
        {
            let v: Vec<f64> = tr
                .text()
                .unwrap_or("")
                .split_whitespace()
                .filter_map(|s| s.parse().ok())
                .collect();
            if v.len() == 2 {
                tasks.time_range = Some([v[0], v[1]]);
            }
        }
        Ok(tasks)
    }
}

/// IK options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkOptions {
    /// Convergence: largest coordinate step, rad or m (OpenSim's `accuracy`, default 1e-5;
    /// this solver iterates to 1e-10 by default, far below it).
    pub tolerance: f64,
    /// Iteration limit per frame (the first frame, from the default pose, gets ten times it).
    pub max_iterations: usize,
    /// Time window, s (`None`: every frame).
    pub time_range: Option<[f64; 2]>,
    /// Use frame times `t₀ + k/rate` (what OpenSim writes; TRC time columns are often rounded
    /// to 1 ms) instead of the file's time column.
    pub times_from_rate: bool,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            tolerance: 1e-10,
            max_iterations: 200,
            time_range: None,
            times_from_rate: true,
        }
    }
}

/// Result of [`run_ik`].
#[derive(Debug, Clone, PartialEq)]
pub struct IkResult {
    /// Frame times, s.
    pub time: Vec<f64>,
    /// `q[coordinate][frame]`, rad or m, indexed like [`OsimModel::coordinates`].
    pub q: Vec<Vec<f64>>,
    /// Weighted RMS marker error per frame, m (`√(Σ w e² / Σ w)`).
    pub rms_error: Vec<f64>,
    /// Largest marker error per frame, m, and the marker's name.
    pub max_error: Vec<(f64, String)>,
    /// Iterations per frame.
    pub iterations: Vec<usize>,
    /// Names of the markers used (task ∩ model ∩ file).
    pub markers_used: Vec<String>,
    /// Tasks that could not be used and why (missing in model or file).
    pub skipped: Vec<String>,
}

/// Runs IK over the marker trial. Errors when fewer than one marker is usable, when a frame
/// has fewer finite marker samples than needed to fix the free coordinates (then it names the
/// frame), or when the solver does not converge in a frame.
pub fn run_ik(
    model: &OsimModel,
    markers: &MarkerSet,
    tasks: &IkTasks,
    opts: &IkOptions,
) -> Result<IkResult> {
    let src = markers.source.display().to_string();
    let data_err = |m: String| OsimError::Data {
        source_name: src.clone(),
        message: m,
    };
    markers.check_shapes().map_err(&data_err)?;
    let nc = model.coordinates.len();
    // Usable marker tasks: (model marker index, file marker index, weight).
    let mut used: Vec<(usize, usize, f64)> = Vec::new();
    let mut skipped = Vec::new();
    for t in &tasks.markers {
        let mi = model.markers.iter().position(|m| m.name == t.marker);
        let fi = markers.index_of(&t.marker);
        match (mi, fi) {
            (Some(mi), Some(fi)) => used.push((mi, fi, t.weight)),
            (None, _) => skipped.push(format!("marker task '{}': not a model marker", t.marker)),
            (_, None) => skipped.push(format!(
                "marker task '{}': not in {}",
                t.marker,
                markers.source.display()
            )),
        }
    }
    if used.is_empty() {
        return Err(data_err(
            "no marker task names a marker present in both the model and the file".into(),
        ));
    }
    let ctasks: Vec<(usize, f64, f64)> = tasks
        .coordinates
        .iter()
        .filter_map(|t| {
            model
                .coordinate_index(&t.coordinate)
                .map(|c| (c, t.weight, t.value))
        })
        .collect();
    // Free coordinates: locked ones stay at their default, the dependent coordinate of a
    // coupler follows its independent one (`q_d = s·f(q_i)`, OpenSim's constraint_weight =
    // infinity: enforced exactly).
    let mut dependent_of: Vec<Option<usize>> = vec![None; nc];
    for (k, cp) in model.couplers.iter().enumerate() {
        dependent_of[cp.dependent] = Some(k);
    }
    let free: Vec<usize> = (0..nc)
        .filter(|&c| !model.coordinates[c].locked && dependent_of[c].is_none())
        .collect();
    let nfree = free.len();
    // Joint chain (ancestor joints) of each body.
    let mut inboard = vec![usize::MAX; model.bodies.len()];
    for (j, jt) in model.joints.iter().enumerate() {
        inboard[jt.child_body] = j;
    }
    let chain = |mut b: usize| -> Vec<usize> {
        let mut v = Vec::new();
        while b != 0 {
            let j = inboard[b];
            v.push(j);
            b = model.joints[j].parent_body;
        }
        v
    };
    let chains: Vec<Vec<usize>> = used
        .iter()
        .map(|&(mi, _, _)| chain(model.markers[mi].body))
        .collect();
    // Column of each coordinate among the free ones.
    let mut col = vec![usize::MAX; nc];
    for (k, &c) in free.iter().enumerate() {
        col[c] = k;
    }

    // Frames.
    let n = markers.n_frames();
    let t0 = markers.time.first().copied().unwrap_or(0.0);
    let frame_time = |f: usize| -> f64 {
        if opts.times_from_rate && markers.rate_hz > 0.0 {
            let k = (markers.frame_numbers[f] - markers.frame_numbers[0]) as f64;
            let t = t0 + k / markers.rate_hz;
            // Only when consistent with the file's column (rounding, not a different clock).
            if (t - markers.time[f]).abs() <= 0.5 / markers.rate_hz {
                return t;
            }
        }
        markers.time[f]
    };
    let window = opts.time_range.or(tasks.time_range);
    let frames: Vec<usize> = (0..n)
        .filter(|&f| match window {
            Some([a, b]) => {
                let t = frame_time(f);
                t >= a - 1e-9 && t <= b + 1e-9
            }
            None => true,
        })
        .collect();
    if frames.is_empty() {
        return Err(data_err(format!(
            "no frame lies in the time range {:?}",
            window
        )));
    }

    let nm = used.len();
    let nr = 3 * nm + ctasks.len();
    let mut dynm = Dynamics::new(model);
    let zeros = vec![0.0; nc];
    let mut q = model.default_q();
    // First frame: the default pose may face another way than the subject (the Rajagopal
    // static trial is rotated ~90° about the vertical): fit the joints attached to ground
    // alone first (the rest at default), then everything from there; a full solve from the
    // default pose can end in a poorer local minimum (limbs against their bounds).
    let root: Vec<usize> = free
        .iter()
        .copied()
        .filter(|&c| model.joints[model.coordinates[c].joint].parent_body == 0)
        .collect();
    if !root.is_empty() && root.len() < nfree {
        let mut rigid = model.clone();
        for (c, co) in rigid.coordinates.iter_mut().enumerate() {
            if !root.contains(&c) && dependent_of[c].is_none() {
                co.locked = true;
            }
        }
        let f0 = frames[0];
        let one = MarkerSet {
            source: markers.source.clone(),
            rate_hz: markers.rate_hz,
            frame_numbers: vec![markers.frame_numbers[f0]],
            time: vec![markers.time[f0]],
            labels: markers.labels.clone(),
            positions: markers.positions.iter().map(|p| vec![p[f0]]).collect(),
            file_units: markers.file_units.clone(),
        };
        let o = IkOptions {
            time_range: None,
            max_iterations: opts.max_iterations.max(1000),
            ..*opts
        };
        let no_window = IkTasks {
            time_range: None,
            ..tasks.clone()
        };
        if let Ok(r) = run_ik(&rigid, &one, &no_window, &o) {
            for &c in &root {
                q[c] = r.q[c][0];
            }
        }
    }
    let mut q_try = q.clone();
    let mut jac = DMatrix::<f64>::zeros(nr, nfree);
    let mut res = DVector::<f64>::zeros(nr);
    let mut res_try = DVector::<f64>::zeros(nr);
    let mut jtj = DMatrix::<f64>::zeros(nfree, nfree);
    let mut jtr = DVector::<f64>::zeros(nfree);
    let mut amat = DMatrix::<f64>::zeros(nfree, nfree);
    let mut delta = DVector::<f64>::zeros(nfree);
    let mut out = IkResult {
        time: Vec::with_capacity(frames.len()),
        q: vec![Vec::with_capacity(frames.len()); nc],
        rms_error: Vec::with_capacity(frames.len()),
        max_error: Vec::with_capacity(frames.len()),
        iterations: Vec::with_capacity(frames.len()),
        markers_used: used
            .iter()
            .map(|&(mi, _, _)| model.markers[mi].name.clone())
            .collect(),
        skipped,
    };
    let mut mask = vec![false; nm];
    let mut frozen = vec![false; nfree];
    // Per coordinate: the free column it moves and ∂q/∂q_column (1 for a free coordinate,
    // s·f'(q_i) for a coupler's dependent coordinate, none for a locked one).
    let mut link: Vec<Option<(usize, f64)>> = vec![None; nc];
    let update_links = |q: &[f64], link: &mut [Option<(usize, f64)>]| {
        for c in 0..nc {
            link[c] = if col[c] != usize::MAX {
                Some((col[c], 1.0))
            } else if let Some(k) = dependent_of[c] {
                let cp = &model.couplers[k];
                (col[cp.independent] != usize::MAX).then(|| (col[cp.independent], cp.eval(q[cp.independent]).1))
            } else {
                None
            };
        }
    };

    // Residual (and optionally Jacobian) at q; returns the cost.
    #[allow(clippy::too_many_arguments)]
    fn evaluate(
        dynm: &mut Dynamics,
        q: &[f64],
        zeros: &[f64],
        used: &[(usize, usize, f64)],
        mask: &[bool],
        markers: &MarkerSet,
        f: usize,
        ctasks: &[(usize, f64, f64)],
        chains: &[Vec<usize>],
        link: &[Option<(usize, f64)>],
        res: &mut DVector<f64>,
        jac: Option<&mut DMatrix<f64>>,
    ) -> f64 {
        dynm.kinematics(q, zeros, zeros);
        let model = dynm.model();
        let mut jac = jac;
        if let Some(j) = jac.as_deref_mut() {
            j.fill(0.0);
        }
        for (k, &(mi, fi, w)) in used.iter().enumerate() {
            if !mask[k] {
                for a in 0..3 {
                    res[3 * k + a] = 0.0;
                }
                continue;
            }
            let sw = w.sqrt();
            let x = dynm.marker_position(mi);
            let e = markers.positions[fi][f];
            for a in 0..3 {
                res[3 * k + a] = sw * (e[a] - x[a]);
            }
            if let Some(jm) = jac.as_deref_mut() {
                for &ji in &chains[k] {
                    let jt = &model.joints[ji];
                    let js = &dynm.joints[ji];
                    let rel: Vector3<f64> = x - js.origin;
                    for (slot, &c) in jt.coordinates.iter().enumerate().take(6) {
                        let Some((cc, dq)) = link[c] else { continue };
                        let d = js.jw[slot].cross(&rel) + js.jv[slot];
                        for a in 0..3 {
                            // r = √w (e − x): ∂r/∂q = −√w ∂x/∂q.
                            jm[(3 * k + a, cc)] -= sw * dq * d[a];
                        }
                    }
                }
            }
        }
        let base = 3 * used.len();
        for (i, &(c, w, v)) in ctasks.iter().enumerate() {
            let sw = w.sqrt();
            res[base + i] = sw * (v - q[c]);
            if let Some(jm) = jac.as_deref_mut() {
                if let Some((cc, dq)) = link[c] {
                    jm[(base + i, cc)] -= sw * dq;
                }
            }
        }
        res.norm_squared()
    }

    let project = |q: &mut [f64]| {
        for (c, co) in model.coordinates.iter().enumerate() {
            if co.locked {
                q[c] = co.default_value;
            } else if co.clamped && dependent_of[c].is_none() {
                q[c] = q[c].clamp(co.range[0], co.range[1]);
            }
        }
        // Couplers (twice, for a coupler whose independent coordinate is itself dependent).
        for _ in 0..2 {
            for cp in &model.couplers {
                if !model.coordinates[cp.dependent].locked {
                    q[cp.dependent] = cp.eval(q[cp.independent]).0;
                }
            }
        }
    };
    project(&mut q);

    for &f in &frames {
        let mut wsum = 0.0;
        let mut nvalid = 0;
        for (k, &(_, fi, w)) in used.iter().enumerate() {
            let p = markers.positions[fi][f];
            mask[k] = p.iter().all(|v| v.is_finite());
            if mask[k] {
                wsum += w;
                nvalid += 1;
            }
        }
        if 3 * nvalid + ctasks.len() < nfree {
            return Err(data_err(format!(
                "frame {} (t = {} s): only {nvalid} of the {nm} task markers have data; \
                 {nfree} coordinates cannot be determined",
                markers.frame_numbers[f], markers.time[f]
            )));
        }
        let mut lambda = 1e-3;
        update_links(&q, &mut link);
        let mut cost = evaluate(
            &mut dynm,
            &q,
            &zeros,
            &used,
            &mask,
            markers,
            f,
            &ctasks,
            &chains,
            &link,
            &mut res,
            Some(&mut jac),
        );
        let mut iters = 0;
        let mut converged = false;
        // The first frame starts from the default pose, the others from the previous frame.
        let cap = if f == frames[0] { opts.max_iterations.saturating_mul(10) } else { opts.max_iterations };
        while iters < cap {
            iters += 1;
            jac.tr_mul_to(&jac, &mut jtj);
            jac.tr_mul_to(&res, &mut jtr);
            // Active bounds: a clamped coordinate at a bound whose descent direction points
            // out of the range is held there this iteration (projected steps alone crawl).
            for (k, &c) in free.iter().enumerate() {
                let co = &model.coordinates[c];
                let g = -jtr[k];
                frozen[k] = co.clamped
                    && ((q[c] <= co.range[0] + 1e-12 && g < 0.0)
                        || (q[c] >= co.range[1] - 1e-12 && g > 0.0));
            }
            // Gauss–Newton direction for min ‖r(q)‖²: (JᵀJ + λ diag) δ = −Jᵀr.
            let mut accepted = false;
            let mut step_norm = 0.0;
            for _ in 0..30 {
                amat.copy_from(&jtj);
                // Marquardt's scaling by diag(JᵀJ), floored so that directions the markers
                // barely determine are damped too (else they take huge, rejected steps).
                let floor = 1e-6 * (0..nfree).map(|i| jtj[(i, i)]).fold(1e-12, f64::max);
                for i in 0..nfree {
                    amat[(i, i)] += lambda * jtj[(i, i)].max(floor);
                    delta[i] = -jtr[i];
                }
                for i in (0..nfree).filter(|&i| frozen[i]) {
                    for k in 0..nfree {
                        amat[(i, k)] = 0.0;
                        amat[(k, i)] = 0.0;
                    }
                    amat[(i, i)] = 1.0;
                    delta[i] = 0.0;
                }
                if !cholesky_solve(&mut amat, &mut delta) {
                    lambda *= 10.0;
                    continue;
                }
                q_try.copy_from_slice(&q);
                for (k, &c) in free.iter().enumerate() {
                    q_try[c] += delta[k];
                }
                project(&mut q_try);
                step_norm = free
                    .iter()
                    .map(|&c| (q_try[c] - q[c]).abs())
                    .fold(0.0, f64::max);
                let c_try = evaluate(
                    &mut dynm,
                    &q_try,
                    &zeros,
                    &used,
                    &mask,
                    markers,
                    f,
                    &ctasks,
                    &chains,
                    &link,
                    &mut res_try,
                    None,
                );
                if c_try <= cost {
                    let rel = (cost - c_try) / cost.max(1e-300);
                    q.copy_from_slice(&q_try);
                    update_links(&q, &mut link);
                    cost = evaluate(
                        &mut dynm,
                        &q,
                        &zeros,
                        &used,
                        &mask,
                        markers,
                        f,
                        &ctasks,
                        &chains,
                        &link,
                        &mut res,
                        Some(&mut jac),
                    );
                    lambda = (lambda * 0.1).max(1e-12);
                    accepted = true;
                    if rel < 1e-14 {
                        converged = true;
                    }
                    break;
                }
                lambda *= 10.0;
                if step_norm < opts.tolerance {
                    break;
                }
            }
            if !accepted || step_norm < opts.tolerance || converged {
                // No decrease possible at machine precision: a (local) minimum.
                converged = true;
                break;
            }
        }
        if !converged {
            return Err(data_err(format!(
                "frame {} (t = {} s): IK did not converge in {} iterations (cost {cost:e} m²)",
                markers.frame_numbers[f], markers.time[f], cap
            )));
        }
        // Errors.
        let mut se = 0.0;
        let mut worst = (0.0, String::new());
        for (k, &(mi, _, w)) in used.iter().enumerate() {
            if !mask[k] {
                continue;
            }
            let e2 = (0..3).map(|a| res[3 * k + a].powi(2)).sum::<f64>() / w;
            se += w * e2;
            if e2.sqrt() > worst.0 {
                worst = (e2.sqrt(), model.markers[mi].name.clone());
            }
        }
        out.time.push(frame_time(f));
        for c in 0..nc {
            out.q[c].push(q[c]);
        }
        out.rms_error.push((se / wsum.max(1e-300)).sqrt());
        out.max_error.push(worst);
        out.iterations.push(iters);
    }
    Ok(out)
}

/// In-place Cholesky factorisation of the symmetric positive definite `a` and solution of
/// `a x = b` (b overwritten by x). Returns false if `a` is not positive definite.
fn cholesky_solve(a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
    let n = a.nrows();
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if !(d > 0.0) {
            return false;
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[(i, k)] * b[k];
        }
        b[i] = s / a[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[(k, i)] * b[k];
        }
        b[i] = s / a[(i, i)];
    }
    true
}
