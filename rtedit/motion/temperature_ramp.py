"""The colour of a particle by its temperature: a blackbody ramp to smoke.

The hottest particles are white-yellow, then orange and red as they cool,
and grey smoke once they no longer glow. The ramp is a handful of stops
(:data:`STOPS`) interpolated linearly in a position ``s`` in 0..1,
``s = (T - cold) / (hot - cold)`` clipped; it is the one source of the
colours: the renderer uploads :func:`ramp_table` as a 1-D texture and USD
export writes :func:`temperature_colours`.

Alpha is opacity: how much a particle hides what lies behind it.
:data:`GLOW` says where on the ramp particles begin and finish glowing: a
renderer composites smoke over what is behind it (its colour weighted by
its opacity) and adds a glowing particle's whole colour as light (more
than it hides, so fire brightens what is behind it and dense fire turns
white), so one premultiplied blend draws both without sorting.

Numpy only (numeric core).
"""

from __future__ import annotations

import numpy as np

from rtedit.errors import MotionError

# (position s, red, green, blue, opacity), s increasing from cold to hot.
STOPS = np.array([
    (0.00, 0.52, 0.51, 0.50, 0.50),   # grey smoke
    (0.12, 0.42, 0.36, 0.33, 0.50),   # brown-grey smoke, the last embers in it
    (0.24, 0.62, 0.12, 0.04, 0.55),   # dark red
    (0.42, 0.92, 0.22, 0.04, 0.60),   # red
    (0.62, 1.00, 0.50, 0.08, 0.65),   # orange
    (0.82, 1.00, 0.80, 0.32, 0.70),   # yellow
    (1.00, 1.00, 0.97, 0.85, 0.75),   # white-yellow
], dtype=np.float64)

GLOW = (0.12, 0.40)  # ramp positions where particles begin to glow and glow fully (smoke below)


def ramp_position(temperature, *, hot: float, cold: float) -> np.ndarray:
    """Where each temperature falls on the ramp.

    Parameters
    ----------
    temperature : array_like of any shape, e.g. (n,) or (n_frames, n)
    hot, cold : float
        The temperatures drawn white-yellow and grey smoke; ``hot > cold``.

    Returns
    -------
    ndarray of float32, the shape of ``temperature``
        ``(T - cold) / (hot - cold)`` clipped to 0..1; NaN reads as cold.
    """
    hot, cold = float(hot), float(cold)
    if not (np.isfinite(hot) and np.isfinite(cold) and hot > cold):
        raise MotionError(f"the temperature ramp needs hot > cold, got hot={hot:g}, cold={cold:g}")
    s = (np.asarray(temperature, dtype=np.float64) - cold) / (hot - cold)
    return np.clip(np.nan_to_num(s, nan=0.0), 0.0, 1.0).astype(np.float32)


def ramp_colours(position) -> np.ndarray:
    """RGBA of ramp positions.

    Parameters
    ----------
    position : array_like of any shape, values in 0..1 (clipped)

    Returns
    -------
    ndarray of shape ``position.shape + (4,)``, float32 in 0..1
        Red, green, blue (not premultiplied) and opacity.
    """
    s = np.clip(np.asarray(position, dtype=np.float64), 0.0, 1.0)
    out = np.empty(s.shape + (4,), dtype=np.float32)
    for c in range(4):
        out[..., c] = np.interp(s, STOPS[:, 0], STOPS[:, 1 + c])
    return out


def temperature_colours(temperature, *, hot: float, cold: float) -> np.ndarray:
    """RGBA of temperatures on the blackbody-to-smoke ramp.

    Parameters
    ----------
    temperature : array_like of shape (n,) or (n_frames, n) (any shape works)
    hot, cold : float
        The temperatures drawn white-yellow and grey smoke (see
        :func:`temperature_range` for a file's own).

    Returns
    -------
    ndarray of shape ``temperature.shape + (4,)``, float32 in 0..1
        Red, green, blue (not premultiplied) and opacity.
    """
    return ramp_colours(ramp_position(temperature, hot=hot, cold=cold))


def temperature_range(temperature, alive=None) -> tuple:
    """The ``(cold, hot)`` a set of temperatures is drawn with.

    Cold is the lowest temperature present, hot its 99th percentile, so a
    few outliers do not wash every other particle down the ramp.

    Parameters
    ----------
    temperature : array_like of shape (n_frames, n) or (n,)
    alive : array_like of bool, the shape of ``temperature``, optional
        Only these samples count.

    Returns
    -------
    tuple of float
        ``(cold, hot)`` with ``hot > cold``.
    """
    t = np.asarray(temperature)
    if t.dtype.kind != "f":
        t = t.astype(np.float64)  # float32 stays float32: a cache's percentile in half the time
    alive = None if alive is None else np.asarray(alive, dtype=bool)
    t = t.ravel() if alive is None or alive.all() else t[alive]
    if not np.isfinite(t).all():
        t = t[np.isfinite(t)]
    if t.size == 0:
        return 0.0, 1.0
    cold = float(t.min())
    hot = float(np.percentile(t, 99.0))
    return cold, max(hot, cold + 1e-6 * max(1.0, abs(cold)))


def ramp_table(size: int = 256) -> np.ndarray:
    """The ramp sampled at ``size`` evenly spaced positions from cold to hot.

    Returns
    -------
    ndarray of shape (size, 4), float32
        Entry ``i`` is the colour at ``s = i / (size - 1)``; upload it as a
        1-D texture with linear filtering.
    """
    return ramp_colours(np.linspace(0.0, 1.0, int(size)))
