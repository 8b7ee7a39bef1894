"""Foot clean-up: feet that stay as still as the base's, never under its ground, knees no faster than its.

The last geometric step of post-processing (:func:`rtedit.edit.postprocess.finish`),
on global joint positions of the prepared frame:

1. through each of the base's foot contacts the ankle follows the base's
   ankle, moved by the result's mean offset from it over the contact (so
   the foot is as still as the base's and stays where the edit put it),
   eased in and out (:func:`pin_feet`);
2. on every frame the ankle is lifted as far as the foot's lowest joint
   needs to stay above the base's ground;
3. where a leg cannot reach its goal, or would stretch straighter than the
   base's ever did, the body is lowered (eased in time);
4. where a knee would bend or stretch faster than the base's fastest (plus
   10 %), its angle is smoothed in time and the leg solved again
   (:func:`limit_knee_speed`).

Frames an edit did not change come out unchanged.
"""

from __future__ import annotations

import numpy as np

from rtedit.motion.contacts import SIDES
from rtedit.motion.kinematics import body_height, joint_angle, rigid_bones
from rtedit.motion.roles import roles_of

KNEE_SPEED_MARGIN = 1.1
"""A knee may turn at most this times the base's fastest."""
PLANTED_LIFT = 0.01
"""How far above the base's, in body heights, a planted foot may be held (foot contacts allow 2 %)."""


def clean_feet(skeleton, points: np.ndarray, base: np.ndarray, contacts: dict[str, np.ndarray],
               fps: float) -> np.ndarray:
    """The whole foot clean-up (steps 1 to 4 of the module's description).

    Parameters
    ----------
    points, base : ndarray of shape (n_frames, n_joints, 3)
        The result's and the base's global positions, same frames and skeleton.
    contacts : dict of {"Left", "Right"} to ndarray of shape (n_frames,) of bool
        The base's foot contacts.

    Returns
    -------
    ndarray of shape (n_frames, n_joints, 3)
    """
    ground = ground_height(skeleton, base)
    out = pin_feet(skeleton, points, base, contacts, fps, ground=ground)
    for _ in range(4):  # a slower knee can lower a foot, and lifting it can speed the knee up
        out = limit_knee_speed(skeleton, out, base, fps, ground, contacts)
        if not _below_ground(skeleton, out, ground):
            break
        out = lift_feet(skeleton, out, ground)
    return out


def _above_ground(points: np.ndarray, ankle: int, foot: list, goal: np.ndarray, ground: float) -> np.ndarray:
    """``goal`` (n_frames, 3) for the ankle, raised as far as the foot's lowest joint needs to stay above ``ground``."""
    below_ankle = (points[:, foot, 1] - points[:, ankle, None, 1]).min(axis=1)
    goal = goal.copy()
    goal[:, 1] = np.maximum(goal[:, 1], ground - below_ankle)
    return goal


def _below_ground(skeleton, points: np.ndarray, ground: float) -> bool:
    roles = roles_of(skeleton, points[0])
    feet = [k for s in ("left", "right") for j in [roles[f"{s}_ankle"]] for k in [j] + skeleton.descendants(j)]
    return bool(points[:, feet, 1].min() < ground - 1e-9 * max(1.0, abs(ground)))


def lift_feet(skeleton, points: np.ndarray, ground: float) -> np.ndarray:
    """Every foot lifted above ``ground`` by two-joint IK on its leg, shape as ``points`` (n_frames, n_joints, 3)."""
    out = points.copy()
    roles = roles_of(skeleton, points[0])
    for side in ("left", "right"):
        hip, knee, ankle = roles.require(*(f"{side}_{p}" for p in ("hip", "knee", "ankle")),
                                         purpose="to clean up the feet")
        foot = [ankle] + skeleton.descendants(ankle)
        goal = _above_ground(points, ankle, foot, points[:, ankle], ground)
        l1, l2 = np.linalg.norm(skeleton.offsets[knee]), np.linalg.norm(skeleton.offsets[ankle])
        new_knee, new_ankle = _two_bone(points[:, hip], points[:, knee], points[:, ankle], goal, l1, l2)
        out[:, knee] = new_knee
        out[:, foot] = points[:, foot] + (new_ankle - points[:, ankle])[:, None]
    return out


