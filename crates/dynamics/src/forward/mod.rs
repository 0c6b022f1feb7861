//! Planar forward dynamics: `(initial state, drives) => trajectories`, in two independent
//! formulations that check each other.
//!
//! - [`natural`]: natural coordinates with Lagrange multipliers, the augmented system
//!   `[M Cᵀ; C 0][q̈; λ] = [f + Bτ; ξ]` of seed 003 (its eq. 2), Baumgarte stabilisation and an
//!   optional projection onto the constraint manifold after every accepted step;
//! - [`projection`]: the ODE in independent coordinates `Dᵀ M D q̈ = Dᵀ (f + Bτ − M γ)` (Blajer,
//!   seed 000), which has no constraints to drift.
//!
//! Both are integrated by Dormand–Prince 5(4) (SciPy's `RK45` step control) or, for stiff
//! problems, RODAS4 ([`myodyn_ode`]); the step counts and right-hand-side evaluations are
//! reported.
//!
//! # Drives and loads ([`Drive`])
//! - `torque`: net joint torques per segment as time series, in the inverse-dynamics convention
//!   (`torque[i]` = moment of the parent ON segment `i`, CCW +, and its reaction on the parent).
//!   A root segment's torque acts on it alone (its other half would act on the unmodelled
//!   platform/pelvis), as in seed 003's `Bτ`.
//! - `root_force`: a force (N, ground axes) on the root point — with [`RootJoint::Free`] and the
//!   hip reaction that inverse dynamics found, this is seed 003's forward setting (its `f` holds
//!   gravity and the hip reaction).
//! - `point_load`: a point load (force at a ground point + free moment), e.g. the measured ground
//!   reaction at the centre of pressure, applied at that ground point of the segment.
//! - Gravity acts along −y with `model.gravity`.
//!
//! With no drive at all the motion is passive (zero torques).
//!
//! # Root
//! [`RootJoint::Pinned`] holds the root point at its initial position (a leg hanging from a fixed
//! hip); [`RootJoint::Free`] gives it two degrees of freedom. The model's own
//! [`myodyn_model::RootMode`] (how inverse dynamics treated the root) is not used.

pub mod muscle_drive;
pub mod natural;
pub mod projection;
pub mod series;

pub use series::{Interpolation, Series};

use crate::planar::{PointKinematics, PointLoad, SegmentKinematics};
use myodyn_model::PlanarModel;
use myodyn_ode::{Dopri5, Dopri5Options, OdeError, OdeSystem, Rodas4, Rodas4Options, Stats, Stepper};

/// Errors of forward dynamics.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ForwardError {
    /// Bad input: sizes, times, non-finite values (the message names the input and the sample).
    #[error("forward dynamics input: {0}")]
    Input(String),
    /// The integrator failed (step size underflow, too many steps, a singular system at some t).
    #[error("forward dynamics integration ({formulation} formulation): {source}")]
    Integration {
        /// Formulation name.
        formulation: &'static str,
        /// The integrator's error (it carries the time).
        source: OdeError,
    },
}

/// Which equations of motion to integrate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Formulation {
    /// Natural coordinates with multipliers ([`natural`]).
    Natural,
    /// Independent coordinates by projection ([`projection`]).
    Projection,
}

impl Formulation {
    /// `"natural"` / `"projection"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Natural => "natural",
            Self::Projection => "projection",
        }
    }
}

/// How the root point moves in the simulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RootJoint {
    /// Held at its initial position (revolute joint to the ground).
    Pinned,
    /// Free: two translational degrees of freedom.
    Free,
}

/// Integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integrator {
    /// Explicit Dormand–Prince 5(4) with dense output.
    Dopri5,
    /// L-stable Rosenbrock RODAS4 (numerical Jacobian), for stiff problems.
    Rodas4,
}

/// Baumgarte stabilisation parameters (s⁻¹): `Φ̈ + 2α Φ̇ + β² Φ = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Baumgarte {
    /// Damping rate α, s⁻¹.
    pub alpha: f64,
    /// Natural frequency β, s⁻¹.
    pub beta: f64,
}

