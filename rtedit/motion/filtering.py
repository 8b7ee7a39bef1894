"""Zero-phase Butterworth low-pass filtering of time series.

The same filter as ``scipy.signal.butter(order, cutoff, fs=fps, output="sos")``
applied with ``sosfiltfilt`` (odd extension, steady-state initial
conditions), written here so that the command line does not pay scipy.signal's
import time (about 0.8 s) on every run.
"""

from __future__ import annotations

import math

import numpy as np

from rtedit.errors import MotionError


def butter_lowpass(order: int, cutoff: float, fs: float) -> np.ndarray:
    """Second-order sections of a digital Butterworth low-pass, each with unit DC gain.

    Returns
    -------
    ndarray of shape (ceil(order / 2), 6)
        Rows ``[b0, b1, b2, 1, a1, a2]``.
    """
    if order < 1 or not 0 < cutoff < fs / 2:
        raise ValueError(f"need order >= 1 and 0 < cutoff < fs/2 (cutoff {cutoff}, fs {fs})")
    warped = 2.0 * fs * np.tan(np.pi * cutoff / fs)
    k = np.arange(1, order + 1)
    poles = warped * np.exp(1j * np.pi * (2 * k + order - 1) / (2 * order))
    z = (2 * fs + poles) / (2 * fs - poles)
    upper = z[np.imag(z) > 1e-12]
    sections = []
    for p in upper:
        a1, a2 = -2 * p.real, abs(p) ** 2
        g = (1 + a1 + a2) / 4
        sections.append([g, 2 * g, g, 1.0, a1, a2])
    real = z[np.abs(np.imag(z)) <= 1e-12]
    for p in real:  # odd order: one first-order section
        a1 = -p.real
        g = (1 + a1) / 2
        sections.append([g, g, 0.0, 1.0, a1, 0.0])
    return np.array(sections)


def _sosfilt(sos: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Cascade of biquads (transposed direct form II) along axis 0, from steady state at x[0]."""
    y = np.array(x, dtype=np.float64)
    for b0, b1, b2, _, a1, a2 in sos:
        # Steady state for a constant input at y[0]: every section has unit DC gain.
        z1 = (b1 + b2 - a1 - a2) * y[0]
        z2 = (b2 - a2) * y[0]
        out = np.empty_like(y)
        for n in range(y.shape[0]):
            xn = y[n]
            yn = b0 * xn + z1
            z1 = b1 * xn - a1 * yn + z2
            z2 = b2 * xn - a2 * yn
            out[n] = yn
        y = out
    return y


def filtfilt(sos: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Forward-backward filtering along axis 0 with odd extension (zero phase).

    Parameters
    ----------
    x : ndarray of shape (n_frames, ...)
    """
    x = np.asarray(x, dtype=np.float64)
    pad = 3 * (2 * sos.shape[0] + 1 - min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum())))
    if x.shape[0] <= pad:
        raise ValueError(f"need more than {pad} frames to filter, got {x.shape[0]}")
    ext = np.concatenate([2 * x[0] - x[pad:0:-1], x, 2 * x[-1] - x[-2:-pad - 2:-1]])
    y = _sosfilt(sos, ext)
    y = _sosfilt(sos, y[::-1])[::-1]
    return y[pad:-pad]


def lowpass(x: np.ndarray, fps: float, cutoff: float, order: int = 4) -> np.ndarray:
    """Zero-phase Butterworth low-pass along axis 0.

    A clip too short to pad is returned unchanged (there is nothing to smooth).

    Raises
    ------
    MotionError
        For a cutoff that is not positive or not below the Nyquist rate.
    """
    if not (math.isfinite(cutoff) and 0 < cutoff < fps / 2):
        raise MotionError(f"low-pass cutoff {cutoff:g} Hz must be positive and below {fps / 2:g} Hz "
                          f"(half the clip's {fps:g} fps)")
    sos = butter_lowpass(order, cutoff, fps)
    if x.shape[0] <= 3 * (2 * sos.shape[0] + 1):
        return x
    shape = x.shape
    return filtfilt(sos, x.reshape(shape[0], -1)).reshape(shape)
