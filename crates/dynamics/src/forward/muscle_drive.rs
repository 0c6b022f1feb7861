//! Forward dynamics driven by muscle excitations (issue 5, the muscle drive).
//!
//! The ODE state is the mechanical state of the projection formulation ([`super::projection`]:
//! `y = [q; q̇]`, `q` = the absolute segment angles θ for a pinned root or `[x_root, y_root, θ…]`
//! for a free root) followed by the muscle states:
//!
//! - [`TendonModel::Elastic`]: per muscle the activation `a` and the fibre length `l_M` (m),
//!   `y = [q; q̇; a_1 … a_m; l_M1 … l_Mm]`; `ȧ` by Thelen's activation dynamics
//!   ([`HillParams::activation_derivative`], Thelen 2003 eqs. 1–2), `l̇_M` by the Hill
//!   contraction dynamics with an elastic tendon and fibre damping
//!   ([`HillParams::fibre_velocity`]: `a f_L f_V(ṽ) + β ṽ = f_T / cos α − f_PE`, De Groote et
//!   al. 2016 curves, Millard et al. 2013 damping); the muscle force is the tendon force
//!   `F = F_max f_T(l_T / l_TS)`, `l_T = l_MT − l_M cos α`. This is stiff (at low activation the
//!   fibre time constant is a few ms): use [`Integrator::Rodas4`](super::Integrator::Rodas4).
//! - [`TendonModel::Rigid`]: per muscle only the activation, `y = [q; q̇; a_1 … a_m]`; the force
//!   is the rigid-tendon Hill force `F = a·F_max f_L f_V cos α + F_max f_PE cos α`
//!   ([`HillParams::rigid_tendon_force`], the same relation the load sharing of
//!   `myodyn-muscle` uses), zero for a slack path (`l_MT ≤ l_TS`). Not stiff.
//!
//! Activation is clamped to `[0, 1]` where it enters a force (as in the Hill functions).
//! Excitations `u(t)` are a [`Series`] with one channel per muscle (dimensionless, clamped to
//! `[0, 1]` by the activation dynamics).
//!
//! # Muscle forces as generalised forces
//! The muscle set's bodies are matched to the model's segments by name (`thigh`, `shank`,
//! `foot` for `leg9` on `leg3`); exactly one set body may be unmatched, the *platform* (the
//! `pelvis` of `leg9`, seed 001's moving platform): its frame origin is the model's root point
//! (the hip centre) and its angle is [`PelvisMotion::Fixed`] or [`PelvisMotion::Prescribed`].
//! Each muscle's path gives its `B` column for a unit tension ([`MusclePath::b_column`]: force
//! and moment about the centre of mass per body, seed 000 §3), added with the tension `F_j` to
//! the absolute-coordinate force vector `f` of the segments before the projection
//! `Dᵀ(f + Σ_j F_j b_j − M γ)`. The platform's rows act through the platform's dependence on
//! `q`: it translates with the root point, so with a free root its force rows add to the root
//! translation's generalised force (and cancel the net force the muscle puts on the leg: a
//! muscle then exerts pure joint moments, consistent with a hip reaction from net-joint inverse
//! dynamics); with a pinned root it is fixed and its rows drop out. The generalised force equals
//! `−F ∂ℓ/∂q`, i.e. the joint torques `τ = R F` with the moment arms `R`
//! ([`MuscleSet::moment_arms`]); tests/forward_muscles.rs checks the two routes against each
//! other through the independent natural-coordinate simulation.
//!
//! Other loads of a [`Drive`] (extra joint torques, e.g. reserves; a root force; a point load)
//! are applied as in [`super::simulate`]. Only the projection formulation carries the muscle
//! states (it has no constraints to stabilise, so no projection step has to be reconciled with
//! the muscle states).

use super::{Drive, DriveValues, ForwardError, ForwardOptions, ForwardResult, Formulation, InitialState, Integrator, RootJoint, Series};
use crate::dense::lu_solve_in_place;
use crate::planar::projection::{fill_d, gamma, mass_diagonal, project_mass_and_force, ProjectionData};
use crate::planar::rigid::{point_kinematics, RigidState};
use crate::planar::{cross, PointKinematics, SegmentKinematics};
use myodyn_model::{PlanarModel, RootMode};
use myodyn_muscle::hill::tendon_length_at_force;
use myodyn_muscle::{BodyPose, BodyVel, HillParams, MuscleError, MuscleSet};
use myodyn_ode::{Dopri5, Dopri5Options, OdeError, OdeSystem, RhsError, Rodas4, Rodas4Options, Stats, Stepper};

