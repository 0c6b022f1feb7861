"""In-memory trials: the study's files read into numpy and passed back as a Trial give the
file run's numbers."""

import numpy as np
import pytest

import myodyn
from conftest import DATA, OSIM_GAIT, need

WINTER_TRC = DATA / "winter-gait" / "walk.trc"
WINTER_MOT = DATA / "winter-gait" / "walk_grf.mot"
OG = DATA / "opensim-gait10dof18musc"


def assert_tables_close(a, b, names, rtol, atol):
    for n in names:
        assert a.tables[n].keys() == b.tables[n].keys(), n
        for c in a.tables[n]:
            np.testing.assert_allclose(a.tables[n][c], b.tables[n][c], rtol=rtol, atol=atol, err_msg=f"{n}.{c}")


def test_leg3_trial_equals_file_run(at_repo):
    need(WINTER_TRC, WINTER_MOT)
    t = myodyn.read_trc(WINTER_TRC)
    s = myodyn.read_sto(WINTER_MOT)
    assert t["time"][0] == 0.0  # Trial times are frame / rate: the file starts at 0
    grf = {"right": {"time": s["time"],
                     "force": np.column_stack([s["ground_force_vx"], s["ground_force_vy"], s.get("ground_force_vz", 0 * s["time"])]),
                     "cop": np.column_stack([s["ground_force_px"], s["ground_force_py"], s.get("ground_force_pz", 0 * s["time"])])}}
    b = myodyn.run("examples/winter/study.toml")
    # the file's own frame times: the same numbers to the last digit (the trial is written in
    # the shortest form that reads back exactly)
    trial = myodyn.Trial(markers=t["points"], labels=t["labels"], rate=t["rate"], units="m", grf=grf, time=t["time"])
    a = myodyn.run("examples/winter/study.toml", trial=trial)
    assert_tables_close(a, b, ["joint_moments", "joint_reactions", "kinematics", "joint_powers"], 0, 0)
    # frame times i / rate instead of the file's (rounded to 1 µs): round-off only
    trial = myodyn.Trial(markers=t["points"], labels=t["labels"], rate=t["rate"], units="m", grf=grf)
    a = myodyn.run("examples/winter/study.toml", trial=trial)
    np.testing.assert_allclose(a.tables["joint_moments"]["time"], b.tables["joint_moments"]["time"], atol=1e-6)
    for c in ("hip_moment", "knee_moment", "ankle_moment"):
        err = np.abs(a.tables["joint_moments"][c] - b.tables["joint_moments"][c]).max()
        assert err < 0.5, (c, err)  # N·m, against peaks of ~100 N·m
    # millimetres in, the same result
    trial_mm = myodyn.Trial(markers=t["points"] * 1000.0, labels=t["labels"], rate=t["rate"], grf=grf, time=t["time"])
    c = myodyn.run("examples/winter/study.toml", trial=trial_mm)
    assert_tables_close(c, b, ["joint_moments"], 1e-9, 1e-9)


def test_osim_trial_coordinates_equal_file_run(at_repo):
    need(OG / "subject01.osim")
    ik = myodyn.read_sto(OG / "reference" / "IK" / "subject01_walk_IK.mot")
    # the file is in degrees: SI for the Trial (translations are m)
    coords = {k: (v if (k in ("time", "pelvis_tx", "pelvis_ty", "pelvis_tz")) else np.deg2rad(v)) for k, v in ik.items()}
    g = myodyn.read_sto(OG / "ExperimentalData" / "subject01_walk_grf.mot")
    grf = {}
    for name in ("ground_force", "1_ground_force"):
        tq = name.replace("force", "torque")
        grf[name] = {"time": g["time"],
                     "force": np.column_stack([g[f"{name}_v{a}"] for a in "xyz"]),
                     "cop": np.column_stack([g[f"{name}_p{a}"] for a in "xyz"]),
                     "free_moment": np.column_stack([g[f"{tq}_{a}"] for a in "xyz"])}
    a = myodyn.run("examples/opensim_gait/study.toml", trial=myodyn.Trial(coordinates=coords, grf=grf))
    b = myodyn.run("examples/opensim_gait/study.toml")
    assert_tables_close(a, b, ["joint_moments", "kinematics", "joint_reactions"], 1e-7, 1e-6)


def test_trial_errors(at_repo):
    with pytest.raises(myodyn.MyodynError, match="frames x markers x 3"):
        myodyn.Trial(markers=np.zeros((10, 4)), labels=list("abcd"), rate=100.0)
    with pytest.raises(myodyn.MyodynError, match="expected 4 marker labels"):
        myodyn.Trial(markers=np.zeros((10, 4, 3)), labels=list("abc"), rate=100.0)
    with pytest.raises(myodyn.MyodynError, match="rate"):
        myodyn.Trial(markers=np.zeros((10, 4, 3)), labels=list("abcd"))
    with pytest.raises(myodyn.MyodynError, match=r"grf\['r'\] force: expected shape \(5, 3\)"):
        myodyn.Trial(grf={"r": {"time": np.arange(5.0), "force": np.zeros((4, 3)), "cop": np.zeros((5, 3))}})
    with pytest.raises(myodyn.MyodynError, match="'time'"):
        myodyn.Trial(coordinates={"knee_angle_r": np.zeros(5)})
    tr = myodyn.Trial(markers=np.zeros((10, 1, 3)), labels=["a"], rate=100.0)
    with pytest.raises(myodyn.MyodynError, match="leg3.*OpenSim.*body12"):
        myodyn.run({"model": {"builtin": "body12"}, "markers": {"file": "x.c3d"}}, trial=tr)


def test_trial_missing_landmark_names_marker(at_repo):
    need(WINTER_TRC, WINTER_MOT)
    t = myodyn.read_trc(WINTER_TRC)
    keep = [i for i, l in enumerate(t["labels"]) if l != "knee"]
    s = myodyn.read_sto(WINTER_MOT)
    z = 0 * s["time"]
    grf = {"g": {"time": s["time"], "force": np.column_stack([s["ground_force_vx"], s["ground_force_vy"], z]),
                 "cop": np.column_stack([s["ground_force_px"], s["ground_force_py"], z])}}
    tr = myodyn.Trial(markers=t["points"][:, keep], labels=[t["labels"][i] for i in keep], rate=t["rate"], units="m", grf=grf)
    with pytest.raises(myodyn.MyodynError, match="knee"):
        myodyn.run("examples/winter/study.toml", trial=tr)
