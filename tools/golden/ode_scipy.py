#!/usr/bin/env python3
"""Golden files for crates/ode from SciPy's solve_ivp.

Run from the repository root:
    .venv-tools/bin/python tools/golden/ode_scipy.py

Writes crates/ode/tests/golden/*.csv. Every file starts with '#' header lines that record
the tool, its version, and this command. Data lines are comma-separated.

Cases
- pendulum_rk45_<tag>.csv: theta'' = -g/L sin(theta), g = 9.81 m/s^2, L = 0.5 m,
  theta(0) = 1.2 rad, omega(0) = 0, t in [0, 3] s, RK45 at (rtol, atol); every accepted step
  (t, theta, omega), plus nfev and the zero crossings of theta (events, both directions),
  plus dense output at 0.05 s spacing (lines starting with 'dense,').
- robertson_radau.csv: Robertson's chemical kinetics, Radau rtol=1e-12, atol=(1e-16, 1e-20, 1e-16), values at
  several times.
- vdp1000_radau.csv: Van der Pol mu = 1000, y(0) = (2, 0), Radau rtol=1e-12, atol=1e-12.
- leg3_rk45.csv: planar three-segment pendulum (issue 5's passive leg parameters), RK45 step
  counts, nfev and final states at three tolerances.
"""
import os
import sys

import numpy as np
import scipy
from scipy.integrate import solve_ivp

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.path.join(ROOT, "crates", "ode", "tests", "golden")
CMD = ".venv-tools/bin/python tools/golden/ode_scipy.py"
G, L = 9.81, 0.5


def header(f, what):
    f.write(f"# {what}\n")
    f.write(f"# tool: scipy {scipy.__version__} (numpy {np.__version__}), python {sys.version.split()[0]}\n")
    f.write(f"# command: {CMD}\n")


def pendulum(tag, rtol, atol):
    def fun(t, y):
        return [y[1], -G / L * np.sin(y[0])]

    def ev(t, y):
        return y[0]

    t_dense = np.arange(0.0, 3.0 + 1e-12, 0.05)
    sol = solve_ivp(fun, (0.0, 3.0), [1.2, 0.0], method="RK45", rtol=rtol, atol=atol,
                    events=ev, dense_output=True)
    assert sol.status == 0, sol.message
    with open(os.path.join(OUT, f"pendulum_rk45_{tag}.csv"), "w") as f:
        header(f, f"pendulum theta''=-g/L sin(theta), g={G}, L={L}, theta0=1.2, omega0=0, "
                  f"t=[0,3], solve_ivp(method='RK45', rtol={rtol!r}, atol={atol!r})")
        f.write(f"# nfev={sol.nfev} steps={len(sol.t) - 1}\n")
        f.write("# columns: kind,t,theta,omega\n")
        for t, y in zip(sol.t, sol.y.T):
            f.write(f"step,{float(t)!r},{float(y[0])!r},{float(y[1])!r}\n")
        for t, y in zip(sol.t_events[0], sol.y_events[0]):
            f.write(f"event,{float(t)!r},{float(y[0])!r},{float(y[1])!r}\n")
        for t in t_dense:
            y = sol.sol(t)
            f.write(f"dense,{float(t)!r},{float(y[0])!r},{float(y[1])!r}\n")


def robertson():
    def fun(t, y):
        return [-0.04 * y[0] + 1e4 * y[1] * y[2],
                0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] ** 2,
                3e7 * y[1] ** 2]

    def jac(t, y):
        return [[-0.04, 1e4 * y[2], 1e4 * y[1]],
                [0.04, -1e4 * y[2] - 6e7 * y[1], -1e4 * y[1]],
                [0.0, 6e7 * y[1], 0.0]]

    times = [0.4, 4.0, 40.0, 400.0, 4000.0, 4e4, 4e5]
    sol = solve_ivp(fun, (0.0, times[-1]), [1.0, 0.0, 0.0], method="Radau", rtol=1e-12,
                    atol=[1e-16, 1e-20, 1e-16], jac=jac, t_eval=times)
    assert sol.status == 0, sol.message
    with open(os.path.join(OUT, "robertson_radau.csv"), "w") as f:
        header(f, "Robertson y1'=-0.04y1+1e4y2y3, y2'=0.04y1-1e4y2y3-3e7y2^2, y3'=3e7y2^2, y0=(1,0,0); "
                  "solve_ivp(method='Radau', rtol=1e-12, atol=[1e-16,1e-20,1e-16], analytic jac)")
        f.write("# columns: t,y1,y2,y3\n")
        for t, y in zip(sol.t, sol.y.T):
            f.write(f"{float(t)!r},{float(y[0])!r},{float(y[1])!r},{float(y[2])!r}\n")


