//! `myodyn run STUDY.toml`: read the study's files, analyse, write the outputs.

use crate::output::{self, OutputOptions};
use crate::planar::{analyse, apply_overrides, Formulation, GroundReaction, PlanarResult, PlanarTrial, Processing};
use crate::study::{Cutoff, ForcesSection, Study};
use myodyn_mocap::{MarkerSet, Storage};
use myodyn_report::OutputSet;
use crate::{Context, Result};
use myodyn_model::builtin;
use myodyn_model::PlanarSpec;
use myodyn_signal::DiffScheme;
use serde_json::json;
use std::path::Path;

/// Read the study's marker file (TRC, C3D, or a headerless table with `[markers] columns`).
pub fn read_markers(study: &Study) -> Result<MarkerSet> {
    let path = &study.markers.file;
    let is_c3d = path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("c3d"));
    Ok(if let Some(cols) = &study.markers.columns {
        let rate = study.markers.rate_hz.ok_or_else(|| err!(Study, "[markers] columns given: rate_hz (Hz) is needed too"))?;
        myodyn_mocap::columns::read_markers(path, cols, rate)?
    } else if is_c3d {
        myodyn_mocap::c3d::read(path).and_then(|c| c.to_marker_set())?
    } else {
        myodyn_mocap::trc::read(path)?
    })
}

/// Read the study's ground-reaction table (.mot/.sto, or a headerless table with
/// `[forces] columns`).
pub fn read_forces(fs: &ForcesSection) -> Result<Storage> {
    Ok(match &fs.columns {
        Some(cols) => {
            let rate = fs.rate_hz.ok_or_else(|| err!(Study, "[forces] columns given: rate_hz (Hz) is needed too"))?;
            myodyn_mocap::columns::read_storage(&fs.file, cols, rate)?
        }
        None => myodyn_mocap::sto::read(&fs.file)?,
    })
}

/// Read the study's marker file into landmark trajectories in the model plane.
pub fn load_trial(study: &Study, spec: &PlanarSpec) -> Result<(PlanarTrial, serde_json::Value)> {
    planar_trial(study, spec, &read_markers(study)?)
}

/// `(study's [markers] and [lab], model landmarks, marker trajectories) => (landmark
/// trajectories in the model plane over the [time] window, gaps filled if asked; facts)`.
pub fn planar_trial(study: &Study, spec: &PlanarSpec, ms: &MarkerSet) -> Result<(PlanarTrial, serde_json::Value)> {
    let (mut t, info, w) = planar_trial_padded(study, spec, ms)?;
    if w != (0..t.time.len()) {
        t.time = t.time[w.clone()].to_vec();
        for l in &mut t.landmarks {
            *l = l[w.clone()].to_vec();
        }
    }
    Ok((t, info))
}

