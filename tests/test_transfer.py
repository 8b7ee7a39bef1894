"""Style transfer on real motion capture and on the built-in gaits."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from conftest import clip_path
from rtedit.edit.postprocess import PostOptions
from rtedit.edit.transfer import TransferSpec, interpolate, transfer
from rtedit.io.bvh_reader import read_bvh
from rtedit.io.bvh_writer import write_bvh
from rtedit.motion import facing
from rtedit.motion.checks import leading_rest_pose
from rtedit.motion.kinematics import height, positions
from rtedit.synth import generate

PAIRS = [("cmu/35_01.bvh", "cmu/35_17.bvh"), ("xia/neutral_01_000.bvh", "xia/depressed_13_000.bvh")]


def _captured(m):
    return m[1:] if leading_rest_pose(m) else m


def _check_result(base, result, tmp_path, min_share=0.2):
    out = result.motion
    assert out.n_frames == base.n_frames and out.skeleton is base.skeleton
    path = tmp_path / f"out{len(list(tmp_path.glob('*.bvh')))}.bvh"
    write_bvh(out, path)
    written = read_bvh(path)
    assert written.n_frames == base.n_frames
    b, w = _captured(base), written[base.n_frames - _captured(base).n_frames:]
    np.testing.assert_allclose(w.root_positions[:, [0, 2]], b.root_positions[:, [0, 2]], atol=1e-5)
    dh = np.degrees(np.abs(facing.headings(w) - facing.headings(b)))
    assert dh.max() <= 10.0, f"result turns {dh.max():.1f} degrees away from the base"
    # FK of the written file against the post-processed points (turned back to the file's frame).
    clip = result.model.data_.clips[0]
    post = facing.turn(result.finished.motion, -clip.turned_by, pivot=clip.motion.root_positions[0])
    err = np.linalg.norm(positions(w) - positions(post), axis=-1) / height(base)
    assert err.mean() <= 0.01 and err.max() <= 0.03
    fig = result.figures
    for key, share in fig["moved_share"].items():
        if abs(fig["style"][key] - fig["base"][key]) < 2.0:
            # Base and style agree on this measure (a sneaky run bends its knees as much as the run):
            # the share of a sub-degree difference says nothing; the result must keep the figure.
            assert abs(fig["result"][key] - fig["base"][key]) < 5.0, (key, fig)
            continue
        assert share >= min_share, (key, share, fig)
    return result.figures["moved_share"]


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("pair", PAIRS, ids=["cmu-walk-run", "xia-neutral-depressed"])
def test_transfer_on_real_clips(mocap, pair, seed, tmp_path):
    base, style = (read_bvh(clip_path(mocap, p)) for p in pair)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = transfer(base, style, k=5, seed=seed)
    _check_result(base, result, tmp_path)


@pytest.mark.parametrize("base_name,style_name,style_range", [
    ("cmu/35_01.bvh", "cmu/139_33_first600.bvh", (120, 330)),   # sneaky walk
    ("cmu/139_33_first600.bvh", "cmu/35_01.bvh", None),         # walk-like sneak (tiptoeing)
    ("cmu/35_17.bvh", "cmu/139_33_first600.bvh", (120, 330)),   # sneaky run
    ("cmu/35_17.bvh", "cmu/35_01.bvh", None),                   # jogging
    ("cmu/35_01.bvh", "cmu/09_01.bvh", None),                   # power walk
])
def test_paper_examples_on_real_clips(mocap, tmp_path, base_name, style_name, style_range):
    base, style = read_bvh(clip_path(mocap, base_name)), read_bvh(clip_path(mocap, style_name))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = transfer(base, style, k=5, seed=0, style_frames=style_range)
    out = result.motion
    assert out.n_frames == base.n_frames
    if base_name.startswith("cmu/139"):
        # The base turns round: the result must turn with it, frame by frame.
        dh = np.degrees(np.abs(facing.headings(out) - facing.headings(base)))
        assert dh.max() <= 10.0
        return
    _check_result(base, result, tmp_path, min_share=0.1)


def test_synthetic_walk_and_sneak_both_ways(tmp_path):
    walk, sneak = generate("walk"), generate("sneak")
    sneaky = transfer(walk, sneak, k=5)
    _check_result(walk, sneaky, tmp_path)
    tiptoe = transfer(sneak, walk, k=5)
    _check_result(sneak, tiptoe, tmp_path)


def test_style_timing_and_range(tmp_path):
    walk, sneak = generate("walk"), generate("sneak")
    r = transfer(walk, sneak, k=5, spec=TransferSpec(timing="style"))
    assert r.motion.n_frames == sneak.n_frames
    base = positions(walk)
    for foot_ik in (True, False):  # foot clean-up leaves the frames outside the range alone too
        ranged = transfer(walk, sneak, k=5, spec=TransferSpec(frames=(100, 250), fade=0.1),
                          post=PostOptions(filter=False, foot_ik=foot_ik))
        p = positions(ranged.motion)
        np.testing.assert_allclose(p[:100], base[:100], atol=1e-6 * height(walk))
        np.testing.assert_allclose(p[250:], base[250:], atol=1e-6 * height(walk))
    # Inside the range, the transfer is the whole clip's (clean-up, which looks at whole contacts, off).
    full = transfer(walk, sneak, k=5, post=PostOptions(filter=False, foot_ik=False))
    np.testing.assert_allclose(p[130:220], positions(full.motion)[130:220], atol=1e-6 * height(walk))


def test_amount_is_the_interpolation_continuum():
    walk, sneak = generate("walk"), generate("sneak")
    leans = [transfer(walk, sneak, k=5, spec=TransferSpec(amount=a)).figures["result"]["trunk_lean"]
             for a in (0.0, 0.5, 1.0)]
    assert leans[0] < leans[1] < leans[2]


def test_interpolation_ends_are_exact():
    walk, sneak = generate("walk"), generate("sneak")
    result = transfer(walk, sneak, k=5).motion
    assert interpolate(walk, result, 0.0) is walk
    assert interpolate(walk, result, 1.0) is result
    mid = interpolate(walk, result, 0.5)
    lean = [np.mean(__import__("rtedit.motion.kinematics", fromlist=["trunk_lean"]).trunk_lean(
        walk.skeleton, positions(m))) for m in (walk, mid, result)]
    assert lean[0] < lean[1] < lean[2]


def test_foot_ik_reduces_slide():
    walk, sneak = generate("walk"), generate("sneak")
    r = transfer(walk, sneak, k=5, post=PostOptions(foot_ik=True))
    rep = r.finished.report
    assert rep["foot_slide_after"]["cm_per_s"] < 0.5 * rep["foot_slide_before"]["cm_per_s"]


def test_a_transfer_range_outside_the_clip_is_refused_not_clipped():
    from rtedit.edit.operations import EditError
    walk, sneak = generate("walk"), generate("sneak")
    with pytest.raises(EditError, match=r"frame range 100:9999 is outside the base motion's frames 0:390"):
        transfer(walk, sneak, k=5, spec=TransferSpec(frames=(100, 9999)))
