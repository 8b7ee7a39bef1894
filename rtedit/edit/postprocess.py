"""Post-processing of an edited skeletal motion (the paper's 6.9), and the way
back from edited joint positions to a Motion in the file's own frame.

Order: put back the base's horizontal root path; low-pass filter the
edit's change (zero-phase Butterworth on the result minus the base); restore bone lengths; foot clean-up (on unless
turned off): pin the feet during the base's contacts and keep them above
the base's ground with two-joint IK; fit joint rotations (points
inverse, twist from the base); turn back to the base's facing; put back
frames that preparation left out (a CMU reference pose), unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtedit.motion import facing as facing_mod
from rtedit.edit.foot_cleanup import clean_feet
from rtedit.motion.contacts import foot_contacts, foot_quality, foot_slide
from rtedit.motion.filtering import lowpass
from rtedit.motion.kinematics import body_height, bone_lengths, positions, restore_bone_lengths, rigid_bones
from rtedit.motion.motion import Motion, concatenate
from rtedit.motion.points_inverse import rotations_from_positions


@dataclass(frozen=True)
class PostOptions:
    """Which post-processing steps run.

    Attributes
    ----------
    filter : bool
        Zero-phase 4th-order Butterworth low-pass on the edit's change to the joint positions.
    cutoff : float
        Filter cutoff in Hz (default 6).
    bone_lengths : bool
        Restore the skeleton's bone lengths (point data).
    foot_ik : bool
        Foot clean-up (on by default): pin the feet during the base's
        contacts and keep them above its ground.
    """

    filter: bool = True
    cutoff: float = 6.0
    bone_lengths: bool = True
    foot_ik: bool = True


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
    body = body_height(sk, base_points)  # one scale for the base's slide and the result's
    report = {"bone_length_error_before": bone_length_error(sk, points),
              "foot_slide_base": foot_slide(sk, base_points, fps, contacts, body)}
    if options.filter:
        # Filter what the edit changed, not the base: its own detail (foot strikes) and its path stay exact,
        # and frames the edit left alone come out unchanged.
        points = base_points + lowpass(points - base_points, fps, options.cutoff)
    if options.bone_lengths:
        points = restore_bone_lengths(sk, points)
    report["foot_slide_before"] = foot_slide(sk, points, fps, contacts, body)
    if options.foot_ik:
        points = clean_feet(sk, points, base_points, contacts, fps)
    motion = rotations_from_positions(points, reference)
    final = positions(motion)
    report["foot_slide_after"] = foot_slide(sk, final, fps, contacts, body)
    report["foot_clean_up"] = options.foot_ik
    report["feet"] = foot_quality(sk, base_points, final, fps)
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
