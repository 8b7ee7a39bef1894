"""Every edit operation and a transfer on rigs rtedit was not built with: the Bandai-Namco game rig
(its walk, and its 24-frame run cycle tiled) and a CMU clip renamed to 3ds Max names."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from conftest import clip_path
from test_roles import max_names
from rtedit import pipeline
from rtedit.decompose.model_file import save_model
from rtedit.edit import CopyAdd, Merge, Replace, Scale, Translate
from rtedit.edit.postprocess import PostOptions
from rtedit.edit.settings import Preparation, Settings
from rtedit.edit.transfer import TransferSpec
from rtedit.io import load
from rtedit.motion.kinematics import body_path, height, positions

RIGS = {
    "bandai-walk": ("bandai/dataset-1_walk_normal_001.bvh", "bandai/dataset-1_walk_old_001.bvh", 1),
    "bandai-run-tiled": ("bandai/dataset-1_run_normal_001.bvh", "bandai/dataset-1_walk_old_001.bvh", 4),
    "cmu-3ds-max": ("cmu/35_01.bvh", "cmu/35_17.bvh", 1),
}
OPERATIONS = {
    "scale": Scale(1, 2.0),
    "zero": Scale(0, 0.0),
    "translate": Translate(2, 1.5, frames=(10, 60)),
    "replace": Replace(1, (0, 20), 40),
    "merge": Merge((0, 1)),
    "copy": None,  # CopyAdd from the style clip's model, made in the fixture
}


@pytest.fixture(scope="module", params=list(RIGS))
def rig(request, mocap, tmp_path_factory):
    base, style, loops = RIGS[request.param]
    tmp = tmp_path_factory.mktemp(request.param)
    paths = [clip_path(mocap, base), clip_path(mocap, style)]
    if request.param == "cmu-3ds-max":
        paths = [max_names(p, tmp / p.name) for p in paths]
    settings = Settings(prepare=Preparation(loops=(loops,)), post=PostOptions(filter=False, foot_ik=False))
    style_model = pipeline.run([str(paths[1])], Settings()).model
    save_model(style_model, tmp / "style.npz")
    return {"paths": [str(p) for p in paths], "settings": settings, "copy": CopyAdd(str(tmp / "style.npz"), 0),
            "identity": pipeline.run([str(paths[0])], settings, [Scale(0, 1.0)]).result}


def _check(result, base, h):
    assert result.n_frames == base.n_frames and result.skeleton.names == base.skeleton.names
    np.testing.assert_array_equal(result.skeleton.offsets, base.skeleton.offsets)
    assert np.isfinite(result.rotations).all() and np.isfinite(result.translations).all()
    p = positions(result)
    assert p[:, :, 1].min() > -0.02 * h  # no foot under the ground
    np.testing.assert_allclose(body_path(result)[:, [0, 2]], body_path(base)[:, [0, 2]], atol=0.05 * h)


def test_the_identity_edit_gives_the_base_back(rig):
    base = rig["identity"]
    original = pipeline.load_inputs(rig["paths"][:1])[0]
    loops = rig["settings"].prepare.loops[0]
    if loops > 1:
        from rtedit.motion.loops import tile
        original = tile(original, loops)
    h = height(original)
    assert base.n_frames == original.n_frames
    np.testing.assert_allclose(positions(base), positions(original), atol=1e-6 * h)


@pytest.mark.parametrize("name", list(OPERATIONS))
def test_every_edit_operation(rig, name):
    record = OPERATIONS[name] or rig["copy"]
    base = rig["identity"]
    h = height(base)
    settings = dataclasses.replace(rig["settings"], post=PostOptions(filter=False, foot_ik=True))
    result = pipeline.run(rig["paths"][:1], settings, [record]).result
    _check(result, base, h)
    if name == "merge":
        base = pipeline.run(rig["paths"][:1], settings, [Scale(0, 1.0)]).result
    moved = np.linalg.norm(positions(result) - positions(base), axis=-1).max() / h
    if name == "merge":
        assert moved < 1e-6  # one component holding two: the same motion, one fewer slider
    else:
        assert moved > 1e-3, f"{name} did not change the motion"


def test_transfer(rig):
    settings = dataclasses.replace(rig["settings"], transfer=TransferSpec(), post=PostOptions(foot_ik=True))
    out = pipeline.run(rig["paths"], settings)
    base = rig["identity"]
    _check(out.result, base, height(base))
    assert out.transfer.components and np.isfinite(out.figures()["result"]["knee_flexion"])
