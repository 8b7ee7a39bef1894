"""Short looped clips: a cycle whose last frame repeats its first pose, tiled to several cycles."""

from __future__ import annotations

import numpy as np

from rtedit.errors import MotionError
from rtedit.motion import quaternion as quat
from rtedit.motion.motion import Motion

LOOP_TOLERANCE_DEG = 5.0   # the largest joint rotation between the first and last frames of a loop


def loop_gap(motion: Motion) -> float:
    """Degrees between the first and last frames' pose (joint rotations; the path may move on)."""
    return float(np.degrees(quat.angle_between(motion.rotations[0], motion.rotations[-1]).max()))


def tile(motion: Motion, cycles: int) -> Motion:
    """``cycles`` copies of a looped clip, the repeated frame dropped and the path carried on.

    Each copy starts where the one before ended: joint translations that move
    over the cycle (the travelling root or pelvis) are offset by the cycle's
    travel, so the body walks on instead of jumping back.

    Raises
    ------
    MotionError
        When the first and last frames are not the same pose.
    """
    if cycles == 1:
        return motion
    if motion.n_frames < 3:
        raise MotionError(f"a clip of {motion.n_frames} frames is too short to loop")
    gap = loop_gap(motion)
    if gap > LOOP_TOLERANCE_DEG:
        raise MotionError(f"the clip is not a loop: its last frame's pose is {gap:.1f} degrees from its first "
                          f"(at most {LOOP_TOLERANCE_DEG:g} for --loop)")
    cycle = motion.n_frames - 1
    travel = motion.translations[-1] - motion.translations[0]
    offsets = np.repeat(np.arange(cycles), cycle)[:, None, None] * travel[None]
    translations = np.concatenate([np.tile(motion.translations[:-1], (cycles, 1, 1)) + offsets,
                                   motion.translations[-1:] + (cycles - 1) * travel[None]])
    rotations = np.concatenate([np.tile(motion.rotations[:-1], (cycles, 1, 1)), motion.rotations[-1:]])
    return motion.replace(rotations=rotations, translations=translations)
