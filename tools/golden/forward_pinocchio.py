#!/usr/bin/env python3
"""Peer for myodyn forward dynamics (issue 5): passive 3-segment leg hanging from a fixed hip.

Pinocchio (ABA) + SciPy solve_ivp RK45. Model: thigh 7.5 kg / 0.42 m, shank 3.5 kg / 0.43 m,
foot 1.1 kg / 0.2 m; COM 0.433 / 0.433 / 0.5 of the length from the proximal end; radius of
gyration about the COM 0.323 / 0.302 / 0.475 of the length (Dempster via Winter 2009, Table 4.1);
gravity 9.81 m/s^2 along -y. Released at rest with hip flexion 0.6 rad (thigh 0.6 rad forward of
hanging straight down), knee flexion 0.9 rad, ankle 0.1 rad (foot 0.1 rad beyond perpendicular to
the shank). Planar revolute-z chain; absolute angles theta_i = sum of q_1..q_i.

Usage (from the repository root):
  .venv-tools/bin/python tools/golden/forward_pinocchio.py            # timing at rtol=atol=1e-6
  .venv-tools/bin/python tools/golden/forward_pinocchio.py --golden   # writes the golden file
"""
import json, sys, time
import numpy as np
import pinocchio as pin
import scipy
from scipy.integrate import solve_ivp

SEGS = [(7.5, 0.42, 0.433, 0.323), (3.5, 0.43, 0.433, 0.302), (1.1, 0.2, 0.5, 0.475)]


def build():
    model = pin.Model()
    parent, place = 0, pin.SE3.Identity()
    for i, (m, L, c, rho) in enumerate(SEGS):
        jid = model.addJoint(parent, pin.JointModelRZ(), place, f"j{i}")
        izz = m * (rho * L) ** 2
        inertia = pin.Inertia(m, np.array([c * L, 0.0, 0.0]), np.diag([izz, izz, izz]))
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        parent, place = jid, pin.SE3(np.eye(3), np.array([L, 0.0, 0.0]))
    model.gravity.linear = np.array([0.0, -9.81, 0.0])
    return model


def q0():
    th1 = -np.pi / 2 + 0.6
    return np.array([th1, -0.9, np.pi / 2 + 0.1])


def simulate(rtol, atol, t_eval=None):
    model = build()
    data = model.createData()
    tau = np.zeros(3)

    def f(t, y):
        q, v = y[:3], y[3:]
        a = pin.aba(model, data, q, v, tau)
        return np.concatenate([v, a])

    y0 = np.concatenate([q0(), np.zeros(3)])
    return solve_ivp(f, (0.0, 1.2), y0, method="RK45", rtol=rtol, atol=atol, t_eval=t_eval)


def main():
    if "--golden" in sys.argv:
        times = [0.3, 0.6, 0.9, 1.2]
        sol = simulate(1e-12, 1e-12, t_eval=times)
        rows = []
        for k, t in enumerate(sol.t):
            q, v = sol.y[:3, k], sol.y[3:, k]
            rows.append({"t": float(t), "theta": list(map(float, np.cumsum(q))), "omega": list(map(float, np.cumsum(v)))})
        out = {
            "provenance": f"tools/golden/forward_pinocchio.py --golden; pinocchio {pin.__version__} aba + scipy {scipy.__version__} solve_ivp RK45 rtol=atol=1e-12",
            "model": "thigh 7.5 kg/0.42 m, shank 3.5 kg/0.43 m, foot 1.1 kg/0.2 m; COM 0.433/0.433/0.5 L; gyration 0.323/0.302/0.475 L; g = 9.81; hip fixed",
            "initial_absolute_angles_rad": list(map(float, np.cumsum(q0()))),
            "samples": rows,
        }
        path = "crates/dynamics/tests/golden/forward_passive_leg3_pinocchio.json"
        with open(path, "w") as fh:
            json.dump(out, fh, indent=1)
        print("wrote", path)
        return
    sol = simulate(1e-6, 1e-6)
    n = 200
    t0 = time.perf_counter()
    for _ in range(n):
        simulate(1e-6, 1e-6)
    dt = (time.perf_counter() - t0) / n
    print(json.dumps({"tool": f"pinocchio {pin.__version__} + scipy {scipy.__version__} RK45", "rtol": 1e-6, "atol": 1e-6,
                      "steps": len(sol.t) - 1, "nfev": int(sol.nfev), "time_ms": dt * 1e3,
                      "final_absolute_angles": list(map(float, np.cumsum(sol.y[:3, -1])))}))


if __name__ == "__main__":
    main()
