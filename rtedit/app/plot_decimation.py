"""Curves for display: min and max per pixel column of the visible range, exact when samples are few.

A line plot of 62,000 samples in a 1,200-pixel plot draws about fifty
segments into every pixel column, and what shows is each column's vertical
extent. :func:`minmax_columns` keeps, in each pixel column of the visible
x range, the sample with the smallest and the one with the largest value
(in the order they occur), so a line through them covers the same pixels
with ``2 * columns`` points. :func:`column_extents` gives each column's
extent itself, and :func:`paint_spans` paints extents into an image: one
span a column instead of thousands of thin segments, which is what a
software rasteriser is slowest at. Plain numpy, no GUI.
"""

from __future__ import annotations

import numpy as np


def visible_samples(n: int, x0: float, x1: float) -> tuple[int, int]:
    """Indices ``[start, stop)`` of the samples at ``x = 0 .. n-1`` a line over ``[x0, x1]`` needs.

    One sample either side of the range is included, so the line runs to
    the plot's edges.
    """
    start = int(np.clip(np.floor(x0), 0, n))
    stop = int(np.clip(np.ceil(x1) + 1, start, n))
    return start, stop


def _bins(n: int, x0: float, x1: float, columns: int):
    """The visible samples ``[start, stop)`` and where each pixel column's run of them starts.

    Returns ``start, stop, starts, cols``: ``starts`` (offsets from ``start``,
    increasing) of the non-empty columns, ``cols`` their column numbers.
    Sample ``i`` is in column ``floor((i - x0) / (x1 - x0) * columns)``,
    the samples just beyond the edges in the edge columns.
    """
    start, stop = visible_samples(n, x0, x1)
    idx = np.arange(start, stop)
    col = np.clip(np.floor((idx - x0) * (columns / (x1 - x0))), 0, columns - 1).astype(np.int64)
    starts = np.unique(np.searchsorted(col, np.arange(columns)))
    starts = starts[starts < stop - start]
    return start, stop, starts, col[starts]


def minmax_columns(y: np.ndarray, x0: float, x1: float, columns: int) -> tuple[np.ndarray, np.ndarray]:
    """The samples a line plot of ``y`` over ``[x0, x1]``, ``columns`` pixels wide, needs.

    Parameters
    ----------
    y : ndarray of shape (n,) or (n, k)
        Samples at ``x = 0, 1, ..., n - 1``; the columns of a 2-D array are
        curves, decimated each on its own.
    x0, x1 : float
        The plot's visible x range.
    columns : int
        Its width in pixels.

    Returns
    -------
    xs, ys : ndarray of shape (m,) or (m, k)
        Sample positions (floats) and values, in increasing x. When the
        visible range holds at most ``2 * columns`` samples, exactly those
        samples (the line is drawn as it is). Otherwise, in each pixel column
        ``c`` (the samples ``i`` with ``floor((i - x0) / (x1 - x0) * columns) == c``,
        those just beyond the edges counted in the edge columns) its
        smallest and its largest sample, the earlier first: ``m = 2 *
        columns`` when the samples span the range (columns beyond the
        samples' ends, which hold none, are left out). No NaN is made:
        empty columns give no points. (Over two samples a column on average
        is over one sample a column's width, so only columns past the
        samples' ends are empty.)
    """
    y = np.asarray(y)
    flat = y.ndim == 1
    y2 = y[:, None] if flat else y
    start, stop = visible_samples(y2.shape[0], x0, x1)
    count = stop - start
    if columns <= 0 or count <= 2 * columns or not x1 > x0:
        xs = np.arange(start, stop, dtype=np.float64)
        ys = y2[start:stop]
        return (xs, ys[:, 0].copy()) if flat else (np.repeat(xs[:, None], y2.shape[1], axis=1), ys.copy())
    _, _, starts, _ = _bins(y2.shape[0], x0, x1, columns)
    seg = y2[start:stop]
    lo = np.minimum.reduceat(seg, starts, axis=0)
    hi = np.maximum.reduceat(seg, starts, axis=0)
    run = np.diff(np.append(starts, count))
    at = np.arange(count)[:, None]
    first_lo = np.minimum.reduceat(np.where(seg == np.repeat(lo, run, axis=0), at, count), starts, axis=0)
    first_hi = np.minimum.reduceat(np.where(seg == np.repeat(hi, run, axis=0), at, count), starts, axis=0)
    # A column of NaN has no minimum to find: keep its first sample.
    first_lo = np.where(first_lo == count, starts[:, None], first_lo)
    first_hi = np.where(first_hi == count, starts[:, None], first_hi)
    picks = np.empty((2 * len(starts), y2.shape[1]), dtype=np.int64)
    picks[0::2] = np.minimum(first_lo, first_hi)
    picks[1::2] = np.maximum(first_lo, first_hi)
    ys = np.take_along_axis(seg, picks, axis=0)
    xs = (picks + start).astype(np.float64)
    return (xs[:, 0], ys[:, 0]) if flat else (xs, ys)


def column_extents(y: np.ndarray, x0: float, x1: float, columns: int) -> tuple[np.ndarray, np.ndarray]:
    """Per pixel column, the smallest and largest value the line through the samples takes in it.

    The column's own samples and the ones just before and after them (the
    line comes into the column from one and leaves towards the other): this
    holds the line's extent in the column and exceeds it by at most those
    two steps. With more than a sample a column it is the envelope a line
    plot shows.

    Parameters
    ----------
    y : ndarray of shape (n,) or (n, k)
        Samples at ``x = 0 .. n - 1``.
    x0, x1, columns
        The visible x range and its width in pixels (as for :func:`minmax_columns`).

    Returns
    -------
    lo, hi : ndarray of shape (columns,) or (columns, k)
        ``+inf`` and ``-inf`` in columns without samples. An affine map
        ``w y + o`` of the curve maps the extents onto the map's (``lo`` and
        ``hi`` swapped when ``w < 0``).
    """
    y = np.asarray(y, dtype=np.float64)
    flat = y.ndim == 1
    y2 = y[:, None] if flat else y
    out_lo = np.full((max(columns, 0), y2.shape[1]), np.inf)
    out_hi = np.full((max(columns, 0), y2.shape[1]), -np.inf)
    if columns > 0 and x1 > x0 and y2.shape[0]:
        start, stop, starts, cols = _bins(y2.shape[0], x0, x1, columns)
        if stop > start:
            seg = y2[start:stop]
            before = y2[np.maximum(starts + start - 1, 0)]  # the samples the line comes in from
            after = y2[np.minimum(np.append(starts[1:], stop - start) + start, y2.shape[0] - 1)]  # and goes on to
            out_lo[cols] = np.minimum(np.minimum(np.minimum.reduceat(seg, starts, axis=0), before), after)
            out_hi[cols] = np.maximum(np.maximum(np.maximum.reduceat(seg, starts, axis=0), before), after)
    return (out_lo[:, 0], out_hi[:, 0]) if flat else (out_lo, out_hi)


def paint_spans(image: np.ndarray, top: np.ndarray, bottom: np.ndarray, value) -> None:
    """Set, in each column ``c`` of ``image``, the rows whose centres lie in ``[top[c], bottom[c]]`` to ``value``.

    Rows count from the top in pixels (fractions allowed); an empty or
    inverted span paints nothing. Later calls paint over earlier ones.
    """
    rows = np.arange(image.shape[0], dtype=np.float64)[:, None] + 0.5
    np.copyto(image, value, where=(rows >= top) & (rows <= bottom))