/// [`planar_trial`] with a `[time]` window padded: the trial holds the window and the complete
/// frames (every landmark present) around it, up to the recording's ends or its first
/// incomplete frame, so that the low-pass filter and the differences see the trial as they
/// would without the window (no filter edge at the window's ends); the range gives the
/// window's frames in the trial (the whole trial without a window).
pub fn planar_trial_padded(study: &Study, spec: &PlanarSpec, ms: &MarkerSet) -> Result<(PlanarTrial, serde_json::Value, std::ops::Range<usize>)> {
    let path = &ms.source;
    let names = spec.landmarks();
    for k in study.markers.landmarks.keys() {
        if !names.contains(k) {
            bail!("[markers] landmarks: model '{}' has no landmark '{k}'; its landmarks are: {}", spec.name, names.join(", "));
        }
    }
    // A landmark sample exactly at the origin (0, 0, 0) in a trajectory that has data elsewhere
    // is a gap written as zeros by the exporter, not a position: it is read as missing (then
    // cut at the trial's edges, filled with max_gap, or an error naming the frame).
    let mut zero_warnings: Vec<String> = Vec::new();
    let mut zeroed: Option<MarkerSet> = None;
    for n in &names {
        let Some(label) = study.markers.landmarks.get(n) else { continue };
        let Some(k) = ms.index_of(label) else { continue };
        let p = &ms.positions[k];
        let zeros = myodyn_mocap::markers::zero_filled_frames(p);
        if zeros.is_empty() {
            continue;
        }
        zero_warnings.push(format!(
            "markers: {}: marker '{label}' (landmark '{n}') is exactly at the origin (0, 0, 0) in {} of {} frames (first at frame {}): read as missing (a gap the exporter wrote as zeros)",
            path.display(), zeros.len(), p.len(), ms.frame_numbers[zeros[0]]
        ));
        let z = zeroed.get_or_insert_with(|| ms.clone());
        for f in zeros {
            z.positions[k][f] = [f64::NAN; 3];
        }
    }
    let ms: &MarkerSet = zeroed.as_ref().unwrap_or(ms);
    let mut frames: Vec<usize> = (0..ms.n_frames()).collect();
    if let Some(w) = &study.time {
        let (a, b) = (w.start.unwrap_or(f64::NEG_INFINITY), w.end.unwrap_or(f64::INFINITY));
        frames.retain(|&f| ms.time[f] >= a - 1e-9 && ms.time[f] <= b + 1e-9);
        if frames.is_empty() {
            bail!("[time] start = {a}, end = {b}: no frame of {} lies in that window ({} to {} s)", path.display(), ms.time[0], ms.time[ms.n_frames() - 1]);
        }
        let (t0, t1) = (ms.time[0], ms.time[ms.n_frames() - 1]);
        let tol = 0.5 / ms.rate_hz;
        if (w.start.is_some() && a < t0 - tol) || (w.end.is_some() && b > t1 + tol) {
            zero_warnings.push(format!("[time] start = {a}, end = {b} reaches beyond {}'s {t0} to {t1} s: the analysed window is {} to {} s", path.display(), ms.time[frames[0]], ms.time[frames[frames.len() - 1]]));
        }
    }
    // Without a [time] window, frames at the start or end of the trial where a landmark is
    // missing (a C3D whose model outputs stop before the recording does) are left out, with a
    // warning naming them; a gap inside stays an error (or is filled with max_gap).
    let mut edge_warnings: Vec<String> = zero_warnings;
    if study.time.is_none() {
        let complete = |f: usize| names.iter().all(|n| study.markers.landmarks.get(n).and_then(|l| ms.marker(l).ok()).is_none_or(|t| t[f].iter().all(|c| c.is_finite())));
        if let (Some(a), Some(b)) = (frames.iter().position(|&f| complete(f)), frames.iter().rposition(|&f| complete(f))) {
            if a > 0 || b + 1 < frames.len() {
                let cut: Vec<usize> = frames[..a].iter().chain(&frames[b + 1..]).copied().collect();
                let which: Vec<String> = names.iter().filter_map(|n| {
                    let l = study.markers.landmarks.get(n)?;
                    let t = ms.marker(l).ok()?;
                    cut.iter().any(|&f| !t[f].iter().all(|c| c.is_finite())).then(|| format!("'{l}' (landmark '{n}')"))
                }).collect();
                let (first, last) = (a, frames.len() - 1 - b);
                let where_ = match (first, last) {
                    (0, l) => format!("the last {l} frames"),
                    (f, 0) => format!("the first {f} frames"),
                    (f, l) => format!("the first {f} and the last {l} frames"),
                };
                edge_warnings.push(format!(
                    "markers: {}: {} missing in {where_} of the trial; the analysed window is frames {}..{} ({:.4} to {:.4} s)",
                    path.display(), which.join(", "), ms.frame_numbers[frames[a]], ms.frame_numbers[frames[b]], ms.time[frames[a]], ms.time[frames[b]]
                ));
                frames = frames[a..=b].to_vec();
            }
        }
    }
    // the window padded with the complete frames around it (see planar_trial_padded)
    let mut window = 0..frames.len();
    if study.time.is_some() {
        let complete = |f: usize| names.iter().all(|n| study.markers.landmarks.get(n).and_then(|l| ms.marker(l).ok()).is_none_or(|t| t[f].iter().all(|c| c.is_finite())));
        let (mut a, mut b) = (frames[0], frames[frames.len() - 1]);
        while a > 0 && complete(a - 1) {
            a -= 1;
        }
        while b + 1 < ms.n_frames() && complete(b + 1) {
            b += 1;
        }
        window = (frames[0] - a)..(frames[0] - a + frames.len());
        frames = (a..=b).collect();
    }
    // 3D trajectories of the model's landmarks over the window, gaps filled if asked
    let mut labels = Vec::new();
    let mut traj3: Vec<Vec<[f64; 3]>> = Vec::new();
    let mut filled = serde_json::Map::new();
    for n in &names {
        let label = study.markers.landmarks.get(n).ok_or_else(|| err!("[markers] landmarks: no marker given for the model's landmark '{n}' (model '{}' needs: {})", spec.name, names.join(", ")))?;
        let traj = ms.marker(label).map_err(|e| err!("[markers] landmark '{n}': {e}"))?;
        let mut v: Vec<[f64; 3]> = frames.iter().map(|&f| traj[f]).collect();
        if let Some(max_gap) = study.markers.max_gap {
            for c in 0..3 {
                let x: Vec<f64> = v.iter().map(|p| p[c]).collect();
                if x.iter().any(|a| a.is_nan()) {
                    let g = myodyn_signal::fill_gaps_spline(&x, max_gap).map_err(|e| match e {
                        // the file's frame numbers, not the window's sample indices
                        myodyn_signal::SignalError::GapNotFillable { start, end, len, reason } => err!("{}: marker '{label}' (landmark '{n}'): gap of {len} missing frames, frames {} to {} (t = {} to {} s), cannot be filled: {reason}",
                            path.display(), ms.frame_numbers[frames[start]], ms.frame_numbers[frames[end]], ms.time[frames[start]], ms.time[frames[end]]),
                        e => err!("{}: marker '{label}' (landmark '{n}'): {e}", path.display()),
                    })?;
                    if c == 0 {
                        filled.insert(label.clone(), json!(g.filled.iter().map(|(a, b)| [ms.frame_numbers[frames[*a]], ms.frame_numbers[frames[*b]]]).collect::<Vec<_>>()));
                    }
                    for (p, val) in v.iter_mut().zip(g.values) {
                        p[c] = val;
                    }
                }
            }
        }
        traj3.push(v);
        labels.push(label.clone());
    }
    // plausibility: segment lengths against adult ranges (units), rigid segments, the cut-off
    let mut check_warnings: Vec<String> = edge_warnings;
    // the side: landmark labels that all carry the other side's prefix (Plug-in Gait / CGM
    // style, `LKJC_…`, `LTOE` for a right leg) are most likely that side's markers
    let side = study.model.side.as_deref().unwrap_or("right");
    let prefixed = |c: char| labels.iter().all(|l: &String| {
        let b = l.rsplit(':').next().unwrap_or(l).as_bytes();
        b.len() >= 3 && b[0] == c as u8 && b[1].is_ascii_uppercase() && b[2].is_ascii_uppercase()
    });
    if !labels.is_empty() && ((side == "right" && prefixed('L')) || (side == "left" && prefixed('R'))) {
        let other = if side == "right" { "left" } else { "right" };
        check_warnings.push(format!("markers: every landmark label ({}) has the {other} side's prefix, but [model] side = \"{side}\"{}: the results are the {side} side's only if those markers are; else set side = \"{other}\"",
            labels.join(", "), if study.model.side.is_none() { " (the default)" } else { "" }));
    }
    let frame_numbers: Vec<i64> = frames[window.clone()].iter().map(|&f| ms.frame_numbers[f]).collect();
    for seg in &spec.segments {
        let range = match seg.name.as_str() {
            "thigh" => myodyn_lab::checks::THIGH,
            "shank" => myodyn_lab::checks::SHANK,
            "foot" => myodyn_lab::checks::FOOT,
            _ => continue,
        };
        let (Some(a), Some(b)) = (names.iter().position(|n| *n == seg.proximal), names.iter().position(|n| *n == seg.distal)) else { continue };
        let sm = myodyn_lab::checks::SegmentMarkers { file: path, a: &labels[a], b: &labels[b], pa: &traj3[a][window.clone()], pb: &traj3[b][window.clone()], frame_numbers: &frame_numbers };
        match myodyn_lab::checks::segment_length(&sm, &range) {
            Ok(Some(w)) => check_warnings.push(w.to_string()),
            Ok(None) => {}
            Err(e) => bail!(Check, "{e}; nothing was written (check the file's units: a TRC header saying mm for data in metres gives lengths 1000× too short)"),
        }
        if let Ok(Some(w)) = myodyn_lab::checks::rigid_length_variation(&sm, &seg.name, 0.05) {
            check_warnings.push(w.to_string());
        }
    }
    // the up axis: along it the hip must be above the ankle
    if let (Some(h), Some(a)) = (names.iter().position(|n| n == "hip"), names.iter().position(|n| n == "ankle")) {
        let up = if study.planar_plane() == "xy" { 1 } else { 2 };
        let mut d: Vec<f64> = traj3[h].iter().zip(&traj3[a]).map(|(p, q)| p[up] - q[up]).filter(|x| x.is_finite()).collect();
        d.sort_by(|x, y| x.total_cmp(y));
        if let Some(&med) = d.get(d.len() / 2) {
            if med < 0.1 {
                let axis = ["x", "y", "z"][up];
                let other: Vec<String> = (0..3).filter(|&c| c != up).filter_map(|c| {
                    let mut e: Vec<f64> = traj3[h].iter().zip(&traj3[a]).map(|(p, q)| p[c] - q[c]).filter(|x| x.is_finite()).collect();
                    e.sort_by(|x, y| x.total_cmp(y));
                    e.get(e.len() / 2).filter(|m| m.abs() > 0.2).map(|m| format!("{}{}", if *m > 0.0 { "+" } else { "-" }, ["x", "y", "z"][c]))
                }).collect();
                bail!(Check, "{}: the vertical axis: along +{axis} (the study's [lab] vertical) the hip marker '{}' is not above the ankle marker '{}' (median height difference {med:.3} m; expected about 0.8 m){}; nothing was written",
                    path.display(), labels[h], labels[a], if other.is_empty() { String::new() } else { format!(": the file's up axis is probably {} (set [lab] vertical)", other.join(" or ")) });
            }
        }
    }
    if let Cutoff::Hz(fc) = study.markers.cutoff_hz {
        if fc >= 0.5 * ms.rate_hz {
            bail!(Study, "[markers] cutoff_hz = {fc}: at or above the Nyquist frequency of {} ({} Hz sampling); expected below {} Hz", path.display(), ms.rate_hz, 0.5 * ms.rate_hz);
        }
    }
    let mut landmarks: Vec<Vec<[f64; 2]>> = Vec::new();
    let plane = study.planar_plane();
    let mut plane_info = json!(plane);
    match plane {
        "sagittal" => {
            for (k, v) in traj3.iter().enumerate() {
                if let Some(f) = v.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
                    bail!("{}: marker '{}' (landmark '{}') is missing at frame {} (t = {} s); fill the gap first (e.g. [markers] max_gap)", path.display(), labels[k], names[k], ms.frame_numbers[frames[f]], ms.time[frames[f]]);
                }
            }
            let sp = myodyn_kinematics::sagittal_projection(&traj3, 0, [0.0, 0.0, 1.0]).map_err(|e| err!("{}: sagittal projection: {e}", path.display()))?;
            plane_info = json!({"plane": "sagittal", "forward": sp.forward, "up": sp.up, "reference_landmark": names[0]});
            landmarks = sp.points;
        }
        p => {
            let vert = if p == "xz" { 2 } else { 1 };
            for (k, v) in traj3.iter().enumerate() {
                let mut out = Vec::with_capacity(v.len());
                for (i, p) in v.iter().enumerate() {
                    if !(p[0].is_finite() && p[vert].is_finite()) {
                        bail!("{}: marker '{}' (landmark '{}') is missing at frame {} (t = {} s); fill the gap first (e.g. [markers] max_gap)", path.display(), labels[k], names[k], ms.frame_numbers[frames[i]], ms.time[frames[i]]);
                    }
                    out.push([p[0], p[vert]]);
                }
                landmarks.push(out);
            }
        }
    }
    let time: Vec<f64> = frames.iter().map(|&f| ms.time[f]).collect();
    let mut info = json!({"file": path.display().to_string(), "rate_hz": ms.rate_hz, "units_in_file": ms.file_units, "plane": plane_info, "gaps_filled_frames": filled,
        "landmarks": names.iter().zip(&labels).map(|(n, l)| (n.clone(), json!(l))).collect::<serde_json::Map<_,_>>(), "check_warnings": check_warnings});
    if study.time.is_some() {
        info["time_window"] = json!({"analysed_s": [time[window.start], time[window.end - 1]], "padding_frames": [window.start, time.len() - window.end],
            "rule": "the markers (and forces) are filtered and differentiated over the window and the complete frames around it, then cut to the window: the results inside it are the whole trial's"});
    }
    Ok((PlanarTrial { source: path.display().to_string(), rate_hz: ms.rate_hz, time, landmarks, labels }, info, window))
}

