"""read_c3d against ezc3d 1.7.2 on every C3D file of ../shared/data/c3d and the jump file;
read_trc / read_sto against the files' own text."""

import json

import numpy as np
import pytest

import myodyn
from conftest import C3D_DIR, DATA, JUMP_C3D, need

# ezc3d refuses MIPS/SGI files: those are compared with their Intel twins (the c3d.org
# read-me of sample01: the six files hold identical data).
TWINS = {"c3dorg_sample01_Eb015si.c3d": "c3dorg_sample01_Eb015pi.c3d",
         "c3dorg_sample01_Eb015sr.c3d": "c3dorg_sample01_Eb015pr.c3d"}


def c3d_files():
    if not C3D_DIR.is_dir():
        return []
    files = sorted(p.name for p in C3D_DIR.glob("*.c3d"))
    return files


def ezc3d_view(path):
    ezc3d = pytest.importorskip("ezc3d")
    c = ezc3d.c3d(str(path), extract_forceplat_data=True)
    d = c["data"]
    pts = np.transpose(d["points"][:3], (2, 1, 0))
    res = np.transpose(d["meta_points"]["residuals"][0], (1, 0))
    an = np.transpose(d["analogs"][0], (1, 0))
    plats = [{"force": p["force"].T, "moment": p["moment"].T, "cop": p["center_of_pressure"].T,
              "Tz": p["Tz"].T, "corners": p["corners"].T, "unit_moment": p["unit_moment"],
              "unit_position": p["unit_position"]} for p in d["platform"]]
    labels = c["parameters"]["POINT"]["LABELS"]["value"] if "LABELS" in c["parameters"]["POINT"] else []
    fp = c["parameters"].get("FORCE_PLATFORM", {})
    stored = np.asarray(fp["ORIGIN"]["value"], float) if "ORIGIN" in fp else np.zeros((3, 0))
    stored = stored.T if stored.ndim == 2 else stored.reshape(-1, 3)  # ezc3d: (3, platforms)
    for i, q in enumerate(plats):
        q["stored_origin_z_positive"] = bool(i < len(stored) and stored[i, 2] > 0)
    return {"points": pts, "residuals": res, "analogs": an, "platforms": plats, "labels": labels,
            "point_rate": c["header"]["points"]["frame_rate"], "analog_rate": c["header"]["analogs"]["frame_rate"]}


