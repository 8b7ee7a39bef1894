"""The built-in gaits pass what a viewer would notice."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from rtedit.decompose import MotionICA
from rtedit.decompose.prepare import join
from rtedit.motion import quaternion as quat
from rtedit.motion.kinematics import bone_lengths, height, knee_flexion, positions, trunk_lean
from rtedit.synth import generate
from rtedit.synth.figures import gait_figures

STYLES = ["walk", "run", "sneak"]


@pytest.fixture(scope="module", params=STYLES)
def gait(request):
    m = generate(request.param)
    return request.param, m, positions(m)


def _stance(p, sk, side):
    a = sk.index(f"{side}Foot")
    return p[:, a, 1] < p[:, a, 1].min() + 1e-6


def test_stance_foot_does_not_slide(gait):
    style, m, p = gait
    root_speed = np.linalg.norm(np.diff(p[:, 0, [0, 2]], axis=0), axis=1) * m.fps
    for side in ("Left", "Right"):
        a = m.skeleton.index(f"{side}Foot")
        speed = np.linalg.norm(np.diff(p[:, a, [0, 2]], axis=0), axis=1) * m.fps
        on = _stance(p, m.skeleton, side)[:-1] & _stance(p, m.skeleton, side)[1:]
        assert on.sum() > 0.2 * m.n_frames
        assert speed[on].max() < 0.05 * root_speed.mean(), (style, side)


def test_no_foot_below_ground(gait):
    _, m, p = gait
    feet = [m.skeleton.index(n) for n in m.skeleton.names if "Foot" in n or "Toe" in n]
    assert p[:, feet, 1].min() > -1e-6 * height(m)


def test_loop_seam_is_continuous(gait):
    _, m, p = gait
    rel = p - p[:, :1] * np.array([1, 0, 1])
    step = np.abs(np.diff(rel, axis=0)).max()
    again = generate(gait[0], cycles=4)  # one more cycle: frame n continues frame n-1
    p2 = positions(again)
    rel2 = p2 - p2[:, :1] * np.array([1, 0, 1])
    np.testing.assert_allclose(rel2[m.n_frames], rel[0], atol=1e-9)
    assert np.abs(rel[0] - rel[-1]).max() <= 1.5 * step


def test_bone_lengths_constant_and_rotations_smooth(gait):
    _, m, p = gait
    assert np.ptp(bone_lengths(m.skeleton, p), axis=0).max() < 1e-9
    assert np.degrees(quat.angle_between(m.rotations[1:], m.rotations[:-1])).max() < 30


def test_sneak_leans_and_crouches_more_than_walk():
    figs = {s: positions(generate(s)) for s in ("walk", "sneak")}
    sk = generate("walk", cycles=1).skeleton
    lean = {s: trunk_lean(sk, p).mean() for s, p in figs.items()}
    knee = {s: knee_flexion(sk, p).mean() for s, p in figs.items()}
    assert lean["sneak"] >= lean["walk"] + 15
    assert knee["sneak"] >= knee["walk"] + 15


def test_run_has_flight_and_walk_does_not():
    assert gait_figures(generate("run"))["flight_share"] > 0.05
    assert gait_figures(generate("walk"))["flight_share"] == 0.0


def test_deterministic_for_a_seed():
    a, b, c = generate("walk", seed=3), generate("walk", seed=3), generate("walk", seed=4)
    np.testing.assert_array_equal(a.rotations, b.rotations)
    assert a.n_frames != c.n_frames or not np.allclose(a.rotations, c.rotations)


@pytest.mark.parametrize("order", [("walk", "sneak"), ("sneak", "walk")])
def test_demo_decomposition_converges_without_a_retry(order):
    # As ``rtedit demo`` builds it (cli.app_commands.demo_session, the Session's settings): three cycles
    # of seed 0 joined, five components of the points, FastICA seed 0, its default tol 1e-4 and 200 iterations.
    fd = join([generate(style, cycles=3, seed=0) for style in order], representation="points", names=order)
    model = MotionICA(5, representation="points", random_state=0)
    assert (model.tol, model.max_iter) == (1e-4, 200)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model.fit(fd)
    assert model.converged_ and model.retries_ == [] and model.n_iter_ < 200
