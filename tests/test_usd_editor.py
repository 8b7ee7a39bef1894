"""The editor's Export writes the result as USD (the real editor under Xvfb, ImGui Test Engine)."""

from __future__ import annotations

import importlib.util
import numpy as np
import pytest

from conftest import require

from gui_runner import scenario
from rtedit.io import load
from rtedit.motion.kinematics import height, positions

@pytest.fixture(autouse=True)
def _usd_core():
    require(importlib.util.find_spec("pxr") is not None, 'usd-core is not installed (pip install -e ".[usd]")')


def test_export_from_the_editor_writes_the_result_as_usd(display, workdir, tmp_path):
    r = scenario("usd.export", display, workdir, tmp_path)
    assert r["exists"] and not r["errors"], r
    assert any(m.startswith("exported to") and m.endswith("from_editor.usda") for m in r["messages"])
    usd, npz = load(workdir / "from_editor.usda"), load(workdir / "processed.npz")
    assert usd.n_frames == npz.n_frames and usd.fps == npz.fps
    assert np.abs(positions(usd) - positions(npz)).max() < 1e-6 * height(npz)
