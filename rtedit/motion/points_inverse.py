"""Joint rotations from joint positions (the inverse of the points representation).

Each joint's rotation is the reference motion's rotation, turned by the
smallest rotation that carries its bones onto the target directions:

- a joint with one bone below it turns by the shortest arc from the
  reference bone direction to the target one, so the twist about the bone
  comes from the reference;
- a joint with several bones below it (Hips, Spine1), or whose child bones
  have zero length (CMU's LHipJoint, RHipJoint, LowerBack sit at offset
  0 0 0), is fitted by weighted least squares (Kabsch) over the first
  descendants at a non-zero distance, with a small pull towards the
  reference so that collinear targets stay well defined.

What is lost: twist about single bones (taken from the reference), the
rotations of joints with no bone below them (hands' tips, toes, head: taken
from the reference), and any change of bone length in the target (the
skeleton's lengths are kept, so forward kinematics of the result matches
edited points only up to their length error).
"""

from __future__ import annotations

import numpy as np

from rtedit.motion import quaternion as quat
from rtedit.motion.kinematics import forward_kinematics
from rtedit.motion.motion import Motion
from rtedit.motion.skeleton import Skeleton

_MIN_BONE = 1e-6


def _fit_targets(skeleton: Skeleton) -> list[list[int]]:
    """For each joint, the descendants whose positions decide its rotation.

    A child at non-zero offset counts itself; a child at zero offset is
    looked through to its own children, recursively.
    """
    lengths = np.linalg.norm(skeleton.offsets, axis=-1)
    kids = [[] for _ in range(skeleton.n_joints)]
    for j in range(1, skeleton.n_joints):
        kids[skeleton.parents[j]].append(j)

    def reach(j: int) -> list[int]:
        out = []
        for c in kids[j]:
            out.extend([c] if lengths[c] > _MIN_BONE else reach(c))
        return out

    return [reach(j) for j in range(skeleton.n_joints)]


def _kabsch(a: np.ndarray, b: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Rotations R minimising sum_k w_k |R a_k - b_k|^2, as quaternions.

    Parameters
    ----------
    a, b : ndarray of shape (n_frames, n_vectors, 3)
    w : ndarray of shape (n_vectors,)
    """
    h = np.einsum("k,fki,fkj->fij", w, a, b)
    h += 1e-3 * np.mean(w) * np.eye(3)  # pull towards the identity (the reference)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(np.einsum("fji,fkj->fik", vt, u)))
    fix = np.ones(u.shape[:-1])
    fix[:, -1] = np.where(d == 0, 1.0, d)
    r = np.einsum("fji,fj,fkj->fik", vt, fix, u)
    return quat.from_matrix(r)


def rotations_from_positions(target: np.ndarray, reference: Motion) -> Motion:
    """Fit joint rotations so that forward kinematics follows ``target``.

    Parameters
    ----------
    target : ndarray of shape (n_frames, n_joints, 3)
        Global positions of every joint of ``reference.skeleton`` (End
        Sites included: pass their positions, or the reference's).
    reference : Motion
        Same skeleton and frame count; gives twist, leaf rotations, and
        the translations of joints without position channels.

    Returns
    -------
    Motion
        Root translation (and any joint with position channels) taken from
        ``target``; all bone lengths are the skeleton's.
    """
    sk = reference.skeleton
    target = np.asarray(target, dtype=np.float64)
    n = target.shape[0]
    if target.shape != (n, sk.n_joints, 3) or n != reference.n_frames:
        raise ValueError(f"target must have shape ({reference.n_frames}, {sk.n_joints}, 3), got {target.shape}")
    fit = _fit_targets(sk)
    rot = reference.rotations.copy()
    tr = reference.translations.copy()
    has_pos = sk.has_position
    g_rot = np.empty_like(rot)
    g_pos = np.empty((n, sk.n_joints, 3))
    for j in range(sk.n_joints):
        p = sk.parents[j]
        parent_rot = quat.identity((n,)) if p < 0 else g_rot[:, p]
        if has_pos[j]:
            base = np.zeros(3) if p < 0 else g_pos[:, p]
            tr[:, j] = quat.rotate(quat.conjugate(parent_rot), target[:, j] - base)
        g_pos[:, j] = tr[:, j] if p < 0 else g_pos[:, p] + quat.rotate(parent_rot, tr[:, j])
        guess = quat.mul(parent_rot, rot[:, j])
        targets = fit[j]
        if targets:
            # Where the reference chain would put the fitted descendants, relative to joint j.
            a = _relative_descendants(sk, j, targets, rot, tr)
            a = quat.rotate(guess[:, None], a)
            b = target[:, targets] - g_pos[:, j:j + 1]
            if len(targets) == 1:
                delta = quat.between_vectors(a[:, 0], b[:, 0])
            else:
                la = np.linalg.norm(a, axis=-1)
                lb = np.linalg.norm(b, axis=-1)
                au = a / np.maximum(la, 1e-12)[..., None]
                bu = b / np.maximum(lb, 1e-12)[..., None]
                delta = _kabsch(au, bu, np.mean(la, axis=0))
            guess = quat.mul(delta, guess)
            rot[:, j] = quat.normalize(quat.mul(quat.conjugate(parent_rot), guess))
        g_rot[:, j] = guess
    return reference.replace(rotations=rot, translations=tr)


def _relative_descendants(sk: Skeleton, j: int, targets: list[int], rot: np.ndarray,
                          tr: np.ndarray) -> np.ndarray:
    """Positions of ``targets`` in joint ``j``'s frame through the current (reference) chain.

    Returns
    -------
    ndarray of shape (n_frames, len(targets), 3)
    """
    out = []
    for t in targets:
        chain = []
        k = t
        while k != j:
            chain.append(k)
            k = sk.parents[k]
        chain.reverse()
        n = rot.shape[0]
        r = quat.identity((n,))
        pos = np.zeros((n, 3))
        for k in chain:
            pos = pos + quat.rotate(r, tr[:, k])
            r = quat.mul(r, rot[:, k])
        out.append(pos)
    return np.stack(out, axis=1)


def fk_error(motion: Motion, target: np.ndarray) -> np.ndarray:
    """Distance per frame and joint between ``motion``'s forward kinematics and ``target``."""
    _, p = forward_kinematics(motion.skeleton, motion.rotations, motion.translations)
    return np.linalg.norm(p - target, axis=-1)
