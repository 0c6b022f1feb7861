//! Gait cycles and their 0–100 % normalisation.
//!
//! A cycle is one foot strike to the next foot strike of the same side, numbered from 1 per side
//! in time order. Every quantity is resampled onto 101 points, 0, 1, …, 100 % of the cycle, by
//! **linear interpolation in time** between the two samples around each point's time
//! t = t_start + p/100 · (t_end − t_start). A point outside the sampled time range, or next to a
//! NaN sample, is NaN. Means and SDs are taken point by point over the cycles that are finite
//! there; the SD uses n − 1 and is NaN where n < 2.
//!
//! Kinetic quantities are only kept in cycles whose stance was on a plate (the per-cycle flag
//! [`Cycle::on_plate`], set by the caller); in the other cycles they are NaN and not counted.

use crate::events::{check_events, EventKind, GaitEvent};
use crate::{check_series, num, GaitError, Side};

/// Number of points of a normalised cycle (0 to 100 % in steps of 1 %).
pub const N_POINTS: usize = 101;

/// One gait cycle of one side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycle {
    /// Side.
    pub side: Side,
    /// Number, from 1 per side, in time order.
    pub number: usize,
    /// Foot strike starting the cycle, s.
    pub start: f64,
    /// Next foot strike of the same side, s.
    pub end: f64,
    /// First foot off of this side inside the cycle, s (end of stance).
    pub foot_off: Option<f64>,
    /// First foot off of the other side inside the cycle, s (end of initial double support).
    pub opposite_foot_off: Option<f64>,
    /// First foot strike of the other side inside the cycle, s (start of terminal double support).
    pub opposite_foot_strike: Option<f64>,
    /// The stance of this cycle was on a force plate (its kinetics are valid). [`cycles`] sets it
    /// to false; the caller sets it from the plates-to-feet assignment.
    pub on_plate: bool,
}

impl Cycle {
    /// Duration, s.
    pub fn duration(&self) -> f64 {
        self.end - self.start
    }
}

/// Cycles from events (any order): consecutive foot strikes of each side. Left cycles come
/// first, then right, each in time order. Two foot strikes of one side at the same time are an
/// error naming them.
///
/// (events) => (cycles with their foot off and the other side's foot off and foot strike)
pub fn cycles(events: &[GaitEvent]) -> Result<Vec<Cycle>, GaitError> {
    check_events(events)?;
    let mut out = Vec::new();
    for side in Side::BOTH {
        let times = |s: Side, k: EventKind| {
            let mut v: Vec<f64> = events
                .iter()
                .filter(|e| e.side == s && e.kind == k)
                .map(|e| e.time)
                .collect();
            v.sort_by(f64::total_cmp);
            v
        };
        let fs = times(side, EventKind::FootStrike);
        let fo = times(side, EventKind::FootOff);
        let ofo = times(side.other(), EventKind::FootOff);
        let ofs = times(side.other(), EventKind::FootStrike);
        let first_in = |v: &[f64], a: f64, b: f64| v.iter().copied().find(|&t| t > a && t < b);
        for (k, w) in fs.windows(2).enumerate() {
            if w[1] <= w[0] {
                return Err(GaitError::input(
                    format!("{side} foot strikes {} and {}", k + 1, k + 2),
                    format!(
                        "both at {} s; a cycle needs two distinct foot strikes",
                        w[0]
                    ),
                ));
            }
            out.push(Cycle {
                side,
                number: k + 1,
                start: w[0],
                end: w[1],
                foot_off: first_in(&fo, w[0], w[1]),
                opposite_foot_off: first_in(&ofo, w[0], w[1]),
                opposite_foot_strike: first_in(&ofs, w[0], w[1]),
                on_plate: false,
            });
        }
    }
    Ok(out)
}

