"""Min/max decimation of curves for display, against a brute-force reference."""

from __future__ import annotations

import numpy as np
import pytest

from rtedit.app.plot_decimation import (
    column_extents,
    minmax_columns,
    paint_spans,
    visible_samples,
)


def reference(y, x0, x1, columns):
    """Per pixel column, in a plain loop: the (index, value) of its smallest and largest sample."""
    start, stop = visible_samples(len(y), x0, x1)
    per_column = {}
    for i in range(start, stop):
        c = min(max(int(np.floor((i - x0) / (x1 - x0) * columns)), 0), columns - 1)
        per_column.setdefault(c, []).append(i)
    out = {}
    for c, members in per_column.items():
        values = [y[i] for i in members]
        out[c] = (min(values), max(values), members)
    return out


CASES = [  # n, x0, x1, columns
    (62_010, 0.0, 62_009.0, 1200),
    (62_010, 1234.6, 20_000.3, 977),
    (10_000, -50.0, 10_049.0, 300),      # the view a little wider than the data
    (5_000, 4000.2, 4999.0, 17),
    (3_001, 0.0, 3_000.0, 1000),
    (2_403, 0.0, 2_402.0, 1200),          # just over two samples a column
]


@pytest.mark.parametrize("n,x0,x1,columns", CASES)
def test_each_column_keeps_its_extremes(n, x0, x1, columns):
    rng = np.random.default_rng(n + columns)
    y = np.cumsum(rng.normal(size=n)) + 20 * (rng.random(n) < 0.001) * rng.normal(size=n)  # walks with spikes
    xs, ys = minmax_columns(y, x0, x1, columns)
    ref = reference(y, x0, x1, columns)
    assert len(xs) == len(ys) == 2 * len(ref)
    if x0 >= 0 and x1 <= n - 1:
        assert len(xs) == 2 * columns  # every column holds samples: two points each
    assert np.isfinite(xs).all() and np.isfinite(ys).all()
    assert np.all(np.diff(xs) >= 0)
    # Every point is a sample of the curve, at its own position.
    assert np.array_equal(ys, y[xs.astype(int)])
    for c, (pair_x, pair_y) in enumerate(zip(xs.reshape(-1, 2), ys.reshape(-1, 2))):
        lo, hi, members = ref[sorted(ref)[c]]
        assert sorted(pair_y) == [lo, hi]
        assert set(pair_x.astype(int)) <= set(members)


def test_a_short_clip_is_drawn_exactly():
    y = np.sin(np.arange(500) / 7.0)
    xs, ys = minmax_columns(y, 0.0, 499.0, 1200)
    assert np.array_equal(xs, np.arange(500)) and np.array_equal(ys, y)
    xs, ys = minmax_columns(y, 100.5, 200.5, 80)  # zoomed in to fewer than two samples a column
    assert np.array_equal(xs, np.arange(100, 202)) and np.array_equal(ys, y[100:202])


def test_curves_of_a_matrix_are_decimated_each_on_its_own():
    rng = np.random.default_rng(3)
    u = rng.normal(size=(20_000, 5))
    xs, ys = minmax_columns(u, 0.0, 19_999.0, 640)
    assert xs.shape == ys.shape == (1280, 5)
    for i in range(5):
        xi, yi = minmax_columns(u[:, i], 0.0, 19_999.0, 640)
        assert np.array_equal(xs[:, i], xi) and np.array_equal(ys[:, i], yi)


def test_an_affine_map_of_the_curve_keeps_the_same_extremes():
    """The editor decimates u' once and draws w u' + o: the extremes of w u' + o are the same samples."""
    rng = np.random.default_rng(4)
    u = np.cumsum(rng.normal(size=30_000))
    _, ys = minmax_columns(u, 0.0, 29_999.0, 500)
    for w, o in ((2.0, 0.5), (-1.5, 1.0), (0.0, 0.3)):
        ref = reference(w * u + o, 0.0, 29_999.0, 500)
        for c, pair in enumerate((w * ys + o).reshape(-1, 2)):
            lo, hi, _ = ref[c]
            assert sorted(pair) == pytest.approx([lo, hi])


