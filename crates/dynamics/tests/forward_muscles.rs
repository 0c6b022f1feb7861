//! Forward dynamics driven by muscle excitations (issue 5): leg3 with the leg9 muscles.
//!
//! (a) activation dynamics against the closed-form step response of Thelen's equations;
//! (b) zero excitation: the muscle-driven simulation (B columns, projection formulation) equals
//!     the torque-driven simulation (natural and projection formulations of `forward::simulate`)
//!     driven by the muscles' passive joint moments `R F` recorded along the motion;
//! (c) round trip: smooth motion → exact inverse dynamics → static optimisation (rigid tendon)
//!     → excitations by inverting the activation dynamics → simulate → landmark drift;
//! (d) RODAS4 and DOPRI5 agree.

use myodyn_dynamics::forward::muscle_drive::{equilibrium_fibre_length, excitation_from_activation, simulate_muscles, MuscleDrive, MuscleForwardResult, MuscleInitialState, PelvisMotion, TendonModel};
use myodyn_dynamics::forward::{simulate, Drive, ForwardOptions, ForwardResult, Formulation, InitialState, Integrator, Interpolation, RootJoint, Series};
use myodyn_dynamics::planar::rigid::{point_kinematics, RigidState};
use myodyn_dynamics::planar::{projection, JointLoads, PointKinematics, SegmentKinematics};
use myodyn_model::builtin::leg3_spec;
use myodyn_model::PlanarModel;
use myodyn_muscle::sharing::{FrameResult, LoadSharing};
use myodyn_muscle::{leg9, BodyPose, BodyVel, Criterion, ForceScaling, Leg9Scale, MuscleSet, SharingOptions, DEFAULT_SPECIFIC_TENSION};
use std::f64::consts::{FRAC_PI_2, PI};

const BODY_MASS: f64 = 70.0;

fn model() -> PlanarModel {
    leg3_spec().resolve(BODY_MASS, &[0.42, 0.43, 0.2]).unwrap()
}

fn muscles(m: &PlanarModel) -> MuscleSet {
    leg9(Leg9Scale {
        thigh: m.segments[0].length,
        shank: m.segments[1].length,
        foot: m.segments[2].length,
        mass_ratio: BODY_MASS / myodyn_muscle::leg9::MODEL_MASS,
        force_scaling: ForceScaling::MassTwoThirds,
        specific_tension: DEFAULT_SPECIFIC_TENSION,
    })
    .unwrap()
}

/// Absolute angles for hip flexion `h`, knee flexion `k`, ankle dorsiflexion `a` (rad).
fn angles(h: f64, k: f64, a: f64) -> [f64; 3] {
    let th1 = -FRAC_PI_2 + h;
    let th2 = th1 - k;
    [th1, th2, th2 + FRAC_PI_2 + a]
}

fn at_rest(h: f64, k: f64, a: f64) -> InitialState {
    InitialState { root_position: [0.0, 0.9], root_velocity: [0.0; 2], theta: angles(h, k, a).to_vec(), omega: vec![0.0; 3] }
}

fn constant(v: &[f64], t_end: f64) -> Series {
    let ch: Vec<Vec<f64>> = v.iter().map(|x| vec![*x, *x]).collect();
    Series::new(&[0.0, t_end], &ch, Interpolation::Linear, "excitation").unwrap()
}

fn opts(root: RootJoint, integrator: Integrator, tol: f64, out: &[f64]) -> ForwardOptions {
    ForwardOptions { formulation: Formulation::Projection, root, integrator, rtol: tol, atol: tol, output_times: out.to_vec(), ..Default::default() }
}

fn grid(t_end: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|i| t_end * i as f64 / n as f64).collect()
}

fn max_point_diff(a: &ForwardResult, b: &ForwardResult) -> f64 {
    assert_eq!(a.time.len(), b.time.len());
    a.points.iter().zip(&b.points).flat_map(|(p, q)| p.iter().zip(q).map(|(x, y)| (x[0] - y[0]).hypot(x[1] - y[1]))).fold(0.0, f64::max)
}

