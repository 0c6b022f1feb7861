//! Spatiotemporal parameters per side and cycle, and their means.
//!
//! Per cycle of side S (foot strike t₀ to next foot strike t₁ of S), with heel positions in the
//! analysis frame (x forward, y up, z lateral), read at the event times by linear interpolation:
//! - stride time t₁ − t₀; stride length x_heel,S(t₁) − x_heel,S(t₀); walking speed = stride
//!   length / stride time; cadence = 2 steps per stride: 120 / stride time, steps/min;
//! - step length x_heel,S(t₀) − x_heel,other(t₀) (the leading heel ahead of the trailing one at
//!   S's foot strike); step width |z_heel,S(t₀) − z_heel,other(t₀)|;
//! - stance % = (foot off of S − t₀) / stride time · 100; swing % = 100 − stance %;
//! - double support % = [(foot off of the other side − t₀) + (foot off of S − foot strike of
//!   the other side)] / stride time · 100 (initial plus terminal double support).
//!
//! A parameter whose events or markers are missing is NaN, never a guess. So are the stride
//! length and the walking speed of a cycle whose heel does not progress (a treadmill, or a
//! subject walking on the spot): overground a stride is about two steps, so a stride shorter
//! than half the cycle's step length is not the distance walked; such cycles are listed in
//! [`Spatiotemporal::stationary`]. Step width is NaN when the heels never move sideways (a
//! planar model: the width would be its geometry).

/// A stride shorter than this fraction of the cycle's step length means the heel did not
/// progress with the walking (overground the ratio is about 2).
pub const STATIONARY_STRIDE_PER_STEP: f64 = 0.5;

use crate::cycles::{interp, mean_sd, Cycle};
use crate::{check_series, num, GaitError, Side};

/// Column names of `spatiotemporal.csv` after `side,cycle`.
pub const COLUMNS: [&str; 9] = [
    "stride_time_s",
    "walking_speed_m_per_s",
    "cadence_steps_per_min",
    "stride_length_m",
    "step_length_m",
    "step_width_m",
    "stance_pct",
    "swing_pct",
    "double_support_pct",
];

/// Heel trajectory of one foot in the analysis frame.
#[derive(Debug, Clone, Copy)]
pub struct Heel<'a> {
    /// Side.
    pub side: Side,
    /// `[x, y, z]` per frame, m (NaN where missing).
    pub position: &'a [[f64; 3]],
}

/// Parameters of one cycle, in [`COLUMNS`] order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleParameters {
    /// Side.
    pub side: Side,
    /// Cycle number.
    pub number: usize,
    /// Values in [`COLUMNS`] order (NaN where unknown).
    pub values: [f64; 9],
}

/// Spatiotemporal parameters of every cycle.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Spatiotemporal {
    /// Per cycle.
    pub cycles: Vec<CycleParameters>,
    /// Cycles `(side, number)` whose heel did not progress (stride length and walking speed NaN).
    pub stationary: Vec<(Side, usize)>,
    /// Whether the heels never move sideways (a planar model): step width is then the model's
    /// geometry, not a measurement, and NaN.
    pub planar: bool,
}

/// Compute the parameters.
///
/// (cycles, frame times, heel trajectories) => (per-cycle parameters)
pub fn spatiotemporal(
    cycles: &[Cycle],
    time: &[f64],
    heels: &[Heel<'_>],
) -> Result<Spatiotemporal, GaitError> {
    for h in heels {
        check_series(&format!("{} heel", h.side), time, h.position.len())?;
    }
    // x and z columns of each side's heel, extracted once
    let cols: Vec<(Side, [Vec<f64>; 3])> = heels
        .iter()
        .map(|h| {
            (
                h.side,
                [0, 1, 2].map(|k| h.position.iter().map(|p| p[k]).collect()),
            )
        })
        .collect();
    let heel_at = |side: Side, t: f64, k: usize| -> f64 {
        cols.iter()
            .find(|(s, _)| *s == side)
            .map_or(f64::NAN, |(_, c)| interp(time, &c[k], t))
    };
    // a planar model's heels keep their lateral coordinate: no step width to measure
    let planar = cols.len() >= 2
        && cols.iter().all(|(_, c)| {
            let z: Vec<f64> = c[2].iter().copied().filter(|v| v.is_finite()).collect();
            !z.is_empty() && z.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b)) - z.iter().fold(f64::INFINITY, |a, &b| a.min(b)) < 1e-9
        });
    let mut out = Spatiotemporal { planar, ..Default::default() };
    for c in cycles {
        let d = c.duration();
        let mut stride_len = heel_at(c.side, c.end, 0) - heel_at(c.side, c.start, 0);
        let step_len = heel_at(c.side, c.start, 0) - heel_at(c.side.other(), c.start, 0);
        if stride_len.abs() < STATIONARY_STRIDE_PER_STEP * step_len.abs() {
            stride_len = f64::NAN;
            out.stationary.push((c.side, c.number));
        }
        let step_w = if out.planar { f64::NAN } else { (heel_at(c.side, c.start, 2) - heel_at(c.side.other(), c.start, 2)).abs() };
        let stance = c.foot_off.map_or(f64::NAN, |fo| (fo - c.start) / d * 100.0);
        let ds = match (c.opposite_foot_off, c.foot_off, c.opposite_foot_strike) {
            (Some(ofo), Some(fo), Some(ofs)) if ofs < fo => {
                ((ofo - c.start) + (fo - ofs)) / d * 100.0
            }
            _ => f64::NAN,
        };
        out.cycles.push(CycleParameters {
            side: c.side,
            number: c.number,
            values: [
                d,
                stride_len / d,
                120.0 / d,
                stride_len,
                step_len,
                step_w,
                stance,
                100.0 - stance,
                ds,
            ],
        });
    }
    Ok(out)
}

impl Spatiotemporal {
    /// Mean and SD (n − 1) of each parameter over a side's cycles (NaN values skipped).
    pub fn mean_sd(&self, side: Side) -> ([f64; 9], [f64; 9]) {
        let (mut m, mut s) = ([f64::NAN; 9], [f64::NAN; 9]);
        for k in 0..9 {
            let v: Vec<f64> = self
                .cycles
                .iter()
                .filter(|c| c.side == side)
                .map(|c| c.values[k])
                .filter(|x| x.is_finite())
                .collect();
            (m[k], s[k]) = mean_sd(&v);
        }
        (m, s)
    }

    /// `spatiotemporal.csv`: `side,cycle,` then [`COLUMNS`]; one row per cycle, then per side a
    /// `mean` and an `sd` row (cycle column `mean` / `sd`).
    pub fn to_csv(&self) -> String {
        let mut s = String::from("side,cycle");
        for c in COLUMNS {
            s.push(',');
            s.push_str(c);
        }
        s.push('\n');
        let row = |s: &mut String, side: Side, cyc: &str, v: &[f64; 9]| {
            s.push_str(&format!("{side},{cyc}"));
            for x in v {
                s.push(',');
                s.push_str(&num(*x));
            }
            s.push('\n');
        };
        for c in &self.cycles {
            row(&mut s, c.side, &c.number.to_string(), &c.values);
        }
        for side in Side::BOTH {
            if self.cycles.iter().any(|c| c.side == side) {
                let (m, sd) = self.mean_sd(side);
                row(&mut s, side, "mean", &m);
                row(&mut s, side, "sd", &sd);
            }
        }
        s
    }
}
