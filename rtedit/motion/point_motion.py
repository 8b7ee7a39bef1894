"""Motions of points without a hierarchy: face markers and particles."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rtedit.errors import MotionError


@dataclass(frozen=True, eq=False)
class PointMotion:
    """Positions of markers or particles over time.

    Parameters
    ----------
    positions : ndarray of shape (n_frames, n_points, 3)
        May hold NaN where a marker was not seen (C3D, TRC gaps).
    fps : float
    names : tuple of str, optional
        One per point; default ``P1, P2, ...``.
    regions : dict of str to tuple of int, optional
        Named groups of point indices (mouth, eyebrows, ...).
    units : str
        Length unit of ``positions`` as the file states it (``"mm"``,
        ``"m"``, ...), or ``"unknown"``.
    kind : str
        ``"markers"`` or ``"particles"``.
    """

    positions: np.ndarray
    fps: float
    names: tuple = None
    regions: dict = field(default_factory=dict)
    units: str = "unknown"
    kind: str = "markers"

    def __post_init__(self):
        p = np.array(self.positions, dtype=np.float64)
        if p.ndim != 3 or p.shape[2] != 3:
            raise MotionError(f"positions must have shape (frames, points, 3), got {p.shape}")
        if not (np.isfinite(self.fps) and self.fps > 0):
            raise MotionError(f"frame rate must be positive, got {self.fps}")
        p.setflags(write=False)
        names = tuple(self.names) if self.names is not None else tuple(f"P{i + 1}" for i in range(p.shape[1]))
        if len(names) != p.shape[1]:
            raise MotionError(f"{len(names)} names for {p.shape[1]} points")
        regions = {}
        for key, idx in dict(self.regions).items():
            idx = tuple(int(i) for i in np.asarray(idx).reshape(-1))
            if any(i < 0 or i >= p.shape[1] for i in idx):
                raise MotionError(f"region {key!r} names a point index outside 0..{p.shape[1] - 1}")
            regions[str(key)] = idx
        object.__setattr__(self, "positions", p)
        object.__setattr__(self, "fps", float(self.fps))
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "regions", regions)

    @property
    def n_frames(self) -> int:
        return self.positions.shape[0]

    @property
    def n_points(self) -> int:
        return self.positions.shape[1]

    @property
    def duration(self) -> float:
        return (self.n_frames - 1) / self.fps
