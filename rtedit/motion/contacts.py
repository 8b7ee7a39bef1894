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
               contacts: dict[str, np.ndarray], body: float | None = None) -> dict:
    """Horizontal travel of the feet while in contact.

    Returns
    -------
    dict
        ``units_per_s`` (file units per second of contact), ``cm_per_s``
        (assuming a body 1.7 m tall: BVH states no units), ``leg_per_s``
        (leg lengths per second).
    body : float, optional
        The body height that sets the centimetres (file units); default the
        height measured on ``global_positions``. Give the base's when
        comparing a result with its base, so that both use one scale.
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
    metres_per_unit = ASSUMED_BODY_HEIGHT_M / (body if body else body_height(skeleton, global_positions))
    return {"units_per_s": per_s, "cm_per_s": 100.0 * per_s * metres_per_unit,
            "leg_per_s": per_s / leg_length(skeleton), "contact_s": time}


def knee_speed(skeleton: Skeleton, global_positions: np.ndarray, fps: float) -> np.ndarray:
    """Angular speed of each knee's flexion, degrees per second, shape (n_frames - 1, 2) (left, right)."""
    from rtedit.motion.kinematics import joint_angle
    roles = roles_of(skeleton, global_positions[0])
    angles = [joint_angle(global_positions, *roles.require(*(f"{s}_{p}" for p in ("hip", "knee", "ankle")),
                                                           purpose="to measure knee speed"))
              for s in ("left", "right")]
    return np.abs(np.diff(np.stack(angles, axis=-1), axis=0)) * fps


def foot_quality(skeleton: Skeleton, base: np.ndarray, result: np.ndarray, fps: float) -> dict:
    """How well a result's feet keep the base's: slide, ground and knee speed against their limits.

    The limits are the ones a clean result keeps: foot slide (mean horizontal
    ankle speed during the base's contacts) at most 1.5 times the base's plus
    0.5 % of body height per second; no foot joint below the base's ground
    (its lowest foot point); no knee faster than 1.1 times the base's fastest.

    Parameters
    ----------
    base, result : ndarray of shape (n_frames, n_joints, 3)
        Global positions on the same frames and skeleton.

    Returns
    -------
    dict
        ``slide``, ``slide_base``, ``slide_limit`` (file units per second),
        ``lowest`` (the result's lowest foot point above the ground, file
        units; negative below), ``knee_speed``, ``knee_speed_base``,
        ``knee_speed_limit`` (degrees per second) and ``ok``.
    """
    h = body_height(skeleton, base)
    contacts = foot_contacts(skeleton, base, fps)
    slide_base = foot_slide(skeleton, base, fps, contacts)["units_per_s"]
    slide = foot_slide(skeleton, result, fps, contacts)["units_per_s"]
    roles = roles_of(skeleton, base[0])
    feet = [k for s in ("left", "right")
            for j in roles.require(f"{s}_ankle", purpose="to find the feet") for k in [j] + skeleton.descendants(j)]
    lowest = float(result[:, feet, 1].min() - base[:, feet, 1].min())
    knee, knee_base = knee_speed(skeleton, result, fps).max(), knee_speed(skeleton, base, fps).max()
    out = {"slide": slide, "slide_base": slide_base, "slide_limit": 1.5 * slide_base + 0.005 * h,
           "lowest": lowest, "knee_speed": float(knee), "knee_speed_base": float(knee_base),
           "knee_speed_limit": 1.1 * float(knee_base)}
    out["ok"] = bool(slide <= out["slide_limit"] and lowest >= -1e-6 * h and knee <= out["knee_speed_limit"])
    return out