/// Muscle contraction model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TendonModel {
    /// Elastic tendon: states `a`, `l_M` per muscle (stiff).
    Elastic,
    /// Rigid tendon: state `a` per muscle; fibre length and velocity follow from the path.
    Rigid,
}

/// Orientation of the platform body (the pelvis of `leg9`), whose origin is the root point.
#[derive(Debug, Clone, PartialEq)]
pub enum PelvisMotion {
    /// Constant angle (rad, CCW; 0 = the OpenSim pelvis at its default orientation for `leg9`).
    Fixed(f64),
    /// Prescribed angle and angular velocity: a [`Series`] with 2 channels `[angle (rad),
    /// angular velocity (rad/s)]` (the caller keeps them consistent).
    Prescribed(Series),
}

/// A muscle-excitation drive.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleDrive {
    /// The muscle set (body names matched to the model's segment names, see the module docs).
    pub set: MuscleSet,
    /// Excitations, one channel per muscle of `set` in its order (dimensionless, in `[0, 1]`).
    pub excitation: Series,
    /// Contraction model.
    pub tendon: TendonModel,
    /// Platform (pelvis) orientation.
    pub pelvis: PelvisMotion,
    /// Further loads (torques per segment, root force, point load), as in [`super::simulate`];
    /// `Drive::default()` for none.
    pub other: Drive,
}

/// Initial muscle states.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleInitialState {
    /// Activation per muscle, in `[0, 1]`.
    pub activation: Vec<f64>,
    /// Fibre length per muscle (m), elastic tendon only; `None`: the equilibrium fibre length
    /// ([`equilibrium_fibre_length`]) at the initial pose and velocity. Ignored for a rigid
    /// tendon.
    pub fibre_length: Option<Vec<f64>>,
}

/// Result of [`simulate_muscles`]: the mechanical result plus the muscle quantities at the same
/// output times (`[k][j]`: output time k, muscle j).
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleForwardResult {
    /// Landmark trajectories, step and rhs counts (formulation: projection; no constraint
    /// violation).
    pub mechanics: ForwardResult,
    /// Activation (dimensionless).
    pub activation: Vec<Vec<f64>>,
    /// Fibre length (m): the state for an elastic tendon; the rigid-tendon fibre length (NaN for
    /// a slack path) for a rigid one.
    pub fibre_length: Vec<Vec<f64>>,
    /// Muscle (tendon) force (N).
    pub force: Vec<Vec<f64>>,
    /// Muscle moments about the set's joints `[k][i]` (N·m, `Σ_j R_ij F_j`, CCW on the distal
    /// side; for `leg9`: hip, knee, ankle).
    pub joint_torque: Vec<Vec<f64>>,
    /// Fibre lengths the integration started from (m; elastic tendon only, else empty).
    pub initial_fibre_length: Vec<f64>,
    /// Contraction model used.
    pub tendon: TendonModel,
}

/// The exact inverse of Thelen's activation dynamics ([`HillParams::activation_derivative`]):
/// the excitation `u` that gives activation rate `a_dot` (1/s) at activation `a`:
/// `u = a + ȧ τ_act (0.5 + 1.5 a)` when `ȧ > 0`, `u = a + ȧ τ_deact / (0.5 + 1.5 a)` otherwise.
/// Not clamped: a value outside `[0, 1]` means the activation history is not reachable.
pub fn excitation_from_activation(hill: &HillParams, a: f64, a_dot: f64) -> f64 {
    if a_dot > 0.0 {
        a + a_dot * hill.activation_time * (0.5 + 1.5 * a)
    } else {
        a + a_dot * hill.deactivation_time / (0.5 + 1.5 * a)
    }
}

