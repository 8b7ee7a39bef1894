"""Checks that flag suspicious motion data."""

from __future__ import annotations

import numpy as np

from rtedit.motion.kinematics import height, positions
from rtedit.motion.motion import Motion


def leading_rest_pose(motion: Motion) -> bool:
    """Whether frame 0 is a reference pose unlike the captured frames after it.

    CMU clips start with one. The test: the pose change from frame 0 to 1
    (root-relative joint positions, largest over joints) exceeds 5 % of body
    height and twenty times the median change between later frames.
    """
    if motion.n_frames < 3:
        return False
    p = positions(motion)
    p = p - p[:, :1]
    steps = np.linalg.norm(p[1:] - p[:-1], axis=-1).max(axis=-1)
    first, later = steps[0], np.median(steps[1:])
    return bool(first > 0.05 * height(motion) and first > 20.0 * later)
