#!/usr/bin/env python3
"""Golden vectors for myodyn-signal from SciPy.

Writes crates/signal/tests/golden/signal_scipy.json:
  * butter_sos: scipy.signal.butter(order, fc, fs=fs, output='sos') for orders 1..8 and
    fc/fs in {0.4 ... 5e-4}
  * butter_ba:  scipy.signal.butter(order, fc, fs=fs) (orders 1..8, fc/fs >= 0.01)
  * sosfiltfilt: scipy.signal.sosfiltfilt(sos, x) for orders 1..8 and fc/fs in a subset
  * filtfilt:    scipy.signal.filtfilt(b, a, x) for orders 1..4 (transfer-function form)
  * spline:      scipy.interpolate.CubicSpline(t, y, bc_type='natural') on a non-uniform grid

Run from the repository root:
    /work/main/.venv-tools/bin/python tools/golden/signal_scipy.py
The input signals are generated here from a fixed seed and stored in the file.
"""
import json
import os
import platform
import sys

import numpy as np
import scipy
from scipy import signal
from scipy.interpolate import CubicSpline

FS = 100.0
RATIOS_SOS = [0.4, 0.25, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001, 5e-4]
RATIOS_FILT = [0.4, 0.1, 0.02, 0.005, 5e-4]
RATIOS_BA = [0.4, 0.2, 0.1, 0.05, 0.02, 0.01]
RATIOS_FILTFILT_BA = [0.4, 0.1, 0.02]


def main():
    out_path = os.path.join(os.path.dirname(__file__), "..", "..", "crates", "signal", "tests",
                            "golden", "signal_scipy.json")
    rng = np.random.default_rng(20240613)
    n = 160
    t = np.arange(n) / FS
    # Trend + two tones + white noise, offset so that odd extension and zi matter.
    x = (0.7 + 0.3 * t + np.sin(2 * np.pi * 1.3 * t) + 0.4 * np.sin(2 * np.pi * 17.0 * t + 0.3)
         + 0.1 * rng.standard_normal(n))

    doc = {
        "provenance": {
            "tool": "scipy.signal / scipy.interpolate",
            "scipy": scipy.__version__,
            "numpy": np.__version__,
            "python": platform.python_version(),
            "command": "/work/main/.venv-tools/bin/python tools/golden/signal_scipy.py",
        },
        "fs": FS,
        "x": x.tolist(),
        "butter_sos": [],
        "butter_ba": [],
        "sosfiltfilt": [],
        "filtfilt": [],
    }
    for order in range(1, 9):
        for r in RATIOS_SOS:
            sos = signal.butter(order, r * FS, fs=FS, output="sos")
            doc["butter_sos"].append({"order": order, "fc": r * FS, "sos": sos.tolist()})
        for r in RATIOS_BA:
            b, a = signal.butter(order, r * FS, fs=FS)
            doc["butter_ba"].append({"order": order, "fc": r * FS, "b": b.tolist(), "a": a.tolist()})
        for r in RATIOS_FILT:
            sos = signal.butter(order, r * FS, fs=FS, output="sos")
            y = signal.sosfiltfilt(sos, x)
            doc["sosfiltfilt"].append({"order": order, "fc": r * FS, "y": y.tolist()})
    for order in range(1, 5):
        for r in RATIOS_FILTFILT_BA:
            b, a = signal.butter(order, r * FS, fs=FS)
            y = signal.filtfilt(b, a, x)
            doc["filtfilt"].append({"order": order, "fc": r * FS, "b": b.tolist(), "a": a.tolist(),
                                    "y": y.tolist()})
    ts = np.cumsum(0.5 + rng.random(12))
    ys = np.cos(ts) + 0.2 * rng.standard_normal(12)
    tq = np.linspace(ts[0], ts[-1], 37)
    cs = CubicSpline(ts, ys, bc_type="natural")
    doc["spline"] = {"t": ts.tolist(), "y": ys.tolist(), "tq": tq.tolist(), "yq": cs(tq).tolist(),
                     "dyq": cs(tq, 1).tolist()}
    with open(out_path, "w") as f:
        json.dump(doc, f, separators=(",", ":"))
    print(f"wrote {os.path.normpath(out_path)} ({os.path.getsize(out_path)} bytes), scipy {scipy.__version__}",
          file=sys.stderr)


if __name__ == "__main__":
    main()
