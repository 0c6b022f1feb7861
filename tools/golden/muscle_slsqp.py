#!/usr/bin/env python3
"""Side-by-side timing and cost check: SciPy SLSQP vs myodyn-muscle's dual Newton solver on the
same 9-muscle x 3-joint frames (OpenSim-style min sum a^p, p = 2 and 3, Hill F-L-V folded into A).

    cargo run -p myodyn-muscle --release --example dump_sharing_frames -- /tmp/frames.txt
    .venv-tools/bin/python tools/golden/muscle_slsqp.py /tmp/frames.txt

SLSQP gets the analytic gradient and Jacobian and is warm-started from the previous frame's
solution (favourable to it). Prints per-exponent medians and the worst cost ratio.
Not a golden file generator: it only reports numbers (nothing is written to the repo).
"""
import sys
import time

import numpy as np
import scipy
from scipy.optimize import minimize


def read(path):
    with open(path) as f:
        lines = f.read().splitlines()
    i = 0
    while i < len(lines):
        k, n, p, ns = lines[i].split()
        k, n, p, ns = int(k), int(n), float(p), int(ns)
        rows = [np.array([float(v) for v in lines[i + 1 + r].split()]) for r in range(6)]
        a, b, lb, ub, w, x = rows
        yield p, a.reshape(k, n), b, lb, ub, w, x, ns
        i += 7


def main(path):
    print(f"scipy {scipy.__version__}, numpy {np.__version__}")
    by_p = {}
    for p, a, b, lb, ub, w, x_ours, ns in read(path):
        by_p.setdefault(p, []).append((a, b, lb, ub, w, x_ours, ns))
    for p, frames in sorted(by_p.items()):
        x0 = np.clip(frames[0][5] * 0 + 0.1, 0, 1)
        times, ratios, eq_res, ours_ns = [], [], [], []
        for a, b, lb, ub, w, x_ours, ns in frames:
            cost = lambda x: float(np.sum(w * x ** p))
            grad = lambda x: p * w * x ** (p - 1)
            cons = {"type": "eq", "fun": lambda x: a @ x - b, "jac": lambda x: a}
            t0 = time.perf_counter()
            r = minimize(cost, x0, jac=grad, bounds=list(zip(lb, ub)), constraints=[cons],
                         method="SLSQP", options={"ftol": 1e-12, "maxiter": 200})
            times.append(time.perf_counter() - t0)
            x0 = r.x
            ratios.append(cost(r.x) / cost(x_ours))
            eq_res.append(np.max(np.abs(a @ r.x - b)))
            ours_ns.append(ns)
        t = np.median(times) * 1e6
        o = np.median(ours_ns) / 1e3
        print(f"p={p:g}: {len(frames)} frames; SLSQP median {t:.1f} us/frame, "
              f"myodyn (single-shot timing in the dump) median {o:.2f} us/frame, ratio {t / o:.0f}x; "
              f"SLSQP cost / ours: min {min(ratios):.9f} max {max(ratios):.9f}; "
              f"SLSQP max |Ax-b| {max(eq_res):.2e}")


if __name__ == "__main__":
    main(sys.argv[1])
