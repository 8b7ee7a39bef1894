"""Each representation's inverse gives the motion back; the points inverse is measured."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import clip_path
from rtedit.io.bvh_reader import read_bvh
from rtedit.motion import quaternion as quat
from rtedit.motion import representations as reps
from rtedit.motion.kinematics import height, positions, restore_bone_lengths
from rtedit.motion.points_inverse import fk_error, rotations_from_positions
from rtedit.synth import generate


@pytest.mark.parametrize("name", ["points", "quaternions", "euler", "expmap"])
def test_round_trip_of_every_representation(name):
    m = generate("run", cycles=1)
    rep = reps.get(name)
    x = rep.encode(m)
    assert x.shape[0] == m.n_frames and len(rep.labels(m.skeleton)) == x.shape[1]
    back = rep.decode(x, m)
    np.testing.assert_allclose(positions(back), positions(m), atol=1e-9 * height(m))


def test_points_remove_only_the_horizontal_root_path():
    m = generate("walk", cycles=1)
    x = reps.get("points").encode(m).reshape(m.n_frames, -1, 3)
    np.testing.assert_allclose(x[:, 0, [0, 2]], 0.0, atol=1e-12)
    np.testing.assert_allclose(x[:, 0, 1], m.root_positions[:, 1])


def test_quaternions_share_one_sign_reference_when_joined():
    m = generate("walk", cycles=1)
    flipped = m.replace(rotations=-m.rotations)
    a, b = reps.get("quaternions").encode_many([m, flipped])
    np.testing.assert_allclose(a, b, atol=1e-12)  # -q is q: the shared reference makes them equal
    steps = np.abs(np.diff(a, axis=0)).max()
    assert steps < 0.2


def test_euler_representation_is_unwrapped():
    m = generate("walk", cycles=1)
    rot = m.rotations.copy()
    rot[:, 0] = quat.mul(quat.about_axis(np.linspace(0, 6 * np.pi, m.n_frames), np.array([0.0, 1.0, 0.0])), rot[:, 0])
    turning = m.replace(rotations=rot)  # three full turns of the root
    x = reps.get("euler").encode(turning)
    assert np.abs(np.diff(x, axis=0)).max() < 20


def test_unknown_representation_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown representation 'angles'"):
        reps.get("angles")


def _pca_edit(points: np.ndarray, component: int, amount: float) -> np.ndarray:
    n = points.shape[0]
    root = points[:, :1]
    x = (points - root).reshape(n, -1)
    mean = x.mean(0)
    u, s, vt = np.linalg.svd(x - mean, full_matrices=False)
    x = x + amount * np.outer(u[:, component] * s[component], vt[component])
    return x.reshape(points.shape) + root


@pytest.mark.parametrize("name", ["cmu/35_01.bvh", "cmu/139_33_first600.bvh", "xia/neutral_01_000.bvh",
                                  "xia/depressed_13_000.bvh"])
def test_points_inverse_accuracy_on_real_clips(mocap, name):
    m = read_bvh(clip_path(mocap, name))
    h = height(m)
    target = positions(m)
    # Reference rotations from the identity pose: nothing is copied from the answer.
    reference = m.replace(rotations=quat.identity((m.n_frames, m.skeleton.n_joints)))
    err = fk_error(rotations_from_positions(target, reference), target) / h
    assert err.mean() <= 0.01 and err.max() <= 0.03
    # Edited points: a principal component amplified, then bone lengths restored (the 6.9 post-process).
    for component in (0, 1, 2):
        edited = restore_bone_lengths(m.skeleton, _pca_edit(target, component, 0.5))
        err = fk_error(rotations_from_positions(edited, m), edited) / h
        assert err.mean() <= 0.01 and err.max() <= 0.03, (component, err.mean(), err.max())


def test_points_inverse_keeps_reference_twist():
    m = generate("walk", cycles=1)
    target = positions(m)
    arm = m.skeleton.index("LeftForeArm")
    twist = quat.about_axis(np.full(m.n_frames, 0.7), np.array([1.0, 0.0, 0.0]))
    rot = m.rotations.copy()
    rot[:, arm] = quat.mul(rot[:, arm], twist)  # twist about the forearm's own axis (+X)
    reference = m.replace(rotations=rot)
    fitted = rotations_from_positions(target, reference)
    assert float(quat.angle_between(fitted.rotations[:, arm], rot[:, arm]).max()) < 1e-6
