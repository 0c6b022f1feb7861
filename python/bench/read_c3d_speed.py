"""myodyn.read_c3d against ezc3d.c3d(path, extract_forceplat_data=True), side by side.

    python python/bench/read_c3d_speed.py [FILE.c3d] [--repeat N]

Default file: ../shared/data/jump/vertical_jump_sample_jump2.c3d (from the repository root).
Each reader is timed N times (default 21), alternating, after one warm-up call of each; the
medians are printed with their ratio.  Both produce the points, analogs and platform force,
moment and CoP arrays.
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

import myodyn

REPO = Path(__file__).resolve().parents[2]
DEFAULT = REPO.parent / "shared" / "data" / "jump" / "vertical_jump_sample_jump2.c3d"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("file", nargs="?", default=str(DEFAULT))
    ap.add_argument("--repeat", type=int, default=21)
    a = ap.parse_args()
    try:
        import ezc3d
    except ImportError:
        print("ezc3d is not installed: nothing to compare with", file=sys.stderr)
        return 2
    path = a.file
    myodyn.read_c3d(path)
    ezc3d.c3d(path, extract_forceplat_data=True)
    t_my, t_ez = [], []
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        myodyn.read_c3d(path)
        t1 = time.perf_counter()
        ezc3d.c3d(path, extract_forceplat_data=True)
        t2 = time.perf_counter()
        t_my.append(t1 - t0)
        t_ez.append(t2 - t1)
    m, e = statistics.median(t_my), statistics.median(t_ez)
    print(f"file: {path}")
    print(f"myodyn.read_c3d: median {m * 1e3:.2f} ms over {a.repeat}")
    print(f"ezc3d.c3d(extract_forceplat_data=True): median {e * 1e3:.2f} ms over {a.repeat}")
    print(f"ezc3d / myodyn = {e / m:.1f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