def _two_bone(hip, knee, ankle, target, l1, l2, reach: float = 0.9999):
    """New knee positions reaching ``target``, the knee kept on its side of the hip-target line.

    The leg stretches to at most ``reach`` of its length; beyond, the ankle stops short of the target.
    """
    d_vec = target - hip
    d = np.linalg.norm(d_vec, axis=-1, keepdims=True)
    u = d_vec / np.maximum(d, 1e-12)
    d = np.clip(d, abs(l1 - l2) + 1e-9, min(reach, 1.0) * (l1 + l2))
    pole = knee - hip
    pole = pole - np.sum(pole * u, -1, keepdims=True) * u
    pole /= np.maximum(np.linalg.norm(pole, axis=-1, keepdims=True), 1e-12)
    cos_a = (l1 ** 2 + d ** 2 - l2 ** 2) / (2 * l1 * d)
    a = np.arccos(np.clip(cos_a, -1, 1))
    return hip + l1 * (np.cos(a) * u + np.sin(a) * pole), hip + d * u


def _pinned_goal(ankle: np.ndarray, base_ankle: np.ndarray, contact: np.ndarray, ramp: int,
                 untouched: np.ndarray | None = None, max_lift: float = np.inf) -> np.ndarray:
    """Where the ankle should be: through each of the base's contacts, the base's ankle moved by the
    result's mean offset from it over the contact; eased in and out.

    The foot then stays as still as the base's while keeping where the edit
    put it. A contact that the edit only partly changed (some of its frames
    ``untouched``) keeps the base's foot, as its unchanged frames do; on
    frames the edit left alone the goal is the ankle itself.

    Parameters
    ----------
    ankle, base_ankle : ndarray of shape (n_frames, 3)
        The result's and the base's ankle.
    contact : ndarray of shape (n_frames,) of bool
    ramp : int
        Frames over which the pin eases in before a contact and out after it.
    untouched : ndarray of shape (n_frames,) of bool, optional
        Frames where the result is the base.
    max_lift : float
        How far above the base's a planted foot may be held (file units).
    """
    if not contact.any():
        return ankle.copy()
    contact = _close_gaps(contact, ramp)
    correction = np.zeros_like(ankle)
    edges = np.flatnonzero(np.diff(np.r_[0, contact.astype(int), 0]))
    segments = list(zip(edges[::2], edges[1::2]))
    for s, e in segments:
        offset = base_ankle[s:e] - ankle[s:e]
        partly = untouched is not None and untouched[s:e].any()
        kept = np.zeros(3) if partly else -offset.mean(axis=0)  # where the edit put the foot, on average
        kept[1] = min(kept[1], max_lift)  # a planted foot stays on the ground
        correction[s:e] = offset + kept
    for s, e in segments:  # outside the contacts, the correction eases out
        correction[max(0, s - ramp):s] = correction[s]
        correction[e:e + ramp] = correction[e - 1]
    on = np.flatnonzero(contact)
    frames = np.arange(contact.size)
    nearest = np.clip(np.searchsorted(on, frames), 1, on.size - 1) if on.size > 1 else np.zeros_like(frames)
    distance = np.minimum(np.abs(frames - on[nearest]), np.abs(frames - on[np.maximum(nearest - 1, 0)]))
    weight = np.where(distance <= ramp, 0.5 + 0.5 * np.cos(np.pi * distance / (ramp + 1)), 0.0)
    return ankle + weight[:, None] * correction


def _close_gaps(contact: np.ndarray, gap: int) -> np.ndarray:
    """``contact`` with breaks of fewer than ``gap`` frames between two contacts filled (one planted foot)."""
    out = contact.copy()
    edges = np.flatnonzero(np.diff(np.r_[0, contact.astype(int), 0]))
    for e, s in zip(edges[1:-1:2], edges[2::2]):
        if s - e < gap:
            out[e:s] = True
    return out