/// One named quantity sampled at a side's time column.
#[derive(Debug, Clone, Copy)]
pub struct Quantity<'a> {
    /// Column name (e.g. `knee_flexion_deg`); the same name on both sides.
    pub name: &'a str,
    /// Values at the time samples (NaN where unknown).
    pub values: &'a [f64],
    /// A kinetic quantity (moment, power, force): kept only in cycles with `on_plate`.
    pub kinetic: bool,
}

/// The quantities of one side (e.g. the left knee angle for left cycles).
#[derive(Debug, Clone)]
pub struct SideSeries<'a> {
    /// Side.
    pub side: Side,
    /// Sample times, s, strictly increasing (same time base as the events).
    pub time: &'a [f64],
    /// Quantities.
    pub quantities: Vec<Quantity<'a>>,
}

/// One cycle's normalised curves.
#[derive(Debug, Clone, PartialEq)]
pub struct NormalisedCycle {
    /// The cycle.
    pub cycle: Cycle,
    /// Trial label (free text; empty for a single trial).
    pub trial: String,
    /// `values[q][p]`: quantity `q` (in [`NormalisedCycles::names`] order) at `p` %.
    pub values: Vec<[f64; N_POINTS]>,
}

/// Normalised cycles of one or more trials.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NormalisedCycles {
    /// Quantity names, in order of first appearance.
    pub names: Vec<String>,
    /// Cycles.
    pub cycles: Vec<NormalisedCycle>,
    /// What was left out or is NaN, and why (e.g. a cycle running past the end of the data).
    pub warnings: Vec<String>,
}

/// Value of (time, values) at `t` by linear interpolation; NaN outside the range or where an
/// end sample is NaN.
pub fn interp(time: &[f64], values: &[f64], t: f64) -> f64 {
    let n = time.len();
    if n == 0 || !t.is_finite() || t < time[0] || t > time[n - 1] {
        return f64::NAN;
    }
    let j = time.partition_point(|&x| x <= t); // time[j-1] <= t < time[j]
    if j >= n {
        return values[n - 1];
    }
    let (t0, t1) = (time[j - 1], time[j]);
    let (v0, v1) = (values[j - 1], values[j]);
    if t == t0 {
        return v0;
    }
    v0 + (v1 - v0) * (t - t0) / (t1 - t0)
}

/// Resample `(time, values)` over `[start, end]` onto 101 points (0–100 %).
pub fn resample_cycle(time: &[f64], values: &[f64], start: f64, end: f64) -> [f64; N_POINTS] {
    let mut out = [f64::NAN; N_POINTS];
    for (p, o) in out.iter_mut().enumerate() {
        let t = if p == N_POINTS - 1 {
            end
        } else {
            start + (end - start) * p as f64 / 100.0
        };
        *o = interp(time, values, t);
    }
    out
}

