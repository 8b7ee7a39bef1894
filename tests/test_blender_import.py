"""Blender's own BVH importer reads what rtedit writes (the bpy package, in its own venv).

Blender converts BVH's Y-up to its Z-up with ``axis_forward='-Z', axis_up='Y'``:
a BVH point ``(x, y, z)`` lands at Blender ``(x, -z, y)``.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO, clip_path, require
from rtedit.io.bvh_reader import read_bvh
from rtedit.io.bvh_writer import write_bvh
from rtedit.motion.kinematics import height, positions
from rtedit.synth import generate

BLENDER_PYTHON = Path(os.environ.get("RTEDIT_BLENDER_PYTHON", REPO / ".venv-blender" / "bin" / "python"))
SCRIPT = Path(__file__).parent / "blender_bone_heads.py"


def _blender_heads(bvh: Path, tmp_path: Path) -> list[dict]:
    require(BLENDER_PYTHON.exists(), f"Blender's Python not found at {BLENDER_PYTHON} "
            "(python -m venv .venv-blender && .venv-blender/bin/pip install bpy==5.0.1)")
    out = tmp_path / "heads.json"
    r = subprocess.run([str(BLENDER_PYTHON), str(SCRIPT), str(bvh), str(out)], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(out.read_text())["frames"]


def _compare(motion, frames):
    sk = motion.skeleton
    p = positions(motion)
    blender = np.array([[(x, -z, y) for x, y, z in [p[f, j] for j in sk.body_joints]] for f in range(motion.n_frames)])
    heads = np.array([[fr[sk.names[j]] for j in sk.body_joints] for fr in frames])
    assert heads.shape == blender.shape
    return np.abs(heads - blender).max() / height(motion)


@pytest.fixture(scope="module")
def module_tmp(tmp_path_factory):
    return tmp_path_factory.mktemp("blender")


def test_blender_reads_an_edited_synthetic_motion(module_tmp):
    m = generate("sneak", cycles=1)
    path = module_tmp / "sneak.bvh"
    write_bvh(m[:60], path)
    assert _compare(read_bvh(path), _blender_heads(path, module_tmp)) < 1e-4


def test_blender_reads_a_rewritten_cmu_clip(mocap, module_tmp):
    m = read_bvh(clip_path(mocap, "cmu/35_01.bvh"))[1:80]
    path = module_tmp / "cmu.bvh"
    write_bvh(m, path)
    assert _compare(read_bvh(path), _blender_heads(path, module_tmp)) < 1e-4
