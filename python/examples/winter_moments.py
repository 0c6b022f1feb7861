"""Notebook-style example: Winter's walking trial, joint moments with myodyn, plotted.

    python python/examples/winter_moments.py [--out winter_moments.png]

Run from the repository root (the study reads ../shared/data/winter-gait).  Needs matplotlib.
"""

# %% Imports: matplotlib without a display (Agg), myodyn
import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import myodyn  # noqa: E402

REPO = Path(__file__).resolve().parents[2]

ap = argparse.ArgumentParser()
ap.add_argument("--out", default="winter_moments.png")
args = ap.parse_args()

# %% Run the study: the same analysis, and the same files, as `myodyn run examples/winter/study.toml`
res = myodyn.run(REPO / "examples" / "winter" / "study.toml")
print(res)
print("body mass:", res.summary.get("body_mass_kg"), "kg;", "phases:", res.summary.get("phases"))

# %% The clinical-convention moments (extensor / plantarflexor positive), per kg of body mass
jm = res.tables["joint_moments_clinical"]
mass = res.summary["body_mass_kg"]
fig, ax = plt.subplots(figsize=(7, 4))
for col in jm:
    if col.endswith("_moment"):
        ax.plot(jm["time"], jm[col] / mass, label=col.replace("_moment", ""))
for p in res.summary.get("phases", []):
    if p["kind"] == "stance":
        ax.axvspan(p["start_s"], p["end_s"], color="0.9", zorder=0)
ax.axhline(0, color="k", lw=0.5)
ax.set_xlabel("time (s)")
ax.set_ylabel("moment (N·m/kg), extensor / plantarflexor +")
ax.set_title("Winter's walking trial, right leg (grey: stance)")
ax.legend()
fig.tight_layout()
fig.savefig(args.out, dpi=120)
print("wrote", args.out)
