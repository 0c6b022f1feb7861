"""myodyn.batch: the same batch as `myodyn batch MANIFEST --out DIR`, from Python."""

import json
import subprocess
import warnings

import pandas as pd
import pytest

import myodyn
from conftest import REPO, cli_path

EX = REPO / "examples"


def manifest_text():
    m = f'template = "{EX}/winter/study.toml"\n'
    for k in range(3):
        m += (f'[[trial]]\nid = "w{k}"\nsubject = "s{k % 2}"\nmass_kg = {50.0 + 3.0 * k}\n'
              f'[trial.set]\n"markers.cutoff_hz" = {4.0 + k}\n')
    m += '[[trial]]\nid = "broken_file"\nsubject = "s9"\nmarkers = "no/such/walk.trc"\n'
    return m


def files_of(d):
    skip = {"batch_report.json"}
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*"))
            if p.is_file() and p.name not in skip and "shards" not in p.parts and p.suffix == ".csv"}


def test_batch_report_and_failure_isolation(tmp_path):
    man = tmp_path / "m.toml"
    man.write_text(manifest_text())
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = myodyn.batch(man, tmp_path / "out", jobs=2)
    assert r["trials"] == 4 and r["succeeded"] == 3
    assert [f["id"] for f in r["failed"]] == ["broken_file"]
    assert "no/such/walk.trc" in r["failed"][0]["error"]
    assert any(issubclass(w.category, myodyn.MyodynWarning) and "broken_file" in str(w.message) for w in caught)
    assert r == json.loads((tmp_path / "out" / "batch_report.json").read_text())
    jm = pd.read_parquet(tmp_path / "out" / "dataset" / "joint_moments.parquet")
    assert set(jm["trial"]) == {"w0", "w1", "w2"} and {"trial", "subject", "time"} <= set(jm.columns)


def test_batch_equals_cli(tmp_path):
    cli = cli_path()
    if cli is None:
        pytest.skip("the myodyn CLI is not built (set MYODYN_CLI)")
    man = tmp_path / "m.toml"
    man.write_text(manifest_text())
    myodyn.batch(man, tmp_path / "py", jobs=1)
    subprocess.run([str(cli), "batch", str(man), "--out", str(tmp_path / "cli"), "--jobs", "2"],
                   check=True, capture_output=True)
    a, b = files_of(tmp_path / "py"), files_of(tmp_path / "cli")
    assert a.keys() == b.keys() and len(a) > 10
    for k in a:
        assert a[k] == b[k], k


def test_batch_dict_manifest_shards_and_merge(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    d = {"template": str(EX / "winter" / "study.toml"),
         "trial": [{"id": f"w{k}", "subject": "s0", "set": {"markers.cutoff_hz": 4.0 + k}} for k in range(3)]}
    whole = myodyn.batch(d, tmp_path / "whole", jobs=1)
    assert whole["succeeded"] == 3
    for i in range(3):
        s = myodyn.batch(d, tmp_path / "sharded", shard=(i, 3))
        assert s["shard_index"] == i and s["shard_count"] == 3
        assert [t["id"] for t in s["trials"]] == [f"w{i}"]
    merged = myodyn.merge(tmp_path / "sharded")
    assert merged["succeeded"] == 3 and merged["failed"] == []
    a, b = files_of(tmp_path / "whole"), files_of(tmp_path / "sharded")
    assert a.keys() == b.keys()
    for k in a:
        assert a[k] == b[k], k


def test_batch_bad_arguments(tmp_path):
    man = tmp_path / "m.toml"
    man.write_text(manifest_text())
    with pytest.raises(myodyn.MyodynError, match="jobs"):
        myodyn.batch(man, tmp_path / "o", jobs=0)
    with pytest.raises(myodyn.MyodynError, match="shard"):
        myodyn.batch(man, tmp_path / "o", shard="3/3")
    with pytest.raises(myodyn.MyodynError, match="nope.toml"):
        myodyn.batch(tmp_path / "nope.toml", tmp_path / "o")
    with pytest.raises(myodyn.MyodynError, match="timeout"):
        myodyn.batch(man, tmp_path / "o", timeout_s=-1)
