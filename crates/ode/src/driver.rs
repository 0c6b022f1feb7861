//! The solve loop shared by both methods: output at `t_eval`, events, the per-step hook and
//! the stored dense output.

use crate::common::{check_finite, Stats};
use crate::error::OdeError;
use crate::system::OdeSystem;

/// A single-step integrator with a continuous extension over its last step.
///
/// Implemented by [`crate::Dopri5`] and [`crate::Rodas4`]. After a successful
/// [`step`](Stepper::step) the interval [`t_old`](Stepper::t_old) … [`t`](Stepper::t) is covered
/// by [`dense_eval`](Stepper::dense_eval).
pub trait Stepper {
    /// Dimension n of the state.
    fn dim(&self) -> usize;
    /// Current time (end of the last accepted step).
    fn t(&self) -> f64;
    /// Start of the last accepted step (equals [`t`](Stepper::t) before the first step).
    fn t_old(&self) -> f64;
    /// Current state (length n).
    fn y(&self) -> &[f64];
    /// Whether the end time given to `init` has been reached.
    fn finished(&self) -> bool;
    /// Performs one accepted step (rejected attempts are retried internally). Returns `true`
    /// when the end time has been reached.
    fn step<S: OdeSystem>(&mut self, sys: &mut S) -> Result<bool, OdeError>;
    /// Evaluates the continuous extension of the last step at `t` ∈ [t_old, t] into `out`
    /// (length n). Outside that interval the polynomial is extrapolated (not an error, but
    /// inaccurate). Before the first step it returns the current state.
    fn dense_eval(&self, t: f64, out: &mut [f64]);
    /// Coefficients of the continuous extension of the last step as a polynomial in
    /// s = (t − t_old)/h: y(t_old + s h) = Σ_{k=0}^{4} c_k s^k, written as `c[k * n + i]`
    /// (length 5n). Returns h (signed).
    fn dense_coefficients(&self, c: &mut [f64]) -> f64;
    /// Replaces the current state by `y_new` (e.g. a projection onto the constraint manifold)
    /// and recomputes everything the next step needs at the current time: for DOPRI5 the FSAL
    /// derivative f(t, y) (one `rhs` call), for RODAS4 f and the Jacobian (computed lazily at the
    /// next step). The dense output of the last step is left unchanged, i.e. it still describes
    /// the unprojected trajectory.
    fn set_state<S: OdeSystem>(&mut self, sys: &mut S, y_new: &[f64]) -> Result<(), OdeError>;
    /// Counters since the last `init`.
    fn stats(&self) -> Stats;
}

/// Which zero crossings of an event function g are detected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Direction {
    /// Both directions.
    #[default]
    Either,
    /// g goes from negative to non-negative.
    Rising,
    /// g goes from positive to non-positive.
    Falling,
}

/// Event function type: g(t, y) → f64, a zero crossing of which is an event.
pub type EventFn<'a> = Box<dyn FnMut(f64, &[f64]) -> f64 + 'a>;

/// An event g(t, y) = 0, e.g. a foot height reaching zero (contact) or a contact force
/// changing sign (lift-off).
///
/// Detection is by a sign change of g between consecutive accepted steps (as in SciPy's
/// `solve_ivp`): a crossing and re-crossing within one step is not seen, so keep `h_max`
/// below the shortest expected event separation. The crossing is then located by Brent's
/// method on g(t, y_dense(t)) to 4 ulp of t (or ε · step length near t = 0); the reported time is the end of the final
/// bracket that lies *after* the crossing, so g(t_event, y_event) already has the new sign (or
/// is 0) and a restart from the event state does not detect the same event again. A start
/// exactly on g = 0 is not an event. If the step hook modifies the state, g is re-evaluated
/// at the modified state, so a sign change caused by the modification itself is not an event.
pub struct Event<'a> {
    /// The event function.
    pub g: EventFn<'a>,
    /// Which crossings count.
    pub direction: Direction,
    /// Whether integration stops at this event.
    pub terminal: bool,
}

impl<'a> Event<'a> {
    /// A non-terminal event detected in both directions.
    pub fn new(g: impl FnMut(f64, &[f64]) -> f64 + 'a) -> Self {
        Event {
            g: Box::new(g),
            direction: Direction::Either,
            terminal: false,
        }
    }
    /// Sets the detected direction.
    pub fn direction(mut self, d: Direction) -> Self {
        self.direction = d;
        self
    }
    /// Makes the event terminal (integration stops at the first terminal event).
    pub fn terminal(mut self, terminal: bool) -> Self {
        self.terminal = terminal;
        self
    }
}

