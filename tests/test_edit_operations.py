"""Every editing operation against a hand-computed expectation."""

from __future__ import annotations

import json

import numpy as np
import pytest

from rtedit.decompose import MotionICA, join
from rtedit.decompose.model_file import load_model, save_model
from rtedit.edit import CopyAdd, EditError, EditStack, Merge, Replace, Scale, Translate, window
from rtedit.edit.operations import from_dict
from rtedit.synth import generate


@pytest.fixture(scope="module")
def model():
    return MotionICA(4).fit(join([generate("walk"), generate("sneak")]))


def test_window_by_hand():
    w = window(10, (2, 8), 2)
    up = [0.5 - 0.5 * np.cos(np.pi * 1 / 3), 0.5 - 0.5 * np.cos(np.pi * 2 / 3)]
    np.testing.assert_allclose(w, [0, 0, up[0], up[1], 1, 1, up[1], up[0], 0, 0])
    np.testing.assert_allclose(window(10, (0, 4), 2), [1, 1, 0.75, 0.25, 0, 0, 0, 0, 0, 0])
    np.testing.assert_array_equal(window(5, None, 3), np.ones(5))
    with pytest.raises(EditError):
        window(5, (3, 9), 1)


def test_empty_stack_returns_the_input_exactly(model):
    r = EditStack().replay(model)
    assert np.array_equal(r.x, model.data_.x)


def test_scale_and_zero(model):
    u, m, x = model.sources_, model.mixing_, model.data_.x
    r = EditStack([Scale(2, 0.0)]).replay(model)
    np.testing.assert_allclose(r.x, x - np.outer(u[:, 2], m[:, 2]), atol=1e-12)
    r = EditStack([Scale(1, 2.5, (10, 50), fade=0.0)]).replay(model)
    expect = x.copy()
    expect[10:50] += 1.5 * np.outer(u[10:50, 1], m[:, 1])
    np.testing.assert_allclose(r.x, expect, atol=1e-12)
    pure = EditStack([Scale(1, 2.5)]).replay(model, pure=True)
    u2 = u.copy()
    u2[:, 1] *= 2.5
    np.testing.assert_allclose(pure.x, u2 @ m.T + model.mean_, atol=1e-12)


def test_translate_with_fade(model):
    fps = model.data_.fps
    r = EditStack([Translate(0, 1.5, (100, 200), fade=5 / fps)]).replay(model)
    w = window(model.data_.n_frames, (100, 200), 5)
    np.testing.assert_allclose(r.sources[:, 0], model.sources_[:, 0] + 1.5 * w, atol=1e-12)
    assert r.sources[99, 0] == model.sources_[99, 0] and r.sources[100, 0] != model.sources_[100, 0] + 1.5


def test_replace_frames(model):
    u = model.sources_
    r = EditStack([Replace(3, (20, 30), 200, fade=0.0)]).replay(model)
    np.testing.assert_array_equal(r.sources[200:210, 3], u[20:30, 3])
    np.testing.assert_array_equal(r.sources[:200, 3], u[:200, 3])
    np.testing.assert_array_equal(r.sources[:, :3], u[:, :3])
    single = EditStack([Replace(3, (5, 6), 7, fade=0.0)]).replay(model)
    assert single.sources[7, 3] == u[5, 3]


def test_merge_keeps_motion_and_renumbers(model):
    x = model.data_.x
    r = EditStack([Merge((1, 2))]).replay(model)
    np.testing.assert_allclose(r.x, x, atol=1e-12)
    assert r.groups.members == (((0, 1.0),), ((1, 1.0), (2, 1.0)), ((3, 1.0),))
    # Shown component 2 (index 1) is now the merged one; scaling it scales both members.
    r = EditStack([Merge((1, 2), (2.0, 0.5)), Scale(1, 0.0), Scale(2, 3.0)]).replay(model)
    np.testing.assert_allclose(r.sources[:, 1:3], 0.0)
    np.testing.assert_allclose(r.sources[:, 3], 3.0 * model.sources_[:, 3])


def test_copy_add_from_another_model(model, tmp_path):
    other = MotionICA(3).fit(join([generate("run")]))
    path = tmp_path / "other.npz"
    save_model(other, path)
    r = EditStack([CopyAdd(str(path), 1, gain=0.5)]).replay(model, load_model=load_model)
    n = model.data_.n_frames
    v = np.interp(np.linspace(0, other.sources_.shape[0] - 1, n), np.arange(other.sources_.shape[0]),
                  other.sources_[:, 1])
    np.testing.assert_allclose(r.x, model.data_.x + 0.5 * np.outer(v, other.mixing_[:, 1]), atol=1e-12)


def test_records_round_trip_through_json(model):
    stack = EditStack([Scale(1, 2.0, (3, 40)), Translate(0, -1.0), Replace(2, (1, 9), 30), Merge((0, 3), (1.0, 2.0))])
    again = EditStack.from_list(json.loads(json.dumps(stack.to_list())))
    np.testing.assert_array_equal(again.replay(model).x, stack.replay(model).x)
    with pytest.raises(EditError, match="unknown edit operation"):
        from_dict({"op": "twirl"})
    with pytest.raises(EditError, match="does not exist"):
        EditStack([Scale(9, 1.0)]).replay(model)


@pytest.mark.parametrize("record,message", [
    ({"op": "scale", "component": 1, "factor": float("nan")}, "factor must be a finite number"),
    ({"op": "scale", "component": 1, "factor": 1e308}, "factor must be a finite number from -1000 to 1000"),
    ({"op": "translate", "component": -1, "amount": 1.0}, "component must be a whole number >= 0"),
    ({"op": "translate", "component": 0, "amount": 1.0, "fade": float("inf")}, "fade must be 0 to 3600"),
    ({"op": "scale", "component": 0, "factor": 2.0, "frames": [9, 3]}, r"frames must be \[start, stop\]"),
    ({"op": "replace", "component": 0, "source": [0, 10], "target": -5}, "target must be a whole number"),
    ({"op": "merge", "components": [0, 1], "weights": [1.0, float("inf")]}, "weights must be finite"),
    ({"op": "copy_add", "model": "m.npz", "component": 0, "gain": float("-inf")}, "gain must be a finite"),
])
def test_records_refuse_bad_values_by_name(record, message):
    """A project file's records are checked when read, before anything is computed."""
    with pytest.raises(EditError, match=message):
        from_dict(record)


def test_replace_past_the_end_is_refused_not_cut_short(model):
    n = model.sources_.shape[0]
    with pytest.raises(EditError, match=rf"replace copies 60 frames \(0:60\) to frame {n - 20}: past the end"):
        EditStack([Replace(1, (0, 60), n - 20)]).replay(model)
    EditStack([Replace(1, (0, 60), n - 60)]).replay(model)


def test_more_components_than_the_data_hold_is_a_clear_error():
    from rtedit.decompose import MotionICA
    from rtedit.errors import RteditError
    x = np.random.default_rng(0).normal(size=(200, 3)) @ np.random.default_rng(1).normal(size=(3, 8))
    with pytest.raises(RteditError, match="5 components asked for, but the data hold only 3 independent"):
        MotionICA(5).fit(x)
