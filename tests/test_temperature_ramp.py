"""The temperature ramp: known colours at its stops and between them."""

import numpy as np
import pytest

from rtedit.errors import MotionError
from rtedit.motion.temperature_ramp import (GLOW, STOPS, ramp_table, temperature_colours,
                                            temperature_range)


def test_stops_are_the_colours_at_their_temperatures():
    cold, hot = 300.0, 2300.0
    t = cold + STOPS[:, 0] * (hot - cold)
    np.testing.assert_allclose(temperature_colours(t, hot=hot, cold=cold), STOPS[:, 1:], atol=1e-6)


def test_hot_is_white_yellow_cold_is_grey_smoke_and_red_between():
    c = temperature_colours([2000.0, 1000.0, 100.0], hot=2000.0, cold=100.0)
    hot, mid, cold = c
    assert hot[0] == pytest.approx(1.0) and hot[1] > 0.95 and hot[2] > 0.8      # white-yellow
    assert abs(cold[0] - cold[1]) < 0.02 and abs(cold[1] - cold[2]) < 0.02     # grey
    assert mid[0] > 0.9 and mid[1] < 0.45 and mid[2] < 0.1                      # red-orange


def test_halfway_between_two_stops_is_their_mean():
    s = 0.5 * (STOPS[2, 0] + STOPS[3, 0])
    c = temperature_colours([s * 10.0], hot=10.0, cold=0.0)[0]
    np.testing.assert_allclose(c, 0.5 * (STOPS[2, 1:] + STOPS[3, 1:]), atol=1e-6)


def test_shapes_clipping_and_nan():
    t = np.array([[-5.0, 50.0, np.nan], [1e9, 0.0, 100.0]])
    c = temperature_colours(t, hot=100.0, cold=0.0)
    assert c.shape == (2, 3, 4) and c.dtype == np.float32
    np.testing.assert_allclose(c[0, 0], STOPS[0, 1:], atol=1e-6)
    np.testing.assert_allclose(c[0, 2], STOPS[0, 1:], atol=1e-6)
    np.testing.assert_allclose(c[1, 0], STOPS[-1, 1:], atol=1e-6)


def test_hot_must_exceed_cold():
    with pytest.raises(MotionError, match="hot > cold"):
        temperature_colours([1.0], hot=1.0, cold=1.0)


def test_range_and_table():
    t = np.concatenate([np.linspace(290.0, 1800.0, 1000), [1e6]])
    cold, hot = temperature_range(t)
    assert cold == 290.0 and 1780.0 < hot < 1900.0
    alive = t < 1000.0
    assert temperature_range(t, alive)[1] < 1000.0
    table = ramp_table(5)
    assert table.shape == (5, 4)
    np.testing.assert_allclose(table[0], STOPS[0, 1:], atol=1e-6)
    np.testing.assert_allclose(table[-1], STOPS[-1, 1:], atol=1e-6)


def test_what_glows_is_fire_and_what_does_not_is_smoke():
    assert 0.0 < GLOW[0] < GLOW[1] < 1.0
    for s, r, g, b, _ in STOPS:
        if s <= GLOW[0]:
            assert max(r, g, b) - min(r, g, b) < 0.1       # greys
        if s >= GLOW[1]:
            assert r > g > b and r > 0.9                    # red, orange, yellow, white-yellow
