#!/usr/bin/env python3
"""A small hand-written wrap fixture and OpenSim 4.6's lengths and moment arms on it.

The fixture (written by this script, `<outdir>/wrap_fixture.osim`): an arm on a pin joint about
ground z; on ground a WrapSphere (quadrant all), a WrapSphere (quadrant -y), a WrapCylinder
tilted about x (quadrant +x) and a cylinder along z (all); five Thelen muscles from ground to
the arm with paths out of the pin's plane: one per wrap object and one over a sphere and a
cylinder (OpenSim's two-wrap iteration). For q from -1.5 to 1.5 rad (61 values): each muscle's
`getLength` and `computeMomentArm(q)`.

Writes <outdir>/wrap_fixture.osim and <outdir>/osim_wrap_fixture.csv (q,muscle,length,moment_arm).

Usage (from the repository root):
    .venv-tools/bin/python tools/golden/osim_wrap_fixture.py crates/osim/tests/golden
"""
import os, sys, tempfile
import numpy as np
import opensim as osim

outdir = os.path.abspath(sys.argv[1])

def muscle(name, o, i, wraps):
    pw = "".join(f'<PathWrap name="pw{k}"><wrap_object>{w}</wrap_object><method>hybrid</method><range>-1 -1</range></PathWrap>'
                 for k, w in enumerate(wraps))
    return f"""
<Thelen2003Muscle name="{name}"><GeometryPath name="path"><PathPointSet><objects>
<PathPoint name="{name}_o"><socket_parent_frame>/ground</socket_parent_frame><location>{o}</location></PathPoint>
<PathPoint name="{name}_i"><socket_parent_frame>/bodyset/arm</socket_parent_frame><location>{i}</location></PathPoint>
</objects></PathPointSet><PathWrapSet><objects>{pw}</objects></PathWrapSet></GeometryPath>
<max_isometric_force>100</max_isometric_force><optimal_fiber_length>0.1</optimal_fiber_length><tendon_slack_length>0.1</tendon_slack_length>
</Thelen2003Muscle>"""

xml = f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><Model name="wrap_fixture">
<Ground name="ground"><WrapObjectSet><objects>
<WrapSphere name="sph_all"><translation>0.01 0 0.01</translation><quadrant>all</quadrant><radius>0.05</radius></WrapSphere>
<WrapSphere name="sph_negy"><translation>0 0.01 -0.02</translation><quadrant>-y</quadrant><radius>0.04</radius></WrapSphere>
<WrapCylinder name="cyl_x"><xyz_body_rotation>0.3 0 0</xyz_body_rotation><translation>0 0 0.02</translation><quadrant>+x</quadrant><radius>0.03</radius><length>0.3</length></WrapCylinder>
<WrapCylinder name="cyl_z"><translation>0.0 -0.01 0</translation><quadrant>all</quadrant><radius>0.02</radius><length>0.3</length></WrapCylinder>
</objects></WrapObjectSet></Ground>
<BodySet><objects><Body name="arm"><mass>1</mass><mass_center>0.1 0 0</mass_center><inertia>0.01 0.01 0.01 0 0 0</inertia></Body></objects></BodySet>
<JointSet><objects><PinJoint name="pin"><socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/arm</socket_child_frame>
<coordinates><Coordinate name="q"><default_value>0</default_value><range>-3 3</range></Coordinate></coordinates></PinJoint></objects></JointSet>
<ForceSet><objects>
{muscle("m_sph_all", "-0.2 0.03 0.05", "0.2 0.02 -0.03", ["sph_all"])}
{muscle("m_sph_negy", "-0.15 0.02 0.0", "0.15 0.03 -0.03", ["sph_negy"])}
{muscle("m_cyl_x", "-0.12 0.06 0.1", "0.15 -0.02 -0.05", ["cyl_x"])}
{muscle("m_cyl_z", "-0.2 -0.005 0.04", "0.2 -0.01 -0.02", ["cyl_z"])}
{muscle("m_two", "-0.2 0.02 0.06", "0.2 0.01 -0.04", ["sph_all", "cyl_z"])}
</objects></ForceSet></Model></OpenSimDocument>
"""
fixture = os.path.join(outdir, "wrap_fixture.osim")
with open(fixture, "w") as f:
    f.write(xml)
os.chdir(tempfile.mkdtemp())
model = osim.Model(fixture)
state = model.initSystem()
q = model.getCoordinateSet().get("q")
rows = []
for v in np.linspace(-1.5, 1.5, 61):
    q.setValue(state, float(v))
    model.realizePosition(state)
    ms = model.getMuscles()
    for i in range(ms.getSize()):
        m = ms.get(i)
        rows.append(f"{float(v)!r},{m.getName()},{m.getLength(state)!r},{m.computeMomentArm(state, q)!r}")
with open(os.path.join(outdir, "osim_wrap_fixture.csv"), "w") as f:
    f.write(f"# tool: OpenSim {osim.__version__} (Python package) Muscle.getLength, computeMomentArm on wrap_fixture.osim (written by the script)\n")
    f.write("# command: .venv-tools/bin/python tools/golden/osim_wrap_fixture.py crates/osim/tests/golden\n")
    f.write("q,muscle,length,moment_arm\n" + "\n".join(rows) + "\n")
print(len(rows), "rows")
