#!/usr/bin/env python3
"""A small hand-written WrapEllipsoid fixture and OpenSim 4.6's lengths and moment arms on it.

The fixture (written by this script, `<outdir>/wrap_ellipsoid.osim`): an arm on a pin joint about
ground z; on ground four WrapEllipsoids (semi-axes of arm26's humeral-head ellipsoids, rotated):
quadrant all, quadrant -y, quadrant +z and one on the arm itself; a WrapCylinder on ground and one on the arm; eight Thelen
muscles from ground to the arm whose straight lines cross the ellipsoids over part of the
motion: one per ellipsoid with method hybrid, one with midpoint and one with axial, one over
an ellipsoid and the cylinder (OpenSim's multi-wrap iteration), and one with a via point on the
arm over a cylinder on the arm, the arm's ellipsoid and the ground's cylinder (like arm26's TRIlong:
a tangent point and a path point on one body). For q from -1.5 to 1.5 rad (121
values, stepped in order on one State): each muscle's `getLength`, `computeMomentArm(q)`
(MomentArmSolver) and minus its lengthening speed at u = 1 (the moment arm of the path OpenSim's
force production uses).

Writes <outdir>/wrap_ellipsoid.osim and <outdir>/osim_wrap_ellipsoid.csv
(q,muscle,length,moment_arm,minus_speed).

Usage (from the repository root):
    /work/main/.venv-tools/bin/python tools/golden/osim_wrap_ellipsoid.py crates/osim/tests/golden
"""
import os, sys, tempfile
import numpy as np
import opensim as osim

outdir = os.path.abspath(sys.argv[1])


def muscle(name, o, i, wraps, method="hybrid", obody="/ground", via=None):
    vp = f'<PathPoint name="{name}_v"><socket_parent_frame>/bodyset/arm</socket_parent_frame><location>{via}</location></PathPoint>' if via else ""
    pw = "".join(f'<PathWrap name="pw{k}"><wrap_object>{w}</wrap_object><method>{method}</method><range>-1 -1</range></PathWrap>'
                 for k, w in enumerate(wraps))
    return f"""
<Thelen2003Muscle name="{name}"><GeometryPath name="path"><PathPointSet><objects>
<PathPoint name="{name}_o"><socket_parent_frame>{obody}</socket_parent_frame><location>{o}</location></PathPoint>
{vp}
<PathPoint name="{name}_i"><socket_parent_frame>/bodyset/arm</socket_parent_frame><location>{i}</location></PathPoint>
</objects></PathPointSet><PathWrapSet><objects>{pw}</objects></PathWrapSet></GeometryPath>
<max_isometric_force>100</max_isometric_force><optimal_fiber_length>0.1</optimal_fiber_length><tendon_slack_length>0.1</tendon_slack_length>
</Thelen2003Muscle>"""