/// Normalise every cycle's quantities (taken from the [`SideSeries`] of its side).
///
/// (cycles, per-side time series) => (101-point curves per cycle and quantity)
/// A side without series, or a quantity a side lacks, gives NaN curves. Kinetic quantities are
/// NaN in cycles with `on_plate == false`. A cycle that runs outside its side's time range is
/// kept (NaN outside) and named in `warnings`.
pub fn normalise(
    cycles: &[Cycle],
    sides: &[SideSeries<'_>],
    trial: &str,
) -> Result<NormalisedCycles, GaitError> {
    let mut names: Vec<String> = Vec::new();
    for s in sides {
        for q in &s.quantities {
            check_series(&format!("{} {}", s.side, q.name), s.time, q.values.len())?;
            if !names.iter().any(|n| n == q.name) {
                names.push(q.name.to_string());
            }
        }
        for (i, q) in s.quantities.iter().enumerate() {
            if s.quantities[..i].iter().any(|p| p.name == q.name) {
                return Err(GaitError::input(
                    format!("{} quantities", s.side),
                    format!("'{}' is given twice", q.name),
                ));
            }
        }
    }
    let mut out = NormalisedCycles {
        names,
        cycles: Vec::new(),
        warnings: Vec::new(),
    };
    for c in cycles {
        let ss = sides.iter().find(|s| s.side == c.side);
        if let Some(s) = ss {
            let (t0, t1) = (
                s.time.first().copied().unwrap_or(f64::NAN),
                s.time.last().copied().unwrap_or(f64::NAN),
            );
            if !(c.start >= t0 && c.end <= t1) {
                out.warnings.push(format!(
                    "{} cycle {} ({} to {} s) runs outside the {} data ({} to {} s): NaN there",
                    c.side, c.number, c.start, c.end, c.side, t0, t1
                ));
            }
        } else {
            out.warnings.push(format!(
                "{} cycle {}: no {} quantities given: NaN",
                c.side, c.number, c.side
            ));
        }
        let values = out
            .names
            .iter()
            .map(|n| {
                match ss.and_then(|s| s.quantities.iter().find(|q| q.name == n).map(|q| (s, q))) {
                    Some((_, q)) if q.kinetic && !c.on_plate => [f64::NAN; N_POINTS],
                    Some((s, q)) => resample_cycle(s.time, q.values, c.start, c.end),
                    None => [f64::NAN; N_POINTS],
                }
            })
            .collect();
        out.cycles.push(NormalisedCycle {
            cycle: *c,
            trial: trial.to_string(),
            values,
        });
    }
    Ok(out)
}

impl NormalisedCycles {
    /// Add another trial's cycles (names are merged; a quantity one trial lacks is NaN there).
    /// The added cycles are renumbered to follow this set's last cycle of their side, so that
    /// `(side, cycle)` stays unique in `gait_cycles.csv`.
    pub fn append(&mut self, other: NormalisedCycles) {
        for n in &other.names {
            if !self.names.contains(n) {
                self.names.push(n.clone());
                for c in &mut self.cycles {
                    c.values.push([f64::NAN; N_POINTS]);
                }
            }
        }
        let last = |side: Side| {
            self.cycles
                .iter()
                .filter(|x| x.cycle.side == side)
                .map(|x| x.cycle.number)
                .max()
                .unwrap_or(0)
        };
        let offset = [last(Side::Left), last(Side::Right)];
        for mut c in other.cycles {
            c.cycle.number += offset[c.cycle.side as usize];
            let vals = self
                .names
                .iter()
                .map(|n| {
                    other
                        .names
                        .iter()
                        .position(|m| m == n)
                        .map_or([f64::NAN; N_POINTS], |i| c.values[i])
                })
                .collect();
            c.values = vals;
            self.cycles.push(c);
        }
        self.warnings.extend(other.warnings);
    }

    /// Curve of one quantity in one cycle.
    pub fn curve(&self, side: Side, number: usize, name: &str) -> Option<&[f64; N_POINTS]> {
        let q = self.names.iter().position(|n| n == name)?;
        self.cycles
            .iter()
            .find(|c| c.cycle.side == side && c.cycle.number == number)
            .map(|c| &c.values[q])
    }

    /// `gait_cycles.csv`: `side,cycle,percent,<quantities>`, 101 rows per cycle.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("side,cycle,percent");
        for n in &self.names {
            s.push(',');
            s.push_str(n);
        }
        s.push('\n');
        for c in &self.cycles {
            for p in 0..N_POINTS {
                s.push_str(&format!("{},{},{}", c.cycle.side, c.cycle.number, p));
                for v in &c.values {
                    s.push(',');
                    s.push_str(&num(v[p]));
                }
                s.push('\n');
            }
        }
        s
    }

    /// Mean, SD and count per side over the cycles (see [`MeanCurves`]).
    pub fn mean(&self) -> MeanCurves {
        self.mean_groups(false)
    }

    /// As [`NormalisedCycles::mean`], plus a group pooling the cycles of both sides
    /// (`side` = `both` in the CSV), for "mean over cycles, sides and trials".
    pub fn mean_pooled(&self) -> MeanCurves {
        self.mean_groups(true)
    }

    fn mean_groups(&self, pooled: bool) -> MeanCurves {
        let mut groups = Vec::new();
        let mut which: Vec<Option<Side>> = Side::BOTH.iter().map(|s| Some(*s)).collect();
        if pooled {
            which.push(None);
        }
        for side in which {
            let cyc: Vec<&NormalisedCycle> = self
                .cycles
                .iter()
                .filter(|c| side.is_none_or(|s| c.cycle.side == s))
                .collect();
            if cyc.is_empty() {
                continue;
            }
            let mut g = MeanGroup {
                side,
                mean: Vec::new(),
                sd: Vec::new(),
                n: Vec::new(),
            };
            let mut v = Vec::with_capacity(cyc.len());
            for q in 0..self.names.len() {
                let (mut m, mut sd, mut nn) = (
                    [f64::NAN; N_POINTS],
                    [f64::NAN; N_POINTS],
                    [0usize; N_POINTS],
                );
                for p in 0..N_POINTS {
                    v.clear();
                    v.extend(cyc.iter().map(|c| c.values[q][p]).filter(|x| x.is_finite()));
                    (m[p], sd[p]) = mean_sd(&v);
                    nn[p] = v.len();
                }
                g.mean.push(m);
                g.sd.push(sd);
                g.n.push(nn);
            }
            groups.push(g);
        }
        MeanCurves {
            names: self.names.clone(),
            groups,
        }
    }
}

