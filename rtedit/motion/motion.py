"""Skeletal motion: a skeleton plus per-frame local joint transforms."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtedit.errors import MotionError
from rtedit.motion import quaternion as quat
from rtedit.motion.skeleton import Skeleton
from rtedit.motion.units import UNKNOWN, check_units


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=np.float64)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Motion:
    """An immutable skeletal motion.

    Parameters
    ----------
    skeleton : Skeleton
    rotations : ndarray of shape (n_frames, n_joints, 4)
        Local joint rotations, unit quaternions ``(w, x, y, z)``.
    translations : ndarray of shape (n_frames, n_joints, 3)
        Local joint translations relative to the parent. For joints with
        position channels these are the channel values; for the others they
        equal the rest offset on every frame.
    fps : float
        Frames per second.
    frame_time : str, optional
        The frame time as the file wrote it (``"0.0083333"``), kept so that
        writing the motion back gives the same text; dropped when the frame
        rate changes. ``None``: ``1 / fps``.
    units : str
        Length unit of the offsets and translations (:mod:`rtedit.motion.units`):
        ``"cm"``, ``"5.7 cm"``, ... or ``"unknown"``. BVH states none: its
        reader guesses one from the body's height.
    """

    skeleton: Skeleton
    rotations: np.ndarray
    translations: np.ndarray
    fps: float
    frame_time: str | None = None
    units: str = UNKNOWN

    def __post_init__(self):
        r = _readonly(self.rotations)
        t = _readonly(self.translations)
        j = self.skeleton.n_joints
        if r.ndim != 3 or r.shape[1:] != (j, 4):
            raise MotionError(f"rotations must have shape (frames, {j}, 4), got {r.shape}")
        if t.shape != r.shape[:2] + (3,):
            raise MotionError(f"translations must have shape {r.shape[:2] + (3,)}, got {t.shape}")
        if not (np.isfinite(self.fps) and self.fps > 0):
            raise MotionError(f"frame rate must be positive, got {self.fps}")
        object.__setattr__(self, "rotations", r)
        object.__setattr__(self, "translations", t)
        object.__setattr__(self, "fps", float(self.fps))
        object.__setattr__(self, "units", check_units(self.units))

    @classmethod
    def from_rotations(cls, skeleton: Skeleton, rotations: np.ndarray,
                       root_positions: np.ndarray, fps: float) -> "Motion":
        """A motion whose only moving translation is the root's.

        Parameters
        ----------
        rotations : ndarray of shape (n_frames, n_joints, 4)
        root_positions : ndarray of shape (n_frames, 3)
        """
        rotations = np.asarray(rotations, dtype=np.float64)
        t = np.broadcast_to(skeleton.offsets, rotations.shape[:2] + (3,)).copy()
        t[:, 0] = root_positions
        return cls(skeleton, rotations, t, fps)

    @property
    def n_frames(self) -> int:
        return self.rotations.shape[0]

    @property
    def duration(self) -> float:
        """Seconds from the first to the last frame."""
        return (self.n_frames - 1) / self.fps

    @property
    def root_positions(self) -> np.ndarray:
        """ndarray of shape (n_frames, 3): the root joint's translation."""
        return self.translations[:, 0]

    def replace(self, **changes) -> "Motion":
        """A copy with some fields replaced (arrays are validated again)."""
        fields = dict(skeleton=self.skeleton, rotations=self.rotations,
                      translations=self.translations, fps=self.fps, frame_time=self.frame_time,
                      units=self.units)
        fields.update(changes)
        if "fps" in changes and "frame_time" not in changes and float(changes["fps"]) != self.fps:
            fields["frame_time"] = None
        return Motion(**fields)

    def frames(self, start: int | None = None, stop: int | None = None) -> "Motion":
        """Frames ``start:stop`` (half-open, Python slice rules)."""
        sl = slice(start, stop)
        if len(range(*sl.indices(self.n_frames))) == 0:
            raise MotionError(f"frame range {start}:{stop} is empty for a motion of {self.n_frames} frames")
        return self.replace(rotations=self.rotations[sl], translations=self.translations[sl])

    def __getitem__(self, key) -> "Motion":
        if not isinstance(key, slice) or key.step not in (None, 1):
            raise TypeError("motions are sliced by contiguous frame ranges, e.g. motion[10:50]")
        return self.frames(key.start, key.stop)

    def resample(self, fps: float) -> "Motion":
        """The motion sampled at another frame rate over the same duration.

        Rotations are interpolated by slerp, translations linearly.
        """
        fps = float(fps)
        if not (np.isfinite(fps) and fps > 0):
            raise MotionError(f"frame rate must be positive, got {fps}")
        if abs(fps - self.fps) < 1e-9 * self.fps:
            return self
        n = max(1, int(round(self.duration * fps)) + 1)
        return self.sample(np.arange(n) * (self.fps / fps)).replace(fps=fps)

    def sample(self, frames: np.ndarray) -> "Motion":
        """The motion at fractional frame numbers (a time warp), same frame rate.

        Parameters
        ----------
        frames : ndarray of shape (n,)
            Frame numbers, clipped to ``[0, n_frames - 1]``; rotations are
            interpolated by slerp, translations linearly.
        """
        src = np.clip(np.asarray(frames, dtype=np.float64), 0, self.n_frames - 1)
        i0 = np.floor(src).astype(int)
        i1 = np.minimum(i0 + 1, self.n_frames - 1)
        a = (src - i0)[:, None]
        rot = quat.slerp(self.rotations[i0], self.rotations[i1], np.broadcast_to(a, (src.size, self.skeleton.n_joints)))
        tr = self.translations[i0] * (1 - a[..., None]) + self.translations[i1] * a[..., None]
        return self.replace(rotations=rot, translations=tr)


def concatenate(motions: list[Motion]) -> Motion:
    """Join motions of the same topology frame after frame.

    The result uses the first motion's skeleton and frame rate; all motions
    must share the frame rate (resample first).
    """
    if not motions:
        raise MotionError("nothing to concatenate")
    first = motions[0]
    for k, m in enumerate(motions[1:], start=1):
        diff = first.skeleton.same_topology(m.skeleton)
        if diff is not None:
            raise MotionError(f"motion {k + 1} has another topology: {diff}")
        if abs(m.fps - first.fps) > 1e-6 * first.fps:
            raise MotionError(f"motion {k + 1} runs at {m.fps:g} fps, motion 1 at {first.fps:g} fps; resample first")
    return Motion(first.skeleton,
                  np.concatenate([m.rotations for m in motions]),
                  np.concatenate([m.translations for m in motions]),
                  first.fps, first.frame_time, first.units)
