//! State and bookkeeping shared by both steppers: the current and previous point, the
//! direction and bound of the integration, the proposed step, the statistics, and the
//! start / trial-step / accept / state-replacement logic around the method-specific stages.
//!
//! The method-specific parts (stages, error estimate, step-size factor, dense output) stay in
//! `dopri5.rs` and `rodas4.rs`; nothing here allocates after [`StepCore::new`].

use crate::common::{call_rhs, check_finite, select_initial_step, validate_start, Stats};
use crate::error::OdeError;
use crate::system::OdeSystem;

/// Common state of a one-step integrator.
#[derive(Debug, Clone)]
pub(crate) struct StepCore {
    /// Dimension of the state.
    pub n: usize,
    /// Absolute tolerance per component (length n).
    pub atol: Vec<f64>,
    /// Current time (end of the last accepted step).
    pub t: f64,
    /// Start of the last accepted step.
    pub t_old: f64,
    /// End time of the integration.
    pub t_bound: f64,
    /// Direction of integration, ±1.
    pub dir: f64,
    /// Step magnitude proposed for the next step (s).
    pub h_abs: f64,
    /// Signed size of the last accepted step (s).
    pub h_prev: f64,
    /// Current state.
    pub y: Vec<f64>,
    /// State at `t_old`.
    pub y_old: Vec<f64>,
    /// Trial state at the end of the step being attempted.
    pub y_new: Vec<f64>,
    /// f(t, y) at the current point.
    pub f: Vec<f64>,
    /// Counters since the last `init`.
    pub stats: Stats,
    /// `init` has completed.
    pub initialised: bool,
    /// `t_bound` has been reached.
    pub finished: bool,
    /// At least one step has been accepted since `init`.
    pub has_step: bool,
}

impl StepCore {
    /// Work vectors for dimension `n` with the expanded absolute tolerance.
    pub fn new(n: usize, atol: Vec<f64>) -> Self {
        StepCore {
            n,
            atol,
            t: 0.0,
            t_old: 0.0,
            t_bound: 0.0,
            dir: 1.0,
            h_abs: 0.0,
            h_prev: 0.0,
            y: vec![0.0; n],
            y_old: vec![0.0; n],
            y_new: vec![0.0; n],
            f: vec![0.0; n],
            stats: Stats::default(),
            initialised: false,
            finished: false,
            has_step: false,
        }
    }

