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
    """Blender's bone heads per frame for one file."""
    return _blender_clips([bvh], tmp_path)[str(bvh)]


def _blender_clips(paths: list[Path], tmp_path: Path) -> dict[str, list[dict]]:
    """Blender's bone heads per frame for several files, read by one Blender process."""
    require(BLENDER_PYTHON.exists(), f"Blender's Python not found at {BLENDER_PYTHON} "
            "(python -m venv .venv-blender && .venv-blender/bin/pip install bpy==5.0.1)")
    out = tmp_path / "heads.json"
    r = subprocess.run([str(BLENDER_PYTHON), str(SCRIPT), str(out), *map(str, paths)], capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(out.read_text())["clips"]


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


# The figures for the Bandai-Namco clips (trunk lean, knee flexion; degrees, mean over frames).
BANDAI_FIGURES = {"walk_normal": (2.7, 31.0), "walk_old": (17.5, 38.6), "run_normal": (7.5, 40.9),
                  "run_old": (26.5, 53.6)}


def _figures_from_heads(frames: list[dict]) -> tuple[float, float]:
    """Trunk lean and knee flexion from Blender's bone heads (Z up), independently of rtedit."""
    def at(name):
        return np.array([fr[name] for fr in frames])

    trunk = at("Head") - at("Hips")
    lean = np.degrees(np.arccos(trunk[:, 2] / np.linalg.norm(trunk, axis=1)))
    knees = []
    for s in "LR":
        u, v = at(f"UpperLeg_{s}") - at(f"LowerLeg_{s}"), at(f"Foot_{s}") - at(f"LowerLeg_{s}")
        cos = np.sum(u * v, 1) / np.linalg.norm(u, axis=1) / np.linalg.norm(v, axis=1)
        knees.append(180.0 - np.degrees(np.arccos(cos)))
    return float(lean.mean()), float(np.mean(knees))


def test_blender_reads_bandai_clips_and_rtedit_results_on_them(mocap, module_tmp):
    """Blender's FK equals rtedit's on the game rig, its originals and what transfer and edit write there;
    lean and knee measured on Blender's bones agree with rtedit's and the dataset's figures."""
    from rtedit.cli import main
    from rtedit.motion.kinematics import knee_flexion, trunk_lean
    originals = {s: clip_path(mocap, f"bandai/dataset-1_{s}_001.bvh") for s in BANDAI_FIGURES}
    written = {"transfer": module_tmp / "run_old_style.bvh", "edit": module_tmp / "walk_edited.bvh"}
    assert main(["transfer", str(originals["run_normal"]), str(originals["walk_old"]), "--loop", "4",
                 "-o", str(written["transfer"])]) == 0
    assert main(["edit", str(originals["walk_normal"]), "--scale", "1:2", "--zero", "3",
                 "-o", str(written["edit"])]) == 0
    paths = [*originals.values(), *written.values()]
    clips = _blender_clips(paths, module_tmp)
    for path in paths:
        motion = read_bvh(path)
        assert _compare(motion, clips[str(path)]) < 1e-4, path
    for style, (lean, knee) in BANDAI_FIGURES.items():
        motion = read_bvh(originals[style])
        p = positions(motion)
        ours = trunk_lean(motion.skeleton, p).mean(), knee_flexion(motion.skeleton, p).mean()
        blender = _figures_from_heads(clips[str(originals[style])])
        assert ours == pytest.approx(blender, abs=0.01), style
        assert blender == pytest.approx((lean, knee), abs=1.0), style
    assert read_bvh(written["transfer"]).n_frames == 4 * 23 + 1  # four cycles of the 24-frame loop
