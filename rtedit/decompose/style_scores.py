"""How much each component's behaviour differs between two joined motions."""

from __future__ import annotations

import numpy as np

AUTO_SHARE = 0.6  # ``auto`` takes every component scoring at least this share of the best


def _split(sources: np.ndarray, frame_ranges):
    (a0, a1), (b0, b1) = frame_ranges[0], frame_ranges[1]
    return sources[a0:a1], sources[b0:b1]


def style_scores(sources: np.ndarray, frame_ranges) -> np.ndarray:
    """Per-component style score: how far apart the two motions hold the component.

    ``|mean_a - mean_b| / pooled std`` (a d-prime): large for a component
    that sits at another level in each motion, as posture does (a sneak's
    hunch, a run's bent knees).

    Parameters
    ----------
    sources : ndarray of shape (n_frames, k)
    frame_ranges : sequence of (start, stop)
        The first two are compared.

    Returns
    -------
    ndarray of shape (k,)
    """
    ua, ub = _split(sources, frame_ranges)
    pooled = np.sqrt((ua.var(0) + ub.var(0)) / 2) + 1e-12
    return np.abs(ua.mean(0) - ub.mean(0)) / pooled


def spread_ratios(sources: np.ndarray, frame_ranges) -> np.ndarray:
    """``|log(std_a / std_b)|`` per component: one motion moves it much more than the other."""
    ua, ub = _split(sources, frame_ranges)
    return np.abs(np.log((ua.std(0) + 1e-12) / (ub.std(0) + 1e-12)))


def auto_components(scores: np.ndarray, share: float = AUTO_SHARE) -> tuple:
    """The best-scoring component and every other within ``share`` of it (merged, as 6.6)."""
    return tuple(int(i) for i in np.flatnonzero(scores >= share * scores.max()))
