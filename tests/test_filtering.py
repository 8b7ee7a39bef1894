"""Our Butterworth filter equals scipy.signal's butter + sosfiltfilt."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import butter, sosfiltfilt

from rtedit.errors import MotionError
from rtedit.motion.filtering import lowpass


@pytest.mark.parametrize("order,cutoff,fps", [(4, 6.0, 120.0), (3, 10.0, 120.0), (4, 2.0, 30.0)])
def test_lowpass_matches_scipy(order, cutoff, fps):
    x = np.cumsum(np.random.default_rng(order).normal(size=(240, 3, 3)), axis=0)
    ref = sosfiltfilt(butter(order, cutoff, fs=fps, output="sos"), x, axis=0)
    np.testing.assert_allclose(lowpass(x, fps, cutoff, order), ref, atol=1e-9 * np.abs(ref).max())


def test_too_short_is_unchanged_and_a_cutoff_past_nyquist_is_refused():
    x = np.arange(10.0)[:, None]
    assert lowpass(x, 120, 6) is x
    y = np.arange(100.0)[:, None]
    for cutoff in (80.0, 60.0, 0.0, -1.0, float("nan")):
        with pytest.raises(MotionError, match="must be positive and below 60 Hz"):
            lowpass(y, 120, cutoff)
