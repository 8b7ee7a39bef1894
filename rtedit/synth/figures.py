"""Figures a viewer would judge a gait by."""

from __future__ import annotations

import numpy as np

from rtedit.motion.kinematics import knee_flexion, positions, trunk_lean
from rtedit.motion.motion import Motion

CMU_UNIT_M = 2.54 / 45  # metres per CMU unit


def foot_contacts(motion: Motion, global_positions: np.ndarray | None = None,
                  height_tol: float = 0.02, speed_tol: float = 0.15) -> dict[str, np.ndarray]:
    """Frames where each foot is planted, by ankle height and speed.

    A foot is in contact when its ankle is within ``height_tol`` of body
    height above its lowest point in the clip and it moves slower than
    ``speed_tol`` body heights per second.

    Returns
    -------
    dict of {"Left", "Right"} to ndarray of shape (n_frames,) of bool
    """
    from rtedit.motion.kinematics import height
    p = positions(motion) if global_positions is None else global_positions
    h = height(motion.skeleton)
    out = {}
    for side in ("Left", "Right"):
        a = motion.skeleton.index(f"{side}Foot")
        y = p[:, a, 1]
        v = np.zeros(motion.n_frames)
        v[1:] = np.linalg.norm(np.diff(p[:, a], axis=0), axis=-1) * motion.fps
        v[0] = v[1] if motion.n_frames > 1 else 0.0
        out[side] = (y - y.min() < height_tol * h) & (v < speed_tol * h)
    return out


def gait_figures(motion: Motion) -> dict:
    """Frames, speed, cadence, mean trunk lean and knee flexion, flight share."""
    p = positions(motion)
    sk = motion.skeleton
    root = p[:, 0, [0, 2]]
    speed = np.linalg.norm(root[-1] - root[0]) / max(motion.duration, 1e-9)
    contacts = foot_contacts(motion, p)
    strikes = sum(int(np.sum(c[1:] & ~c[:-1])) for c in contacts.values())
    flight = ~(contacts["Left"] | contacts["Right"])
    return {
        "frames": motion.n_frames,
        "fps": motion.fps,
        "speed_m_per_s": float(speed * CMU_UNIT_M),
        "cadence_steps_per_min": float(60.0 * strikes / max(motion.duration, 1e-9)),
        "trunk_lean_deg": float(trunk_lean(sk, p).mean()),
        "knee_flexion_deg": float(knee_flexion(sk, p).mean()),
        "flight_share": float(flight.mean()),
    }
