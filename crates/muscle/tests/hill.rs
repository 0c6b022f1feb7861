//! Hill-type muscle curves, contraction and activation dynamics.
use myodyn_muscle::hill::*;

#[test]
fn curve_landmarks() {
    assert!((active_force_length(1.0) - 1.0).abs() < 2e-3);
    assert!(active_force_length(0.4) < 0.1 && active_force_length(1.8) < 0.1);
    assert!((force_velocity(0.0) - 1.0).abs() < 5e-3);
    assert!(force_velocity(-1.0).abs() < 0.02);
    assert!(force_velocity(1.0) > 1.4 && force_velocity(1.0) < 1.9);
    assert_eq!(passive_force_length(1.0), 0.0);
    assert!((passive_force_length(1.6) - 1.0).abs() < 1e-12);
    assert!(tendon_force_length(0.99) == 0.0);
    for f in [0.0, 0.3, 1.0, 1.5] {
        assert!((tendon_force_length(tendon_length_at_force(f)) - f).abs() < 1e-12);
    }
    for v in [-0.9, -0.3, 0.0, 0.4, 0.9] {
        assert!((force_velocity_inverse(force_velocity(v)) - v).abs() < 1e-12);
        let h = 1e-6;
        let fd = (force_velocity(v + h) - force_velocity(v - h)) / (2.0 * h);
        assert!((fd - force_velocity_derivative(v)).abs() < 1e-6);
    }
}

#[test]
fn rigid_tendon_static_form() {
    let p = HillParams::new(1000.0, 0.1, 0.2, 0.2);
    // Fibre at optimal length: l_mt = l_ts + l_opt cos α_opt.
    let l_mt = 0.2 + 0.1 * 0.2f64.cos();
    let (act, pas) = p.rigid_tendon_force(l_mt, 0.0).unwrap();
    let expect = 1000.0 * active_force_length(1.0) * force_velocity(0.0) * 0.2f64.cos();
    assert!((act - expect).abs() < 1e-9, "{act} vs {expect}");
    assert_eq!(pas, 0.0);
    // Shortening reduces active force.
    let (act_s, _) = p.rigid_tendon_force(l_mt, -0.3).unwrap();
    assert!(act_s < act);
    assert!(p.rigid_tendon_force(0.19, 0.0).is_err());
}

#[test]
fn contraction_dynamics_equilibrium_and_forward_simulation() {
    let p = HillParams::new(1500.0, 0.08, 0.25, 0.3);
    let l_mt = 0.25 * 1.02 + 0.08 * 0.3f64.cos();
    // Fibre velocity satisfies the equilibrium it claims to.
    for (a, lm) in [(0.0, 0.085), (0.5, 0.07), (1.0, 0.09), (0.2, 0.1)] {
        let v = p.fibre_velocity(a, l_mt, lm).unwrap();
        let h = 0.08 * 0.3f64.sin();
        let c = (1.0 - (h / lm) * (h / lm)).sqrt();
        let ft = tendon_force_length((l_mt - lm * c) / 0.25);
        let vt = v / p.max_contraction_velocity;
        let lhs = a * active_force_length(lm / 0.08) * force_velocity(vt)
            + passive_force_length(lm / 0.08)
            + p.damping * vt;
        assert!(
            (lhs - ft / c).abs() < 1e-10,
            "a={a} lm={lm}: {lhs} vs {}",
            ft / c
        );
    }
    // Forward simulation, constant l_mt, excitation 1: reaches static equilibrium (v → 0) with
    // tendon force = fibre force along the tendon.
    let (mut a, mut lm) = (0.0, 0.08);
    let dt = 1e-4;
    for _ in 0..10000 {
        let f = |a: f64, lm: f64| p.state_derivative(1.0, a, lm, l_mt).unwrap();
        let k1 = f(a, lm);
        let k2 = f(a + 0.5 * dt * k1[0], lm + 0.5 * dt * k1[1]);
        let k3 = f(a + 0.5 * dt * k2[0], lm + 0.5 * dt * k2[1]);
        let k4 = f(a + dt * k3[0], lm + dt * k3[1]);
        a += dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]);
        lm += dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]);
    }
    assert!((a - 1.0).abs() < 1e-6, "activation {a}");
    let v = p.fibre_velocity(a, l_mt, lm).unwrap();
    assert!(v.abs() < 1e-6, "fibre velocity {v}");
    let ft = p.tendon_force(l_mt, lm).unwrap();
    let h = 0.08 * 0.3f64.sin();
    let c = (1.0 - (h / lm).powi(2)).sqrt();
    let fm = 1500.0
        * (a * active_force_length(lm / 0.08) * force_velocity(0.0)
            + passive_force_length(lm / 0.08));
    assert!((ft - fm * c).abs() < 1e-3 * ft, "{ft} vs {}", fm * c);
}

#[test]
fn activation_dynamics() {
    let p = HillParams::new(1000.0, 0.1, 0.2, 0.0);
    assert!((p.activation_derivative(1.0, 0.0) - 1.0 / (0.01 * 0.5)).abs() < 1e-9);
    assert!((p.activation_derivative(0.0, 1.0) + 1.0 / (0.04 / 2.0)).abs() < 1e-9);
    assert_eq!(p.activation_derivative(0.3, 0.3), 0.0);
    let mut bad = p;
    bad.optimal_fibre_length = -1.0;
    assert!(bad.validate("x").is_err());
    assert!(p.validate("x").is_ok());
}

#[test]
fn passive_joint_torque_pushes_back_inside_range() {
    let t = PassiveJointTorque {
        lower: -1.0,
        upper: 0.5,
        k1: 2.0,
        k2: 10.0,
        k3: 2.0,
        k4: 10.0,
        damping: 0.1,
    };
    assert!(t.torque(-1.2, 0.0) > 2.0);
    assert!(t.torque(0.7, 0.0) < -2.0);
    assert!(t.torque(-0.25, 0.0).abs() < 0.01);
    assert!(t.torque(-0.25, 1.0) < t.torque(-0.25, 0.0));
}
