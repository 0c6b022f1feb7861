//! Agreement of sagittal joint moments with Plug-in Gait's (issue 13's metric).
//!
//! `(myodyn moment N·m per frame, PiG moment X component N·mm/kg per frame, sign, body mass,
//! stance mask) => (r, RMS N·m/kg over the stance)`:
//! 1. ours / mass and `sign × PiG_X / 1000` (Plug-in Gait stores N·mm per kg; its
//!    `POINT:MOMENT_UNITS` label says `Nmm` regardless; sign −1 for ankle and hip, +1 for the
//!    knee turns PiG's convention into myodyn's: moment of the proximal segment on the distal
//!    one, counter-clockwise positive viewed from the subject's right);
//! 2. both low-passed alike: 2nd-order Butterworth run forward and backward
//!    (`myodyn_signal::lowpass_zero_lag`, order 2) at `cutoff_hz` (6 Hz), over the longest
//!    run of frames where both are finite that contains the stance;
//! 3. Pearson r and RMS of the difference over the stance frames.
//!
//! The stance is [`stance_mask`]: frames with the foot's vertical force ≥ max(25 N, 10 % of
//! body weight).

use crate::presets::strip_subject;
use myodyn_mocap::c3d::C3d;
use myodyn_signal::lowpass_zero_lag;

/// Standard gravity used for body weight, m/s².
pub const G: f64 = 9.80665;

/// Issue 13's thresholds: (joint, sign, minimum r, maximum RMS N·m/kg).
pub const ISSUE13_THRESHOLDS: [(&str, f64, f64, f64); 3] = [
    ("ankle", -1.0, 0.95, 0.15),
    ("knee", 1.0, 0.88, 0.22),
    ("hip", -1.0, 0.93, 0.25),
];

/// Agreement over the stance.
#[derive(Debug, Clone, PartialEq)]
pub struct Agreement {
    /// Pearson correlation.
    pub r: f64,
    /// RMS of the difference, N·m/kg.
    pub rms: f64,
    /// Number of stance frames compared.
    pub n: usize,
    /// First and last stance frame (0-based indices).
    pub span: (usize, usize),
}

/// One component (0 = X, 1 = Y, 2 = Z) of a C3D point such as `LAnkleMoment`, per frame, in the
/// file's own values (no unit conversion: Plug-in Gait moments stay in N·mm/kg); the label is
/// matched without a subject prefix; invalid samples are NaN.
///
/// # Errors
/// The label is absent (the message names the file) or the component is not 0..=2.
pub fn point_component(c: &C3d, label: &str, component: usize) -> Result<Vec<f64>, String> {
    if component > 2 {
        return Err(format!("component {component}: expected 0 (X), 1 (Y) or 2 (Z)"));
    }
    let k = c
        .point_labels
        .iter()
        .position(|l| strip_subject(l) == label)
        .ok_or_else(|| format!("{}: no point labelled '{label}'", c.source.display()))?;
    Ok(c.points[k].iter().map(|v| v[component]).collect())
}

/// Frames with vertical force ≥ max(25 N, 10 % of body weight).
pub fn stance_mask(vertical_force_n: &[f64], body_mass_kg: f64) -> Vec<bool> {
    let thr = 25f64.max(0.1 * body_mass_kg * G);
    vertical_force_n.iter().map(|&f| f >= thr).collect()
}