xml = f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><Model name="wrap_ellipsoid">
<Ground name="ground"><WrapObjectSet><objects>
<WrapEllipsoid name="ell_all"><xyz_body_rotation>0.3 -0.5 0.9</xyz_body_rotation><translation>0.01 0 0.01</translation><quadrant>all</quadrant><dimensions>0.035 0.02 0.02</dimensions></WrapEllipsoid>
<WrapEllipsoid name="ell_negy"><xyz_body_rotation>-2.0 -1.0 0.97</xyz_body_rotation><translation>0.0 0.005 -0.01</translation><quadrant>-y</quadrant><dimensions>0.025 0.02 0.02</dimensions></WrapEllipsoid>
<WrapEllipsoid name="ell_z"><xyz_body_rotation>3.0 -0.85 2.57</xyz_body_rotation><translation>-0.005 -0.004 0.0</translation><quadrant>z</quadrant><dimensions>0.035 0.02 0.02</dimensions></WrapEllipsoid>
<WrapCylinder name="cyl"><translation>0.08 0.0 0</translation><quadrant>all</quadrant><radius>0.015</radius><length>0.3</length></WrapCylinder>
</objects></WrapObjectSet></Ground>
<BodySet><objects><Body name="arm"><mass>1</mass><mass_center>0.1 0 0</mass_center><inertia>0.01 0.01 0.01 0 0 0</inertia>
<WrapObjectSet><objects>
<WrapCylinder name="cyl_arm"><xyz_body_rotation>1.2 0.3 0</xyz_body_rotation><translation>0.12 0.0 0</translation><quadrant>all</quadrant><radius>0.012</radius><length>0.2</length></WrapCylinder>
<WrapEllipsoid name="ell_arm"><xyz_body_rotation>0.2 0.1 -0.4</xyz_body_rotation><translation>0.0 0.0 0.0</translation><quadrant>all</quadrant><dimensions>0.03 0.025 0.02</dimensions></WrapEllipsoid>
</objects></WrapObjectSet></Body></objects></BodySet>
<JointSet><objects><PinJoint name="pin"><socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/arm</socket_child_frame>
<coordinates><Coordinate name="q"><default_value>0</default_value><range>-3 3</range></Coordinate></coordinates></PinJoint></objects></JointSet>
<ForceSet><objects>
{muscle("m_all", "-0.2 0.03 0.02", "0.2 0.0 -0.01", ["ell_all"])}
{muscle("m_negy", "-0.15 0.01 0.0", "0.15 0.02 -0.01", ["ell_negy"])}
{muscle("m_z", "-0.12 0.0 0.03", "0.15 -0.01 -0.02", ["ell_z"])}
{muscle("m_mid", "-0.2 0.03 0.02", "0.2 0.0 -0.01", ["ell_all"], "midpoint")}
{muscle("m_axial", "-0.2 0.01 0.004", "0.2 0.005 -0.003", ["ell_all"], "axial")}
{muscle("m_arm", "-0.15 0.02 0.01", "0.1 -0.01 -0.005", ["ell_arm"])}
{muscle("m_two", "-0.2 0.02 0.01", "0.25 0.01 -0.01", ["ell_all", "cyl"])}
{muscle("m_three", "-0.2 0.02 0.01", "0.2 0.005 -0.01", ["cyl_arm", "ell_arm", "cyl"], via="0.06 0.03 0.0")}
</objects></ForceSet></Model></OpenSimDocument>
"""
fixture = os.path.join(outdir, "wrap_ellipsoid.osim")
with open(fixture, "w") as f:
    f.write(xml)
os.chdir(tempfile.mkdtemp())
model = osim.Model(fixture)
state = model.initSystem()
q = model.getCoordinateSet().get("q")
rows = []
for v in np.linspace(-1.5, 1.5, 121):
    q.setValue(state, float(v))
    q.setSpeedValue(state, 0.0)
    model.realizePosition(state)
    ms = model.getMuscles()
    vals = []
    for i in range(ms.getSize()):
        m = ms.get(i)
        vals.append((m.getName(), m.getLength(state), m.computeMomentArm(state, q)))
    q.setSpeedValue(state, 1.0)
    model.realizeVelocity(state)
    for i, (n, l, r) in enumerate(vals):
        rows.append(f"{float(v)!r},{n},{l!r},{r!r},{-ms.get(i).getGeometryPath().getLengtheningSpeed(state)!r}")
with open(os.path.join(outdir, "osim_wrap_ellipsoid.csv"), "w") as f:
    f.write(f"# tool: OpenSim {osim.__version__} (Python package) Muscle.getLength, computeMomentArm, "
            "GeometryPath.getLengtheningSpeed on wrap_ellipsoid.osim (written by the script)\n")
    f.write("# command: /work/main/.venv-tools/bin/python tools/golden/osim_wrap_ellipsoid.py crates/osim/tests/golden\n")
    f.write("q,muscle,length,moment_arm,minus_speed\n" + "\n".join(rows) + "\n")
print(len(rows), "rows")
