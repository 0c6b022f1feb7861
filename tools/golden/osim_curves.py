#!/usr/bin/env python3
"""Golden values of OpenSim 4.6's Millard2012 muscle curves (curve objects' calcValue and
calcDerivative(x, 1)) for default and non-default parameter sets.

Parameter sets: OpenSim's defaults; Rajagopal2016's (min_norm_active_fiber_length 0.25,
minimum_value 0); gait10dof18musc's (minimum_value 0); and an arbitrary one exercising every
property. x runs over and beyond each curve's domain.

Writes <outdir>/osim_curves.csv: curve,set,params (space-separated, in the order below),x,value,slope
  ActiveForceLengthCurve: min_norm_active_fiber_length transition_norm_fiber_length
      max_norm_active_fiber_length shallow_ascending_slope minimum_value
  ForceVelocityCurve: concentric_slope_at_vmax concentric_slope_near_vmax isometric_slope
      eccentric_slope_at_vmax eccentric_slope_near_vmax max_eccentric_velocity_force_multiplier
      concentric_curviness eccentric_curviness
  FiberForceLengthCurve: strain_at_zero_force strain_at_one_norm_force stiffness_at_low_force
      stiffness_at_one_norm_force curviness   (empty optional ones: OpenSim's own choice)
  TendonForceLengthCurve: strain_at_one_norm_force stiffness_at_one_norm_force
      norm_force_at_toe_end curviness         (idem)

Usage (from the repository root):
    .venv-tools/bin/python tools/golden/osim_curves.py crates/osim/tests/golden
"""
import os, sys
import numpy as np
import opensim as osim

outdir = os.path.abspath(sys.argv[1])
rows = []

def emit(curve, setname, params, obj, xs):
    ps = " ".join("" if p is None else repr(float(p)) for p in params)
    for x in xs:
        rows.append(f"{curve},{setname},{ps},{float(x)!r},{obj.calcValue(float(x))!r},{obj.calcDerivative(float(x), 1)!r}")

afl_sets = {"default": (0.47 - 0.0259, 0.73, 1.8123, 0.8616, 0.1),
            "rajagopal": (0.25, 0.73, 1.8123, 0.8616, 0.0),
            "gait10dof": (0.47 - 0.0259, 0.73, 1.8123, 0.8616, 0.0),
            "custom": (0.35, 0.65, 1.6, 0.5, 0.05)}
for name, p in afl_sets.items():
    c = osim.ActiveForceLengthCurve(*p)  # (the property setters do not rebuild the curve)
    emit("ActiveForceLengthCurve", name, p, c, np.concatenate([np.linspace(0.0, 2.2, 111), [p[0], p[1], 1.0, p[2]]]))

fv_sets = {"default": (0.0, 0.25, 5.0, 0.0, 0.15, 1.4, 0.6, 0.9),
           "custom": (0.05, 0.3, 4.0, 0.02, 0.2, 1.6, 0.4, 0.7)}
for name, p in fv_sets.items():
    c = osim.ForceVelocityCurve(*p)
    emit("ForceVelocityCurve", name, p, c, np.concatenate([np.linspace(-1.2, 1.2, 121), [-1.0, -0.9, 0.0, 0.9, 1.0]]))

fpe_sets = {"default": (0.0, 0.7, None, None, None), "custom": (0.1, 0.6, 0.3, 3.5, 0.6)}
for name, p in fpe_sets.items():
    c = osim.FiberForceLengthCurve() if p[2] is None else osim.FiberForceLengthCurve(*p)
    if p[2] is None:
        assert (c.get_strain_at_zero_force(), c.get_strain_at_one_norm_force()) == p[:2]
    emit("FiberForceLengthCurve", name, p, c, np.linspace(0.8, 1.9, 111))

tfl_sets = {"default": (0.049, None, None, None), "custom": (0.06, 30.0, 0.5, 0.7)}
for name, p in tfl_sets.items():
    c = osim.TendonForceLengthCurve() if p[1] is None else osim.TendonForceLengthCurve(*p)
    if p[1] is None:
        assert c.get_strain_at_one_norm_force() == p[0]
    emit("TendonForceLengthCurve", name, p, c, np.linspace(0.98, 1.08, 101))

with open(os.path.join(outdir, "osim_curves.csv"), "w") as f:
    f.write(f"# tool: OpenSim {osim.__version__} (Python package) curve objects calcValue, calcDerivative(x, 1)\n")
    f.write("# command: .venv-tools/bin/python tools/golden/osim_curves.py crates/osim/tests/golden\n")
    f.write("curve,set,params,x,value,slope\n")
    f.write("\n".join(rows) + "\n")
print(len(rows), "rows")