/// Read the ground reaction and bring it to the marker frames.
pub fn load_ground(study: &Study, spec: &PlanarSpec, time: &[f64]) -> Result<(GroundReaction, serde_json::Value)> {
    let fs = study.forces.as_ref().ok_or_else(|| err!(Study, "no [forces] section"))?;
    planar_ground(study, spec, time, &read_forces(fs)?)
}

/// `(study's [forces], model, marker times, ground-reaction table) => (the ground reaction on
/// the study's segment in the model plane, filtered and resampled to the marker times; facts)`.
pub fn planar_ground(study: &Study, spec: &PlanarSpec, time: &[f64], st: &Storage) -> Result<(GroundReaction, serde_json::Value)> {
    let fs = study.forces.as_ref().ok_or_else(|| err!(Study, "no [forces] section"))?;
    let seg_name = fs.segment.as_deref().unwrap_or("foot");
    let segment = spec.segments.iter().position(|s| s.name == seg_name).ok_or_else(|| {
        err!(Study, "[forces] segment = \"{}\": model '{}' has no such segment; its segments are: {}", seg_name, spec.name, spec.segments.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", "))
    })?;
    let prefix = fs.prefix.as_deref().unwrap_or("ground_force");
    let plate_y = fs.plate_y.unwrap_or(0.0);
    let threshold_n = study.threshold_n();
    let cutoff = study.forces_cutoff();
    let order = study.markers.order;
    let v = if study.planar_plane() == "xz" { "z" } else { "y" };
    let col = |suffix: &str| -> Result<Vec<f64>> { Ok(st.column(&format!("{prefix}_{suffix}")).map_err(|e| err!(Input, "[forces] {e}"))?.to_vec()) };
    let fx = col("vx")?;
    let fy = col(&format!("v{v}"))?;
    let px = col("px")?;
    let py = match st.column(&format!("{prefix}_p{v}")) {
        Ok(c) => c.to_vec(),
        Err(_) => vec![plate_y; st.n_rows()],
    };
    let mz = match &fs.free_moment {
        Some(c) => st.column(c).map_err(|e| err!("[forces] free_moment: {e}"))?.to_vec(),
        None => vec![0.0; st.n_rows()],
    };
    let (t0, t1) = (st.time[0], st.time[st.n_rows() - 1]);
    let mut check_warnings: Vec<String> = Vec::new();
    // disjoint time ranges: an error; partial coverage: a warning, no load outside it
    let covered: Vec<bool> = time.iter().map(|&t| t >= t0 - 1e-6 && t <= t1 + 1e-6).collect();
    if !covered.iter().any(|&c| c) {
        bail!(Check, "{}: the forces span {t0:.4} to {t1:.4} s but the markers {:.4} to {:.4} s: the time ranges do not overlap (expected the same trial); nothing was written", st.source.display(), time[0], time[time.len() - 1]);
    }
    if covered.iter().any(|&c| !c) {
        check_warnings.push(format!("forces: {} spans {t0:.4} to {t1:.4} s, only part of the analysed {:.4} to {:.4} s: no ground reaction is applied outside it", st.source.display(), time[0], time[time.len() - 1]));
    }
    for (name, c) in [("vx", &fx), ("vy", &fy), ("px", &px)] {
        if let Some(i) = c.iter().position(|x| !x.is_finite()) {
            bail!(Input, "{}: column '{prefix}_{name}' is not a number at row {} (t = {} s)", st.source.display(), i + 1, st.time[i]);
        }
    }
    let rate = (st.n_rows() - 1) as f64 / (t1 - t0);
    if let Cutoff::Hz(fc) = cutoff {
        if fc >= 0.5 * rate {
            bail!(Study, "[forces] cutoff_hz = {fc}: at or above the Nyquist frequency of {} ({rate} Hz sampling)", st.source.display());
        }
    }
    let filt = |x: Vec<f64>| -> Result<Vec<f64>> {
        match cutoff {
            Cutoff::None => Ok(x),
            Cutoff::Hz(fc) => myodyn_signal::lowpass_zero_lag(&x, rate, fc, order).map_err(|e| err!("{}: filtering forces: {e}", st.source.display())),
            Cutoff::Residual => bail!("[forces] cutoff_hz = \"residual\" is not supported for forces: give a number or \"none\""),
        }
    };
    let clamped: Vec<f64> = time.iter().map(|&t| t.clamp(t0, t1)).collect();
    let rs = |x: &[f64]| myodyn_signal::resample_linear(&st.time, x, &clamped).map_err(|e| err!("{}: resampling to the marker frames: {e}", st.source.display()));
    let zero_outside = |mut v: Vec<f64>| {
        for (x, &c) in v.iter_mut().zip(&covered) {
            if !c {
                *x = 0.0;
            }
        }
        v
    };
    let peak = fy.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (fxr, fyr, pxr, pyr, mzr) = if matches!(cutoff, Cutoff::Hz(_)) {
        // Filtered forces: the CoP is undefined outside contact (and jumps there), so it is not
        // filtered; the load is filtered as force and moment about the origin (M_o = p × F + the
        // free moment), which is what the plate measures, and applied at the CoP held at its
        // nearest in-contact value with the free moment that keeps M_o exact. The smeared
        // contact edges then keep their lever arm instead of acting at the table's 0 CoP.
        let on: Vec<bool> = fy.iter().map(|&f| f > threshold_n).collect();
        let mo: Vec<f64> = (0..fx.len()).map(|i| px[i] * fy[i] - py[i] * fx[i] + mz[i]).collect();
        // the nearest in-contact sample of every sample (itself when in contact)
        let n = on.len();
        let mut prev = vec![None; n];
        let mut next = vec![None; n];
        for i in 0..n {
            prev[i] = if on[i] { Some(i) } else if i > 0 { prev[i - 1] } else { None };
        }
        for i in (0..n).rev() {
            next[i] = if on[i] { Some(i) } else if i + 1 < n { next[i + 1] } else { None };
        }
        let nearest: Vec<usize> = (0..n)
            .map(|i| match (prev[i], next[i]) {
                (Some(a), Some(b)) => if i - a <= b - i { a } else { b },
                (Some(a), None) => a,
                (None, Some(b)) => b,
                (None, None) => i,
            })
            .collect();
        let hold = |p: &[f64]| -> Vec<f64> { nearest.iter().map(|&k| p[k]).collect() };
        let (pxh, pyh) = (hold(&px), hold(&py));
        let (fx, fy, mo) = (filt(fx)?, filt(fy)?, filt(mo)?);
        let (fxr, fyr, mor, pxr, pyr) = (zero_outside(rs(&fx)?), zero_outside(rs(&fy)?), zero_outside(rs(&mo)?), rs(&pxh)?, rs(&pyh)?);
        let mzr: Vec<f64> = (0..fxr.len()).map(|k| mor[k] - (pxr[k] * fyr[k] - pyr[k] * fxr[k])).collect();
        (fxr, fyr, pxr, pyr, mzr)
    } else {
        let (fx, fy, mz) = (filt(fx)?, filt(fy)?, filt(mz)?);
        (zero_outside(rs(&fx)?), zero_outside(rs(&fy)?), rs(&px)?, rs(&py)?, zero_outside(rs(&mz)?))
    };
    let contact: Vec<bool> = fyr.iter().zip(&covered).map(|(&f, &c)| c && f > threshold_n).collect();
    if !contact.iter().any(|&c| c) {
        bail!(Check, "{}: [forces] is given but the vertical force never exceeds threshold_n = {threshold_n} N in the analysed window (its largest value is {peak:.1} N): no contact at all (wrong column, units or vertical axis?); nothing was written", st.source.display());
    }
    let g = GroundReaction {
        segment,
        force: fxr.iter().zip(&fyr).map(|(a, b)| [*a, *b]).collect(),
        cop: pxr.iter().zip(&pyr).map(|(a, b)| [*a, *b]).collect(),
        moment: mzr,
        contact,
        threshold_n,
        source: st.source.display().to_string(),
    };
    let info = json!({"file": st.source.display().to_string(), "rate_hz": rate, "cutoff_hz": match cutoff { Cutoff::Hz(f) => json!(f), _ => json!("none") },
        "resampling": "linear interpolation to the marker times", "threshold_n": threshold_n, "check_warnings": check_warnings});
    Ok((g, info))
}