impl Default for Baumgarte {
    /// α = β = 10 s⁻¹ (critically damped at a 0.1 s time constant; fast against the motion,
    /// slow against the integrator's step).
    fn default() -> Self {
        Self { alpha: 10.0, beta: 10.0 }
    }
}

/// A point load given as a time series on one segment: channels `[f_x, f_y, p_x, p_y, m_z]`
/// (N, N, m, m, N·m; ground axes; `p` the ground point of application).
#[derive(Debug, Clone, PartialEq)]
pub struct PointLoadSeries {
    /// Segment index.
    pub segment: usize,
    /// The 5 channels.
    pub series: Series,
}

/// External drives of a simulation (see the module docs); `Drive::default()` is passive.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Drive {
    /// Joint torques, one channel per segment (N·m).
    pub torque: Option<Series>,
    /// Force on the root point, 2 channels (N).
    pub root_force: Option<Series>,
    /// A point load on a segment.
    pub point_load: Option<PointLoadSeries>,
}

/// Drive values at one time (workspace).
#[derive(Debug, Clone)]
pub(crate) struct DriveValues {
    pub torque: Vec<f64>,
    pub root_force: [f64; 2],
    pub load: Option<PointLoad>,
    buf: [f64; 5],
}

impl DriveValues {
    pub(crate) fn new(model: &PlanarModel, d: &Drive) -> Result<Self, ForwardError> {
        let nseg = model.n_segments();
        if let Some(s) = &d.torque {
            if s.channels() != nseg {
                return Err(ForwardError::Input(format!("torque drive has {} channels, model '{}' has {nseg} segments (one channel per segment)", s.channels(), model.name)));
            }
        }
        if let Some(s) = &d.root_force {
            if s.channels() != 2 {
                return Err(ForwardError::Input(format!("root force drive has {} channels, expected 2 (f_x, f_y)", s.channels())));
            }
        }
        if let Some(l) = &d.point_load {
            if l.series.channels() != 5 {
                return Err(ForwardError::Input(format!("point load has {} channels, expected 5 (f_x, f_y, p_x, p_y, m_z)", l.series.channels())));
            }
            if l.segment >= nseg {
                return Err(ForwardError::Input(format!("point load on segment index {}, model '{}' has {nseg} segments", l.segment, model.name)));
            }
        }
        Ok(Self { torque: vec![0.0; nseg], root_force: [0.0; 2], load: None, buf: [0.0; 5] })
    }

    pub(crate) fn eval(&mut self, d: &Drive, t: f64) {
        match &d.torque {
            Some(s) => s.eval(t, &mut self.torque),
            None => self.torque.iter_mut().for_each(|v| *v = 0.0),
        }
        match &d.root_force {
            Some(s) => s.eval(t, &mut self.root_force),
            None => self.root_force = [0.0; 2],
        }
        self.load = d.point_load.as_ref().map(|l| {
            l.series.eval(t, &mut self.buf);
            let b = self.buf;
            PointLoad { segment: l.segment, force: [b[0], b[1]], point: [b[2], b[3]], moment: b[4] }
        });
    }
}

/// Initial state in joint coordinates: root point position and velocity (m, m/s), absolute
/// segment angles θ (rad, CCW from +x of proximal → distal) and their rates (rad/s).
#[derive(Debug, Clone, PartialEq)]
pub struct InitialState {
    /// Root point position, m.
    pub root_position: [f64; 2],
    /// Root point velocity, m/s (ignored for a pinned root).
    pub root_velocity: [f64; 2],
    /// θ per segment, rad.
    pub theta: Vec<f64>,
    /// θ̇ per segment, rad/s.
    pub omega: Vec<f64>,
}

