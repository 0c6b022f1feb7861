"""myodyn.run on the OpenSim example against the CLI's whole process, medians of five.

    python python/bench/run_speed.py [--study examples/opensim_gait/study.toml] [--cli target/release/myodyn]

Run from anywhere; the study path is taken from the repository root.  The Python figure is
one `myodyn.run(study)` call after `import myodyn` (the module is imported once, before the
timing); the CLI figure is the wall time of `myodyn run STUDY --out DIR` as a new process,
start-up and writing included.  Five of each, alternating, after one warm-up of each.
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import myodyn

REPO = Path(__file__).resolve().parents[2]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--study", default="examples/opensim_gait/study.toml")
    ap.add_argument("--cli", default=str(REPO / "target" / "release" / "myodyn"))
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    os.chdir(REPO)
    with tempfile.TemporaryDirectory() as tmp:
        def cli():
            out = Path(tmp) / f"cli{time.perf_counter_ns()}"
            t0 = time.perf_counter()
            subprocess.run([a.cli, "run", a.study, "--out", str(out)], check=True, stdout=subprocess.DEVNULL)
            return time.perf_counter() - t0

        def py():
            t0 = time.perf_counter()
            myodyn.run(a.study)
            return time.perf_counter() - t0

        cli(), py()
        t_cli, t_py = [], []
        for _ in range(a.repeat):
            t_cli.append(cli())
            t_py.append(py())
    c, p = statistics.median(t_cli), statistics.median(t_py)
    print(f"study: {a.study}")
    print(f"CLI process ({a.cli}): median {c * 1e3:.1f} ms of {a.repeat}: {', '.join(f'{x * 1e3:.1f}' for x in t_cli)}")
    print(f"myodyn.run: median {p * 1e3:.1f} ms of {a.repeat}: {', '.join(f'{x * 1e3:.1f}' for x in t_py)}")
    print(f"myodyn.run / CLI = {p / c:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
