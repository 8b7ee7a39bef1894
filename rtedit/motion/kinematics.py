"""Forward kinematics and body measures, vectorised over frames.

Conventions: see the glossary in :mod:`rtedit.motion.quaternion`. The up
axis is Y unless a function takes ``up``.
"""

from __future__ import annotations

import numpy as np

from rtedit.motion import quaternion as quat
from rtedit.motion.motion import Motion
from rtedit.motion.skeleton import Skeleton


def forward_kinematics(skeleton: Skeleton, rotations: np.ndarray,
                       translations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Global joint rotations and positions.

    Parameters
    ----------
    skeleton : Skeleton
    rotations : ndarray of shape (..., n_joints, 4)
    translations : ndarray of shape (..., n_joints, 3)

    Returns
    -------
    global_rotations : ndarray of shape (..., n_joints, 4)
    global_positions : ndarray of shape (..., n_joints, 3)
    """
    rotations = np.asarray(rotations, dtype=np.float64)
    translations = np.asarray(translations, dtype=np.float64)
    g_rot = np.empty_like(rotations)
    g_pos = np.empty(rotations.shape[:-1] + (3,))
    parents = skeleton.parents
    g_rot[..., 0, :] = rotations[..., 0, :]
    g_pos[..., 0, :] = translations[..., 0, :]
    for j in range(1, skeleton.n_joints):
        p = parents[j]
        g_rot[..., j, :] = quat.mul(g_rot[..., p, :], rotations[..., j, :])
        g_pos[..., j, :] = g_pos[..., p, :] + quat.rotate(g_rot[..., p, :], translations[..., j, :])
    return g_rot, g_pos


def positions(motion: Motion) -> np.ndarray:
    """Global joint positions of shape (n_frames, n_joints, 3)."""
    return forward_kinematics(motion.skeleton, motion.rotations, motion.translations)[1]


def bone_lengths(skeleton: Skeleton, global_positions: np.ndarray) -> np.ndarray:
    """Distance of every joint to its parent, shape (..., n_joints) (0 for the root)."""
    p = np.asarray(global_positions)
    parents = np.maximum(skeleton.parents, 0)
    return np.linalg.norm(p - p[..., parents, :], axis=-1)


def rest_positions(skeleton: Skeleton) -> np.ndarray:
    """Joint positions of the rest pose (all rotations identity), shape (n_joints, 3)."""
    t = skeleton.offsets.copy()
    return forward_kinematics(skeleton, quat.identity((skeleton.n_joints,)), t)[1]


def height(skeleton: Skeleton) -> float:
    """Body height: the vertical extent of the rest pose with its legs straightened.

    Measured as the sum of bone lengths from the lowest foot joint up to the
    root plus from the root to the highest head joint, which does not depend
    on how the rest pose spreads the legs.
    """
    lengths = np.linalg.norm(skeleton.offsets, axis=-1)
    rest = rest_positions(skeleton)

    def chain_length(j: int) -> float:
        total = 0.0
        while j > 0:
            total += lengths[j]
            j = skeleton.parents[j]
        return total

    lowest = int(np.argmin(rest[:, 1]))
    highest = int(np.argmax(rest[:, 1]))
    h = chain_length(lowest) + chain_length(highest)
    return float(h if h > 0 else np.ptp(rest, axis=0).max())


def joint_angle(global_positions: np.ndarray, a: int, b: int, c: int) -> np.ndarray:
    """Angle in degrees at joint ``b`` between ``b->a`` and ``b->c``, shape (...)."""
    p = np.asarray(global_positions)
    u = p[..., a, :] - p[..., b, :]
    v = p[..., c, :] - p[..., b, :]
    cos = np.sum(u * v, -1) / np.maximum(np.linalg.norm(u, axis=-1) * np.linalg.norm(v, axis=-1), 1e-12)
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def trunk_lean(skeleton: Skeleton, global_positions: np.ndarray, up: int = 1) -> np.ndarray:
    """Angle in degrees of the Hips->Head line from vertical, shape (n_frames,)."""
    p = np.asarray(global_positions)
    hips = 0
    head = skeleton.find("Head", "head")
    v = p[:, head] - p[:, hips]
    return np.degrees(np.arccos(np.clip(v[:, up] / np.linalg.norm(v, axis=-1), -1, 1)))


def knee_flexion(skeleton: Skeleton, global_positions: np.ndarray) -> np.ndarray:
    """Mean of both knees' flexion (180 minus the UpLeg-Leg-Foot angle), degrees, (n_frames,)."""
    out = []
    for side in ("Left", "Right"):
        a, b, c = (skeleton.index(side + part) for part in ("UpLeg", "Leg", "Foot"))
        out.append(180.0 - joint_angle(global_positions, a, b, c))
    return np.mean(out, axis=0)


def restore_bone_lengths(skeleton: Skeleton, global_positions: np.ndarray) -> np.ndarray:
    """Give every bone the skeleton's length again, keeping each bone's direction.

    Walks from the root: each joint is put at its parent's corrected
    position plus the rest length along the direction it had in
    ``global_positions`` (the paper's 6.9 post-processing for point data).

    Parameters
    ----------
    global_positions : ndarray of shape (..., n_joints, 3)

    Returns
    -------
    ndarray of the same shape
    """
    p = np.asarray(global_positions, dtype=np.float64)
    lengths = np.linalg.norm(skeleton.offsets, axis=-1)
    out = np.empty_like(p)
    out[..., 0, :] = p[..., 0, :]
    for j in range(1, skeleton.n_joints):
        par = skeleton.parents[j]
        d = p[..., j, :] - p[..., par, :]
        n = np.linalg.norm(d, axis=-1, keepdims=True)
        direction = np.where(n > 1e-12, d / np.where(n > 1e-12, n, 1.0), 0.0)
        out[..., j, :] = out[..., par, :] + lengths[j] * direction
    return out
