#!/usr/bin/env python3
"""The smoke benchmark (issue 20): today's key speed figures of myodyn beside its peers', in one
table, in a minute or two, so that no regression passes unseen.

Usage, from a clone after the README's set-up (`bash tools/setup_venv.sh` for the peers):
    python3 bench/smoke/smoke.py [--binary target/release/myodyn] [--venv .venv-tools]
                                 [--data ../shared/data] [--repeat 5]
It builds the release binary (`cargo build --release -p myodyn`, several minutes the first time)
when --binary is not given and target/release/myodyn is missing, and says so. A peer that is not
installed in the venv, or a data set that is absent, is skipped with a line saying which.

Rows (myodyn's figure, the peer's, their ratio, what the issues promise):
* OpenSim 4.6 ID + SO + JR on gait10dof18musc vs the whole `myodyn run` process, with every
  output the study writes by default (bench/opensim/compare.py, median of --repeat runs).
* Pinocchio's RNEA (Python call, examples/jump/pinocchio_rnea_bench.py) vs myodyn's per-frame
  inverse dynamics on body12 (flight, projection), timed by the release CLI (`myodyn bench`).
* ezc3d vs myodyn reading a C3D file (the jump; both in-process, median of 20 reads).
* SciPy SLSQP vs myodyn's load sharing per frame, on the leg9 9 x 3 frames that `myodyn bench
  --sharing-frames` writes (tools/golden/muscle_slsqp.py), p = 2 and p = 3.
* The whole `myodyn run` of examples/body44_jump and examples/body44_walk (median of 3).
Every myodyn figure comes from the release binary; nothing here is built by `cargo test`.
"""
import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def sh(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", default=None)
    ap.add_argument("--venv", default=os.path.join(ROOT, ".venv-tools"))
    ap.add_argument("--data", default=os.path.join(ROOT, "..", "shared", "data"))
    ap.add_argument("--repeat", type=int, default=5, help="myodyn runs per OpenSim figure (median)")
    args = ap.parse_args()
    data = os.path.abspath(args.data)
    binary = args.binary
    if binary is None:
        tdir = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
        binary = os.path.join(tdir, "release", "myodyn")
        if not os.path.exists(binary):
            print(f"{binary} is missing: building it (cargo build --release -p myodyn; several minutes the first time)", flush=True)
            subprocess.check_call(["cargo", "build", "--release", "-p", "myodyn"], cwd=ROOT)
    binary = os.path.abspath(binary)
    py = os.path.join(args.venv, "bin", "python")
    have_py = os.path.exists(py)
    commit = sh(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT).stdout.strip() or "?"
    print(f"myodyn smoke benchmark, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, commit {commit}, "
          f"binary {os.path.relpath(binary, ROOT)}, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at the start", flush=True)
    rows, skipped = [], []

    def peer(module):
        if not have_py:
            return False
        return sh([py, "-c", f"import {module}"]).returncode == 0

    # --- OpenSim: whole process vs ID + SO + JR
    gait = os.path.join(data, "opensim-gait10dof18musc")
    if not os.path.isdir(gait):
        skipped.append(f"OpenSim ratio: data absent ({gait})")
    elif not peer("opensim"):
        skipped.append(f"OpenSim ratio: opensim is not installed in {args.venv} (bash tools/setup_venv.sh)")
    else:
        r = sh([py, os.path.join(ROOT, "bench", "opensim", "compare.py"), "--data", gait, "--binary", binary, "--repeat", str(args.repeat)])
        m_os = re.search(r"; sum ([0-9.]+) s", r.stdout)
        m_my = re.search(r"whole process as seen from here \([^)]*\): ([0-9.]+) ms", r.stdout)
        if r.returncode != 0 or not (m_os and m_my):
            skipped.append(f"OpenSim ratio: compare.py failed ({r.returncode}): {r.stderr.strip().splitlines()[-1:] }")
        else:
            t_os, t_my = float(m_os.group(1)), float(m_my.group(1)) / 1e3
            rows.append(("gait10dof18musc: ID + SO + JR, whole process (median of %d)" % args.repeat,
                         f"{t_my * 1e3:.1f} ms", f"{t_os:.2f} s (OpenSim 4.6)", f"{t_os / t_my:.0f}x", ">= 250x (issue 20)"))

    # --- the release CLI's kernel timings
    frames = os.path.join(tempfile.mkdtemp(), "sharing_frames.txt")
    c3d = os.path.join(data, "jump", "vertical_jump_sample_jump2.c3d")
    cmd = [binary, "bench", "--sharing-frames", frames] + (["--c3d", c3d] if os.path.exists(c3d) else [])
    r = sh(cmd)
    kern = {}
    if r.returncode != 0:
        skipped.append(f"myodyn bench failed: {r.stderr.strip()}")
    for line in r.stdout.splitlines():
        k, _, v = line.partition(" ")
        try:
            kern[k] = float(v.split()[0])
        except (ValueError, IndexError):
            pass

    # --- Pinocchio RNEA vs body12 per-frame ID
    if "body12_flight_projection_us" in kern:
        if peer("pinocchio"):
            r = sh([py, os.path.join(ROOT, "examples", "jump", "pinocchio_rnea_bench.py")])
            m = re.search(r"pinocchio ([0-9.]+): rnea ([0-9.]+) us", r.stdout)
            if m:
                t_pin, t_my = float(m.group(2)), kern["body12_flight_projection_us"]
                rows.append(("body12 per-frame inverse dynamics (12 DOF)", f"{t_my:.2f} us", f"{t_pin:.2f} us (Pinocchio {m.group(1)} rnea, Python call)",
                             f"{t_pin / t_my:.1f}x", "at or ahead of the peers (issue 19: 2.46 vs C++ 2.36 us)"))
            else:
                skipped.append(f"Pinocchio: pinocchio_rnea_bench.py failed: {r.stderr.strip()[-200:]}")
        else:
            skipped.append("Pinocchio: pinocchio is not installed in the venv (bash tools/setup_venv.sh)")

    # --- ezc3d vs myodyn C3D reading
    if not os.path.exists(c3d):
        skipped.append(f"C3D reading: data absent ({c3d})")
    elif "c3d_read_ms" in kern:
        if peer("ezc3d"):
            code = ("import ezc3d, time, statistics, sys\np = sys.argv[1]\nts = []\n"
                    "for _ in range(20):\n    t0 = time.perf_counter(); ezc3d.c3d(p); ts.append(time.perf_counter() - t0)\n"
                    "print(ezc3d.__version__ if hasattr(ezc3d, '__version__') else '?', statistics.median(ts) * 1e3)")
            r = sh([py, "-c", code, c3d])
            try:
                ver, t_ez = r.stdout.split()[0], float(r.stdout.split()[1])
                t_my = kern["c3d_read_ms"]
                rows.append(("C3D read (vertical_jump_sample_jump2.c3d, median of 20)", f"{t_my:.2f} ms", f"{t_ez:.2f} ms (ezc3d {ver})", f"{t_ez / t_my:.1f}x", "-"))
            except (IndexError, ValueError):
                skipped.append(f"ezc3d: the timing failed: {r.stderr.strip()[-200:]}")
        else:
            skipped.append("ezc3d: ezc3d is not installed in the venv (bash tools/setup_venv.sh)")

    # --- SciPy SLSQP vs myodyn load sharing per frame
    if os.path.exists(frames):
        if peer("scipy"):
            r = sh([py, os.path.join(ROOT, "tools", "golden", "muscle_slsqp.py"), frames])
            ver = re.search(r"scipy ([0-9.]+)", r.stdout)
            for m in re.finditer(r"p=([0-9]+): (\d+) frames; SLSQP median ([0-9.]+) us/frame, myodyn \(single-shot timing in the dump\) median ([0-9.]+) us/frame", r.stdout):
                t_sl, t_my = float(m.group(3)), float(m.group(4))
                rows.append((f"muscle load sharing per frame, leg9 9 x 3, p = {m.group(1)} ({m.group(2)} frames, median)", f"{t_my:.2f} us",
                             f"{t_sl:.0f} us (SciPy {ver.group(1) if ver else '?'} SLSQP)", f"{t_sl / t_my:.0f}x", "issue 19: 1-10 us vs SLSQP 267-402 us"))
            if not re.search(r"p=\d+:", r.stdout):
                skipped.append(f"SLSQP: muscle_slsqp.py failed: {r.stderr.strip()[-200:]}")
        else:
            skipped.append("SLSQP: scipy is not installed in the venv (bash tools/setup_venv.sh)")

    # --- the 3D examples, whole process
    for ex in ["body44_jump", "body44_walk"]:
        study = os.path.join(ROOT, "examples", ex, "study.toml")
        out = os.path.join(tempfile.mkdtemp(), "out")
        ts = []
        for _ in range(3):
            shutil.rmtree(out, ignore_errors=True)
            t0 = time.perf_counter()
            r = sh([binary, "run", study, "--out", out])
            ts.append(time.perf_counter() - t0)
            if r.returncode != 0:
                break
        if r.returncode != 0:
            skipped.append(f"{ex}: myodyn run failed (data absent?): {r.stderr.strip()[-200:]}")
        else:
            rows.append((f"examples/{ex}: whole myodyn run (median of 3)", f"{statistics.median(ts):.2f} s", "-", "-", "<= 0.5 s (issue 19)"))
        shutil.rmtree(os.path.dirname(out), ignore_errors=True)
    shutil.rmtree(os.path.dirname(frames), ignore_errors=True)

    head = ("quantity", "myodyn", "peer", "ratio", "promised")
    w = [max(len(str(r[i])) for r in rows + [head]) for i in range(5)]
    print()
    for r in [head, tuple("-" * x for x in w)] + rows:
        print("  ".join(str(c).ljust(w[i]) for i, c in enumerate(r)).rstrip())
    for s in skipped:
        print(f"skipped: {s}")
    print("ratio = the peer's time / myodyn's (above 1: myodyn is faster); times under load grow with it")
    print(f"load average {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    main()
