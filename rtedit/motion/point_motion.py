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
        ``"m"``, ... see :mod:`rtedit.motion.units`), or ``"unknown"``.
    kind : str
        ``"markers"`` or ``"particles"``.
    attributes : dict of str to ndarray of shape (n_frames, n_points), optional
        Per-point values over time besides the position (particles:
        ``temperature`` in kelvin, ``age`` in seconds), stored as float32
        (what point caches hold) and read-only.
    ids : ndarray of shape (n_points,) of int, optional
        A distinct identity per point (particles are matched across files
        by it); default ``0 .. n_points - 1``.
    alive : ndarray of shape (n_frames, n_points) of bool, optional
        Which points exist in which frame (particles born and dying);
        ``None`` (the default) when every point exists in every frame.
        Where a point does not exist its position is still defined (see
        :func:`fill_absent`), so the data stay a plain (frames, points, 3)
        array for the decomposition.
    """

    positions: np.ndarray
    fps: float
    names: tuple = None
    regions: dict = field(default_factory=dict)
    units: str = "unknown"
    kind: str = "markers"
    attributes: dict = field(default_factory=dict)
    ids: np.ndarray = None
    alive: np.ndarray = None

    def __post_init__(self):
        p = _frozen(self.positions, np.float64)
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
        n_frames, n_points = p.shape[:2]
        attributes = {}
        for key, values in dict(self.attributes).items():
            a = _frozen(values, np.float32)
            if a.shape != (n_frames, n_points):
                raise MotionError(f"attribute {key!r} must have shape (frames, points) = {(n_frames, n_points)}, "
                                  f"got {a.shape}")
            if not np.isfinite(a).all():
                raise MotionError(f"attribute {key!r} must be finite")
            a.setflags(write=False)
            attributes[str(key)] = a
        object.__setattr__(self, "attributes", attributes)
        if self.ids is None:
            ids = np.arange(n_points, dtype=np.int64)
        else:
            raw = np.asarray(self.ids)
            if raw.shape != (n_points,) or (n_points and raw.dtype.kind not in "iu"):
                raise MotionError(f"ids must be {n_points} integers (one per point), got {raw.dtype} {raw.shape}")
            ids = raw.astype(np.int64)
            if len(np.unique(ids)) != n_points:
                raise MotionError("ids must be distinct: two points have the same id")
        ids.setflags(write=False)
        object.__setattr__(self, "ids", ids)
        if self.alive is not None:
            alive = np.array(self.alive, dtype=bool)
            if alive.shape != (n_frames, n_points):
                raise MotionError(f"alive must have shape (frames, points) = {(n_frames, n_points)}, "
                                  f"got {alive.shape}")
            if alive.all():
                alive = None
            else:
                alive.setflags(write=False)
            object.__setattr__(self, "alive", alive)

    @property
    def n_frames(self) -> int:
        return self.positions.shape[0]

    @property
    def n_points(self) -> int:
        return self.positions.shape[1]

    @property
    def duration(self) -> float:
        return (self.n_frames - 1) / self.fps

    @property
    def alive_mask(self) -> np.ndarray:
        """``alive`` as an array, all true when every point exists in every frame."""
        return np.ones((self.n_frames, self.n_points), dtype=bool) if self.alive is None else self.alive

    def lifetimes(self) -> tuple:
        """``(birth, death)``: per point the first and the last frame it exists in (-1 for both if never)."""
        a = self.alive_mask
        seen = a.any(axis=0)
        birth = np.where(seen, a.argmax(axis=0), -1)
        death = np.where(seen, self.n_frames - 1 - a[::-1].argmax(axis=0), -1)
        return birth, death


def _frozen(values, dtype) -> np.ndarray:
    """``values`` as a new array of ``dtype`` (made read-only by the caller), or ``values`` itself
    when it already is one that nothing can change: read-only, and read-only all the way down its
    bases (another PointMotion's arrays; the synthesised explosion's), so large data are not copied."""
    a = values
    while isinstance(a, np.ndarray) and not a.flags.writeable:
        if a.base is None:
            return values if values.dtype == dtype else np.array(values, dtype=dtype)
        a = a.base
    return np.array(values, dtype=dtype)


def fill_absent(positions: np.ndarray, alive: np.ndarray) -> np.ndarray:
    """Positions for the frames where a point does not exist.

    Before its birth (first frame alive) a point sits at its birth position,
    after its death (last frame alive) at its last position, and through a
    gap between two lives it moves in a straight line from where it was last
    seen to where it is seen again. A point that never exists keeps the
    positions it has.

    Parameters
    ----------
    positions : ndarray of shape (n_frames, n_points, k) or (n_frames, n_points)
        Values where ``alive``; anything (NaN) elsewhere.
    alive : ndarray of shape (n_frames, n_points) of bool

    Returns
    -------
    ndarray
        A new float64 array, equal to ``positions`` where ``alive``.
    """
    pos = np.array(positions, dtype=np.float64)
    fill_absent_in_place([pos], alive)
    return pos


def fill_absent_in_place(arrays: list, alive: np.ndarray) -> None:
    """:func:`fill_absent` on each of ``arrays`` (float, shape (n_frames, n_points, ...)) in place,
    the frames before and after each absence found once for all of them."""
    alive = np.asarray(alive, dtype=bool)
    n_frames = alive.shape[0]
    cols = np.flatnonzero(~alive.all(axis=0) & alive.any(axis=0))  # points absent somewhere, seen somewhere
    if n_frames == 0 or len(cols) == 0:
        return
    sub = alive[:, cols]
    frames = np.arange(n_frames)[:, None]
    # per absent sample: the frame of the life before it and of the one after it
    last = np.maximum.accumulate(np.where(sub, frames, -1), axis=0)
    nxt = np.minimum.accumulate(np.where(sub, frames, n_frames)[::-1], axis=0)[::-1]
    f, c = np.nonzero(~sub)
    lo, hi = last[f, c], nxt[f, c]
    lo, hi = np.where(lo >= 0, lo, hi), np.where(hi < n_frames, hi, lo)
    w = np.clip((f - lo) / np.maximum(hi - lo, 1), 0.0, 1.0)  # 0 before a birth, 1 after a death
    p = cols[c]
    for a in arrays:
        ww = w.reshape(w.shape + (1,) * (a.ndim - 2))  # float64 weights: float32 data round once
        a[f, p] = (1 - ww) * a[lo, p] + ww * a[hi, p]