/// Mean and sample SD (n − 1) of finite values; NaN mean for n = 0, NaN SD for n < 2.
pub fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return (m, f64::NAN);
    }
    let ss: f64 = v.iter().map(|x| (x - m) * (x - m)).sum();
    (m, (ss / (n - 1) as f64).sqrt())
}

/// Mean curves of one side (or of both sides pooled).
#[derive(Debug, Clone, PartialEq)]
pub struct MeanGroup {
    /// Side; `None` for both sides pooled ([`NormalisedCycles::mean_pooled`]).
    pub side: Option<Side>,
    /// `mean[q][p]`.
    pub mean: Vec<[f64; N_POINTS]>,
    /// `sd[q][p]` (n − 1; NaN where n < 2).
    pub sd: Vec<[f64; N_POINTS]>,
    /// `n[q][p]`: cycles finite at that point.
    pub n: Vec<[usize; N_POINTS]>,
}

/// Mean ± SD curves per side.
#[derive(Debug, Clone, PartialEq)]
pub struct MeanCurves {
    /// Quantity names.
    pub names: Vec<String>,
    /// One group per side that has cycles (left first), then the pooled group if asked for.
    pub groups: Vec<MeanGroup>,
}

impl MeanCurves {
    /// `gait_cycles_mean.csv`: `side,percent,` then `<q>_mean,<q>_sd,<q>_n` per quantity;
    /// `side` is `left`, `right` or `both` (pooled).
    pub fn to_csv(&self) -> String {
        let mut s = String::from("side,percent");
        for n in &self.names {
            s.push_str(&format!(",{n}_mean,{n}_sd,{n}_n"));
        }
        s.push('\n');
        for g in &self.groups {
            for p in 0..N_POINTS {
                s.push_str(&format!("{},{}", g.side.map_or("both", Side::as_str), p));
                for q in 0..self.names.len() {
                    s.push_str(&format!(
                        ",{},{},{}",
                        num(g.mean[q][p]),
                        num(g.sd[q][p]),
                        g.n[q][p]
                    ));
                }
                s.push('\n');
            }
        }
        s
    }

    /// Group of one side.
    pub fn side(&self, side: Side) -> Option<&MeanGroup> {
        self.groups.iter().find(|g| g.side == Some(side))
    }

    /// The pooled group (both sides), if computed.
    pub fn pooled(&self) -> Option<&MeanGroup> {
        self.groups.iter().find(|g| g.side.is_none())
    }

    /// Index of a quantity.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}
