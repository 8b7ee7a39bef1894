"""Reading an explosion's components (the paper's 7.3): what each one does to the plume.

Three signals per frame, measured on the particles that exist in that
frame (Y up, the units of the data):

- ``height``: the plume's top, the :data:`TOP_PERCENTILE` th percentile of
  particle height (a percentile, not the highest particle, so one stray
  particle does not make the top);
- ``radius``: the plume's girth, the :data:`RADIUS_PERCENTILE` th
  percentile of the particles' horizontal distance from the plume's axis
  (the vertical line through their horizontal centroid, which the wind
  carries along);
- ``burst``: the burst's early expansion, the growth of the cloud's spread
  (RMS distance of the particles from their centroid) over the burst, held
  at its last value after it. The burst ends at the first frame after the
  spread's fastest growth where the growth has slowed to
  :data:`BURST_END_SHARE` of that speed (and by :data:`BURST_MAX_SHARE` of
  the motion at the latest), so the signal is the early expansion alone,
  not the slow widening that follows.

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
FEATURES = ("height", "radius", "burst")


@dataclass(frozen=True)
class PlumeSignals:
    """Per-frame measures of a particle motion (arrays of shape (n_frames,), ``centroid`` (n_frames, 3))."""

    height: np.ndarray
    radius: np.ndarray
    spread: np.ndarray
    burst: np.ndarray
    centroid: np.ndarray
    burst_end: int

    def horizontal_drift(self) -> float:
        """How far the centroid moved horizontally from the first frame to the last."""
        d = self.centroid[-1] - self.centroid[0]
        d[UP] = 0.0
        return float(np.linalg.norm(d))

    def rise(self) -> float:
        """The top's rise from the first frame to the last."""
        return float(self.height[-1] - self.height[0])


def _rows(positions: np.ndarray, alive: np.ndarray | None):
    for f in range(positions.shape[0]):
        p = positions[f]
        if alive is not None:
            p = p[alive[f]]
        yield p


def plume_signals(positions: np.ndarray, alive: np.ndarray | None = None) -> PlumeSignals:
    """The plume's top, girth, spread, burst and centroid per frame.

    Parameters
    ----------
    positions : ndarray of shape (n_frames, n_particles, 3)
    alive : ndarray of shape (n_frames, n_particles) of bool, optional
        Which particles exist in which frame; a frame with none repeats the
        previous frame's figures (zeros at the start).
    """
    positions = np.asarray(positions)
    n = positions.shape[0]
    height, radius, spread = np.zeros(n), np.zeros(n), np.zeros(n)
    centroid = np.zeros((n, 3))
    for f, p in enumerate(_rows(positions, alive)):
        if p.shape[0] == 0:
            if f:
                height[f], radius[f], spread[f], centroid[f] = height[f - 1], radius[f - 1], spread[f - 1], centroid[f - 1]
            continue
        c = p.mean(axis=0)
        d = p - c
        horizontal = np.delete(d, UP, axis=1)
        height[f] = np.percentile(p[:, UP], TOP_PERCENTILE)
        radius[f] = np.percentile(np.sqrt(np.einsum("ij,ij->i", horizontal, horizontal)), RADIUS_PERCENTILE)
        spread[f] = np.sqrt(np.einsum("ij,ij->", d, d) / p.shape[0])
        centroid[f] = c
    burst, end = _burst(spread)
    return PlumeSignals(height, radius, spread, burst, centroid, end)


def _burst(spread: np.ndarray) -> tuple[np.ndarray, int]:
    n = spread.size
    if n < 3:
        return spread - spread[0], n - 1
    growth = np.diff(spread)
    latest = max(2, int(np.ceil(BURST_MAX_SHARE * n)))
    peak = int(np.argmax(growth[:latest]))
    end = latest
    for f in range(peak + 1, latest):
        if growth[f] <= BURST_END_SHARE * growth[peak]:
            end = f
            break
    end = min(end, n - 1)
    b = spread - spread[0]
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
    """Each component's correlation with the plume's height, radius and burst, and the best component for each.

    Returns
    -------
    dict
        ``components``: one object per component (numbered from 1) with
        ``height``, ``radius`` and ``burst`` (Pearson r of ``u_i(t)`` with
        the signal); ``best``: per signal the component with the largest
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
                        "burst": "growth of the cloud's RMS spread over the burst, held after it "
                                 f"(the burst ends at frame {signals[0].burst_end})"}}