/// Fibre length (m) of an elastic-tendon muscle in equilibrium at activation `a`, muscle–tendon
/// length `l_mt` (m) and lengthening velocity `v_mt` (m/s): the root of
/// `v_M(l_M) = v_mt cos α(l_M)` (the fibre takes the whole path velocity, the tendon length is
/// momentarily constant; for `v_mt = 0` static equilibrium `a f_L + f_PE = f_T / cos α`), by
/// bisection between a tendon at 3 `F_max` and a slack tendon. A muscle that is slack at the
/// slack-tendon fibre length (no force, the fibre not shortening faster than the path) gets that
/// fibre length.
///
/// # Errors
/// [`MuscleError::FibreCollapsed`] if the path is not longer than the tendon at 3 `F_max` plus
/// the pennation height; errors of [`HillParams::fibre_velocity`].
pub fn equilibrium_fibre_length(hill: &HillParams, a: f64, l_mt: f64, v_mt: f64) -> Result<f64, MuscleError> {
    let h = hill.optimal_fibre_length * hill.pennation_at_optimal.sin();
    let fibre = |l_t: f64| -> Option<f64> {
        let x = l_mt - l_t;
        (x > 0.0).then(|| x.hypot(h))
    };
    let collapsed = MuscleError::FibreCollapsed { l_mt, l_ts: hill.tendon_slack_length };
    let hi = fibre(hill.tendon_slack_length).ok_or(collapsed.clone())?;
    let lo = fibre(hill.tendon_slack_length * tendon_length_at_force(3.0)).ok_or(collapsed)?;
    let g = |l_m: f64| -> Result<f64, MuscleError> {
        let cos_a = (1.0 - (h / l_m).powi(2)).max(0.0).sqrt();
        Ok(hill.fibre_velocity(a, l_mt, l_m)? - v_mt * cos_a)
    };
    if g(hi)? >= 0.0 {
        return Ok(hi);
    }
    let (mut lo, mut hi) = (lo, hi);
    if g(lo)? <= 0.0 {
        return Err(MuscleError::NoConvergence { what: "equilibrium fibre length bracket" });
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid)? > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-15 * hi {
            break;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// Muscle-driven projection-formulation system (see the module docs). Allocation-free per
/// evaluation.
struct MuscleForward<'a> {
    model: PlanarModel,
    drive: &'a MuscleDrive,
    dv: DriveValues,
    r0: [f64; 2],
    off: usize,
    k: usize,
    n: usize,
    nm: usize,
    root_segment: usize,
    pd: ProjectionData,
    st: RigidState,
    pk: PointKinematics,
    sk: SegmentKinematics,
    gam: Vec<f64>,
    f: Vec<f64>,
    mdiag: Vec<f64>,
    mbar: Vec<f64>,
    rhs: Vec<f64>,
    /// Model segment of each set body; `None` for the platform.
    body_seg: Vec<Option<usize>>,
    poses: Vec<BodyPose>,
    vels: Vec<BodyVel>,
    coms: Vec<[f64; 2]>,
    bcol: Vec<f64>,
    u: Vec<f64>,
    force: Vec<f64>,
    lmt: Vec<f64>,
    vmt: Vec<f64>,
    pelvis_buf: [f64; 2],
}

fn muscle_rhs_error(t: f64, name: &str, e: MuscleError) -> RhsError {
    RhsError::new(format!("t = {t} s: muscle '{name}': {e}"))
}

impl<'a> MuscleForward<'a> {
    fn new(model: &PlanarModel, drive: &'a MuscleDrive, root: RootJoint, root_position: [f64; 2]) -> Result<Self, ForwardError> {
        let mut m = model.clone();
        m.root = match root {
            RootJoint::Pinned => RootMode::Prescribed,
            RootJoint::Free => RootMode::Free,
        };
        let set = &drive.set;
        let nm = set.len();
        if nm == 0 {
            return Err(ForwardError::Input("muscle drive: the muscle set has no muscles".into()));
        }
        if drive.excitation.channels() != nm {
            return Err(ForwardError::Input(format!("muscle drive: excitation has {} channels, the muscle set has {nm} muscles (one channel per muscle)", drive.excitation.channels())));
        }
        if let PelvisMotion::Prescribed(s) = &drive.pelvis {
            if s.channels() != 2 {
                return Err(ForwardError::Input(format!("muscle drive: prescribed pelvis motion has {} channels, expected 2 (angle rad, angular velocity rad/s)", s.channels())));
            }
        }
        if let PelvisMotion::Fixed(a) = drive.pelvis {
            if !a.is_finite() {
                return Err(ForwardError::Input(format!("muscle drive: fixed pelvis angle {a} rad is not finite")));
            }
        }
        for mu in &set.muscles {
            mu.hill.validate(&mu.name).map_err(|e| ForwardError::Input(format!("muscle drive: {e}")))?;
        }
        let mut body_seg = Vec::with_capacity(set.body_names.len());
        let mut platform = None;
        for (b, name) in set.body_names.iter().enumerate() {
            match m.segments.iter().position(|s| &s.name == name) {
                Some(s) => body_seg.push(Some(s)),
                None => {
                    if let Some(p) = platform {
                        return Err(ForwardError::Input(format!(
                            "muscle drive: set bodies '{}' and '{name}' are not segments of model '{}' (segments: {}); only one body (the platform, e.g. the pelvis) may be unmatched",
                            set.body_names[p],
                            m.name,
                            m.segments.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", ")
                        )));
                    }
                    platform = Some(b);
                    body_seg.push(None);
                }
            }
        }
        let nb = set.body_names.len();
        for mu in &set.muscles {
            if mu.path.bodies_needed() > nb {
                return Err(ForwardError::Input(format!("muscle drive: muscle '{}' refers to body {} but the set has {nb} bodies", mu.name, mu.path.bodies_needed() - 1)));
            }
        }
        let pd = ProjectionData::new(&m);
        let (k, n) = (pd.k(), pd.n());
        let nseg = m.n_segments();
        let root_segment = m.segments.iter().position(|s| s.parent.is_none()).ok_or_else(|| ForwardError::Input(format!("model '{}' has no root segment", m.name)))?;
        let mut mdiag = vec![0.0; n];
        mass_diagonal(&m, &mut mdiag);
        let np = m.points.len();
        Ok(Self {
            dv: DriveValues::new(&m, &drive.other)?,
            drive,
            r0: root_position,
            off: k - nseg,
            k,
            n,
            nm,
            root_segment,
            pd,
            st: RigidState { root: [[0.0; 2]; 3], theta: vec![0.0; nseg], omega: vec![0.0; nseg], alpha: vec![0.0; nseg] },
            pk: PointKinematics::zeros(np),
            sk: SegmentKinematics::zeros(nseg),
            gam: vec![0.0; n],
            f: vec![0.0; n],
            mdiag,
            mbar: vec![0.0; k * k],
            rhs: vec![0.0; k],
            body_seg,
            poses: vec![BodyPose::default(); nb],
            vels: vec![BodyVel::default(); nb],
            coms: vec![[0.0; 2]; nb],
            bcol: vec![0.0; 3 * nb],
            u: vec![0.0; nm],
            force: vec![0.0; nm],
            lmt: vec![0.0; nm],
            vmt: vec![0.0; nm],
            pelvis_buf: [0.0; 2],
            model: m,
        })
    }

    fn n_muscle_states(&self) -> usize {
        match self.drive.tendon {
            TendonModel::Elastic => 2 * self.nm,
            TendonModel::Rigid => self.nm,
        }
    }

    /// `y => points, p, ṗ, body poses/velocities/COMs, path lengths and velocities`.
    fn kinematics(&mut self, t: f64, y: &[f64]) -> Result<(), (usize, MuscleError)> {
        let k = self.k;
        if self.off == 2 {
            self.st.root[0] = [y[0], y[1]];
            self.st.root[1] = [y[k], y[k + 1]];
        } else {
            self.st.root[0] = self.r0;
            self.st.root[1] = [0.0; 2];
        }
        for i in 0..self.model.n_segments() {
            self.st.theta[i] = y[self.off + i];
            self.st.omega[i] = y[k + self.off + i];
        }
        point_kinematics(&self.model, &self.st, &mut self.pk);
        self.sk.fill_from_points(&self.model, &self.pk);
        let (pa, pw) = match &self.drive.pelvis {
            PelvisMotion::Fixed(a) => (*a, 0.0),
            PelvisMotion::Prescribed(s) => {
                s.eval(t, &mut self.pelvis_buf);
                (self.pelvis_buf[0], self.pelvis_buf[1])
            }
        };
        for (b, seg) in self.body_seg.iter().enumerate() {
            match *seg {
                Some(s) => {
                    let sg = &self.model.segments[s];
                    self.poses[b] = BodyPose { origin: self.pk.r[sg.prox], angle: self.sk.p[s][2] };
                    self.vels[b] = BodyVel { origin: self.pk.v[sg.prox], omega: self.sk.pd[s][2] };
                    self.coms[b] = [self.sk.p[s][0], self.sk.p[s][1]];
                }
                None => {
                    self.poses[b] = BodyPose { origin: self.st.root[0], angle: pa };
                    self.vels[b] = BodyVel { origin: self.st.root[1], omega: pw };
                    self.coms[b] = self.st.root[0];
                }
            }
        }
        for (j, mu) in self.drive.set.muscles.iter().enumerate() {
            let pk = mu.path.kinematics(&self.poses, &self.vels).map_err(|e| (j, e))?;
            self.lmt[j] = pk.length;
            self.vmt[j] = pk.velocity;
        }
        Ok(())
    }

    /// Muscle forces from the muscle states `ym` (after [`Self::kinematics`]).
    fn forces(&mut self, ym: &[f64]) -> Result<(), (usize, MuscleError)> {
        let nm = self.nm;
        for (j, mu) in self.drive.set.muscles.iter().enumerate() {
            let a = ym[j].clamp(0.0, 1.0);
            self.force[j] = match self.drive.tendon {
                TendonModel::Elastic => mu.hill.tendon_force(self.lmt[j], ym[nm + j]).map_err(|e| (j, e))?,
                TendonModel::Rigid => match mu.hill.rigid_tendon_force(self.lmt[j], self.vmt[j]) {
                    Ok((fa, fp)) => a * fa.max(0.0) + fp,
                    Err(MuscleError::FibreCollapsed { .. }) => 0.0,
                    Err(e) => return Err((j, e)),
                },
            };
        }
        Ok(())
    }

    fn name(&self, j: usize) -> &str {
        &self.drive.set.muscles[j].name
    }

    fn initial_state(&mut self, t0: f64, init: &InitialState, mi: &MuscleInitialState) -> Result<(Vec<f64>, Vec<f64>), ForwardError> {
        let (k, nm) = (self.k, self.nm);
        if mi.activation.len() != nm {
            return Err(ForwardError::Input(format!("initial muscle state: {} activations for {nm} muscles", mi.activation.len())));
        }
        if let Some((j, a)) = mi.activation.iter().enumerate().find(|(_, a)| !(0.0..=1.0).contains(*a)) {
            return Err(ForwardError::Input(format!("initial muscle state: activation of muscle '{}' is {a}, expected a value in [0, 1]", self.name(j))));
        }
        let mut y = vec![0.0; 2 * k + self.n_muscle_states()];
        if self.off == 2 {
            y[0] = init.root_position[0];
            y[1] = init.root_position[1];
            y[k] = init.root_velocity[0];
            y[k + 1] = init.root_velocity[1];
        }
        for i in 0..self.model.n_segments() {
            y[self.off + i] = init.theta[i];
            y[k + self.off + i] = init.omega[i];
        }
        y[2 * k..2 * k + nm].copy_from_slice(&mi.activation);
        let mut lm0 = Vec::new();
        if self.drive.tendon == TendonModel::Elastic {
            self.kinematics(t0, &y).map_err(|(j, e)| ForwardError::Input(format!("initial pose: muscle '{}': {e}", self.name(j))))?;
            match &mi.fibre_length {
                Some(l) => {
                    if l.len() != nm {
                        return Err(ForwardError::Input(format!("initial muscle state: {} fibre lengths for {nm} muscles", l.len())));
                    }
                    if let Some((j, v)) = l.iter().enumerate().find(|(_, v)| !(v.is_finite() && **v > 0.0)) {
                        return Err(ForwardError::Input(format!("initial muscle state: fibre length of muscle '{}' is {v} m, expected a positive length", self.name(j))));
                    }
                    lm0 = l.clone();
                }
                None => {
                    for (j, mu) in self.drive.set.muscles.iter().enumerate() {
                        let l = equilibrium_fibre_length(&mu.hill, mi.activation[j], self.lmt[j], self.vmt[j])
                            .map_err(|e| ForwardError::Input(format!("initial equilibrium of muscle '{}' (path length {} m): {e}", mu.name, self.lmt[j])))?;
                        lm0.push(l);
                    }
                }
            }
            y[2 * k + nm..].copy_from_slice(&lm0);
        }
        Ok((y, lm0))
    }

    /// Landmarks and muscle outputs at state `y` (time `t`).
    fn outputs(&mut self, t: f64, y: &[f64], arms: &mut [f64], out: &mut Outputs) -> Result<(), ForwardError> {
        let (k, nm) = (self.k, self.nm);
        let err = |s: &Self, j: usize, e: MuscleError| ForwardError::Input(format!("muscle output at t = {t} s: muscle '{}': {e}", s.name(j)));
        self.kinematics(t, y).map_err(|(j, e)| err(self, j, e))?;
        self.forces(&y[2 * k..]).map_err(|(j, e)| err(self, j, e))?;
        out.points.copy_from_slice(&self.pk.r);
        out.velocities.copy_from_slice(&self.pk.v);
        out.activation.copy_from_slice(&y[2 * k..2 * k + nm]);
        out.force.copy_from_slice(&self.force);
        for (j, mu) in self.drive.set.muscles.iter().enumerate() {
            out.fibre_length[j] = match self.drive.tendon {
                TendonModel::Elastic => y[2 * k + nm + j],
                TendonModel::Rigid => mu.hill.fibre_from_mt(self.lmt[j], mu.hill.tendon_slack_length).map_or(f64::NAN, |(l, _)| l),
            };
        }
        self.drive.set.moment_arms(&self.poses, arms).map_err(|e| ForwardError::Input(format!("muscle moment arms at t = {t} s: {e}")))?;
        for (i, tq) in out.joint_torque.iter_mut().enumerate() {
            *tq = (0..nm).map(|j| arms[i * nm + j] * self.force[j]).sum();
        }
        Ok(())
    }
}

