#!/usr/bin/env python3
"""Generate a batch of N trials (default 1000) from the repository's real trials, for
`myodyn batch`: Winter's walk (leg3, examples/winter) and OpenSim's gait10dof18musc walk
(examples/opensim_gait), with varied body mass, marker / coordinate noise (Gaussian, a fixed
seed per variant), cut-offs and time windows, plus 5 broken trials (a missing file, a misspelt
key, a truncated TRC, static optimization too weak to solve, a TRC with a non-numeric value).

    python3 bench/batch/make_dataset.py WORKDIR [--trials 1000]

Writes WORKDIR/manifest.toml (template: examples/winter; the OpenSim trials name their own
`template`), half leg3 and half OpenSim trials, interleaved. Data files (noisy copies) go to
WORKDIR/data/; nothing is written in the repository. Standard library only.
"""
import argparse, os, random, re, sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(os.path.dirname(ROOT), "shared", "data")
if not os.path.isdir(DATA):
    DATA = os.path.normpath(os.path.join(ROOT, "..", "..", "shared", "data"))
VARIANTS = 20


def noisy_table(src, dst, first_data_line, sd, seed, cols_from):
    """Copy a whitespace/tab table adding N(0, sd) to columns >= cols_from of data lines."""
    rng = random.Random(seed)
    out = []
    with open(src) as f:
        lines = f.read().split("\n")
    for k, line in enumerate(lines):
        if k < first_data_line or not line.strip():
            out.append(line)
            continue
        parts = line.split("\t")
        for j in range(cols_from, len(parts)):
            try:
                parts[j] = repr(float(parts[j]) + rng.gauss(0.0, sd))
            except ValueError:
                pass
        out.append("\t".join(parts))
    with open(dst, "w") as f:
        f.write("\n".join(out))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("workdir")
    ap.add_argument("--trials", type=int, default=1000)
    a = ap.parse_args()
    w = os.path.abspath(a.workdir)
    os.makedirs(os.path.join(w, "data"), exist_ok=True)
    trc = os.path.join(DATA, "winter-gait", "walk.trc")
    ik = os.path.join(DATA, "opensim-gait10dof18musc", "reference", "IK", "subject01_walk_IK.mot")
    if not os.path.isfile(trc) or not os.path.isfile(ik):
        sys.exit(f"data absent: {trc} / {ik}")
    # TRC: 5 header lines, then frame, time, markers (m or mm as in the file): noise 1 mm-ish.
    with open(trc) as f:
        units = f.read().split("\n")[2]
    sd_trc = 0.001 if "\tm\t" in units or units.split("\t")[4:5] == ["m"] else 1.0
    for v in range(VARIANTS):
        noisy_table(trc, os.path.join(w, "data", f"walk_{v:02d}.trc"), 5, sd_trc * (v % 4) / 3.0, 1000 + v, 2)
        # IK .mot: header ends at 'endheader' + the column line; noise 0.2 deg.
        with open(ik) as f:
            lines = f.read().split("\n")
        first = next(i for i, l in enumerate(lines) if l.strip().lower() == "endheader") + 2
        noisy_table(ik, os.path.join(w, "data", f"ik_{v:02d}.mot"), first, 0.2 * (v % 3) / 2.0, 2000 + v, 1)
    # Broken data files.
    with open(os.path.join(w, "data", "walk_00.trc")) as f:
        good = f.read().split("\n")
    with open(os.path.join(w, "data", "truncated.trc"), "w") as f:
        f.write("\n".join(good[:40]) + "\n" + good[40][: len(good[40]) // 2])
    bad = list(good)
    parts = bad[30].split("\t")
    parts[5] = "oops"
    bad[30] = "\t".join(parts)
    with open(os.path.join(w, "data", "nonnumeric.trc"), "w") as f:
        f.write("\n".join(bad))
    with open(os.path.join(DATA, "opensim-gait10dof18musc", "gait10dof_Reserve_Actuators.xml")) as f:
        x = f.read()
    x = re.sub(r"<optimal_force>[^<]*</optimal_force>", "<optimal_force>0.001</optimal_force>", x)
    x = x.replace("<min_control>-Inf</min_control>", "<min_control>-1</min_control>").replace("<max_control>Inf</max_control>", "<max_control>1</max_control>")
    with open(os.path.join(w, "data", "weak_reserves.xml"), "w") as f:
        f.write(x)

    n = a.trials - 5
    n_w = n // 2
    n_o = n - n_w
    rng = random.Random(7)
    m = [f'template = "{ROOT}/examples/winter/study.toml"\n']
    for k in range(n_w):
        v = k % VARIANTS
        m.append(f'[[trial]]\nid = "w{k:05d}"\nsubject = "ws{k % 25:02d}"\nmarkers = "data/walk_{v:02d}.trc"\n'
                 f'mass_kg = {50 + 30 * rng.random():.2f}\n[trial.set]\n"markers.cutoff_hz" = {4 + 4 * rng.random():.2f}\n')
    m.append('[[trial]]\nid = "broken_missing"\nsubject = "bad"\nmarkers = "data/no_such.trc"\n')
    m.append('[[trial]]\nid = "broken_key"\nsubject = "bad"\n[trial.set]\n"markers.cutof_hz" = 6.0\n')
    m.append('[[trial]]\nid = "broken_truncated"\nsubject = "bad"\nmarkers = "data/truncated.trc"\n')
    m.append('[[trial]]\nid = "broken_nonnumeric"\nsubject = "bad"\nmarkers = "data/nonnumeric.trc"\n')
    o = []
    for k in range(n_o):
        v = k % VARIANTS
        t0 = 0.45 + 0.3 * rng.random()
        t1 = t0 + 0.6 + 0.8 * rng.random()
        o.append(f'[[trial]]\nid = "o{k:05d}"\nsubject = "os{k % 25:02d}"\ntemplate = "{ROOT}/examples/opensim_gait/study.toml"\n[trial.set]\n"coordinates.file" = "data/ik_{v:02d}.mot"\n'
                 f'"coordinates.cutoff_hz" = {4 + 4 * rng.random():.2f}\n"time.start" = {t0:.3f}\n"time.end" = {t1:.3f}\n')
    o.append(f'[[trial]]\nid = "broken_so"\nsubject = "bad"\ntemplate = "{ROOT}/examples/opensim_gait/study.toml"\n[trial.set]\n"muscles.actuators" = "data/weak_reserves.xml"\n')
    body = m[1:]
    head = m[:1]
    # Interleave leg3 and OpenSim trials (broken ones at their places in each list).
    mixed = []
    for k in range(max(len(body), len(o))):
        mixed += body[k:k + 1] + o[k:k + 1]
    with open(os.path.join(w, "manifest.toml"), "w") as f:
        f.write("\n".join(head + mixed))
    print(f"{w}/manifest.toml: {len(mixed)} trials (5 broken)")


if __name__ == "__main__":
    main()