/// Resolve the built-in spec of a study with its overrides.
pub fn study_spec(study: &Study) -> Result<PlanarSpec> {
    let mut spec = builtin::builtin(&study.model.builtin).ok_or_else(|| err!("[model] builtin = \"{}\": unknown model; built-in models are: {}", study.model.builtin, builtin::BUILTIN_NAMES.join(", ")))?;
    apply_overrides(&mut spec, &study.model.segments)?;
    if let Some(g) = study.model.gravity {
        spec.gravity = g;
    }
    Ok(spec)
}

/// What the planar leg's run computed (before anything is written).
pub struct LegRun {
    /// Inverse dynamics.
    pub result: PlanarResult,
    /// The ground reaction used, if any.
    pub ground: Option<GroundReaction>,
    /// `[forward]`: the round trip.
    pub forward: Option<crate::forward::ForwardRun>,
    /// `[muscles]`: the muscle stage.
    pub muscles: Option<crate::muscles::MuscleRun>,
    /// Facts for summary.json.
    pub facts: serde_json::Value,
    /// Body mass used (kg).
    pub mass_kg: f64,
    /// Where the body mass came from (None: the study).
    pub body_mass_source: Option<String>,
    /// Warnings of the stages (lab frame, plates to feet, checks).
    pub warnings: Vec<String>,
    /// The trial's gait-event inputs (markers in the analysis frame, C3D events, plates).
    pub gait_ctx: Option<crate::lab_trial::GaitContext>,
}

