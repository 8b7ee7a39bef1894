"""Write -> read round trips that go through rotations, not through copied text."""

from __future__ import annotations

import numpy as np
import pytest

from rtedit.io.bvh_reader import parse_bvh, read_bvh
from rtedit.motion.channels import motion_from_channels
from rtedit.io.bvh_writer import format_bvh, write_bvh
from rtedit.motion import quaternion as quat
from rtedit.motion.motion import Motion
from rtedit.motion.skeleton import Skeleton
from rtedit.synth import generate

ORDERS = ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"]


def _random_motion(seed: int) -> Motion:
    rng = np.random.default_rng(seed)
    n_joints = 7
    chans = [("Xposition", "Yposition", "Zposition") + tuple(f"{a}rotation" for a in ORDERS[0])]
    for j in range(1, n_joints):
        order = ORDERS[j % 6]
        rot = tuple(f"{a}rotation" for a in order)
        chans.append((("Xposition", "Yposition", "Zposition") + rot) if j == 3 else rot)
    sk = Skeleton(tuple(f"J{j}" for j in range(n_joints)), np.array([-1, 0, 1, 2, 0, 4, 5]),
                  rng.normal(size=(n_joints, 3)), tuple(chans))
    q = quat.normalize(rng.normal(size=(40, n_joints, 4)))
    t = np.broadcast_to(sk.offsets, (40, n_joints, 3)).copy()
    t[:, 0] = rng.normal(size=(40, 3)) * 10
    t[:, 3] = rng.normal(size=(40, 3))
    return Motion(sk, q, t, 30.0)


def _rotation_error(a: Motion, b: Motion) -> float:
    return float(quat.angle_between(a.rotations, b.rotations).max())


@pytest.mark.parametrize("seed", range(4))
def test_random_rotations_survive_a_round_trip(seed, tmp_path):
    m = _random_motion(seed)
    path = tmp_path / "r.bvh"
    write_bvh(m, path)
    back = read_bvh(path)
    # %.6f degrees quantises each angle by at most 5e-7 deg: under 3e-8 rad for three axes.
    assert _rotation_error(m, back) < 3e-8
    np.testing.assert_allclose(back.translations, m.translations, atol=1e-6)
    # Rotations that a BVH can hold come back to 1e-9 rad.
    path2 = tmp_path / "r2.bvh"
    write_bvh(back, path2)
    again = read_bvh(path2)
    assert _rotation_error(back, again) < 1e-9
    np.testing.assert_allclose(again.translations, back.translations, atol=1e-6)


def test_writer_format(tmp_path):
    m = generate("walk", cycles=1)
    path = tmp_path / "w.bvh"
    write_bvh(m, path, frame_time=".0083333")
    raw = path.read_bytes()
    assert b"\r" not in raw
    text = raw.decode()
    assert "\tJOINT LeftUpLeg\n" in text or "\t\tJOINT LeftUpLeg\n" in text
    assert "Frame Time: .0083333\n" in text
    first = text.split("Frame Time: .0083333\n")[1].split("\n")[0].split(" ")
    assert len(first) == 96 and all(len(v.split(".")[1]) == 6 for v in first)


def test_euler_channels_are_unwrapped_after_an_edit():
    # A root turning two full turns and a joint passing through gimbal lock (ZYX, Y = 90).
    n = 240
    sk = Skeleton(("Root", "Arm", "Arm_End"), np.array([-1, 0, 1]), np.array([[0, 0, 0], [1, 0, 0], [1, 0, 0]]),
                  (("Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation", "Xrotation"),
                   ("Zrotation", "Yrotation", "Xrotation"), ()), (False, False, True))
    yaw = np.linspace(0, 4 * np.pi, n)
    rot = np.empty((n, 3, 4))
    rot[:, 0] = quat.about_axis(yaw, np.array([0.0, 1.0, 0.0]))
    pitch = np.linspace(0, np.pi * 0.9, n)
    rot[:, 1] = quat.mul(quat.about_axis(pitch, np.array([0.0, 1.0, 0.0])),
                         quat.about_axis(np.full(n, 0.3), np.array([1.0, 0.0, 0.0])))
    rot[:, 2] = quat.identity((n,))
    m = Motion.from_rotations(sk, rot, np.zeros((n, 3)), 60.0)
    values = parse_bvh(format_bvh(m)).channel_values
    steps = np.abs(np.diff(values, axis=0))
    assert steps.max() < 10.0, f"a channel jumps by {steps.max():.1f} degrees between frames"
    back = motion_from_channels(sk, values, 60.0)
    assert _rotation_error(m, back) < 3e-8
