"""Preparing several motions for one joined decomposition (the paper's 6.2-6.3).

By default, each step switchable: leave out a leading reference pose (CMU
clips start with one); resample every clip to the base (first) clip's frame
rate; retarget the other clips onto the base skeleton (their joint rotations
on the base's bone offsets, root path scaled by leg length), so differing
proportions do not become a component; turn every clip to face +Z, for the
whole clip or frame by frame for clips that turn while they move (without
this a component captures the turn and the result moonwalks).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtedit.decompose.features import FeatureData
from rtedit.errors import MotionError
from rtedit.motion import facing as facing_mod
from rtedit.motion.checks import leading_rest_pose
from rtedit.motion.contacts import leg_length
from rtedit.motion.motion import Motion, concatenate
from rtedit.motion.retarget import rest_direction_gap, retarget_by_roles
from rtedit.motion import representations

TURNING_CLIP_DEG = 90.0  # a clip whose heading spans more than this is turned frame by frame


@dataclass(frozen=True, eq=False)
class PreparedClip:
    """One clip as it went into a joined decomposition.

    Attributes
    ----------
    original : Motion
        The clip as loaded.
    motion : Motion
        The prepared clip (the rows of the joined matrix).
    start : int
        First frame of ``original`` that was used (after a dropped reference
        pose and a chosen range).
    stop : int
        One past the last frame of ``original`` that was used.
    turned_by : ndarray of shape (n_frames,)
        Radians each prepared frame was turned about the vertical axis.
    per_frame_facing : bool
    """

    original: Motion
    motion: Motion
    start: int
    stop: int
    turned_by: np.ndarray
    per_frame_facing: bool


REST_DIRECTION_TOLERANCE = 1.0
"""Degrees between two skeletons' rest bones below which copying rotations keeps the bones' directions."""


def retarget(motion: Motion, base: Motion) -> Motion:
    """``motion`` on ``base``'s skeleton.

    On a skeleton of the same topology (joint names and tree) whose rest
    bones point the same way (within :data:`REST_DIRECTION_TOLERANCE`) the
    joint rotations are copied and the root path is scaled by the ratio of
    leg lengths so that the feet keep their contact with the ground. On
    another skeleton, or one whose rest bones point otherwise (two CMU
    subjects: up to 12 degrees), the motion is retargeted through joint roles
    (:func:`rtedit.motion.retarget.retarget_by_roles`): each role bone points
    as the source's, the pelvis's path is scaled by the ratio of leg lengths.

    Raises
    ------
    RetargetError
        When the skeletons differ and share too few joint roles.
    """
    if base.skeleton.same_topology(motion.skeleton) is not None:
        return retarget_by_roles(motion, base)
    if rest_direction_gap(base.skeleton, motion.skeleton) > REST_DIRECTION_TOLERANCE:
        return retarget_by_roles(motion, base, keep_source_rotations=True)
    scale = leg_length(base.skeleton) / leg_length(motion.skeleton)
    tr = np.broadcast_to(base.skeleton.offsets, motion.translations.shape).copy()
    has_pos = base.skeleton.has_position
    tr[:, has_pos] = motion.translations[:, has_pos] * scale
    return motion.replace(skeleton=base.skeleton, translations=tr)


def prepare_clip(motion: Motion, base: Motion | None, *, frames: tuple[int, int] | None = None,
                 drop_rest_pose: bool = True, resample: bool = True, retarget_to_base: bool = True,
                 facing: str = "auto") -> PreparedClip:
    """Prepare one clip; ``base`` is ``None`` for the base clip itself.

    Parameters
    ----------
    frames : (start, stop), optional
        Use only these frames of the clip (half-open, the file's numbering).
    facing : {"auto", "clip", "frame", "none"}
        ``auto`` turns frame by frame when the clip's heading spans more than
        90 degrees, else the whole clip by one angle.
    """
    start, stop = 0, motion.n_frames
    if frames is not None:
        start, stop = frames
        if not (0 <= start < stop <= motion.n_frames):
            raise MotionError(f"frame range {start}:{stop} is outside the clip's 0:{motion.n_frames}")
    if drop_rest_pose and start == 0 and leading_rest_pose(motion):
        start = 1
    m = motion.frames(start, stop)
    if base is not None:
        if resample and abs(m.fps - base.fps) > 1e-9 * base.fps:
            m = m.resample(base.fps)
        if retarget_to_base:
            m = retarget(m, base)
    if facing not in ("auto", "clip", "frame", "none"):
        raise MotionError(f"facing must be auto, clip, frame or none, not {facing!r}")
    per_frame = facing == "frame"
    if facing == "auto":
        per_frame = np.degrees(np.ptp(facing_mod.headings(m))) > TURNING_CLIP_DEG
    if facing == "none":
        turned = m, np.zeros(m.n_frames)
    else:
        turned = facing_mod.face(m, 0.0, per_frame=per_frame)
    return PreparedClip(motion, turned[0], start, stop, turned[1], bool(per_frame))


def join(motions: list[Motion], *, representation: str = "points", names: tuple | None = None,
         ranges: list | None = None, drop_rest_pose: bool = True, resample: bool = True,
         retarget_to_base: bool = True, facing: str = "auto") -> FeatureData:
    """Prepare and stack motions of one topology into one feature matrix.

    The first motion is the base: the others are resampled to its frame
    rate and retargeted onto its skeleton.

    Parameters
    ----------
    ranges : list of (start, stop) or None, optional
        A frame range per motion (``None`` for the whole clip).
    """
    if not motions:
        raise MotionError("nothing to join")
    ranges = list(ranges) if ranges is not None else [None] * len(motions)
    clips: list[PreparedClip] = []
    for k, m in enumerate(motions):
        base = clips[0].motion if clips else None
        if base is not None and not retarget_to_base:
            diff = base.skeleton.same_topology(m.skeleton)
            if diff is not None:
                raise MotionError(f"motion {k + 1} has another topology: {diff}")
        clips.append(prepare_clip(m, base, frames=ranges[k], drop_rest_pose=drop_rest_pose, resample=resample,
                                  retarget_to_base=retarget_to_base, facing=facing))
    rep = representations.get(representation)
    blocks = rep.encode_many([c.motion for c in clips])
    bounds = np.cumsum([0] + [b.shape[0] for b in blocks])
    frame_ranges = tuple((int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:]))
    joined = concatenate([c.motion for c in clips]) if len(clips) > 1 else clips[0].motion
    names = tuple(names) if names is not None else tuple(f"motion {i + 1}" for i in range(len(clips)))
    return FeatureData(np.concatenate(blocks), rep.name, joined, frame_ranges, names, tuple(clips))