impl InitialState {
    /// From one frame of segment kinematics (e.g. the first frame of inverse dynamics): θ and
    /// θ̇ from `p`, `ṗ`; the root point is segment 0's proximal landmark and its velocity
    /// `v_C − ω × (r_C − r_root)` of the first root segment.
    pub fn from_segment_kinematics(model: &PlanarModel, sk: &SegmentKinematics) -> Result<Self, ForwardError> {
        let nseg = model.n_segments();
        if sk.p.len() != nseg || sk.pd.len() != nseg || sk.prox.len() != nseg {
            return Err(ForwardError::Input(format!("initial segment kinematics: {} segments for model '{}' with {nseg}", sk.p.len(), model.name)));
        }
        let rs = model.segments.iter().position(|s| s.parent.is_none()).ok_or_else(|| ForwardError::Input("model has no root segment".into()))?;
        let r = sk.prox[rs];
        let (c, vc, w) = ([sk.p[rs][0], sk.p[rs][1]], [sk.pd[rs][0], sk.pd[rs][1]], sk.pd[rs][2]);
        let rel = [r[0] - c[0], r[1] - c[1]];
        let v = [vc[0] - w * rel[1], vc[1] + w * rel[0]];
        let st = Self { root_position: r, root_velocity: v, theta: sk.p.iter().map(|p| p[2]).collect(), omega: sk.pd.iter().map(|p| p[2]).collect() };
        st.check(model)?;
        Ok(st)
    }

    fn check(&self, model: &PlanarModel) -> Result<(), ForwardError> {
        let nseg = model.n_segments();
        if self.theta.len() != nseg || self.omega.len() != nseg {
            return Err(ForwardError::Input(format!("initial state: {} angles and {} rates for model '{}' with {nseg} segments", self.theta.len(), self.omega.len(), model.name)));
        }
        let all = self.root_position.iter().chain(&self.root_velocity).chain(&self.theta).chain(&self.omega);
        if let Some(v) = all.clone().find(|v| !v.is_finite()) {
            return Err(ForwardError::Input(format!("initial state is not finite: {v}")));
        }
        Ok(())
    }
}

/// Options of [`simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct ForwardOptions {
    /// Equations of motion.
    pub formulation: Formulation,
    /// Root point.
    pub root: RootJoint,
    /// Integrator.
    pub integrator: Integrator,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance (units of the state: m, rad, m/s, rad/s).
    pub atol: f64,
    /// Maximum step, s.
    pub h_max: f64,
    /// Step limit.
    pub max_steps: usize,
    /// Baumgarte stabilisation (natural formulation only; `None`: off).
    pub baumgarte: Option<Baumgarte>,
    /// Project positions and velocities onto the constraint manifold after each accepted step
    /// (natural formulation only).
    pub project: bool,
    /// Output times (s, increasing, inside the simulated interval); empty: every accepted step.
    pub output_times: Vec<f64>,
}

impl Default for ForwardOptions {
    /// Natural coordinates, free root, DOPRI5 at rtol 1e-8 / atol 1e-10, Baumgarte α = β = 10 s⁻¹
    /// and projection on, output at every step.
    fn default() -> Self {
        Self {
            formulation: Formulation::Natural,
            root: RootJoint::Free,
            integrator: Integrator::Dopri5,
            rtol: 1e-8,
            atol: 1e-10,
            h_max: f64::INFINITY,
            max_steps: 1_000_000,
            baumgarte: Some(Baumgarte::default()),
            project: true,
            output_times: Vec::new(),
        }
    }
}

/// Result of [`simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct ForwardResult {
    /// Output times, s.
    pub time: Vec<f64>,
    /// Basic point positions per output time, `points[k][p]` for landmark `model.points[p]`, m.
    pub points: Vec<Vec<[f64; 2]>>,
    /// Basic point velocities, same layout, m/s.
    pub velocities: Vec<Vec<[f64; 2]>>,
    /// Constraint violation at each output time (m): the largest `| |d| − L |` over the
    /// segments (and the pinned root's displacement). 0 for the projection formulation.
    pub violation: Vec<f64>,
    /// End time of every accepted step, s.
    pub step_time: Vec<f64>,
    /// Constraint violation at the end of every accepted step before the projection (m): the
    /// drift one step makes (with projection off, the drift carried on).
    pub step_violation: Vec<f64>,
    /// Largest violation of the reported trajectory (outputs and the carried step states), m.
    pub max_constraint_violation: f64,
    /// Largest of [`step_violation`](Self::step_violation), m.
    pub max_violation_before_projection: f64,
    /// Integrator counters (steps, rejected steps, rhs evaluations; the projection's derivative
    /// refreshes are included in the rhs count).
    pub stats: Stats,
    /// Formulation used.
    pub formulation: Formulation,
}