def pin_feet(skeleton, points: np.ndarray, base: np.ndarray, contacts: dict[str, np.ndarray], fps: float, *,
             ground: float | None = None, blend_s: float = 0.1) -> np.ndarray:
    """Keep each foot as still as the base's during its contacts, and above the ground, by two-joint IK.

    A body whose lowest foot is under the ground is first raised (it stands
    too low for its legs), eased in time.

    Through each contact the ankle follows the base's ankle, moved by the
    result's mean offset from it over that contact (:func:`_pinned_goal`);
    the pin eases in and out over ``blend_s`` seconds. On every frame the
    ankle is then lifted as far as needed for the foot's lowest joint to stay
    at or above ``ground``. Frames the edit did not change stay unchanged.

    Parameters
    ----------
    points, base : ndarray of shape (n_frames, n_joints, 3)
        The result's and the base's global positions.
    ground : float, optional
        The ground's height (the base's lowest foot point); no clamp without it.

    Returns
    -------
    ndarray of the same shape
    """
    ramp = max(1, int(round(blend_s * fps)))
    roles = roles_of(skeleton, points[0])
    scale = float(np.ptp(base.reshape(-1, 3), axis=0).max()) or 1.0
    untouched = np.abs(points - base).max(axis=(1, 2)) <= 1e-9 * scale
    body = rigid_bones(skeleton)
    body[roles.get("pelvis") or 0] = True
    if ground is not None:  # a body whose lowest foot is under the ground stands too low: raise it, eased
        feet = [k for s in ("left", "right") for j in [roles[f"{s}_ankle"]] for k in [j] + skeleton.descendants(j)]
        points = points.copy()
        rise = _eased(np.maximum(ground - points[:, feet, 1].min(axis=1), 0.0), ramp)
        points[:, body, 1] += np.where(untouched, 0.0, rise)[:, None]  # frames the edit left alone stay
    legs = []
    for side in SIDES:
        hip, knee, ankle = roles.require(*(f"{side.lower()}_{p}" for p in ("hip", "knee", "ankle")),
                                         purpose="to clean up the feet")
        foot = [ankle] + skeleton.descendants(ankle)
        goal = _pinned_goal(points[:, ankle], base[:, ankle], contacts[side], ramp, untouched,
                            max_lift=PLANTED_LIFT * body_height(skeleton, base))
        if ground is not None:
            goal = _above_ground(points, ankle, foot, goal, ground)
        lengths = np.linalg.norm(skeleton.offsets[knee]), np.linalg.norm(skeleton.offsets[ankle])
        # No straighter than the base's or the edit's leg ever was: a leg near full stretch turns its knee fast.
        reach = max(float(np.linalg.norm(m[:, ankle] - m[:, hip], axis=-1).max()) for m in (base, points))
        reach /= sum(lengths)
        legs.append((hip, knee, ankle, foot, goal, lengths, min(reach, 1.0)))
    out = points.copy()
    out[:, body, 1] -= np.where(untouched, 0.0, _pelvis_drop(points, legs, ramp))[:, None]
    lowered = out.copy()
    for hip, knee, ankle, foot, goal, (l1, l2), reach in legs:
        new_knee, new_ankle = _two_bone(lowered[:, hip], lowered[:, knee], lowered[:, ankle], goal, l1, l2,
                                        reach=reach)
        out[:, knee] = new_knee
        out[:, foot] = lowered[:, foot] + (new_ankle - lowered[:, ankle])[:, None]
    return out


def _pelvis_drop(points: np.ndarray, legs: list, ramp: int) -> np.ndarray:
    """How far to lower the body on each frame for every leg to reach its goal, eased over ``ramp`` frames.

    Returns
    -------
    ndarray of shape (n_frames,), at least 0
    """
    need = np.zeros(points.shape[0])
    for hip, _, _, _, goal, (l1, l2), reach in legs:
        h = points[:, hip]
        flat = np.sum((goal[:, [0, 2]] - h[:, [0, 2]]) ** 2, axis=-1)
        rise = np.sqrt(np.maximum((reach * (l1 + l2)) ** 2 - flat, 0.0))
        need = np.maximum(need, h[:, 1] - goal[:, 1] - rise - 1e-6 * (l1 + l2))  # not for rounding errors
    return _eased(need, ramp)


def _eased(need: np.ndarray, ramp: int) -> np.ndarray:
    """A non-negative per-frame amount (n_frames,), reached ``ramp`` frames early and left as late, smoothly;
    never below ``need``."""
    if not need.any():
        return need
    width = 2 * ramp + 1
    padded = np.pad(need, ramp, mode="edge")
    held = np.lib.stride_tricks.sliding_window_view(padded, width).max(axis=-1)  # in place before it is needed
    kernel = np.hanning(width + 2)[1:-1]
    eased = np.convolve(np.pad(held, ramp, mode="edge"), kernel / kernel.sum(), mode="valid")
    return np.maximum(eased, need)


def ground_height(skeleton, points: np.ndarray) -> float:
    """The ground under a motion: its lowest foot point (ankles and below), in file units."""
    roles = roles_of(skeleton, points[0])
    feet = [k for s in ("left", "right")
            for j in roles.require(f"{s}_ankle", purpose="to find the ground") for k in [j] + skeleton.descendants(j)]
    return float(points[:, feet, 1].min())