/// What the per-step hook asks the driver to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepAction {
    /// Nothing changed; continue.
    Continue,
    /// The hook modified y in place; the integrator recomputes its derivative (FSAL) data.
    Modified,
    /// Stop the integration after this step.
    Stop,
}

/// Per-step hook: called after every accepted step with (t, y) and may modify y in place.
pub type StepHook<'a> = Box<dyn FnMut(f64, &mut [f64]) -> StepAction + 'a>;

/// Output and control options of [`crate::solve_dopri5`] / [`crate::solve_rodas4`].
#[derive(Default)]
pub struct SolveConfig<'a> {
    /// Times at which the solution is wanted (monotone in the direction of integration, within
    /// [t0, t_end]). Filled from the dense output. `None`: every accepted step is recorded,
    /// starting with (t0, y0), as SciPy does.
    pub t_eval: Option<&'a [f64]>,
    /// Events to locate.
    pub events: Vec<Event<'a>>,
    /// Hook after each accepted step (after event location and `t_eval` output of that step,
    /// before the step point is recorded). If it returns [`StepAction::Modified`], the
    /// integrator's derivative at the new state is recomputed (one extra `rhs` call); without
    /// this, DOPRI5 would reuse the FSAL derivative of the unmodified state.
    pub on_step: Option<StepHook<'a>>,
    /// Store the continuous extension of every step ([`Solution::dense`]).
    pub dense_output: bool,
}

/// One located event.
#[derive(Debug, Clone, PartialEq)]
pub struct EventHit {
    /// Index into [`SolveConfig::events`].
    pub index: usize,
    /// Event time.
    pub t: f64,
    /// State at the event (from the dense output).
    pub y: Vec<f64>,
    /// `true` if g rose through zero, `false` if it fell.
    pub rising: bool,
}

/// Why the integration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// t_end was reached.
    Finished,
    /// A terminal event occurred (index into [`SolveConfig::events`]).
    TerminalEvent(usize),
    /// The step hook returned [`StepAction::Stop`].
    StoppedByHook,
}

/// Piecewise-polynomial continuous solution over all steps.
///
/// Segment k covers [t_k, t_k + h_k] with y = Σ_{j=0}^{4} c_{k,j} s^j, s = (t − t_k)/h_k.
/// For DOPRI5 this is the 4th-order Dormand–Prince extension, for RODAS4 the 3rd-order one.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DenseOutput {
    dim: usize,
    t_start: Vec<f64>,
    h: Vec<f64>,
    coeffs: Vec<f64>,
    t_last: f64,
}

impl DenseOutput {
    /// Number of segments (steps).
    pub fn segments(&self) -> usize {
        self.t_start.len()
    }

    /// Time range covered, (t0, t_final) in the order of integration.
    pub fn range(&self) -> Option<(f64, f64)> {
        self.t_start.first().map(|&t0| (t0, self.t_last))
    }

    /// Evaluates y(t) into `out` (length n). Errors if t is outside the covered range or `out`
    /// has the wrong length.
    pub fn eval(&self, t: f64, out: &mut [f64]) -> Result<(), OdeError> {
        let n = self.dim;
        if out.len() != n {
            return Err(OdeError::DimensionMismatch {
                what: "out".into(),
                expected: n,
                got: out.len(),
            });
        }
        let (a, b) = self.range().ok_or_else(|| OdeError::InvalidOption {
            name: "t".into(),
            value: format!("{t}"),
            expected: "a time inside the integrated range, but the dense output is empty".into(),
        })?;
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        if !(t >= lo && t <= hi) {
            return Err(OdeError::InvalidOption {
                name: "t".into(),
                value: format!("{t}"),
                expected: format!("a time in [{lo}, {hi}]"),
            });
        }
        let forward = b >= a;
        // Last segment whose start is not beyond t (in the direction of integration).
        let k = if forward {
            self.t_start.partition_point(|&s| s <= t)
        } else {
            self.t_start.partition_point(|&s| s >= t)
        }
        .max(1)
            - 1;
        let h = self.h[k];
        let s = if h != 0.0 {
            (t - self.t_start[k]) / h
        } else {
            0.0
        };
        let c = &self.coeffs[k * 5 * n..(k + 1) * 5 * n];
        for (i, o) in out.iter_mut().enumerate() {
            let mut v = c[4 * n + i];
            for j in (0..4).rev() {
                v = v * s + c[j * n + i];
            }
            *o = v;
        }
        Ok(())
    }
}