/// Internal interface of the two formulations.
pub(crate) trait ForwardSystem: OdeSystem {
    fn initial_state(&mut self, init: &InitialState) -> Vec<f64>;
    fn violation(&self, y: &[f64]) -> f64;
    fn project(&mut self, y: &mut [f64]) -> Result<(), ForwardError>;
    fn points(&mut self, y: &[f64], r: &mut [[f64; 2]], v: &mut [[f64; 2]]);
    fn supports_projection(&self) -> bool;
}

/// Simulate from `init` at `t0` to `t_end` (s) under `drive`.
///
/// Stages: build the formulation's state from `init` → integrate step by step → after each
/// accepted step: outputs in the step from the dense output (projected onto the manifold when
/// `project` is on), the step's constraint violation, then the projection of the carried state
/// (and the integrator's derivative refresh).
pub fn simulate(model: &PlanarModel, drive: &Drive, init: &InitialState, t0: f64, t_end: f64, opts: &ForwardOptions) -> Result<ForwardResult, ForwardError> {
    init.check(model)?;
    if !(t0.is_finite() && t_end.is_finite() && t_end > t0) {
        return Err(ForwardError::Input(format!("time interval [{t0}, {t_end}] s: need finite t0 < t_end")));
    }
    for (i, w) in opts.output_times.windows(2).enumerate() {
        if !(w[1] >= w[0]) {
            return Err(ForwardError::Input(format!("output time {} ({} s) is before the previous one ({} s)", i + 1, w[1], w[0])));
        }
    }
    if let (Some(a), Some(b)) = (opts.output_times.first(), opts.output_times.last()) {
        if *a < t0 - 1e-12 || *b > t_end + 1e-12 || !a.is_finite() || !b.is_finite() {
            return Err(ForwardError::Input(format!("output times {a} … {b} s lie outside the simulated interval [{t0}, {t_end}] s")));
        }
    }
    let name = opts.formulation.name();
    match opts.formulation {
        Formulation::Natural => {
            let mut sys = natural::NaturalForward::new(model, drive, opts.root, init.root_position, opts.baumgarte)?;
            run(&mut sys, model, init, t0, t_end, opts, name)
        }
        Formulation::Projection => {
            let mut sys = projection::ProjectionForward::new(model, drive, opts.root, init.root_position)?;
            run(&mut sys, model, init, t0, t_end, opts, name)
        }
    }
}

fn run<S: ForwardSystem>(sys: &mut S, model: &PlanarModel, init: &InitialState, t0: f64, t_end: f64, opts: &ForwardOptions, name: &'static str) -> Result<ForwardResult, ForwardError> {
    let ode = |source: OdeError| ForwardError::Integration { formulation: name, source };
    let y0 = sys.initial_state(init);
    let n = y0.len();
    match opts.integrator {
        Integrator::Dopri5 => {
            let mut o = Dopri5Options::with_tol(opts.rtol, opts.atol);
            o.h_max = opts.h_max;
            o.max_steps = opts.max_steps;
            let mut st = Dopri5::new(n, o).map_err(ode)?;
            st.init(sys, t0, &y0, t_end).map_err(ode)?;
            drive_loop(&mut st, sys, model, t0, opts, name)
        }
        Integrator::Rodas4 => {
            let mut o = Rodas4Options::with_tol(opts.rtol, opts.atol);
            o.h_max = opts.h_max;
            o.max_steps = opts.max_steps;
            let mut st = Rodas4::new(n, o).map_err(ode)?;
            st.init(sys, t0, &y0, t_end).map_err(ode)?;
            drive_loop(&mut st, sys, model, t0, opts, name)
        }
    }
}

