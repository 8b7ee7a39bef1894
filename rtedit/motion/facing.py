"""Which way a character faces, and turning motions about the up axis.

Facing is read from the horizontal left-right vector between the hips, not
from the root's rotation channels: roots often sit near gimbal lock (Xia) or
carry unbounded angles (CMU 139_33). Heading 0 faces +Z; positive headings
turn towards +X (a right-handed turn about +Y).
"""

from __future__ import annotations

import numpy as np

from rtedit.motion import quaternion as quat
from rtedit.motion.kinematics import positions
from rtedit.motion.motion import Motion
from rtedit.motion.roles import roles_of
from rtedit.motion.skeleton import Skeleton

UP = np.array([0.0, 1.0, 0.0])


def hip_joints(skeleton: Skeleton, pose: np.ndarray | None = None) -> tuple[int, int]:
    """Indices of the left and right hip joints (roles ``left_hip`` / ``right_hip``).

    Raises
    ------
    RoleError
        Naming the missing role and suggesting ``--joint-map``.
    """
    left, right = roles_of(skeleton, pose).require("left_hip", "right_hip", purpose="to measure facing")
    return left, right


def headings_from_positions(skeleton: Skeleton, global_positions: np.ndarray) -> np.ndarray:
    """Heading in radians of every frame, unwrapped over time, shape (n_frames,)."""
    left, right = hip_joints(skeleton, global_positions[0] if len(global_positions) else None)
    across = global_positions[:, left] - global_positions[:, right]
    forward = np.cross(across, UP)
    return np.unwrap(np.arctan2(forward[:, 0], forward[:, 2]))


def headings(motion: Motion) -> np.ndarray:
    """Heading in radians of every frame, unwrapped over time, shape (n_frames,)."""
    return headings_from_positions(motion.skeleton, positions(motion))


def mean_heading(motion: Motion) -> float:
    """The circular mean heading of a motion, radians in (-pi, pi]."""
    h = headings(motion)
    return float(np.arctan2(np.sin(h).mean(), np.cos(h).mean()))


def turn(motion: Motion, angle, pivot: np.ndarray | None = None) -> Motion:
    """Turn a motion about the vertical axis through ``pivot``.

    Parameters
    ----------
    angle : float or ndarray of shape (n_frames,)
        Radians, positive turns +Z towards +X. A per-frame angle removes or
        puts back a changing heading.
    pivot : ndarray of shape (3,), optional
        A point on the axis; default the root's first-frame position.
    """
    angle = np.broadcast_to(np.asarray(angle, dtype=np.float64), (motion.n_frames,))
    if pivot is None:
        pivot = motion.root_positions[0]
    pivot = np.asarray(pivot, dtype=np.float64) * (1.0 - UP)
    yaw = quat.about_axis(angle, UP)
    rot = motion.rotations.copy()
    tr = motion.translations.copy()
    rot[:, 0] = quat.mul(yaw, rot[:, 0])
    tr[:, 0] = pivot + quat.rotate(yaw, tr[:, 0] - pivot)
    return motion.replace(rotations=rot, translations=tr)


def face(motion: Motion, target: float = 0.0, per_frame: bool = False) -> tuple[Motion, np.ndarray]:
    """Turn a motion so that it faces ``target`` (radians).

    With ``per_frame`` every frame is turned to face ``target`` (for clips
    that turn while they move); otherwise the whole clip is turned by one
    angle so that its mean heading becomes ``target``.

    Returns
    -------
    motion : Motion
    applied : ndarray of shape (n_frames,)
        The angle each frame was turned by; ``turn(result, -applied)`` undoes it.
    """
    if per_frame:
        applied = target - headings(motion)
    else:
        applied = np.full(motion.n_frames, target - mean_heading(motion))
    return turn(motion, applied), applied
