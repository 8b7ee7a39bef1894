"""Forward kinematics and body measures, vectorised over frames.

Conventions: see the glossary in :mod:`rtedit.motion.quaternion`. The up
axis is Y unless a function takes ``up``.
"""

from __future__ import annotations

import numpy as np

from rtedit.motion.motion import Motion
from rtedit.motion.roles import roles_of
from rtedit.motion.skeleton import Skeleton


def _mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of quaternions stored component-first, shape (4, n)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw])


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors (3, n) by quaternions (4, n), component-first."""
    w, x, y, z = q
    vx, vy, vz = v
    tx = 2 * (y * vz - z * vy)
    ty = 2 * (z * vx - x * vz)
    tz = 2 * (x * vy - y * vx)
    return np.array([vx + w * tx + y * tz - z * ty,
                     vy + w * ty + z * tx - x * tz,
                     vz + w * tz + x * ty - y * tx])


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
    lead = rotations.shape[:-2]
    n_joints = skeleton.n_joints
    # Joint-major, component-major layout: every operation runs on contiguous frame vectors.
    r = np.ascontiguousarray(np.moveaxis(rotations.reshape(-1, n_joints, 4), 0, -1))
    t = np.ascontiguousarray(np.moveaxis(translations.reshape(-1, n_joints, 3), 0, -1))
    g_rot = np.empty_like(r)
    g_pos = np.empty_like(t)
    g_rot[0] = r[0]
    g_pos[0] = t[0]
    for j in range(1, n_joints):
        p = skeleton.parents[j]
        g_pos[j] = g_pos[p] + _rotate(g_rot[p], t[j])
        g_rot[j] = g_rot[p] if skeleton.end_sites[j] else _mul(g_rot[p], r[j])
    return (np.moveaxis(g_rot, -1, 0).reshape(lead + (n_joints, 4)),
            np.moveaxis(g_pos, -1, 0).reshape(lead + (n_joints, 3)))


def positions(motion: Motion) -> np.ndarray:
    """Global joint positions of shape (n_frames, n_joints, 3)."""
    return forward_kinematics(motion.skeleton, motion.rotations, motion.translations)[1]


def body_path(motion: Motion) -> np.ndarray:
    """The body's path: the pelvis's world position, whichever joint's channels carry the translation.

    On CMU-style rigs the pelvis is the root and this is its translation; on
    game rigs with a static ``joint_Root`` on the ground (or a travelling
    ground root and a still pelvis channel) it comes from forward kinematics.

    Returns
    -------
    ndarray of shape (n_frames, 3)
    """
    pelvis = roles_of(motion.skeleton).get("pelvis") or 0
    if pelvis == 0:
        return motion.root_positions
    return positions(motion)[:, pelvis]


def point_joints(skeleton: Skeleton) -> np.ndarray:
    """The joints whose positions are the body's points: the pelvis and every joint below it that is not an End Site.

    The points representation's columns, the drawn joints and the body
    regions. A game rig's ground root (Bandai's ``joint_Root``) is not one:
    relative to the body's path its position is the path itself, which
    would fill a component with how far the clip travels.

    Returns
    -------
    ndarray of int, shape (n_points,), in skeleton order
    """
    body = rigid_bones(skeleton)
    body[roles_of(skeleton).get("pelvis") or 0] = True
    return np.array([j for j in skeleton.body_joints if body[j]], dtype=np.int64)


def bone_lengths(skeleton: Skeleton, global_positions: np.ndarray) -> np.ndarray:
    """Distance of every joint to its parent, shape (..., n_joints) (0 for the root)."""
    p = np.asarray(global_positions)
    parents = np.maximum(skeleton.parents, 0)
    return np.linalg.norm(p - p[..., parents, :], axis=-1)


def rigid_bones(skeleton: Skeleton) -> np.ndarray:
    """Which joints hang from their parent by a bone of fixed length, shape (n_joints,) of bool.

    The bones of the body: every joint below the pelvis. The link from a
    ground root (a game rig's static ``joint_Root``) to the pelvis is the
    body's path, not a bone, and so is the root itself.
    """
    pelvis = roles_of(skeleton).get("pelvis") or 0
    below = np.zeros(skeleton.n_joints, dtype=bool)
    for j in range(1, skeleton.n_joints):
        par = skeleton.parents[j]
        below[j] = par == pelvis or below[par]
    return below


def body_height(skeleton: Skeleton, global_positions: np.ndarray, up: int = 1) -> float:
    """Body height measured on the animated body: from the lowest foot point to the top of the head.

    Per frame, the extent along ``up`` from the lowest joint of the ankle
    chains to the highest joint of the head chain (the roles' ankle and head
    with everything below them); the clip's figure is the 95th percentile over
    frames, the body at its most upright. Without those roles, the extent of
    the body's joints (the pelvis and :func:`rigid_bones`). A ground root
    never counts, and neither does the rest pose.

    Parameters
    ----------
    global_positions : ndarray of shape (n_frames, n_joints, 3)

    Returns
    -------
    float
        In file units; positive (the largest extent of the body when it has no vertical extent).
    """
    p = np.asarray(global_positions, dtype=np.float64).reshape(-1, skeleton.n_joints, 3)
    roles = roles_of(skeleton, p[0])
    feet = [roles.get(f"{s}_ankle") for s in ("left", "right")]
    head = roles.get("head")
    if None not in feet and head is not None:
        tops = [head] + skeleton.descendants(head)
        bottoms = [k for j in feet for k in [j] + skeleton.descendants(j)]
    else:
        body = np.flatnonzero(rigid_bones(skeleton))
        tops = bottoms = list(body) + [roles.get("pelvis") or 0]
    extent = p[:, tops, up].max(axis=1) - p[:, bottoms, up].min(axis=1)
    h = float(np.percentile(extent, 95))
    if h > 0:
        return h
    body = p[:, sorted(set(tops) | set(bottoms))]
    return float(max(np.ptp(body, axis=1).max(), 1e-12))


def height(motion: Motion) -> float:
    """:func:`body_height` of a motion, in file units."""
    return body_height(motion.skeleton, positions(motion))


def joint_angle(global_positions: np.ndarray, a: int, b: int, c: int) -> np.ndarray:
    """Angle in degrees at joint ``b`` between ``b->a`` and ``b->c``, shape (...)."""
    p = np.asarray(global_positions)
    u = p[..., a, :] - p[..., b, :]
    v = p[..., c, :] - p[..., b, :]
    cos = np.sum(u * v, -1) / np.maximum(np.linalg.norm(u, axis=-1) * np.linalg.norm(v, axis=-1), 1e-12)
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def trunk_lean(skeleton: Skeleton, global_positions: np.ndarray, up: int = 1) -> np.ndarray:
    """Angle in degrees of the pelvis->head line from vertical, shape (n_frames,)."""
    p = np.asarray(global_positions)
    hips, head = roles_of(skeleton, p[0]).require("pelvis", "head", purpose="to measure trunk lean")
    v = p[:, head] - p[:, hips]
    return np.degrees(np.arccos(np.clip(v[:, up] / np.maximum(np.linalg.norm(v, axis=-1), 1e-12), -1, 1)))


def knee_flexion(skeleton: Skeleton, global_positions: np.ndarray) -> np.ndarray:
    """Mean of both knees' flexion (180 minus the hip-knee-ankle angle), degrees, (n_frames,)."""
    roles = roles_of(skeleton, np.asarray(global_positions)[0])
    out = []
    for side in ("left", "right"):
        a, b, c = roles.require(*(f"{side}_{p}" for p in ("hip", "knee", "ankle")), purpose="to measure knee flexion")
        out.append(180.0 - joint_angle(global_positions, a, b, c))
    return np.mean(out, axis=0)


def restore_bone_lengths(skeleton: Skeleton, global_positions: np.ndarray) -> np.ndarray:
    """Give every bone the skeleton's length again, keeping each bone's direction.

    Walks from the pelvis (:func:`rigid_bones`): each joint is put at its parent's corrected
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
    rigid = rigid_bones(skeleton)
    out = p.copy()  # the root, the pelvis and anything between them keep where they are
    for j in np.flatnonzero(rigid):
        par = skeleton.parents[j]
        d = p[..., j, :] - p[..., par, :]
        n = np.linalg.norm(d, axis=-1, keepdims=True)
        direction = np.where(n > 1e-12, d / np.where(n > 1e-12, n, 1.0), 0.0)
        out[..., j, :] = out[..., par, :] + lengths[j] * direction
    return out
