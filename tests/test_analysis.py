"""The paper's 4.3 metrics by hand, and the 4.2 representation comparison."""

from __future__ import annotations

import warnings

import numpy as np

from conftest import clip_path
from rtedit.analysis.metrics import (component_table, d_emotion, d_region, region_influence, regions_of,
                                     representation_table, subset_reconstruction)
from rtedit.decompose.style_scores import auto_components, style_scores
from rtedit.decompose import MotionICA, join
from rtedit.io.bvh_reader import read_bvh
from rtedit.synth import generate


def test_d_region_by_hand():
    a = np.zeros((2, 3, 3))
    b = np.zeros((2, 3, 3))
    b[0, 0] = [3, 4, 0]   # distance 5 at frame 0, point 0
    b[1, 2] = [0, 0, 1]   # distance 1 at frame 1, point 2 (outside the region)
    assert d_region(a, b, np.array([0, 1])) == np.sqrt((25 + 0 + 0 + 0) / 4)


def test_style_score_by_hand():
    u = np.zeros((8, 2))
    u[:4, 0], u[4:, 0] = [0, 1, 0, 1], [2, 3, 2, 3]  # means 0.5 and 2.5, std 0.5 in both
    u[:, 1] = [0, 1, 0, 1, 0, 1, 0, 1]
    s = style_scores(u, [(0, 4), (4, 8)])
    np.testing.assert_allclose(s, [4.0, 0.0], atol=1e-9)
    assert auto_components(np.array([1.0, 0.7, 0.5])) == (0, 1)


def test_region_influence_and_emotion_on_gaits():
    model = MotionICA(4).fit(join([generate("walk"), generate("sneak")]))
    regions = regions_of(model.data_)
    assert set(regions) == {"legs", "arms", "spine and head"}
    assert len(regions["legs"]) == 10 and len(regions["spine and head"]) == 6
    infl = region_influence(model, regions["legs"])
    # With E empty, component i's influence is d(x_{i}, x_all) - d(mean, x_all): by hand for one.
    x_all = model.reconstruction().reshape(model.data_.n_frames, -1, 3)
    xi = subset_reconstruction(model, [2]).reshape(x_all.shape)
    x0 = np.broadcast_to(model.mean_, model.data_.x.shape).reshape(x_all.shape)
    assert np.isclose(infl[2], d_region(xi, x_all, regions["legs"]) - d_region(x0, x_all, regions["legs"]))
    same = d_emotion(model, [(0, 0)])
    np.testing.assert_allclose(same, 0.0, atol=1e-12)
    rows = component_table(model)
    assert len(rows) == 4 and any(r["style"] for r in rows)


def test_euler_is_the_worst_representation(mocap):
    clips = [read_bvh(clip_path(mocap, "cmu/35_01.bvh")), read_bvh(clip_path(mocap, "cmu/35_17.bvh"))]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rows = {r["representation"]: r for r in representation_table(clips, k=5)}
    assert rows["points"]["bone_length_drift"] > 0 and rows["quaternions"]["bone_length_drift"] < 1e-9
    assert rows["euler"]["reconstruction_error"] == max(r["reconstruction_error"] for r in rows.values())