// ---- (a) activation dynamics ----

/// Closed-form step response of Thelen's activation dynamics from `a0` to a constant `u`:
/// activation (u > a): t/τ_act = −1.5 (a − a0) + (0.5 + 1.5u) ln((u − a0)/(u − a));
/// deactivation (u < a): t/τ_deact = [ln((0.5 + 1.5a)/(a − u)) − ln((0.5 + 1.5a0)/(a0 − u))]/(0.5 + 1.5u).
/// `t(a)` is monotone; inverted by bisection.
fn analytic_activation(u: f64, a0: f64, tau_act: f64, tau_deact: f64, t: f64) -> f64 {
    let time_of = |a: f64| {
        if u > a0 {
            tau_act * (-1.5 * (a - a0) + (0.5 + 1.5 * u) * ((u - a0) / (u - a)).ln())
        } else {
            tau_deact * (((0.5 + 1.5 * a) / (a - u)).ln() - ((0.5 + 1.5 * a0) / (a0 - u)).ln()) / (0.5 + 1.5 * u)
        }
    };
    let (mut lo, mut hi) = if u > a0 { (a0, u) } else { (u, a0) };
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let before = time_of(mid) < t;
        // activation: a increases with t; deactivation: a decreases with t
        if before == (u > a0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn activation_dynamics_match_the_closed_form_step_response() {
    let m = model();
    let set = muscles(&m);
    let nm = set.len();
    let h = set.muscles[0].hill;
    let t_end = 0.2;
    let out = grid(t_end, 40);
    for (u, a0) in [(0.3, 0.02), (0.02, 0.3)] {
        for (tendon, integ) in [(TendonModel::Rigid, Integrator::Dopri5), (TendonModel::Elastic, Integrator::Rodas4)] {
            let drive = MuscleDrive { set: set.clone(), excitation: constant(&vec![u; nm], t_end), tendon, pelvis: PelvisMotion::Fixed(0.0), other: Drive::default() };
            let mi = MuscleInitialState { activation: vec![a0; nm], fibre_length: None };
            let r = simulate_muscles(&m, &drive, &at_rest(0.4, 0.6, 0.0), &mi, 0.0, t_end, &opts(RootJoint::Pinned, integ, 1e-8, &out)).unwrap();
            let mut worst: f64 = 0.0;
            for (k, t) in r.mechanics.time.iter().enumerate() {
                let want = analytic_activation(u, a0, h.activation_time, h.deactivation_time, *t);
                for j in 0..nm {
                    worst = worst.max((r.activation[k][j] - want).abs());
                }
            }
            let a_end = r.activation.last().unwrap()[0];
            println!("activation step u = {u}, a0 = {a0}, {tendon:?} / {integ:?}: max |a − closed form| = {worst:.2e}; a(0.2 s) = {a_end:.5}; {} steps, {} rhs", r.mechanics.stats.accepted_steps, r.mechanics.stats.rhs_evaluations);
            // the response really moved most of the way
            assert!((a_end - a0).abs() > 0.8 * (u - a0).abs(), "{a_end}");
            assert!(worst < 1e-6, "{worst}");
        }
    }
}

// ---- (b) passive check ----

fn torque_drive_from(r: &MuscleForwardResult) -> Drive {
    let t = &r.mechanics.time;
    let ch: Vec<Vec<f64>> = (0..3).map(|i| r.joint_torque.iter().map(|v| v[i]).collect()).collect();
    Drive { torque: Some(Series::new(t, &ch, Interpolation::Cubic, "passive muscle torques").unwrap()), ..Default::default() }
}

#[test]
fn zero_excitation_equals_the_torque_driven_passive_simulation() {
    let m = model();
    let set = muscles(&m);
    let nm = set.len();
    let t_end = 0.6;
    // hip flexed, ankle dorsiflexed: hamstrings, soleus and gastrocnemius are stretched
    let init = at_rest(1.0, 0.1, 0.2);
    let w = 2.0 * PI / t_end;
    let pel_t = grid(t_end, 600);
    let pel = Series::new(&pel_t, &[pel_t.iter().map(|t| 0.15 * (w * t).sin()).collect(), pel_t.iter().map(|t| 0.15 * w * (w * t).cos()).collect()], Interpolation::Cubic, "pelvis").unwrap();
    for (root, pelvis) in [(RootJoint::Pinned, PelvisMotion::Fixed(0.0)), (RootJoint::Free, PelvisMotion::Prescribed(pel))] {
        let drive = MuscleDrive { set: set.clone(), excitation: constant(&vec![0.0; nm], t_end), tendon: TendonModel::Rigid, pelvis, other: Drive::default() };
        let mi = MuscleInitialState { activation: vec![0.0; nm], fibre_length: None };
        // The torque-driven runs see the muscle moments R F only through a cubic spline of their
        // samples; passive forces switch on with a kink (f_PE = 0 below optimal length), so the
        // comparison converges with the sampling rate, which is what is checked.
        let mut diffs = Vec::new();
        for n_out in [600, 2400] {
            let out = grid(t_end, n_out);
            let r = simulate_muscles(&m, &drive, &init, &mi, 0.0, t_end, &opts(root, Integrator::Dopri5, 1e-10, &out)).unwrap();
            let tmax = r.joint_torque.iter().flat_map(|v| v.iter()).fold(0.0f64, |s, x| s.max(x.abs()));
            let fmax = r.force.iter().flat_map(|v| v.iter()).fold(0.0f64, |s, x| s.max(*x));
            let td = torque_drive_from(&r);
            let mut o = ForwardOptions { root, rtol: 1e-10, atol: 1e-10, output_times: out.clone(), ..Default::default() };
            let nat = simulate(&m, &td, &init, 0.0, t_end, &o).unwrap();
            o.formulation = Formulation::Projection;
            let prj = simulate(&m, &td, &init, 0.0, t_end, &o).unwrap();
            let none = simulate(&m, &Drive::default(), &init, 0.0, t_end, &o).unwrap();
            let (dn, dp, d0) = (max_point_diff(&r.mechanics, &nat), max_point_diff(&r.mechanics, &prj), max_point_diff(&r.mechanics, &none));
            println!(
                "passive muscles, {root:?} root, moments sampled every {:.2} ms: peak passive force {fmax:.0} N, peak muscle moment {tmax:.1} N·m; max landmark difference vs torque-driven natural {dn:.2e} m, projection {dp:.2e} m; vs no muscles {d0:.3} m; {} steps",
                1e3 * t_end / n_out as f64,
                r.mechanics.stats.accepted_steps
            );
            assert!(tmax > 5.0 && d0 > 0.05, "the passive muscles must matter: {tmax} N·m, {d0} m");
            diffs.push(dn.max(dp));
        }
        assert!(diffs[1] < 5e-5, "{diffs:?}");
        assert!(diffs[1] < diffs[0] / 8.0, "the difference must be the sampling error and shrink with it: {diffs:?}");
    }
}

// ---- (c) round trip ----

const T_RT: f64 = 1.2;

/// A slow leg raise from rest to rest: hip flexion 0.3 → 0.8 rad, knee flexion 0.4 → 0.9 rad,
/// ankle −0.3 → −0.2 rad (plantarflexed, as a hanging foot; at dorsiflexion the soleus' passive
/// force saturates tibialis anterior), with s(t) = ½(1 − cos(π t / T)).
fn motion(t: f64) -> RigidState {
    let w = PI / T_RT;
    let s = [0.5 * (1.0 - (w * t).cos()), 0.5 * w * (w * t).sin(), 0.5 * w * w * (w * t).cos()];
    let lin = |a: f64, b: f64, i: usize| if i == 0 { a + (b - a) * s[0] } else { (b - a) * s[i] };
    let h = [lin(0.3, 0.8, 0), lin(0.3, 0.8, 1), lin(0.3, 0.8, 2)];
    let k = [lin(0.4, 0.9, 0), lin(0.4, 0.9, 1), lin(0.4, 0.9, 2)];
    let a = [lin(-0.3, -0.2, 0), lin(-0.3, -0.2, 1), lin(-0.3, -0.2, 2)];
    let th = angles(h[0], k[0], a[0]);
    RigidState {
        root: [[0.0, 0.9], [0.0; 2], [0.0; 2]],
        theta: th.to_vec(),
        omega: vec![h[1], h[1] - k[1], h[1] - k[1] + a[1]],
        alpha: vec![h[2], h[2] - k[2], h[2] - k[2] + a[2]],
    }
}

struct RoundTrip {
    time: Vec<f64>,
    excitation: Vec<Vec<f64>>,
    activation0: Vec<f64>,
    u_range: (f64, f64),
    switching: Vec<String>,
}

/// Exact inverse dynamics → static optimisation (Σ a², rigid tendon) → u = a + τ(a, ȧ) ȧ.
fn round_trip_excitations(m: &PlanarModel, set: &MuscleSet, rate: f64) -> RoundTrip {
    let nm = set.len();
    let nf = (T_RT * rate).round() as usize;
    let time: Vec<f64> = (0..=nf).map(|i| i as f64 / rate).collect();
    let mut data = projection::ProjectionData::new(m);
    let mut pk = PointKinematics::zeros(m.points.len());
    let mut sk = SegmentKinematics::zeros(3);
    let mut sharing = LoadSharing::new(Criterion::Activation { exponent: 2.0 }, SharingOptions::default(), None).unwrap();
    let mut fr = FrameResult::default();
    let mut act = vec![Vec::new(); nm];
    let (mut arms, mut lmt, mut vmt) = (vec![0.0; 3 * nm], vec![0.0; nm], vec![0.0; nm]);
    for &t in &time {
        point_kinematics(m, &motion(t), &mut pk);
        sk.fill_from_points(m, &pk);
        let mut l = JointLoads::zeros(3);
        projection::inverse_dynamics(m, &mut data, &sk, &[], &mut l).unwrap();
        let mut poses = [BodyPose { origin: [0.0, 0.9], angle: 0.0 }; 4];
        let mut vels = [BodyVel::default(); 4];
        for s in 0..3 {
            let sg = &m.segments[s];
            poses[s + 1] = BodyPose { origin: pk.r[sg.prox], angle: sk.p[s][2] };
            vels[s + 1] = BodyVel { origin: pk.v[sg.prox], omega: sk.pd[s][2] };
        }
        for (j, mu) in set.muscles.iter().enumerate() {
            let k = mu.path.kinematics(&poses, &vels).unwrap();
            lmt[j] = k.length;
            vmt[j] = k.velocity;
        }
        set.moment_arms(&poses, &mut arms).unwrap();
        sharing.solve_frame(set, &arms, &lmt, &vmt, &l.torque, &mut fr).unwrap();
        assert!(fr.outcome.is_solved(), "static optimisation failed at t = {t} s: {:?}", fr.outcome);
        for (a, x) in act.iter_mut().zip(&fr.activations) {
            a.push(*x);
        }
    }
    let mut switching = Vec::new();
    for (j, a) in act.iter().enumerate() {
        let on = a.iter().filter(|x| **x > 1e-9).count();
        if on != 0 && on != a.len() {
            switching.push(set.muscles[j].name.clone());
        }
    }
    // ȧ: 4th-order central differences (one-sided 4th order at the ends)
    let h = 1.0 / rate;
    let deriv = |a: &[f64], i: usize| -> f64 {
        let n = a.len();
        if i >= 2 && i + 2 < n {
            (a[i - 2] - 8.0 * a[i - 1] + 8.0 * a[i + 1] - a[i + 2]) / (12.0 * h)
        } else if i < 2 {
            (-25.0 * a[i] + 48.0 * a[i + 1] - 36.0 * a[i + 2] + 16.0 * a[i + 3] - 3.0 * a[i + 4]) / (12.0 * h)
        } else {
            (25.0 * a[i] - 48.0 * a[i - 1] + 36.0 * a[i - 2] - 16.0 * a[i - 3] + 3.0 * a[i - 4]) / (12.0 * h)
        }
    };
    let mut u_range = (f64::INFINITY, f64::NEG_INFINITY);
    let excitation: Vec<Vec<f64>> = (0..nm)
        .map(|j| {
            (0..time.len())
                .map(|i| {
                    let u = excitation_from_activation(&set.muscles[j].hill, act[j][i], deriv(&act[j], i));
                    u_range = (u_range.0.min(u), u_range.1.max(u));
                    u
                })
                .collect()
        })
        .collect();
    RoundTrip { time, excitation, activation0: act.iter().map(|a| a[0]).collect(), u_range, switching }
}

fn final_drift(m: &PlanarModel, r: &ForwardResult) -> (Vec<f64>, f64) {
    let mut worst: f64 = 0.0;
    let mut last = Vec::new();
    for (k, t) in r.time.iter().enumerate() {
        let mut q = PointKinematics::zeros(4);
        point_kinematics(m, &motion(*t), &mut q);
        let d: Vec<f64> = (0..4).map(|p| (r.points[k][p][0] - q.r[p][0]).hypot(r.points[k][p][1] - q.r[p][1])).collect();
        worst = d.iter().fold(worst, |s, x| s.max(*x));
        last = d;
    }
    (last, worst)
}

#[test]
fn round_trip_inverse_static_optimisation_excitations_forward() {
    let m = model();
    let set = muscles(&m);
    let rt = round_trip_excitations(&m, &set, 500.0);
    println!("round trip: excitations in [{:.4}, {:.4}]; muscles switching on/off: {:?}", rt.u_range.0, rt.u_range.1, rt.switching);
    assert!(rt.u_range.0 >= 0.0 && rt.u_range.1 <= 1.0, "excitations must be reachable: {:?}", rt.u_range);
    let ex = Series::new(&rt.time, &rt.excitation, Interpolation::Cubic, "excitation").unwrap();
    let drive = MuscleDrive { set: set.clone(), excitation: ex, tendon: TendonModel::Rigid, pelvis: PelvisMotion::Fixed(0.0), other: Drive::default() };
    let mi = MuscleInitialState { activation: rt.activation0.clone(), fibre_length: None };
    let s0 = motion(0.0);
    let init = InitialState { root_position: s0.root[0], root_velocity: [0.0; 2], theta: s0.theta.clone(), omega: s0.omega.clone() };
    let out = grid(T_RT, 120);
    let mut results = Vec::new();
    for integ in [Integrator::Dopri5, Integrator::Rodas4] {
        let r = simulate_muscles(&m, &drive, &init, &mi, 0.0, T_RT, &opts(RootJoint::Pinned, integ, 1e-9, &out)).unwrap();
        let (last, worst) = final_drift(&m, &r.mechanics);
        let amax = r.activation.iter().flat_map(|v| v.iter()).fold(0.0f64, |s, x| s.max(*x));
        println!(
            "round trip ({integ:?}, rigid tendon, u at 500 Hz): final drift hip {:.1e} knee {:.2e} ankle {:.2e} toe {:.2e} m, max {worst:.2e} m; peak activation {amax:.3}; {} steps, {} rhs",
            last[0], last[1], last[2], last[3], r.mechanics.stats.accepted_steps, r.mechanics.stats.rhs_evaluations
        );
        assert!(amax > 0.02, "the muscles must do the work: peak activation {amax}");
        assert!(worst < 1e-4, "landmark drift {worst} m exceeds 0.1 mm");
        results.push(r);
    }
    // a wrong excitation is detected: 10 % less excitation drifts far beyond the tolerance
    let weak: Vec<Vec<f64>> = rt.excitation.iter().map(|u| u.iter().map(|x| 0.9 * x).collect()).collect();
    let drive_w = MuscleDrive { excitation: Series::new(&rt.time, &weak, Interpolation::Cubic, "excitation").unwrap(), ..drive.clone() };
    let r = simulate_muscles(&m, &drive_w, &init, &mi, 0.0, T_RT, &opts(RootJoint::Pinned, Integrator::Dopri5, 1e-9, &out)).unwrap();
    let (_, worst_w) = final_drift(&m, &r.mechanics);
    println!("round trip with 0.9 × excitation: max drift {worst_w:.3} m");
    assert!(worst_w > 1e-2, "{worst_w}");
    // the elastic tendon driven by the same (rigid-tendon) excitations: a model difference, reported
    let drive_e = MuscleDrive { tendon: TendonModel::Elastic, ..drive.clone() };
    let r = simulate_muscles(&m, &drive_e, &init, &mi, 0.0, T_RT, &opts(RootJoint::Pinned, Integrator::Rodas4, 1e-8, &out)).unwrap();
    let (last, worst_e) = final_drift(&m, &r.mechanics);
    println!("same excitations, elastic tendon (RODAS4): final toe drift {:.3e} m, max {worst_e:.3e} m; {} steps", last[3], r.mechanics.stats.accepted_steps);
}

// ---- (d) RODAS4 vs DOPRI5 ----

#[test]
fn rodas4_and_dopri5_agree_with_elastic_and_rigid_tendons() {
    let m = model();
    let set = muscles(&m);
    let nm = set.len();
    let t_end = 0.5;
    // excitation bursts: knee extensors + tibialis anterior on, then hamstrings + soleus
    let kt = grid(t_end, 50);
    let ch: Vec<Vec<f64>> = (0..nm)
        .map(|j| {
            kt.iter()
                .map(|t| {
                    let b1 = (-((t - 0.12) / 0.05).powi(2)).exp();
                    let b2 = (-((t - 0.32) / 0.05).powi(2)).exp();
                    0.02 + match set.muscles[j].name.as_str() {
                        "vasti" | "rectus_femoris" | "tibialis_anterior" => 0.3 * b1,
                        "hamstrings" | "soleus" | "biceps_femoris_sh" => 0.3 * b2,
                        _ => 0.05 * (b1 + b2),
                    }
                })
                .collect()
        })
        .collect();
    let ex = Series::new(&kt, &ch, Interpolation::Cubic, "excitation").unwrap();
    let out = grid(t_end, 100);
    let init = at_rest(0.5, 0.7, 0.1);
    for tendon in [TendonModel::Elastic, TendonModel::Rigid] {
        let drive = MuscleDrive { set: set.clone(), excitation: ex.clone(), tendon, pelvis: PelvisMotion::Fixed(0.0), other: Drive::default() };
        let mi = MuscleInitialState { activation: vec![0.02; nm], fibre_length: None };
        // step counts and wall time at a loose tolerance (reported, not asserted)
        for integ in [Integrator::Dopri5, Integrator::Rodas4] {
            let t = std::time::Instant::now();
            let r = simulate_muscles(&m, &drive, &init, &mi, 0.0, t_end, &opts(RootJoint::Pinned, integ, 1e-5, &out)).unwrap();
            println!("{tendon:?} tendon, {integ:?}, rtol = atol = 1e-5: {} steps, {} rhs, {:.2} ms", r.mechanics.stats.accepted_steps, r.mechanics.stats.rhs_evaluations, 1e3 * t.elapsed().as_secs_f64());
        }
        let a = simulate_muscles(&m, &drive, &init, &mi, 0.0, t_end, &opts(RootJoint::Pinned, Integrator::Dopri5, 1e-8, &out)).unwrap();
        let b = simulate_muscles(&m, &drive, &init, &mi, 0.0, t_end, &opts(RootJoint::Pinned, Integrator::Rodas4, 1e-8, &out)).unwrap();
        let d = max_point_diff(&a.mechanics, &b.mechanics);
        let df = a.force.iter().zip(&b.force).flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs())).fold(0.0, f64::max);
        let moved = max_point_diff(&a.mechanics, &simulate(&m, &Drive::default(), &init, 0.0, t_end, &ForwardOptions { root: RootJoint::Pinned, output_times: out.clone(), ..Default::default() }).unwrap());
        println!(
            "{tendon:?} tendon, rtol = atol = 1e-8: |DOPRI5 − RODAS4| landmarks {d:.2e} m, forces {df:.2e} N; DOPRI5 {} steps / {} rhs, RODAS4 {} steps / {} rhs / {} Jacobians; motion vs passive leg {moved:.3} m",
            a.mechanics.stats.accepted_steps, a.mechanics.stats.rhs_evaluations, b.mechanics.stats.accepted_steps, b.mechanics.stats.rhs_evaluations, b.mechanics.stats.jacobian_evaluations
        );
        assert!(moved > 0.02, "{moved}");
        assert!(d < 1e-5, "{d}");
    }
}