def test_a_flat_curve_and_degenerate_ranges():
    xs, ys = minmax_columns(np.zeros(10_000), 0.0, 9_999.0, 100)
    assert len(xs) == 200 and not ys.any()
    assert [len(a) for a in minmax_columns(np.zeros(0), 0.0, 1.0, 100)] == [0, 0]
    xs, _ = minmax_columns(np.zeros(10_000), 5.0, 5.0, 100)  # an empty range: the samples at it, exactly
    assert list(xs) == [5.0]
    xs, _ = minmax_columns(np.zeros(10_000), 20_000.0, 30_000.0, 100)  # beyond the data: nothing
    assert len(xs) == 0


def polyline_extent(y, a, b):
    """Brute force: the smallest and largest value of the line through every sample over x in [a, b]."""
    t = np.linspace(a, b, 2000)
    at = np.arange(len(y))
    inside = at[(at >= a) & (at <= b)]
    values = np.concatenate([np.interp(t, at, y), y[inside]])
    return values.min(), values.max()


@pytest.mark.parametrize("x0,x1", [(0.0, 19_999.0), (3_000.3, 9_000.8)])
def test_column_extents_hold_the_line_in_each_column(x0, x1):
    rng = np.random.default_rng(5)
    n, columns = 20_000, 400
    y = np.cumsum(rng.normal(size=n))
    lo, hi = column_extents(y, x0, x1, columns)
    assert lo.shape == hi.shape == (columns,) and np.all(lo <= hi)
    width = (x1 - x0) / columns
    for c in range(columns):
        a, b = x0 + c * width, x0 + (c + 1) * width
        true_lo, true_hi = polyline_extent(y, max(a, 0.0), b)
        assert lo[c] <= true_lo + 1e-9 and hi[c] >= true_hi - 1e-9  # the line's pixels are all covered
        # and little more: the line from the sample before the column to the one after it
        wide_lo, wide_hi = polyline_extent(y, max(np.floor(a) - 1, 0.0), min(np.ceil(b) + 1, n - 1.0))
        assert lo[c] >= wide_lo - 1e-9 and hi[c] <= wide_hi + 1e-9
    assert lo.min() == y[int(np.floor(x0)):int(np.ceil(x1)) + 1].min()


def test_column_extents_of_a_matrix_and_past_the_ends():
    rng = np.random.default_rng(6)
    y = np.cumsum(rng.normal(size=10_000))
    u = np.stack([y, -2 * y + 1], axis=1)
    lo, hi = column_extents(u, -100.0, 9_999.0, 300)
    assert lo.shape == (300, 2) and np.isinf(lo[0]).all() and np.isinf(hi[0]).all()  # before the first sample
    ok = np.isfinite(lo[:, 0])
    assert ok.sum() > 290
    assert np.allclose(np.sort(np.stack([-2 * lo[ok, 0] + 1, -2 * hi[ok, 0] + 1]), axis=0),
                       np.stack([lo[ok, 1], hi[ok, 1]]))
    lo1, hi1 = column_extents(y, -100.0, 9_999.0, 300)
    assert np.array_equal(lo1, lo[:, 0]) and np.array_equal(hi1, hi[:, 0])
    assert [a.shape for a in column_extents(np.zeros(0), 0.0, 1.0, 10)] == [(10,), (10,)]


def test_paint_spans_sets_the_rows_of_each_column():
    image = np.zeros((10, 4), np.uint32)
    paint_spans(image, np.array([0.0, 2.4, 5.0, np.inf]), np.array([10.0, 2.6, 4.0, -np.inf]), 7)
    assert image[:, 0].tolist() == [7] * 10
    assert np.flatnonzero(image[:, 1]).tolist() == [2]  # a thin span still paints the row whose centre it holds
    assert not image[:, 2].any() and not image[:, 3].any()  # inverted and empty spans paint nothing
    paint_spans(image, np.zeros(4), np.full(4, 1.0), 9)
    assert image[0].tolist() == [9, 9, 9, 9] and image[1, 0] == 7