def vdp():
    mu = 1000.0

    def fun(t, y):
        return [y[1], mu * (1 - y[0] ** 2) * y[1] - y[0]]

    def jac(t, y):
        return [[0.0, 1.0], [-2 * mu * y[0] * y[1] - 1.0, mu * (1 - y[0] ** 2)]]

    times = [100.0, 500.0, 1000.0, 1500.0, 2000.0, 2500.0, 3000.0]
    sol = solve_ivp(fun, (0.0, 3000.0), [2.0, 0.0], method="Radau", rtol=1e-12, atol=1e-12,
                    jac=jac, t_eval=times)
    assert sol.status == 0, sol.message
    with open(os.path.join(OUT, "vdp1000_radau.csv"), "w") as f:
        header(f, "Van der Pol y1'=y2, y2'=mu(1-y1^2)y2-y1, mu=1000, y0=(2,0); "
                  "solve_ivp(method='Radau', rtol=1e-12, atol=1e-12, analytic jac)")
        f.write(f"# nfev={sol.nfev} steps_incl_output={len(sol.t)}\n")
        f.write("# columns: t,y1,y2\n")
        for t, y in zip(sol.t, sol.y.T):
            f.write(f"{float(t)!r},{float(y[0])!r},{float(y[1])!r}\n")


def leg3():
    """Planar three-segment pendulum of crates/ode/tests/common/leg.rs (same equations)."""
    m = [7.5, 3.5, 1.1]
    ln = [0.42, 0.43, 0.2]
    g = 9.81
    c = [x / 2 for x in ln]
    below = [sum(m[i + 1:]) for i in range(3)]
    diag = [m[i] * ln[i] ** 2 / 12 + m[i] * c[i] ** 2 + ln[i] ** 2 * below[i] for i in range(3)]
    grav = [g * (m[i] * c[i] + ln[i] * below[i]) for i in range(3)]
    b = np.zeros((3, 3))
    for i in range(3):
        for j in range(i + 1, 3):
            b[i, j] = b[j, i] = ln[i] * (m[j] * c[j] + ln[j] * below[j])

    def fun(t, y):
        phi, w = y[:3], y[3:]
        d = phi[:, None] - phi[None, :]
        mm = b * np.cos(d) + np.diag(diag)
        r = -np.array(grav) * np.sin(phi) - (b * np.sin(d)) @ (w * w)
        return np.concatenate([w, np.linalg.solve(mm, r)])

    phi0 = [0.6, 0.6 - 0.9, 0.6 - 0.9 + np.pi / 2 + 0.1]
    y0 = phi0 + [0.0, 0.0, 0.0]
    with open(os.path.join(OUT, "leg3_rk45.csv"), "w") as f:
        header(f, "planar 3-segment pendulum (tests/common/leg.rs), masses 7.5/3.5/1.1 kg, "
                  "lengths 0.42/0.43/0.2 m, absolute angles phi0=(0.6,-0.3,pi/2-0.2), at rest, "
                  "t=[0,1.2], solve_ivp(method='RK45') at several tolerances")
        f.write("# columns: rtol,atol,steps,nfev,phi1,phi2,phi3,w1,w2,w3 (final state)\n")
        for rtol, atol in [(1e-6, 1e-6), (1e-8, 1e-8), (1e-10, 1e-10)]:
            sol = solve_ivp(fun, (0.0, 1.2), y0, method="RK45", rtol=rtol, atol=atol)
            assert sol.status == 0, sol.message
            yf = ",".join(repr(float(v)) for v in sol.y[:, -1])
            f.write(f"{rtol!r},{atol!r},{len(sol.t) - 1},{sol.nfev},{yf}\n")


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    pendulum("tol1e-6", 1e-6, 1e-6)
    pendulum("tol1e-9", 1e-9, 1e-12)
    robertson()
    vdp()
    leg3()
    print("wrote", sorted(os.listdir(OUT)))
