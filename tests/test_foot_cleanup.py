"""Feet that stay put by default: on real pairs of clips, the default transfer's feet slide no more
than the base's allows, never go under the ground, and the knees turn no faster than the base's."""

from __future__ import annotations

import dataclasses
import json
import re

import numpy as np
import pytest

from conftest import clip_path
from rtedit import pipeline
from rtedit.cli import main
from rtedit.edit.foot_cleanup import _rate_limited
from rtedit.edit.settings import Preparation, Settings
from rtedit.edit.transfer import TransferSpec
from rtedit.motion.contacts import foot_quality
from rtedit.motion.kinematics import positions

PAIRS = {
    "xia-neutral-depressed": ("xia/neutral_01_000.bvh", "xia/depressed_13_000.bvh", None, 1),
    "xia-neutral-strutting": ("xia/neutral_01_000.bvh", "xia/strutting_01_000.bvh", None, 1),
    "cmu-walk-run": ("cmu/35_01.bvh", "cmu/35_17.bvh", None, 1),
    "cmu-walk-sneak": ("cmu/35_01.bvh", "cmu/139_33_first600.bvh", (120, 330), 1),
    "cmu-walk-xia-depressed": ("cmu/35_01.bvh", "xia/depressed_13_000.bvh", None, 1),
    "bandai-run-tiled-walk-old": ("bandai/dataset-1_run_normal_001.bvh", "bandai/dataset-1_walk_old_001.bvh", None, 4),
    "bandai-walk-tired": ("bandai/dataset-1_walk_normal_001.bvh", "bandai/dataset-1_walk_tired_001.bvh", None, 1),
}


def _quality(mocap, pair, foot_ik: bool) -> dict:
    base, style, frames, loops = PAIRS[pair]
    settings = Settings(prepare=Preparation(frames=(None, frames), loops=(loops, 1)), transfer=TransferSpec())
    if not foot_ik:
        settings = dataclasses.replace(settings, post=dataclasses.replace(settings.post, foot_ik=False))
    out = pipeline.run([str(clip_path(mocap, base)), str(clip_path(mocap, style))], settings)
    prepared = out.transfer.model.data_.clips[0].motion
    return foot_quality(prepared.skeleton, positions(prepared), out.transfer.finished.points, prepared.fps)


@pytest.mark.parametrize("pair", list(PAIRS))
def test_default_transfer_keeps_the_feet_and_knees_of_the_base(mocap, pair):
    q = _quality(mocap, pair, foot_ik=True)
    assert q["slide"] <= q["slide_limit"], q
    assert q["lowest"] >= -1e-9 * max(1.0, abs(q["slide_limit"])), q
    assert q["knee_speed"] <= q["knee_speed_limit"], q
    assert q["ok"]


@pytest.mark.parametrize("pair", ["xia-neutral-depressed", "cmu-walk-run", "bandai-walk-tired"])
def test_without_clean_up_the_same_pairs_fail(mocap, pair):
    """The baseline: the feet slide or sink (what the clean-up is for)."""
    q = _quality(mocap, pair, foot_ik=False)
    assert q["slide"] > q["slide_limit"] and q["lowest"] < 0, q


def test_rate_limit_by_hand():
    x = np.r_[np.zeros(10), np.full(10, 5.0)]  # a step of 5 in one frame
    y = _rate_limited(x, 1.0)
    assert np.abs(np.diff(y)).max() <= 1.0 + 1e-9
    np.testing.assert_array_equal(y[:3], 0.0)  # far from the step nothing moves
    np.testing.assert_array_equal(y[-3:], 5.0)
    smooth = np.linspace(0, 3, 20)
    np.testing.assert_array_equal(_rate_limited(smooth, 1.0), smooth)


def test_the_command_line_reports_slide_before_and_after(mocap, tmp_path, capsys):
    base, style = (str(clip_path(mocap, p)) for p in ("cmu/35_01.bvh", "cmu/35_17.bvh"))
    assert main(["transfer", base, style, "-o", str(tmp_path / "a.bvh")]) == 0
    text = capsys.readouterr().out
    line = next(li for li in text.splitlines() if "foot slide" in li)
    before, after = (float(v) for v in re.search(r"slide ([\d.]+) cm/s before clean-up, ([\d.]+) after", line).groups())
    assert after < before / 2, line  # two measurements, not one printed twice
    assert main(["transfer", base, style, "-o", str(tmp_path / "b.bvh"), "--no-foot-ik", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["foot_clean_up"] is False and report["feet"]["lowest"] < 0
    assert report["foot_slide_after"]["cm_per_s"] == pytest.approx(report["foot_slide_before"]["cm_per_s"])


def test_frames_an_edit_leaves_alone_come_out_unchanged(mocap, tmp_path):
    """Default post-processing (filter, bone lengths, foot clean-up) on a ranged edit of Bandai's walk (straight
    legs, six channels per joint) and a transfer at lambda 0. Before: frames 4 to 189 moved by up to 0.5 cm
    (the legs' reach was capped short of the base's own straight legs) and the filter smoothed the base."""
    from rtedit.io import load
    from rtedit.motion.kinematics import height
    walk = str(clip_path(mocap, "bandai/dataset-1_walk_normal_001.bvh"))
    assert main(["edit", walk, "--range", "50:120", "--scale", "1:0", "-o", str(tmp_path / "e.bvh")]) == 0
    base, edited = load(walk), load(tmp_path / "e.bvh")
    h = height(base)
    moved = np.abs(positions(edited) - positions(base)).max(axis=(1, 2))
    # The low-pass filter's reach on the edit's own change: under 0.1 mm a few frames past the fades.
    assert moved[:35].max() < 1e-4 * h and moved[135:].max() < 1e-4 * h, np.flatnonzero(moved > 1e-4 * h)
    assert moved[60:110].max() > 0.01 * h  # the edit itself
    assert main(["edit", walk, "--range", "50:120", "--scale", "1:0", "--no-filter", "-o", str(tmp_path / "n.bvh")]) == 0
    moved = np.abs(positions(load(tmp_path / "n.bvh")) - positions(base)).max(axis=(1, 2))
    assert moved[:44].max() < 1e-6 * h and moved[126:].max() < 1e-6 * h  # outside the range and its 0.2 s fades
    run = str(clip_path(mocap, "cmu/35_17.bvh"))
    cmu = str(clip_path(mocap, "cmu/35_01.bvh"))
    assert main(["transfer", cmu, run, "--amount", "0", "-o", str(tmp_path / "a0.bvh")]) == 0
    np.testing.assert_allclose(positions(load(tmp_path / "a0.bvh")), positions(load(cmu)), atol=1e-9 * h)
