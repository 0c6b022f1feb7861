"""The notebook-style example runs and saves its PNG."""

import subprocess
import sys

import pytest

from conftest import DATA, REPO, need


def test_example_plots_png(tmp_path):
    pytest.importorskip("matplotlib")
    need(DATA / "winter-gait" / "walk.trc")
    png = tmp_path / "w.png"
    subprocess.run([sys.executable, str(REPO / "python" / "examples" / "winter_moments.py"), "--out", str(png)],
                   cwd=tmp_path, check=True, capture_output=True)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