/// `(study, trial in memory: marker trajectories and, with [forces], the ground-reaction table)
/// => (inverse dynamics, the round trip and the muscle stage the study asks for)`. Nothing is
/// read from or written to files (`study_path` only names the study in messages).
pub fn analyse_leg(study: &Study, study_path: &Path, markers: &MarkerSet, forces: Option<&Storage>) -> Result<LegRun> {
    let spec = study_spec(study)?;
    let (trial, marker_info, window) = planar_trial_padded(study, &spec, markers)?;
    let (ground, force_info) = match (&study.forces, forces) {
        (Some(_), Some(st)) => {
            let (g, i) = planar_ground(study, &spec, &trial.time, st)?;
            (Some(g), i)
        }
        (Some(_), None) => bail!(Study, "{}: [forces] is given but no ground-reaction table was passed", study_path.display()),
        (None, _) => (None, json!(null)),
    };
    if let (Some(g), Some(fs)) = (&ground, &study.forces) {
        cop_near_the_segment(&spec, &trial, g, fs)?;
    }
    let mut warnings: Vec<String> = Vec::new();
    for f in [&marker_info, &force_info] {
        if let Some(w) = f.get("check_warnings").and_then(|w| w.as_array()) {
            warnings.extend(w.iter().filter_map(|x| x.as_str().map(str::to_string)));
        }
    }
    let mut facts = json!({"study": study_path.display().to_string(), "markers": marker_info, "forces": force_info});
    let (cutoff, residual_info) = match study.markers.cutoff_hz {
        Cutoff::None => (None, None),
        Cutoff::Hz(f) => (Some(f), None),
        Cutoff::Residual => {
            // Winter's residual analysis on every landmark coordinate; one cut-off for all
            // (the largest, so that no signal is over-smoothed), reported per signal.
            let mut per = serde_json::Map::new();
            let mut fc_max: f64 = 0.0;
            for (k, traj) in trial.landmarks.iter().enumerate() {
                for (c, axis) in ["x", "y"].iter().enumerate() {
                    let x: Vec<f64> = traj.iter().map(|p| p[c]).collect();
                    let ra = myodyn_signal::residual_analysis(&x, trial.rate_hz, &myodyn_signal::ResidualOptions { order: study.markers.order, ..Default::default() })
                        .map_err(|e| err!("residual analysis of marker '{}' {axis}: {e}", trial.labels[k]))?;
                    per.insert(format!("{}_{axis}", trial.labels[k]), json!(ra.cutoff_hz));
                    fc_max = fc_max.max(ra.cutoff_hz);
                }
            }
            (Some(fc_max), Some(json!({"per_signal_hz": per, "used_hz": fc_max, "rule": "largest of the per-signal cut-offs"})))
        }
    };
    let differences = study.inverse_dynamics.as_ref().and_then(|i| i.differences.clone()).unwrap_or_else(|| "central3".into());
    let scheme = if differences == "central5" { DiffScheme::Central5 } else { DiffScheme::Central3 };
    let proc_ = Processing { marker_cutoff_hz: cutoff, order: study.markers.order, scheme };
    facts["filter"] = json!({"markers_cutoff_hz": cutoff, "order": proc_.order, "design": "Butterworth low-pass of the given order run forward and backward (scipy filtfilt equivalent, odd padding)", "residual_analysis": residual_info,
        "differences": differences});
    let formulation = Formulation::parse(&study.formulation())?;
    let mass = study.subject.mass_kg.ok_or_else(|| err!(Study, "{}: [subject] mass_kg is required for builtin = \"leg3\"", study_path.display()))?;
    let mut r = analyse(&spec, mass, &trial, ground.as_ref(), formulation, &proc_).with_context(|| format!("analysing {}", study_path.display()))?;
    // a [time] window's padding (planar_trial_padded) is cut off here: everything after sees
    // the window's frames only
    let mut ground = ground;
    if window != (0..trial.time.len()) {
        r.time = r.time[window.clone()].to_vec();
        r.loads = r.loads[window.clone()].to_vec();
        r.kin = r.kin[window.clone()].to_vec();
        r.contact = r.contact[window.clone()].to_vec();
        if let Some(g) = ground.as_mut() {
            g.force = g.force[window.clone()].to_vec();
            g.cop = g.cop[window.clone()].to_vec();
            g.moment = g.moment[window.clone()].to_vec();
            g.contact = g.contact[window.clone()].to_vec();
        }
    }
    // [forward] (issue 5) and [muscles] (issue 4): computed before anything is written.
    let forward = match &study.forward {
        Some(fs) => Some(crate::forward::run_forward(fs, &r, ground.as_ref()).with_context(|| format!("[forward] of {}", study_path.display()))?),
        None => None,
    };
    let muscles = match &study.muscles {
        Some(ms) => Some(crate::muscles::run_muscles(ms, study, study_path, &r, &proc_, &facts["markers"]["plane"]).with_context(|| format!("[muscles] of {}", study_path.display()))?),
        None => None,
    };
    if let Some(m) = &muscles {
        facts["muscles"] = m.summary(&r, study.plots());
    }
    // plausibility of the results: a moment above 5 N·m/kg or a vertical ground reaction above
    // 3 body weights is possible (a jump, a sprint) but not in walking: said, not refused
    for (j, seg) in r.model.segments.iter().enumerate() {
        if let Some((f, m)) = r.loads.iter().enumerate().map(|(f, l)| (f, l.torque[j].abs())).max_by(|a, b| a.1.total_cmp(&b.1)) {
            if m / mass > 5.0 {
                warnings.push(format!("results: {} moment reaches {:.0} N·m = {:.1} N·m/kg at t = {:.4} s (frame {} of the analysis), above the 5 N·m/kg of walking: check the side, the plate assignment and the units", seg.joint, m, m / mass, r.time[f], f + 1));
            }
        }
    }
    if let Some(g) = &ground {
        if let Some((f, fy)) = g.force.iter().enumerate().map(|(f, v)| (f, v[1])).max_by(|a, b| a.1.total_cmp(&b.1)) {
            let bw = mass * r.model.gravity;
            if fy > 3.0 * bw {
                warnings.push(format!("results: the vertical ground reaction reaches {fy:.0} N = {:.1} body weights at t = {:.4} s, above the 3 BW of walking: check the body mass and the plate calibration", fy / bw, r.time[f]));
            }
            // a whole stance on the plate (contact starting and ending inside the window) carries
            // about one body weight or more; well below it the mass (lb for kg?) or the plate
            // scaling is wrong
            let n = g.contact.len();
            let mut k = 0;
            let mut full_peak: Option<f64> = None;
            while k < n {
                if g.contact[k] {
                    let start = k;
                    while k < n && g.contact[k] {
                        k += 1;
                    }
                    if start > 0 && k < n {
                        let p = g.force[start..k].iter().map(|v| v[1]).fold(f64::NEG_INFINITY, f64::max);
                        full_peak = Some(full_peak.map_or(p, |q: f64| q.max(p)));
                    }
                } else {
                    k += 1;
                }
            }
            if let Some(p) = full_peak.filter(|&p| p < 0.6 * bw) {
                warnings.push(format!("results: over the whole stances on the plate the vertical ground reaction peaks at {p:.0} N = {:.2} body weights of {mass} kg, below the 0.6 BW a stance carries: check the body mass (kg, not lb) and the plate calibration", p / bw));
            }
        }
    }
    Ok(LegRun { result: r, ground, forward, muscles, facts, mass_kg: mass, body_mass_source: None, warnings, gait_ctx: None })
}

