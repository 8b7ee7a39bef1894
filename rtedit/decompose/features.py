"""Motions as feature matrices, with the way back to something drawable.

Everything the method does works on "frames x dims"; a :class:`FeatureData`
remembers how its matrix was made (skeleton and representation, or
markers / particles) so any row can be turned back into a motion.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rtedit.errors import MotionError
from rtedit.motion.motion import Motion
from rtedit.motion.point_motion import PointMotion
from rtedit.motion import representations


@dataclass(frozen=True, eq=False)
class FeatureData:
    """A feature matrix and how to decode it.

    Parameters
    ----------
    x : ndarray of shape (n_frames, n_dims)
    representation : str
        ``points``, ``quaternions``, ``euler``, ``expmap`` for skeletons;
        ``markers`` for point data; ``raw`` for a bare matrix.
    reference : Motion or PointMotion or None
        The (joined) motion ``x`` was made from; skeletal decoding takes
        what ``x`` lacks (root path, twist) from it.
    frame_ranges : tuple of (start, stop)
        Where each joined clip lies in the rows of ``x``.
    names : tuple of str
        One label per clip.
    clips : tuple of PreparedClip
        For joined skeletal data: what preparation did to each clip.
    """

    x: np.ndarray
    representation: str = "raw"
    reference: object = None
    frame_ranges: tuple = ()
    names: tuple = ()
    clips: tuple = ()

    def __post_init__(self):
        x = np.asarray(self.x, dtype=np.float64)
        if x.ndim != 2 or x.shape[0] < 2:
            raise MotionError(f"need a (frames, dims) matrix with at least two frames, got shape {x.shape}")
        if not np.all(np.isfinite(x)):
            raise MotionError("the feature matrix holds NaN or infinite values (fill marker gaps first)")
        x.setflags(write=False)
        object.__setattr__(self, "x", x)
        if not self.frame_ranges:
            object.__setattr__(self, "frame_ranges", ((0, x.shape[0]),))
        if not self.names:
            object.__setattr__(self, "names", tuple(f"clip {i + 1}" for i in range(len(self.frame_ranges))))

    @property
    def n_frames(self) -> int:
        return self.x.shape[0]

    @property
    def fps(self) -> float:
        return getattr(self.reference, "fps", 1.0)

    def decode(self, x: np.ndarray):
        """Turn a feature matrix with this data's columns back into a motion.

        ``x`` may cover all frames or any ``frame_ranges`` entry's length
        starting at 0 (then it is decoded against the reference's first
        frames of the same count).
        """
        x = np.asarray(x, dtype=np.float64)
        if self.representation == "raw":
            return x
        ref = self.reference
        if x.shape[0] != ref.n_frames:
            raise MotionError(f"{x.shape[0]} frames to decode against a reference of {ref.n_frames}")
        if self.representation == "markers":
            return replace(ref, positions=x.reshape(x.shape[0], -1, 3))
        return representations.get(self.representation).decode(x, ref)

    def positions(self, x: np.ndarray) -> np.ndarray:
        """Global positions (frames, points or joints, 3) of a feature matrix (no inverse kinematics
        for points: the positions are read straight from ``x``)."""
        x = np.asarray(x, dtype=np.float64)
        if self.representation == "markers":
            return x.reshape(x.shape[0], -1, 3)
        if self.representation == "points":
            return representations.Points().global_positions(x, self.reference)
        from rtedit.motion.kinematics import positions
        return positions(self.decode(x))


def fill_gaps(points: np.ndarray) -> np.ndarray:
    """Linearly interpolate NaN samples of every coordinate over time (ends held).

    Points without gaps are not copied: an array with no NaN comes back as it was given.
    """
    given = np.asarray(points, dtype=np.float64)
    gappy = np.flatnonzero(np.isnan(given.reshape(given.shape[0], -1)).any(axis=0))
    if gappy.size == 0:
        return given
    p = np.array(given)
    flat = p.reshape(p.shape[0], -1)
    t = np.arange(p.shape[0])
    for c in gappy:
        bad = np.isnan(flat[:, c])
        if bad.all():
            raise MotionError(f"point {c // 3 + 1} is never seen")
        flat[bad, c] = np.interp(t[bad], t[~bad], flat[~bad, c])
    return flat.reshape(p.shape)


def features(data, representation: str = "points") -> FeatureData:
    """Make :class:`FeatureData` from a Motion, a PointMotion, a matrix or FeatureData."""
    if isinstance(data, FeatureData):
        return data
    if isinstance(data, Motion):
        rep = representations.get(representation)
        return FeatureData(rep.encode(data), rep.name, data)
    if isinstance(data, PointMotion):
        pos = fill_gaps(data.positions)
        filled = data if pos is data.positions else replace(data, positions=pos)
        return FeatureData(pos.reshape(pos.shape[0], -1), "markers", filled)
    return FeatureData(np.asarray(data, dtype=np.float64), "raw")
