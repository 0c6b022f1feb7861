"""myodyn.run against the CLI on the examples: the same files, byte for byte."""

import json
import sys
import threading
import warnings
import time

import numpy as np
import pytest

import myodyn
from conftest import OSIM_GAIT, REPO, WINTER, DATA, need, run_cli

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    tomllib = None


def csv_columns(data):
    lines = data.decode().splitlines()
    head = lines[0].split(",")
    rows = [l.split(",") for l in lines[1:] if l]
    return {h: [r[i] for r in rows] for i, h in enumerate(head)}


EXAMPLES = sorted(str(p.relative_to(REPO)) for p in (REPO / "examples").glob("*/study*.toml"))


@pytest.mark.parametrize("study", EXAMPLES)
def test_run_equals_cli_byte_for_byte(study, at_repo, tmp_path):
    need(DATA)
    cli = run_cli(study, tmp_path / "cli")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = myodyn.run(study)
    assert [str(w.message) for w in caught if issubclass(w.category, myodyn.MyodynWarning)] == res.warnings
    assert sorted(res.files) == sorted(cli), "the same files as the CLI"
    for name, data in cli.items():
        if name == "summary.json":
            # timings of the OpenSim stages differ from run to run; everything else is equal
            a, b = json.loads(data), json.loads(res.files[name])
            for k in ("timings_s", "analysis_time_s"):
                a.pop(k, None), b.pop(k, None)
            for d in (a, b):
                if isinstance(d.get("scale"), dict):
                    d["scale"].pop("time_s", None)
            assert a == b
        else:
            assert res.files[name] == data, f"{name} differs from the CLI's"
    # .write(dir) gives the files byte for byte
    written = res.write(tmp_path / "py")
    assert len(written) == len(cli)
    for name in cli:
        assert (tmp_path / "py" / name).read_bytes() == res.files[name]
    # the tables are the CSV files' numbers, to the last digit
    jm = res.tables["joint_moments"]
    text = csv_columns(cli["joint_moments.csv"])
    assert list(jm) == list(text)
    for col, vals in text.items():
        assert np.array_equal(jm[col], np.array([float(v) for v in vals]), equal_nan=True), col
    assert res.summary["files"] == json.loads(res.files["summary.json"])["files"]
    assert res.warnings == res.summary["warnings"]


def test_warnings_and_frame_status(at_repo):
    """The jump example warns (foot markers, unsolved muscle frames) and has muscle_status.csv."""
    need(DATA / "jump" / "vertical_jump_sample_jump2.c3d")
    with pytest.warns(myodyn.MyodynWarning, match="load sharing did not solve"):
        res = myodyn.run("examples/jump/study.toml")
    assert res.warnings and res.warnings == res.summary["warnings"]
    fs = res.frame_status
    assert fs is not None and fs is res.tables["muscle_status"]
    assert isinstance(fs["status"], list) and len(fs["status"]) == len(fs["time"])
    n_bad = sum(1 for s in fs["status"] if s != "solved")
    assert f"did not solve {n_bad} of {len(fs['time'])} frames" in " ".join(res.warnings)


def test_no_frame_status_without_muscles(at_repo):
    need(DATA / "winter-gait" / "walk.trc")
    assert myodyn.run("examples/winter/study.toml").frame_status is None


def test_out_writes_directly(at_repo, tmp_path):
    need(DATA / "winter-gait" / "walk.trc")
    res = myodyn.run("examples/winter/study.toml", out=tmp_path / "o")
    on_disk = {p.name: p.read_bytes() for p in (tmp_path / "o").iterdir()}
    assert on_disk == res.files
    assert res.out == tmp_path / "o"


def test_table_dataframe(at_repo):
    need(DATA / "winter-gait" / "walk.trc")
    pd = pytest.importorskip("pandas")
    res = myodyn.run("examples/winter/study.toml")
    df = res.table("joint_moments")
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == list(res.tables["joint_moments"])
    assert np.array_equal(df["knee_moment"].to_numpy(), res.tables["joint_moments"]["knee_moment"])
    with pytest.raises(myodyn.MyodynError, match="no table 'nope'.*joint_moments"):
        res.table("nope")


@pytest.mark.skipif(tomllib is None, reason="tomllib needs Python 3.11")
def test_dict_study_equals_file_study(at_repo):
    need(DATA / "winter-gait" / "walk.trc")
    with open(WINTER, "rb") as f:
        d = tomllib.load(f)
    # paths of a dict study are relative to the current directory (here the repository root)
    base = WINTER.parent.relative_to(REPO)
    d["markers"]["file"] = str(base / d["markers"]["file"])
    d["forces"]["file"] = str(base / d["forces"]["file"])
    a = myodyn.run(d)
    b = myodyn.run("examples/winter/study.toml")
    for name in ("joint_moments", "joint_reactions", "kinematics", "joint_powers"):
        assert a.tables[name].keys() == b.tables[name].keys()
        for c in a.tables[name]:
            assert np.array_equal(a.tables[name][c], b.tables[name][c]), (name, c)


def test_errors_are_myodyn_errors(at_repo, tmp_path):
    with pytest.raises(myodyn.MyodynError, match="nope.toml"):
        myodyn.run("nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text('[model]\nbuiltin = "leg3"\n[markers]\nfile = "x.trc"\ncutof_hz = 6\n')
    with pytest.raises(myodyn.MyodynError, match="cutof_hz"):
        myodyn.run(bad)
    with pytest.raises(myodyn.MyodynError, match="does_not_exist.trc"):
        myodyn.run({"subject": {"mass_kg": 70.0}, "model": {"builtin": "leg3"},
                    "markers": {"file": "does_not_exist.trc", "landmarks": {"hip": "a", "knee": "b", "ankle": "c", "toe": "d"}}})
    with pytest.raises(myodyn.MyodynError, match="study dict"):
        myodyn.run({"model": {"builtin": "leg3", "side": None}})
    assert issubclass(myodyn.MyodynError, Exception)
    # nothing is left in out= when a run fails
    with pytest.raises(myodyn.MyodynError):
        myodyn.run("nope.toml", out=tmp_path / "o")
    assert not (tmp_path / "o").exists()


def test_gil_released_during_run(at_repo):
    """Another Python thread runs while myodyn.run analyses."""
    need(DATA / "opensim-gait10dof18musc" / "subject01.osim")
    ticks = []
    stop = threading.Event()

    def counter():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t0 = time.perf_counter()
    th = threading.Thread(target=counter)
    th.start()
    try:
        myodyn.run("examples/opensim_gait/study.toml")
    finally:
        t1 = time.perf_counter()
        stop.set()
        th.join()
    during = [t for t in ticks if t0 + 0.01 < t < t1 - 0.01]
    # with the GIL held for the whole run the counter could not tick in between
    assert (t1 - t0) < 0.05 or len(during) >= 3, (t1 - t0, len(during))


def test_version():
    assert isinstance(myodyn.__version__, str) and myodyn.__version__.count(".") == 2


def test_panic_becomes_myodyn_error():
    with pytest.raises(myodyn.MyodynError, match="internal error in myodyn.*deliberate panic"):
        myodyn._myodyn._panic_for_test()
    # the interpreter and the module carry on
    assert myodyn.__version__
