"""Figures a viewer would judge a gait by."""

from __future__ import annotations

import numpy as np

from rtedit.motion.contacts import foot_contacts
from rtedit.motion.kinematics import knee_flexion, positions, trunk_lean
from rtedit.motion.motion import Motion

CMU_UNIT_M = 2.54 / 45  # metres per CMU unit


def gait_figures(motion: Motion) -> dict:
    """Frames, speed, cadence, mean trunk lean and knee flexion, flight share."""
    p = positions(motion)
    sk = motion.skeleton
    root = p[:, 0, [0, 2]]
    speed = np.linalg.norm(root[-1] - root[0]) / max(motion.duration, 1e-9)
    contacts = foot_contacts(sk, p, motion.fps)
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
