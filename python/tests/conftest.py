"""Shared paths and helpers of the myodyn Python tests.

Real third-party data are read from ../shared/data relative to the repository root (never
copied into the repository); a test whose data are absent is skipped ("data absent").  The CLI
the results are compared with is $MYODYN_CLI, else target/release/myodyn of the repository.
"""

import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DATA = REPO.parent / "shared" / "data"
C3D_DIR = DATA / "c3d"
JUMP_C3D = DATA / "jump" / "vertical_jump_sample_jump2.c3d"
WINTER = REPO / "examples" / "winter" / "study.toml"
OSIM_GAIT = REPO / "examples" / "opensim_gait" / "study.toml"


def cli_path():
    p = Path(os.environ.get("MYODYN_CLI", REPO / "target" / "release" / "myodyn"))
    return p if p.is_file() else None


def need(*paths):
    for p in paths:
        if not Path(p).exists():
            pytest.skip(f"SKIPPED (data absent): {p}")


def run_cli(study_rel, out):
    """Run `myodyn run STUDY --out OUT` from the repository root; return {name: bytes}."""
    cli = cli_path()
    if cli is None:
        pytest.skip("the myodyn CLI is not built (set MYODYN_CLI or cargo build --release)")
    subprocess.run([str(cli), "run", study_rel, "--out", str(out)], cwd=REPO, check=True, capture_output=True)
    return {str(p.relative_to(out)): p.read_bytes() for p in sorted(Path(out).rglob("*")) if p.is_file()}


@pytest.fixture
def at_repo(monkeypatch):
    """Run the test from the repository root (the examples' paths are given from there)."""
    monkeypatch.chdir(REPO)
    return REPO
