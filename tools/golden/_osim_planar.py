"""Shared by muscle_leg9_opensim.py and muscle_leg23_opensim.py (not a script of its own).

Both golden files for myodyn-muscle's planar leg sets are made the same way: load an OpenSim model
with Delp et al. (1990)'s right leg, print the joint-centre positions and total mass that
crates/muscle/src/planar_set.rs uses, pose hip_flexion_r, knee_angle_r and ankle_angle_r on a grid
(pelvis and every other coordinate at the default pose) and write, for each listed muscle, the
muscle-tendon length (m) and OpenSim's moment arms (m) about the three coordinates.
"""
import itertools

import opensim as osim

COORDS = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]
# (body, frame it is expressed in): the frame-conversion constants of planar_set.rs.
JOINT_CENTRES = [("femur_r", "pelvis"), ("tibia_r", "femur_r"), ("talus_r", "tibia_r"),
                 ("calcn_r", "talus_r"), ("toes_r", "calcn_r")]


def load(model_path):
    """The model and its initial state; prints the joint centres and the total mass."""
    model = osim.Model(model_path)
    state = model.initSystem()
    bodies = model.getBodySet()

    def station(src, dst):
        v = bodies.get(src).findStationLocationInAnotherFrame(state, osim.Vec3(0, 0, 0),
                                                              bodies.get(dst))
        return [v.get(0), v.get(1), v.get(2)]

    for src, dst in JOINT_CENTRES:
        print(f"{src} origin in {dst}: {station(src, dst)!r}")
    print(f"total mass: {model.getTotalMass(state)!r}")
    return model, state


def write_grid(model, state, out_path, header, muscles, hip, knee, ankle):
    """Write the golden CSV: the `header` lines ("# tool: ..." and "# command: ..." with their
    leading "# "), the units line, the column names, then one row per grid pose and muscle."""
    cs = model.getCoordinateSet()
    with open(out_path, "w") as f:
        for line in header:
            f.write(line + "\n")
        f.write("# units: angles rad, lengths m; moment arms from Muscle::computeMomentArm\n")
        f.write("muscle,hip,knee,ankle,length,r_hip,r_knee,r_ankle\n")
        for q_hip, q_knee, q_ankle in itertools.product(hip, knee, ankle):
            for name, val in zip(COORDS, (q_hip, q_knee, q_ankle)):
                cs.get(name).setValue(state, val)
            model.realizePosition(state)
            for m in muscles:
                mus = model.getMuscles().get(m)
                length = mus.getLength(state)
                arms = [mus.computeMomentArm(state, cs.get(c)) for c in COORDS]
                f.write(f"{m},{q_hip},{q_knee},{q_ankle},{length:.12g},"
                        + ",".join(f"{a:.12g}" for a in arms) + "\n")