// ---- helpers and errors ----

#[test]
fn equilibrium_and_excitation_inverse_are_consistent() {
    let m = model();
    let set = muscles(&m);
    for mu in &set.muscles {
        let h = mu.hill;
        // a path 5 % longer than l_ts + l_opt: an active muscle in equilibrium is at rest
        let lmt = 1.05 * (h.tendon_slack_length + h.optimal_fibre_length * h.pennation_at_optimal.cos());
        let lm = equilibrium_fibre_length(&h, 0.5, lmt, 0.0).unwrap();
        let v = h.fibre_velocity(0.5, lmt, lm).unwrap();
        assert!(v.abs() < 1e-9, "{}: fibre velocity {v} at equilibrium", mu.name);
        for (a, ad) in [(0.2, 3.0), (0.2, -2.0), (0.7, 0.0)] {
            let u = excitation_from_activation(&h, a, ad);
            assert!((h.activation_derivative(u, a) - ad).abs() < 1e-12, "{}", mu.name);
        }
    }
}

#[test]
fn bad_muscle_inputs_are_errors() {
    let m = model();
    let set = muscles(&m);
    let nm = set.len();
    let drive = MuscleDrive { set: set.clone(), excitation: constant(&vec![0.1; nm - 1], 1.0), tendon: TendonModel::Rigid, pelvis: PelvisMotion::Fixed(0.0), other: Drive::default() };
    let mi = MuscleInitialState { activation: vec![0.0; nm], fibre_length: None };
    let o = opts(RootJoint::Pinned, Integrator::Dopri5, 1e-6, &[]);
    let e = simulate_muscles(&m, &drive, &at_rest(0.3, 0.3, 0.0), &mi, 0.0, 1.0, &o).unwrap_err();
    assert!(e.to_string().contains("8 channels") && e.to_string().contains("9 muscles"), "{e}");
    let drive = MuscleDrive { excitation: constant(&vec![0.1; nm], 1.0), ..drive };
    let bad = MuscleInitialState { activation: vec![1.5; nm], fibre_length: None };
    let e = simulate_muscles(&m, &drive, &at_rest(0.3, 0.3, 0.0), &bad, 0.0, 1.0, &o).unwrap_err();
    assert!(e.to_string().contains("iliopsoas") && e.to_string().contains("[0, 1]"), "{e}");
    let natural = ForwardOptions { formulation: Formulation::Natural, ..o.clone() };
    let e = simulate_muscles(&m, &drive, &at_rest(0.3, 0.3, 0.0), &mi, 0.0, 1.0, &natural).unwrap_err();
    assert!(e.to_string().contains("natural"), "{e}");
    let mut renamed = set.clone();
    renamed.body_names[2] = "tibia".into();
    let drive = MuscleDrive { set: renamed, ..drive };
    let e = simulate_muscles(&m, &drive, &at_rest(0.3, 0.3, 0.0), &mi, 0.0, 1.0, &o).unwrap_err();
    assert!(e.to_string().contains("tibia") && e.to_string().contains("pelvis"), "{e}");
}
