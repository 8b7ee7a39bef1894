"""Dynamic time warping under a Sakoe-Chiba band (dtaidistance's C implementation).

One band rule for every alignment: the style transfer's time warp (6.8)
and ``d_emotion``'s alignment of paired clips (4.3.1).
"""

from __future__ import annotations

import numpy as np


def band(n_a: int, n_b: int, width: int | None = None) -> int:
    """The window half-width in frames: ``width``, widened so a path exists.

    The default is ``max(|n_a - n_b|, 10 % of the longer) + 1``.
    """
    if width is None:
        width = max(abs(n_a - n_b), int(0.1 * max(n_a, n_b))) + 1
    return max(int(width), abs(n_a - n_b) + 1)


def warping_path(a: np.ndarray, b: np.ndarray, width: int | None = None) -> np.ndarray:
    """The DTW path between two signals.

    Parameters
    ----------
    a : ndarray of shape (n_a,) or (n_a, d)
    b : ndarray of shape (n_b,) or (n_b, d)
    width : int, optional
        See :func:`band`.

    Returns
    -------
    ndarray of shape (n_steps, 2)
        Matched frame pairs ``(i_a, i_b)``, both increasing.
    """
    from dtaidistance import dtw, dtw_ndim
    a, b = np.ascontiguousarray(a, dtype=np.float64), np.ascontiguousarray(b, dtype=np.float64)
    window = band(a.shape[0], b.shape[0], width)
    path = (dtw if a.ndim == 1 else dtw_ndim).warping_path(a, b, window=window, use_c=True)
    return np.array(path)
