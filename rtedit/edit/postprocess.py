"""Post-processing of an edited skeletal motion (the paper's 6.9), and the way
back from edited joint positions to a Motion in the file's own frame.

Order: put back the base's horizontal root path; low-pass filter
(zero-phase Butterworth); restore bone lengths; optionally pin the feet
during the base's contacts with two-joint IK; fit joint rotations (points
inverse, twist from the base); turn back to the base's facing; put back
frames that preparation left out (a CMU reference pose), unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtedit.motion import facing as facing_mod
from rtedit.motion.contacts import SIDES, foot_contacts, foot_slide
from rtedit.motion.filtering import lowpass
from rtedit.motion.kinematics import body_path, bone_lengths, positions, restore_bone_lengths, rigid_bones
from rtedit.motion.motion import Motion, concatenate
from rtedit.motion.points_inverse import rotations_from_positions
from rtedit.motion.roles import roles_of


@dataclass(frozen=True)
class PostOptions:
    """Which post-processing steps run.

    Attributes
    ----------
    filter : bool
        Zero-phase 4th-order Butterworth low-pass on joint positions.
    cutoff : float
        Filter cutoff in Hz (default 6).
    bone_lengths : bool
        Restore the skeleton's bone lengths (point data).
    foot_ik : bool
        Pin the feet during the base's contacts.
    """

    filter: bool = True
    cutoff: float = 6.0
    bone_lengths: bool = True
    foot_ik: bool = False


def _two_bone(hip, knee, ankle, target, l1, l2):
    """New knee positions reaching ``target``, the knee kept on its side of the hip-target line."""
    d_vec = target - hip
    d = np.linalg.norm(d_vec, axis=-1, keepdims=True)
    u = d_vec / np.maximum(d, 1e-12)
    d = np.clip(d, abs(l1 - l2) + 1e-9, 0.9999 * (l1 + l2))
    pole = knee - hip
    pole = pole - np.sum(pole * u, -1, keepdims=True) * u
    pole /= np.maximum(np.linalg.norm(pole, axis=-1, keepdims=True), 1e-12)
    cos_a = (l1 ** 2 + d ** 2 - l2 ** 2) / (2 * l1 * d)
    a = np.arccos(np.clip(cos_a, -1, 1))
    return hip + l1 * (np.cos(a) * u + np.sin(a) * pole), hip + d * u


def pin_feet(skeleton, points: np.ndarray, contacts: dict[str, np.ndarray], fps: float,
             blend_s: float = 0.1) -> np.ndarray:
    """Hold each foot still during its contacts by two-joint IK on the leg.

    Each contact segment's ankle is pinned at its mean position over the
    segment; the IK weight ramps in and out over ``blend_s`` seconds.

    Parameters
    ----------
    points : ndarray of shape (n_frames, n_joints, 3)

    Returns
    -------
    ndarray of the same shape
    """
    out = points.copy()
    ramp = max(1, int(round(blend_s * fps)))
    for side in SIDES:
        hip, knee, ankle = roles_of(skeleton, points[0]).require(
            *(f"{side.lower()}_{p}" for p in ("hip", "knee", "ankle")), purpose="to pin the feet (--foot-ik)")
        c = contacts[side]
        if not c.any():
            continue
        target = points[:, ankle].copy()
        edges = np.flatnonzero(np.diff(np.r_[0, c.astype(int), 0]))
        for s, e in zip(edges[::2], edges[1::2]):
            target[s:e] = points[s:e, ankle].mean(axis=0)
            # Outside the contact, ramp from the pinned position back to the free foot.
            target[max(0, s - ramp):s] = target[s]
            target[e:e + ramp] = target[e - 1]
        on = np.flatnonzero(c)
        frames = np.arange(c.size)
        nearest = np.clip(np.searchsorted(on, frames), 1, on.size - 1) if on.size > 1 else np.zeros_like(frames)
        distance = np.minimum(np.abs(frames - on[nearest]), np.abs(frames - on[np.maximum(nearest - 1, 0)]))
        weight = np.where(distance <= ramp, 0.5 + 0.5 * np.cos(np.pi * distance / (ramp + 1)), 0.0)
        goal = points[:, ankle] + weight[:, None] * (target - points[:, ankle])
        l1 = np.linalg.norm(skeleton.offsets[knee])
        l2 = np.linalg.norm(skeleton.offsets[ankle])
        new_knee, new_ankle = _two_bone(points[:, hip], points[:, knee], points[:, ankle], goal, l1, l2)
        shift = new_ankle - points[:, ankle]
        out[:, knee] = new_knee
        for j in [ankle] + skeleton.descendants(ankle):
            out[:, j] = points[:, j] + shift
    return out


def bone_length_error(skeleton, points: np.ndarray) -> float:
    """Largest relative deviation of any bone from its skeleton length."""
    rest = np.linalg.norm(skeleton.offsets, axis=-1)
    ok = (rest > 1e-9) & rigid_bones(skeleton)
    got = bone_lengths(skeleton, points)
    return float(np.max(np.abs(got[:, ok] - rest[ok]) / rest[ok])) if ok.any() else 0.0


@dataclass(frozen=True)
class Finished:
    """A post-processed result and what post-processing measured."""

    motion: Motion
    points: np.ndarray
    report: dict


def finish(points: np.ndarray, reference: Motion, options: PostOptions, *,
           contacts_from: np.ndarray | None = None) -> Finished:
    """Post-process edited global joint positions and fit joint rotations.

    Parameters
    ----------
    points : ndarray of shape (n_frames, n_joints, 3)
        Edited global positions in the prepared (facing-normalised) frame,
        with the base's horizontal root path already in place.
    reference : Motion
        The prepared base motion on the same frames (twist, skeleton).
    contacts_from : ndarray of shape (n_frames, n_joints, 3), optional
        Positions whose foot contacts the feet are pinned to (the base's);
        default ``positions(reference)``.
    """
    sk = reference.skeleton
    fps = reference.fps
    base_points = positions(reference) if contacts_from is None else contacts_from
    contacts = foot_contacts(sk, base_points, fps)
    report = {"bone_length_error_before": bone_length_error(sk, points),
              "foot_slide_base": foot_slide(sk, base_points, fps, contacts)}
    if options.filter:
        # Filter the pose, not the base's root path, which is put back exactly.
        path = body_path(reference) * np.array([1.0, 0.0, 1.0])
        points = lowpass(points - path[:, None], fps, options.cutoff) + path[:, None]
    if options.bone_lengths:
        points = restore_bone_lengths(sk, points)
    report["foot_slide_before"] = foot_slide(sk, points, fps, contacts)
    if options.foot_ik:
        points = pin_feet(sk, points, contacts, fps)
    motion = rotations_from_positions(points, reference)
    final = positions(motion)
    report["foot_slide_after"] = foot_slide(sk, final, fps, contacts)
    report["bone_length_error_after"] = bone_length_error(sk, final)
    return Finished(motion, final, report)


def to_file_frame(motion: Motion, clip) -> Motion:
    """Undo preparation: turn back to the clip's facing and put back left-out frames.

    Parameters
    ----------
    motion : Motion
        On the prepared clip's frames.
    clip : PreparedClip
    """
    turned = facing_mod.turn(motion, -clip.turned_by, pivot=clip.motion.root_positions[0])
    parts = []
    if clip.start > 0:
        parts.append(clip.original.frames(0, clip.start))
    parts.append(turned.replace(skeleton=clip.original.skeleton))
    if clip.stop < clip.original.n_frames:
        parts.append(clip.original.frames(clip.stop, clip.original.n_frames))
    return concatenate(parts) if len(parts) > 1 else parts[0]