def close(a, b, rel):
    """Equal where both are finite, to float32 precision relative to the signal's range; NaN at the same places."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape, (a.shape, b.shape)
    fa, fb = np.isfinite(a), np.isfinite(b)
    assert np.array_equal(fa, fb), f"NaN at different places: {np.argwhere(fa != fb)[:5]}"
    if fa.any():
        scale = max(1.0, np.abs(b[fb]).max())
        err = np.abs(a[fa] - b[fb]).max()
        assert err <= rel * scale, (err, scale)
        return err
    return 0.0


@pytest.mark.parametrize("name", c3d_files() or ["(no files)"])
def test_read_c3d_equals_ezc3d(name):
    need(C3D_DIR / name)
    ref_name = TWINS.get(name, name)
    ours = myodyn.read_c3d(C3D_DIR / name)
    ref = ezc3d_view(C3D_DIR / ref_name)
    assert ours["points"].shape == ref["points"].shape
    # ezc3d returns NaN coordinates for invalid points, and their residual as -1
    close(ours["points"], ref["points"], 1e-6)
    # validity (residual < 0) agrees; the residual values themselves may not (see the report:
    # on float files with residual bytes ezc3d gives 0 where myodyn gives byte × |POINT:SCALE|)
    assert np.array_equal(ours["residuals"] < 0, ref["residuals"] < 0)
    close(ours["analogs"], ref["analogs"], 1e-6)
    assert ours["point_rate"] == pytest.approx(ref["point_rate"])
    if ours["analogs"].size:
        assert ours["analog_rate"] == pytest.approx(ref["analog_rate"])
    assert len(ours["platforms"]) == len(ref["platforms"])
    for p, q in zip(ours["platforms"], ref["platforms"]):
        close(p["force"], q["force"], 1e-6)
        assert p["unit_moment"] == q["unit_moment"] and p["unit_position"] == q["unit_position"]
        close(p["corners"], q["corners"], 1e-6)
        # A Kistler (type 3) plate whose ORIGIN was stored with az0 > 0 (the Qualisys sample):
        # ezc3d negates a and b too, myodyn only az0 (a and b are the sensors' offsets), so the
        # moments and the CoP differ from ezc3d's by design; the Rust test
        # convert_opensim::qualisys_kistler_plates_are_under_the_feet checks them against the feet.
        if p["type"] == 3 and q["stored_origin_z_positive"]:
            continue
        close(p["moment"], q["moment"], 1e-6)
        # the CoP: where |Fz| is tiny both are ill-conditioned; compare where |Fz| > 5 N
        fz = np.abs(q["force"][:, 2]) > 5.0
        close(p["cop"][fz], q["cop"][fz], 1e-5)


def test_read_c3d_jump_file_equals_ezc3d():
    need(JUMP_C3D)
    ours = myodyn.read_c3d(JUMP_C3D)
    ref = ezc3d_view(JUMP_C3D)
    close(ours["points"], ref["points"], 1e-6)
    close(ours["analogs"], ref["analogs"], 1e-6)
    assert len(ours["platforms"]) == len(ref["platforms"]) > 0
    for p, q in zip(ours["platforms"], ref["platforms"]):
        close(p["force"], q["force"], 1e-6)
        close(p["moment"], q["moment"], 1e-6)


def test_read_c3d_expected_facts():
    """Independently of ezc3d: the facts of EXPECTED.json (ezc3d and the c3d package)."""
    need(C3D_DIR / "EXPECTED.json")
    exp = json.loads((C3D_DIR / "EXPECTED.json").read_text())["files"]
    for name, facts in exp.items():
        f = facts.get("ezc3d") or facts.get("c3d_package") or {}
        if "n_frames" not in f:
            continue
        d = myodyn.read_c3d(C3D_DIR / name)
        assert d["points"].shape[0] == f["n_frames"], name
        assert d["points"].shape[1] == f["n_points"], name
        assert d["point_rate"] == pytest.approx(f["point_rate"]), name
        if "frame1_first3_points_xyz" in f:
            got = d["points"][0, :3]
            want = np.array(f["frame1_first3_points_xyz"], float)
            ok = np.isfinite(want)
            assert np.allclose(got[ok], want[ok], rtol=1e-5, atol=1e-3), name
        assert isinstance(d["parameters"]["POINT"], dict)


def test_read_c3d_structure():
    need(JUMP_C3D)
    d = myodyn.read_c3d(JUMP_C3D)
    nf, nm, three = d["points"].shape
    assert three == 3 and d["residuals"].shape == (nf, nm) and len(d["labels"]) == nm
    assert d["analogs"].shape[1] == len(d["analog_labels"])
    assert d["points"].dtype == np.float64
    for p in d["platforms"]:
        assert p["force"].shape == (d["analogs"].shape[0], 3)
        assert p["corners"].shape == (4, 3)
    for e in d["events"]:
        assert isinstance(e, tuple) and len(e) == 3 and isinstance(e[0], float)
    assert d["parameters"]["POINT"]["UNITS"] == [d["point_units"]]
    # invalid points are NaN, with residual -1
    bad = d["residuals"] < 0
    assert np.isnan(d["points"][bad]).all()


def test_read_c3d_errors(tmp_path):
    with pytest.raises(myodyn.MyodynError, match="missing.c3d"):
        myodyn.read_c3d(tmp_path / "missing.c3d")
    p = tmp_path / "short.c3d"
    p.write_bytes(b"\x02\x50" + b"\x00" * 100)
    with pytest.raises(myodyn.MyodynError, match="short.c3d"):
        myodyn.read_c3d(p)


def test_read_trc_and_sto():
    trc = DATA / "winter-gait" / "walk.trc"
    mot = DATA / "winter-gait" / "walk_grf.mot"
    need(trc, mot)
    t = myodyn.read_trc(trc)
    lines = trc.read_text().splitlines()
    # the first data row of the file, by hand: frame, time, then x y z per marker (file units)
    row = next(l for l in lines[5:] if l.strip()).split("\t")
    scale = {"mm": 1e-3, "m": 1.0, "cm": 1e-2}[t["file_units"]]
    assert t["time"][0] == pytest.approx(float(row[1]))
    assert t["points"][0, 0, 0] == pytest.approx(float(row[2]) * scale)
    assert t["points"].shape == (len(t["time"]), len(t["labels"]), 3)
    s = myodyn.read_sto(mot)
    assert list(s)[0] == "time"
    assert all(len(v) == len(s["time"]) for v in s.values())
    with pytest.raises(myodyn.MyodynError, match="nope.mot"):
        myodyn.read_sto(DATA / "nope.mot")