/// The comparison of the module docs. `ours_nm` in N·m, `pig_x` in N·mm/kg (the X component
/// as stored), all per marker frame at `rate_hz`.
///
/// # Errors
/// Lengths that differ, an empty stance, a stance frame where either series is not finite,
/// a filter that cannot run (too few frames), or a constant series (r undefined); the message
/// names the frame index.
pub fn pig_agreement(
    rate_hz: f64,
    ours_nm: &[f64],
    pig_x: &[f64],
    sign: f64,
    body_mass_kg: f64,
    stance: &[bool],
    cutoff_hz: f64,
) -> Result<Agreement, String> {
    let n = ours_nm.len();
    if pig_x.len() != n || stance.len() != n {
        return Err(format!(
            "series lengths differ: ours {n}, Plug-in Gait {}, stance mask {}",
            pig_x.len(),
            stance.len()
        ));
    }
    if !(body_mass_kg > 0.0 && body_mass_kg.is_finite()) {
        return Err(format!("body mass {body_mass_kg} kg: expected a positive number"));
    }
    let first = stance.iter().position(|&s| s).ok_or("no stance frame (vertical force never reaches the threshold)")?;
    let last = stance.iter().rposition(|&s| s).unwrap_or(first);
    let ok = |i: usize| ours_nm[i].is_finite() && pig_x[i].is_finite();
    if let Some(i) = (first..=last).find(|&i| !ok(i)) {
        return Err(format!(
            "frame index {i} inside the stance ({first}..{last}): {} is not finite",
            if ours_nm[i].is_finite() { "the Plug-in Gait moment" } else { "our moment" }
        ));
    }
    let mut a = first;
    while a > 0 && ok(a - 1) {
        a -= 1;
    }
    let mut b = last;
    while b + 1 < n && ok(b + 1) {
        b += 1;
    }
    let ours: Vec<f64> = ours_nm[a..=b].iter().map(|m| m / body_mass_kg).collect();
    let pig: Vec<f64> = pig_x[a..=b].iter().map(|m| sign * m / 1000.0).collect();
    let fo = lowpass_zero_lag(&ours, rate_hz, cutoff_hz, 2).map_err(|e| format!("filtering our moment: {e}"))?;
    let fp = lowpass_zero_lag(&pig, rate_hz, cutoff_hz, 2).map_err(|e| format!("filtering the Plug-in Gait moment: {e}"))?;
    let idx: Vec<usize> = (first..=last).filter(|&i| stance[i]).map(|i| i - a).collect();
    let m = idx.len() as f64;
    let mo = idx.iter().map(|&i| fo[i]).sum::<f64>() / m;
    let mp = idx.iter().map(|&i| fp[i]).sum::<f64>() / m;
    let (mut sxy, mut sxx, mut syy, mut se) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for &i in &idx {
        let (x, y) = (fo[i] - mo, fp[i] - mp);
        sxy += x * y;
        sxx += x * x;
        syy += y * y;
        se += (fo[i] - fp[i]).powi(2);
    }
    if sxx == 0.0 || syy == 0.0 {
        return Err("a series is constant over the stance: r is undefined".into());
    }
    Ok(Agreement {
        r: sxy / (sxx * syy).sqrt(),
        rms: (se / m).sqrt(),
        n: idx.len(),
        span: (first, last),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wave(n: usize, rate: f64) -> Vec<f64> {
        (0..n)
            .map(|i| (2.0 * std::f64::consts::PI * 1.0 * i as f64 / rate).sin())
            .collect()
    }

    #[test]
    fn offset_gives_r_one_and_rms_offset() {
        // ours = mass * (PiG/1000 * sign + 0.1): r = 1, RMS = 0.1 exactly (filters are linear
        // and pass a constant unchanged).
        let (n, rate, mass) = (300, 100.0, 70.0);
        let w = wave(n, rate);
        let pig: Vec<f64> = w.iter().map(|x| -1000.0 * x).collect();
        let ours: Vec<f64> = w.iter().map(|x| mass * (x + 0.1)).collect();
        let stance: Vec<bool> = (0..n).map(|i| (100..200).contains(&i)).collect();
        let a = pig_agreement(rate, &ours, &pig, -1.0, mass, &stance, 6.0).unwrap();
        assert!((a.r - 1.0).abs() < 1e-9, "{a:?}");
        assert!((a.rms - 0.1).abs() < 1e-9, "{a:?}");
        assert_eq!((a.n, a.span), (100, (100, 199)));
        // Wrong sign: r = -1.
        let b = pig_agreement(rate, &ours, &pig, 1.0, mass, &stance, 6.0).unwrap();
        assert!((b.r + 1.0).abs() < 1e-9);
    }

    #[test]
    fn filtering_removes_high_frequency_noise_alike() {
        // 25 Hz noise on ours only: after the 6 Hz filter the RMS is far below the noise's.
        let (n, rate) = (400, 100.0);
        let w = wave(n, rate);
        let noise: Vec<f64> = (0..n).map(|i| 0.3 * (2.0 * std::f64::consts::PI * 25.0 * i as f64 / rate).sin()).collect();
        let ours: Vec<f64> = w.iter().zip(&noise).map(|(x, e)| x + e).collect();
        let pig: Vec<f64> = w.iter().map(|x| 1000.0 * x).collect();
        // Stance away from the ends (the edge padding of filtfilt leaves a transient there).
        let stance: Vec<bool> = (0..n).map(|i| (100..300).contains(&i)).collect();
        let a = pig_agreement(rate, &ours, &pig, 1.0, 1.0, &stance, 6.0).unwrap();
        assert!(a.rms < 0.005 && a.r > 0.9999, "{a:?}");
    }

    #[test]
    fn errors_name_the_problem() {
        let stance = vec![false, true, true];
        let e = pig_agreement(100.0, &[1.0, f64::NAN, 2.0], &[1.0, 1.0, 1.0], 1.0, 70.0, &stance, 6.0).unwrap_err();
        assert!(e.contains("frame index 1") && e.contains("our moment"), "{e}");
        let e = pig_agreement(100.0, &[1.0; 3], &[1.0; 3], 1.0, 70.0, &[false; 3], 6.0).unwrap_err();
        assert!(e.contains("no stance"), "{e}");
        assert!(pig_agreement(100.0, &[1.0; 3], &[1.0; 2], 1.0, 70.0, &[true; 3], 6.0).is_err());
        assert_eq!(stance_mask(&[24.0, 80.0, 75.0], 77.0), vec![false, true, false]);
    }
}