    /// Starts an integration from (t0, y0) towards t_end: validates the input, resets the
    /// statistics, evaluates f(t0, y0) and sets the first step: `h0` (bounded by `h_max` and
    /// the interval) or the automatic selection for an error estimator of order `order`.
    /// `scratch_y` and `scratch_f` (length n; `None`: `y_new`) are overwritten.
    #[allow(clippy::too_many_arguments)]
    pub fn init<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
        h0: Option<f64>,
        h_max: f64,
        order: f64,
        rtol: f64,
        scratch_y: &mut [f64],
        scratch_f: Option<&mut [f64]>,
    ) -> Result<(), OdeError> {
        self.initialised = false;
        if sys.dim() != self.n {
            return Err(OdeError::DimensionMismatch {
                what: "system (OdeSystem::dim)".into(),
                expected: self.n,
                got: sys.dim(),
            });
        }
        validate_start(self.n, t0, y0, t_end)?;
        self.stats = Stats::default();
        self.t = t0;
        self.t_old = t0;
        self.t_bound = t_end;
        self.dir = if t_end >= t0 { 1.0 } else { -1.0 };
        self.y.copy_from_slice(y0);
        self.y_old.copy_from_slice(y0);
        self.has_step = false;
        call_rhs(sys, t0, &self.y, &mut self.f, &mut self.stats, || {
            "initial derivative".into()
        })?;
        check_finite("rhs at the initial state", t0, &self.f)?;
        self.h_abs = match h0 {
            Some(h) => h.min(h_max).min((t_end - t0).abs()),
            None => select_initial_step(
                sys,
                t0,
                &self.y,
                &self.f,
                t_end,
                h_max,
                self.dir,
                order,
                rtol,
                &self.atol,
                scratch_y,
                match scratch_f {
                    Some(s) => s,
                    None => &mut self.y_new,
                },
                &mut self.stats,
            )?,
        };
        self.finished = t0 == t_end;
        self.initialised = true;
        Ok(())
    }

    /// Start of `Stepper::step`: `Some(result)` if there is nothing to do (not initialised, or
    /// already at the end), `None` to go on.
    pub fn step_guard(&self) -> Option<Result<bool, OdeError>> {
        if !self.initialised {
            Some(Err(OdeError::NotInitialised))
        } else if self.finished {
            Some(Ok(true))
        } else {
            None
        }
    }

    /// Prepares a trial step of magnitude `*h_abs` from the current time: fails if it is
    /// below `h_min` or the attempt budget `max_steps` is used up, truncates it at the end
    /// time, stores the truncated magnitude in `*h_abs` and returns (t_new, signed h).
    pub fn trial(
        &self,
        h_abs: &mut f64,
        h_min: f64,
        max_steps: usize,
    ) -> Result<(f64, f64), OdeError> {
        let t = self.t;
        if *h_abs < h_min {
            return Err(OdeError::StepTooSmall {
                t,
                h: *h_abs,
                h_min,
            });
        }
        if self.stats.accepted_steps + self.stats.rejected_steps >= max_steps {
            return Err(OdeError::MaxSteps {
                t,
                t_end: self.t_bound,
                max_steps,
            });
        }
        let mut t_new = t + *h_abs * self.dir;
        if self.dir * (t_new - self.t_bound) > 0.0 {
            t_new = self.t_bound;
        }
        let h = t_new - t;
        *h_abs = h.abs();
        Ok((t_new, h))
    }

    /// Accepts the step of signed size `h` to `t_new` (whose state is in `y_new`) and proposes
    /// `h_next` for the next one. Returns whether the end time has been reached.
    pub fn accept(&mut self, t_new: f64, h: f64, h_next: f64) -> bool {
        std::mem::swap(&mut self.y_old, &mut self.y);
        std::mem::swap(&mut self.y, &mut self.y_new);
        self.t_old = self.t;
        self.t = t_new;
        self.h_prev = h;
        self.h_abs = h_next;
        self.stats.accepted_steps += 1;
        self.has_step = true;
        self.finished = self.dir * (self.t - self.t_bound) >= 0.0;
        self.finished
    }

    /// Whether the continuous extension is degenerate (no step yet, or a zero step), in which
    /// case it is the constant current state.
    pub fn dense_is_constant(&self) -> bool {
        !self.has_step || self.h_prev == 0.0
    }

    /// Validates `y_new` (length n, finite) and makes it the current state.
    pub fn replace_state(&mut self, y_new: &[f64]) -> Result<(), OdeError> {
        if !self.initialised {
            return Err(OdeError::NotInitialised);
        }
        if y_new.len() != self.n {
            return Err(OdeError::DimensionMismatch {
                what: "y_new".into(),
                expected: self.n,
                got: y_new.len(),
            });
        }
        check_finite("y_new", self.t, y_new)?;
        self.y.copy_from_slice(y_new);
        Ok(())
    }
}

/// The [`crate::Stepper`] accessors that only read the [`StepCore`] in field `core`.
macro_rules! core_accessors {
    () => {
        fn dim(&self) -> usize {
            self.core.n
        }
        fn t(&self) -> f64 {
            self.core.t
        }
        fn t_old(&self) -> f64 {
            self.core.t_old
        }
        fn y(&self) -> &[f64] {
            &self.core.y
        }
        fn finished(&self) -> bool {
            self.core.finished
        }
        fn stats(&self) -> Stats {
            self.core.stats
        }
    };
}
pub(crate) use core_accessors;