/// The most a contact's centre of pressure may lie from the loaded segment along the
/// progression (median over the contact frames), m: the CoP is under the foot, which is about
/// 0.25 m long; metres off means a unit or a plate-position error.
pub const COP_MAX_DISTANCE_M: f64 = 0.30;

/// `(model, trial, ground reaction, [forces]) => ()`: during contact the centre of pressure must
/// lie along the progression within [`COP_MAX_DISTANCE_M`] of the loaded segment (between its
/// two landmarks), median over the contact frames; else an error naming the columns and the
/// likely cause (a CoP in cm or mm read as m gave moments of 1550 N·m/kg with warnings only).
fn cop_near_the_segment(spec: &PlanarSpec, trial: &PlanarTrial, g: &GroundReaction, fs: &crate::study::ForcesSection) -> Result<()> {
    let names = spec.landmarks();
    let seg = &spec.segments[g.segment];
    let (Some(a), Some(b)) = (names.iter().position(|n| *n == seg.proximal), names.iter().position(|n| *n == seg.distal)) else { return Ok(()) };
    let mut d: Vec<f64> = (0..trial.time.len().min(g.cop.len()))
        .filter(|&f| g.contact[f])
        .filter_map(|f| {
            let (xa, xb, c) = (trial.landmarks[a][f][0], trial.landmarks[b][f][0], g.cop[f][0]);
            let (lo, hi) = (xa.min(xb), xa.max(xb));
            let e = if c < lo { lo - c } else if c > hi { c - hi } else { 0.0 };
            e.is_finite().then_some(e)
        })
        .collect();
    if d.is_empty() {
        return Ok(());
    }
    d.sort_by(f64::total_cmp);
    let med = d[d.len() / 2];
    if med > COP_MAX_DISTANCE_M {
        let prefix = fs.prefix.as_deref().unwrap_or("ground_force");
        bail!(Check, "{}: [forces] the centre of pressure ({prefix}_px) lies a median {med:.3} m from the {} (between its landmarks '{}' and '{}') over the {} contact frames; it must be under the foot (within {COP_MAX_DISTANCE_M} m): check the unit of the CoP columns (cm or mm read as m?) and that the plate and the markers share one origin; nothing was written",
            fs.file.display(), seg.name, seg.proximal, seg.distal, d.len());
    }
    Ok(())
}