/// Result of a `solve_*` call.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// State dimension n.
    pub dim: usize,
    /// Output times (either every step or `t_eval`).
    pub t: Vec<f64>,
    /// Output states, row-major: `y[k * dim + i]` is component i at `t[k]`.
    pub y: Vec<f64>,
    /// Located events in order of occurrence.
    pub events: Vec<EventHit>,
    /// Why integration ended.
    pub status: Status,
    /// Counters.
    pub stats: Stats,
    /// Time at which integration ended (t_end, or the terminal event / hook stop time).
    pub t_final: f64,
    /// State at `t_final`.
    pub y_final: Vec<f64>,
    /// Continuous solution, if requested by [`SolveConfig::dense_output`].
    pub dense: Option<DenseOutput>,
}

impl Solution {
    /// Number of output points.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// Whether there are no output points.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// State at output point k (panics if k ≥ len, like slice indexing).
    pub fn y_at(&self, k: usize) -> &[f64] {
        &self.y[k * self.dim..(k + 1) * self.dim]
    }
}

/// Brent's method (Brent 1973, ch. 4, "zeroin") on [a, b] with f(a)·f(b) < 0.
/// Returns the end of the final bracket on the side of `b` (the sign of f(b)), or the exact
/// zero if one is hit.
fn brent_after<F: FnMut(f64) -> Result<f64, OdeError>>(
    mut f: F,
    a0: f64,
    b0: f64,
    fa0: f64,
    fb0: f64,
) -> Result<f64, OdeError> {
    let sign_b = fb0 > 0.0;
    // Absolute floor of the tolerance: a few ulp of the bracket width, so that brackets near
    // t = 0 terminate too.
    let floor = f64::EPSILON * (b0 - a0).abs();
    let (mut a, mut b, mut fa, mut fb) = (a0, b0, fa0, fb0);
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if (fb > 0.0) == (fc > 0.0) && fb != 0.0 && fc != 0.0 {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = (4.0 * f64::EPSILON * b.abs())
            .max(floor)
            .max(f64::MIN_POSITIVE);
        let m = 0.5 * (c - b);
        if fb == 0.0 {
            return Ok(b);
        }
        if m.abs() <= tol {
            // Root in [b, c]: return the end with the sign of the original f(b0).
            return Ok(if (fb > 0.0) == sign_b { b } else { c });
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b)?;
    }
    Ok(if (fb > 0.0) == sign_b { b } else { c })
}

fn eval_g(ev: &mut Event<'_>, k: usize, t: f64, y: &[f64]) -> Result<f64, OdeError> {
    let g = (ev.g)(t, y);
    if g.is_finite() {
        Ok(g)
    } else {
        Err(OdeError::NonFinite {
            what: format!("event function {k}"),
            t,
            component: 0,
            value: g,
        })
    }
}

fn validate_t_eval(te: &[f64], t0: f64, t_end: f64) -> Result<(), OdeError> {
    let dir = if t_end >= t0 { 1.0 } else { -1.0 };
    let (lo, hi) = if dir > 0.0 { (t0, t_end) } else { (t_end, t0) };
    for (k, &t) in te.iter().enumerate() {
        if !(t >= lo && t <= hi) {
            return Err(OdeError::InvalidOption {
                name: format!("t_eval[{k}]"),
                value: format!("{t}"),
                expected: format!("a time in [{lo}, {hi}]"),
            });
        }
        if k > 0 && dir * (t - te[k - 1]) < 0.0 {
            return Err(OdeError::InvalidOption {
                name: format!("t_eval[{k}]"),
                value: format!("{t}"),
                expected: format!(
                    "t_eval sorted in the direction of integration (previous value {})",
                    te[k - 1]
                ),
            });
        }
    }
    Ok(())
}

