"""Foot contacts and foot slide."""

from __future__ import annotations

import numpy as np

from rtedit.motion.kinematics import body_height
from rtedit.motion.roles import roles_of
from rtedit.motion.skeleton import Skeleton

SIDES = ("Left", "Right")  # the keys of a contacts dict; roles are left_* / right_*
ASSUMED_BODY_HEIGHT_M = 1.7  # to state slide in cm for files whose unit is unknown


def _ankle(skeleton: Skeleton, side: str, global_positions: np.ndarray, purpose: str) -> int:
    p = np.asarray(global_positions)
    return roles_of(skeleton, p[0] if p.ndim == 3 and len(p) else None).require(
        f"{side.lower()}_ankle", purpose=purpose)[0]


def foot_contacts(skeleton: Skeleton, global_positions: np.ndarray, fps: float,
                  height_tol: float = 0.02, speed_tol: float = 0.15) -> dict[str, np.ndarray]:
    """Frames where each foot is planted, by ankle height and speed.

    A foot is in contact when its ankle is within ``height_tol`` of body
    height above its lowest point in the clip and moves slower than
    ``speed_tol`` body heights per second.

    Returns
    -------
    dict of {"Left", "Right"} to ndarray of shape (n_frames,) of bool
    """
    h = body_height(skeleton, global_positions)
    out = {}
    for side in SIDES:
        a = _ankle(skeleton, side, global_positions, "to find foot contacts")
        p = global_positions[:, a]
        v = np.zeros(p.shape[0])
        if p.shape[0] > 1:
            v[1:] = np.linalg.norm(np.diff(p, axis=0), axis=-1) * fps
            v[0] = v[1]
        out[side] = (p[:, 1] - p[:, 1].min() < height_tol * h) & (v < speed_tol * h)
    return out


def leg_length(skeleton: Skeleton) -> float:
    """Thigh plus shank length of the left leg."""
    knee, ankle = roles_of(skeleton).require("left_knee", "left_ankle", purpose="to measure leg length")
    return float(np.linalg.norm(skeleton.offsets[knee]) + np.linalg.norm(skeleton.offsets[ankle]))


def foot_slide(skeleton: Skeleton, global_positions: np.ndarray, fps: float,
               contacts: dict[str, np.ndarray]) -> dict:
    """Horizontal travel of the feet while in contact.

    Returns
    -------
    dict
        ``units_per_s`` (file units per second of contact), ``cm_per_s``
        (assuming a body 1.7 m tall), ``leg_per_s`` (leg lengths per second).
    """
    travel, time = 0.0, 0.0
    for side in SIDES:
        a = _ankle(skeleton, side, global_positions, "to measure foot slide")
        c = contacts[side]
        both = c[1:] & c[:-1]
        step = np.linalg.norm(np.diff(global_positions[:, a][:, [0, 2]], axis=0), axis=-1)
        travel += float(step[both].sum())
        time += float(both.sum()) / fps
    per_s = travel / time if time > 0 else 0.0
    metres_per_unit = ASSUMED_BODY_HEIGHT_M / body_height(skeleton, global_positions)
    return {"units_per_s": per_s, "cm_per_s": 100.0 * per_s * metres_per_unit,
            "leg_per_s": per_s / leg_length(skeleton), "contact_s": time}