fn drive_loop<T: Stepper, S: ForwardSystem>(st: &mut T, sys: &mut S, model: &PlanarModel, t0: f64, opts: &ForwardOptions, name: &'static str) -> Result<ForwardResult, ForwardError> {
    let ode = |source: OdeError| ForwardError::Integration { formulation: name, source };
    let n = st.dim();
    let np = model.points.len();
    let project = opts.project && sys.supports_projection();
    let mut res = ForwardResult {
        time: Vec::new(),
        points: Vec::new(),
        velocities: Vec::new(),
        violation: Vec::new(),
        step_time: Vec::new(),
        step_violation: Vec::new(),
        max_constraint_violation: 0.0,
        max_violation_before_projection: 0.0,
        stats: Stats::default(),
        formulation: opts.formulation,
    };
    let mut buf = vec![0.0; n];
    let mut r = vec![[0.0; 2]; np];
    let mut v = vec![[0.0; 2]; np];
    let every_step = opts.output_times.is_empty();
    let mut record = |sys: &mut S, t: f64, y: &[f64], res: &mut ForwardResult| {
        sys.points(y, &mut r, &mut v);
        let viol = sys.violation(y);
        res.time.push(t);
        res.points.push(r.clone());
        res.velocities.push(v.clone());
        res.violation.push(viol);
        res.max_constraint_violation = res.max_constraint_violation.max(viol);
    };
    let mut next = 0;
    {
        buf.copy_from_slice(st.y());
        if every_step {
            record(sys, t0, &buf, &mut res);
        }
        while next < opts.output_times.len() && opts.output_times[next] <= t0 {
            record(sys, opts.output_times[next], &buf, &mut res);
            next += 1;
        }
    }
    loop {
        let done = st.step(sys).map_err(ode)?;
        let t = st.t();
        while next < opts.output_times.len() && (opts.output_times[next] <= t || done) {
            let to = opts.output_times[next].min(t);
            st.dense_eval(to, &mut buf);
            if project {
                sys.project(&mut buf)?;
            }
            record(sys, opts.output_times[next], &buf, &mut res);
            next += 1;
        }
        let before = sys.violation(st.y());
        res.step_time.push(t);
        res.step_violation.push(before);
        res.max_violation_before_projection = res.max_violation_before_projection.max(before);
        if project {
            buf.copy_from_slice(st.y());
            sys.project(&mut buf)?;
            st.set_state(sys, &buf).map_err(ode)?;
        }
        let carried = sys.violation(st.y());
        res.max_constraint_violation = res.max_constraint_violation.max(carried);
        if every_step {
            buf.copy_from_slice(st.y());
            record(sys, t, &buf, &mut res);
        }
        if done {
            break;
        }
    }
    res.stats = st.stats();
    Ok(res)
}

/// Mechanical energy `(kinetic, potential)` (J) of the model at point positions `r` and
/// velocities `v` (as in [`ForwardResult::points`]): `Σ ½ m |v_C|² + ½ J_C ω² ` and `Σ m g y_C`,
/// with each segment's COM and ω from its two landmarks.
pub fn mechanical_energy(model: &PlanarModel, r: &[[f64; 2]], v: &[[f64; 2]]) -> (f64, f64) {
    let np = model.points.len();
    let mut pk = PointKinematics::zeros(np);
    pk.r.copy_from_slice(&r[..np]);
    pk.v.copy_from_slice(&v[..np]);
    let mut sk = SegmentKinematics::zeros(model.n_segments());
    sk.fill_from_points(model, &pk);
    let (mut kin, mut pot) = (0.0, 0.0);
    for (i, s) in model.segments.iter().enumerate() {
        let w = sk.pd[i];
        kin += 0.5 * s.mass * (w[0] * w[0] + w[1] * w[1]) + 0.5 * s.inertia * w[2] * w[2];
        pot += s.mass * model.gravity * sk.p[i][1];
    }
    (kin, pot)
}