/// Runs an initialised stepper to its end time, handling outputs, events and the hook.
pub(crate) fn drive<S: OdeSystem, St: Stepper>(
    st: &mut St,
    sys: &mut S,
    t_end: f64,
    cfg: &mut SolveConfig<'_>,
) -> Result<Solution, OdeError> {
    let n = st.dim();
    let t0 = st.t();
    let dir = if t_end >= t0 { 1.0 } else { -1.0 };
    if let Some(te) = cfg.t_eval {
        validate_t_eval(te, t0, t_end)?;
    }
    let mut sol = Solution {
        dim: n,
        t: Vec::new(),
        y: Vec::new(),
        events: Vec::new(),
        status: Status::Finished,
        stats: Stats::default(),
        t_final: t0,
        y_final: Vec::new(),
        dense: if cfg.dense_output {
            Some(DenseOutput {
                dim: n,
                t_last: t0,
                ..Default::default()
            })
        } else {
            None
        },
    };
    let mut ybuf = vec![0.0; n];
    let mut cbuf = vec![0.0; 5 * n];
    let mut te_idx = 0usize;
    match cfg.t_eval {
        None => {
            sol.t.push(t0);
            sol.y.extend_from_slice(st.y());
        }
        Some(te) => {
            while te_idx < te.len() && te[te_idx] == t0 {
                sol.t.push(t0);
                sol.y.extend_from_slice(st.y());
                te_idx += 1;
            }
        }
    }
    let n_ev = cfg.events.len();
    let mut g_old = vec![0.0; n_ev];
    let mut g_new = vec![0.0; n_ev];
    for (k, ev) in cfg.events.iter_mut().enumerate() {
        g_old[k] = eval_g(ev, k, t0, st.y())?;
    }
    // (time, event index, rising) of the crossings inside one step.
    let mut hits: Vec<(f64, usize, bool)> = Vec::with_capacity(n_ev);

    while !st.finished() {
        let done = st.step(sys)?;
        let (ta, tb) = (st.t_old(), st.t());

        // 1. Events on this step.
        hits.clear();
        for (k, ev) in cfg.events.iter_mut().enumerate() {
            let gn = eval_g(ev, k, tb, st.y())?;
            g_new[k] = gn;
            let go = g_old[k];
            let rising = go < 0.0 && gn >= 0.0;
            let falling = go > 0.0 && gn <= 0.0;
            let wanted = match ev.direction {
                Direction::Either => rising || falling,
                Direction::Rising => rising,
                Direction::Falling => falling,
            };
            if !wanted {
                continue;
            }
            let t_root = if gn == 0.0 {
                tb
            } else {
                let stref = &*st;
                let yb = &mut ybuf;
                brent_after(
                    |t| {
                        stref.dense_eval(t, yb);
                        eval_g(ev, k, t, yb)
                    },
                    ta,
                    tb,
                    go,
                    gn,
                )?
            };
            hits.push((t_root, k, rising));
        }
        hits.sort_by(|a, b| (dir * a.0).total_cmp(&(dir * b.0)));
        let mut terminal: Option<(f64, usize)> = None;
        for &(t, k, rising) in &hits {
            st.dense_eval(t, &mut ybuf);
            sol.events.push(EventHit {
                index: k,
                t,
                y: ybuf.clone(),
                rising,
            });
            if cfg.events[k].terminal {
                terminal = Some((t, k));
                break;
            }
        }
        let t_stop = terminal.map_or(tb, |(t, _)| t);

        // 2. Requested output times within this step.
        if let Some(te) = cfg.t_eval {
            while te_idx < te.len() && dir * (te[te_idx] - t_stop) <= 0.0 {
                let t = te[te_idx];
                if t == tb && terminal.is_none() {
                    sol.y.extend_from_slice(st.y());
                } else {
                    st.dense_eval(t, &mut ybuf);
                    sol.y.extend_from_slice(&ybuf);
                }
                sol.t.push(t);
                te_idx += 1;
            }
        }

        // 3. Dense output of this step.
        if let Some(d) = sol.dense.as_mut() {
            let h = st.dense_coefficients(&mut cbuf);
            d.t_start.push(ta);
            d.h.push(h);
            d.coeffs.extend_from_slice(&cbuf);
            d.t_last = t_stop;
        }

        if let Some((t, k)) = terminal {
            st.dense_eval(t, &mut ybuf);
            if cfg.t_eval.is_none() {
                sol.t.push(t);
                sol.y.extend_from_slice(&ybuf);
            }
            sol.status = Status::TerminalEvent(k);
            sol.t_final = t;
            sol.y_final = ybuf.clone();
            sol.stats = st.stats();
            return Ok(sol);
        }

        // 4. Hook.
        let mut stop = false;
        if let Some(hook) = cfg.on_step.as_mut() {
            ybuf.copy_from_slice(st.y());
            match hook(tb, &mut ybuf) {
                StepAction::Continue => {}
                StepAction::Modified => {
                    check_finite("state returned by on_step", tb, &ybuf)?;
                    st.set_state(sys, &ybuf)?;
                    for (k, ev) in cfg.events.iter_mut().enumerate() {
                        g_new[k] = eval_g(ev, k, tb, st.y())?;
                    }
                }
                StepAction::Stop => stop = true,
            }
        }
        std::mem::swap(&mut g_old, &mut g_new);

        // 5. Step point.
        if cfg.t_eval.is_none() {
            sol.t.push(tb);
            sol.y.extend_from_slice(st.y());
        }
        if stop {
            sol.status = Status::StoppedByHook;
            break;
        }
        if done {
            break;
        }
    }
    sol.t_final = st.t();
    sol.y_final = st.y().to_vec();
    sol.stats = st.stats();
    Ok(sol)
}