/// `(study) => (the planar leg's analysis)`: reads the study's files and runs [`analyse_leg`].
pub fn analyse_leg_study(study: &Study, study_path: &Path) -> Result<LegRun> {
    let is_c3d = study.markers.file.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("c3d"));
    if is_c3d {
        let inp = crate::lab_trial::c3d_leg_inputs(study, study_path)?;
        let mut run = analyse_leg(&inp.study, study_path, &inp.markers, inp.forces.as_ref())?;
        run.warnings.extend(inp.warnings);
        run.body_mass_source = Some(inp.body_mass.1.clone());
        if let (Some(f), serde_json::Value::Object(extra)) = (run.facts.as_object_mut(), inp.facts) {
            f.extend(extra);
        }
        run.mass_kg = inp.body_mass.0;
        run.gait_ctx = Some(inp.gait);
        return Ok(run);
    }
    let markers = read_markers(study)?;
    let forces = match &study.forces {
        Some(fs) => Some(read_forces(fs)?),
        None => None,
    };
    // the lab frame resolved from the data (markers and forces rotated together)
    let inp = crate::lab_trial::table_leg_inputs(study, study_path, markers, forces)?;
    let mut run = analyse_leg(&inp.study, study_path, &inp.markers, inp.forces.as_ref())?;
    run.warnings.splice(0..0, inp.warnings);
    run.facts["lab_frame"] = inp.lab_frame;
    // the gait stage's markers: table_leg_inputs has them in the analysis frame already
    // (x forward, y up, z right)
    let (pelvis, feet) = crate::lab_trial::event_markers(&inp.study, &inp.markers.labels, myodyn_lab::presets::best_preset(&inp.markers.labels));
    run.gait_ctx = Some(crate::lab_trial::GaitContext { c3d_events: None, plates: Vec::new(), markers: Some(inp.markers), pelvis, feet });
    Ok(run)
}

/// Index of the marker frame at time `t` (within a millionth of a second), if any.
fn frame_at(time: &[f64], t: f64) -> Option<usize> {
    let k = time.partition_point(|&x| x < t - 1e-6);
    (k < time.len() && (time[k] - t).abs() <= 1e-6).then_some(k)
}

impl LegRun {
    /// `(the leg's result, the trial's event inputs) => (GaitTrial of the analysed side, its
    /// sagittal stick figure)`. Clinical convention (myodyn_gait::convention): the planar leg
    /// has no pelvis, so hip flexion is the thigh's from the vertical; ankle dorsiflexion is
    /// θ_foot − θ_shank − 90° with the foot line ankle → toe landmark.
    pub fn gait_trial(&self, study: &Study) -> (Option<crate::gait_stage::GaitTrial>, Option<myodyn_report::html::StickFigure>, Vec<String>) {
        use myodyn_gait::convention::{clinical_columns, Joint, PlanarJoint};
        use myodyn_gait::Side;
        let r = &self.result;
        let m = &r.model;
        let n = r.time.len();
        let mut warnings = Vec::new();
        let side = if study.model.side.as_deref() == Some("left") { Side::Left } else { Side::Right };
        let mut columns: Vec<(String, Vec<f64>, bool)> = Vec::new();
        let zero = vec![0.0; n];
        let down = vec![-std::f64::consts::FRAC_PI_2; n];
        for (i, s) in m.segments.iter().enumerate() {
            let joint = match s.joint.as_str() {
                "hip" => Joint::Hip,
                "knee" => Joint::Knee,
                "ankle" => Joint::Ankle,
                _ => continue,
            };
            let th_d: Vec<f64> = r.kin.iter().map(|k| k.p[i][2]).collect();
            let w_d: Vec<f64> = r.kin.iter().map(|k| k.pd[i][2]).collect();
            let (th_p, w_p): (Vec<f64>, Vec<f64>) = match s.parent {
                Some(p) => (r.kin.iter().map(|k| k.p[p][2]).collect(), r.kin.iter().map(|k| k.pd[p][2]).collect()),
                None => (down.clone(), zero.clone()),
            };
            let tau: Vec<f64> = r.loads.iter().map(|l| l.torque[i]).collect();
            let reac: Vec<[f64; 2]> = r.loads.iter().map(|l| l.reaction[i]).collect();
            let pj = PlanarJoint { joint, theta_proximal: &th_p, theta_distal: &th_d, omega_proximal: &w_p, omega_distal: &w_d, moment: &tau, reaction: &reac, neutral: std::f64::consts::FRAC_PI_2 };
            match clinical_columns(&pj, self.mass_kg) {
                Ok(c) => {
                    for (k, (name, v)) in c.into_iter().enumerate() {
                        columns.push((name, v, k > 0));
                    }
                }
                Err(e) => warnings.push(format!("gait cycles: {e}")),
            }
        }
        // the stick figure: the processed landmarks, the ground reaction at its CoP
        let grf = match &self.ground {
            Some(g) => (0..n).map(|f| if g.contact[f] { vec![myodyn_report::html::GrfVector { cop: [g.cop[f][0], g.cop[f][1], 0.0], force: [g.force[f][0], g.force[f][1], 0.0] }] } else { Vec::new() }).collect(),
            None => Vec::new(),
        };
        let stick = planar_stick(r, grf);
        let Some(ctx) = &self.gait_ctx else { return (None, Some(stick), warnings) };
        let mut plates = ctx.plates.clone();
        if plates.is_empty() {
            if let Some(g) = &self.ground {
                plates.push(crate::gait_stage::FootPlate { side, time: r.time.clone(), fz: g.force.iter().map(|f| f[1]).collect() });
            }
        }
        // markers at the analysed frames
        let mut kinematics = None;
        let mut heels = Vec::new();
        if let Some(ms) = &ctx.markers {
            let frames: Option<Vec<usize>> = r.time.iter().map(|&t| frame_at(&ms.time, t)).collect();
            let at = |label: &str| -> Option<Vec<[f64; 3]>> {
                let traj = ms.marker(label).ok()?;
                frames.as_ref().map(|fr| fr.iter().map(|&f| traj[f]).collect())
            };
            let pel: Option<Vec<Vec<[f64; 3]>>> = ctx.pelvis.iter().map(|l| at(l)).collect();
            let mut feet = Vec::new();
            let mut sagittal = Vec::new();
            let mut desc = Vec::new();
            for (s, heel, toe) in &ctx.feet {
                if let (Some(h), Some(t)) = (heel.as_deref().and_then(at), toe.as_deref().and_then(at)) {
                    feet.push((*s, h.iter().map(|p| p[0]).collect::<Vec<f64>>(), t.iter().map(|p| p[0]).collect::<Vec<f64>>()));
                    sagittal.push((*s, h.iter().map(|p| [p[0], p[1]]).collect::<Vec<[f64; 2]>>(), t.iter().map(|p| [p[0], p[1]]).collect::<Vec<[f64; 2]>>()));
                    desc.push(format!("{s} heel {}, toe {}", heel.as_deref().unwrap_or(""), toe.as_deref().unwrap_or("")));
                }
                if let Some(h) = heel.as_deref().and_then(at) {
                    heels.push((*s, h));
                }
            }
            match pel {
                Some(p) if !p.is_empty() && !feet.is_empty() => {
                    let px: Vec<f64> = (0..n).map(|f| p.iter().map(|v| v[f][0]).sum::<f64>() / p.len() as f64).collect();
                    kinematics = Some(crate::gait_stage::ProgressionMarkers { pelvis_x: px, feet, sagittal, description: format!("pelvis = mean of {}; {}", ctx.pelvis.join(", "), desc.join("; ")) });
                }
                _ => {}
            }
        }
        let trial = crate::gait_stage::GaitTrial {
            time: r.time.clone(),
            sides: vec![side],
            quantities: vec![crate::gait_stage::SideQuantities { side, columns }],
            c3d_events: ctx.c3d_events.clone(),
            plates,
            reaction_applied: self.ground.is_some(),
            angle_note: Some("leg3 (no pelvis): hip flexion is the thigh's angle from the vertical, not relative to a pelvis; ankle dorsiflexion is the ankle → toe line's angle to the shank minus 90°, its neutral offset not removed: the hip and ankle curves have Plug-in Gait's signs but are offset from its own LHipAngles / LAnkleAngles; the knee is the angle between thigh and shank".into()),
            threshold_n: study.threshold_n(),
            kinematics,
            heels,
        };
        (Some(trial), Some(stick), warnings)
    }
}

