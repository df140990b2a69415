"""The notebook-style example (whirl vs scipy on Fig. 14, a Campbell plot) runs and its own
assertion (agreement to 1e-6 of the amplitude) holds; skipped where scipy or matplotlib is not
installed (CI installs neither)."""

import pathlib
import subprocess
import sys

import pytest

from conftest import ROOT


def test_fig14_vs_scipy(tmp_path):
    pytest.importorskip("scipy", reason="the example compares with scipy")
    pytest.importorskip("matplotlib", reason="the example plots with matplotlib")
    script = ROOT / "python" / "examples" / "fig14_vs_scipy.py"
    p = subprocess.run([sys.executable, str(script), "--out", str(tmp_path)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "largest difference / amplitude" in p.stdout
    assert (tmp_path / "fig14_vs_scipy.png").stat().st_size > 10000
    assert (tmp_path / "campbell.png").stat().st_size > 10000
