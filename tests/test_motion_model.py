"""The Motion data model: immutability, slicing, resampling, joining."""

from __future__ import annotations

import numpy as np
import pytest

from rtedit.errors import MotionError
from rtedit.motion import quaternion as quat
from rtedit.motion.kinematics import positions
from rtedit.motion.motion import Motion, concatenate
from rtedit.motion.skeleton import Skeleton
from rtedit.synth import generate


def test_arrays_are_read_only_and_copied():
    m = generate("walk", cycles=1)
    with pytest.raises(ValueError):
        m.rotations[0, 0, 0] = 2.0
    src = np.array(m.rotations)
    m2 = m.replace(rotations=src)
    src[0, 0] = [0, 1, 0, 0]
    assert not np.allclose(m2.rotations[0, 0], [0, 1, 0, 0])


def test_parents_must_come_first():
    with pytest.raises(MotionError, match="before its parent"):
        Skeleton(("a", "b", "c"), np.array([-1, 2, 0]), np.zeros((3, 3)), ((), (), ()))


def test_slicing_is_half_open():
    m = generate("walk", cycles=1)
    s = m[10:20]
    assert s.n_frames == 10
    np.testing.assert_array_equal(s.rotations, m.rotations[10:20])
    with pytest.raises(MotionError, match="empty"):
        m.frames(20, 20)


def test_resample_keeps_duration_and_hits_known_frames():
    m = generate("walk", cycles=1, fps=120)
    r = m.resample(30)
    assert r.fps == 30 and abs(r.duration - round(m.duration * 30) / 30) < 1e-12
    # Every 4th frame of 120 fps lies exactly on a 30 fps frame.
    np.testing.assert_allclose(positions(r), positions(m)[::4][: r.n_frames], atol=1e-9)
    half = m.resample(240)
    mid = quat.slerp(m.rotations[0], m.rotations[1], np.full(m.skeleton.n_joints, 0.5))
    assert float(quat.angle_between(half.rotations[1], mid).max()) < 1e-9


def test_concatenate_checks_topology_and_rate():
    a = generate("walk", cycles=1)
    b = generate("sneak", cycles=1)
    joined = concatenate([a, b])
    assert joined.n_frames == a.n_frames + b.n_frames
    other = Skeleton(a.skeleton.names[:-1] + ("Extra",), a.skeleton.parents, a.skeleton.offsets,
                     a.skeleton.channels, a.skeleton.end_sites)
    c = Motion(other, b.rotations, b.translations, b.fps)
    with pytest.raises(MotionError, match="'Extra'"):
        concatenate([a, c])
    with pytest.raises(MotionError, match="resample first"):
        concatenate([a, b.resample(60)])
