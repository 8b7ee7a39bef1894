"""Joining marker takes for one decomposition (faces: neutral + sad, neutral + sad + angry).

Takes join when they hold the same markers (the same names; a take that
lists them in another order is reordered to the base's, the first take's).
Each take is prepared, the skeletal join's counterpart:

- a chosen frame range is cut out (the rest is put back, unchanged, in
  outputs);
- resampled to the base's frame rate (linear) when it differs;
- when the markers have a ``stable`` region (rtedit's face layout does, and
  ``--stable-markers`` gives one), the head's rigid motion is taken off
  (:mod:`rtedit.face.head_motion`), every take brought into the base's head
  frame (one reference shape of the stable markers for all), and kept so
  that an output is put back in its own take's head motion;
- gaps are filled by linear interpolation over time.

Markers without a stable region (body markers, particles) are joined as they
are.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rtedit.decompose.features import FeatureData, fill_gaps
from rtedit.errors import MotionError
from rtedit.face.head_motion import STABLE_REGION, HeadMotion, estimate_head_motion
from rtedit.motion.point_motion import PointMotion


@dataclass(frozen=True, eq=False)
class PreparedTake:
    """One marker take as it went into a joined decomposition.

    Attributes
    ----------
    original : PointMotion
        The take as loaded (its markers in the base's order).
    motion : PointMotion
        The rows of the joined matrix: the used frames, resampled, in the
        head's frame, gaps filled.
    start, stop : int
        Frames of ``original`` used (half-open).
    head : HeadMotion or None
        The head motion taken off (on ``motion``'s frames), ``None`` when the
        markers have no stable region.
    resampled : bool
    """

    original: PointMotion
    motion: PointMotion
    start: int
    stop: int
    head: HeadMotion | None
    resampled: bool = False

    def restore(self, points: PointMotion) -> PointMotion:
        """Edited rows of this take back in the take's own terms.

        The head motion is put back (exactly the one taken off) and, unless
        the take was resampled, the frames outside the used range are put
        back unchanged, as loaded.
        """
        if points.n_frames != self.motion.n_frames:
            raise MotionError(f"{points.n_frames} frames to put back on a take of {self.motion.n_frames}")
        pos = points.positions if self.head is None else self.head.restore(points.positions)
        if not self.resampled and (self.start > 0 or self.stop < self.original.n_frames):
            o = self.original.positions
            pos = np.concatenate([o[:self.start], pos, o[self.stop:]])
        keep = self.original if not self.resampled else self.motion
        return replace(keep, positions=pos)


@dataclass(frozen=True, eq=False)
class MarkerData(FeatureData):
    """Joined marker takes: :class:`FeatureData` (``markers``) with the prepared takes.

    The ``reference`` is the joined takes in the head's frame; ``takes``
    holds one :class:`PreparedTake` per joined take, in the order of
    ``frame_ranges``.
    """

    takes: tuple = ()


def same_markers(base: PointMotion, take: PointMotion, name: str) -> PointMotion:
    """``take`` with its markers in ``base``'s order; one line naming the first marker that differs."""
    if take.names == base.names:
        return take
    mine, theirs = set(base.names), set(take.names)
    if mine == theirs and len(take.names) == len(base.names):
        order = [take.names.index(n) for n in base.names]
        return replace(take, positions=take.positions[:, order], names=base.names, regions=base.regions,
                       ids=take.ids[order])
    missing = [n for n in base.names if n not in theirs]
    extra = [n for n in take.names if n not in mine]
    what = (f"has no marker {missing[0]!r}" if missing else f"has a marker {extra[0]!r} the base has not")
    raise MotionError(f"{name} {what} ({take.n_points} markers against the base's {base.n_points}): "
                      "marker takes join only with the same markers (the same names)")


def _resampled(take: PointMotion, fps: float) -> PointMotion:
    n = int(np.floor(take.duration * fps + 1e-9)) + 1
    t_new = np.arange(n) / fps
    t_old = np.arange(take.n_frames) / take.fps
    flat = take.positions.reshape(take.n_frames, -1)
    out = np.empty((n, flat.shape[1]))
    for c in range(flat.shape[1]):
        col = flat[:, c]
        ok = ~np.isnan(col)
        out[:, c] = np.interp(t_new, t_old[ok], col[ok]) if ok.sum() >= 2 else np.nan
        if ok.sum() >= 2:  # a gap stays a gap
            gap = np.interp(t_new, t_old, (~ok).astype(float)) > 0.5
            out[gap, c] = np.nan
    return replace(take, positions=out.reshape(n, -1, 3), fps=fps)


def join_takes(takes, *, names: tuple | None = None, ranges=None, resample: bool = True,
               head_motion: bool = True) -> MarkerData:
    """Prepare and stack marker takes of the same markers into one ``markers`` feature matrix.

    Parameters
    ----------
    takes : sequence of PointMotion
        The first is the base.
    names : tuple of str, optional
        One per take (for messages and figures).
    ranges : list of (start, stop) or None, optional
        A frame range per take.
    resample : bool
        Resample takes at another frame rate to the base's (else refuse them).
    head_motion : bool
        Take off the head's rigid motion when the markers have a stable region.

    Raises
    ------
    MotionError
        Other markers, other units, another frame rate with ``resample`` off,
        a range outside its take, particles.
    """
    takes = list(takes)
    if not takes:
        raise MotionError("nothing to join")
    names = tuple(names) if names else tuple(f"take {i + 1}" for i in range(len(takes)))
    ranges = list(ranges) if ranges is not None else []
    ranges += [None] * (len(takes) - len(ranges))
    base = takes[0]
    prepared = []
    reference = None
    for k, (take, frames, name) in enumerate(zip(takes, ranges, names)):
        if take.kind != "markers":
            raise MotionError(f"{name}: {take.kind} are not joined as marker takes")
        take = same_markers(base, take, name) if k else take
        if k and "unknown" not in (take.units, base.units) and take.units != base.units:
            raise MotionError(f"{name} is in {take.units}, the base in {base.units}: convert one first")
        start, stop = (0, take.n_frames) if frames is None else (int(frames[0]), int(frames[1]))
        if not 0 <= start < stop <= take.n_frames:
            raise MotionError(f"{name}: frame range {start}:{stop} is outside the take's 0:{take.n_frames}")
        used = replace(take, positions=take.positions[start:stop]) if (start, stop) != (0, take.n_frames) else take
        resampled = False
        if abs(used.fps - base.fps) > 1e-9 * base.fps:
            if not resample:
                raise MotionError(f"{name} is at {used.fps:g} fps, the base at {base.fps:g}: resampling is off")
            used, resampled = _resampled(used, base.fps), True
        if used.n_frames < 2:
            raise MotionError(f"{name}: need at least two frames")
        head = None
        if head_motion and base.regions.get(STABLE_REGION):
            used = replace(used, regions=base.regions)
            head = estimate_head_motion(used, reference=reference)
            reference = head.reference if reference is None else reference
            used = replace(used, positions=head.remove(used.positions))
        filled = replace(used, positions=fill_gaps(used.positions), regions=base.regions)
        prepared.append(PreparedTake(take, filled, start, stop, head, resampled))
    blocks = [p.motion.positions.reshape(p.motion.n_frames, -1) for p in prepared]
    bounds = np.cumsum([0] + [b.shape[0] for b in blocks])
    frame_ranges = tuple((int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:]))
    joined = replace(prepared[0].motion, positions=np.concatenate([p.motion.positions for p in prepared]))
    return MarkerData(np.concatenate(blocks), "markers", joined, frame_ranges, names, (), takes=tuple(prepared))