/// `(study) => (the planar leg's files staged in out; what the run says)`: reads the study's
/// files, analyses ([`analyse_leg`]) and stages every output.
pub fn run_leg(study: &Study, study_path: &Path, out: &mut OutputSet) -> Result<crate::runner::Staged> {
    analyse_leg_study(study, study_path)?.stage(study, out)
}

impl LegRun {
    /// Stage every table, plot and summary.json of the run in `out`.
    pub fn stage(&self, study: &Study, out: &mut OutputSet) -> Result<crate::runner::Staged> {
        let r = &self.result;
        let plots = study.plots();
        let clinical = study.output.as_ref().and_then(|o| o.clinical).unwrap_or(false);
        output::stage(r, out, OutputOptions { clinical, plots }, self.facts.clone())?;
        let mut report = format!("{} frames, model {}, {} formulation\n", r.time.len(), r.model.name, r.formulation.name());
        if let Some(f) = &self.forward {
            f.stage(out, plots)?;
            report.push_str("forward dynamics, landmark drift (simulated − measured):\n");
            report.push_str(&f.summary());
        }
        let mut warnings = self.warnings.clone();
        if let Some(m) = &self.muscles {
            m.stage(out, r, self.ground.as_ref(), plots)?;
            let failed = m.frames.iter().filter(|f| !f.is_solved()).count();
            if failed > 0 {
                warnings.push(format!("muscles: load sharing did not solve {failed} of {} frames (muscle_status.csv); their muscle forces are NaN", m.frames.len()));
            }
        }
        let side = study.model.side.clone().unwrap_or_else(|| "right".into());
        let mut phases = Vec::new();
        if self.ground.is_some() {
            for (kind, flag) in [("stance", true), ("swing", false)] {
                let flags: Vec<bool> = r.contact.iter().map(|&c| c == flag).collect();
                for (a, b) in crate::planar::phases(&r.time, &flags) {
                    phases.push(crate::runner::PhaseRow { kind: kind.into(), side: Some(side.clone()), start_s: a, end_s: b });
                }
            }
            phases.sort_by(|a, b| a.start_s.total_cmp(&b.start_s));
        }
        let mass = Some((self.mass_kg, self.body_mass_source.clone().unwrap_or_else(|| "study ([subject] mass_kg)".to_string())));
        let (gait, stick, gw) = self.gait_trial(study);
        warnings.extend(gw);
        Ok(crate::runner::Staged { report, warnings, body_mass: mass, phases, nan_tables: vec!["muscle_forces.csv", "muscle_activations.csv", "joint_reactions_muscles.csv", "muscle_geometry.csv", "muscle_status.csv", "forward_trajectory.csv"], gait, no_gait: None, stick })
    }
}

/// The sagittal stick figure of a planar result: each segment's proximal and distal points
/// (the processed landmarks, shared points drawn once), with `grf` (per frame, the ground
/// reactions at their centres of pressure).
pub(crate) fn planar_stick(r: &crate::planar::PlanarResult, grf: Vec<Vec<myodyn_report::html::GrfVector>>) -> myodyn_report::html::StickFigure {
    let m = &r.model;
    let mut labels: Vec<String> = Vec::new();
    let mut idx: Vec<usize> = Vec::new();
    let mut points: Vec<Vec<[f64; 3]>> = Vec::new();
    let mut segments = Vec::new();
    let mut slot = |pi: usize, seg: usize, prox: bool, labels: &mut Vec<String>, points: &mut Vec<Vec<[f64; 3]>>| -> usize {
        if let Some(k) = idx.iter().position(|&x| x == pi) {
            return k;
        }
        idx.push(pi);
        labels.push(m.points[pi].clone());
        points.push(
            r.kin
                .iter()
                .map(|k| {
                    let q = if prox { k.prox[seg] } else { k.dist[seg] };
                    [q[0], q[1], 0.0]
                })
                .collect(),
        );
        idx.len() - 1
    };
    for (i, s) in m.segments.iter().enumerate() {
        let a = slot(s.prox, i, true, &mut labels, &mut points);
        let b = slot(s.dist, i, false, &mut labels, &mut points);
        segments.push((a, b));
    }
    myodyn_report::html::StickFigure { time: r.time.clone(), labels, points, segments, grf, dims: 2 }
}