struct Outputs {
    points: Vec<[f64; 2]>,
    velocities: Vec<[f64; 2]>,
    activation: Vec<f64>,
    fibre_length: Vec<f64>,
    force: Vec<f64>,
    joint_torque: Vec<f64>,
}

impl OdeSystem for MuscleForward<'_> {
    fn dim(&self) -> usize {
        2 * self.k + self.n_muscle_states()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        let (k, n, nm) = (self.k, self.n, self.nm);
        if let Err((j, e)) = self.kinematics(t, y) {
            return Err(muscle_rhs_error(t, self.name(j), e));
        }
        if let Err((j, e)) = self.forces(&y[2 * k..]) {
            return Err(muscle_rhs_error(t, self.name(j), e));
        }
        fill_d(&self.model, &mut self.pd, &self.sk);
        gamma(&self.model, &self.sk, &mut self.gam);
        self.dv.eval(&self.drive.other, t);
        let g = self.model.gravity;
        for (i, s) in self.model.segments.iter().enumerate() {
            self.f[3 * i] = 0.0;
            self.f[3 * i + 1] = -s.mass * g;
            self.f[3 * i + 2] = 0.0;
        }
        for (i, s) in self.model.segments.iter().enumerate() {
            let tau = self.dv.torque[i];
            self.f[3 * i + 2] += tau;
            if let Some(p) = s.parent {
                self.f[3 * p + 2] -= tau;
            }
        }
        let rs = self.root_segment;
        let mut q_root = self.dv.root_force;
        if let Some(l) = self.dv.load {
            let s = l.segment;
            let c = [self.sk.p[s][0], self.sk.p[s][1]];
            self.f[3 * s] += l.force[0];
            self.f[3 * s + 1] += l.force[1];
            self.f[3 * s + 2] += cross([l.point[0] - c[0], l.point[1] - c[1]], l.force) + l.moment;
        }
        // Muscles: f += Σ_j F_j b_j on the segments; platform rows → root translation.
        for (j, mu) in self.drive.set.muscles.iter().enumerate() {
            let fj = self.force[j];
            if fj == 0.0 {
                continue;
            }
            if let Err(e) = mu.path.b_column(&self.poses, &self.coms, &mut self.bcol) {
                return Err(muscle_rhs_error(t, &mu.name, e));
            }
            for (b, seg) in self.body_seg.iter().enumerate() {
                match *seg {
                    Some(s) => {
                        self.f[3 * s] += fj * self.bcol[3 * b];
                        self.f[3 * s + 1] += fj * self.bcol[3 * b + 1];
                        self.f[3 * s + 2] += fj * self.bcol[3 * b + 2];
                    }
                    None => {
                        q_root[0] += fj * self.bcol[3 * b];
                        q_root[1] += fj * self.bcol[3 * b + 1];
                    }
                }
            }
        }
        // A force at the root point acts on the root translation only (with a pinned root it does
        // no work and is dropped).
        if self.off == 2 && q_root != [0.0, 0.0] {
            let c = [self.sk.p[rs][0], self.sk.p[rs][1]];
            let r = self.st.root[0];
            self.f[3 * rs] += q_root[0];
            self.f[3 * rs + 1] += q_root[1];
            self.f[3 * rs + 2] += cross([r[0] - c[0], r[1] - c[1]], q_root);
        }
        for i in 0..n {
            self.f[i] -= self.mdiag[i] * self.gam[i];
        }
        project_mass_and_force(&self.pd.d, n, k, &self.mdiag, &self.f, &mut self.mbar, &mut self.rhs);
        lu_solve_in_place(&mut self.mbar, k, &mut self.rhs).map_err(|e| RhsError::new(format!("t = {t} s: projected mass matrix DᵀMD is singular ({e})")))?;
        dy[..k].copy_from_slice(&y[k..2 * k]);
        dy[k..2 * k].copy_from_slice(&self.rhs);
        self.drive.excitation.eval(t, &mut self.u);
        for (j, mu) in self.drive.set.muscles.iter().enumerate() {
            let a = y[2 * k + j];
            dy[2 * k + j] = mu.hill.activation_derivative(self.u[j], a);
            if self.drive.tendon == TendonModel::Elastic {
                let lm = y[2 * k + nm + j];
                dy[2 * k + nm + j] = mu.hill.fibre_velocity(a, self.lmt[j], lm).map_err(|e| muscle_rhs_error(t, &mu.name, e))?;
            }
        }
        Ok(())
    }
}

