"""Reading an explosion's components (the paper's 7.3): what each one does to the plume.

Four signals per frame, measured on the particles that exist in that
frame (Y up, the units of the data):

- ``height``: the plume's top, the :data:`TOP_PERCENTILE` th percentile of
  particle height (a percentile, not the highest particle, so one stray
  particle does not make the top);
- ``radius``: the plume's girth, the :data:`RADIUS_PERCENTILE` th
  percentile of the particles' horizontal distance from the plume's axis
  (the vertical line through their horizontal centroid, which the wind
  carries along);
- ``burst``: the burst's early expansion, the mean distance of the
  particles from where they were born (so that births, which add particles
  at the source, do not read as a contraction), over the burst and held at
  its last value after it. The burst ends at the first frame after the
  fastest expansion where the expansion has slowed to
  :data:`BURST_END_SHARE` of that speed (by :data:`BURST_MAX_SHARE` of the
  motion at the latest), so the signal is the early expansion alone, not
  the rise and widening that follow;
- ``drift``: how far the particles' centroid has moved horizontally from
  where it was in the first frame (the wind).

:func:`component_features` correlates each component's source ``u_i(t)``
with each signal over the frames (Pearson; for joined explosions over all
their frames). The source's sign is the model's convention (its mixing
column's largest entry positive), so the sign of a correlation says which
way the component moves the plume; the best component for a signal is
the one with the largest ``|r|``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

UP = 1
"""Y up (rtedit's convention)."""

TOP_PERCENTILE = 98.0
RADIUS_PERCENTILE = 90.0
BURST_END_SHARE = 0.25
BURST_MAX_SHARE = 1.0 / 3.0
FEATURES = ("height", "radius", "burst", "drift")


@dataclass(frozen=True)
class PlumeSignals:
    """Per-frame measures of a particle motion (arrays of shape (n_frames,), ``centroid`` (n_frames, 3))."""

    height: np.ndarray
    radius: np.ndarray
    expansion: np.ndarray
    burst: np.ndarray
    drift: np.ndarray
    centroid: np.ndarray
    burst_end: int

    def horizontal_drift(self) -> float:
        """How far the centroid moved horizontally from the first frame to the last."""
        return float(self.drift[-1])

    def rise(self) -> float:
        """The top's rise from the first frame to the last."""
        return float(self.height[-1] - self.height[0])


def plume_signals(positions: np.ndarray, alive: np.ndarray | None = None) -> PlumeSignals:
    """The plume's top, girth, expansion, burst, drift and centroid per frame.

    Parameters
    ----------
    positions : ndarray of shape (n_frames, n_particles, 3)
    alive : ndarray of shape (n_frames, n_particles) of bool, optional
        Which particles exist in which frame (a particle is born in the
        first frame it exists in); a frame with none repeats the previous
        frame's figures (zeros at the start).
    """
    positions = np.asarray(positions)
    n, count = positions.shape[:2]
    alive = np.ones((n, count), dtype=bool) if alive is None else np.asarray(alive, dtype=bool)
    seen = alive.any(axis=0)
    birth = np.where(seen, alive.argmax(axis=0), 0)
    born_at = positions[birth, np.arange(count)]
    height, radius, expansion = np.zeros(n), np.zeros(n), np.zeros(n)
    centroid = np.zeros((n, 3))
    for f in range(n):
        here = alive[f]
        if not here.any():
            if f:
                height[f], radius[f], expansion[f], centroid[f] = height[f - 1], radius[f - 1], expansion[f - 1], \
                    centroid[f - 1]
            continue
        p = positions[f][here]
        c = p.mean(axis=0)
        horizontal = np.delete(p - c, UP, axis=1)
        height[f] = np.percentile(p[:, UP], TOP_PERCENTILE)
        radius[f] = np.percentile(np.sqrt(np.einsum("ij,ij->i", horizontal, horizontal)), RADIUS_PERCENTILE)
        moved = p - born_at[here]
        expansion[f] = np.sqrt(np.einsum("ij,ij->i", moved, moved)).mean()
        centroid[f] = c
    burst, end = _burst(expansion)
    shift = centroid - centroid[0]
    shift[:, UP] = 0.0
    return PlumeSignals(height, radius, expansion, burst, np.linalg.norm(shift, axis=1), centroid, end)


def _burst(expansion: np.ndarray) -> tuple[np.ndarray, int]:
    n = expansion.size
    if n < 3:
        return expansion - expansion[0], n - 1
    growth = np.diff(expansion)
    latest = max(2, int(np.ceil(BURST_MAX_SHARE * n)))
    peak = int(np.argmax(growth[:latest]))
    end = latest
    for f in range(peak + 1, latest):
        if growth[f] <= BURST_END_SHARE * growth[peak]:
            end = f
            break
    end = min(end, n - 1)
    b = expansion - expansion[0]
    b[end:] = b[end]
    return b, end


def signals_of(fd) -> list[PlumeSignals]:
    """:func:`plume_signals` of every joined motion of particle feature data (the rows of ``fd.x``)."""
    out = []
    pos = fd.positions(fd.x)
    motions = getattr(fd, "motions", ())
    for i, (a, b) in enumerate(fd.frame_ranges):
        alive = motions[i].alive if i < len(motions) else getattr(fd.reference, "alive", None)
        out.append(plume_signals(pos[a:b], alive))
    return out


def _corr(u: np.ndarray, s: np.ndarray) -> float:
    u, s = u - u.mean(), s - s.mean()
    den = np.sqrt((u @ u) * (s @ s))
    return float(u @ s / den) if den > 0 else 0.0


def component_features(model) -> dict:
    """Each component's correlation with the plume's height, radius, burst and drift, and the best one for each.

    Returns
    -------
    dict
        ``components``: one object per component (numbered from 1) with
        ``height``, ``radius``, ``burst`` and ``drift`` (Pearson r of
        ``u_i(t)`` with the signal); ``best``: per signal the component with the largest
        ``|r|`` and its ``r``; ``signals``: how they are measured.
    """
    signals = signals_of(model.data_)
    joined = {name: np.concatenate([getattr(s, name) for s in signals]) for name in FEATURES}
    u = model.sources_
    rows = []
    for i in range(u.shape[1]):
        rows.append({"component": i + 1, **{name: _corr(u[:, i], joined[name]) for name in FEATURES}})
    best = {}
    for name in FEATURES:
        r = np.array([row[name] for row in rows])
        i = int(np.argmax(np.abs(r)))
        best[name] = {"component": i + 1, "r": float(r[i])}
    return {"components": rows, "best": best,
            "signals": {"height": f"{TOP_PERCENTILE:g}th percentile of particle height per frame",
                        "radius": f"{RADIUS_PERCENTILE:g}th percentile of horizontal distance from the plume's axis",
                        "burst": "mean distance of the particles from where they were born, over the burst and "
                                 f"held after it (the burst ends at frame {signals[0].burst_end})",
                        "drift": "horizontal distance of the particles' centroid from the first frame's"}}
