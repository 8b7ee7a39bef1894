"""BVH-style Euler channels <-> sampled motion (the data model's side of the file format).

A skeleton's channels list, per joint, position channels (file units) and
rotation channels (degrees) in the order written; these two functions map
between such a channel matrix and a :class:`~rtedit.motion.Motion`.
"""

from __future__ import annotations

import numpy as np

from rtedit.motion import quaternion as quat
from rtedit.motion.motion import Motion
from rtedit.motion.skeleton import Skeleton


def motion_from_channels(skeleton: Skeleton, values: np.ndarray, fps: float, frame_time: str | None = None) -> Motion:
    """Sample channel values into local rotations and translations.

    Parameters
    ----------
    values : ndarray of shape (n_frames, n_channels)
    """
    n = values.shape[0]
    rotations = np.empty((n, skeleton.n_joints, 4))
    translations = np.broadcast_to(skeleton.offsets, (n, skeleton.n_joints, 3)).copy()
    by_order: dict[str, list[tuple[int, list[int]]]] = {}
    col = 0
    for j, chans in enumerate(skeleton.channels):
        rot_cols = []
        if skeleton.position_axes(j):
            translations[:, j] = 0.0
        for c in chans:
            if c.endswith("position"):
                translations[:, j, "XYZ".index(c[0])] = values[:, col]
            else:
                rot_cols.append(col)
            col += 1
        by_order.setdefault(skeleton.rotation_order(j), []).append((j, rot_cols))
    for order, group in by_order.items():
        joints = [j for j, _ in group]
        if not order:
            rotations[:, joints] = quat.identity()
            continue
        cols = np.array([c for _, c in group])  # (joints, len(order))
        rotations[:, joints] = quat.from_euler(values[:, cols], order)
    return Motion(skeleton, rotations, translations, fps, frame_time)


def channel_values(motion: Motion) -> np.ndarray:
    """The motion as BVH channel values, Euler angles continuous in time.

    Returns
    -------
    ndarray of shape (n_frames, n_channels)
        Degrees for rotation channels, file units for position channels, in
        the order of the skeleton's channels.
    """
    sk = motion.skeleton
    out = np.empty((motion.n_frames, sk.n_channels))
    col = 0
    by_order: dict[str, list[int]] = {}
    for j in range(sk.n_joints):
        order = sk.rotation_order(j)
        if len(order) == 3:
            by_order.setdefault(order, []).append(j)
    euler = {}
    for order, joints in by_order.items():
        angles = quat.to_euler_continuous(motion.rotations[:, joints], order)
        for k, j in enumerate(joints):
            euler[j] = angles[:, k]
    for j, chans in enumerate(sk.channels):
        order = sk.rotation_order(j)
        if 0 < len(order) < 3:
            # Fewer than three rotation channels: the joint turns about those axes only.
            full = quat.to_euler_continuous(motion.rotations[:, [j]], order + "".join(
                a for a in "XYZ" if a not in order)[: 3 - len(order)])[:, 0]
            euler[j] = full
        r = 0
        for c in chans:
            if c.endswith("position"):
                out[:, col] = motion.translations[:, j, "XYZ".index(c[0])]
            else:
                out[:, col] = euler[j][:, r]
                r += 1
            col += 1
    return out