/// Simulate `model` from `init` (and the muscle states `muscle_init`) at `t0` to `t_end` (s)
/// under the muscle drive `drive`.
///
/// Uses `opts.root`, `opts.integrator` (RODAS4 recommended for [`TendonModel::Elastic`]),
/// `opts.rtol`, `opts.atol` (one absolute tolerance for all states: m, rad, m/s, rad/s, and the
/// dimensionless activations and fibre lengths in m), `opts.h_max`, `opts.max_steps` and
/// `opts.output_times` (empty: every accepted step). `opts.formulation` must be
/// [`Formulation::Projection`] (the muscle drive is implemented in independent coordinates);
/// the Baumgarte and projection options do not apply.
///
/// # Errors
/// [`ForwardError::Input`] for inconsistent sizes, non-finite or out-of-range values, muscle
/// geometry failing at the initial pose, or the natural formulation;
/// [`ForwardError::Integration`] when the integrator fails (including a muscle that cannot be
/// evaluated at some time, e.g. a collapsed fibre — the message names the muscle and the time).
pub fn simulate_muscles(model: &PlanarModel, drive: &MuscleDrive, init: &InitialState, muscle_init: &MuscleInitialState, t0: f64, t_end: f64, opts: &ForwardOptions) -> Result<MuscleForwardResult, ForwardError> {
    if opts.formulation != Formulation::Projection {
        return Err(ForwardError::Input(format!(
            "muscle drive: the {} formulation is not implemented for muscle excitations; use the projection formulation",
            opts.formulation.name()
        )));
    }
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
    let mut sys = MuscleForward::new(model, drive, opts.root, init.root_position)?;
    let (y0, lm0) = sys.initial_state(t0, init, muscle_init)?;
    let n = y0.len();
    let ode = |source: OdeError| ForwardError::Integration { formulation: "projection (muscle drive)", source };
    let mut res = match opts.integrator {
        Integrator::Dopri5 => {
            let mut o = Dopri5Options::with_tol(opts.rtol, opts.atol);
            o.h_max = opts.h_max;
            o.max_steps = opts.max_steps;
            let mut st = Dopri5::new(n, o).map_err(ode)?;
            st.init(&mut sys, t0, &y0, t_end).map_err(ode)?;
            muscle_loop(&mut st, &mut sys, t0, opts)?
        }
        Integrator::Rodas4 => {
            let mut o = Rodas4Options::with_tol(opts.rtol, opts.atol);
            o.h_max = opts.h_max;
            o.max_steps = opts.max_steps;
            let mut st = Rodas4::new(n, o).map_err(ode)?;
            st.init(&mut sys, t0, &y0, t_end).map_err(ode)?;
            muscle_loop(&mut st, &mut sys, t0, opts)?
        }
    };
    res.initial_fibre_length = lm0;
    Ok(res)
}