def _rate_limited(x: np.ndarray, step: float, iterations: int = 500) -> np.ndarray:
    """``x`` smoothed only around the frames where it changes by more than ``step`` per frame.

    Local Laplacian smoothing, repeated until no change exceeds ``step`` (or
    ``iterations`` runs out); elsewhere ``x`` is left as it is.

    Parameters
    ----------
    x : ndarray of shape (n,)
    """
    y = np.asarray(x, dtype=np.float64).copy()
    n = y.size
    if n < 3:
        return y
    for _ in range(iterations):
        bad = np.flatnonzero(np.abs(np.diff(y)) > step)
        if bad.size == 0:
            break
        near = np.unique(np.clip(np.concatenate([bad - 1, bad, bad + 1, bad + 2]), 0, n - 1))
        left = y[np.maximum(near - 1, 0)]
        right = y[np.minimum(near + 1, n - 1)]
        y[near] += 0.5 * (0.5 * (left + right) - y[near])
    return y


def limit_knee_speed(skeleton, points: np.ndarray, base: np.ndarray, fps: float,
                     ground: float | None = None, contacts: dict | None = None) -> np.ndarray:
    """Keep each knee's angular speed within :data:`KNEE_SPEED_MARGIN` times the base's fastest.

    The hip-knee-ankle angle is smoothed in time where it turns too fast
    (:func:`_rate_limited`); the ankle then keeps its height (or rises to
    keep the foot above ``ground``) and its direction from the hip seen
    from above, and moves nearer to or further from the hip to the distance
    the smoothed angle gives; a planted foot (``contacts``, the base's) keeps
    its place seen from above and rises or sinks instead. The knee is solved
    again and the foot follows the ankle.

    Parameters
    ----------
    points, base : ndarray of shape (n_frames, n_joints, 3)
    contacts : dict of {"Left", "Right"} to ndarray of shape (n_frames,) of bool, optional

    Returns
    -------
    ndarray of the same shape
    """
    out = points.copy()
    if points.shape[0] < 3:
        return out
    roles = roles_of(skeleton, points[0])
    for side in ("left", "right"):
        hip, knee, ankle = roles.require(*(f"{side}_{p}" for p in ("hip", "knee", "ankle")),
                                         purpose="to clean up the feet")
        base_speed = np.abs(np.diff(joint_angle(base, hip, knee, ankle))).max()
        angle = joint_angle(points, hip, knee, ankle)
        limited = _rate_limited(angle, KNEE_SPEED_MARGIN * base_speed * 0.999)
        changed = np.abs(limited - angle) > 1e-9
        if not changed.any():
            continue
        l1, l2 = np.linalg.norm(skeleton.offsets[knee]), np.linalg.norm(skeleton.offsets[ankle])
        reach = np.sqrt(l1 ** 2 + l2 ** 2 - 2 * l1 * l2 * np.cos(np.radians(limited)))
        foot = [ankle] + skeleton.descendants(ankle)
        lowest = points[:, ankle] if ground is None else _above_ground(points, ankle, foot, points[:, ankle], ground)
        flat = points[:, ankle] - points[:, hip]
        flat[:, 1] = 0.0
        size = np.linalg.norm(flat, axis=-1)
        # A swinging foot keeps its height and moves nearer or further; a planted one keeps its place
        # on the ground and rises or sinks (never below the ground).
        drop = np.maximum(np.minimum(lowest[:, 1] - points[:, hip, 1], 0.0), -reach)
        swing = points[:, hip] + flat * (np.sqrt(np.maximum(reach ** 2 - drop ** 2, 0.0))
                                         / np.maximum(size, 1e-300))[:, None]
        swing[:, 1] = points[:, hip, 1] + drop
        planted = points[:, ankle].copy()
        planted[:, 1] = np.maximum(points[:, hip, 1] - np.sqrt(np.maximum(reach ** 2 - size ** 2, 0.0)), lowest[:, 1])
        on = np.zeros(points.shape[0], dtype=bool) if contacts is None else contacts[side.capitalize()]
        # Where rising or sinking cannot give the distance (the ground is in the way), the planted foot slides.
        stuck = np.abs(np.linalg.norm(planted - points[:, hip], axis=-1) - reach) > 1e-6 * (l1 + l2)
        goal = np.where((on & ~stuck)[:, None], planted, swing)
        goal = np.where(changed[:, None], goal, points[:, ankle])
        new_knee, new_ankle = _two_bone(points[:, hip], points[:, knee], points[:, ankle], goal, l1, l2, reach=1.0)
        out[:, knee] = new_knee
        out[:, foot] = points[:, foot] + (new_ankle - points[:, ankle])[:, None]
    return out