fn muscle_loop<T: Stepper>(st: &mut T, sys: &mut MuscleForward<'_>, t0: f64, opts: &ForwardOptions) -> Result<MuscleForwardResult, ForwardError> {
    let ode = |source: OdeError| ForwardError::Integration { formulation: "projection (muscle drive)", source };
    let (nm, nj, np) = (sys.nm, sys.drive.set.joints.len(), sys.model.points.len());
    let mut res = MuscleForwardResult {
        mechanics: ForwardResult {
            time: Vec::new(),
            points: Vec::new(),
            velocities: Vec::new(),
            violation: Vec::new(),
            step_time: Vec::new(),
            step_violation: Vec::new(),
            max_constraint_violation: 0.0,
            max_violation_before_projection: 0.0,
            stats: Stats::default(),
            formulation: Formulation::Projection,
        },
        activation: Vec::new(),
        fibre_length: Vec::new(),
        force: Vec::new(),
        joint_torque: Vec::new(),
        initial_fibre_length: Vec::new(),
        tendon: sys.drive.tendon,
    };
    let mut out = Outputs {
        points: vec![[0.0; 2]; np],
        velocities: vec![[0.0; 2]; np],
        activation: vec![0.0; nm],
        fibre_length: vec![0.0; nm],
        force: vec![0.0; nm],
        joint_torque: vec![0.0; nj],
    };
    let mut arms = vec![0.0; nj * nm];
    let mut buf = vec![0.0; st.dim()];
    let mut record = |sys: &mut MuscleForward<'_>, t: f64, y: &[f64], res: &mut MuscleForwardResult| -> Result<(), ForwardError> {
        sys.outputs(t, y, &mut arms, &mut out)?;
        let m = &mut res.mechanics;
        m.time.push(t);
        m.points.push(out.points.clone());
        m.velocities.push(out.velocities.clone());
        m.violation.push(0.0);
        res.activation.push(out.activation.clone());
        res.fibre_length.push(out.fibre_length.clone());
        res.force.push(out.force.clone());
        res.joint_torque.push(out.joint_torque.clone());
        Ok(())
    };
    let every_step = opts.output_times.is_empty();
    let mut next = 0;
    buf.copy_from_slice(st.y());
    if every_step {
        record(sys, t0, &buf, &mut res)?;
    }
    while next < opts.output_times.len() && opts.output_times[next] <= t0 {
        record(sys, opts.output_times[next], &buf, &mut res)?;
        next += 1;
    }
    loop {
        let done = st.step(sys).map_err(ode)?;
        let t = st.t();
        while next < opts.output_times.len() && (opts.output_times[next] <= t || done) {
            let to = opts.output_times[next].min(t);
            st.dense_eval(to, &mut buf);
            record(sys, opts.output_times[next], &buf, &mut res)?;
            next += 1;
        }
        res.mechanics.step_time.push(t);
        res.mechanics.step_violation.push(0.0);
        if every_step {
            buf.copy_from_slice(st.y());
            record(sys, t, &buf, &mut res)?;
        }
        if done {
            break;
        }
    }
    res.mechanics.stats = st.stats();
    Ok(res)
}
